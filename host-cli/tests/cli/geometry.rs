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
    assert!(
        e.contains("unknown key `twist_pivott` (did you mean `twist_pivot`?)"),
        "{e}"
    );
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

/// A pod in the aircraft file: its drag figures in `geometry`, its mass in the table at
/// mid-length, and its bad fields named.
#[test]
fn a_body_is_described_weighed_and_checked() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(fixture("airfoils/mh78.dat"), dir.path().join("mh78.dat")).unwrap();
    let text = std::fs::read_to_string(itu_aircraft()).unwrap();
    let write = |extra: &str| {
        let p = dir.path().join("a.toml");
        std::fs::write(&p, format!("{text}\n{extra}")).unwrap();
        p.display().to_string()
    };
    let pod = "[[body]]\nname = \"pod\"\nlength = \"45 cm\"\ndiameter = \"10 cm\"\nnose = [\"-0.1 m\", \"0 m\", \"-0.03 m\"]\nmass = \"200 g\"\n";
    let path = write(pod);
    let v = json(&["geometry", &path]);
    let b = &v["bodies"][0];
    assert_eq!(b["name"], "pod");
    assert_eq!(b["kind"], "pod");
    let d = &b["drag"];
    // λ 4.5: Raymer's FF 0.9 + 5/4.5^1.5 + 4.5/400; the spheroid's area by hand, 0.113342 m².
    assert!((d["fineness_ratio"].as_f64().unwrap() - 4.5).abs() < 1e-9);
    assert!(
        (d["form_factor"].as_f64().unwrap() - 1.435_03).abs() < 1e-5,
        "{d}"
    );
    assert!(
        (d["wetted_area_m2"].as_f64().unwrap() - 0.113_342).abs() < 1e-6,
        "{d}"
    );
    assert_eq!(d["wetted_area_estimated"], true);
    let m = json(&["mass", &path]);
    assert!((f(&m, "mass_kg") - 7.773).abs() < 1e-9, "{m}");
    let c = m["components"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "body pod")
        .expect("the pod in the mass table");
    assert!(
        (c["cg_m"][0].as_f64().unwrap() - 0.125).abs() < 1e-12,
        "{c}"
    );
    assert_eq!(v["boundary_layer"]["ncrit"], 9.0);
    let tripped = text.replace("xtr_top = 1.0", "xtr_top = 0.1");
    std::fs::write(dir.path().join("t.toml"), &tripped).unwrap();
    let t = json(&["geometry", dir.path().join("t.toml").to_str().unwrap()]);
    assert_eq!(t["boundary_layer"]["xtr_top"], 0.1);
    std::fs::write(
        dir.path().join("t.toml"),
        text.replace("ncrit = 9", "ncrit = 40"),
    )
    .unwrap();
    let e = fails(&["geometry", dir.path().join("t.toml").to_str().unwrap()]);
    assert!(
        e.contains("[boundary_layer]: ncrit: 40 is outside [0.1, 20]"),
        "{e}"
    );
    for (bad, says) in [
        (
            pod.replace(
                "diameter = \"10 cm\"",
                "diameter = \"10 cm\"\nwidth = \"8 cm\"",
            ),
            "either diameter, or width and height",
        ),
        (
            pod.replace("\"45 cm\"", "\"-45 cm\""),
            "length: -0.45 m must be in (0, 10] m",
        ),
        (
            pod.replace("name = \"pod\"", "name = \"pod\"\nkind = \"blimp\""),
            "kind: 'blimp'",
        ),
        (
            pod.replace("mass", "weight"),
            "unknown key `weight` (did you mean `mass`?)",
        ),
    ] {
        let e = fails(&["geometry", &write(&bad)]);
        assert!(e.contains("body[0]") && e.contains(says), "{e}");
    }
}
