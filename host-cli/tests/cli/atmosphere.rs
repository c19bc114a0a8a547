use super::*;

#[test]
fn the_issue_example_prints_every_field() {
    let v = json(&[
        "atmosphere",
        "--altitude",
        "1000ft",
        "--temperature-offset",
        "10",
    ]);
    // The exact bits are the f32 core's; the f64 build is checked by the tolerances below.
    if std::mem::size_of::<tailless_core::Real>() == 4 {
        insta::assert_json_snapshot!(v);
    }
    assert!((f(&v, "altitude_m") - 304.8).abs() < 1e-4);
    assert!((f(&v, "density_kg_m3") - 1.149_389).abs() < 5e-6);
}

#[test]
fn units_convert_and_negative_values_parse() {
    let a = json(&[
        "atmosphere",
        "--altitude",
        "3.048km",
        "--temperature-offset",
        "-18F",
    ]);
    let b = json(&[
        "atmosphere",
        "--altitude",
        "10000ft",
        "--temperature-offset",
        "-10",
    ]);
    assert_eq!(a, b);
    let text = tailless()
        .args(["atmosphere", "--altitude", "500"])
        .output()
        .unwrap();
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("density") && text.contains("kg/m³"), "{text}");
}

#[test]
fn out_of_range_and_bad_units_name_the_problem() {
    let e = fails(&["atmosphere", "--altitude", "60km"]);
    assert!(e.contains("60000") && e.contains("47000"), "{e}");
    let e = fails(&["atmosphere", "--altitude", "10 furlongs"]);
    assert!(e.contains("furlongs") && e.contains("ft"), "{e}");
}
