use super::*;

/// Real-program tests run where the program is installed; CI installs them and sets
/// TAILLESS_REQUIRE_TOOLS=1, so there a missing program fails instead of skipping.
pub fn have(program: &str) -> bool {
    let found = tailless::tools::on_path(program).is_some();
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
    let expected = tailless::aero::polar::parse_pacc(&fixture_text, "fixture").unwrap();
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
