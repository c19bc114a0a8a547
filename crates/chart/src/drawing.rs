//! Drawings to scale (planforms, cuts): equal units on both axes, unlike [`crate::Chart`].

use crate::esc;
use std::fmt::Write;

#[derive(Debug, Clone)]
pub enum Shape {
    /// A disc of a radius in drawing units (m), e.g. a mass scaled to its circle.
    Disc {
        at: (f64, f64),
        radius: f64,
        color: &'static str,
        label: String,
    },
    Polygon {
        points: Vec<(f64, f64)>,
        stroke: &'static str,
        fill: &'static str,
    },
    Line {
        from: (f64, f64),
        to: (f64, f64),
        stroke: &'static str,
        label: String,
    },
    Marker {
        at: (f64, f64),
        color: &'static str,
        label: String,
    },
}

#[derive(Debug, Clone, Default)]
pub struct Drawing {
    pub title: String,
    /// Axis names, e.g. "y (m)" and "x (m)".
    pub x_label: String,
    pub y_label: String,
    /// Draw the vertical axis downwards (x aft down the page in an overhead view).
    pub y_down: bool,
    pub shapes: Vec<Shape>,
}

const W: f64 = 860.0;
const MARGIN: f64 = 60.0;

impl Drawing {
    pub fn to_svg(&self) -> String {
        let pts = self.shapes.iter().flat_map(|s| match s {
            Shape::Polygon { points, .. } => points.clone(),
            Shape::Line { from, to, .. } => vec![*from, *to],
            Shape::Marker { at, .. } => vec![*at],
            Shape::Disc { at, radius, .. } => vec![
                (at.0 - radius, at.1 - radius),
                (at.0 + radius, at.1 + radius),
            ],
        });
        let (x0, x1, y0, y1) = crate::bounds(pts);
        let span = (x1 - x0).max(1e-9);
        let scale = (W - 2.0 * MARGIN) / span;
        let h = ((y1 - y0).max(span * 0.05) * scale + 2.0 * MARGIN + 40.0).max(220.0);
        let px = |x: f64| MARGIN + (x - x0) * scale;
        let py = |y: f64| {
            if self.y_down {
                MARGIN + 20.0 + (y - y0) * scale
            } else {
                h - MARGIN - (y - y0) * scale
            }
        };
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{h:.0}" viewBox="0 0 {W} {h:.0}" font-family="Helvetica, Arial, sans-serif" font-size="12">"#
        );
        let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="24" text-anchor="middle" font-size="15" font-weight="bold">{}</text>"#,
            W / 2.0,
            esc(&self.title)
        );
        // A scale bar instead of axes: a drawing is read by proportion.
        let bar = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0]
            .into_iter()
            .find(|b| b * scale > 60.0)
            .unwrap_or(1.0);
        let by = h - 18.0;
        let _ = writeln!(
            s,
            r##"<line x1="{MARGIN}" y1="{by}" x2="{:.1}" y2="{by}" stroke="#000" stroke-width="2"/>"##,
            MARGIN + bar * scale
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}">{bar} m   ({}, {})</text>"#,
            MARGIN + bar * scale + 8.0,
            by + 4.0,
            esc(&self.x_label),
            esc(&self.y_label)
        );
        // Labels after every shape, so no later shape covers one.
        let mut labels = String::new();
        for shape in &self.shapes {
            match shape {
                Shape::Polygon {
                    points,
                    stroke,
                    fill,
                } => {
                    let p: Vec<String> = points
                        .iter()
                        .map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y)))
                        .collect();
                    let _ = writeln!(
                        s,
                        r#"<polygon points="{}" fill="{fill}" stroke="{stroke}" stroke-width="1.2"/>"#,
                        p.join(" ")
                    );
                }
                Shape::Line {
                    from,
                    to,
                    stroke,
                    label,
                } => {
                    let _ = writeln!(
                        s,
                        r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{stroke}" stroke-width="2"/>"#,
                        px(from.0),
                        py(from.1),
                        px(to.0),
                        py(to.1)
                    );
                    if !label.is_empty() {
                        let _ = writeln!(
                            labels,
                            r##"<text x="{:.1}" y="{:.1}" stroke="#ffffff" stroke-width="3" paint-order="stroke" fill="{stroke}">{}</text>"##,
                            px(to.0) + 6.0,
                            py(to.1) + 4.0,
                            esc(label)
                        );
                    }
                }
                Shape::Disc {
                    at,
                    radius,
                    color,
                    label,
                } => {
                    let (x, y) = (px(at.0), py(at.1));
                    let r = radius * scale;
                    let _ = writeln!(
                        s,
                        r#"<circle cx="{x:.1}" cy="{y:.1}" r="{r:.1}" fill="{color}" fill-opacity="0.35" stroke="{color}"/>"#
                    );
                    let _ = writeln!(
                        labels,
                        r##"<text x="{:.1}" y="{:.1}" stroke="#ffffff" stroke-width="3" paint-order="stroke" fill="{color}">{}</text>"##,
                        x + r + 4.0,
                        y + 4.0,
                        esc(label)
                    );
                }
                Shape::Marker { at, color, label } => {
                    let (x, y) = (px(at.0), py(at.1));
                    let _ = writeln!(
                        s,
                        r#"<circle cx="{x:.1}" cy="{y:.1}" r="4" fill="{color}"/>"#
                    );
                    let _ = writeln!(
                        labels,
                        r##"<text x="{:.1}" y="{:.1}" stroke="#ffffff" stroke-width="3" paint-order="stroke" fill="{color}">{}</text>"##,
                        x + 7.0,
                        y - 6.0,
                        esc(label)
                    );
                }
            }
        }
        s.push_str(&labels);
        s.push_str("</svg>\n");
        s
    }
}
