use super::polar::have;
use super::*;
use tailless_drivers::avl::{Backend, Case, parse};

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

/// The fixture deck, its airfoil and its mass file, as AVL's input in memory.
fn fixture_input() -> tailless_drivers::avl::Input {
    let read = |f: &str| std::fs::read_to_string(fixture(&format!("avl/{f}"))).unwrap();
    tailless_drivers::avl::Input {
        deck: tailless_drivers::avl::deck::Deck {
            avl: read("itu_tailless.avl"),
            airfoils: vec![("mh78.dat".into(), read("mh78.dat"))],
        },
        mass: Some(read("itu_tailless.mass")),
    }
}

#[test]
fn optvl_reproduces_the_avl_executable_on_the_fixture_deck() {
    if !optvl() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let backend = Backend::find(None, std::time::Duration::from_secs(60)).unwrap();
    // The fixture's case: trimmed at V 25 m/s, ρ 1.19, CL 0.2627.
    let batch = backend
        .run(
            dir.path(),
            &fixture_input(),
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
    // With the trailing-leg forces pinned on (as the executable has them), the lateral
    // derivatives are the executable's within 0.5 % (it is single precision) — with them
    // off, Clb would be −0.01466 against −0.03256, Cnp −0.0223 against −0.0256.
    let (listing, _) =
        parse::stability(&std::fs::read_to_string(fixture("avl/trim_V25_st.txt")).unwrap())
            .unwrap();
    for key in [
        "CLa", "Cma", "CLq", "Cmq", "CYb", "Clb", "Cnb", "CYp", "Clp", "Cnp", "CYr", "Clr", "Cnr",
    ] {
        let (ours, theirs) = (s.derivatives[key], listing[key]);
        let tol = if key == "CLa" || key == "Cma" || key == "CLq" || key == "Cmq" {
            // Longitudinal: what the fixture's own trim (CL 0.26269, not 0.2627) moves.
            5e-3 * theirs.abs()
        } else {
            5e-3 * theirs.abs() + 1e-5
        };
        assert!(
            (ours - theirs).abs() <= tol,
            "{key}: optvl {ours} vs AVL 3.40 {theirs}"
        );
    }
    // Every mode, named, where the executable has it: within 0.5 % of |λ|.
    let eig =
        parse::eigenvalues(&std::fs::read_to_string(fixture("avl/trim_V25_eig.txt")).unwrap())
            .unwrap();
    let names: Vec<&str> = s.modes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        ["short_period", "phugoid", "roll", "spiral", "dutch_roll"]
    );
    let exe_modes = [eig[1], eig[6], eig[0], eig[5], eig[3]];
    for (m, want) in s.modes.iter().zip(exe_modes) {
        let d = (m.real_per_s - want.0).hypot(m.imag_per_s - want.1);
        assert!(
            d <= 5e-3 * want.0.hypot(want.1) + 2e-4,
            "{}: optvl {} {:+}i vs AVL 3.40 {} {:+}i",
            m.name,
            m.real_per_s,
            m.imag_per_s,
            want.0,
            want.1
        );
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

fn itu_aircraft() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/itu-tailless/aircraft.toml")
}

/// `tailless aero` on the ITU aircraft at 25 m/s through an `avl` executable.
fn aero_with(exe: &Path, work: &Path) -> std::process::Output {
    tailless()
        .args([
            "aero",
            itu_aircraft().to_str().unwrap(),
            "--trim",
            "--airspeed",
            "25",
            "--avl",
            exe.to_str().unwrap(),
            "--work-dir",
            work.to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap()
}

/// [`aero_with`], which must succeed: its one JSON object.
fn aero_json(exe: &Path, work: &Path) -> Value {
    let out = aero_with(exe, work);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_avl_stand_in_behaves_as_the_recorded_program() {
    let dir = tempfile::tempdir().unwrap();
    let exe = stand_ins::avl(dir.path(), stand_ins::Build::default());
    for f in ["itu_tailless.avl", "itu_tailless.mass"] {
        std::fs::copy(fixture(&format!("avl/{f}")), dir.path().join(f)).unwrap();
    }
    let recorded = std::fs::read_to_string(fixture("avl-sessions/plop-headless_stdin.txt"))
        .unwrap()
        .replace("aircraft.", "itu_tailless.");
    // As recorded: with plotting off first it runs to the end and writes every listing …
    let (code, out) = stand_ins::feed(&exe, dir.path(), &recorded);
    assert_eq!(code, Some(0), "{out}");
    assert!(dir.path().join("case0_eig.txt").exists());
    assert!(out.contains("mode 4: -0.168079E-01"));
    // … and without, it aborts at MODE → N as the real one did without a display.
    for s in ["ft", "st", "fs", "eig"] {
        std::fs::remove_file(dir.path().join(format!("case0_{s}.txt"))).unwrap();
    }
    let headless = recorded.strip_prefix("plop\ng\n\n").unwrap();
    let (code, out) = stand_ins::feed(&exe, dir.path(), headless);
    assert_eq!(code, Some(1), "{out}");
    assert!(out.trim_end().ends_with("Cannot open display...aborting"));
    let real_tail =
        std::fs::read_to_string(fixture("avl-sessions/no-display_stdout_tail.txt")).unwrap();
    assert!(
        real_tail
            .trim_end()
            .ends_with("Cannot open display...aborting")
    );
    assert!(!dir.path().join("case0_eig.txt").exists());
}

#[test]
fn avl_executable_backend_runs_headless_and_answers_like_optvl() {
    let dir = tempfile::tempdir().unwrap();
    let exe = stand_ins::avl(dir.path(), stand_ins::Build::default());
    let work = dir.path().join("w");
    let v = aero_json(&exe, &work);
    assert!(
        v["backend"]
            .as_str()
            .unwrap()
            .starts_with("AVL 3.40 executable"),
        "{}",
        v["backend"]
    );
    assert_eq!(v["precision"], "as built (stock AVL 3.40: single)");
    // The listings are the fixture's: the parsed values are its printed ones.
    assert_eq!(f(&v, "alpha_deg"), 3.3102);
    assert_eq!(f(&v, "elevon_deg"), 2.72668);
    assert_eq!(f(&v, "xnp_m"), 0.227136);
    assert_eq!(v["strips"].as_array().unwrap().len(), 26);
    // One set of names, one order of modes, as the optvl backend gives them.
    let d = &v["derivatives"];
    assert_eq!(f(d, "CLa"), 4.804987);
    assert_eq!(f(d, "Clb"), -0.032558);
    assert_eq!(f(d, "Cmd_elevon"), -0.010755);
    assert!(
        d.get("dCL/dalpha").is_none() && d.get("Cmd01").is_none(),
        "{d}"
    );
    let names: Vec<&str> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["short_period", "phugoid", "roll", "spiral", "dutch_roll"]
    );
    assert_eq!(f(&v["modes"][4], "imag_per_s"), 1.5073797);
    let eig = v["eigenvalues"].as_array().unwrap();
    assert_eq!(eig.len(), 8);
    assert_eq!(eig[0][0].as_f64(), Some(-6.9581933), "short period first");
    let stdin = std::fs::read_to_string(work.join("avl_stdin.txt")).unwrap();
    // Plotting off, the stock default for the trailing legs kept (no toggle), and the
    // velocity set after the density in C1.
    assert!(
        stdin.starts_with(
            "plop\ng\n\nload aircraft.avl\nmass aircraft.mass\nmset 0\noper\nc1\nb 0\nd "
        ),
        "{stdin}"
    );
    assert!(stdin.contains("\nv 25\n\na c "), "{stdin}");
    assert!(!stdin.contains("\no\nt\n"), "{stdin}");
    assert!(stdin.contains("d1 pm 0\nd2 rm 0\nx\nx\n"), "{stdin}");
}

#[test]
fn an_avl_that_cannot_run_headless_is_reported_with_its_last_words() {
    let dir = tempfile::tempdir().unwrap();
    let exe = stand_ins::avl(dir.path(), stand_ins::Build::always_plotting());
    let out = aero_with(&exe, &dir.path().join("w"));
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("case0_eig.txt")
            && e.contains("exited with status 1")
            && e.contains("Cannot open display...aborting"),
        "{e}"
    );
}

#[test]
fn trailing_leg_forces_are_pinned_on_whatever_the_build_defaults_to() {
    let dir = tempfile::tempdir().unwrap();
    let exe = stand_ins::avl(
        dir.path(),
        stand_ins::Build {
            trailing_legs: false,
            // Without plotting: the trailing legs alone, whatever the display.
            needs_display: false,
            ..Default::default()
        },
    );
    let work = dir.path().join("w");
    let v = aero_json(&exe, &work);
    // The stock program's lateral answers, not the −0.014663 of a build without them.
    assert_eq!(f(&v["derivatives"], "Clb"), -0.032558);
    assert_eq!(f(&v["modes"][4], "imag_per_s"), 1.5073797);
    let stdin = std::fs::read_to_string(work.join("avl_stdin.txt")).unwrap();
    assert_eq!(stdin.matches("oper\no\nt\n\n\n").count(), 1, "{stdin}");
    let probe = std::fs::read_to_string(work.join("avl_probe_stdout.txt")).unwrap();
    assert!(probe.contains("will be included"), "{probe}");
}

#[test]
fn c1_sets_the_velocity_after_the_density() {
    // A case whose density is not the mass file's (1.19): AVL keeps CL and moves V when
    // the density is set after the velocity, 20 → 26.1 m/s here.
    let dir = tempfile::tempdir().unwrap();
    let exe = stand_ins::avl(dir.path(), stand_ins::Build::default());
    let backend = Backend::choose(Some(exe), None, std::time::Duration::from_secs(30)).unwrap();
    let batch = backend
        .run(
            dir.path(),
            &fixture_input(),
            &[Case::trim("thin air", 20.0, 0.7, 0.4, false)],
        )
        .unwrap();
    assert!(batch.results[0].is_ok(), "{:?}", batch.results[0]);
    let stdout = std::fs::read_to_string(dir.path().join("avl_stdout.txt")).unwrap();
    assert_eq!(parse::c1_setups(&stdout), [(20.0, 0.7)]);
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
