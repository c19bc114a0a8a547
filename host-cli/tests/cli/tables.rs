use super::polar::have;
use super::*;

fn itu() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/itu-tailless")
}

#[test]
fn committed_bundle_flies_the_mission_without_external_programs() {
    if std::mem::size_of::<tailless_core::Real>() == 8 {
        // The committed bundle is the f32 core's; an f64 core refuses it by name.
        let e = fails(&[
            "mission",
            "--vehicle",
            itu().join("bundle.bin").to_str().unwrap(),
            "--mission",
            itu().join("mission.toml").to_str().unwrap(),
        ]);
        assert!(e.contains("32-bit core"), "{e}");
        return;
    }
    let dir = itu();
    let v = json(&[
        "mission",
        "--vehicle",
        dir.join("bundle.bin").to_str().unwrap(),
        "--mission",
        dir.join("mission.toml").to_str().unwrap(),
    ]);
    let t = f(&v, "total_time_s");
    // 16 762 s on the committed bundle (16 697 s on the propeller map of one section
    // along the blade, 16 717 s before the trimmed CD's Reynolds axis; the hand-made
    // analytic polar gives 16 098 s).
    assert!((t - 16_762.0).abs() < 60.0, "{t}");
    // The CLmax table reaches the ceiling search's top: at full throttle the wing still
    // climbs 100 ft/min at 10 000 m (this failed past 6000 m when the table ended there).
    let bundle = dir.join("bundle.bin");
    let c = json(&[
        "performance",
        "ceiling",
        "--vehicle",
        bundle.to_str().unwrap(),
    ]);
    assert_eq!(c["at_search_limit"], true, "{c}");
    let c = json(&[
        "performance",
        "ceiling",
        "--vehicle",
        bundle.to_str().unwrap(),
        "--throttle",
        "0.7",
    ]);
    // 3217 m (2660 m on the propeller map of one section along the blade, whose thrust
    // at high advance ratio was lower).
    assert!((f(&c, "ceiling_m") - 3217.0).abs() < 50.0, "{c}");
    let twin: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("bundle.json")).unwrap()).unwrap();
    let h = &twin["headline"];
    assert!((f(h, "xnp_m") - 0.2268).abs() < 1e-3);
    assert!((f(h, "static_margin") - 0.098).abs() < 0.005);
    let prov = std::fs::read_to_string(dir.join("provenance.toml")).unwrap();
    assert!(prov.contains("avl = \"optvl") && prov.contains("[inputs]"));
    // A freezing sea-level day (0 °C, Table 12's 32 °F) and a cold one (−25 °C) read
    // inside the CLmax table's viscosity axis: its cold-day row (−30 °C) covers them. From
    // +2.7 °C down they fell outside it before that row.
    let tmp = tempfile::tempdir().unwrap();
    let mission = std::fs::read_to_string(dir.join("mission.toml")).unwrap();
    for offset in ["-15.15 K", "-40 K"] {
        let m = tmp.path().join("cold.toml");
        std::fs::write(
            &m,
            mission.replace(
                "temperature_offset = \"0 K\"",
                &format!("temperature_offset = \"{offset}\""),
            ),
        )
        .unwrap();
        let v = json(&[
            "mission",
            "--vehicle",
            dir.join("bundle.bin").to_str().unwrap(),
            "--mission",
            m.to_str().unwrap(),
        ]);
        assert!(f(&v, "total_time_s") > 10_000.0, "{offset}: {v}");
    }
}

#[test]
fn tables_reproduce_the_committed_bundle_then_hit_the_cache() {
    if !have("xfoil") || !have("python3") {
        return;
    }
    let out = tempfile::tempdir().unwrap();
    let ac = itu().join("aircraft.toml");
    let cold = json(&[
        "tables",
        ac.to_str().unwrap(),
        "-o",
        out.path().to_str().unwrap(),
    ]);
    assert_eq!(cold["cache_hits"], 0);
    let committed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(itu().join("bundle.json")).unwrap()).unwrap();
    let (h, c) = (&cold["headline"], &committed["headline"]);
    for key in ["xnp_m", "static_margin", "cd0_a", "cd0_b", "k2"] {
        assert!(
            (f(h, key) / f(c, key) - 1.0).abs() < 1e-6,
            "{key}: {} vs {}",
            h[key],
            c[key]
        );
    }
    let (s, sc) = (&h["sea_level_stall"], &c["sea_level_stall"]);
    assert!((f(s, "cl_max") - f(sc, "cl_max")).abs() < 1e-6);
    // Nothing changed: every external run comes from the cache (how long that takes is
    // not asserted here: a loaded CI machine makes a timed test flaky).
    let warm = json(&[
        "tables",
        ac.to_str().unwrap(),
        "-o",
        out.path().to_str().unwrap(),
    ]);
    assert_eq!(warm["cache_hits"], warm["external_runs"]);
    strip_profile_drag(out.path());
    // Another AVL into the same folder: the cache holds optvl's answers, which are not
    // this backend's, so the given executable runs (and its provenance would name it).
    let bin = tempfile::tempdir().unwrap();
    let exe = stand_ins::avl(bin.path(), stand_ins::Build::default());
    let other = tailless()
        .args([
            "tables",
            ac.to_str().unwrap(),
            "-o",
            out.path().to_str().unwrap(),
        ])
        .args(["--avl", exe.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    let ran = out.path().join("work/avl/avl_stdin.txt");
    assert!(
        ran.exists(),
        "the AVL given was never run: {}",
        String::from_utf8_lossy(&other.stderr)
    );
    if other.status.success() {
        let v: Value = serde_json::from_slice(&other.stdout).unwrap();
        assert!(
            v["cache_hits"].as_u64() < warm["cache_hits"].as_u64(),
            "{v}"
        );
    }
    let stall = json(&[
        "stall",
        ac.to_str().unwrap(),
        "--altitude",
        "0",
        "--work-dir",
        out.path().to_str().unwrap(),
    ]);
    assert!((f(&stall, "clmax") - f(s, "cl_max")).abs() < 1e-9);
    assert!((f(&stall, "stall_speed_m_s") - f(s, "stall_speed_m_s")).abs() < 1e-9);
}

/// The wing's profile drag strip by strip (issue 16) on the ITU run in `out`: at the
/// loiter CL 0.4 (19.96 m/s, sea level, elevon +1.1°) 0.01153, 0.01173 with the elevon's
/// strips on the plain section, against the buildup's 0.00986 (AeroSandbox's AeroBuildup,
/// on NeuralFoil, puts it at 0.0117 at CL 0.418, 65 ft/s, 1000 ft); rising with CL as the
/// sections leave their laminar bucket; an inboard strip's cd as Xfoil gives it when run
/// at that strip's own Reynolds number and read at its cl; stall with the elevon's clmax
/// as deflected first reached on the elevon; `--viscous strips` flying the mission.
fn strip_profile_drag(out: &Path) {
    let read = || -> Value {
        serde_json::from_str(&std::fs::read_to_string(out.join("bundle.json")).unwrap()).unwrap()
    };
    let twin = read();
    let p = &twin["profile_drag"];
    let l = &p["loiter"];
    // The plain run: every strip on its plain section (no deflected polars run).
    assert_eq!(p["deflected_polars"], false);
    assert!((f(l, "cl") - 0.4).abs() < 1e-6, "{l}");
    assert!((f(&l["strips"], "cd") / 0.011_73 - 1.0).abs() < 0.01, "{l}");
    assert!(
        (f(l, "buildup_wing_cd") / 0.009_86 - 1.0).abs() < 0.01,
        "{l}"
    );
    assert_eq!(l["strips"]["clamped"], 0);
    let rows = p["rows"].as_array().unwrap();
    let rising: Vec<f64> = rows
        .iter()
        .filter(|r| (0.15..=1.1).contains(&f(r, "cl")))
        .map(|r| f(r, "strips_cd"))
        .collect();
    assert!(
        rising.len() > 15 && rising.windows(2).all(|w| w[1] > w[0]),
        "{rising:?}"
    );
    // The outermost strip off the elevon (which starts at 0.4 of the semispan, 0.52 m):
    // Xfoil at its own Reynolds number, cd read at its cl between α points.
    let strip = l["strips"]["strips"]
        .as_array()
        .unwrap()
        .iter()
        .rfind(|s| f(s, "y_m") < 0.5)
        .unwrap()
        .clone();
    let (re, cl, cd) = (f(&strip, "reynolds"), f(&strip, "cl"), f(&strip, "cd"));
    let work = out.join("by-hand");
    let v = json(&[
        "polar",
        itu().join("mh78.dat").to_str().unwrap(),
        "--re",
        &format!("{re:.0}"),
        "--alpha",
        "-3..6:0.25",
        "--work-dir",
        work.to_str().unwrap(),
    ]);
    let pts: Vec<(f64, f64)> = v["polars"][0]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r[1].as_f64().unwrap(), r[2].as_f64().unwrap()))
        .collect();
    let k = pts
        .windows(2)
        .position(|w| w[0].0 <= cl && cl <= w[1].0)
        .unwrap();
    let (a, b) = (pts[k], pts[k + 1]);
    let by_hand = a.1 + (cl - a.0) / (b.0 - a.0) * (b.1 - a.1);
    assert!(
        (cd / by_hand - 1.0).abs() < 0.03,
        "Re {re:.0} cl {cl}: {cd} vs Xfoil {by_hand}"
    );
    // `--viscous strips`: the elevon's polars run deflected (−15° … +10°, the trims'
    // range), its strips at the trim's +1.1° read between them: 0.01153 at loiter.
    let bundle = json(&[
        "tables",
        itu().join("aircraft.toml").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--viscous",
        "strips",
    ]);
    let twin = read();
    let p = &twin["profile_drag"];
    assert_eq!(p["deflected_polars"], true);
    assert!(
        (f(&p["loiter"]["strips"], "cd") / 0.011_53 - 1.0).abs() < 0.01,
        "{}",
        p["loiter"]
    );
    assert!(bundle["notes"].as_array().is_some());
    let svg = std::fs::read_to_string(out.join("profile.svg")).unwrap();
    assert!(svg.contains("strip by strip") && svg.contains("Loiter CD by part"));
    // Sea-level stall strip by strip: with the elevon's clmax as deflected (−9°), the first
    // strip to reach it is on the elevon; with plain sections, inboard.
    let stall = p["stall"].as_array().unwrap();
    let (with, plain) = (&stall[0], &stall[1]);
    assert_eq!(
        (with["deflected"].as_bool(), plain["deflected"].as_bool()),
        (Some(true), Some(false))
    );
    assert!(
        f(with, "limiting_y_m") > 0.52 && f(plain, "limiting_y_m") < 0.52,
        "{with} {plain}"
    );
    assert!(
        (f(with, "cl_max") - 1.213).abs() < 0.01
            && (f(with, "stall_speed_m_s") - 11.47).abs() < 0.05
    );
    // The bundle's CLmax table is the strips' (deflected) at every row: the −30 °C sea
    // level day, then −1000 m to 10 000 m. Sea level's is the stall above, and it falls
    // faster with altitude than the MAC fit's (1.107 against 1.138 at 6000 m).
    let table = twin["tables"]["stall"].as_array().unwrap();
    assert_eq!(table.len(), 13);
    assert!(table.iter().all(|s| s["method"] == "strips"));
    assert_eq!(
        (
            f(&table[0], "temperature_offset_k"),
            f(&table[0], "altitude_m")
        ),
        (-45.0, 0.0)
    );
    assert!((f(&table[2], "cl_max") - f(with, "cl_max")).abs() < 1e-9);
    assert_eq!(f(&table[8], "altitude_m"), 6000.0);
    assert!(
        (f(&table[8], "cl_max") - 1.107).abs() < 0.01,
        "{}",
        table[8]
    );
    // The trimmed CD table against Reynolds number: at the loiter CL, the drag falls
    // from the lowest column to the highest (the strips' sections' Reynolds effect).
    let cols = twin["tables"]["trimmed_reynolds_columns"]
        .as_array()
        .unwrap();
    let rows = twin["tables"]["trimmed_cd_by_reynolds"].as_array().unwrap();
    let at_loiter = rows[7].as_array().unwrap();
    assert_eq!((cols.len(), at_loiter.len()), (8, 8));
    let (lo, hi) = (
        at_loiter[0].as_f64().unwrap(),
        at_loiter[7].as_f64().unwrap(),
    );
    assert!(lo > 1.1 * hi && hi > 0.015, "{lo} {hi}");
    // The stick-fixed polar fitted to the stick-fixed strips: a parabola follows the
    // laminar section's drag to 3.5 % rms (8.5 % worst) along the level-flight envelope.
    let q = &p["stick_fixed"];
    assert!(
        f(q, "rms_rel_error") < 0.04 && f(q, "max_rel_error") < 0.10,
        "{q}"
    );
    assert!((f(&twin["vehicle"]["aero"]["stick_fixed"], "k2") - f(q, "k2")).abs() < 1e-6);
    // The strips' drag in the bundle: the mission 6.3 % shorter than on the buildup's.
    let m = json(&[
        "mission",
        "--vehicle",
        out.join("bundle.bin").to_str().unwrap(),
        "--mission",
        itu().join("mission.toml").to_str().unwrap(),
    ]);
    let t = f(&m, "total_time_s");
    assert!((t - 15_642.0).abs() < 60.0, "{t}");
}

/// A run that fails leaves the old bundle: Xfoil missing, or polars to the stall asked
/// with the strips' drag (which reads the whole of each polar; refused before any
/// program runs).
#[test]
fn a_failed_run_leaves_the_old_bundle() {
    let out = tempfile::tempdir().unwrap();
    std::fs::write(out.path().join("bundle.bin"), b"old").unwrap();
    for (extra, says) in [
        (&[][..], "Xfoil"),
        (
            &["--viscous", "strips", "--polars", "to-stall"][..],
            "strips' drag reads whole polars",
        ),
    ] {
        let ac = itu().join("aircraft.toml");
        let mut args = vec![
            "tables",
            ac.to_str().unwrap(),
            "-o",
            out.path().to_str().unwrap(),
        ];
        args.extend(["--xfoil", "/nonexistent/xfoil"]);
        args.extend(extra);
        let e = fails(&args);
        assert!(e.contains(says), "{e}");
        assert_eq!(
            std::fs::read(out.path().join("bundle.bin")).unwrap(),
            b"old"
        );
    }
}

/// A drive file the stages cannot use is said before any program starts: with Xfoil and
/// AVL pointed at nothing, the error is the drive's (its field and value), and no work
/// directory is made. Before the pipeline took its inputs as values, the drive was first
/// read after the last AVL case.
#[test]
fn a_bad_drive_file_is_refused_before_any_program() {
    let dir = tempfile::tempdir().unwrap();
    for f in [
        "aircraft.toml",
        "mh78.dat",
        "mission.toml",
        "prop_12x8_map.csv",
    ] {
        std::fs::copy(itu().join(f), dir.path().join(f)).unwrap();
    }
    let drive = std::fs::read_to_string(itu().join("drive.toml")).unwrap();
    let bad = drive.replacen("series = 5", "series = 0", 1);
    assert_ne!(bad, drive, "the drive file's series line moved");
    std::fs::write(dir.path().join("drive.toml"), bad).unwrap();
    let out = dir.path().join("out");
    let started = std::time::Instant::now();
    let e = fails(&[
        "tables",
        dir.path().join("aircraft.toml").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--xfoil",
        "/nonexistent/xfoil",
        "--avl",
        "/nonexistent/avl",
    ]);
    assert!(e.contains("drive file") && e.contains("series"), "{e}");
    assert!(
        !out.join("work").exists(),
        "a program's work directory was made"
    );
    assert!(started.elapsed().as_secs_f64() < 5.0);
}

#[test]
fn a_wing_the_elevon_cannot_trim_to_stall_stalls_stick_fixed() {
    if !have("xfoil") || !have("python3") {
        return;
    }
    let out = tempfile::tempdir().unwrap();
    let ac = fixture("aircraft/nose_heavy.toml");
    let v = json(&[
        "tables",
        ac.to_str().unwrap(),
        "-o",
        out.path().to_str().unwrap(),
    ]);
    let s = &v["headline"]["sea_level_stall"];
    assert_eq!(s["method"], "stick-fixed", "{v}");
    assert!((0.8..1.5).contains(&f(s, "cl_max")), "{s}");
    assert!(f(&v["headline"], "static_margin") > 0.15);
    // AVL sections at the root, the panel break, the elevon's ends (its outer end is the
    // aileron's inner one) and the tip; the outer ones carry the Clark Y tip airfoil.
    let deck = std::fs::read_to_string(out.path().join("work/avl/aircraft.avl")).unwrap();
    assert_eq!(deck.matches("\nSECTION").count(), 5, "{deck}");
    assert!(
        deck.contains("af0_MH_78") && deck.contains("af1_CLARK_Y"),
        "{deck}"
    );
}
