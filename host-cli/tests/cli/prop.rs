use super::*;
use tailless_formats::propmap;

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tables/propellers")
        .join(name)
        .display()
        .to_string()
}

fn uiuc_files(prefix: &str) -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/propellers");
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy().into_owned();
            n.starts_with(prefix) && n.ends_with(".txt") && !n.contains("geom")
        })
        .map(|p| p.display().to_string())
        .collect();
    v.sort();
    v
}

#[test]
fn point_reports_consistent_loads_and_coefficients() {
    let v = json(&[
        "prop",
        "point",
        "--diameter",
        "12in",
        "--pitch",
        "8in",
        "--rpm",
        "6000",
        "--airspeed",
        "15",
        "--native",
    ]);
    for key in [
        "thrust_n",
        "torque_nm",
        "power_w",
        "efficiency",
        "ct",
        "cp",
        "j",
    ] {
        assert!(v[key].is_number(), "{key} in {v}");
    }
    let (t, q, p) = (f(&v, "thrust_n"), f(&v, "torque_nm"), f(&v, "power_w"));
    let omega = 6000.0 * std::f64::consts::PI / 30.0;
    assert!((p - q * omega).abs() < 1e-9 * p);
    let (n, d, rho) = (100.0, 0.3048f64, f(&v, "density_kg_m3"));
    assert!((f(&v, "ct") - t / (rho * n * n * d.powi(4))).abs() < 1e-12);
    assert!((f(&v, "j") - 15.0 / (n * d)).abs() < 1e-12);
    // A 12×8 at 6000 RPM and 15 m/s: 4–8 N and 70–90 % efficiency is the right class.
    assert!(
        (4.0..8.0).contains(&t) && (0.7..0.9).contains(&f(&v, "efficiency")),
        "{v}"
    );
}

#[test]
fn map_csv_reads_back_as_a_drive_map_and_matches_points() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("map.csv");
    let svg = dir.path().join("map.svg");
    let geom = data("apce_11x7_geom.txt");
    let measured = data("apce_11x7_kt0538_4997.txt");
    let v = json(&[
        "prop",
        "map",
        "--geometry",
        &geom,
        "--rpm",
        "3000..6000:1000",
        "--advance-ratio",
        "0..0.8:0.1",
        "-o",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--measured",
        &measured,
        "--native",
    ]);
    assert_eq!(v["points"], 36);
    assert_eq!(v["skipped"].as_array().unwrap().len(), 0);
    // The CSV's own comment lines carry diameter and density.
    let m = propmap::read_csv_grid(&csv, None, None).unwrap();
    assert!((m.diameter_m - 0.2794).abs() < 1e-9);
    let (map, cov) = m.to_map().unwrap();
    assert_eq!(cov.rpms.len(), 4);
    assert!((cov.advance_ratio_axis.1 - 0.8).abs() < 1e-6);
    let p = json(&[
        "prop",
        "point",
        "--geometry",
        &geom,
        "--rpm",
        "5000",
        "--airspeed",
        "11.641667",
        "--native",
    ]);
    let at = map
        .point(
            tailless_core::math::Scalar::of(11.641667),
            tailless_core::math::Scalar::of(5000.0),
            tailless_core::math::Scalar::of(1.225),
        )
        .unwrap();
    let mt = tailless_core::math::Scalar::to_f64(at.thrust_n);
    // The core resamples the 0.1-spaced J sweep onto its own axis (0.8/31 apart), so a
    // query at the data node J = 0.5 interpolates across it: 3.1e-3 measured (1.6e-3 with
    // one section along the blade: the family's polars bend CT(J) more).
    assert!((mt / f(&p, "thrust_n") - 1.0).abs() < 5e-3, "{mt} vs {p}");
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(
        plot.contains("apce_11x7_kt0538_4997 measured") && plot.contains("computed at 4997 RPM")
    );
}

#[test]
fn check_against_uiuc_meets_the_ten_percent_goal_for_the_apc_electric() {
    let mut args = vec![
        "prop".to_string(),
        "check".into(),
        "--geometry".into(),
        data("apce_11x7_geom.txt"),
        "--native".into(),
        "--measured".into(),
    ];
    args.extend(uiuc_files("apce_11x7_"));
    args.push("--apc".into());
    args.push(data("PER3_11x7E.dat"));
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let v = json(&refs);
    let uiuc = &v["uiuc"];
    // Measured: 9.9 % and 7.0 % (8 files: 7 forward-flight runs and the static run).
    assert_eq!(uiuc["files"], 8);
    assert!(
        f(uiuc, "ct_mean_rel") < 0.11 && f(uiuc, "cp_mean_rel") < 0.09,
        "{uiuc}"
    );
    // APC's own PER3 prediction is further from the tunnel than the solver is.
    assert!(f(&v["apc_vs_uiuc"], "ct_mean_rel") > f(uiuc, "ct_mean_rel"));
    assert_eq!(v["apc"]["files"], 9);
}

#[test]
fn parametric_slow_flyer_checks_with_its_section() {
    let mut args = vec![
        "prop".to_string(),
        "check".into(),
        "--diameter".into(),
        "10in".into(),
        "--pitch".into(),
        "4.7in".into(),
        "--style".into(),
        "apcsf".into(),
        "--native".into(),
        "--measured".into(),
    ];
    args.extend(uiuc_files("apcsf_10x4.7_"));
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let v = json(&refs);
    assert!(f(&v["uiuc"], "ct_mean_rel") < 0.10, "{}", v["uiuc"]);
}

#[test]
fn geometry_writes_a_deck_xrotor_and_the_reader_accept() {
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("p.xrotor");
    let v = json(&[
        "prop",
        "geometry",
        "--geometry",
        &data("11x7E-PERF.PE0"),
        "--deck",
        deck.to_str().unwrap(),
    ]);
    assert_eq!(v["geometry"]["blades"], 2);
    assert!((f(&v, "pitch_at_75_percent_m") / 0.0254 - 7.0).abs() < 0.05);
    let back = json(&[
        "prop",
        "point",
        "--geometry",
        deck.to_str().unwrap(),
        "--rpm",
        "5000",
        "--airspeed",
        "10",
        "--native",
    ]);
    // The deck carries XROTOR's one aero section, so against the blade of one section.
    let direct = json(&[
        "prop",
        "point",
        "--geometry",
        &data("11x7E-PERF.PE0"),
        "--rpm",
        "5000",
        "--airspeed",
        "10",
        "--native",
        "--blade-sections",
        "single",
    ]);
    assert!((f(&back, "ct") / f(&direct, "ct") - 1.0).abs() < 1e-3);
}

fn fake_xrotor(dir: &Path, delay_s: u32) -> PathBuf {
    stand_ins::xrotor(
        dir,
        stand_ins::Build {
            delay_s,
            ..Default::default()
        },
    )
}

#[test]
fn xrotor_session_results_retries_and_kept_files() {
    let dir = tempfile::tempdir().unwrap();
    let exe = fake_xrotor(dir.path(), 0);
    let deck = fixture("xrotor/itu_prop_12x8.xrotor");
    let work = dir.path().join("work");
    let v = json(&[
        "prop",
        "point",
        "--geometry",
        deck.to_str().unwrap(),
        "--rpm",
        "5000",
        "--airspeed",
        "10",
        "--xrotor",
        exe.to_str().unwrap(),
        "--work-dir",
        work.to_str().unwrap(),
    ]);
    assert_eq!(v["solver"], "XROTOR");
    assert_eq!(f(&v, "ct"), 0.07311);
    for kept in [
        "prop.xrotor",
        "run_stdin.txt",
        "run_stdout.txt",
        "run_stderr.txt",
        "run_0000.txt",
    ] {
        assert!(work.join(kept).exists(), "{kept} kept");
    }
    let stdin = std::fs::read_to_string(work.join("run_stdin.txt")).unwrap();
    // Plotting off first: the stock program aborts at `rpm` without a display.
    assert!(
        stdin.starts_with(
            "plop\ng\n\nload prop.xrotor\n\noper\nvelo 10\nrpm 5000\nwrit run_0000.txt"
        )
    );
    // A map in one session: the static point fails twice and is reported, not fatal.
    let csv = dir.path().join("m.csv");
    let m = json(&[
        "prop",
        "map",
        "--geometry",
        deck.to_str().unwrap(),
        "--rpm",
        "5000",
        "--airspeed",
        "0..10:10",
        "-o",
        csv.to_str().unwrap(),
        "--xrotor",
        exe.to_str().unwrap(),
    ]);
    assert_eq!(m["points"], 1);
    let skipped = m["skipped"].as_array().unwrap();
    assert_eq!(skipped.len(), 1);
    assert_eq!(f(&skipped[0], "airspeed_m_s"), 0.0);
    assert!(dir.path().join("m.xrotor-run/retry_stdin.txt").exists());
}

#[test]
fn xrotor_that_hangs_is_stopped_by_the_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let exe = fake_xrotor(dir.path(), 30);
    let deck = fixture("xrotor/itu_prop_12x8.xrotor");
    let started = std::time::Instant::now();
    let e = fails(&[
        "prop",
        "point",
        "--geometry",
        deck.to_str().unwrap(),
        "--rpm",
        "5000",
        "--airspeed",
        "10",
        "--xrotor",
        exe.to_str().unwrap(),
        "--xrotor-timeout",
        "0.5",
        "--work-dir",
        dir.path().join("w").to_str().unwrap(),
    ]);
    assert!(e.contains("did not finish within"), "{e}");
    assert!(started.elapsed().as_secs() < 20);
}

#[test]
fn bad_propeller_input_is_named() {
    let e = fails(&["prop", "point", "--rpm", "5000"]);
    assert!(e.contains("--diameter and --pitch"), "{e}");
    let e = fails(&[
        "prop",
        "point",
        "--diameter",
        "12in",
        "--pitch",
        "8in",
        "--rpm",
        "-5",
    ]);
    assert!(e.contains("--rpm"), "{e}");
    let e = fails(&[
        "prop",
        "point",
        "--diameter",
        "12in",
        "--pitch",
        "8in",
        "--rpm",
        "5000",
        "--style",
        "mas",
    ]);
    assert!(e.contains("style 'mas'") && e.contains("apce"), "{e}");
    let e = fails(&[
        "prop",
        "point",
        "--diameter",
        "12in",
        "--pitch",
        "30in",
        "--rpm",
        "5000",
    ]);
    assert!(e.contains("pitch/diameter 2.500"), "{e}");
    let e = fails(&[
        "prop",
        "point",
        "--geometry",
        &data("apce_11x7_geom.txt"),
        "--pitch",
        "8in",
        "--rpm",
        "5000",
    ]);
    assert!(e.contains("--pitch"), "{e}");
    let e = fails(&[
        "prop",
        "map",
        "--diameter",
        "12in",
        "--pitch",
        "8in",
        "-o",
        "/tmp/x.csv",
    ]);
    assert!(e.contains("--advance-ratio"), "{e}");
}

#[test]
fn section_from_an_xfoil_polar() {
    let polar = fixture("xfoil/clarky_re200k.pol");
    let v = json(&[
        "prop",
        "geometry",
        "--diameter",
        "12in",
        "--pitch",
        "8in",
        "--polar",
        polar.to_str().unwrap(),
    ]);
    // Xfoil's Clark Y at Re 2e5 lifts more at α = 0 than Table 15's estimate (0.2907).
    assert!(
        (f(&v["section"], "cl0") - 0.42).abs() < 0.03,
        "{}",
        v["section"]
    );
    assert_eq!(f(&v["section"], "re_ref"), 200_000.0);
    let notes = v["warnings"].to_string();
    assert!(
        notes.contains("Xfoil polar") && notes.contains("REexp kept"),
        "{notes}"
    );
}

/// `tailless prop map` of the fixture deck through `exe` into `out` (its work folder is
/// `out`'s stem + `.xrotor-run`): 5 speeds × 5 RPMs, none static.
fn xrotor_map(exe: &Path, out: &Path, airspeeds: &str) -> std::process::Output {
    tailless()
        .args([
            "prop",
            "map",
            "--geometry",
            fixture("xrotor/itu_prop_12x8.xrotor").to_str().unwrap(),
            "--rpm",
            "3000..7000:1000",
            "--airspeed",
            airspeeds,
            "-o",
            out.to_str().unwrap(),
            "--xrotor",
            exe.to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap()
}

/// (airspeed m/s, RPM) of every row of a map CSV.
fn map_rows(csv: &Path) -> Vec<(f64, f64)> {
    std::fs::read_to_string(csv)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("airspeed"))
        .map(|l| {
            let v: Vec<f64> = l.split(',').take(2).map(|x| x.parse().unwrap()).collect();
            (v[0], v[1])
        })
        .collect()
}

/// `tailless prop point` of the fixture deck through `exe`, which must fail: its stderr.
fn xrotor_point_fails(exe: &Path, rpm: &str, airspeed: &str, work: &Path) -> String {
    fails(&[
        "prop",
        "point",
        "--geometry",
        fixture("xrotor/itu_prop_12x8.xrotor").to_str().unwrap(),
        "--rpm",
        rpm,
        "--airspeed",
        airspeed,
        "--xrotor",
        exe.to_str().unwrap(),
        "--work-dir",
        work.to_str().unwrap(),
    ])
}

#[test]
fn the_xrotor_stand_in_behaves_as_the_recorded_program() {
    let dir = tempfile::tempdir().unwrap();
    let exe = fake_xrotor(dir.path(), 0);
    let recorded = std::fs::read_to_string(fixture("xrotor-sessions/map_stdin.txt")).unwrap();
    // Without a display: one point solved, then the plot window at `rpm` aborts it.
    let (code, out) = stand_ins::feed(&exe, dir.path(), &recorded);
    assert_eq!(code, Some(1));
    assert!(out.trim_end().ends_with("Cannot open display...aborting"));
    let real = std::fs::read_to_string(fixture("xrotor-sessions/no-display_stdout.txt")).unwrap();
    assert!(real.trim_end().ends_with("Cannot open display...aborting"));
    // Plotting off: all 25 points written; run again into the same folder, every `writ`
    // asks about the existing file and eats the next two lines, as the real one did.
    let headless = format!("plop\ng\n\n{recorded}");
    assert_eq!(stand_ins::feed(&exe, dir.path(), &headless).0, Some(0));
    assert!(dir.path().join("run_0024.txt").exists());
    let (code, out) = stand_ins::feed(&exe, dir.path(), &headless);
    assert_eq!(code, Some(0));
    let real = std::fs::read_to_string(fixture("xrotor-sessions/file-exists_stdout.txt")).unwrap();
    for text in [&out, &real] {
        assert_eq!(
            text.matches("exists.  Overwrite / Append / New file ?")
                .count(),
            25
        );
        assert_eq!(text.matches("No action taken").count(), 25);
    }
}

#[test]
fn an_xrotor_that_cannot_run_headless_is_reported_with_its_last_words() {
    let dir = tempfile::tempdir().unwrap();
    let exe = stand_ins::xrotor(dir.path(), stand_ins::Build::always_plotting());
    let e = xrotor_point_fails(&exe, "5000", "10", &dir.path().join("w"));
    assert!(
        e.contains("exited with status 1") && e.contains("Cannot open display...aborting"),
        "{e}"
    );
    assert!(!e.contains("did not converge"), "{e}");
    let out = xrotor_map(&exe, &dir.path().join("m.csv"), "5..25:5");
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("XROTOR solved no point") && e.contains("Cannot open display"),
        "{e}"
    );
}

#[test]
fn a_rerun_into_the_same_folder_answers_the_new_points() {
    // The stock build (plotting switched off by the script) and one without plotting at
    // all: the stale files alone, whatever the display.
    for build in [
        stand_ins::Build::default(),
        stand_ins::Build::without_plotting(),
    ] {
        rerun_into_the_same_folder(build);
    }
}

fn rerun_into_the_same_folder(build: stand_ins::Build) {
    let dir = tempfile::tempdir().unwrap();
    let exe = stand_ins::xrotor(dir.path(), build);
    let csv = dir.path().join("map_x.csv");
    let grid = |speeds: &[f64]| -> Vec<(f64, f64)> {
        (3..=7)
            .flat_map(|k| speeds.iter().map(move |&v| (v, 1000.0 * k as f64)))
            .collect()
    };
    let first = xrotor_map(&exe, &csv, "5..25:5");
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert_eq!(map_rows(&csv), grid(&[5.0, 10.0, 15.0, 20.0, 25.0]));
    // The same folder again, other speeds: every row is the point asked, none an old
    // file read back, none a copy of its neighbour.
    let out = xrotor_map(&exe, &csv, "6..26:5");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(map_rows(&csv), grid(&[6.0, 11.0, 16.0, 21.0, 26.0]));
    let stdout =
        std::fs::read_to_string(dir.path().join("map_x.xrotor-run/run_stdout.txt")).unwrap();
    assert!(!stdout.contains("exists"), "no overwrite prompt");
    // A build that aborts, in a folder full of the last run's answers: an error, not
    // the old files.
    std::fs::create_dir(dir.path().join("broken")).unwrap();
    let broken = stand_ins::xrotor(
        &dir.path().join("broken"),
        stand_ins::Build::always_plotting(),
    );
    let out = xrotor_map(&broken, &csv, "5..25:5");
    assert!(!out.status.success());
    assert_eq!(
        map_rows(&csv),
        grid(&[6.0, 11.0, 16.0, 21.0, 26.0]),
        "left alone"
    );
}

#[test]
fn an_answer_for_another_point_is_not_taken() {
    let dir = tempfile::tempdir().unwrap();
    let exe = stand_ins::xrotor(
        dir.path(),
        stand_ins::Build {
            ignores_the_point: true,
            ..Default::default()
        },
    );
    let e = xrotor_point_fails(&exe, "4000", "12", &dir.path().join("w"));
    assert!(
        e.contains("answers 10 m/s, 5000 RPM, not the 12 m/s, 4000 RPM"),
        "{e}"
    );
}

#[test]
fn prop_check_through_xrotor_compares_every_measured_point() {
    let dir = tempfile::tempdir().unwrap();
    // A build without plotting: the matching alone, whatever the display.
    let exe = stand_ins::xrotor(dir.path(), stand_ins::Build::without_plotting());
    let measured = fixture("propellers/apce_11x7_kt0538_4997.txt");
    let apce = data("apce_11x7_geom.txt");
    let n_measured = std::fs::read_to_string(&measured)
        .unwrap()
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .count();
    // `prop check` of the UIUC 11×7 geometry against the measured file, and `extra`.
    let check = |extra: &[&str]| {
        let mut args = vec![
            "prop",
            "check",
            "--geometry",
            &apce,
            "--measured",
            measured.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        json(&args)
    };
    let v = check(&["--xrotor", exe.to_str().unwrap()]);
    assert_eq!(v["solver"], "XROTOR");
    // XROTOR prints the speed to 3 decimals (2.397 for 2.396744…): matched by position.
    assert_eq!(
        v["rows"][0]["points"].as_u64(),
        Some(n_measured as u64),
        "{v}"
    );
    let u = &v["uiuc"];
    assert_eq!(
        (u["files"].as_u64(), u["files_compared"].as_u64()),
        (Some(1), Some(1))
    );
    assert!(f(u, "cp_mean_rel") > 0.0, "{u}");
    // A file that compares nothing counts as none, not as a zero error.
    let empty = dir.path().join("empty_kt0000_5000.txt");
    std::fs::write(&empty, "J       CT       CP       eta\n").unwrap();
    let both = check(&["--measured", empty.to_str().unwrap(), "--native"]);
    let one = check(&["--native"]);
    assert_eq!(
        both["uiuc"]["files_compared"].as_u64(),
        Some(1),
        "{}",
        both["uiuc"]
    );
    assert_eq!(both["uiuc"]["cp_mean_rel"], one["uiuc"]["cp_mean_rel"]);
}

/// Every shared propeller from each geometry source: nine rows, and the APC electric
/// propellers from UIUC's geometry within the goals (8 % CT and CP, 0.03 peak η).
#[test]
fn survey_checks_every_propeller_from_every_source() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("survey.svg");
    let v = json(&[
        "prop",
        "check",
        "--survey",
        repo("tables/propellers").to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 9);
    for r in rows {
        assert!(f(r, "forward_runs") == 7.0, "{r}");
        if r["propeller"].as_str().unwrap().starts_with("apce") && r["source"] == "uiuc" {
            assert!(
                f(r, "ct_mean_rel") < 0.08 && f(r, "cp_mean_rel") < 0.08,
                "{r}"
            );
            assert!(f(r, "eta_peak_error") < 0.03, "{r}");
        }
    }
    assert_eq!(v["sources"].as_array().unwrap().len(), 3);
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.contains("CT, APC PE0: computed against measured"));
    let e = fails(&["prop", "check", "--survey", "/nonexistent-dir"]);
    assert!(e.contains("/nonexistent-dir"), "{e}");
}

/// The committed family's polars come back from real Xfoil (two of them, cold, then from
/// the cache), and a family file of one's own is read along the blade.
#[test]
fn prop_sections_reproduces_the_committed_family_from_xfoil() {
    if !super::polar::have("xfoil") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fam.csv");
    let work = dir.path().join("w");
    let args = [
        "prop",
        "sections",
        &data("clarky.dat"),
        "-o",
        out.to_str().unwrap(),
        "--sheet",
        "0.10:0.035",
        "--re",
        "90000,130000",
        "--work-dir",
        work.to_str().unwrap(),
    ];
    let v = json(&args);
    assert_eq!(
        (v["polars"].as_u64(), v["cache_hits"].as_u64()),
        (Some(2), Some(0))
    );
    let made = tailless_design::blade::family::Family::parse_csv(
        &std::fs::read_to_string(&out).unwrap(),
        "fam.csv",
    )
    .unwrap();
    let committed = tailless_rotor::sections::family().unwrap();
    for p in &made.polars {
        let c = committed
            .polars
            .iter()
            .find(|c| (c.thickness, c.camber, c.reynolds) == (p.thickness, p.camber, p.reynolds))
            .unwrap();
        assert_eq!(p.points.len(), c.points.len(), "Re {}", p.reynolds);
        for (a, b) in p.points.iter().zip(&c.points) {
            assert!(
                (a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 2e-4,
                "{a:?} {b:?}"
            );
            assert!((a.2 / b.2 - 1.0).abs() < 1e-3, "{a:?} {b:?}");
        }
    }
    assert_eq!(json(&args)["cache_hits"].as_u64(), Some(2));
    let p = json(&[
        "prop",
        "point",
        "--geometry",
        &data("apce_11x7_geom.txt"),
        "--rpm",
        "5000",
        "--airspeed",
        "10",
        "--blade-sections",
        out.to_str().unwrap(),
    ]);
    assert!(f(&p, "thrust_n") > 0.0, "{p}");
    let e = fails(&[
        "prop",
        "sections",
        &data("clarky.dat"),
        "-o",
        "x.csv",
        "--sheet",
        "0.5:0.035",
    ]);
    assert!(e.contains("--sheet") && e.contains("0.5"), "{e}");
}
