//! SVG charts written directly: no font files or rendering libraries, so output is the
//! same on every machine and can be snapshot-tested.

pub mod drawing;

use std::fmt::Write;

const PALETTE: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];
const W: f64 = 860.0;
const H: f64 = 520.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 24.0;
const TOP: f64 = 48.0;
const BOTTOM: f64 = 60.0;
/// Markers drawn per measured series at most; longer series are thinned evenly.
const MAX_MARKERS: usize = 250;
/// A legend character's width, px, at the 13 px font (Helvetica's average, rounded up).
const LEGEND_CHAR_PX: f64 = 7.0;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Line,
    Dashed,
    Markers,
}

#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    /// Index into the palette; series that belong together share one.
    pub color: usize,
}

#[derive(Debug, Clone, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// Tick positions: multiples of 1, 2 or 5 × 10^k covering [lo, hi] with about `n` steps.
pub fn ticks(lo: f64, hi: f64, n: usize) -> (f64, f64, f64) {
    let span = (hi - lo).abs().max(1e-12);
    let raw = span / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= n as f64)
        .unwrap_or(10.0 * mag);
    ((lo / step).floor() * step, (hi / step).ceil() * step, step)
}

/// (x min, x max, y min, y max) of the points; the unit square when there are none.
pub(crate) fn bounds(points: impl Iterator<Item = (f64, f64)>) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in points {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0.is_finite() {
        (x0, x1, y0, y1)
    } else {
        (0.0, 1.0, 0.0, 1.0)
    }
}

/// Text made safe inside SVG or HTML markup.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The opening of a static report page (the design study's and the robustness study's):
/// its title, `max_width_px` wide, one style for the tables and images, then `css`.
pub(crate) fn page_head(title: &str, max_width_px: u32, css: &str) -> String {
    format!(
        r#"<!doctype html><html><head><meta charset="utf-8"><title>{}</title>
<style>body{{font-family:Helvetica,Arial,sans-serif;max-width:{max_width_px}px;margin:24px auto;padding:0 16px;color:#222}}
table{{border-collapse:collapse;margin:8px 0 20px}}td,th{{border:1px solid #ccc;padding:4px 10px;text-align:right}}
th{{background:#f2f5f9}}td:first-child,th:first-child{{text-align:left}}img{{max-width:100%;border:1px solid #ddd}}{css}</style></head><body>
"#,
        esc(title)
    )
}

fn fmt_tick(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    format!("{v:.decimals$}")
}

impl Chart {
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: vec![],
        }
    }

    pub fn add(
        &mut self,
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        style: Style,
        color: usize,
    ) {
        let points = points
            .into_iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        self.series.push(Series {
            label: label.into(),
            points,
            style,
            color,
        });
    }

    pub fn to_svg(&self) -> String {
        let mut s = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="Helvetica, Arial, sans-serif" font-size="13">"#
        );
        s.push('\n');
        s.push_str(&self.body());
        s.push_str("</svg>\n");
        s
    }

    /// The chart's elements, for a `W × H` box at the origin.
    fn body(&self) -> String {
        let all = self.series.iter().flat_map(|s| s.points.iter());
        let (x0, x1, y0, y1) = bounds(all.copied());
        let (x0, x1, xs) = ticks(x0, x1, 8);
        let (y0, y1, ys) = ticks(y0, y1, 6);
        let pw = W - LEFT - RIGHT;
        let ph = H - TOP - BOTTOM;
        let px = |x: f64| LEFT + (x - x0) / (x1 - x0) * pw;
        let py = |y: f64| TOP + (1.0 - (y - y0) / (y1 - y0)) * ph;
        let mut s = String::new();
        let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="28" text-anchor="middle" font-size="16" font-weight="bold">{}</text>"#,
            W / 2.0,
            esc(&self.title)
        );
        // Grid and tick labels.
        let mut x = x0;
        while x <= x1 + xs * 1e-9 {
            let gx = px(x);
            let _ = writeln!(
                s,
                r##"<line x1="{gx:.1}" y1="{TOP}" x2="{gx:.1}" y2="{:.1}" stroke="#e6e6e6"/>"##,
                TOP + ph
            );
            let _ = writeln!(
                s,
                r#"<text x="{gx:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                TOP + ph + 18.0,
                fmt_tick(x, xs)
            );
            x += xs;
        }
        let mut y = y0;
        while y <= y1 + ys * 1e-9 {
            let gy = py(y);
            let _ = writeln!(
                s,
                r##"<line x1="{LEFT}" y1="{gy:.1}" x2="{:.1}" y2="{gy:.1}" stroke="#e6e6e6"/>"##,
                LEFT + pw
            );
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
                LEFT - 6.0,
                gy + 4.0,
                fmt_tick(y, ys)
            );
            y += ys;
        }
        let _ = writeln!(
            s,
            r##"<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="#333333"/>"##
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            LEFT + pw / 2.0,
            H - 16.0,
            esc(&self.x_label)
        );
        let _ = writeln!(
            s,
            r#"<text x="18" y="{:.1}" text-anchor="middle" transform="rotate(-90 18 {:.1})">{}</text>"#,
            TOP + ph / 2.0,
            TOP + ph / 2.0,
            esc(&self.y_label)
        );
        for series in &self.series {
            let color = PALETTE[series.color % PALETTE.len()];
            match series.style {
                Style::Line | Style::Dashed => {
                    let pts: Vec<String> = series
                        .points
                        .iter()
                        .map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y)))
                        .collect();
                    let dash = if series.style == Style::Dashed {
                        r#" stroke-dasharray="6 4""#
                    } else {
                        ""
                    };
                    let _ = writeln!(
                        s,
                        r#"<polyline fill="none" stroke="{color}" stroke-width="2"{dash} points="{}"/>"#,
                        pts.join(" ")
                    );
                }
                Style::Markers => {
                    let n = series.points.len();
                    let stride = n.div_ceil(MAX_MARKERS).max(1);
                    for &(x, y) in series.points.iter().step_by(stride) {
                        let _ = writeln!(
                            s,
                            r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{color}" fill-opacity="0.7"/>"#,
                            px(x),
                            py(y)
                        );
                    }
                }
            }
        }
        // Legend inside the plot, in the corner that hides the fewest data points
        // (vertices and segment midpoints), top right when they tie.
        // As wide as the longest label (about 7 px a character at 13 px), at most the plot's
        // width: a longer label is cut with an ellipsis rather than run past the chart.
        let box_h = self.series.len() as f64 * 18.0 + 8.0;
        let max_chars = ((pw - 28.0 - 44.0) / LEGEND_CHAR_PX) as usize;
        let label = |l: &str| -> String {
            if l.chars().count() <= max_chars {
                l.to_string()
            } else {
                let cut: String = l.chars().take(max_chars.saturating_sub(1)).collect();
                format!("{cut}…")
            }
        };
        let longest = self
            .series
            .iter()
            .map(|sr| label(&sr.label).chars().count())
            .max()
            .unwrap_or(0);
        let box_w = (44.0 + LEGEND_CHAR_PX * longest as f64)
            .max(292.0)
            .min(pw - 28.0);
        let corners = [
            (LEFT + pw - box_w - 8.0, TOP + 4.0),
            (LEFT + 14.0, TOP + 4.0),
            (LEFT + pw - box_w - 8.0, TOP + ph - 4.0 - box_h),
            (LEFT + 14.0, TOP + ph - 4.0 - box_h),
        ];
        let hidden = |&(bx, by): &(f64, f64)| {
            let inside = |x: f64, y: f64| {
                let (gx, gy) = (px(x), py(y));
                gx >= bx - 6.0 && gx <= bx + box_w - 6.0 && gy >= by && gy <= by + box_h
            };
            self.series
                .iter()
                .map(|sr| {
                    let mids = sr
                        .points
                        .windows(2)
                        .filter(|w| inside(0.5 * (w[0].0 + w[1].0), 0.5 * (w[0].1 + w[1].1)))
                        .count();
                    sr.points.iter().filter(|p| inside(p.0, p.1)).count() + mids
                })
                .sum::<usize>()
        };
        let (lx, top) = corners
            .iter()
            .min_by_key(|c| hidden(c))
            .copied()
            .unwrap_or(corners[0]);
        let mut ly = top + 10.0;
        let _ = writeln!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="{box_w:.1}" height="{:.1}" fill="#ffffff" fill-opacity="0.85" stroke="#999999"/>"##,
            lx - 6.0,
            top,
            box_h
        );
        for series in &self.series {
            let color = PALETTE[series.color % PALETTE.len()];
            match series.style {
                Style::Markers => {
                    let _ = writeln!(
                        s,
                        r#"<circle cx="{:.1}" cy="{:.1}" r="3.5" fill="{color}" fill-opacity="0.8"/>"#,
                        lx + 12.0,
                        ly - 4.0
                    );
                }
                Style::Line | Style::Dashed => {
                    let dash = if series.style == Style::Dashed {
                        r#" stroke-dasharray="6 4""#
                    } else {
                        ""
                    };
                    let _ = writeln!(
                        s,
                        r#"<line x1="{lx:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{color}" stroke-width="2"{dash}/>"#,
                        ly - 4.0,
                        lx + 24.0,
                        ly - 4.0
                    );
                }
            }
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{ly:.1}">{}</text>"#,
                lx + 32.0,
                esc(&label(&series.label))
            );
            ly += 18.0;
        }
        s
    }
}

/// Charts one above the other in one SVG.
pub fn stack(charts: &[Chart]) -> String {
    let h = H * charts.len() as f64;
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{h}" viewBox="0 0 {W} {h}" font-family="Helvetica, Arial, sans-serif" font-size="13">"#
    );
    s.push('\n');
    for (k, c) in charts.iter().enumerate() {
        let _ = writeln!(s, r#"<g transform="translate(0 {})">"#, H * k as f64);
        s.push_str(&c.body());
        s.push_str("</g>\n");
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        // 2.2 in about 8 steps: 0.2 would take 11, so 0.5.
        assert_eq!(ticks(0.0, 2.2, 8), (0.0, 2.5, 0.5));
        assert_eq!(ticks(2.93, 4.18, 6), (2.5, 4.5, 0.5));
        assert_eq!(ticks(0.0, 3600.0, 8), (0.0, 4000.0, 500.0));
    }

    #[test]
    fn svg_has_axes_labels_and_legend() {
        let mut c = Chart::new("T <1>", "Capacity used (A·h)", "Voltage (V)");
        c.add(
            "model",
            vec![(0.0, 4.1), (1.0, 3.7), (2.0, 3.0)],
            Style::Line,
            0,
        );
        c.add(
            "data",
            vec![(0.0, 4.0), (f64::NAN, 1.0), (2.0, 3.1)],
            Style::Markers,
            0,
        );
        let svg = c.to_svg();
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert!(
            svg.contains("T &lt;1&gt;")
                && svg.contains("Capacity used (A·h)")
                && svg.contains("Voltage (V)")
        );
        assert!(svg.contains(">model</text>") && svg.contains(">data</text>"));
        assert_eq!(
            svg.matches("<circle").count(),
            2 + 1,
            "two finite data points and one legend marker"
        );
    }

    #[test]
    fn the_legend_is_as_wide_as_its_labels_and_never_wider_than_the_plot() {
        let legend_width = |label: &str| -> (f64, String) {
            let mut c = Chart::new("t", "x", "y");
            c.add(label, vec![(0.0, 0.0), (1.0, 1.0)], Style::Line, 0);
            let svg = c.to_svg();
            let rect = svg
                .lines()
                .find(|l| l.contains(r##"stroke="#999999""##))
                .unwrap()
                .to_string();
            let w: f64 = rect
                .split("width=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            (w, svg)
        };
        let (short, _) = legend_width("model");
        assert_eq!(short, 292.0);
        // 50 characters: 44 + 7 × 50 px.
        let fifty = "pan18650pf_25C_HWFETa_derived.csv (measured, 1.28 A";
        let (w, svg) = legend_width(&fifty[..50]);
        assert_eq!(w, 44.0 + 7.0 * 50.0);
        assert!(svg.contains(&fifty[..50]));
        let (w, svg) = legend_width(&"x".repeat(400));
        // Cut to the 97 characters that fit the plot's 756 px less its margins.
        assert_eq!(w, 44.0 + 7.0 * 97.0);
        assert!(w <= W - LEFT - RIGHT - 28.0);
        assert!(svg.contains("x…</text>"));
    }
}
