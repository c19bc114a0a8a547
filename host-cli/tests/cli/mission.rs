use super::*;
use tailless_core::mission::{MissionSettings, NullRecorder, run};
use tailless_formats::{missionfile, vehicle::VehicleFile};

fn itu(file: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tables/itu-tailless")
        .join(file)
        .display()
        .to_string()
}

#[test]
fn the_itu_mission_prints_its_summary_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, svg) = (dir.path().join("m.csv"), dir.path().join("m.svg"));
    let v = json(&[
        "mission",
        "--vehicle",
        &itu("vehicle.toml"),
        "--mission",
        &itu("mission.toml"),
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    for key in [
        "total_time_s",
        "energy_wh",
        "min_cell_voltage_v",
        "max_pack_current_a",
    ] {
        assert!(v[key].is_number(), "{key}: {v}");
    }
    let segs = v["segments"].as_array().unwrap();
    let kinds: Vec<&str> = segs.iter().map(|s| s["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["launch", "climb", "loiter_until_discharged"]);
    for s in segs {
        for key in [
            "duration_s",
            "distance_m",
            "altitude_end_m",
            "capacity_used_end_ah",
        ] {
            assert!(s[key].is_number(), "{key}: {s}");
        }
        assert!(s["end_reason"].is_string());
    }
    assert!((f(&segs[1], "altitude_end_m") - 304.8).abs() < 0.05);
    // The analytic stand-in's endurance (README: 16 098 s); its loiter's balance is the
    // bundle's, checked in `the_itu_loiter_is_its_energy_balance`.
    assert!(
        (f(&v, "total_time_s") / 16_098.0 - 1.0).abs() < 1e-3,
        "{}",
        v["total_time_s"]
    );
    assert_eq!(
        std::fs::read_to_string(csv).unwrap().lines().count() as u64,
        v["steps"].as_u64().unwrap() + 1
    );
    let svg = std::fs::read_to_string(svg).unwrap();
    for label in [
        "Altitude (m)",
        "Airspeed (m/s)",
        "Cell voltage (V)",
        "Pack current (A)",
        "Capacity used (A·h)",
    ] {
        assert!(svg.contains(label), "{label}");
    }
    // Each panel marks the segments' starts; the voltage panel names the cutoff and the
    // loiter's stop, and draws the discharge's last steps (300 s apart, the last falling
    // 0.56 V) as the model's curve rather than straight lines.
    assert_eq!(svg.matches(">loiter_until_discharged</text>").count(), 5);
    assert!(svg.contains(">cutoff 2.75 V</text>"), "no cutoff line");
    assert!(svg.contains(">loiter ends at 1.05 × cutoff, 2.89 V</text>"));
    let voltage = svg.split("<path").nth(3).unwrap();
    let vertices = voltage.matches('L').count() as u64;
    let steps = v["steps"].as_u64().unwrap();
    assert!(
        vertices > steps + 100,
        "{vertices} vertices for {steps} steps"
    );
}

#[test]
fn itu_endurance_is_within_1e4_of_a_tiny_step_reference() {
    let v = VehicleFile::load(Path::new(&itu("vehicle.toml"))).unwrap();
    let m = missionfile::load(Path::new(&itu("mission.toml"))).unwrap();
    let default = run(&v.vehicle, &m, &mut NullRecorder).unwrap().total_time_s;
    let fine = m
        .with_settings(MissionSettings {
            level_step_s: 1.0,
            climb_step_s: 0.5,
            dynamic_step_s: 0.005,
            ..*m.settings()
        })
        .unwrap();
    let reference = run(&v.vehicle, &fine, &mut NullRecorder)
        .unwrap()
        .total_time_s;
    let rel = ((default - reference) / reference).abs();
    eprintln!("ITU endurance {default} s, reference {reference} s, relative {rel:.2e}");
    // RK4 at the default steps: 1.6e-5; explicit Euler would be about 2e-3.
    assert!(rel < 1e-4, "{default} s vs {reference} s: {rel:.2e}");
}

/// The ITU loiter on the committed bundle against a balance worked by hand from other
/// commands than the mission's:
/// - the drag at 65 ft/s and 1000 ft from bundle.json's headline fits (CD0 = a·Re^b and the
///   induced k1, k2): CL 0.418, Re 4.21e5, CD 0.0217, 3.86 N;
/// - the pack power for that thrust from `tailless propulsion`, half-way through the pack
///   (127.6 W);
/// - the pack energy from the climb's end down to 1.05 × cutoff at that current, Simpson on
///   the cell's static curve (588 W·h).
///
/// Energy over power is the loiter's time: 16 599 s against the mission's 16 588 s. The fits
/// stand for the tables the core reads and the power is taken at one charge, so 1 % is
/// the tolerance (0.07 % measured).
#[test]
fn the_itu_loiter_is_its_energy_balance() {
    let twin: Value =
        serde_json::from_str(&std::fs::read_to_string(itu("bundle.json")).unwrap()).unwrap();
    let (h, v) = (&twin["headline"], &twin["vehicle"]);
    let air = json(&["atmosphere", "--altitude", "1000ft"]);
    let (rho, nu, t_k) = (
        f(&air, "density_kg_m3"),
        f(&air, "kinematic_viscosity_m2_s"),
        f(&air, "temperature_k"),
    );
    let speed = 65.0 * 0.3048;
    let (area, mac) = (f(v, "reference_area_m2"), f(v, "mac_m"));
    let weight = f(v, "mass_kg") * 9.80665;
    let q = 0.5 * rho * speed * speed;
    let cl = weight / (q * area);
    let re = speed * mac / nu;
    let cd = f(h, "cd0_a") * re.powf(f(h, "cd0_b")) + f(h, "k1") * cl + f(h, "k2") * cl * cl;
    let drag = q * area * cd;
    assert!(
        (cl - 0.418).abs() < 1e-3 && (drag - 3.86).abs() < 0.01,
        "{cl} {drag}"
    );
    // The mission flies the bundle: an f64 core reads its own bundle, made from the same
    // vehicle, so the balance is checked on the default core only.
    if std::mem::size_of::<tailless_core::Real>() != 4 {
        return;
    }
    let m = json(&[
        "mission",
        "--vehicle",
        &itu("bundle.bin"),
        "--mission",
        &itu("mission.toml"),
    ]);
    let segs = m["segments"].as_array().unwrap();
    let loiter = &segs[2];
    let (q_start, q_end_mission) = (
        f(&segs[1], "capacity_used_end_ah"),
        f(loiter, "capacity_used_end_ah"),
    );
    let p = json(&[
        "propulsion",
        "--drive",
        &itu("drive.toml"),
        "--thrust",
        &format!("{drag}N"),
        "--airspeed",
        "65ft/s",
        "--altitude",
        "1000ft",
        "--capacity-used",
        &format!("{}Ah", 0.5 * (q_start + q_end_mission)),
    ]);
    let power_w = f(&p, "electrical_power_w");
    let cell_a = f(&p, "cell_current_a");
    let cell = tailless_formats::cellfile::CellFile::load("li-ion-8000-16c")
        .unwrap()
        .cell()
        .unwrap();
    use tailless_core::math::Scalar;
    let volts = |q_ah: f64| {
        cell.voltage_v(
            tailless_core::Real::of(q_ah),
            tailless_core::Real::of(cell_a),
            tailless_core::Real::of(t_k),
        )
        .unwrap()
        .to_f64()
    };
    let end_v = 1.05 * cell.cutoff_v().to_f64();
    let q_end = cell
        .capacity_to_voltage_ah(
            tailless_core::Real::of(end_v),
            tailless_core::Real::of(cell_a),
            tailless_core::Real::of(t_k),
        )
        .unwrap()
        .to_f64();
    // Per cell from the climb's end (4 in parallel), 20 cells: Simpson over 200 intervals.
    let (a, b, n) = (q_start / 4.0, q_end, 200);
    let step = (b - a) / f64::from(n);
    let sum: f64 = (0..=n)
        .map(|k| {
            let w = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * volts(a + step * f64::from(k))
        })
        .sum();
    let energy_wh = 20.0 * sum * step / 3.0;
    let balance_s = energy_wh * 3600.0 / power_w;
    let flown_s = f(loiter, "duration_s");
    assert!(
        (balance_s / flown_s - 1.0).abs() < 0.01,
        "loiter {flown_s} s, balance {balance_s} s ({energy_wh} W·h at {power_w} W)"
    );
    assert!((f(loiter, "energy_wh") / energy_wh - 1.0).abs() < 0.01);
}

#[test]
fn mission_file_errors_name_segment_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.toml");
    std::fs::write(
        &m,
        "[[segment]]\nkind = \"climb\"\nto_altitude = \"1000 furlongs\"\nspeed = 15\n",
    )
    .unwrap();
    let e = fails(&[
        "mission",
        "--vehicle",
        &itu("vehicle.toml"),
        "--mission",
        m.to_str().unwrap(),
    ]);
    assert!(
        e.contains("segment 0 (climb)") && e.contains("to_altitude") && e.contains("furlongs"),
        "{e}"
    );
    std::fs::write(&m, "[[segment]]\nkind = \"hover\"\n").unwrap();
    let e = fails(&[
        "mission",
        "--vehicle",
        &itu("vehicle.toml"),
        "--mission",
        m.to_str().unwrap(),
    ]);
    assert!(e.contains("hover") && e.contains("loiter"), "{e}");
    std::fs::write(&m, "[[segment]]\nkind = \"loiter\"\nduration = \"1 min\"\nspeed = 20\n[[segment]]\nkind = \"cruise\"\ndistance = \"1 km\"\nspeed = 20\nstart_altitude = \"100 m\"\n").unwrap();
    let e = fails(&[
        "mission",
        "--vehicle",
        &itu("vehicle.toml"),
        "--mission",
        m.to_str().unwrap(),
    ]);
    assert!(
        e.contains(
            "segment 1 (cruise), 1 min 00 s (60 s) and 1.2 km into the mission: starts at 100 m"
        ),
        "{e}"
    );
}

#[test]
fn performance_commands() {
    let veh = itu("vehicle.toml");
    let stall = json(&["performance", "stall", "--vehicle", &veh]);
    // √(2·7.573·9.80665/(1.225·0.7605·0.85)) = 13.70 m/s.
    assert!(
        (f(&stall, "stall_speed_m_s") - 13.70).abs() < 0.01,
        "{stall}"
    );
    // The stand-in's polar by hand (vehicle.toml: CD0 = 0.198·Re^−0.2, k2 = 0.04555,
    // S 0.7605 m², MAC 0.30823 m, 7.573 kg), in the air `tailless atmosphere` gives.
    let weight = 7.573 * 9.80665;
    let drag = |altitude: &str, speed: f64, lift: f64| {
        let air = json(&["atmosphere", "--altitude", altitude]);
        let q = 0.5 * f(&air, "density_kg_m3") * speed * speed;
        let re = speed * 0.30823 / f(&air, "kinematic_viscosity_m2_s");
        let cl = lift / (q * 0.7605);
        q * 0.7605 * (0.198 * re.powf(-0.2) + 0.04555 * cl * cl)
    };
    let thrust = |altitude: &str, speed: f64, throttle: &str| {
        let p = json(&[
            "propulsion",
            "--drive",
            &itu("drive.toml"),
            "--throttle",
            throttle,
            "--airspeed",
            &format!("{speed}m/s"),
            "--altitude",
            altitude,
        ]);
        f(&p, "thrust_n")
    };
    // Maximum speed: full-throttle thrust from the drive meets the hand-worked drag there.
    let max = json(&[
        "performance",
        "max-speed",
        "--vehicle",
        &veh,
        "--altitude",
        "1000ft",
    ]);
    let v_max = f(&max, "max_speed_m_s");
    let (t, d) = (thrust("1000ft", v_max, "1"), drag("1000ft", v_max, weight));
    assert!(
        (t / d - 1.0).abs() < 2e-3,
        "{v_max} m/s: thrust {t} N, drag {d} N"
    );
    // Climb at 55 ft/s, 0.8 throttle: the drive's thrust, the drag at the lift the
    // climb angle leaves, and both force balances; the rate is V·sin γ.
    let climb = json(&[
        "performance",
        "climb",
        "--vehicle",
        &veh,
        "--airspeed",
        "55ft/s",
        "--throttle",
        "0.8",
    ]);
    let (v, gamma) = (55.0 * 0.3048, f(&climb, "gamma_deg").to_radians());
    let t = thrust("0", v, "0.8");
    assert!(
        (t / f(&climb, "thrust_n") - 1.0).abs() < 1e-4,
        "{t} {climb}"
    );
    // The two balances, rotated onto the flight path: L = W cos γ and T − D = W sin γ.
    let d = drag("0", v, weight * gamma.cos());
    assert!(
        ((t - d) - weight * gamma.sin()).abs() < 2e-3 * weight,
        "T − D {} N against W sin γ {} N",
        t - d,
        weight * gamma.sin()
    );
    assert!((f(&climb, "rate_of_climb_m_s") - v * gamma.sin()).abs() < 1e-6);
    // Ceiling: at the altitude found, the best climb (at the minimum-power speed) is the
    // 100 ft/min that defines it.
    let ceiling = json(&[
        "performance",
        "ceiling",
        "--vehicle",
        &veh,
        "--throttle",
        "0.7",
    ]);
    let h = f(&ceiling, "ceiling_m");
    let at = json(&[
        "performance",
        "climb",
        "--vehicle",
        &veh,
        "--throttle",
        "0.7",
        "--altitude",
        &format!("{h}m"),
    ]);
    assert!(
        (f(&at, "rate_of_climb_m_s") - 0.508).abs() < 0.01,
        "{h} m: {at}"
    );
    let b = json(&[
        "performance",
        "breguet",
        "--vehicle",
        &veh,
        "--altitude",
        "1000ft",
    ]);
    assert!((f(&b, "endurance_optimal_battery_fraction") - 2.0 / 3.0).abs() < 1e-6);
    // Breguet's endurance by hand at its own speed, with the specific energy and battery
    // mass it reports: CL and CD from the polar above, η = T·V over the pack power the
    // drive draws there, 0.8 of the energy usable (the command's default).
    let vb = f(&b, "endurance_speed_m_s");
    let rho = f(
        &json(&["atmosphere", "--altitude", "1000ft"]),
        "density_kg_m3",
    );
    let q = 0.5 * rho * vb * vb;
    let (cl, d) = (weight / (q * 0.7605), drag("1000ft", vb, weight));
    let p = json(&[
        "propulsion",
        "--drive",
        &itu("drive.toml"),
        "--thrust",
        &format!("{d}N"),
        "--airspeed",
        &format!("{vb}m/s"),
        "--altitude",
        "1000ft",
    ]);
    let eta = d * vb / f(&p, "electrical_power_w");
    let esp = f(&b, "specific_energy_wh_per_kg") * 3600.0;
    let wb = f(&b, "battery_mass_kg") * 9.80665;
    let hand = 0.8 * esp * eta / 9.80665 * (rho * 0.7605 / 2.0).sqrt() * cl.powf(1.5)
        / (d / (q * 0.7605))
        * wb
        / weight.powf(1.5);
    assert!(
        (f(&b, "endurance_s") / hand - 1.0).abs() < 2e-3,
        "{} s against {hand} s by hand (η {eta})",
        b["endurance_s"]
    );
}

/// `reserve = "20 %"` on the ITU loiter: it ends on the reserve, with 80 % of the pack's
/// 32 A·h used; out of range, the error names the segment, the field and the range.
#[test]
fn a_landing_reserve_in_the_mission_file() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.toml");
    let text = std::fs::read_to_string(itu("mission.toml")).unwrap();
    let with = |reserve: &str| {
        let t = text.replace(
            "cutoff_multiple = 1.05",
            &format!("cutoff_multiple = 1.05\nreserve = {reserve}"),
        );
        std::fs::write(&m, t).unwrap();
    };
    with("\"20 %\"");
    // The vehicle file, not the bundle: an f64 core refuses the f32 bundle.
    let args = [
        "mission",
        "--vehicle",
        &itu("vehicle.toml"),
        "--mission",
        m.to_str().unwrap(),
    ];
    let out = json(&args);
    let loiter = &out["segments"][2];
    assert_eq!(loiter["end_reason"], "reserve", "{loiter}");
    let used = loiter["capacity_used_end_ah"].as_f64().unwrap();
    assert!((used - 0.8 * 32.0).abs() < 1e-3, "{used}");
    with("0.96");
    let e = fails(&args);
    assert!(
        e.contains("loiter_until_discharged") && e.contains("reserve") && e.contains("0.95"),
        "{e}"
    );
}

#[test]
fn a_vehicle_bundle_flies_the_same_mission() {
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("itu.bin");
    let b = json(&[
        "bundle",
        "--vehicle",
        &itu("vehicle.toml"),
        "-o",
        bin.to_str().unwrap(),
    ]);
    assert_eq!(b["kind"], 3);
    assert_eq!(
        b["bytes"].as_u64().unwrap() as usize,
        std::fs::metadata(&bin).unwrap().len() as usize
    );
    let from_toml = json(&[
        "mission",
        "--vehicle",
        &itu("vehicle.toml"),
        "--mission",
        &itu("mission.toml"),
    ]);
    let from_bundle = json(&[
        "mission",
        "--vehicle",
        bin.to_str().unwrap(),
        "--mission",
        &itu("mission.toml"),
    ]);
    assert_eq!(from_toml["total_time_s"], from_bundle["total_time_s"]);
    let mut bytes = std::fs::read(&bin).unwrap();
    bytes[40] ^= 1;
    std::fs::write(&bin, bytes).unwrap();
    let e = fails(&[
        "mission",
        "--vehicle",
        bin.to_str().unwrap(),
        "--mission",
        &itu("mission.toml"),
    ]);
    assert!(e.contains("corrupt"), "{e}");
}

#[test]
fn a_zero_dynamic_step_is_refused_and_a_tiny_one_runs_to_the_end() {
    let dir = tempfile::tempdir().unwrap();
    let file = |step: &str| {
        let p = dir.path().join(format!("m{step}.toml"));
        std::fs::write(
            &p,
            format!(
                "[settings]\ndynamic_step_s = {step}\n\n[[segment]]\nkind = \"loiter\"\nspeed = \"65 ft/s\"\nduration = \"2 h\"\n\n[[segment]]\nkind = \"landing\"\n"
            ),
        )
        .unwrap();
        p
    };
    let zero = file("0");
    let e = fails(&[
        "mission",
        "--vehicle",
        &itu("vehicle.toml"),
        "--mission",
        zero.to_str().unwrap(),
    ]);
    assert!(
        e.contains("dynamic_step_s") && e.contains("outside [0.0001, 1]"),
        "{e}"
    );
    // 1e-4 s after a 2 h loiter: a clock summed in f32 stops there; this one lands.
    let started = std::time::Instant::now();
    let landing = |step: &str| {
        let tiny = file(step);
        let v = json(&[
            "mission",
            "--vehicle",
            &itu("vehicle.toml"),
            "--mission",
            tiny.to_str().unwrap(),
        ]);
        let s = &v["segments"][1];
        (f(s, "duration_s"), f(s, "distance_m"))
    };
    let (t, x) = landing("1e-4");
    let (t0, x0) = landing("0.05");
    assert!(started.elapsed().as_secs() < 30);
    assert!(
        (t / t0 - 1.0).abs() < 0.01 && (x / x0 - 1.0).abs() < 0.01,
        "{t} s {x} m vs {t0} s {x0} m"
    );
    assert!(t > 3.0, "{t}");
}

/// The ITU vehicle flying a full-throttle climb to 300 m and a 20 min loiter, its drive
/// given `dynamics` (a `[battery.dynamics]` table, or nothing); the profile's CSV rows
/// as name → value maps.
fn climb_and_loiter_profile(dynamics: &str) -> Vec<std::collections::HashMap<String, f64>> {
    let dir = tempfile::tempdir().unwrap();
    for file in ["vehicle.toml", "prop_12x8_map.csv"] {
        std::fs::copy(itu(file), dir.path().join(file)).unwrap();
    }
    let drive = std::fs::read_to_string(itu("drive.toml"))
        .unwrap()
        .replacen("parallel = 4\n", &format!("parallel = 4\n{dynamics}\n"), 1);
    std::fs::write(dir.path().join("drive.toml"), drive).unwrap();
    let mission = dir.path().join("mission.toml");
    std::fs::write(
        &mission,
        "[settings]\nlevel_step_s = 10\nclimb_step_s = 5\n\n[[segment]]\nkind = \"climb\"\nto_altitude = \"300 m\"\nspeed = \"15 m/s\"\nthrottle = 1.0\n\n[[segment]]\nkind = \"loiter\"\nduration = \"20 min\"\nspeed = \"65 ft/s\"\n",
    )
    .unwrap();
    let csv = dir.path().join("m.csv");
    json(&[
        "mission",
        "--vehicle",
        dir.path().join("vehicle.toml").to_str().unwrap(),
        "--mission",
        mission.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            names
                .iter()
                .cloned()
                .zip(l.split(',').map(|x| x.parse::<f64>().unwrap()))
                .collect()
        })
        .collect()
}

#[test]
fn a_cell_with_dynamics_sags_in_the_climb_and_recovers_in_the_loiter() {
    let rc = "[battery.dynamics]\nrc_ohm = [0.01, 0.0]\nrc_tau_s = [60.0, 0.0]\nheat_capacity_j_per_k = 180.0\nthermal_resistance_k_per_w = 6.0";
    let dynamic = climb_and_loiter_profile(rc);
    let stat = climb_and_loiter_profile("");
    let loiter = |rows: &[std::collections::HashMap<String, f64>]| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r["segment"] == 1.0)
            .map(|r| (r["time_s"], r["cell_voltage_v"]))
            .collect()
    };
    // Static cells: only the charge used moves the voltage, down.
    assert!(!stat[0].contains_key("rc1_v"));
    for w in loiter(&stat).windows(2) {
        assert!(w[1].1 <= w[0].1 + 1e-5, "{w:?}");
    }
    // The branch holds ≈ 10 mΩ × 7 A a cell at the climb's end and gives most of it
    // back in the loiter's first two minutes; the static curve falls 8 mV meanwhile.
    let climb_end = dynamic.iter().rfind(|r| r["segment"] == 0.0).unwrap();
    assert!(climb_end["rc1_v"] > 0.05, "{}", climb_end["rc1_v"]);
    let l = loiter(&dynamic);
    let after = l.iter().find(|p| p.0 >= l[0].0 + 120.0).unwrap();
    assert!(after.1 - l[0].1 > 0.02, "recovered {} V", after.1 - l[0].1);
    // The climb's losses warm the cells above the 15 °C they started at.
    assert!(
        climb_end["cell_temperature_c"] > 15.1,
        "{}",
        climb_end["cell_temperature_c"]
    );
}

/// The ITU vehicle's files in a fresh directory, its drive's cell replaced by `battery`
/// lines.
fn itu_with_battery(battery: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for file in ["vehicle.toml", "prop_12x8_map.csv", "mission.toml"] {
        std::fs::copy(itu(file), dir.path().join(file)).unwrap();
    }
    let drive = std::fs::read_to_string(itu("drive.toml"))
        .unwrap()
        .replacen("cell = \"li-ion-8000-16c\"\n", battery, 1);
    std::fs::write(dir.path().join("drive.toml"), drive).unwrap();
    dir
}

#[test]
fn a_drive_on_a_tabulated_cell_flies_it_and_its_bundle_carries_it() {
    // The Molicel P42A preset has [ecm] tables beside its Tremblay [params]: a drive
    // flies the tables unless it asks for Tremblay, says so, and the bundle carries them.
    let fly = |battery: &str| {
        let dir = itu_with_battery(battery);
        let p = |f: &str| dir.path().join(f).display().to_string();
        let point = json(&[
            "propulsion",
            "--drive",
            &p("drive.toml"),
            "--throttle",
            "0.8",
            "--airspeed",
            "15",
            "--altitude",
            "1000 ft",
            "--capacity-used",
            "2Ah",
        ]);
        let b = json(&["bundle", "--vehicle", &p("vehicle.toml"), "-o", &p("v.bin")]);
        let from_bundle = json(&[
            "mission",
            "--vehicle",
            &p("v.bin"),
            "--mission",
            &p("mission.toml"),
        ]);
        let csv = dir.path().join("m.csv");
        let from_toml = json(&[
            "mission",
            "--vehicle",
            &p("vehicle.toml"),
            "--mission",
            &p("mission.toml"),
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert_eq!(from_toml["total_time_s"], from_bundle["total_time_s"]);
        let header = std::fs::read_to_string(csv)
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .to_string();
        (point, b["bytes"].as_u64().unwrap(), from_toml, header)
    };
    let (point, bytes, table, header) = fly("cell = \"molicel-p42a\"\n");
    let (point_t, bytes_t, tremblay, header_t) =
        fly("cell = \"molicel-p42a\"\nmodel = \"tremblay\"\n");
    assert_eq!(point["cell_model"], "ecm");
    assert_eq!(point_t["cell_model"], "tremblay");
    // 315 scalars and two counts more in the bundle.
    assert_eq!(
        bytes - bytes_t,
        315 * core::mem::size_of::<tailless_core::Real>() as u64 + 2
    );
    assert!(
        header.ends_with(",hysteresis_v,rc1_v,rc2_v,cell_temperature_c"),
        "{header}"
    );
    assert!(!header_t.contains("rc1_v"), "{header_t}");
    // Two models of one cell: the same flight within a few per cent, not to the second.
    let (a, b) = (f(&table, "total_time_s"), f(&tremblay, "total_time_s"));
    assert!(
        (a - b).abs() > 10.0 && (a / b - 1.0).abs() < 0.1,
        "{a} vs {b}"
    );
    assert!(f(&point, "pack_voltage_v") != f(&point_t, "pack_voltage_v"));
    // A drive that asks for tables its cell does not have is told which.
    let dir = itu_with_battery("cell = \"li-ion-8000-16c\"\nmodel = \"ecm\"\n");
    let e = fails(&[
        "mission",
        "--vehicle",
        dir.path().join("vehicle.toml").to_str().unwrap(),
        "--mission",
        dir.path().join("mission.toml").to_str().unwrap(),
    ]);
    assert!(e.contains("no [ecm] tables"), "{e}");
}
