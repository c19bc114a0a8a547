//! The page's propeller spec is read as strictly as the project's files: a misspelt field
//! is an error naming it, not a default.

use tailless_wasm_tools::workshop::PropellerGeometry;

#[test]
fn a_propeller_spec_with_an_unknown_field_is_refused_by_name() {
    let good = r#"{"diameter_m": 0.254, "pitch_m": 0.1524, "blades": 3, "style": "apce",
                   "rpm": "3000..6000:1500", "advance_ratio": "0..0.5:0.1"}"#;
    assert!(serde_json::from_str::<PropellerGeometry>(good).is_ok());
    let typo = good.replace("\"blades\"", "\"blade_count\"");
    let Err(e) = serde_json::from_str::<PropellerGeometry>(&typo) else {
        panic!("a spec with blade_count read")
    };
    assert!(e.to_string().contains("blade_count"), "{e}");
}
