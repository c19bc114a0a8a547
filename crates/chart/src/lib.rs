//! Line charts as SVG text, the one plotting module of tailless: the CLI writes them to
//! files and the browser calculator draws them in its page (through the wasm module), so a
//! chart looks the same wherever it is read.
//!
//! What every chart does, because a person reading it would trip otherwise:
//! - the legend sits above the plot, never on the curves, and a chart of one series
//!   named as its title or axis has none;
//! - every series gets its own colour from a colour-blind-safe set (Okabe and Ito's), and
//!   a family of more than seven, or one marked [`Chart::sequential`], a ramp (viridis's)
//!   that keeps them in order;
//! - ticks fall on round numbers (1, 2 or 5 × 10^k) and say no more digits than the step;
//! - events along the x axis (a mission's segment boundaries) and levels along y (a cell's
//!   cutoff) are marked and named; a line that stops early can say why where it stops.
//!
//! No fonts, no rendering library: the same bytes on every machine, so charts snapshot.
//!
//! Layer: drawing. Imports: nothing (std only).

pub mod drawing;

use std::fmt::Write;

/// Okabe and Ito's colours, less the yellow that vanishes on white.
const CATEGORICAL: [&str; 7] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000",
];
/// Viridis at nine stops, purple to green-yellow (its last, pale tenth left out).
const RAMP: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (72, 36, 117),
    (65, 68, 135),
    (53, 95, 141),
    (42, 120, 142),
    (33, 145, 140),
    (34, 168, 132),
    (68, 191, 112),
    (122, 209, 81),
];
/// Markers drawn per measured series at most; longer series are thinned evenly.
const MAX_MARKERS: usize = 250;
/// A character's width, px, at the 13 px font (Helvetica's average, rounded up).
const CHAR_PX: f64 = 7.0;
const LEGEND_ROW: f64 = 18.0;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Line,
    Dashed,
    Markers,
    /// Each pair of points a thick bar between them (a horizontal bar chart's bars).
    Bar,
    /// A thin, pale line: context under the lines the chart is about (a noisy baseline).
    Faint,
}

/// Which y axis a series is read against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Axis {
    #[default]
    Left,
    Right,
}

#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    /// Series that belong together (a model and its data) share a colour index.
    pub color: usize,
    pub axis: Axis,
    /// Why the line stops where it does, written at its last point.
    pub end_note: Option<String>,
}

/// A vertical mark at `x` (an event) or a horizontal one at `y` (a level), named.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    pub at: f64,
    pub label: String,
    pub axis: Axis,
}

#[derive(Debug, Clone)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// The right axis's label; series on it need one.
    pub y2_label: Option<String>,
    pub series: Vec<Series>,
    pub events: Vec<Mark>,
    pub levels: Vec<Mark>,
    /// Colours from the ramp, in series order, however few: for ordered families.
    pub sequential: bool,
    /// Names in place of the left axis's numbers, at their y (a bar chart's categories).
    pub y_names: Vec<(f64, String)>,
    pub width_px: f64,
    pub height_px: f64,
}

impl Default for Chart {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            y2_label: None,
            series: vec![],
            events: vec![],
            levels: vec![],
            sequential: false,
            y_names: vec![],
            width_px: 860.0,
            height_px: 520.0,
        }
    }
}

/// Tick positions: multiples of 1, 2 or 5 × 10^k covering [lo, hi] with about `n` steps;
/// (first, last, step).
pub fn ticks(lo: f64, hi: f64, n: usize) -> (f64, f64, f64) {
    let (lo, hi) = if hi - lo > 1e-9 * lo.abs().max(hi.abs()).max(1e-300) {
        (lo, hi)
    } else {
        // A constant: a band around it, so its ticks are round too.
        let pad = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        (lo - pad, hi + pad)
    };
    let span = hi - lo;
    let raw = span / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= n as f64)
        .unwrap_or(10.0 * mag);
    ((lo / step).floor() * step, (hi / step).ceil() * step, step)
}

/// A tick's label: as many decimals as the step needs, no more.
pub fn fmt_tick(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let s = format!("{v:.decimals$}");
    // "-0" is 0.
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// (x min, x max, y min, y max) of the points; the unit square when there are none.
pub fn bounds(points: impl Iterator<Item = (f64, f64)>) -> (f64, f64, f64, f64) {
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
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn dash(style: Style) -> &'static str {
    if style == Style::Dashed {
        r#" stroke-dasharray="6 4""#
    } else {
        ""
    }
}

impl Chart {
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    /// A series against the left axis; non-finite points are dropped.
    pub fn add(
        &mut self,
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        style: Style,
        color: usize,
    ) -> &mut Series {
        let points = points
            .into_iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        self.series.push(Series {
            label: label.into(),
            points,
            style,
            color,
            axis: Axis::Left,
            end_note: None,
        });
        let last = self.series.len() - 1;
        &mut self.series[last]
    }

    /// An event at `x`, drawn as a vertical line with its name.
    pub fn event(&mut self, x: f64, label: impl Into<String>) {
        self.events.push(Mark {
            at: x,
            label: label.into(),
            axis: Axis::Left,
        });
    }

    /// A level at `y` on `axis`, drawn as a horizontal line with its name.
    pub fn level(&mut self, y: f64, label: impl Into<String>, axis: Axis) {
        self.levels.push(Mark {
            at: y,
            label: label.into(),
            axis,
        });
    }

    pub fn to_svg(&self) -> String {
        self.svg(true)
    }

    /// The SVG with a view box only, to be sized by the page it sits in.
    pub fn to_fluid_svg(&self) -> String {
        self.svg(false)
    }

    fn svg(&self, sized: bool) -> String {
        let (w, h) = (self.width_px, self.height_px);
        let size = if sized {
            format!(r#" width="{w}" height="{h}""#)
        } else {
            String::new()
        };
        let mut s = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg"{size} viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif" font-size="13">"#
        );
        s.push('\n');
        s.push_str(&self.body());
        s.push_str("</svg>\n");
        s
    }

    /// Each series's colour: Okabe–Ito by the rank of its colour index among those used,
    /// or the ramp when there are more than it holds or the chart is sequential.
    fn colors(&self) -> Vec<String> {
        let mut used: Vec<usize> = vec![];
        for sr in &self.series {
            if !used.contains(&sr.color) {
                used.push(sr.color);
            }
        }
        used.sort_unstable();
        let n = used.len();
        let ramp = self.sequential || n > CATEGORICAL.len();
        self.series
            .iter()
            .map(|sr| {
                let rank = used.iter().position(|c| *c == sr.color).unwrap_or(0);
                if ramp {
                    ramp_color(if n > 1 {
                        rank as f64 / (n - 1) as f64
                    } else {
                        0.0
                    })
                } else {
                    CATEGORICAL[rank % CATEGORICAL.len()].to_string()
                }
            })
            .collect()
    }

    /// Legend entries laid out in rows above the plot: (series, x, row).
    fn legend(&self, left: f64, width: f64) -> Vec<(usize, f64, usize)> {
        let labelled: Vec<usize> = (0..self.series.len())
            .filter(|&k| !self.series[k].label.is_empty())
            .collect();
        // One series whose name says no more than the title or its axis needs none.
        let says_nothing = |k: &usize| {
            let l = &self.series[*k].label;
            *l == self.title || *l == self.y_label
        };
        if labelled.is_empty() || (labelled.len() == 1 && says_nothing(&labelled[0])) {
            return vec![];
        }
        let mut out = vec![];
        let (mut x, mut row) = (0.0, 0);
        for k in labelled {
            let sr = &self.series[k];
            let right = if sr.axis == Axis::Right && self.y2_label.is_some() {
                " (right axis)"
            } else {
                ""
            };
            let chars = sr.label.chars().count() + right.chars().count();
            let entry = 34.0 + CHAR_PX * chars as f64 + 16.0;
            if x > 0.0 && x + entry > width {
                x = 0.0;
                row += 1;
            }
            out.push((k, left + x, row));
            x += entry;
        }
        out
    }

    /// The chart's elements, for a `width_px × height_px` box at the origin.
    fn body(&self) -> String {
        let (w, h) = (self.width_px, self.height_px);
        let right_axis =
            self.y2_label.is_some() && self.series.iter().any(|s| s.axis == Axis::Right);
        let longest_name = self.y_names.iter().map(|(_, n)| n.chars().count()).max();
        let left = longest_name.map_or(72.0, |n| (24.0 + 6.5 * n as f64).clamp(72.0, w / 2.5));
        let right = if right_axis { 72.0 } else { 24.0 };
        let pw = w - left - right;
        let legend = self.legend(left, pw);
        let rows = legend.iter().map(|e| e.2 + 1).max().unwrap_or(0);
        let title_h = if self.title.is_empty() { 8.0 } else { 36.0 };
        let top = title_h + rows as f64 * LEGEND_ROW + 10.0;
        let bottom = 52.0;
        let ph = h - top - bottom;
        let on = |axis: Axis| {
            self.series
                .iter()
                .filter(move |s| s.axis == axis || !right_axis)
                .flat_map(|s| s.points.iter().copied())
        };
        let (x0, x1, _, _) = bounds(self.series.iter().flat_map(|s| s.points.iter().copied()));
        let levels = |axis: Axis| {
            self.levels
                .iter()
                .filter(move |m| m.axis == axis || !right_axis)
                .map(|m| (x0, m.at))
        };
        let (_, _, y0, y1) = bounds(on(Axis::Left).chain(levels(Axis::Left)));
        let (_, _, r0, r1) = bounds(on(Axis::Right).chain(levels(Axis::Right)));
        let x_steps = ((pw / 95.0).round() as usize).clamp(3, 10);
        let y_steps = ((ph / 65.0).round() as usize).clamp(3, 8);
        let (x0, x1, xs) = ticks(x0, x1, x_steps);
        let (y0, y1, ys) = ticks(y0, y1, y_steps);
        let (r0, r1, rs) = ticks(r0, r1, y_steps);
        let px = |x: f64| left + (x - x0) / (x1 - x0) * pw;
        let py_on = |axis: Axis, y: f64| {
            let (lo, hi) = if axis == Axis::Right && right_axis {
                (r0, r1)
            } else {
                (y0, y1)
            };
            top + (1.0 - (y - lo) / (hi - lo)) * ph
        };
        let py = |y: f64| py_on(Axis::Left, y);
        let mut s = String::new();
        let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
        if !self.title.is_empty() {
            let _ = writeln!(
                s,
                r#"<text x="{}" y="24" text-anchor="middle" font-size="16" font-weight="bold">{}</text>"#,
                w / 2.0,
                esc(&self.title)
            );
        }
        // Grid and tick labels.
        let mut x = x0;
        while x <= x1 + xs * 1e-9 {
            let gx = px(x);
            let _ = writeln!(
                s,
                r##"<line x1="{gx:.1}" y1="{top:.1}" x2="{gx:.1}" y2="{:.1}" stroke="#e6e6e6"/>"##,
                top + ph
            );
            let _ = writeln!(
                s,
                r#"<text x="{gx:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                top + ph + 18.0,
                fmt_tick(x, xs)
            );
            x += xs;
        }
        let mut y = if self.y_names.is_empty() {
            y0
        } else {
            f64::INFINITY
        };
        for (at, name) in &self.y_names {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
                left - 6.0,
                py(*at) + 4.0,
                esc(name)
            );
        }
        while y <= y1 + ys * 1e-9 {
            let gy = py(y);
            let _ = writeln!(
                s,
                r##"<line x1="{left}" y1="{gy:.1}" x2="{:.1}" y2="{gy:.1}" stroke="#e6e6e6"/>"##,
                left + pw
            );
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
                left - 6.0,
                gy + 4.0,
                fmt_tick(y, ys)
            );
            y += ys;
        }
        if right_axis {
            let mut y = r0;
            while y <= r1 + rs * 1e-9 {
                let _ = writeln!(
                    s,
                    r#"<text x="{:.1}" y="{:.1}">{}</text>"#,
                    left + pw + 6.0,
                    py_on(Axis::Right, y) + 4.0,
                    fmt_tick(y, rs)
                );
                y += rs;
            }
        }
        let _ = writeln!(
            s,
            r##"<rect x="{left}" y="{top:.1}" width="{pw}" height="{ph:.1}" fill="none" stroke="#333333"/>"##
        );
        let mid = top + ph / 2.0;
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            left + pw / 2.0,
            h - 12.0,
            esc(&self.x_label)
        );
        let _ = writeln!(
            s,
            r#"<text x="18" y="{mid:.1}" text-anchor="middle" transform="rotate(-90 18 {mid:.1})">{}</text>"#,
            esc(&self.y_label)
        );
        if let Some(y2) = self.y2_label.as_ref().filter(|_| right_axis) {
            let xr = w - 14.0;
            let _ = writeln!(
                s,
                r#"<text x="{xr:.1}" y="{mid:.1}" text-anchor="middle" transform="rotate(90 {xr:.1} {mid:.1})">{}</text>"#,
                esc(y2)
            );
        }
        // Levels and events under the data, in grey.
        for m in &self.levels {
            let gy = py_on(m.axis, m.at);
            let _ = writeln!(
                s,
                r##"<line x1="{left}" y1="{gy:.1}" x2="{:.1}" y2="{gy:.1}" stroke="#666666" stroke-dasharray="3 3"/>"##,
                left + pw
            );
            let _ = writeln!(
                s,
                r##"<text x="{:.1}" y="{:.1}" font-size="11" fill="#444444">{}</text>"##,
                left + 6.0,
                gy - 4.0,
                esc(&m.label)
            );
        }
        let mut last_label_end = f64::NEG_INFINITY;
        let mut row = 0;
        for m in self.events.iter().filter(|m| m.at >= x0 && m.at <= x1) {
            let gx = px(m.at);
            let _ = writeln!(
                s,
                r##"<line x1="{gx:.1}" y1="{top:.1}" x2="{gx:.1}" y2="{:.1}" stroke="#666666" stroke-dasharray="3 3"/>"##,
                top + ph
            );
            // Labels close together step down a row rather than overprint.
            row = if gx < last_label_end {
                (row + 1) % 3
            } else {
                0
            };
            let chars = m.label.chars().count() as f64;
            let anchor_end = gx + 4.0 + 6.0 * chars > left + pw;
            let (tx, anchor) = if anchor_end {
                (gx - 4.0, "end")
            } else {
                (gx + 4.0, "start")
            };
            let _ = writeln!(
                s,
                r##"<text x="{tx:.1}" y="{:.1}" text-anchor="{anchor}" font-size="11" fill="#444444">{}</text>"##,
                top + 13.0 + 13.0 * row as f64,
                esc(&m.label)
            );
            last_label_end = gx + 4.0 + 6.0 * chars;
        }
        let colors = self.colors();
        for (series, color) in self.series.iter().zip(&colors) {
            let y_of = |y: f64| py_on(series.axis, y);
            match series.style {
                Style::Line | Style::Dashed | Style::Faint => {
                    let mut d = String::new();
                    for (k, &(x, y)) in series.points.iter().enumerate() {
                        let _ = write!(
                            d,
                            "{}{:.1},{:.1}",
                            if k == 0 { "M" } else { "L" },
                            px(x),
                            y_of(y)
                        );
                    }
                    let (width, opacity) = if series.style == Style::Faint {
                        ("1", r#" stroke-opacity="0.5""#)
                    } else {
                        ("2", "")
                    };
                    let _ = writeln!(
                        s,
                        r#"<path fill="none" stroke="{color}" stroke-width="{width}"{opacity}{} d="{d}"/>"#,
                        dash(series.style)
                    );
                }
                Style::Bar => {
                    for bar in series.points.chunks(2) {
                        if let [(xa, ya), (xb, yb)] = bar {
                            let _ = writeln!(
                                s,
                                r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{color}" stroke-width="{:.1}"/>"#,
                                px(*xa),
                                y_of(*ya),
                                px(*xb),
                                y_of(*yb),
                                (0.6 * ph / self.y_names.len().max(4) as f64).min(28.0)
                            );
                        }
                    }
                }
                Style::Markers => {
                    let n = series.points.len();
                    let stride = n.div_ceil(MAX_MARKERS).max(1);
                    for &(x, y) in series.points.iter().step_by(stride) {
                        let _ = writeln!(
                            s,
                            r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{color}" fill-opacity="0.7"/>"#,
                            px(x),
                            y_of(y)
                        );
                    }
                }
            }
            if let (Some(note), Some(&(x, y))) = (&series.end_note, series.points.last()) {
                let (gx, gy) = (px(x), y_of(y));
                let near_right = gx + 8.0 + 6.5 * note.chars().count() as f64 > left + pw;
                let (tx, anchor) = if near_right {
                    (gx - 8.0, "end")
                } else {
                    (gx + 8.0, "start")
                };
                let _ = writeln!(
                    s,
                    r##"<circle cx="{gx:.1}" cy="{gy:.1}" r="4" fill="#ffffff" stroke="{color}" stroke-width="2"/>"##
                );
                let _ = writeln!(
                    s,
                    r#"<text x="{tx:.1}" y="{:.1}" text-anchor="{anchor}" font-size="11" fill="{color}">{}</text>"#,
                    gy - 8.0,
                    esc(note)
                );
            }
        }
        for (k, lx, row) in legend {
            let sr = &self.series[k];
            let color = &colors[k];
            let ly = title_h + 4.0 + LEGEND_ROW * (row as f64 + 0.5);
            match sr.style {
                Style::Markers => {
                    let _ = writeln!(
                        s,
                        r#"<circle cx="{:.1}" cy="{ly:.1}" r="3.5" fill="{color}" fill-opacity="0.8"/>"#,
                        lx + 12.0
                    );
                }
                Style::Line | Style::Dashed | Style::Bar | Style::Faint => {
                    let _ = writeln!(
                        s,
                        r#"<line x1="{lx:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{color}" stroke-width="2"{}/>"#,
                        lx + 26.0,
                        dash(sr.style)
                    );
                }
            }
            let right = if sr.axis == Axis::Right && right_axis {
                " (right axis)"
            } else {
                ""
            };
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}">{}{right}</text>"#,
                lx + 34.0,
                ly + 4.5,
                esc(&sr.label)
            );
        }
        s
    }
}

/// The ramp's colour at `t` in [0, 1].
fn ramp_color(t: f64) -> String {
    let t = t.clamp(0.0, 1.0) * (RAMP.len() - 1) as f64;
    let k = (t.floor() as usize).min(RAMP.len() - 2);
    let f = t - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (RAMP[k], RAMP[k + 1]);
    format!(
        "#{:02x}{:02x}{:02x}",
        mix(a.0, b.0),
        mix(a.1, b.1),
        mix(a.2, b.2)
    )
}

/// Charts one above the other in one SVG.
pub fn stack(charts: &[Chart]) -> String {
    let w = charts.iter().map(|c| c.width_px).fold(0.0, f64::max);
    let h: f64 = charts.iter().map(|c| c.height_px).sum();
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif" font-size="13">"#
    );
    s.push('\n');
    let mut y = 0.0;
    for c in charts {
        let _ = writeln!(s, r#"<g transform="translate(0 {y})">"#);
        s.push_str(&c.body());
        s.push_str("</g>\n");
        y += c.height_px;
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests;

/// The opening of a static report page (the design study's and the robustness study's):
/// its title, `max_width_px` wide, one style for the tables and images, then `css`.
pub fn page_head(title: &str, max_width_px: u32, css: &str) -> String {
    format!(
        r#"<!doctype html><html><head><meta charset="utf-8"><title>{}</title>
<style>body{{font-family:Helvetica,Arial,sans-serif;max-width:{max_width_px}px;margin:24px auto;padding:0 16px;color:#222}}
table{{border-collapse:collapse;margin:8px 0 20px}}td,th{{border:1px solid #ccc;padding:4px 10px;text-align:right}}
th{{background:#f2f5f9}}td:first-child,th:first-child{{text-align:left}}img{{max-width:100%;border:1px solid #ddd}}{css}</style></head><body>
"#,
        esc(title)
    )
}
