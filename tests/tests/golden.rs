//! The host's golden vectors against `tests/golden/core-f32.txt`: exact bits for the
//! default f32 core, within 1e-5 relative for the f64 feature (which has no ITU or
//! estimator cases: that bundle is the f32 core's, the estimators' runs differ further). Regenerate (after a deliberate
//! model change) with `TAILLESS_BLESS=1 cargo test -p tailless-tests`.

use tailless_core::Real;

fn render() -> String {
    let mut out = String::new();
    tailless_tests::render(&mut out).unwrap();
    out
}

#[test]
fn host_matches_golden_vectors() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/golden/core-f32.txt");
    let actual = render();
    let f32_core = std::mem::size_of::<Real>() == 4;
    if f32_core && std::env::var_os("TAILLESS_BLESS").is_some() {
        std::fs::write(path, &actual).unwrap();
    }
    let golden = std::fs::read_to_string(path).unwrap();
    // The ITU bundle's cases are the f32 core's alone; so are the estimators' (both cells'), whose 180
    // steps through a finite-difference Jacobian leave the f64 core 1e-4 apart, not 1e-5.
    let f32_only = ["itu_", "estimator_", "table_estimator_", "px4_"];
    let golden: Vec<&str> = golden
        .lines()
        .filter(|l| f32_core || !f32_only.iter().any(|p| l.starts_with(p)))
        .collect();
    assert_eq!(golden.len(), actual.lines().count());
    for (g, a) in golden.iter().zip(actual.lines()) {
        assert!(!a.contains("NaN"), "a golden case failed to evaluate: {a}");
        if f32_core {
            assert_eq!(*g, a, "f32 results must be bit-identical");
        } else {
            let gv: f64 = g.rsplit(' ').next().unwrap().parse().unwrap();
            let av: f64 = a.rsplit(' ').next().unwrap().parse().unwrap();
            assert!((gv - av).abs() <= 1e-5 * gv.abs() + 1e-12, "{g} vs {a}");
        }
    }
}
