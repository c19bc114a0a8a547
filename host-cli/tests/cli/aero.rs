use super::polar::have;
use super::*;
use tailless::tools::avl::{Backend, Case, parse};

fn optvl() -> bool {
    if !have("python3") {
        return false;
    }
    let ok = std::process::Command::new("python3")
        .args(["-c", "import optvl"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var_os("TAILLESS_REQUIRE_TOOLS").is_none(),
            "optvl is required (TAILLESS_REQUIRE_TOOLS) but does not import"
        );
        eprintln!("optvl not installed: test skipped");
    }
    ok
}

#[test]
fn optvl_reproduces_the_avl_executable_on_the_fixture_deck() {
    if !optvl() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for f in ["itu_tailless.avl", "itu_tailless.mass", "mh78.dat"] {
        std::fs::copy(fixture(&format!("avl/{f}")), dir.path().join(f)).unwrap();
    }
    let backend = Backend::find(None, std::time::Duration::from_secs(60)).unwrap();
    // The fixture's case: trimmed at V 25 m/s, ρ 1.19, CL 0.2627.
    let batch = backend
        .run(
            dir.path(),
            "itu_tailless.avl",
            Some("itu_tailless.mass"),
            &[Case::trim("fixture", 25.0, 1.19, 0.2627, true)],
        )
        .unwrap();
    let s = batch.results[0].as_ref().unwrap();
    let exe =
        parse::total_forces(&std::fs::read_to_string(fixture("avl/trim_V25_ft.txt")).unwrap())
            .unwrap();
    let (_, xnp) =
        parse::stability(&std::fs::read_to_string(fixture("avl/trim_V25_st.txt")).unwrap())
            .unwrap();
    assert!(
        (s.alpha_deg - exe.alpha_deg).abs() < 2e-4,
        "{} vs {}",
        s.alpha_deg,
        exe.alpha_deg
    );
    assert!((s.controls["elevon"] - exe.controls["elevon"]).abs() < 2e-4);
    assert!(
        (s.cdff - exe.cdff).abs() < 1e-6,
        "{} vs {}",
        s.cdff,
        exe.cdff
    );
    assert!((s.xnp_m - xnp).abs() < 1e-5);
    // Modes: roll, short period and phugoid agree (the Dutch roll does not, see README).
    let eig =
        parse::eigenvalues(&std::fs::read_to_string(fixture("avl/trim_V25_eig.txt")).unwrap())
            .unwrap();
    let close = |a: (f64, f64)| {
        s.eigenvalues.iter().any(|b| {
            (a.0 - b.0).abs() < 0.05 * a.0.abs().max(0.01) + 0.01
                && (a.1 - b.1).abs() < 0.02 * a.1.abs() + 0.01
        })
    };
    for mode in [eig[0], eig[1], eig[6]] {
        assert!(close(mode), "mode {mode:?} not in {:?}", s.eigenvalues);
    }
}

#[test]
fn trimmed_itu_aircraft_from_its_definition() {
    if !optvl() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let ac = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/itu-tailless/aircraft.toml");
    let v = json(&[
        "aero",
        ac.to_str().unwrap(),
        "--trim",
        "--airspeed",
        "65ft/s",
        "--altitude",
        "1000ft",
        "--work-dir",
        dir.path().to_str().unwrap(),
    ]);
    for key in [
        "alpha_deg",
        "elevon_deg",
        "cl",
        "cdi",
        "cm",
        "xnp_m",
        "static_margin",
    ] {
        assert!(v[key].is_number(), "{key} in {v}");
    }
    assert!(v["eigenvalues"].as_array().unwrap().len() >= 8);
    // Level flight: CL = W/(qS) with 7.573 kg at 19.81 m/s, ρ 1.1896: 0.418.
    assert!((f(&v, "cl") - 0.418).abs() < 0.002, "{v}");
    assert!(f(&v, "cm").abs() < 1e-6);
    // Our deck of the same wing puts the neutral point where AVL 3.40 did on the
    // fixture's hand-written deck (0.2271 m) within 2 mm, and so the margin near 10 %.
    assert!((f(&v, "xnp_m") - 0.2271).abs() < 0.002, "{v}");
    assert!((f(&v, "static_margin") - 0.10).abs() < 0.01);
    // Stable modes only: every real part negative.
    for e in v["eigenvalues"].as_array().unwrap() {
        assert!(e[0].as_f64().unwrap() < 0.0, "{e}");
    }
    let deck = std::fs::read_to_string(dir.path().join("aircraft.avl")).unwrap();
    assert!(deck.contains("YDUPLICATE") && deck.contains("elevon  1.0  0.7500"));
    assert!(
        deck.matches("aileron").count() == 2,
        "elevon as elevon + aileron at both ends"
    );
}

#[test]
fn banked_turn_and_climb_trim() {
    if !optvl() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let ac = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/itu-tailless/aircraft.toml");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "aero",
            ac.to_str().unwrap(),
            "--trim",
            "--airspeed",
            "20",
            "--work-dir",
            dir.path().to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        json(&args)
    };
    let level = run(&[]);
    let turn = run(&["--bank", "30deg"]);
    let climb = run(&["--climb-angle", "10deg"]);
    // CL carries 1/cos φ in the turn and cos γ in the climb.
    assert!((f(&turn, "cl") / f(&level, "cl") - 1.0 / 30f64.to_radians().cos()).abs() < 1e-6);
    assert!((f(&climb, "cl") / f(&level, "cl") - 10f64.to_radians().cos()).abs() < 1e-6);
    // The turn needs aileron against the roll damping of the outer wing; level flight none.
    assert!(f(&level, "aileron_deg").abs() < 1e-6);
    assert!(f(&turn, "aileron_deg").abs() > 0.05, "{turn}");
    assert!(f(&turn, "alpha_deg") > f(&level, "alpha_deg"));
}

/// A stand-in `avl`: answers `ft`/`st`/`fs` and `MODE`'s `w` with the AVL 3.40 fixture
/// listings, so the executable backend's script, files and parsing are exercised here.
fn fake_avl(dir: &Path) -> PathBuf {
    let fx = |n: &str| fixture(&format!("avl/{n}")).display().to_string();
    let script = format!(
        "#!/bin/sh\nwant_eig=\nwhile read -r cmd arg; do\n  if [ -n \"$want_eig\" ]; then cp '{eig}' \"$cmd\"; want_eig=; continue; fi\n  case \"$cmd\" in\n    ft) cp '{ft}' \"$arg\";;\n    st) cp '{st}' \"$arg\";;\n    fs) cp '{fs}' \"$arg\";;\n    w) want_eig=1;;\n    quit) exit 0;;\n  esac\ndone\n",
        eig = fx("trim_V25_eig.txt"),
        ft = fx("trim_V25_ft.txt"),
        st = fx("trim_V25_st.txt"),
        fs = fx("trim_V25_fs.txt"),
    );
    stand_in(dir, "avl", &script)
}

#[test]
fn avl_executable_backend_script_files_and_results() {
    let dir = tempfile::tempdir().unwrap();
    let exe = fake_avl(dir.path());
    let work = dir.path().join("w");
    let ac = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/itu-tailless/aircraft.toml");
    let v = json(&[
        "aero",
        ac.to_str().unwrap(),
        "--trim",
        "--airspeed",
        "25",
        "--avl",
        exe.to_str().unwrap(),
        "--work-dir",
        work.to_str().unwrap(),
    ]);
    assert!(v["backend"].as_str().unwrap().starts_with("avl executable"));
    // The listings are the fixture's: the parsed values are its printed ones.
    assert_eq!(f(&v, "alpha_deg"), 3.3102);
    assert_eq!(f(&v, "elevon_deg"), 2.72668);
    assert_eq!(f(&v, "xnp_m"), 0.227136);
    assert_eq!(v["eigenvalues"].as_array().unwrap().len(), 8);
    assert_eq!(v["strips"].as_array().unwrap().len(), 26);
    let stdin = std::fs::read_to_string(work.join("avl_stdin.txt")).unwrap();
    assert!(stdin.starts_with("load aircraft.avl\nmass aircraft.mass\nmset 0\noper\nc1\nv 25\n"));
    assert!(stdin.contains("d1 pm 0\nd2 rm 0\nx\nx\n"), "{stdin}");
}

#[test]
fn missing_optvl_says_what_to_install() {
    let dir = tempfile::tempdir().unwrap();
    let py = stand_in(
        dir.path(),
        "python3",
        "#!/bin/sh\necho \"ModuleNotFoundError: No module named 'optvl'\" >&2\nexit 1\n",
    );
    let ac = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/itu-tailless/aircraft.toml");
    let e = fails(&[
        "aero",
        ac.to_str().unwrap(),
        "--trim",
        "--python",
        py.to_str().unwrap(),
        "--work-dir",
        dir.path().join("w").to_str().unwrap(),
    ]);
    assert!(e.contains("pip install optvl"), "{e}");
}
