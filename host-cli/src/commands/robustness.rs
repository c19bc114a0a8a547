//! `tailless robustness STUDY`: a fixed vehicle and mission against uncertain conditions.

use crate::cli::RobustnessArgs;
use crate::flight::missionfile;
use crate::flight::robustness::{Case, Knob, Uncertain, distribution, rank, run_study};
use crate::flight::vehicle::VehicleFile;
use crate::output::{Output, write_atomic};
use crate::plot::{Chart, Style, stack};
use crate::units;
use anyhow::{Context as _, Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Deserialize;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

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
}

const NAMES: &str = "sea_level_temperature (C, K, F), headwind (m/s, kt, ft/s), \
                     secondary_current (A, mA), empty_weight_fraction (0..1, with baseline), \
                     loiter_altitude (m, ft), cell_age (cycles, with capacity_loss_per_cycle)";

/// A unit parser of `crate::units`.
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
    let u = Uncertain {
        name: p.name.clone(),
        knob,
        low,
        high,
    };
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

pub fn run(a: &RobustnessArgs) -> Result<Output> {
    let text = std::fs::read_to_string(&a.study)
        .with_context(|| format!("cannot read study file {}", a.study.display()))?;
    let study: Study =
        toml::from_str(&text).with_context(|| format!("study file {}", a.study.display()))?;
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
    let mut failures: Vec<(String, usize)> = vec![];
    for c in &all {
        if let Some(f) = &c.failure {
            let key = super::failure_pattern(f);
            match failures.iter_mut().find(|(k, _)| *k == key) {
                Some(e) => e.1 += 1,
                None => failures.push((key, 1)),
            }
        }
    }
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
    for (k, n) in &failures {
        let _ = writeln!(out, "  failed ({n}): {k}");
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
    if let Some(path) = &a.svg {
        write_atomic(path, svg(&all, ranking.as_ref()).as_bytes())?;
        let _ = writeln!(out, "wrote {}", path.display());
    }
    Ok(Output {
        json: json!({
            "study": a.study.display().to_string(), "vehicle": lv.name,
            "cases": cases, "flew": flown, "seed": seed, "wall_s": wall,
            "cases_per_s": cases as f64 / wall.max(1e-9),
            "parameters": params,
            "failures": failures.iter().map(|(k, n)| json!({ "reason": k, "cases": n })).collect::<Vec<Value>>(),
            "distributions": dists, "ranking_endurance": ranking,
        }),
        text: out,
    })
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

fn svg(cases: &[Case], ranking: Option<&crate::flight::robustness::Ranking>) -> String {
    let v: Vec<f64> = cases
        .iter()
        .filter_map(|c| c.endurance_s.map(|s| s / 60.0))
        .collect();
    let mut charts = vec![];
    if let (Some(lo), Some(hi)) = (
        v.iter().copied().reduce(f64::min),
        v.iter().copied().reduce(f64::max),
    ) {
        let bins = 30usize;
        let w = ((hi - lo) / bins as f64).max(1e-9);
        let mut count = vec![0usize; bins];
        for x in &v {
            count[(((x - lo) / w) as usize).min(bins - 1)] += 1;
        }
        // The histogram as its outline: a step up and across each bin.
        let mut pts = vec![(lo, 0.0)];
        for (k, n) in count.iter().enumerate() {
            let (a, b) = (lo + k as f64 * w, lo + (k + 1) as f64 * w);
            pts.extend([(a, *n as f64), (b, *n as f64)]);
        }
        pts.push((hi, 0.0));
        let mut c = Chart::new(
            "Endurance over the cases",
            "endurance (min)",
            "cases per bin",
        );
        c.add(format!("{} cases", v.len()), pts, Style::Line, 0);
        charts.push(c);
    }
    if let Some(r) = ranking {
        let mut c = Chart::new(
            &format!("What matters to the endurance (R² {:.3})", r.r2),
            "parameter, by rank",
            "standardized regression coefficient",
        );
        // The zero line, half a rank beyond the first and last bars so neither sits on
        // the frame.
        let n = r.coefficients.len() as f64;
        c.add("0", vec![(0.5, 0.0), (n + 0.5, 0.0)], Style::Dashed, 9);
        for (k, (name, src)) in r.coefficients.iter().enumerate() {
            let x = (k + 1) as f64;
            c.add(
                format!("{}. {name} ({src:+.2})", k + 1),
                vec![(x, 0.0), (x, *src)],
                Style::Line,
                k,
            );
        }
        charts.push(c);
    }
    stack(&charts)
}
