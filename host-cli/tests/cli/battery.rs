use super::*;

fn fix(name: &str) -> String {
    fixture(&format!("battery/{name}")).display().to_string()
}

#[test]
fn default_curve_runs_and_writes_csv_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("c.csv");
    let svg = dir.path().join("c.svg");
    let v = json(&[
        "battery",
        "curve",
        "--current",
        "1C,2C",
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let q = v["capacity_ah"].as_array().unwrap();
    let u = v["voltage_v"].as_array().unwrap();
    assert_eq!((q.len(), u.len()), (101, 101));
    assert_eq!(v["curves"].as_array().unwrap().len(), 2);
    // The last point is the cutoff; energy is about capacity × mean voltage.
    assert!((u[100].as_f64().unwrap() - 3.0).abs() < 2e-3);
    let (cap, e) = (f(&v, "capacity_to_cutoff_ah"), f(&v, "energy_wh"));
    assert!(
        cap > 2.2 && cap < 2.4 && e / cap > 3.5 && e / cap < 3.8,
        "{cap} {e}"
    );
    // Higher current, less capacity.
    assert!(f(&v["curves"][1], "capacity_to_cutoff_ah") < cap);
    let csv = std::fs::read_to_string(csv).unwrap();
    assert!(csv.starts_with("current_a,capacity_ah,voltage_v\n") && csv.lines().count() == 203);
    let svg = std::fs::read_to_string(svg).unwrap();
    assert!(
        svg.contains("Capacity used (A·h)")
            && svg.contains("Cell voltage (V)")
            && svg.contains("2.00C")
    );
}

#[test]
fn soc_inverts_the_curve() {
    let v = json(&[
        "battery",
        "curve",
        "--cell",
        "molicel-p42a",
        "--model",
        "tremblay",
        "--current",
        "4.2A",
    ]);
    let (q, u) = (
        v["capacity_ah"][40].as_f64().unwrap(),
        v["voltage_v"][40].as_f64().unwrap(),
    );
    let s = json(&[
        "battery",
        "soc",
        "--cell",
        "molicel-p42a",
        "--model",
        "tremblay",
        "--voltage",
        &u.to_string(),
        "--current",
        "4.2",
    ]);
    assert!((f(&s, "capacity_used_ah") - q).abs() < 2e-3, "{s} vs {q}");
    assert_eq!(s["saturation"], "none");
    assert_eq!(s["model"], "tremblay");
    // The cell's tables (its [ecm], the default): their curve, stepped from rest, inverted
    // with the branches settled at the current, past the first minutes of the discharge.
    let c = json(&[
        "battery",
        "curve",
        "--cell",
        "molicel-p42a",
        "--current",
        "2.5A",
    ]);
    assert_eq!(c["model"], "ecm");
    for k in [25, 50, 75] {
        let (q, u) = (
            c["capacity_ah"][k].as_f64().unwrap(),
            c["voltage_v"][k].as_f64().unwrap(),
        );
        let s = json(&[
            "battery",
            "soc",
            "--cell",
            "molicel-p42a",
            "--voltage",
            &u.to_string(),
            "--current",
            "2.5",
        ]);
        assert_eq!(s["model"], "ecm");
        assert!((f(&s, "capacity_used_ah") - q).abs() < 1e-3, "{s} vs {q}");
    }
    let full = json(&[
        "battery",
        "soc",
        "--cell",
        "molicel-p42a",
        "--voltage",
        "4.3V",
        "--current",
        "1A",
    ]);
    assert_eq!(
        (f(&full, "state_of_charge"), &full["saturation"]),
        (1.0, &Value::from("full"))
    );
}

#[test]
fn fit_on_two_rates_then_check() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cell.toml");
    let v = json(&[
        "battery",
        "fit",
        &fix("enertech_1C.csv"),
        &fix("enertech_2C.csv"),
        "--nominal-capacity",
        "2280mAh",
        "--cutoff",
        "3V",
        "--c-rating",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(v["distinct_currents"], 2);
    for file in v["files"].as_array().unwrap() {
        assert!(file["points"].as_u64().unwrap() > 1000);
        assert!(f(file, "rms_mv") < 15.0, "{file}");
        assert_eq!(file["beyond_model_points"], 0);
    }
    // The printed params carry the cell TOML's names, and the written file loads.
    let toml_text = std::fs::read_to_string(&out).unwrap();
    let written: toml::Table = toml::from_str(&toml_text).unwrap();
    let params = written["params"].as_table().unwrap();
    for key in v["params"].as_object().unwrap().keys() {
        if !v["params"][key].is_null() {
            assert!(params.contains_key(key), "{key} missing from the cell file");
        }
    }
    let res = dir.path().join("res.csv");
    let check = json(&[
        "battery",
        "check",
        "--cell",
        out.to_str().unwrap(),
        &fix("enertech_1C.csv"),
        "--csv",
        res.to_str().unwrap(),
    ]);
    assert!((f(&check["files"][0], "rms_mv") - f(&v["files"][0], "rms_mv")).abs() < 0.05);
    let res = std::fs::read_to_string(res).unwrap();
    assert!(res.starts_with("path,time_s,current_a,capacity_ah,voltage_v,model_v,error_mv\n"));
    let points = check["files"][0]["points"].as_u64().unwrap() as usize;
    assert_eq!(res.lines().count(), 1 + points);
}

#[test]
fn a_one_rate_fit_holds_resistance_at_its_prior_and_predicts_the_other() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cell.toml");
    let v = json(&[
        "battery",
        "fit",
        &fix("enertech_1C.csv"),
        "--nominal-capacity",
        "2.28Ah",
        "--cutoff",
        "3.0",
        "--c-rating",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(v["distinct_currents"], 1);
    // (60): (E0 − Vco)/(Q0·Crate), with E0 estimated from the mid-discharge voltage.
    let prior = f(&v["resistance_prior"], "r0_ohm");
    assert_eq!(v["resistance_prior"]["source"], "estimate (60)");
    assert!((f(&v["params"], "r0_ohm") - prior).abs() < 1e-6 && (0.04..0.08).contains(&prior));
    assert!(f(&v["files"][0], "rms_mv") < 8.0);
    let check = json(&[
        "battery",
        "check",
        "--cell",
        out.to_str().unwrap(),
        &fix("enertech_2C.csv"),
    ]);
    let rms = f(&check["files"][0], "rms_mv");
    assert!(
        rms < 40.0,
        "prediction of the 2C discharge from the 1C fit: {rms} mV"
    );
}

#[test]
fn bad_logs_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        "# x\ntime_s,current_a,voltage_v,temperature_c\n0,1,4.1,25\n1,1,oops,25\n",
    )
    .unwrap();
    let e = fails(&["battery", "check", bad.to_str().unwrap()]);
    assert!(e.contains("bad.csv:4") && e.contains("oops"), "{e}");
    std::fs::write(&bad, "time_s,current_a,voltage_v\n0,1,4.1\n").unwrap();
    let e = fails(&["battery", "fit", bad.to_str().unwrap()]);
    assert!(
        e.contains("bad.csv:1") && e.contains("temperature_c"),
        "{e}"
    );
    let e = fails(&["battery", "check", "no-such.csv"]);
    assert!(e.contains("no-such.csv"), "{e}");
}

#[test]
fn bad_cells_are_rejected_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let cell = dir.path().join("cell.toml");
    let text = include_str!("../../../tables/cells/generic-li-ion.toml")
        .replace("cutoff_v = 2.75", "cutoff_v = 9.0");
    std::fs::write(&cell, text).unwrap();
    let svg = dir.path().join("never.svg");
    let e = fails(&[
        "battery",
        "curve",
        "--cell",
        cell.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(e.contains("cutoff_v = 9") && e.contains("cell.toml"), "{e}");
    assert!(!svg.exists());
    let e = fails(&["battery", "curve", "--cell", "no-such-cell"]);
    assert!(
        e.contains("generic-li-ion"),
        "lists the built-in cells: {e}"
    );
    let e = fails(&[
        "battery",
        "curve",
        "--cell",
        "generic-li-ion",
        "--current",
        "50A",
    ]);
    assert!(e.contains("below its cutoff"), "{e}");
}

/// `battery fit --json` on fixture logs, with more flags.
fn fit_logs(logs: &[&str], flags: &[&str]) -> Value {
    let mut args: Vec<String> = vec!["battery".into(), "fit".into()];
    args.extend(logs.iter().map(|l| fix(l)));
    args.extend(flags.iter().map(|f| f.to_string()));
    json(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// `battery check --json` of fixture logs against a cell file.
fn check_logs(cell: &std::path::Path, logs: &[&str]) -> Value {
    let mut args: Vec<String> = vec![
        "battery".into(),
        "check".into(),
        "--cell".into(),
        cell.display().to_string(),
    ];
    args.extend(logs.iter().map(|l| fix(l)));
    json(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

const PAN_1C: &str = "pan18650pf_25C_1C_derived.csv";
const PAN_HPPC: &str = "pan18650pf_25C_HPPC_derived.csv";
const PAN_HWFET: &str = "pan18650pf_25C_HWFETa_derived.csv";
const PAN_LA92: &str = "pan18650pf_25C_LA92_derived.csv";

/// The static model's baseline on the Panasonic 18650PF (issue: the dynamics must beat
/// it): fitted on its 1C discharge, replayed over the HWFET drive cycle (regenerative
/// pulses included) and the HPPC pulse test (its gaps resumed from the file's charges).
#[test]
fn drive_cycles_and_pulse_tests_replay_through_the_static_model() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pan.toml");
    let v = fit_logs(
        &[PAN_1C],
        &[
            "--nominal-capacity",
            "2.9Ah",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    // What the static form cannot follow: the recovery after the load stops.
    let own = f(&v["files"][0], "rms_mv");
    assert!((45.0..60.0).contains(&own), "{own} mV on its own 1C log");
    let check = check_logs(&out, &[PAN_HWFET, PAN_HPPC]);
    let files = check["files"].as_array().unwrap();
    assert_eq!(files[0]["points"], 7604);
    assert_eq!(files[1]["points"], 66110);
    for (k, file) in files.iter().enumerate() {
        let rms = f(file, "rms_mv");
        assert!((30.0..80.0).contains(&rms), "file {k}: {rms} mV");
    }
    let notes = check["notes"].to_string();
    assert!(notes.contains("13 gaps"), "{notes}");
}

/// A fit of `logs` with `--dynamics dynamics`, checked on `predict`: each file's RMS, mV.
fn fit_then_check(logs: &[&str], dynamics: &str, predict: &[&str]) -> Vec<f64> {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cell.toml");
    // The Tremblay cell's figures: the tables, which `auto` would fit beside it for the
    // pulses, are tested on their own.
    let v = fit_logs(
        logs,
        &[
            "--model",
            "tremblay",
            "--nominal-capacity",
            "2.9Ah",
            "--dynamics",
            dynamics,
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(v["dynamics"].is_null(), dynamics == "none");
    let check = check_logs(&out, predict);
    check["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|file| f(file, "rms_mv"))
        .collect()
}

/// Issue 14's first row: fitted on the 1C discharge and the HPPC pulse test at 25 °C,
/// predicted on drive cycles the fit did not see. One RC branch takes the LA92 from the
/// static model's 30 mV to 13 mV; the HWFET's error sits in its last tenth, near empty.
#[test]
fn an_rc_branch_follows_drive_cycles_the_static_model_cannot() {
    let stat = fit_then_check(&[PAN_1C, PAN_HPPC], "none", &[PAN_HWFET, PAN_LA92]);
    let rc = fit_then_check(&[PAN_1C, PAN_HPPC], "rc", &[PAN_HWFET, PAN_LA92]);
    let (hwfet, la92) = (rc[0], rc[1]);
    assert!(
        la92 < 16.0 && la92 < 0.6 * stat[1],
        "LA92 {la92} mV, static {} mV",
        stat[1]
    );
    assert!(
        hwfet < 36.0 && hwfet < stat[0],
        "HWFET {hwfet} mV, static {} mV",
        stat[0]
    );
}

/// Issue 14's cold row: fitted on the 25 °C 1C and HPPC logs and the 10 °C HWFET, predicted
/// on the 0 °C HWFET the fit did not see: 39.6 mV with one RC branch whose resistance
/// follows (59)'s Arrhenius factor, 82 mV for the static model.
#[test]
fn the_cold_drive_cycle_from_warmer_ones() {
    let logs = [PAN_1C, PAN_HPPC, "pan18650pf_10C_HWFET_derived.csv"];
    let cold = ["pan18650pf_0C_HWFET_derived.csv"];
    let stat = fit_then_check(&logs, "none", &cold)[0];
    let rc = fit_then_check(&logs, "rc", &cold)[0];
    assert!(rc < 42.0 && rc < 0.6 * stat, "{rc} mV, static {stat} mV");
}

/// Logs at several temperatures fit the temperature terms (56)(57)(59), within the ranges
/// a cell accepts: 25 and −10 °C together within 30 mV each (the terms held at 0 gave
/// 144 and 141 mV). All four down to −30 °C end on a valid cell, with E0 held at its floor
/// and the reason said (the fit used to stop with e0_v = −2.5 outside [0.1, 10]).
#[test]
fn temperatures_fit_their_terms_and_never_an_invalid_cell() {
    let cap = ["--model", "tremblay", "--nominal-capacity", "3.0Ah"];
    let v = fit_logs(
        &["efset18650_25C_derived.csv", "efset18650_n10C_derived.csv"],
        &cap,
    );
    for file in v["files"].as_array().unwrap() {
        let rms = f(file, "rms_mv");
        assert!(rms < 30.0, "{rms} mV");
    }
    assert!(f(&v["params"], "beta_k") > 1000.0);
    let all = [
        "efset18650_25C_derived.csv",
        "efset18650_n10C_derived.csv",
        "efset18650_n20C_derived.csv",
        "efset18650_n30C_derived.csv",
    ];
    let v = fit_logs(&all, &cap);
    let notes = v["notes"].to_string();
    assert!(
        notes.contains("4 temperatures") && notes.contains("e0_v held at its floor"),
        "{notes}"
    );
    for file in v["files"].as_array().unwrap() {
        let rms = f(file, "rms_mv");
        assert!(rms < 60.0, "{rms} mV");
    }
}

const ENERTECH: [&str; 2] = ["enertech_1C.csv", "enertech_2C.csv"];

/// Every fitted parameter comes with its standard deviation; a time constant that
/// constant-current logs cannot determine is held at its default, and the fit says so.
#[test]
fn fits_report_uncertainty_and_what_they_held() {
    let v = fit_logs(
        &ENERTECH,
        &["--nominal-capacity", "2.28Ah", "--dynamics", "rc"],
    );
    let u = &v["uncertainty"];
    for name in ["e0_v", "r0_ohm", "capacity_ah", "rc_ohm[0]"] {
        let sd = f(u, name);
        assert!(sd.is_finite() && sd > 0.0, "{name}: {sd}");
    }
    // Q0 from two full discharges: known to a few mA·h.
    assert!(f(u, "capacity_ah") < 0.01);
    let tau = v["dynamics"]["rc_tau_s"][0].as_f64().unwrap();
    assert!((tau - 300.0).abs() < 0.01, "{tau}");
    assert!(
        v["notes"].to_string().contains("time constants are held"),
        "{}",
        v["notes"]
    );
    // Two branches: each its own resistance and σ, the time constants held at 20 and 600 s.
    let v = fit_logs(
        &ENERTECH,
        &["--nominal-capacity", "2.28Ah", "--dynamics", "rc2"],
    );
    let taus = &v["dynamics"]["rc_tau_s"];
    let (fast, slow) = (taus[0].as_f64().unwrap(), taus[1].as_f64().unwrap());
    assert!(
        (fast - 20.0).abs() < 0.01 && (slow - 600.0).abs() < 0.1,
        "{taus}"
    );
    assert!(f(&v["uncertainty"], "rc_ohm[1]").is_finite());
}

/// Per-file weights: the file weighted more is fitted closer; a weight list that does not
/// match the files is refused by name.
#[test]
fn per_file_weights_move_the_fit() {
    let fit = |w: &str| fit_logs(&ENERTECH, &["--nominal-capacity", "2.28Ah", "--weight", w]);
    let (even, heavy) = (fit("1,1"), fit("1,20"));
    let (a, b) = (
        f(&even["files"][1], "rms_mv"),
        f(&heavy["files"][1], "rms_mv"),
    );
    assert!(b < a, "2C weighted 20: {b} mV, evenly {a} mV");
    let out = tailless()
        .args([
            "battery",
            "fit",
            &fix(ENERTECH[0]),
            &fix(ENERTECH[1]),
            "--weight",
            "1",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("1 weights for 2 files"));
}

/// The cell's heating against the temperature measured on it: fitted on the 25 °C 1C
/// discharge and HPPC test (their `chamber_c` the ambient, their `temperature_c` the cell's
/// case thermocouple), predicted on the drive cycles. Measured: 0.45 and 0.58 K RMS, where
/// taking the cell to be at the chamber's temperature is 1.76 and 1.53 K off.
#[test]
fn the_cells_heating_follows_its_measured_temperature_on_unseen_drive_cycles() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cell.toml");
    let flags = [
        "--model",
        "tremblay",
        "--nominal-capacity",
        "2.9Ah",
        "--dynamics",
        "rc",
        "--ambient",
        "--out",
        out.to_str().unwrap(),
    ];
    let v = fit_logs(&[PAN_1C, PAN_HPPC], &flags);
    assert!(f(&v["dynamics"], "heat_capacity_j_per_k") > 0.0);
    let check = check_logs(&out, &[PAN_HWFET, PAN_LA92]);
    for (file, name) in check["files"]
        .as_array()
        .unwrap()
        .iter()
        .zip([PAN_HWFET, PAN_LA92])
    {
        let text = std::fs::read_to_string(fix(name)).unwrap();
        let measured: Vec<f64> = text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .map(|l| l.split(',').nth(3).unwrap().trim().parse().unwrap())
            .collect();
        let at_chamber = (measured.iter().map(|t| (t - 25.0).powi(2)).sum::<f64>()
            / measured.len() as f64)
            .sqrt();
        let rms = f(&file["temperature"], "rms_k");
        assert!(
            rms < 0.7 && rms < 0.45 * at_chamber,
            "{name}: {rms} K, {at_chamber} K at the chamber's temperature"
        );
    }
}

#[test]
fn an_equivalent_circuit_is_fitted_checked_and_asked_its_charge_to_cutoff() {
    let dir = tempfile::tempdir().unwrap();
    let cell = dir.path().join("efset.toml");
    let cell_s = cell.to_str().unwrap();
    let logs = ["efset18650_25C_derived.csv", "efset18650_n30C_derived.csv"];
    let mut args: Vec<String> = logs.iter().map(|l| fix(l)).collect();
    args.splice(0..0, ["battery".to_string(), "fit".into()]);
    for a in [
        "--nominal-capacity",
        "3Ah",
        "--model",
        "ecm",
        "--name",
        "efset",
        "--out",
        cell_s,
    ] {
        args.push(a.into());
    }
    let tables = dir.path().join("tables.svg");
    args.extend(["--tables-svg".into(), tables.display().to_string()]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let v = json(&refs);
    assert_eq!(v["model"], "ecm");
    assert_eq!(v["ecm"]["params"]["temperature_points"], 2);
    let text = std::fs::read_to_string(&cell).unwrap();
    assert!(text.contains("[ecm]") && text.contains("[params]"));
    assert!(std::fs::read_to_string(&tables).unwrap().contains("<svg"));
    // The cell file read back: the tables score the logs, beside the Tremblay fit.
    let (svg, csv) = (dir.path().join("error.svg"), dir.path().join("samples.csv"));
    let v = json(&[
        "battery",
        "check",
        "--cell",
        cell_s,
        &fix("efset18650_n20C_derived.csv"),
        "--svg",
        svg.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let s = &v["ecm"]["files"][0];
    assert!(s["rms_mv"].as_f64().unwrap() > 0.0 && s["last_tenth_rms_mv"].is_number());
    assert!(std::fs::read_to_string(&svg).unwrap().contains("last 10 %"));
    // The samples' CSV is the tables' (the scores' own errors), the Tremblay cell's beside.
    let csv = std::fs::read_to_string(&csv).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "path,time_s,current_a,capacity_ah,voltage_v,model_v,error_mv,tremblay_v,tremblay_error_mv"
        )
    );
    let column = |c: usize| -> Vec<f64> {
        csv.lines()
            .skip(1)
            .filter_map(|l| l.split(',').nth(c)?.parse().ok())
            .collect()
    };
    let rms = |e: Vec<f64>| (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
    assert!(
        (rms(column(6)) - f(s, "rms_mv")).abs() < 0.01,
        "{}",
        rms(column(6))
    );
    assert!((rms(column(8)) - f(&v["files"][0], "rms_mv")).abs() < 0.01);
    // Charge to cutoff: less at a higher current at 25 °C, less in the cold.
    let v = json(&[
        "battery",
        "capacity",
        "--cell",
        cell_s,
        "--current",
        "1A,3A",
        "--temperature",
        "-20C,25C",
    ]);
    let q: Vec<f64> = v["answers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["charge_ah"].as_f64().unwrap())
        .collect();
    assert_eq!(q.len(), 4);
    // (At −20 °C a larger current may deliver more: the cell heats itself.)
    assert!(q[3] < q[2] && q[0] < q[2] && q[1] < q[3], "{q:?}");
    assert!(q.iter().all(|x| x.is_finite() && *x > 0.0));
    // From half charge, about half as much at 25 °C and 1 A.
    let v = json(&[
        "battery",
        "capacity",
        "--cell",
        cell_s,
        "--current",
        "1A",
        "--from-soc",
        "50%",
    ]);
    let half = v["answers"][0]["charge_ah"].as_f64().unwrap();
    assert!((half / q[2] - 0.5).abs() < 0.1, "{half} of {}", q[2]);
    // Bad input says what and where.
    let err = fails(&[
        "battery",
        "capacity",
        "--cell",
        cell_s,
        "--from-soc",
        "120%",
    ]);
    assert!(err.contains("0–100 %"), "{err}");
    let err = fails(&[
        "battery",
        "fit",
        &fix("enertech_1C.csv"),
        "--model",
        "tremblay",
        "--tables-svg",
        tables.to_str().unwrap(),
    ]);
    assert!(err.contains("--model ecm"), "{err}");
}

#[test]
fn a_tremblay_cell_answers_charge_to_cutoff_too() {
    // The shipped Enertech fit on Tremblay's model. The cell's own 1C log (2.28 A)
    // delivered 2.289 A·h, its 2C log 2.245 A·h.
    let v = json(&[
        "battery",
        "capacity",
        "--cell",
        "lipo-enertech-2280",
        "--model",
        "tremblay",
        "--current",
        "2.28A,4.56A",
    ]);
    assert_eq!(v["model"], "tremblay");
    let q: Vec<f64> = v["answers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["charge_ah"].as_f64().unwrap())
        .collect();
    assert!(q[1] < q[0], "{q:?}");
    assert!(
        (q[0] - 2.289).abs() < 0.03 && (q[1] - 2.245).abs() < 0.05,
        "{q:?}"
    );
    // From part way: the charge less exactly what was taken (the state of charge is of
    // the rated capacity), and less energy than pro rata (the upper part is the higher
    // voltage).
    let from = |soc: &str| {
        let a = json(&[
            "battery",
            "capacity",
            "--cell",
            "lipo-enertech-2280",
            "--model",
            "tremblay",
            "--current",
            "2.28A",
            "--from-soc",
            soc,
        ]);
        (
            f(&a["answers"][0], "charge_ah"),
            f(&a["answers"][0], "energy_wh"),
        )
    };
    let ((q50, e50), (q75, _)) = (from("50%"), from("75%"));
    let e0 = f(&v["answers"][0], "energy_wh");
    assert!(
        ((q[0] - q50) - 2.0 * (q[0] - q75)).abs() < 1e-5,
        "{q50} {q75} {}",
        q[0]
    );
    assert!(
        e50 < e0 * q50 / q[0] && e50 > 0.8 * e0 * q50 / q[0],
        "{e50} of {e0}"
    );
    // A preset with its equivalent circuit answers by it, unless told otherwise.
    let v = json(&["battery", "capacity", "--cell", "molicel-p42a"]);
    assert_eq!(v["model"], "ecm");
    let v = json(&[
        "battery",
        "capacity",
        "--cell",
        "molicel-p42a",
        "--model",
        "tremblay",
    ]);
    assert_eq!(v["model"], "tremblay");
    let e = fails(&[
        "battery",
        "capacity",
        "--cell",
        "generic-li-ion",
        "--model",
        "ecm",
    ]);
    assert!(e.contains("no [ecm] tables"), "{e}");
    // Its check plots the error against the charge, the last tenth marked, as a table
    // cell's does.
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("check.svg");
    json(&[
        "battery",
        "check",
        "--cell",
        "lipo-enertech-2280",
        &fix("enertech_2C.csv"),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let svg = std::fs::read_to_string(svg).unwrap();
    assert!(
        svg.contains("Model − measured (mV)")
            && svg.contains("enertech_2C.csv, last 10 % of its charge"),
        "{}",
        &svg[..400.min(svg.len())]
    );
}

/// The Panasonic HPPC as the lab publishes it (no charge after its 13 time gaps), with its
/// C/20 and 1C discharges: the fit resynchronises each gap from the rested voltage, and the
/// tables predict the 25 °C drive cycles they never saw. Measured: LA92 18.1 mV RMS,
/// 36.3 mV over its last 10 %, HWFET about 30 / 80 mV (the goal is 15 / 30: not met yet;
/// with the file's own gap charges LA92 is 10.5 / 18.5); these bounds keep them from
/// getting worse.
#[test]
fn the_lab_hppc_is_resynchronised_and_the_tables_predict_an_unseen_drive_cycle() {
    let dir = tempfile::tempdir().unwrap();
    let raw = dir.path().join("hppc.csv");
    let text = std::fs::read_to_string(fix("pan18650pf_25C_HPPC_derived.csv")).unwrap();
    let published: String = text
        .lines()
        .filter(|l| !l.starts_with("# capacity_after_gaps_ah"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&raw, published).unwrap();
    let cell = dir.path().join("cell.toml");
    let v = json(&[
        "battery",
        "fit",
        &fix("pan18650pf_25C_C20_discharge_derived.csv"),
        raw.to_str().unwrap(),
        &fix("pan18650pf_25C_1C_derived.csv"),
        "--nominal-capacity",
        "2.9Ah",
        "--out",
        cell.to_str().unwrap(),
    ]);
    assert_eq!(v["model"], "ecm", "auto picks the tables for pulses");
    let notes: Vec<String> = v["ecm"]["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap().to_string())
        .collect();
    let resync = notes
        .iter()
        .find(|n| n.contains("resynchronised"))
        .expect("the gaps' charge resynchronised");
    // The published set starts (A·h) against what the fit found from the rested voltages.
    let found: Vec<f64> = resync
        .rsplit('(')
        .next()
        .unwrap()
        .trim_end_matches(')')
        .split(", ")
        .map(|x| x.parse().unwrap())
        .collect();
    let truth = [
        0.145, 0.290, 0.580, 0.870, 1.160, 1.450, 1.740, 2.030, 2.175, 2.320, 2.465, 2.610, 2.755,
    ];
    assert_eq!(found.len(), truth.len());
    for (f, t) in found.iter().zip(truth) {
        // Within 0.13 A·h: the first row after a gap is not fully rested near empty.
        assert!((f - t).abs() < 0.13, "{f} against {t}: {resync}");
    }
    let v = json(&[
        "battery",
        "check",
        "--cell",
        cell.to_str().unwrap(),
        &fix("pan18650pf_25C_LA92_derived.csv"),
        &fix("pan18650pf_25C_HWFETa_derived.csv"),
    ]);
    let ecm = &v["ecm"]["files"];
    let (la92, hwfet) = (&ecm[0], &ecm[1]);
    assert!(f(la92, "rms_mv") < 20.0, "{la92}");
    assert!(f(la92, "last_tenth_rms_mv") < 40.0, "{la92}");
    assert!(f(hwfet, "rms_mv") < 40.0, "{hwfet}");
    // Beside the Tremblay fit of the same logs, on the same unseen cycles: better.
    let tremblay = &v["files"];
    assert!(f(la92, "rms_mv") < f(&tremblay[0], "rms_mv"), "{v}");
}

/// Bad tables in a cell file are refused naming what is wrong, and a temperature beyond
/// every log's is answered, flagged, never a NaN.
#[test]
fn a_bad_ecm_table_is_refused_and_a_temperature_beyond_the_tables_is_flagged() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(repo("tables/cells/efset-18650.toml")).unwrap();
    let ocv_line = good.lines().find(|l| l.starts_with("ocv_v = ")).unwrap();
    // A hole: one row a value short.
    let holed = good.replacen(ocv_line, &ocv_line.replacen("[2.5, ", "[", 1), 1);
    let path = dir.path().join("holed.toml");
    std::fs::write(&path, holed).unwrap();
    let err = fails(&["battery", "capacity", "--cell", path.to_str().unwrap()]);
    assert!(
        err.contains("[ecm]") && err.contains("line") && err.contains("length 11"),
        "{err}"
    );
    // An OCV that falls as the cell charges.
    let values: Vec<&str> = ocv_line
        .trim_start_matches("ocv_v = [[")
        .split("], [")
        .next()
        .unwrap()
        .split(", ")
        .collect();
    let swapped = ocv_line.replacen(values[3], values[5], 1);
    let path = dir.path().join("falling.toml");
    std::fs::write(&path, good.replacen(ocv_line, &swapped, 1)).unwrap();
    let err = fails(&["battery", "capacity", "--cell", path.to_str().unwrap()]);
    assert!(err.contains("[ecm]") && err.contains("must rise"), "{err}");
    // Colder than any log: on the Arrhenius law, said so.
    let v = json(&[
        "battery",
        "capacity",
        "--cell",
        "efset-18650",
        "--temperature",
        "-40C,-30C",
    ]);
    let a = &v["answers"];
    assert!(
        a[0]["note"]
            .as_str()
            .unwrap()
            .contains("colder than the tables"),
        "{v}"
    );
    assert!(a[1]["note"].as_str().unwrap().is_empty(), "{v}");
    assert!(f(&a[0], "charge_ah") < f(&a[1], "charge_ah"), "{v}");
}
