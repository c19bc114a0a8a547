//! wasm-bindgen tests, run on wasm32 under node (`wasm-bindgen-test-runner`): the core's
//! golden vectors bit for bit, and the browser API's golden file from the page's two
//! modules (as Rust libraries on wasm32; their JavaScript calls are wasm/tests/api.mjs's).
#![cfg(target_arch = "wasm32")]

mod page;

use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test]
fn golden_vectors_are_bit_identical_to_the_hosts() {
    let mut text = String::new();
    tailless_tests::render(&mut text).unwrap();
    let got: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    let want: Vec<&str> = include_str!("../../../tests/golden/core-f32.txt")
        .lines()
        .collect();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g, w);
    }
}

#[wasm_bindgen_test]
fn the_api_gives_the_golden_file() {
    let mut p = page::Page::itu().unwrap();
    let got = page::golden_cases(&mut p).unwrap();
    let want: serde_json::Value = serde_json::from_str(include_str!("golden-api.json")).unwrap();
    for (case, value) in want.as_object().unwrap() {
        assert_eq!(&got[case], value, "{case}");
    }
}

#[wasm_bindgen_test]
fn bad_input_is_an_error_not_a_trap() {
    let mut p = page::Page::itu().unwrap();
    let w = tailless_wasm::session::Where {
        altitude_m: 0.0,
        temperature_offset_k: 0.0,
        capacity_used_ah: 0.0,
    };
    assert!(p.propulsion(&w, 10.0, None, Some(1.5)).is_err());
    let bundle = include_bytes!("../../../tables/itu-tailless/bundle.bin");
    assert!(p.load(&bundle[..100], "cut.bin").is_err());
    assert!(p.load(bundle, "bundle.bin").is_ok());
    assert!(
        serde_json::from_str::<tailless_wasm_tools::workshop::PropellerGeometry>(
            r#"{"diameter_m": 0.254}"#
        )
        .is_err()
    );
    assert!(
        p.start_mission("[[segment]]\nkind = \"nowhere\"\n")
            .is_err()
    );
}
