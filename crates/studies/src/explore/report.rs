//! `tailless explore report`: the thesis's 10.5 analysis of a study's records, as one
//! static HTML page with its SVGs beside it. The filters (the study's, and any given),
//! what each removes; the filtered optimum against the baseline (Tables 9 and 10); the
//! Pareto front of endurance against mass and span; a response surface per response with
//! its held-out R², and its sensitivities at the optimum (Figure 62); the responses
//! against the design variables before and after filtering (Figures 59 and 60); the two
//! planforms side by side (Figure 61).

use super::case::{Shared, apply};
use super::records::{self, Record};
use super::study::{Filter, Study};
use super::surrogate::Surface;
use crate::Said;
use crate::failures::{FailureGroup, group_failures};
use anyhow::{Context, Result, anyhow, bail};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::drawing::{Drawing, Shape};
use tailless_chart::esc;
use tailless_chart::page_head;
use tailless_chart::stack;
use tailless_formats::atomic::write_atomic;
use tailless_pipeline::Tools;

/// The responses the thesis compared designs by: name, label, unit shown, scale from SI.
const SHOWN: [(&str, &str, &str, f64); 6] = [
    ("endurance_s", "endurance", "min", 1.0 / 60.0),
    ("mass_kg", "mass", "kg", 1.0),
    ("static_margin", "static margin", "% MAC", 100.0),
    ("stall_speed_m_s", "stall speed", "m/s", 1.0),
    ("time_to_climb_s", "time to climb", "s", 1.0),
    ("span_m", "span", "m", 1.0),
];

fn value(r: &Record, name: &str) -> Option<f64> {
    r.responses
        .get(name)
        .or_else(|| r.inputs.get(name))
        .copied()
        .filter(|v| v.is_finite())
}

fn passes(r: &Record, filters: &[Filter]) -> bool {
    r.failure.is_none()
        && filters
            .iter()
            .all(|f| value(r, &f.name).is_some_and(|x| f.holds(x)))
}

/// Cases no other passing case beats on every objective: endurance up, mass and span
/// down.
fn pareto<'a>(cases: &[&'a Record]) -> Vec<&'a Record> {
    let obj = |r: &Record| -> Option<[f64; 3]> {
        Some([
            -value(r, "endurance_s")?,
            value(r, "mass_kg")?,
            value(r, "span_m")?,
        ])
    };
    let pts: Vec<(&Record, [f64; 3])> = cases.iter().filter_map(|r| Some((*r, obj(r)?))).collect();
    pts.iter()
        .filter(|(_, a)| {
            !pts.iter().any(|(_, b)| {
                b.iter().zip(a).all(|(x, y)| x <= y) && b.iter().zip(a).any(|(x, y)| x < y)
            })
        })
        .map(|(r, _)| *r)
        .collect()
}

/// What a report is asked for: the records, the study they are of, more filters, the
/// baseline's record, and where the page goes.
#[derive(Debug, Clone)]
pub struct Request {
    /// Record files (`records*.jsonl`) or output directories holding them.
    pub records: Vec<PathBuf>,
    /// The study file.
    pub study: PathBuf,
    /// More filters, `name op number` (SI), beside the study's.
    pub filter: Vec<String>,
    /// The baseline's record (default: the first `baseline.json` beside the records).
    pub baseline: Option<PathBuf>,
    /// Output directory: `report.html` and its SVGs.
    pub out: PathBuf,
}

/// The report of `a`'s records, written into `a.out`.
pub fn report(a: &Request) -> Result<Said> {
    let study = Study::load(&a.study)?;
    let all = records::load_all(&a.records)?;
    if all.is_empty() {
        bail!("no records in {:?}", a.records);
    }
    if let Some(r) = all.iter().find(|r| r.study != study.id) {
        bail!(
            "the records are of study {}, {} is study {}",
            r.study,
            a.study.display(),
            study.id
        );
    }
    let mut filters = study.filters.clone();
    for f in &a.filter {
        filters.push(Filter::parse(f)?);
    }
    // `explore` writes baseline.json into its output directory, beside the records.
    let baseline_path = a.baseline.clone().or_else(|| {
        a.records
            .iter()
            .filter_map(|p| {
                if p.is_dir() {
                    Some(p.join("baseline.json"))
                } else {
                    p.parent().map(|d| d.join("baseline.json"))
                }
            })
            .find(|b| b.is_file())
    });
    let baseline: Option<Record> = match &baseline_path {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read the baseline {}", p.display()))?;
            Some(serde_json::from_str(&text).with_context(|| format!("baseline {}", p.display()))?)
        }
        None => None,
    };
    if baseline.is_none() {
        eprintln!(
            "warning: no baseline.json beside the records: the report has no baseline (pass --baseline FILE)"
        );
    }
    tailless_formats::atomic::make_dir(&a.out)?;
    let vars: Vec<&str> = study.variables.iter().map(|v| v.name.as_str()).collect();
    let flown: Vec<&Record> = all.iter().filter(|r| r.failure.is_none()).collect();
    let passing: Vec<&Record> = all.iter().filter(|r| passes(r, &filters)).collect();
    let optimum = passing
        .iter()
        .filter_map(|r| Some((*r, value(r, "endurance_s")?)))
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .map(|x| x.0);
    let front = pareto(&passing);

    // Failures and filters.
    let failures = group_failures(all.iter().filter_map(|r| {
        r.failure
            .as_ref()
            .map(|f| (r.case, f.stage.as_str(), f.reason.as_str()))
    }));
    let mut removed = vec![];
    let mut left: Vec<&Record> = flown.clone();
    for f in &filters {
        let alone = flown
            .iter()
            .filter(|r| !value(r, &f.name).is_some_and(|x| f.holds(x)))
            .count();
        left.retain(|r| value(r, &f.name).is_some_and(|x| f.holds(x)));
        removed.push((f.text.clone(), alone, left.len()));
    }

    // Surfaces over every case that flew, and their slopes at the optimum.
    let ranges: Vec<(f64, f64)> = study.variables.iter().map(|v| (v.low, v.high)).collect();
    let mut surfaces = vec![];
    for (name, label, unit, scale) in SHOWN {
        let (x, y): (Vec<Vec<f64>>, Vec<f64>) = flown
            .iter()
            .filter_map(|r| {
                let xs: Option<Vec<f64>> = vars.iter().map(|v| r.inputs.get(*v).copied()).collect();
                Some((xs?, value(r, name)? * scale))
            })
            .unzip();
        if let Ok(s) = Surface::fit(&ranges, &x, &y) {
            surfaces.push((name, label, unit, s));
        }
    }
    let at: Option<Vec<f64>> =
        optimum.and_then(|o| vars.iter().map(|v| o.inputs.get(*v).copied()).collect());

    // Plots.
    let mut written = vec![];
    let mut put = |file: &str, svg: String| -> Result<()> {
        write_atomic(&a.out.join(file), svg.as_bytes())?;
        written.push(file.to_string());
        Ok(())
    };
    put(
        "scatter_all.svg",
        scatter_matrix(
            &format!("{}: every case that flew ({})", study.name, flown.len()),
            &flown,
            &vars,
        ),
    )?;
    put(
        "scatter_filtered.svg",
        scatter_matrix(
            &format!(
                "{}: the cases passing the filters ({})",
                study.name,
                passing.len()
            ),
            &passing,
            &vars,
        ),
    )?;
    put(
        "pareto.svg",
        pareto_svg(&passing, &front, optimum, baseline.as_ref()),
    )?;
    if let Some(x) = &at {
        put("sensitivity.svg", sensitivity_svg(&surfaces, x, &vars))?;
    }
    let planforms = planforms(&study, &a.out, baseline.as_ref(), optimum)?;
    written.extend(planforms.iter().cloned());

    let html = html(&Page {
        study: &study,
        all: &all,
        flown: flown.len(),
        passing: passing.len(),
        failures: &failures,
        removed: &removed,
        optimum,
        baseline: baseline.as_ref(),
        front: &front,
        surfaces: &surfaces,
        at: at.as_deref(),
        vars: &vars,
        planforms: &planforms,
    });
    write_atomic(&a.out.join("report.html"), html.as_bytes())?;
    let mut text = format!(
        "{}: {} cases, {} flew, {} pass the {} filters; Pareto front {} cases\n",
        study.name,
        all.len(),
        flown.len(),
        passing.len(),
        filters.len(),
        front.len()
    );
    if let Some(o) = optimum {
        let _ = writeln!(
            text,
            "  filtered optimum: case {}, endurance {:.1} min",
            o.case,
            value(o, "endurance_s").unwrap_or(f64::NAN) / 60.0
        );
    }
    for (_, label, unit, s) in &surfaces {
        let _ = writeln!(
            text,
            "  surface for {label} ({unit}): held-out R² {:.3} ({} cases fitted, {} held out)",
            s.held_out_r2, s.fitted, s.held_out
        );
    }
    let _ = writeln!(text, "  report: {}", a.out.join("report.html").display());
    Ok(Said {
        json: json!({
            "report": a.out.join("report.html"), "files": written,
            "cases": all.len(), "flew": flown.len(), "passing": passing.len(),
            "pareto": front.iter().map(|r| r.case).collect::<Vec<_>>(),
            "optimum": optimum.map(|o| json!({"case": o.case, "inputs": o.inputs, "responses": o.responses})),
            "baseline": baseline.as_ref().map(|b| json!({"inputs": b.inputs, "responses": b.responses, "failure": b.failure})),
            "filters": removed.iter().map(|(t, alone, left)| json!({"filter": t, "removes_alone": alone, "left_after": left})).collect::<Vec<_>>(),
            "surfaces": surfaces.iter().map(|(n, _, unit, s)| json!({
                "response": n, "unit": unit, "held_out_r2": s.held_out_r2, "fit_r2": s.fit_r2,
                "sensitivities_at_optimum": at.as_ref().map(|x| vars.iter().zip(s.sensitivities(x)).map(|(v, d)| json!({"variable": v, "change_over_range": d})).collect::<Vec<_>>()),
            })).collect::<Vec<_>>(),
        }),
        text,
    })
}

/// Responses (rows) against design variables (columns), a small panel each.
fn scatter_matrix(title: &str, cases: &[&Record], vars: &[&str]) -> String {
    const PW: f64 = 150.0;
    const PH: f64 = 104.0;
    const GAP: f64 = 14.0;
    const LEFT: f64 = 96.0;
    const TOP: f64 = 40.0;
    /// Points drawn per panel at most (every k-th case beyond).
    const MAX_POINTS: usize = 1200;
    let rows = SHOWN.len();
    let w = LEFT + vars.len() as f64 * (PW + GAP) + 10.0;
    let h = TOP + rows as f64 * (PH + GAP) + 40.0;
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif" font-size="11">
<rect width="100%" height="100%" fill="white"/>
<text x="{LEFT}" y="22" font-size="15">{}</text>
"#,
        esc(title)
    );
    let stride = cases.len().div_ceil(MAX_POINTS).max(1);
    for (ri, (name, label, unit, scale)) in SHOWN.iter().enumerate() {
        let ys: Vec<f64> = cases
            .iter()
            .filter_map(|r| value(r, name))
            .map(|v| v * scale)
            .collect();
        let (y0, y1) = span(&ys);
        let top = TOP + ri as f64 * (PH + GAP);
        let _ = writeln!(
            s,
            r##"<text x="8" y="{:.1}">{}</text><text x="8" y="{:.1}" fill="#666">{} … {}</text><text x="8" y="{:.1}" fill="#666">{}</text>"##,
            top + PH / 2.0 - 6.0,
            esc(label),
            top + PH / 2.0 + 8.0,
            short(y0),
            short(y1),
            top + PH / 2.0 + 22.0,
            esc(unit)
        );
        for (ci, v) in vars.iter().enumerate() {
            let left = LEFT + ci as f64 * (PW + GAP);
            let xs: Vec<f64> = cases
                .iter()
                .filter_map(|r| r.inputs.get(*v).copied())
                .collect();
            let (x0, x1) = span(&xs);
            let _ = writeln!(
                s,
                r##"<rect x="{left:.1}" y="{top:.1}" width="{PW}" height="{PH}" fill="none" stroke="#bbb"/>"##
            );
            if ri == rows - 1 {
                let _ = writeln!(
                    s,
                    r##"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text><text x="{:.1}" y="{:.1}" text-anchor="middle" fill="#666">{} … {}</text>"##,
                    left + PW / 2.0,
                    top + PH + 16.0,
                    esc(v),
                    left + PW / 2.0,
                    top + PH + 30.0,
                    short(x0),
                    short(x1)
                );
            }
            let mut dots = String::new();
            for r in cases.iter().step_by(stride) {
                let (Some(x), Some(y)) = (r.inputs.get(*v), value(r, name)) else {
                    continue;
                };
                let px = left + 3.0 + (x - x0) / (x1 - x0) * (PW - 6.0);
                let py = top + PH - 3.0 - (y * scale - y0) / (y1 - y0) * (PH - 6.0);
                let _ = write!(dots, "M{px:.1} {py:.1}h0.01");
            }
            let _ = writeln!(
                s,
                r##"<path d="{dots}" stroke="#1f77b4" stroke-opacity="0.45" stroke-width="2.4" stroke-linecap="round"/>"##
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

fn span(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    match (lo.is_finite(), hi > lo) {
        (true, true) => (lo, hi),
        (true, false) => (lo - 0.5, lo + 0.5),
        _ => (0.0, 1.0),
    }
}

fn short(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

fn pareto_svg(
    passing: &[&Record],
    front: &[&Record],
    optimum: Option<&Record>,
    baseline: Option<&Record>,
) -> String {
    let mut charts = vec![];
    for (x_name, x_label) in [("mass_kg", "mass (kg)"), ("span_m", "span (m)")] {
        let pt = |r: &Record| Some((value(r, x_name)?, value(r, "endurance_s")? / 60.0));
        let mut c = Chart::new(
            &format!(
                "Endurance against {} — the cases passing the filters",
                &x_label[..x_label.find(' ').unwrap_or(x_label.len())]
            ),
            x_label,
            "endurance (min)",
        );
        c.add(
            format!("{} passing", passing.len()),
            passing.iter().filter_map(|r| pt(r)).collect(),
            Style::Markers,
            0,
        );
        let mut f: Vec<(f64, f64)> = front.iter().filter_map(|r| pt(r)).collect();
        f.sort_by(|a, b| a.0.total_cmp(&b.0));
        c.add(
            format!("Pareto front (endurance, mass, span): {}", f.len()),
            f,
            Style::Markers,
            1,
        );
        if let Some(p) = optimum.and_then(pt) {
            c.add("filtered optimum", vec![p], Style::Markers, 2);
        }
        if let Some(p) = baseline.and_then(pt) {
            c.add("baseline", vec![p], Style::Markers, 3);
        }
        charts.push(c);
    }
    stack(&charts)
}

fn sensitivity_svg(surfaces: &[(&str, &str, &str, Surface)], at: &[f64], vars: &[&str]) -> String {
    let charts: Vec<Chart> = surfaces
        .iter()
        .map(|(_, label, unit, s)| {
            let g = s.sensitivities(at);
            let mut c = Chart::new(
                &format!(
                    "{label} at the filtered optimum: change over each variable's range ({unit}; surface held-out R² {:.3})",
                    s.held_out_r2
                ),
                "design variable",
                &format!("Δ {label} ({unit})"),
            );
            let n = vars.len() as f64;
            c.add("0", vec![(0.5, 0.0), (n + 0.5, 0.0)], Style::Dashed, 9);
            for (k, (v, d)) in vars.iter().zip(g).enumerate() {
                let x = (k + 1) as f64;
                c.add(
                    format!("{}. {v} ({d:+.3})", k + 1),
                    vec![(x, 0.0), (x, d)],
                    Style::Line,
                    k,
                );
            }
            c
        })
        .collect();
    stack(&charts)
}

/// Every shape moved `dx` across (drawing units, m).
fn shifted(shapes: Vec<Shape>, dx: f64) -> Vec<Shape> {
    let m = |(x, y): (f64, f64)| (x + dx, y);
    shapes
        .into_iter()
        .map(|s| match s {
            Shape::Polygon {
                points,
                stroke,
                fill,
            } => Shape::Polygon {
                points: points.into_iter().map(m).collect(),
                stroke,
                fill,
            },
            Shape::Line {
                from,
                to,
                stroke,
                label,
            } => Shape::Line {
                from: m(from),
                to: m(to),
                stroke,
                label,
            },
            Shape::Marker { at, color, label } => Shape::Marker {
                at: m(at),
                color,
                label,
            },
            Shape::Disc {
                at,
                radius,
                color,
                label,
            } => Shape::Disc {
                at: m(at),
                radius,
                color,
                label,
            },
        })
        .collect()
}

/// The baseline's and the optimum's overhead and front views side by side, to one
/// scale (`planforms.svg`), with each case's aircraft file beside it.
fn planforms(
    study: &Study,
    out: &Path,
    baseline: Option<&Record>,
    optimum: Option<&Record>,
) -> Result<Vec<String>> {
    let tools = Tools {
        xfoil: None,
        avl: None,
        python: None,
        timeout_s: 60.0,
    };
    let sh = Shared::new(study.clone(), tools, out, None, false)?;
    let mut files = vec![];
    let mut both: Option<Drawing> = None;
    let mut names = vec![];
    for (tag, r) in [("baseline", baseline), ("optimum", optimum)] {
        let Some(r) = r else { continue };
        let values: Vec<f64> = study
            .variables
            .iter()
            .map(|v| r.inputs.get(&v.name).copied())
            .collect::<Option<_>>()
            .ok_or_else(|| anyhow!("{tag}: a variable's value is missing"))?;
        let applied = apply(&sh, &values)?;
        // Kept: the optimum's aircraft file is what a designer takes on from here.
        let path: PathBuf = out.join(format!("aircraft_{tag}.toml"));
        write_atomic(&path, toml::to_string(&applied.aircraft)?.as_bytes())?;
        let ac = tailless_design::definition::Aircraft::load(&path)?;
        let name = match tag {
            "baseline" => format!("baseline ({})", ac.name),
            _ => format!("filtered optimum (case {})", r.case),
        };
        let d = tailless_design::drawing::planform(&name, &ac.wing, &ac.bodies, &[]);
        files.push(format!("aircraft_{tag}.toml"));
        names.push(name);
        both = Some(match both {
            None => d,
            Some(mut a) => {
                // Beside the first, a fifth of a span apart.
                let right = |shapes: &[Shape]| {
                    shapes
                        .iter()
                        .filter_map(|s| match s {
                            Shape::Polygon { points, .. } => {
                                points.iter().map(|p| p.0).reduce(f64::max)
                            }
                            _ => None,
                        })
                        .fold(f64::NEG_INFINITY, f64::max)
                };
                let half = ac.wing.planform().span_m / 2.0;
                let dx = right(&a.shapes) + 0.2 * half + half;
                a.shapes.extend(shifted(d.shapes, dx));
                a
            }
        });
    }
    if let Some(mut d) = both {
        d.title = format!(
            "{}: overhead and front views, to one scale",
            names.join(" | ")
        );
        write_atomic(&out.join("planforms.svg"), d.to_svg().as_bytes())?;
        files.insert(0, "planforms.svg".into());
    }
    Ok(files)
}

struct Page<'a> {
    study: &'a Study,
    all: &'a [Record],
    flown: usize,
    passing: usize,
    failures: &'a [FailureGroup],
    removed: &'a [(String, usize, usize)],
    optimum: Option<&'a Record>,
    baseline: Option<&'a Record>,
    front: &'a [&'a Record],
    surfaces: &'a [(&'static str, &'static str, &'static str, Surface)],
    at: Option<&'a [f64]>,
    vars: &'a [&'a str],
    planforms: &'a [String],
}

fn html(p: &Page) -> String {
    let mut h = page_head(&p.study.name, 1400, "img{margin:6px 0}");
    let _ = write!(
        h,
        r#"<h1>{0}</h1>
<p>{1} cases: {2} flew through the whole chain, {3} failed; {4} pass every filter. Study id <code>{5}</code>.</p>
"#,
        esc(&p.study.name),
        p.all.len(),
        p.flown,
        p.all.len() - p.flown,
        p.passing,
        p.study.id
    );
    h.push_str("<h2>Failures</h2><table><tr><th>stage</th><th>cases</th><th>reason (the first case's)</th></tr>");
    for g in p.failures {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td style=\"text-align:left\">{}</td></tr>",
            esc(&g.stage),
            g.cases.len(),
            esc(&g.line())
        );
    }
    h.push_str("</table><h2>Filters</h2><table><tr><th>filter</th><th>fails it (of those that flew)</th><th>left after this and those above</th></tr>");
    for (t, alone, left) in p.removed {
        let _ = write!(
            h,
            "<tr><td><code>{}</code></td><td>{alone}</td><td>{left}</td></tr>",
            esc(t)
        );
    }
    h.push_str("</table>");
    if let Some(o) = p.optimum {
        let _ = write!(
            h,
            "<h2>Filtered optimum (case {}) against the baseline</h2><h3>Input parameters (the thesis's Table 9)</h3><table><tr><th>parameter</th><th>baseline</th><th>filtered optimum</th><th>% difference</th></tr>",
            o.case
        );
        for v in p.vars {
            let b = p.baseline.and_then(|b| b.inputs.get(*v).copied());
            let x = o.inputs.get(*v).copied();
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                esc(v),
                cell(b),
                cell(x),
                pct(b, x)
            );
        }
        h.push_str("</table><h3>Performance metrics (the thesis's Table 10)</h3><table><tr><th>metric</th><th>baseline</th><th>filtered optimum</th><th>% difference</th></tr>");
        for (name, label, unit, scale) in SHOWN {
            let b = p.baseline.and_then(|b| value(b, name)).map(|v| v * scale);
            let x = value(o, name).map(|v| v * scale);
            let _ = write!(
                h,
                "<tr><td>{label} ({unit})</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                cell(b),
                cell(x),
                pct(b, x)
            );
        }
        h.push_str("</table>");
        if p.baseline.is_none() {
            h.push_str("<p>No baseline record was found beside the records (<code>baseline.json</code>, which <code>tailless explore</code> writes): pass <code>--baseline FILE</code>.</p>");
        }
        if let Some(b) = p.baseline.and_then(|b| b.failure.as_ref()) {
            let _ = write!(
                h,
                "<p>The baseline failed at {}: {}</p>",
                esc(&b.stage),
                esc(&b.reason)
            );
        }
    } else {
        h.push_str("<p>No case passes every filter.</p>");
    }
    if p.planforms.iter().any(|f| f == "planforms.svg") {
        h.push_str("<h2>Planforms (Figure 61): the baseline left, the filtered optimum right</h2><img src=\"planforms.svg\">");
        let files: Vec<String> = p
            .planforms
            .iter()
            .filter(|f| f.ends_with(".toml"))
            .map(|f| format!("<a href=\"{f}\">{f}</a>"))
            .collect();
        let _ = write!(h, "<p>Their aircraft files: {}.</p>", files.join(", "));
    }
    let _ = write!(
        h,
        "<h2>Pareto front</h2><p>{} cases pass the filters; {} of them are beaten by no other on endurance, mass and span together.</p><img src=\"pareto.svg\">",
        p.passing,
        p.front.len()
    );
    h.push_str("<h2>Response surfaces</h2><p>A full quadratic in the design variables per response, fitted on four cases in five that flew and scored on the fifth.</p><table><tr><th>response</th><th>R² fitted</th><th>R² held out</th><th>cases fitted / held out</th></tr>");
    for (_, label, unit, s) in p.surfaces {
        let _ = write!(
            h,
            "<tr><td>{label} ({unit})</td><td>{:.3}</td><td>{:.3}</td><td>{} / {}</td></tr>",
            s.fit_r2, s.held_out_r2, s.fitted, s.held_out
        );
    }
    h.push_str("</table>");
    if p.at.is_some() {
        h.push_str("<h2>Sensitivities at the filtered optimum (Figure 62)</h2><p>Each bar: the change in the response over the variable's whole range at the surface's local slope.</p><img src=\"sensitivity.svg\">");
    }
    h.push_str("<h2>Responses against the design variables (Figures 59 and 60)</h2><img src=\"scatter_all.svg\"><img src=\"scatter_filtered.svg\">");
    h.push_str("</body></html>\n");
    h
}

fn cell(v: Option<f64>) -> String {
    v.map_or_else(|| "—".into(), tailless_flight::flown::sig)
}

fn pct(b: Option<f64>, x: Option<f64>) -> String {
    match (b, x) {
        (Some(b), Some(x)) if b != 0.0 => format!("{:+.2}", 100.0 * (x - b) / b),
        _ => "—".into(),
    }
}
