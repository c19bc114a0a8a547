//! The host's golden vectors against `tests/golden/core-f32.txt`: exact bits for the
//! default f32 core, within 1e-5 relative for the f64 feature. Regenerate (after a deliberate
//! model change) with `TAILLESS_BLESS=1 cargo test -p tailless-tests`.

use std::fmt::Write;
use tailless_core::Real;
use tailless_core::math::Scalar;

fn render() -> String {
    let mut out = String::new();
    tailless_tests::for_each_case(|name, k, v| {
        let _ = writeln!(
            out,
            "{name}[{k}] {:08x} {v:e}",
            (v.to_f64() as f32).to_bits()
        );
    });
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
    assert_eq!(golden.lines().count(), actual.lines().count());
    for (g, a) in golden.lines().zip(actual.lines()) {
        assert!(!a.contains("NaN"), "a golden case failed to evaluate: {a}");
        if f32_core {
            assert_eq!(g, a, "f32 results must be bit-identical");
        } else {
            let gv: f64 = g.rsplit(' ').next().unwrap().parse().unwrap();
            let av: f64 = a.rsplit(' ').next().unwrap().parse().unwrap();
            assert!((gv - av).abs() <= 1e-5 * gv.abs() + 1e-12, "{g} vs {a}");
        }
    }
}
