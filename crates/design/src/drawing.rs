//! The aircraft drawn to scale: the planform from overhead and the front view, the
//! controls coloured by kind, the bodies as ellipses (the CLI's `--svg` drawings and the
//! design study's planforms).

use crate::definition::Body;
use crate::geometry::wing::{ControlKind, Wing};
use tailless_chart::drawing::{Drawing, Shape};

/// Overhead view (span across, x aft down the page) and, below it, the front view; the
/// bodies as the ellipses of their length, width and height.
pub fn planform(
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
