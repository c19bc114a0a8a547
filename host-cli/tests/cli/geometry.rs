use super::*;

fn itu_aircraft() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tables/itu-tailless/aircraft.toml")
        .display()
        .to_string()
}

#[test]
fn the_itu_wing_meets_its_targets() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("g.svg");
    let v = json(&["geometry", &itu_aircraft(), "--svg", svg.to_str().unwrap()]);
    for key in [
        "area_m2",
        "span_m",
        "aspect_ratio",
        "mac_m",
        "mac_le_x_m",
        "centroid_x_m",
        "c_point_x_m",
        "wetted_area_m2",
        "volume_m3",
    ] {
        assert!(v[key].is_number(), "{key}: {v}");
    }
    // 8.186 ft², AR 8.89; a single trapezoid of taper 0.4265: MAC = (2/3)·c_r·(1+λ+λ²)/(1+λ).
    assert!((f(&v, "area_m2") - 8.186 * 0.3048f64.powi(2)).abs() < 1e-9);
    assert!((f(&v, "aspect_ratio") - 8.89).abs() < 1e-9);
    let b = f(&v, "span_m");
    let cr = 2.0 * f(&v, "area_m2") / (b * 1.4265);
    assert!(
        (f(&v, "mac_m") - 2.0 / 3.0 * cr * (1.0 + 0.4265 + 0.4265f64.powi(2)) / 1.4265).abs()
            < 1e-9
    );
    // C-point = MAC leading edge + MAC/4.
    assert!((f(&v, "c_point_x_m") - f(&v, "mac_le_x_m") - f(&v, "mac_m") / 4.0).abs() < 1e-9);
    // A 14.5 % section wets a little over twice the planform.
    let ratio = f(&v, "wetted_area_m2") / f(&v, "area_m2");
    assert!(ratio > 2.0 && ratio < 2.1, "{ratio}");
    let svg = std::fs::read_to_string(svg).unwrap();
    assert!(svg.contains("MAC") && svg.contains("C-point") && svg.contains("centroid"));
}

#[test]
fn definition_errors_name_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(itu_aircraft()).unwrap();
    let write = |t: &str| {
        let p = dir.path().join("a.toml");
        std::fs::write(&p, t).unwrap();
        p.display().to_string()
    };
    let e = fails(&["geometry", &write(&text)]);
    assert!(e.contains("airfoil file 'mh78.dat' not found"), "{e}");
    std::fs::copy(fixture("airfoils/mh78.dat"), dir.path().join("mh78.dat")).unwrap();
    let e = fails(&[
        "geometry",
        &write(&text.replace("taper = 0.4265", "taper = -0.4")),
    ]);
    assert!(e.contains("taper = -0.4"), "{e}");
    let e = fails(&[
        "geometry",
        &write(&text.replace("sweep = \"15 deg\"", "sweep = \"15 furlongs\"")),
    ]);
    assert!(e.contains("wing.section[0]") && e.contains("sweep"), "{e}");
    let e = fails(&[
        "geometry",
        &write(&text.replace("span = \"1.3 m\"", "span = \"0 m\"")),
    ]);
    assert!(e.contains("span"), "{e}");
    let e = fails(&[
        "geometry",
        &write(&text.replace("twist_pivot", "twist_pivott")),
    ]);
    assert!(e.contains("unknown field 'twist_pivott'"), "{e}");
}

#[test]
fn the_itu_mass_table() {
    let dir = tempfile::tempdir().unwrap();
    let avl = dir.path().join("itu.mass");
    let v = json(&["mass", &itu_aircraft(), "--avl", avl.to_str().unwrap()]);
    assert!((f(&v, "mass_kg") - 7.573).abs() < 1e-9);
    // The CG the file places for a 10 % margin to AVL's neutral point, 0.196565 m.
    let cg = v["cg_m"].as_array().unwrap();
    assert!((cg[0].as_f64().unwrap() - 0.196_565).abs() < 5e-4, "{cg:?}");
    assert!(cg[1].as_f64().unwrap().abs() < 1e-12, "symmetric");
    let j = &v["inertia_kg_m2"];
    // Roll and yaw inertias dominate a flying wing; Iyy is the small one.
    assert!(j[0][0].as_f64().unwrap() > j[1][1].as_f64().unwrap());
    assert!(j[2][2].as_f64().unwrap() > j[0][0].as_f64().unwrap());
    let text = std::fs::read_to_string(avl).unwrap();
    assert!(
        text.contains("Lunit = 1.0 m") && text.contains("! structure") && text.contains("! cell 0")
    );
    // Six components and the ballast, the 20 packed cells in place of "battery", the structure.
    assert_eq!(v["components"].as_array().unwrap().len(), 7 + 20 + 1);
}

#[test]
fn the_itu_cells_pack_inside_the_wing() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("p.svg");
    let v = json(&["pack", &itu_aircraft(), "--svg", svg.to_str().unwrap()]);
    assert_eq!(v["count"], 20, "5S4P");
    assert!((f(&v, "mass_kg") - 20.0 * 0.192).abs() < 1e-9);
    assert!(v["elapsed_ms"].is_number());
    let cells = v["cells"].as_array().unwrap();
    // Mirrored: the cells' CG is on the centre line.
    assert!(v["cg_m"][1].as_f64().unwrap().abs() < 1e-9);
    for c in cells {
        assert_eq!(c["dims_m"].as_array().unwrap().len(), 3);
        assert_eq!(c["region"], "inner");
    }
    assert!(
        std::fs::read_to_string(svg)
            .unwrap()
            .contains("20 cells packed")
    );
}
