use crate::cli::GeometryArgs;
use crate::output::Output;
use crate::plot::drawing::{Drawing, Shape};
use anyhow::Result;
use serde_json::json;
use tailless_analyses::aero::body::BodyDrag;
use tailless_design::definition::{Aircraft, Body};
use tailless_design::geometry::wing::{ControlKind, Wing};
use tailless_formats::atomic::write_atomic;

/// Overhead view (span across, x aft down the page) and, below it, the front view; the
/// bodies as the ellipses of their length, width and height.
pub fn drawing(
    name: &str,
    wing: &Wing,
    bodies: &[Body],
    marks: &[(&str, f64, &'static str)],
) -> Drawing {
    let p = wing.planform();
    let mut shapes = vec![];
    for side in [1.0, -1.0] {
        for s in &wing.sections {
            let outline = vec![
                (side * s.root_le[1], s.root_le[0]),
                (side * s.tip_le[1], s.tip_le[0]),
                (side * s.tip_le[1], s.tip_le[0] + s.tip_chord_m),
                (side * s.root_le[1], s.root_le[0] + s.root_chord_m),
            ];
            shapes.push(Shape::Polygon {
                points: outline,
                stroke: "#1f3a5f",
                fill: "#dbe7f3",
            });
            for c in &s.controls {
                let at = |eta: f64, ratio: f64| {
                    let le = s.le_at(eta);
                    let chord = s.chord_at(eta);
                    [
                        (side * le[1], le[0] + chord * (1.0 - ratio)),
                        (side * le[1], le[0] + chord),
                    ]
                };
                let [a_hinge, a_te] = at(c.span_start, c.root_chord_ratio);
                let [b_hinge, b_te] = at(c.span_end, c.tip_chord_ratio);
                let fill = match c.kind {
                    ControlKind::Elevon => "#f4c7a1",
                    ControlKind::Aileron => "#f6e3a1",
                    ControlKind::Flap => "#c9e7c0",
                    ControlKind::Slat => "#e0c9f0",
                };
                shapes.push(Shape::Polygon {
                    points: vec![a_hinge, b_hinge, b_te, a_te],
                    stroke: "#8a4b1c",
                    fill,
                });
            }
        }
    }
    // The bodies under the markers and labels.
    let ellipse = |c: (f64, f64), r: (f64, f64)| -> Vec<(f64, f64)> {
        (0..48)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 48.0;
                (c.0 + r.0 * a.cos(), c.1 + r.1 * a.sin())
            })
            .collect()
    };
    for b in bodies {
        let [x, y, _] = b.nose_m;
        shapes.push(Shape::Polygon {
            points: ellipse(
                (y, x + 0.5 * b.length_m),
                (0.5 * b.width_m, 0.5 * b.length_m),
            ),
            stroke: "#555555",
            fill: "#e6e6e6",
        });
    }
    shapes.push(Shape::Line {
        from: (p.mac_y_m, p.mac_le_x_m),
        to: (p.mac_y_m, p.mac_le_x_m + p.mac_m),
        stroke: "#d62728",
        label: format!("MAC {:.3} m", p.mac_m),
    });
    let mut labelled = vec![
        ("centroid", p.centroid_x_m, "#2ca02c"),
        ("C-point", p.c_point_x_m, "#9467bd"),
    ];
    labelled.extend_from_slice(marks);
    for (label, x, color) in labelled {
        shapes.push(Shape::Marker {
            at: (0.0, x),
            color,
            label: format!("{label} {x:.3} m"),
        });
    }
    // Front view below: z up the page.
    let x_max = wing
        .sections
        .iter()
        .map(|s| s.tip_le[0] + s.tip_chord_m)
        .fold(0.0, f64::max)
        .max(wing.sections[0].root_chord_m);
    let base = x_max + 0.12 * p.span_m;
    for side in [1.0, -1.0] {
        for s in &wing.sections {
            let t = |eta: f64| s.root_airfoil.section_properties().0 * s.chord_at(eta);
            let le = |eta: f64| s.le_at(eta);
            let (r, tip) = (le(0.0), le(1.0));
            shapes.push(Shape::Polygon {
                points: vec![
                    (side * r[1], base - r[2] - t(0.0) / 2.0),
                    (side * tip[1], base - tip[2] - t(1.0) / 2.0),
                    (side * tip[1], base - tip[2] + t(1.0) / 2.0),
                    (side * r[1], base - r[2] + t(0.0) / 2.0),
                ],
                stroke: "#1f3a5f",
                fill: "#dbe7f3",
            });
        }
    }
    for b in bodies {
        let [_, y, z] = b.nose_m;
        shapes.push(Shape::Polygon {
            points: ellipse((y, base - z), (0.5 * b.width_m, 0.5 * b.height_m)),
            stroke: "#555555",
            fill: "#e6e6e6",
        });
    }
    Drawing {
        title: format!("{name}: overhead and front views"),
        x_label: "y starboard".into(),
        y_label: "x aft, z up in the front view".into(),
        y_down: true,
        shapes,
    }
}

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
            drawing(&ac.name, &ac.wing, &ac.bodies, &marks)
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
