use crate::cli::GeometryArgs;
use crate::output::Output;
use anyhow::Result;
use serde_json::json;
use tailless_analyses::aero::body::BodyDrag;
use tailless_design::definition::Aircraft;
use tailless_design::drawing::planform;
use tailless_formats::atomic::write_atomic;

pub fn run(a: &GeometryArgs) -> Result<Output> {
    let ac = Aircraft::load(&a.aircraft)?;
    let p = ac.wing.planform();
    let mut text = format!(
        "{}: area {:.4} m² ({:.3} ft²), span {:.4} m, AR {:.3}\nMAC {:.4} m, its leading edge at x {:.4} m, y {:.4} m\ncentroid x {:.4} m, C-point x {:.4} m\nwetted area {:.4} m², volume {:.3} L\n",
        ac.name,
        p.area_m2,
        p.area_m2 / 0.3048f64.powi(2),
        p.span_m,
        p.aspect_ratio,
        p.mac_m,
        p.mac_le_x_m,
        p.mac_y_m,
        p.centroid_x_m,
        p.c_point_x_m,
        p.wetted_area_m2,
        p.volume_m3 * 1000.0
    );
    if let Some(path) = &a.svg {
        // The CG from the mass table when the file has one; the neutral point comes from
        // AVL (`tailless aero`), the C-point stands for it here.
        let items = tailless_design::mass::mass_table(&ac)?;
        let marks: Vec<(&str, f64, &'static str)> = if items.iter().any(|c| c.cg_m.is_some()) {
            vec![(
                "CG",
                tailless_design::mass::properties(&items).cg_m[0],
                "#d62728",
            )]
        } else {
            vec![]
        };
        write_atomic(
            path,
            planform(&ac.name, &ac.wing, &ac.bodies, &marks)
                .to_svg()
                .as_bytes(),
        )?;
        text.push_str(&format!("wrote {}\n", path.display()));
    }
    let sections: Vec<_> = ac
        .wing
        .sections
        .iter()
        .zip(ac.wing.section_vertices())
        .map(|(s, v)| json!({ "root_chord_m": s.root_chord_m, "tip_chord_m": s.tip_chord_m, "vertices_m": v, "controls": s.controls }))
        .collect();
    let bodies: Vec<_> = ac
        .bodies
        .iter()
        .map(|b| {
            let d = BodyDrag::of(b);
            text.push_str(&format!(
                "body {}: {:.3} m long, {:.3} × {:.3} m, fineness {:.2}, wetted area {:.4} m²{}, form factor {:.3}, interference {:.2}\n",
                b.name,
                b.length_m,
                b.width_m,
                b.height_m,
                d.fineness_ratio,
                d.wetted_area_m2,
                if d.wetted_area_estimated { " (estimated)" } else { "" },
                d.form_factor,
                d.interference
            ));
            json!({ "name": b.name, "kind": b.kind, "nose_m": b.nose_m, "length_m": b.length_m, "width_m": b.width_m, "height_m": b.height_m, "drag": d })
        })
        .collect();
    let json = json!({
        "area_m2": p.area_m2,
        "span_m": p.span_m,
        "aspect_ratio": p.aspect_ratio,
        "mac_m": p.mac_m,
        "mac_le_x_m": p.mac_le_x_m,
        "mac_y_m": p.mac_y_m,
        "centroid_x_m": p.centroid_x_m,
        "c_point_x_m": p.c_point_x_m,
        "wetted_area_m2": p.wetted_area_m2,
        "volume_m3": p.volume_m3,
        "sections": sections,
        "bodies": bodies,
        "boundary_layer": ac.boundary_layer,
    });
    Ok(Output { json, text })
}
