use super::*;

/// Real-program tests run where the program is installed; CI installs them and sets
/// TAILLESS_REQUIRE_TOOLS=1, so there a missing program fails instead of skipping.
pub fn have(program: &str) -> bool {
    let found = tailless_drivers::on_path(program).is_some();
    if !found {
        assert!(
            std::env::var_os("TAILLESS_REQUIRE_TOOLS").is_none(),
            "{program} is required (TAILLESS_REQUIRE_TOOLS) but not on PATH"
        );
        eprintln!("{program} not on PATH: test skipped");
    }
    found
}

#[test]
fn real_xfoil_reproduces_the_fixture_polar() {
    if !have("xfoil") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("p.svg");
    let v = json(&[
        "polar",
        fixture("xfoil/clarky.dat").to_str().unwrap(),
        "--re",
        "200000",
        "--alpha",
        "-4..14:0.5",
        "--work-dir",
        dir.path().join("w").to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let p = &v["polars"][0];
    let fixture_text = std::fs::read_to_string(fixture("xfoil/clarky_re200k.pol")).unwrap();
    let expected = tailless_formats::polar::parse_pacc(&fixture_text, "fixture").unwrap();
    let rows = p["rows"].as_array().unwrap();
    // The same Xfoil 6.99 as the fixture, the same script but α swept outward from 0°:
    // the converged points agree to the printed digits, and −3° fails here too.
    assert_eq!(p["skipped_alpha_deg"], serde_json::json!([-3.0]), "{p}");
    assert_eq!(rows.len(), expected.rows.len());
    for (r, e) in rows.iter().zip(&expected.rows) {
        let cl = r[1].as_f64().unwrap();
        assert_eq!(r[0].as_f64().unwrap(), e.0);
        assert!((cl - e.1).abs() < 0.02, "α {}: cl {cl} vs {}", e.0, e.1);
    }
    assert!((f(&p["fits"], "cl_max") - 1.3968).abs() < 0.01);
    assert!(dir.path().join("w/re200000/run_stdin.txt").exists());
    assert!(std::fs::read_to_string(svg).unwrap().contains("Re 200000"));
}

/// `--past-stall 2` on the Clark Y at Re 2e5: the sweep up ends at 14.5°, 2° past its
/// clmax at 12.5°, so nothing above is asked (nor called skipped), and its rows to 14°
/// are the fixture's; a margin of 0 is refused, naming the flag and the range.
#[test]
fn past_the_stall_the_polar_ends() {
    if !have("xfoil") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let work = dir.path().join("w");
    let v = json(&[
        "polar",
        fixture("xfoil/clarky.dat").to_str().unwrap(),
        "--re",
        "200000",
        "--alpha",
        "0..18:0.5",
        "--past-stall",
        "2",
        "--work-dir",
        work.to_str().unwrap(),
    ]);
    let p = &v["polars"][0];
    let rows = p["rows"].as_array().unwrap();
    let last = rows.last().and_then(|r| r[0].as_f64());
    assert_eq!(last, Some(14.5), "{p}");
    assert_eq!(p["skipped_alpha_deg"], serde_json::json!([]), "{p}");
    assert_eq!(f(&p["fits"], "cl_max"), 1.3968, "{p}");
    let sent = std::fs::read_to_string(work.join("re200000/run_stdin.txt")).unwrap();
    assert!(
        sent.contains("alfa 14.5\n") && !sent.contains("alfa 15\n"),
        "{sent}"
    );
    let fixture_text = std::fs::read_to_string(fixture("xfoil/clarky_re200k.pol")).unwrap();
    let expected = tailless_formats::polar::parse_pacc(&fixture_text, "fixture").unwrap();
    let mut compared = 0;
    for r in rows {
        let (a, cl) = (r[0].as_f64().unwrap(), r[1].as_f64().unwrap());
        if let Some(e) = expected.rows.iter().find(|e| e.0 == a) {
            assert!((cl - e.1).abs() < 0.02, "α {a}: cl {cl} vs {}", e.1);
            compared += 1;
        }
    }
    assert_eq!(compared, 29, "0° to 14° (the fixture's end)");
    let e = fails(&[
        "polar",
        fixture("xfoil/clarky.dat").to_str().unwrap(),
        "--past-stall",
        "0",
    ]);
    assert!(e.contains("--past-stall 0° outside (0, 30]"), "{e}");
}

/// Forced transition near the leading edge (a trip, a rough painted nose) turns the whole
/// chord turbulent: more drag at every α than free transition, whose laminar run is long
/// at Re 2e5; the trip is in the session's script; a trip off the chord is refused.
#[test]
fn forced_transition_costs_drag() {
    if !have("xfoil") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let airfoil = fixture("xfoil/clarky.dat").display().to_string();
    let run = |extra: &[&str], tag: &str| {
        let work = dir.path().join(tag).display().to_string();
        let mut args = vec![
            "polar",
            &airfoil,
            "--re",
            "200000",
            "--alpha",
            "0..6:2",
            "--work-dir",
            &work,
        ];
        args.extend_from_slice(extra);
        (json(&args), PathBuf::from(&work))
    };
    let (free, _) = run(&[], "free");
    let (tripped, work) = run(&["--xtr-top", "0.05", "--xtr-bottom", "0.05"], "trip");
    let script = std::fs::read_to_string(work.join("re200000/run_stdin.txt")).unwrap();
    assert!(script.contains("xtr 0.05 0.05"), "{script}");
    let rows = |v: &serde_json::Value| v["polars"][0]["rows"].as_array().unwrap().clone();
    let (a, b) = (rows(&free), rows(&tripped));
    assert_eq!(a.len(), 4, "{free}");
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x[0], y[0]);
        let (cd_free, cd_trip) = (x[2].as_f64().unwrap(), y[2].as_f64().unwrap());
        assert!(
            cd_trip > 1.3 * cd_free,
            "α {}: {cd_trip} vs {cd_free}",
            x[0]
        );
    }
    let e = fails(&[
        "polar",
        fixture("xfoil/clarky.dat").to_str().unwrap(),
        "--xtr-top",
        "1.5",
        "--work-dir",
        dir.path().join("bad").to_str().unwrap(),
    ]);
    assert!(e.contains("forced transition (top) at 1.5"), "{e}");
}

#[test]
fn missing_xfoil_is_a_clear_error() {
    let e = fails(&[
        "polar",
        fixture("xfoil/clarky.dat").to_str().unwrap(),
        "--xfoil",
        "/nonexistent/xfoil",
        "--work-dir",
        std::env::temp_dir().join("tailless-nox").to_str().unwrap(),
    ]);
    assert!(e.contains("cannot start Xfoil"), "{e}");
}

/// A file Xfoil cannot read as an airfoil leaves its setup to the main menu, which
/// would wait for ever: it is an error at once, with what Xfoil said, not a timeout.
#[test]
fn an_unreadable_airfoil_fails_at_once() {
    if !have("xfoil") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let foil = dir.path().join("bad.dat");
    std::fs::write(&foil, "GARBAGE\n1 2 3\nfoo bar\n").unwrap();
    let start = std::time::Instant::now();
    let e = fails(&[
        "polar",
        foil.to_str().unwrap(),
        "--alpha",
        "0..2:1",
        "--work-dir",
        dir.path().join("w").to_str().unwrap(),
    ]);
    assert!(e.contains("did not take its setup commands"), "{e}");
    assert!(e.contains("not recognized"), "{e}");
    assert!(start.elapsed().as_secs() < 10, "{:?}", start.elapsed());
}

/// Seven short sessions on two threads, ten times over, all on the process's one
/// virtual display: one starting as the last left it must still open it (an X server
/// resets when its last client leaves, unless told not to; a session starting during
/// the reset died with "Cannot open display" in half the runs of these seven on MH 78;
/// the race needs two sessions at once, and was not seen with the Clark Y's timing).
#[test]
fn short_sessions_back_to_back_all_open_the_display() {
    if !have("xfoil") || !have("Xvfb") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for _ in 0..10 {
        let mut cmd = tailless();
        cmd.env_remove("DISPLAY").env("RAYON_NUM_THREADS", "2");
        let out = json_from(
            cmd,
            &[
                "polar",
                fixture("airfoils/mh78.dat").to_str().unwrap(),
                "--re",
                "500000,600000,700000,800000,900000,1000000,1100000",
                "--alpha",
                "0..0:0.5",
                "--work-dir",
                dir.path().to_str().unwrap(),
            ],
        );
        assert_eq!(out["polars"].as_array().map(Vec::len), Some(7), "{out}");
    }
}
