use super::*;
use tailless_formats::propmap;

fn prop(name: &str) -> PathBuf {
    fixture(&format!("propellers/{name}"))
}

fn itu_drive() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tables/itu-tailless/drive.toml")
        .display()
        .to_string()
}

#[test]
fn uiuc_files_become_one_map_with_static_points() {
    let files: Vec<PathBuf> = std::fs::read_dir(fixture("propellers"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("apce_11x7")
        })
        .collect();
    let refs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    let m = propmap::read_uiuc(&refs).unwrap();
    assert!((m.diameter_m - 11.0 * 0.0254).abs() < 1e-12);
    let (map, cov) = m.to_map().unwrap();
    // 3003, 3998+3995, 4997+4997, 5988+6003 RPM: four sweeps; J from the static point 0
    // to 0.785, the smallest of the sweeps' last J.
    assert_eq!(cov.rpms.len(), 4);
    assert!(
        (cov.rpms[0] - 3003.0).abs() < 1.0 && (cov.rpms[3] - 5995.0).abs() < 10.0,
        "{:?}",
        cov.rpms
    );
    assert_eq!(cov.advance_ratio_axis.0, 0.0);
    assert!((cov.advance_ratio_axis.1 - 0.785).abs() < 1e-9);
    // Static CT at 3003 RPM between the static rows at 2822 and 3085 RPM... read off the map.
    let p = map.point(0.0, 3003.0, 1.225).unwrap();
    assert!(p.ct > 0.1 && p.ct < 0.11, "{}", p.ct);
}

#[test]
fn apc_per3_parses_drops_nan_rows_and_keeps_every_rpm() {
    let m = propmap::read_apc_per3(&prop("PER3_11x7E.dat")).unwrap();
    assert!(
        m.notes.iter().any(|n| n.contains("1 rows with -NaN")),
        "{:?}",
        m.notes
    );
    let first = &m.sweeps[0];
    assert_eq!(first.rpm, 1000.0);
    assert_eq!(first.points[0], (0.0, 0.1092, 0.0480));
    let (map, cov) = m.rpm_between(2000.0, 12_000.0).to_map().unwrap();
    assert_eq!(cov.rpms.first(), Some(&2000.0));
    assert_eq!(
        cov.rpms.last(),
        Some(&11_000.0),
        "PER3_11x7E has no 12000 block"
    );
    let (lo, hi) = map.rpm_range();
    assert_eq!((lo, hi), (2000.0, 11_000.0));
}

#[test]
fn malformed_propeller_files_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("PER3_10x5.dat");
    std::fs::write(&bad, "  10x5 (10x5.dat)\n\n PROP RPM = 1000\n\n 0.0 0.00 0.0 0.1 0.05 0.0 0.0 0.0\n 0.3 0.03 zero 0.1 0.05 0.0 0.0 0.0\n").unwrap();
    let e = format!("{:#}", propmap::read_apc_per3(&bad).unwrap_err());
    assert!(e.contains("PER3_10x5.dat:6"), "{e}");
    let grid = dir.path().join("grid.csv");
    std::fs::write(&grid, "airspeed_m_s,rpm,thrust_n\n0,3000,5\n").unwrap();
    let e = format!(
        "{:#}",
        propmap::read_csv_grid(&grid, Some(0.3), Some(1.225)).unwrap_err()
    );
    assert!(e.contains("grid.csv:1") && e.contains("torque_nm"), "{e}");
}

#[test]
fn csv_grid_converts_to_coefficients() {
    // CT 0.1, CP 0.04 at D = 0.3 m, ρ = 1.225: T = CT·ρ·n²·D⁴, Q = CP·ρ·n²·D⁵/(2π).
    let dir = tempfile::tempdir().unwrap();
    let grid = dir.path().join("grid.csv");
    let mut text = String::from("# a test grid\nairspeed_m_s,rpm,thrust_n,torque_nm\n");
    for rpm in [3000.0f64, 6000.0] {
        let n = rpm / 60.0;
        for v in [0.0, 5.0, 10.0] {
            let t = 0.1 * 1.225 * n * n * 0.3f64.powi(4);
            let q = 0.04 * 1.225 * n * n * 0.3f64.powi(5) / (2.0 * std::f64::consts::PI);
            text.push_str(&format!("{v},{rpm},{t},{q}\n"));
        }
    }
    std::fs::write(&grid, text).unwrap();
    let (map, cov) = propmap::read_csv_grid(&grid, Some(0.3), Some(1.225))
        .unwrap()
        .to_map()
        .unwrap();
    // J = V/(nD): 10 m/s at 3000 RPM is J = 0.667, at 6000 RPM 0.333: the common axis ends there.
    assert!((cov.advance_ratio_axis.1 - 10.0 / (100.0 * 0.3)).abs() < 1e-9);
    let p = map.point(2.0, 4500.0, 1.225).unwrap();
    assert!((p.ct - 0.1).abs() < 1e-5 && (p.cp - 0.04).abs() < 1e-5);
}

#[test]
fn propulsion_point_prints_every_stage() {
    let v = json(&[
        "propulsion",
        "--drive",
        &itu_drive(),
        "--thrust",
        "6.5N",
        "--airspeed",
        "65ft/s",
        "--altitude",
        "1000ft",
    ]);
    for key in [
        "pack_current_a",
        "pack_voltage_v",
        "cell_current_a",
        "esc_current_a",
        "esc_voltage_v",
        "throttle",
        "motor_current_a",
        "motor_voltage_v",
        "motor_rpm",
        "motor_torque_nm",
        "motor_efficiency",
        "esc_efficiency",
        "prop_rpm",
        "thrust_n",
        "shaft_power_w",
        "electrical_power_w",
    ] {
        assert!(v[key].is_number(), "{key} missing: {v}");
    }
    assert!(v["warnings"].is_array());
    assert!((f(&v, "thrust_n") - 6.5).abs() < 1e-3);
    assert!((f(&v, "airspeed_m_s") - 19.812).abs() < 1e-9);
    let t = f(&v, "throttle");
    assert!(t > 0.3 && t < 1.0, "{t}");
    // The same point by throttle gives the same thrust back.
    let back = json(&[
        "propulsion",
        "--drive",
        &itu_drive(),
        "--throttle",
        &t.to_string(),
        "--airspeed",
        "65ft/s",
        "--altitude",
        "1000ft",
    ]);
    assert!((f(&back, "thrust_n") - 6.5).abs() < 0.02, "{back}");
}

#[test]
fn propulsion_errors_say_what_is_infeasible() {
    let e = fails(&[
        "propulsion",
        "--drive",
        &itu_drive(),
        "--thrust",
        "200N",
        "--airspeed",
        "10",
    ]);
    assert!(e.contains("thrust") && e.contains("outside"), "{e}");
    let e = fails(&["propulsion", "--drive", &itu_drive(), "--airspeed", "10"]);
    assert!(e.contains("--thrust or --throttle"), "{e}");
    let e = fails(&["propulsion", "--thrust", "5"]);
    assert!(e.contains("--drive"), "{e}");
    let e = fails(&[
        "propulsion",
        "--drive",
        &itu_drive(),
        "--thrust",
        "5N",
        "--throttle",
        "0.5",
    ]);
    assert!(e.contains("cannot be used with"), "{e}");
}

#[test]
fn sweep_writes_csv_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, svg) = (dir.path().join("s.csv"), dir.path().join("s.svg"));
    let v = json(&[
        "propulsion",
        "sweep",
        "--drive",
        &itu_drive(),
        "--airspeed",
        "0..30:5",
        "--throttle",
        "1",
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len() + v["skipped"].as_array().unwrap().len(), 7);
    // Full-throttle thrust falls with airspeed.
    let thrust: Vec<f64> = points.iter().map(|p| f(p, "thrust_n")).collect();
    assert!(thrust.windows(2).all(|w| w[1] < w[0]), "{thrust:?}");
    assert_eq!(
        std::fs::read_to_string(csv).unwrap().lines().count(),
        points.len() + 1
    );
    let svg = std::fs::read_to_string(svg).unwrap();
    assert!(
        svg.contains("Thrust (N)") && svg.contains("Current (A)") && svg.contains("Efficiency")
    );
}
