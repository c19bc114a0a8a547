use super::*;

/// `tailless estimate --json` of a log with the shipped Panasonic cell, and more flags.
fn estimate(log: &Path, more: &[&str]) -> Value {
    let mut args = vec![
        "estimate",
        "--cell",
        "panasonic-18650pf",
        "--log",
        log.to_str().unwrap(),
    ];
    args.extend_from_slice(more);
    json(&args)
}

/// The Panasonic HWFET at 25 °C, run to empty, through the three estimators with the
/// shipped Panasonic cell (its [ecm] tables): every sample in a tidy CSV, each scored at
/// 20–80 % of the discharge. Measured (remaining-time error at 20/40/60/80 %): ours
/// +4/+3/−7/+2 % (mean 3.9 %), PX4's +35/+9/−61/−100 % (51 %), ArduPilot's −1/0/−26/+72 %
/// (25 %); remaining charge, mean / worst |error| of the pack's capacity: ours 4.6 / 6.5 %
/// (the tables' own charge to cutoff on this cycle is 2.9 % long, their tail under its
/// bursts; the Tremblay filter's 1.3 / 2.0 %), PX4's 12.9 / 19.5 %, ArduPilot's 6.8 / 6.8 %.
#[test]
fn a_drive_cycle_to_empty_scores_ours_beside_the_autopilots() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, svg) = (dir.path().join("e.csv"), dir.path().join("e.svg"));
    let charge_svg = dir.path().join("charge.svg");
    let log = fixture("battery/pan18650pf_25C_HWFETa_derived.csv");
    let v = estimate(
        &log,
        &[
            "--csv",
            csv.to_str().unwrap(),
            "--svg",
            svg.to_str().unwrap(),
            "--charge-svg",
            charge_svg.to_str().unwrap(),
        ],
    );
    let charge_svg = std::fs::read_to_string(charge_svg).unwrap();
    assert!(charge_svg.contains("Remaining-charge error (% of the pack)"));
    assert!(charge_svg.contains(">ardupilot</text>") && charge_svg.contains("+2 % of the pack"));
    assert_eq!(v["runs_to_empty"], true);
    let mean = |name: &str| f(&v["scores"][name], "mean_abs_time_error_pct");
    assert!(mean("tailless") < 7.0, "{}", v["scores"]["tailless"]);
    assert!(mean("tailless") < 0.3 * mean("px4"), "{}", v["scores"]);
    assert_eq!(v["scores"]["tailless"]["at"].as_array().unwrap().len(), 4);
    // The charge an operator reads, as % of the pack: ours within 7 % at worst, and
    // below both autopilots' means.
    let charge = |name: &str, k: &str| f(&v["scores"][name], k);
    assert!(
        charge("tailless", "worst_abs_charge_error_pct") < 7.0,
        "{}",
        v["scores"]
    );
    for other in ["px4", "ardupilot"] {
        assert!(
            charge("tailless", "mean_abs_charge_error_pct")
                < 0.7 * charge(other, "mean_abs_charge_error_pct"),
            "{}",
            v["scores"]
        );
    }
    let at = &v["scores"]["tailless"]["at"][0];
    assert!(
        (f(at, "remaining_charge_error_pct") - 100.0 * f(at, "remaining_charge_error_ah") / 2.9)
            .abs()
            < 1e-6
    );
    assert!(
        v["scores"]["tailless"]["load_model"]
            .as_str()
            .unwrap()
            .contains("300 s")
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(
        header,
        "time_s,tailless_soc,tailless_remaining_ah,tailless_remaining_s,px4_soc,px4_remaining_ah,px4_remaining_s,ardupilot_soc,ardupilot_remaining_ah,ardupilot_remaining_s,true_remaining_ah,true_remaining_s"
    );
    assert_eq!(
        text.lines().count(),
        v["samples"].as_u64().unwrap() as usize + 1
    );
    let svg = std::fs::read_to_string(svg).unwrap();
    assert!(svg.contains("Remaining time (min)") && svg.contains(">px4</text>"));
}

#[test]
fn a_log_that_stops_short_of_empty_is_replayed_but_not_scored() {
    // The HWFET's first 3000 s: nowhere near the cutoff, so no truth to score against.
    let dir = tempfile::tempdir().unwrap();
    let text =
        std::fs::read_to_string(fixture("battery/pan18650pf_25C_HWFETa_derived.csv")).unwrap();
    let short: Vec<&str> = text
        .lines()
        .take_while(|l| {
            l.starts_with('#')
                || l.starts_with("time_s")
                || l.split(',').next().unwrap().parse::<f64>().unwrap() < 3000.0
        })
        .collect();
    let log = dir.path().join("short.csv");
    std::fs::write(&log, short.join("\n") + "\n").unwrap();
    let csv = dir.path().join("e.csv");
    let v = estimate(&log, &["--csv", csv.to_str().unwrap()]);
    assert_eq!(v["runs_to_empty"], false);
    assert!(v["scores"].as_object().unwrap().is_empty());
    let rows = std::fs::read_to_string(csv).unwrap();
    assert!(
        rows.lines().nth(10).unwrap().ends_with(",,"),
        "no truth: empty columns"
    );
    let e = fails(&[
        "estimate",
        "--cell",
        "no-such-cell",
        "--log",
        log.to_str().unwrap(),
    ]);
    assert!(e.contains("no-such-cell"), "{e}");
}

/// The real flight logs: a PX4 ULog (6S from its `cell_count`) and an ArduPilot DataFlash
/// log (cut mid-message; `--series` given), replayed with the ITU's cell; neither runs to
/// empty, so each estimator's answer at the log's end is reported, not scored. Ours and
/// ArduPilot's count the same charge out of the same current: their remaining charge
/// differs by what ours knows of the cutoff under load (less), never by more than the pack.
#[test]
fn px4_and_ardupilot_logs_are_replayed() {
    let dir = tempfile::tempdir().unwrap();
    let samples = dir.path().join("s.csv");
    let ulog = fixture("logs/px4_multicopter_esc_status.ulg");
    let v = json(&[
        "estimate",
        "--cell",
        "li-ion-8000-16c",
        "--log",
        ulog.to_str().unwrap(),
        "--samples-csv",
        samples.to_str().unwrap(),
    ]);
    assert_eq!(v["series"], 6);
    assert_eq!(v["samples"], 73);
    assert_eq!(v["runs_to_empty"], false);
    for name in ["tailless", "px4", "ardupilot"] {
        let soc = f(&v["at_end"][name], "state_of_charge");
        assert!((0.0..=1.0).contains(&soc), "{name}: {soc}");
    }
    let text = std::fs::read_to_string(&samples).unwrap();
    assert_eq!(text.lines().count(), 74);
    let first: Vec<f64> = text
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    // 25 °C where the ULog has no battery temperature; a 6S pack near 22 V under ~55 A.
    assert!(
        (first[3] - 298.15).abs() < 1e-3 && (21.0..23.0).contains(&first[1]),
        "{first:?}"
    );

    let bin = fixture("logs/ardupilot_copter_first_1MiB.bin");
    let args = [
        "estimate",
        "--cell",
        "li-ion-8000-16c",
        "--log",
        bin.to_str().unwrap(),
    ];
    let err = fails(&args);
    assert!(err.contains("--series"), "{err}");
    let mut with = args.to_vec();
    with.extend(["--series", "6"]);
    let v = json(&with);
    assert_eq!(v["samples"], 271);
    let (ours, ardu) = (
        f(&v["at_end"]["tailless"], "remaining_ah"),
        f(&v["at_end"]["ardupilot"], "remaining_ah"),
    );
    assert!(ours < ardu && ardu <= 8.0, "{ours} vs {ardu}");
}

/// The ITU mission flown through the core on a cold day (−10 K: 3 °C at 1000 ft, the
/// coldest its polar tables cover), its sensors read with noise (50 mV, 0.3 A) and a
/// current sensor 0.5 A high, replayed through the estimator with the vehicle's tables.
/// Measured: the loiter time to the mission's own end (1.05 × cutoff) predicted within
/// −1.0/0.0/0.0/−1.8 % at 20/40/60/80 % of the loiter (mean 0.7 %; 3.4 % before the
/// estimator learned the tables' power scale in level flight at the loiter speed, 1.03);
/// the time at the present power 1.0 % against PX4's 12.9 %.
#[test]
fn a_simulated_itu_flight_predicts_its_loiter_time() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("sim.csv");
    let itu = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/itu-tailless");
    let v = json(&[
        "estimate",
        "--vehicle",
        // The vehicle file, not the committed bundle: the f64 core reads it too.
        itu.join("vehicle.toml").to_str().unwrap(),
        "--mission",
        itu.join("mission.toml").to_str().unwrap(),
        "--current-offset",
        "0.5",
        "--temperature-offset",
        "-10K",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let loiter = &v["loiter"];
    assert!(f(loiter, "duration_s") > 3.0 * 3600.0, "{loiter}");
    assert!(f(loiter, "mean_abs_error_pct") < 1.5, "{loiter}");
    assert!(f(loiter, "worst_abs_error_pct") < 2.5, "{loiter}");
    let scale = f(&v["learned"], "power_scale");
    assert!((1.01..1.06).contains(&scale), "{scale}");
    let mean = |name: &str| f(&v["scores"][name], "mean_abs_time_error_pct");
    assert!(
        mean("tailless") < 4.0 && mean("tailless") < 0.3 * mean("px4"),
        "{}",
        v["scores"]
    );
    // A loiter at one current tells a current sensor's offset from a capacity scale
    // poorly (both move the voltage with the charge alike): it learns 0.26 A of the 0.5 A
    // given and a capacity scale of 1.03 for the rest — the time left stays right.
    let offset = f(&v["learned"], "current_offset_a");
    assert!(offset.abs() < 1.0, "{offset}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.ends_with(",tailless_loiter_remaining_s,tailless_cruise_remaining_s,tailless_range_m,true_loiter_remaining_s"), "{header}");
}

/// The Panasonic HWFET replayed on the wrong cell file (the 8 A·h 16C cell's): the health
/// monitor says the model and the pack disagree and why, where its own cell reads an
/// innovation ratio below the limit and no mismatch. Measured: the wrong file flagged
/// from 3626 s (47 % of the log's charge), its windowed innovation up to 47; the right
/// one (its tables) at most 3.9.
#[test]
fn a_wrong_cell_file_raises_the_health_flag_and_says_why() {
    let log = fixture("battery/pan18650pf_25C_HWFETa_derived.csv");
    let right = estimate(&log, &[]);
    assert!(
        right["health"]["model_mismatch"]
            .as_array()
            .unwrap()
            .is_empty()
    );
    assert!(f(&right["health"], "worst_innovation_ratio") < 5.0);
    assert_eq!(right["flags"]["model_mismatch"], 0);
    // The LA92's 3196 regenerating samples are the sensor's count too, not the filter's
    // running off it (counted as the filter's, they flagged it from 14 % of its charge).
    let la92 = estimate(&fixture("battery/pan18650pf_25C_LA92_derived.csv"), &[]);
    assert_eq!(la92["flags"]["model_mismatch"], 0, "{}", la92["health"]);
    let args = [
        "estimate",
        "--cell",
        "li-ion-8000-16c",
        "--log",
        log.to_str().unwrap(),
    ];
    let wrong = json(&args);
    let spans = wrong["health"]["model_mismatch"].as_array().unwrap();
    assert!(!spans.is_empty(), "{}", wrong["health"]);
    assert!(
        f(&spans[0], "from_discharged_fraction") < 0.6,
        "{}",
        wrong["health"]
    );
    assert!(f(&wrong["health"], "worst_innovation_ratio") > 6.0);
    let out = tailless().args(args).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("model mismatch from"), "{text}");
    assert!(text.contains("counting the current alone"), "{text}");
}

/// The ITU mission simulated on its own pack, the estimators given another cell's file:
/// flagged within the first tenth of the charge (measured on the bundle: from 172 s,
/// 2.1 %), where on the pack's own file nothing is. On the committed bundle (its AVL and
/// Xfoil tables; f32 cores only read it) the remaining time on its own file is within 4 %
/// from 20 % of the flight on (measured: worst 3.5 %, at 80 %, where the propeller's
/// power climbs as the pack sags: 1.9 % on the map of one section along the blade); the
/// vehicle file's quadratic polar flies another mission, worst 4.0 % at 80 %.
#[test]
fn a_simulated_flight_on_the_wrong_cell_file_is_flagged_early() {
    let m = repo("tables/itu-tailless/mission.toml");
    let f32_core = core::mem::size_of::<tailless_core::Real>() == 4;
    // The vehicle file, not the committed bundle, where the core is f64's.
    let v = repo(if f32_core {
        "tables/itu-tailless/bundle.bin"
    } else {
        "tables/itu-tailless/vehicle.toml"
    });
    let base = [
        "estimate",
        "--vehicle",
        v.to_str().unwrap(),
        "--mission",
        m.to_str().unwrap(),
    ];
    let own = json(&base);
    assert!(
        own["health"]["model_mismatch"]
            .as_array()
            .unwrap()
            .is_empty()
    );
    if f32_core {
        assert!(f(&own["scores"]["tailless"], "worst_abs_time_error_pct") < 4.0);
    }
    let mut args = base.to_vec();
    args.extend_from_slice(&["--estimator-cell", "generic-li-ion"]);
    let wrong = json(&args);
    assert_eq!(wrong["estimator_cell"], "generic-li-ion");
    let spans = wrong["health"]["model_mismatch"].as_array().unwrap();
    assert!(!spans.is_empty());
    assert!(
        f(&spans[0], "from_discharged_fraction") < 0.1,
        "{}",
        wrong["health"]
    );
}
