"""Each reader round-trips: what it read, written back through its format (or read
another way), reads the same; and it agrees with an independent reading of the file."""

import csv
import math

import numpy as np
import pytest

import tailless
from conftest import DRIVE, ITU, MISSION, ROOT

BENCH = ROOT / "host-cli" / "tests" / "fixtures" / "bench" / "tyto_16x5.4" / "T-motor_16x54_static_T-motor_U5_KV400.csv"
ULOG = ROOT / "host-cli" / "tests" / "fixtures" / "logs" / "px4_multicopter_esc_status.ulg"
DATAFLASH = ROOT / "host-cli" / "tests" / "fixtures" / "logs" / "ardupilot_copter_first_1MiB.bin"


def plain(v):
    """numpy arrays as lists, all the way down."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, dict):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [plain(x) for x in v]
    return v


def test_a_mission_file_through_its_bundle_and_its_text():
    m = tailless.Mission(MISSION)
    spec = tailless.read_mission(MISSION).to_dict()
    assert plain(m.to_dict()) == plain(spec)
    back = tailless.Mission.from_bundle(m.bundle())
    assert back.bundle() == m.bundle() and plain(back.to_dict()) == plain(spec)
    text = tailless.Mission.from_text(MISSION.read_text(), str(MISSION))
    assert text.bundle() == m.bundle()
    assert m.segments == len(spec["segments"]) == 3


def test_a_cell_file_through_its_toml():
    for name in tailless.Cell.builtins():
        c = tailless.Cell(name)
        again = tailless.Cell.from_text(c.to_toml(), name)
        assert plain(again.file().to_dict()) == plain(c.file().to_dict()), name
        q = np.linspace(0.0, 1.0, 5)
        assert np.array_equal(again.voltage(q, 1.0), c.voltage(q, 1.0), equal_nan=True), name


def test_a_bench_run_is_its_csv():
    b = tailless.read_bench(BENCH)
    with open(BENCH, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert b.format == "tyto" and b.throttle_unit == "microseconds"
    # Every data row read; the idle one (no rotation) left out, and counted.
    assert b.counts.data_rows == len(rows)
    assert len(b.rows) == len(rows) - b.counts.idle_rows
    by_time = {round(float(r["Time (s)"]), 6): r for r in rows}
    for r in b.rows:
        raw = by_time[round(r.time_s, 6)]
        assert math.isclose(r.thrust_n, float(raw["Thrust (kgf)"]) * 9.80665, rel_tol=1e-12)
        assert math.isclose(r.rpm, float(raw["Rotation speed (rpm)"]), rel_tol=1e-12)
        assert math.isclose(r.current_a, float(raw["Current (A)"]), rel_tol=1e-12)


@pytest.mark.parametrize("log", [ULOG, DATAFLASH])
def test_a_flight_log_from_its_path_and_its_bytes(log, tmp_path):
    a = tailless.read_flight_log(log)
    copy = tmp_path / log.name
    copy.write_bytes(log.read_bytes())
    b = tailless.read_flight_log(copy)
    assert a.autopilot == b.autopilot
    for k in ["time_s", "voltage_v", "current_a"]:
        assert np.array_equal(a[k], b[k])
    assert len(a.time_s) > 10 and np.all(np.diff(a.time_s) > 0)
    assert np.all(a.voltage_v > 0)


def test_a_drive_file_is_the_bundle_built_from_it():
    d = tailless.read_drive(DRIVE)
    h = tailless.Vehicle(ITU / "bundle.bin").headline()
    assert d.cell == "li-ion-8000-16c"
    assert (d.series, d.parallel, d.drives) == (h.pack.series, h.pack.parallel, h.drive.drives)
    assert d.propeller.diameter_m == h.drive.propeller_diameter_m
    assert list(d.propeller.rpm_range) == list(h.drive.propeller_rpm_range)
    assert d.motor.max_current_a == h.drive.motor_max_current_a
    assert d.esc.max_current_a == h.drive.esc_max_current_a
