//! A robustness study (`tailless robustness STUDY`): a fixed vehicle and mission against
//! uncertain conditions, its distributions and rankings, and its page.

use crate::Said;
use crate::failures::{FailureGroup, group_failures};
use anyhow::{Context as _, Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Deserialize;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tailless_analyses::flight::robustness::{
    Case, Knob, Shape, Uncertain, distribution, rank, run_study,
};
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::esc;
use tailless_chart::page_head;
use tailless_chart::stack;
use tailless_flight::flown::sig;
use tailless_formats::atomic::write_atomic;
use tailless_formats::keys;
use tailless_formats::missionfile;
use tailless_formats::units;
use tailless_formats::vehicle::VehicleFile;

/// The study file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Study {
    /// Vehicle TOML or bundle, relative to the study file.
    vehicle: String,
    mission: String,
    #[serde(default = "default_cases")]
    cases: usize,
    #[serde(default)]
    seed: u64,
    #[serde(rename = "parameter")]
    parameters: Vec<ParamSpec>,
}

fn default_cases() -> usize {
    1000
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParamSpec {
    name: String,
    /// `[low, high]`, in the units the parameter's name says (strings with units, or
    /// numbers in its default unit).
    range: [toml::Value; 2],
    /// `empty_weight_fraction`: the vehicle's own fraction.
    #[serde(default)]
    baseline: Option<f64>,
    /// `cell_age`: the capacity lost per cycle (a fraction; 0.0008 is 20 % at 250).
    #[serde(default)]
    capacity_loss_per_cycle: Option<f64>,
    /// "uniform" (default), "triangular" (with `mode`) or "normal" (with `mean` and
    /// `sd`, truncated to the range); `mode`, `mean` and `sd` in the range's units.
    #[serde(default)]
    distribution: Option<String>,
    mode: Option<toml::Value>,
    mean: Option<toml::Value>,
    sd: Option<toml::Value>,
}

const NAMES: &str = "sea_level_temperature (C, K, F), headwind (m/s, kt, ft/s), \
                     secondary_current (A, mA), empty_weight_fraction (0..1, with baseline), \
                     loiter_altitude (m, ft), cell_age (cycles, with capacity_loss_per_cycle)";

/// A unit parser of `tailless_formats::units`.
type Parse = fn(&str) -> Result<f64, String>;

fn value(v: &toml::Value, parse: Parse) -> Result<f64, String> {
    match v {
        toml::Value::String(s) => parse(s),
        toml::Value::Float(x) => parse(&x.to_string()),
        toml::Value::Integer(x) => parse(&x.to_string()),
        other => Err(format!("{other}: a number or a string with a unit")),
    }
}

fn uncertain(p: &ParamSpec) -> Result<Uncertain> {
    let (knob, parse): (Knob, Parse) = match p.name.as_str() {
        "sea_level_temperature" => (Knob::SeaLevelTemperatureK, units::temperature_k),
        "headwind" => (Knob::HeadwindMS, units::speed_m_s),
        "secondary_current" => (Knob::SecondaryCurrentA, units::current_a),
        "loiter_altitude" => (Knob::LoiterAltitudeM, units::length_m),
        "empty_weight_fraction" => {
            let baseline = p.baseline.ok_or_else(|| {
                anyhow!(
                    "parameter empty_weight_fraction: give baseline (the vehicle's own fraction)"
                )
            })?;
            if !(0.0..0.95).contains(&baseline) {
                bail!("parameter empty_weight_fraction: baseline {baseline}: 0 .. 0.95");
            }
            (Knob::EmptyWeightFraction { baseline }, units::number)
        }
        "cell_age" => {
            let loss_per_cycle = p.capacity_loss_per_cycle.ok_or_else(|| {
                anyhow!("parameter cell_age: give capacity_loss_per_cycle (e.g. 0.0008: 20 % at 250 cycles)")
            })?;
            if !(0.0..0.01).contains(&loss_per_cycle) {
                bail!("parameter cell_age: capacity_loss_per_cycle {loss_per_cycle}: 0 .. 0.01");
            }
            (Knob::CellAgeCycles { loss_per_cycle }, units::number)
        }
        other => bail!("parameter '{other}': one of {NAMES}"),
    };
    let low = value(&p.range[0], parse).map_err(|e| anyhow!("parameter {}: range: {e}", p.name))?;
    let high =
        value(&p.range[1], parse).map_err(|e| anyhow!("parameter {}: range: {e}", p.name))?;
    let field = |v: &Option<toml::Value>, what: &str| -> Result<f64> {
        let v = v
            .as_ref()
            .ok_or_else(|| anyhow!("parameter {}: give {what}", p.name))?;
        value(v, parse).map_err(|e| anyhow!("parameter {}: {what}: {e}", p.name))
    };
    let shape = match p.distribution.as_deref() {
        None | Some("uniform") => Shape::Uniform,
        Some("triangular") => Shape::Triangular {
            mode: field(&p.mode, "mode")?,
        },
        Some("normal") => {
            // A spread is a difference: 10 K of sd is 10 K whatever the scale's zero.
            let mean = field(&p.mean, "mean")?;
            let sd_text =
                p.sd.as_ref()
                    .ok_or_else(|| anyhow!("parameter {}: give sd", p.name))?;
            let sd = match knob {
                Knob::SeaLevelTemperatureK => value(sd_text, units::temperature_delta_k),
                _ => value(sd_text, parse),
            }
            .map_err(|e| anyhow!("parameter {}: sd: {e}", p.name))?;
            Shape::Normal { mean, sd }
        }
        Some(other) => bail!(
            "parameter {}: distribution \"{other}\": uniform, triangular or normal",
            p.name
        ),
    };
    let u = Uncertain {
        name: p.name.clone(),
        knob,
        low,
        high,
        shape,
    };
    u.check()?;
    if let Knob::EmptyWeightFraction { .. } = u.knob
        && !(low > 0.0 && high < 0.95)
    {
        bail!("parameter empty_weight_fraction: range {low} .. {high}: within 0 .. 0.95");
    }
    if let Knob::CellAgeCycles { loss_per_cycle } = u.knob
        && !(low >= 0.0 && loss_per_cycle * high < 0.9)
    {
        bail!("parameter cell_age: range {low} .. {high} cycles: from 0, losing under 90 %");
    }
    Ok(u)
}

type Getter = fn(&Case) -> Option<f64>;

const RESPONSES: [(&str, Getter); 4] = [
    ("endurance_s", |c| c.endurance_s),
    ("energy_wh", |c| c.energy_wh),
    ("min_cell_voltage_v", |c| c.min_cell_voltage_v),
    ("time_to_climb_s", |c| c.time_to_climb_s),
];

/// What a robustness study is asked for.
#[derive(Debug, Clone)]
pub struct Request {
    /// The study file (TOML): `vehicle`, `mission`, `cases`, `seed`, `[[parameter]]`s.
    pub study: PathBuf,
    /// Cases instead of the study's.
    pub cases: Option<usize>,
    /// Seed instead of the study's.
    pub seed: Option<u64>,
    /// A CSV of one row per case.
    pub csv: Option<PathBuf>,
    /// The histograms and rankings as SVG.
    pub svg: Option<PathBuf>,
    /// A directory for the static page (report.html, robustness.svg, cases.csv).
    pub report: Option<PathBuf>,
}

/// The study of `a`: every case flown, the files asked for written.
pub fn run(a: &Request) -> Result<Said> {
    let text = std::fs::read_to_string(&a.study)
        .with_context(|| format!("cannot read study file {}", a.study.display()))?;
    let study: Study = toml::from_str(&text)
        .map_err(|e| keys::toml_error(&format!("study file {}", a.study.display()), &text, &e))?;
    let dir = a.study.parent().unwrap_or(Path::new("."));
    let vehicle_path: PathBuf = dir.join(&study.vehicle);
    let mission_path: PathBuf = dir.join(&study.mission);
    let lv = VehicleFile::load(&vehicle_path)?;
    let mission = missionfile::load(&mission_path)?;
    let params = study
        .parameters
        .iter()
        .map(uncertain)
        .collect::<Result<Vec<_>>>()
        .with_context(|| format!("study file {}", a.study.display()))?;
    let cases = a.cases.unwrap_or(study.cases);
    let seed = a.seed.unwrap_or(study.seed);
    let bar = ProgressBar::new(cases as u64).with_style(
        ProgressStyle::with_template("robustness [{bar:30}] {pos}/{len} {per_sec} eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let t0 = Instant::now();
    let all = run_study(&lv.vehicle, &mission, &params, cases, seed, &|| bar.inc(1))?;
    let wall = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let flown = all.iter().filter(|c| c.failure.is_none()).count();
    let failures = group_failures(
        all.iter()
            .filter_map(|c| c.failure.as_deref().map(|f| (c.index, "", f))),
    );
    let mut out = format!(
        "{}: {} cases ({} flew, {} failed) of {} × {} in {:.2} s ({:.0} cases/s), seed {seed}\n",
        a.study.display(),
        cases,
        flown,
        cases - flown,
        lv.name,
        mission_path.display(),
        wall,
        cases as f64 / wall.max(1e-9)
    );
    for g in &failures {
        let _ = writeln!(out, "  failed: {}", g.line());
    }
    let _ = writeln!(
        out,
        "\n  response              P5          P50         P95         mean        min … max"
    );
    let mut dists = serde_json::Map::new();
    for (name, get) in RESPONSES {
        let v: Vec<f64> = all.iter().filter_map(get).collect();
        if let Some(d) = distribution(&v) {
            let _ = writeln!(
                out,
                "  {name:<20} {:>10.4} {:>11.4} {:>11.4} {:>11.4}   {:.4} … {:.4}",
                d.p5, d.p50, d.p95, d.mean, d.min, d.max
            );
            dists.insert(name.into(), json!(d));
        }
    }
    let ranking = rank(&params, &all, |c| c.endurance_s);
    if let Some(r) = &ranking {
        let _ = writeln!(
            out,
            "\n  what matters to the endurance (standardized regression coefficients, R² {:.3}):",
            r.r2
        );
        for (name, c) in &r.coefficients {
            let _ = writeln!(out, "    {name:<24} {c:+.3}");
        }
    }
    if let Some(path) = &a.csv {
        write_atomic(path, csv(&params, &all).as_bytes())?;
        let _ = writeln!(out, "wrote {}", path.display());
    }
    let climb = rank(&params, &all, |c| c.time_to_climb_s);
    let rankings: Vec<(&str, tailless_analyses::flight::robustness::Ranking)> = [
        ("endurance", ranking.clone()),
        ("time to climb", climb.clone()),
    ]
    .into_iter()
    .filter_map(|(n, r)| Some((n, r?)))
    .collect();
    if let Some(path) = &a.svg {
        write_atomic(path, svg(&all, &rankings).as_bytes())?;
        let _ = writeln!(out, "wrote {}", path.display());
    }
    if let Some(dir) = &a.report {
        tailless_formats::atomic::make_dir(dir)?;
        write_atomic(&dir.join("robustness.svg"), svg(&all, &rankings).as_bytes())?;
        write_atomic(&dir.join("cases.csv"), csv(&params, &all).as_bytes())?;
        let page = report_html(
            &a.study, &lv.name, &params, &all, &failures, &dists, &rankings, wall,
        );
        write_atomic(&dir.join("report.html"), page.as_bytes())?;
        let _ = writeln!(out, "report: {}", dir.join("report.html").display());
    }
    Ok(Said {
        json: json!({
            "study": a.study.display().to_string(), "vehicle": lv.name,
            "cases": cases, "flew": flown, "seed": seed, "wall_s": wall,
            "cases_per_s": cases as f64 / wall.max(1e-9),
            "parameters": params,
            "failures": failures.iter().map(FailureGroup::json).collect::<Vec<Value>>(),
            "distributions": dists, "ranking_endurance": ranking, "ranking_time_to_climb": climb,
        }),
        text: out,
    })
}

/// The study as one static page, in the design study report's form: the parameters and
/// their distributions, the failures, each response's percentiles, the rankings.
#[allow(clippy::too_many_arguments)]
fn report_html(
    study: &Path,
    vehicle: &str,
    params: &[Uncertain],
    cases: &[Case],
    failures: &[FailureGroup],
    dists: &serde_json::Map<String, Value>,
    rankings: &[(&str, tailless_analyses::flight::robustness::Ranking)],
    wall: f64,
) -> String {
    let flew = cases.iter().filter(|c| c.failure.is_none()).count();
    let mut h = page_head(&format!("Robustness: {vehicle}"), 1100, "");
    let _ = write!(
        h,
        r#"<h1>Robustness of {v}</h1><p>{s}: {n} cases, {flew} flew, {f} failed, in {wall:.2} s (every case in the core, in-process).</p>
<h2>Parameters</h2><table><tr><th>parameter</th><th>low (SI)</th><th>high (SI)</th><th>distribution</th></tr>"#,
        v = esc(vehicle),
        s = esc(&study.display().to_string()),
        n = cases.len(),
        f = cases.len() - flew,
    );
    for p in params {
        let shape = match p.shape {
            Shape::Uniform => "uniform".to_string(),
            Shape::Triangular { mode } => format!("triangular, mode {mode:.4}"),
            Shape::Normal { mean, sd } => format!("normal {mean:.4} ± {sd:.4}, truncated"),
        };
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{shape}</td></tr>",
            esc(&p.name),
            p.low,
            p.high
        );
    }
    h.push_str(
        "</table><h2>Failures</h2><table><tr><th>cases</th><th>reason (the first case's)</th></tr>",
    );
    for g in failures {
        let _ = write!(
            h,
            "<tr><td>{}</td><td style=\"text-align:left\">{}</td></tr>",
            g.cases.len(),
            esc(&g.line())
        );
    }
    h.push_str("</table><h2>Responses</h2><table><tr><th>response</th><th>P5</th><th>P50</th><th>P95</th><th>mean</th><th>min</th><th>max</th></tr>");
    for (name, d) in dists {
        let g = |k: &str| d[k].as_f64().unwrap_or(f64::NAN);
        let _ = write!(
            h,
            "<tr><td>{name}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td></tr>",
            g("p5"),
            g("p50"),
            g("p95"),
            g("mean"),
            g("min"),
            g("max")
        );
    }
    h.push_str("</table>");
    for (name, r) in rankings {
        let _ = write!(
            h,
            "<h2>What matters to the {name}</h2><p>Standardized regression coefficients (R² {:.3}): the change in the response, in its standard deviations, per standard deviation of each parameter.</p><table><tr><th>parameter</th><th>coefficient</th></tr>",
            r.r2
        );
        for (p, c) in &r.coefficients {
            let _ = write!(h, "<tr><td>{}</td><td>{c:+.3}</td></tr>", esc(p));
        }
        h.push_str("</table>");
    }
    h.push_str("<h2>Histograms and rankings</h2><img src=\"robustness.svg\"><p><a href=\"cases.csv\">cases.csv</a>: one row per case.</p></body></html>\n");
    h
}

fn csv(params: &[Uncertain], cases: &[Case]) -> String {
    let mut s = String::from("case");
    for p in params {
        let _ = write!(s, ",{}", p.name);
    }
    for (name, _) in RESPONSES {
        let _ = write!(s, ",{name}");
    }
    s.push_str(",failure\n");
    let cell = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
    for c in cases {
        let _ = write!(s, "{}", c.index);
        for x in &c.inputs {
            let _ = write!(s, ",{x}");
        }
        for (_, get) in RESPONSES {
            let _ = write!(s, ",{}", cell(get(c)));
        }
        let why = c.failure.as_deref().unwrap_or("").replace(['"', ','], ";");
        let _ = writeln!(s, ",{why}");
    }
    s
}

/// A response's histogram as its outline (a step up and across each bin), in `scale`
/// of SI.
fn histogram(cases: &[Case], name: &str, get: Getter, unit: &str, scale: f64) -> Option<Chart> {
    let v: Vec<f64> = cases.iter().filter_map(get).map(|x| x * scale).collect();
    let (lo, hi) = (
        v.iter().copied().reduce(f64::min)?,
        v.iter().copied().reduce(f64::max)?,
    );
    let bins = 30usize;
    let w = ((hi - lo) / bins as f64).max(1e-9);
    let mut count = vec![0usize; bins];
    for x in &v {
        count[(((x - lo) / w) as usize).min(bins - 1)] += 1;
    }
    let mut pts = vec![(lo, 0.0)];
    for (k, n) in count.iter().enumerate() {
        let (a, b) = (lo + k as f64 * w, lo + (k + 1) as f64 * w);
        pts.extend([(a, *n as f64), (b, *n as f64)]);
    }
    pts.push((hi, 0.0));
    let d = distribution(&v)?;
    let mut c = Chart::new(
        &format!(
            "{name} over {} cases: P5 {}, P50 {}, P95 {} {unit}",
            v.len(),
            sig(d.p5),
            sig(d.p50),
            sig(d.p95)
        ),
        &format!("{name} ({unit})"),
        "cases per bin",
    );
    // The title says how many; a one-entry legend would say it again.
    c.add("", pts, Style::Line, 0);
    for (label, x) in [("P5", d.p5), ("P50", d.p50), ("P95", d.p95)] {
        c.event(x, format!("{label} {}", sig(x)));
    }
    Some(c)
}

/// The standardized regression coefficients as bars, a zero line under them.
fn ranking_chart(name: &str, r: &tailless_analyses::flight::robustness::Ranking) -> Chart {
    // Horizontal bars, the strongest on top, each named on the axis; positive and
    // negative effects in two colours, the zero line marked.
    let mut c = Chart::new(
        &format!("What matters to the {name} (R² {:.2})", r.r2),
        "standardized regression coefficient (effect of one σ of the parameter, in σ of the response)",
        "",
    );
    let n = r.coefficients.len();
    for (k, (p, src)) in r.coefficients.iter().enumerate() {
        let y = (n - k) as f64;
        c.y_names.push((y, format!("{p} ({src:+.2})")));
        let color = usize::from(*src < 0.0);
        c.add(p.to_string(), vec![(0.0, y), (*src, y)], Style::Bar, color);
    }
    // Half a bar beyond the first and last, so neither sits on the frame.
    c.add(
        "",
        vec![(0.0, 0.4), (0.0, n as f64 + 0.6)],
        Style::Dashed,
        2,
    );
    for s in &mut c.series {
        s.label.clear();
    }
    c
}

/// Every response's histogram (endurance in minutes), then the rankings.
fn svg(
    cases: &[Case],
    rankings: &[(&str, tailless_analyses::flight::robustness::Ranking)],
) -> String {
    let mut charts: Vec<Chart> = [
        ("endurance", RESPONSES[0].1, "min", 1.0 / 60.0),
        ("time to climb", RESPONSES[3].1, "s", 1.0),
        ("energy", RESPONSES[1].1, "W·h", 1.0),
    ]
    .into_iter()
    .filter_map(|(n, g, u, k)| histogram(cases, n, g, u, k))
    .collect();
    charts.extend(rankings.iter().map(|(n, r)| ranking_chart(n, r)));
    stack(&charts)
}
