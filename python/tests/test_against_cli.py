"""Every exposed function against the CLI's `--json` for the same inputs: the same
figures, field for field (both the f32 core)."""

import numpy as np
import pytest

import tailless
from conftest import AIRCRAFT, BUNDLE, DRIVE, ITU, MISSION, MOLICEL, ROOT, cli

CIRCUIT = [
    "pack_current_a",
    "pack_voltage_v",
    "cell_voltage_v",
    "esc_current_a",
    "throttle",
    "motor_current_a",
    "motor_rpm",
    "prop_rpm",
    "thrust_n",
    "shaft_power_w",
    "electrical_power_w",
    "density_kg_m3",
]


def _plain(v):
    """numpy arrays as lists, all the way down: to compare with JSON."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_plain(x) for x in v]
    return v


def same(cli_json, mine, fields):
    for f in fields:
        assert isinstance(cli_json[f], (int, float)), f
        assert cli_json[f] == mine[f], f


def test_a_propulsion_point_at_a_thrust_and_at_a_throttle(itu):
    c = cli("propulsion", "--drive", str(DRIVE), "--thrust", "6.5N", "--airspeed", "65 ft/s",
            "--altitude", "1000 ft", "--capacity-used", "2Ah")
    p = itu.circuit(65 * tailless.units.FT_S, thrust_n=6.5, altitude_m=1000 * tailless.units.FT, capacity_used_ah=2.0)
    same(c, p, CIRCUIT)
    c = cli("propulsion", "--drive", str(DRIVE), "--throttle", "0.8", "--airspeed", "15",
            "--altitude", "1000 ft", "--capacity-used", "2Ah")
    p = itu.circuit(15.0, throttle=0.8, altitude_m=304.8, capacity_used_ah=2.0)
    same(c, p, CIRCUIT)


def test_the_vectorised_sweep_is_the_points_and_names_what_it_skips(itu):
    speeds = np.array([10.0, 15.0, 19.812, 25.0, 40.0])
    s = itu.circuit_sweep(speeds, throttle=0.8, altitude_m=304.8, capacity_used_ah=2.0)
    assert list(s.ok) == [True, True, True, True, False]
    for k, v in enumerate(speeds):
        if not s.ok[k]:
            # Skipped, and why: the point alone is refused with the same words.
            with pytest.raises(tailless.TaillessError) as e:
                itu.circuit(v, throttle=0.8, altitude_m=304.8, capacity_used_ah=2.0)
            assert s.skipped[0] == (k, str(e.value))
            assert np.isnan(s.thrust_n[k])
            continue
        p = itu.circuit(v, throttle=0.8, altitude_m=304.8, capacity_used_ah=2.0)
        for f in CIRCUIT[:-1]:
            assert s[f][k] == p[f], (k, f)
    t = itu.circuit_sweep(19.812, thrust_n=[4.0, 6.5, 1e6], altitude_m=304.8, capacity_used_ah=2.0)
    assert list(t.ok) == [True, True, False]
    assert np.isnan(t.thrust_n[2]) and t.skipped[0][0] == 2
    assert "propeller map" in t.skipped[0][1]
    c = cli("propulsion", "--drive", str(DRIVE), "--thrust", "6.5N", "--airspeed", "19.812",
            "--altitude", "1000 ft", "--capacity-used", "2Ah")
    assert t.pack_current_a[1] == c["pack_current_a"]


def test_the_itu_mission(itu):
    c = cli("mission", "--vehicle", str(BUNDLE), "--mission", str(MISSION))
    r = itu.fly(tailless.Mission(MISSION))
    same(c, r, ["total_time_s", "energy_wh", "min_cell_voltage_v", "max_pack_current_a", "time_to_climb_s", "steps"])
    assert [s.to_dict() for s in r.segments] == c["segments"]
    assert len(r.series.time_s) == r.steps and r.series.time_s[-1] == c["total_time_s"]
    # Stepped, it is the same flight.
    f = itu.start(MISSION)
    progress = list(f.run(chunk=7))
    assert progress[-1].finished and progress[-1].steps == r.steps
    assert f.result().total_time_s == r.total_time_s


def test_point_performance(itu):
    at = ["--vehicle", str(BUNDLE), "--altitude", "1000 ft", "--throttle", "0.8"]
    p = itu.performance(0.8, climb_speed_m_s=16.764, altitude_m=304.8)
    assert cli("performance", "stall", *at) == p.stall.to_dict()
    assert cli("performance", "max-speed", *at) == p.max_speed.to_dict()
    assert cli("performance", "climb", *at, "--airspeed", "55 ft/s") == p.climb.to_dict()
    assert cli("performance", "ceiling", *at) == p.ceiling.to_dict()
    assert cli("performance", "breguet", "--vehicle", str(BUNDLE), "--altitude", "1000 ft") == p.breguet.to_dict()


def test_the_thrust_curve_is_max_speeds(itu):
    c = cli("performance", "max-speed", "--vehicle", str(BUNDLE), "--altitude", "0", "--throttle", "0.9")
    speeds = [p["airspeed_m_s"] for p in c["curve"]]
    mine = itu.thrust_curve(speeds, throttle=0.9)
    assert [p.to_dict() for p in mine.curve] == c["curve"]


def test_the_headline_is_the_clis_sea_level_figures(itu):
    h = itu.headline()
    at = ["--vehicle", str(BUNDLE), "--altitude", "0", "--throttle", "1"]
    assert h.sea_level.stall_speed_m_s == cli("performance", "stall", *at)["stall_speed_m_s"]
    assert h.sea_level.max_speed_m_s == cli("performance", "max-speed", *at)["max_speed_m_s"]
    climb = cli("performance", "climb", *at, "--airspeed", str(h.sea_level.best_climb_speed_m_s))
    assert h.sea_level.max_rate_of_climb_m_s == climb["rate_of_climb_m_s"]
    # What a thrust stand shows: full throttle standing still, the pack full.
    still = cli("propulsion", "--drive", str(DRIVE), "--throttle", "1", "--airspeed", "0")
    for f in ["thrust_n", "pack_current_a", "prop_rpm"]:
        assert h.static_full_throttle[f] == still[f], f
    geometry = cli("geometry", str(AIRCRAFT))
    # The bundle holds the geometry in f32.
    for mine, theirs in [("aspect_ratio", "aspect_ratio"), ("span_m", "span_m"), ("reference_area_m2", "area_m2"), ("mac_m", "mac_m")]:
        assert h[mine] == pytest.approx(geometry[theirs], rel=1e-6), mine


def test_a_bundles_discharge_is_battery_curve():
    v = tailless.Vehicle(MOLICEL)
    c = cli("battery", "curve", "--cell", "molicel-p42a", "--current", "2A,8A", "--temperature", "5C", "--points", "20")
    mine = v.discharge([2.0, 8.0], temperature_k=278.15, points=20)
    assert len(mine) == 2
    for k in range(2):
        for f in ["capacity_ah", "voltage_v"]:
            assert list(mine[k][f]) == c["curves"][k][f], (k, f)
        for f in ["capacity_to_cutoff_ah", "energy_wh"]:
            assert mine[k][f] == c["curves"][k][f], (k, f)


def test_a_bundles_cell_and_a_cell_file():
    v = tailless.Vehicle(MOLICEL)
    assert v.headline().pack.cell_model == "ecm"
    c = cli("battery", "capacity", "--cell", "molicel-p42a", "--current", "2A,10A",
            "--temperature", "0C", "--from-soc", "60%")
    mine = v.charge_to_cutoff([2.0, 10.0], temperature_k=273.15, from_soc=0.6)
    assert [a.to_dict() for a in mine] == c["answers"]
    cell = tailless.Cell("molicel-p42a")
    assert cell.model == "ecm"
    assert [cell.charge_to_cutoff(i, temperature_k=273.15, from_soc=0.6).to_dict() for i in (2.0, 10.0)] == c["answers"]
    curve = cli("battery", "curve", "--cell", "molicel-p42a", "--current", "4.2A", "--points", "30")
    mine = cell.curve(4.2, points=30)
    for f in ["capacity_ah", "voltage_v"]:
        assert list(mine[f]) == curve["curves"][0][f], f
    for f in ["capacity_to_cutoff_ah", "energy_wh"]:
        assert mine[f] == curve["curves"][0][f], f


def test_a_tremblay_cells_voltage_is_its_curves():
    cell = tailless.Cell("lipo-enertech-2280", model="tremblay")
    assert cell.model == "tremblay"
    curve = cli("battery", "curve", "--cell", "lipo-enertech-2280", "--model", "tremblay", "--current", "2A",
                "--points", "12")["curves"][0]
    v = cell.voltage(curve["capacity_ah"], 2.0, 298.15)
    # The curve is the static cell's voltage at its points, to the bit.
    assert list(v) == curve["voltage_v"]
    assert np.isnan(cell.voltage(1e3, 2.0, 298.15)[0])


def test_a_propeller_map_from_its_geometry(tmp_path):
    c = cli("prop", "map", "--diameter", "10in", "--pitch", "6in", "--blades", "3", "--style", "apce",
            "--rpm", "3000..6000:1500", "--advance-ratio", "0..0.6:0.1", "-o", str(tmp_path / "map.csv"))
    m = tailless.propeller_map(10 * tailless.units.IN, 6 * tailless.units.IN, blades=3, style="apce",
                               rpm=[3000, 4500, 6000], advance_ratio=np.arange(0, 0.61, 0.1).round(1))
    d = m.to_dict()
    assert d.pop("csv") == (tmp_path / "map.csv").read_text()
    compared = 0
    for k in c:
        if k in d and k not in ("out", "wrote"):
            assert _plain(c[k]) == _plain(d[k]), k
            compared += 1
    assert compared >= 3


def test_the_readers_are_the_clis():
    geometry = cli("geometry", str(AIRCRAFT))
    mass = cli("mass", str(AIRCRAFT))
    ac = tailless.read_aircraft(AIRCRAFT)
    for k in ["area_m2", "span_m", "aspect_ratio", "mac_m", "c_point_x_m"]:
        assert ac.planform[k] == geometry[k], k
    assert ac.mass.mass_kg == mass["mass_kg"]
    assert list(ac.mass.cg_m) == mass["cg_m"]
    d = tailless.read_drive(DRIVE)
    h = tailless.Vehicle(ITU / "bundle.bin").headline()
    assert (d.series, d.parallel) == (h.pack.series, h.pack.parallel)
    assert d.propeller.diameter_m == h.drive.propeller_diameter_m
    assert d.motor.max_current_a == h.drive.motor_max_current_a


def test_a_study_case_is_the_explore_record(tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(f"""name = "two fields"
aircraft = "{AIRCRAFT}"
[sampling]
method = "factorial"
levels = 1
[avl]
chordwise = 6
spanwise = 12
[tables]
polars = "to_stall"
[propeller]
diameter = "12 in"
pitch = "8 in"
[[variable]]
path = "aircraft.wing.target_aspect_ratio"
name = "aspect_ratio"
range = [8.5, 10]
[[variable]]
path = "aircraft.wing.section[0].sweep"
name = "sweep"
range = [16, 20]
unit = "deg"
""")
    c = cli("explore", str(study), "-o", str(tmp_path / "cli"), "--cache", str(tmp_path / "cache"))
    import json

    records = [json.loads(line) for line in (tmp_path / "cli" / "records.jsonl").read_text().splitlines()]
    assert len(records) == 1 and records[0]["failure"] is None
    s = tailless.Study(study, tmp_path / "py", cache=tmp_path / "cache")
    assert [v.name for v in s.variables()] == ["aspect_ratio", "sweep"]
    at = [records[0]["inputs"][n] for n in ("aspect_ratio", "sweep")]
    r = s.evaluate(at)
    assert r.ok, r.failure
    assert r.responses.to_dict() == records[0]["responses"]
    assert r.inputs.to_dict() == records[0]["inputs"]
    assert c
    # A case the chain cannot finish is an answer with its stage, not an exception.
    bad = s.evaluate([at[0], 89.0])
    assert not bad.ok and bad.failure.stage
