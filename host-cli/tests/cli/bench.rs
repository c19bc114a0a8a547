//! `tailless drive check` on the Tyto runs of the 16×5.4 propeller (issue 17).
use super::*;

/// `drive check` of the U7's datasheet drive on its own run, with `extra` arguments.
fn u7(extra: &[&str]) -> Value {
    let bench = fixture("bench/tyto_16x5.4/T-motor_16x54_static_T-motor_U7_490kv.csv");
    let drive = fixture("bench/u7_490_drive.toml");
    let args = [
        "drive",
        "check",
        "--drive",
        drive.to_str().unwrap(),
        "--bench",
        bench.to_str().unwrap(),
    ];
    json(&[&args[..], extra].concat())
}

fn run(endpoints: &str, out: &Path) -> Value {
    let (csv, svg) = (out.join("u7.csv"), out.join("u7.svg"));
    u7(&[
        "--esc-endpoints",
        endpoints,
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ])
}

/// The U7 490 kV's datasheet motor and the propeller fitted on the other five motors'
/// runs, against the U7's own run, at each step's measured bus voltage. With the ESC's
/// end points taken as 1000/2000 µs the model runs 23 % fast: this ESC starts the motor
/// near 1080 µs and is at full duty by 1950 µs (read off the run's own RPM against
/// Kv·V). There the residuals are 4.8 % (RPM), 5.6 % (thrust), 6.9 % (current).
#[test]
fn the_u7_against_its_own_run() {
    let out = tempfile::tempdir().unwrap();
    let r = run("1000,2000", out.path());
    let rpm = &r["residuals"]["rpm"];
    assert!(f(rpm, "bias_pct") > 15.0, "{rpm}");
    let r = run("1080,1950", out.path());
    let res = &r["residuals"];
    for (q, bound) in [("rpm", 6.0), ("thrust_n", 8.0), ("current_a", 9.0)] {
        assert!(f(&res[q], "mean_abs_pct") < bound, "{q}: {}", res[q]);
    }
    assert_eq!(r["thesis_table4"][1]["thesis_pct"], 31.5);
    let csv = std::fs::read_to_string(out.path().join("u7.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("throttle,bus_voltage_v,measured_rpm,predicted_rpm,"));
    assert_eq!(csv.lines().count(), 1 + 13);
    let svg = std::fs::read_to_string(out.path().join("u7.svg")).unwrap();
    assert!(svg.contains("Thrust: measured") && svg.contains("U7_490kv, model"));
}

/// The ESC fitted on the run through the datasheet motor (its duty `Vm/V` and
/// efficiency `Vm·Im/(V·I)` from the measured speed and torque): end points 1068 … 2020
/// µs, Gong's law in duty and current; RPM then within 1.1 %, current 5.6 %.
#[test]
fn the_esc_fitted_through_the_motor() {
    let r = u7(&["--esc-endpoints", "fit", "--esc-efficiency", "fit"]);
    let file = &r["files"][0];
    let ends = file["esc_endpoints_us"].as_array().unwrap();
    let (lo, hi) = (ends[0].as_f64().unwrap(), ends[1].as_f64().unwrap());
    assert!(
        (lo - 1068.0).abs() < 10.0 && (hi - 2020.0).abs() < 20.0,
        "{lo} {hi}"
    );
    assert!(f(&file["esc_fit"], "duty_rms") < 0.01, "{file}");
    assert!(f(&file["esc_efficiency_fit"], "rms") < 0.02, "{file}");
    let res = &r["residuals"];
    for (q, bound) in [("rpm", 2.0), ("thrust_n", 7.0), ("current_a", 7.0)] {
        assert!(f(&res[q], "mean_abs_pct") < bound, "{q}: {}", res[q]);
    }
}

#[test]
fn bad_bench_input_says_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("b.csv");
    std::fs::write(
        &bad,
        "throttle_us,rpm,thrust_lbs,voltage_v,current_a\n1500,3000,1,12,3\n",
    )
    .unwrap();
    let drive = fixture("bench/u7_490_drive.toml");
    let e = fails(&[
        "drive",
        "check",
        "--drive",
        drive.to_str().unwrap(),
        "--bench",
        bad.to_str().unwrap(),
    ]);
    assert!(e.contains("thrust_lbs") && e.contains("lbf"), "{e}");
    let good = fixture("bench/tyto_16x5.4/T-motor_16x54_static_T-motor_U7_490kv.csv");
    let e = fails(&[
        "drive",
        "check",
        "--drive",
        drive.to_str().unwrap(),
        "--bench",
        good.to_str().unwrap(),
        "--esc-endpoints",
        "2000,1000",
    ]);
    assert!(
        e.contains("--esc-endpoints") && e.contains("LOW below HIGH"),
        "{e}"
    );
}

const U5: &str = "bench/tyto_16x5.4/T-motor_16x54_static_T-motor_U5_KV400.csv";
const U7: &str = "bench/tyto_16x5.4/T-motor_16x54_static_T-motor_U7_490kv.csv";

fn motor_fit(bench: &str, extra: &[&str]) -> Value {
    let b = fixture(bench);
    json(&[&["motor", "fit", "--bench", b.to_str().unwrap()][..], extra].concat())
}

fn check_with(drive: &str, bench: &str, motor: &Path, rows: &str) -> Value {
    let (d, b) = (fixture(drive), fixture(bench));
    json(&[
        "drive",
        "check",
        "--drive",
        d.to_str().unwrap(),
        "--bench",
        b.to_str().unwrap(),
        "--motor",
        motor.to_str().unwrap(),
        "--rows",
        rows,
    ])
}

fn within(r: &Value, bounds: [(&str, f64); 3]) {
    let res = &r["residuals"];
    for (q, bound) in bounds {
        assert!(f(&res[q], "mean_abs_pct") < bound, "{q}: {}", res[q]);
    }
}

/// The U5 400 kV fitted on its odd steps (Kv given, ESC end points and a constant
/// efficiency fitted with R and I0) and checked on its even ones, the propeller from the
/// other five motors' runs: 0.8 % RPM, 3.6 % thrust, 4.0 % current.
#[test]
fn a_motor_fitted_on_half_its_steps_predicts_the_other_half() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("u5.toml");
    let r = motor_fit(
        U5,
        &["--kv", "400", "--rows", "odd", "-o", out.to_str().unwrap()],
    );
    assert_eq!(r["fit"]["steps"], 6, "{r}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("[motor]") && text.contains("throttle_endpoints_us") && text.contains("(1σ)"),
        "{text}"
    );
    // The format, every line of it (values to 7 figures: the fit is deterministic).
    let path_line = text.lines().next().unwrap().to_string();
    insta::assert_snapshot!(text.replacen(
        &path_line,
        "# Fitted by `tailless motor fit` to <U5 run>",
        1
    ));
    let c = check_with("bench/u5_400_drive.toml", U5, &out, "even");
    assert_eq!(c["files"][0]["steps"], 8, "{c}");
    within(&c, [("rpm", 1.5), ("thrust_n", 4.5), ("current_a", 5.0)]);
}

/// The U7's datasheet motor with the ESC (end points and efficiency) fitted on another
/// run, the U5's: 4.8 % RPM, 6.5 % thrust, 6.6 % current against the U7's own run —
/// within the 10 / 15 / 12 %, with nothing fitted on the U7's steps.
#[test]
fn a_datasheet_motor_with_the_esc_from_another_run() {
    let dir = tempfile::tempdir().unwrap();
    let esc = dir.path().join("u5_esc.toml");
    motor_fit(
        U5,
        &["--kv", "400", "--first-order", "-o", esc.to_str().unwrap()],
    );
    let fitted = std::fs::read_to_string(&esc).unwrap();
    let drive = std::fs::read_to_string(fixture("bench/u7_490_drive.toml")).unwrap();
    let motor = &drive[drive.find("[motor]").unwrap()..drive.find("[esc]").unwrap()];
    let u7 = dir.path().join("u7.toml");
    std::fs::write(
        &u7,
        format!("{motor}\n{}", &fitted[fitted.find("[esc]").unwrap()..]),
    )
    .unwrap();
    let c = check_with("bench/u7_490_drive.toml", U7, &u7, "all");
    within(&c, [("rpm", 6.0), ("thrust_n", 8.0), ("current_a", 8.0)]);
}

#[test]
fn a_motor_fit_needs_the_kv_or_the_esc_end_points() {
    let b = fixture(U7);
    let e = fails(&["motor", "fit", "--bench", b.to_str().unwrap()]);
    assert!(e.contains("--kv") && e.contains("--esc-endpoints"), "{e}");
    let e = fails(&["motor", "fit", "--bench", b.to_str().unwrap(), "--kv=-3"]);
    assert!(e.contains("--kv") && e.contains("1 .. 100000"), "{e}");
}
