//! The browser API's golden file, natively: what the page's two modules give for
//! [`page::golden_cases`] is `golden-api.json` (`UPDATE_GOLDEN=1` rewrites it). The f32
//! core's; the f64 core refuses the example bundle by name.
#![cfg(not(target_arch = "wasm32"))]

mod page;

#[test]
fn the_golden_file_is_the_hosts() {
    if core::mem::size_of::<tailless_core::Real>() != 4 {
        return;
    }
    let Ok(mut p) = page::Page::itu() else {
        panic!("the ITU page did not start")
    };
    let got = match page::golden_cases(&mut p) {
        Ok(v) => v,
        Err(e) => panic!("a golden case failed: {e}"),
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
