//! wasm-bindgen tests, run on wasm32 under node (`wasm-bindgen-test-runner`): the core's
//! golden vectors bit for bit, and the browser API's golden file, through the same
//! `Calculator` JavaScript calls.
#![cfg(target_arch = "wasm32")]

use tailless_wasm::{Calculator, golden_cases};
use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test]
fn golden_vectors_are_bit_identical_to_the_hosts() {
    let mut text = String::new();
    tailless_tests::render(&mut text).unwrap();
    let got: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    let want: Vec<&str> = include_str!("../../tests/golden/core-f32.txt")
        .lines()
        .collect();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g, w);
    }
}

#[wasm_bindgen_test]
fn the_api_gives_the_golden_file() {
    let mut calc = Calculator::new().unwrap();
    let got = golden_cases(&mut calc).unwrap();
    let want: serde_json::Value = serde_json::from_str(include_str!("golden-api.json")).unwrap();
    for (case, value) in want.as_object().unwrap() {
        assert_eq!(&got[case], value, "{case}");
    }
}

#[wasm_bindgen_test]
fn bad_input_is_an_error_not_a_trap() {
    let mut calc = Calculator::new().unwrap();
    assert!(calc.at_throttle(1.5, 10.0, 0.0, 0.0, 0.0).is_err());
    assert!(calc.at_thrust(5.0, 10.0, 0.0, 0.0, -1.0).is_err());
    let bundle = include_bytes!("../../tables/itu-tailless/bundle.bin");
    assert!(calc.load_bundle(&bundle[..100], "cut.bin").is_err());
    assert!(calc.load_bundle(bundle, "bundle.bin").is_ok());
    assert!(calc.set_propeller(r#"{"diameter_m": 0.254}"#).is_err());
}
