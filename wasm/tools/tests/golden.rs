//! The browser API's golden file, natively: what the host's session gives for
//! [`golden_cases`] is `golden-api.json` (`UPDATE_GOLDEN=1` rewrites it). The f32 core's;
//! the f64 core refuses the example bundle by name.
#![cfg(not(target_arch = "wasm32"))]

use tailless_wasm::{Calculator, golden_cases};

#[test]
fn the_golden_file_is_the_hosts() {
    if core::mem::size_of::<tailless_core::Real>() != 4 {
        return;
    }
    let Ok(mut calc) = Calculator::new() else {
        panic!("the ITU calculator did not start")
    };
    let Ok(got) = golden_cases(&mut calc) else {
        panic!("a golden case failed")
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden-api.json");
    let text = serde_json::to_string_pretty(&got).unwrap() + "\n";
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(path, &text).unwrap();
    }
    let want = std::fs::read_to_string(path).unwrap();
    assert!(
        text == want,
        "golden-api.json differs from the host's session: UPDATE_GOLDEN=1 after checking why"
    );
}
