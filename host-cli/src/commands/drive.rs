//! `tailless drive check --drive D --bench FILE…`: the drive model against thrust-stand
//! runs, step by step, with the residuals beside the thesis's Table 4.

use crate::cli::{DriveCheckArgs, esc_endpoints, half_of};
use crate::output::Output;
use anyhow::{Context as _, Result, anyhow, bail};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::PathBuf;
use tailless_analyses::propulsion::bench::{
    BenchSource, CheckRow, EscEndpoints, Quantities, Residual, esc_seen, fit_endpoints,
    fit_esc_efficiency, residual,
};
use tailless_analyses::propulsion::motor_fit::half;
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::stack;
use tailless_core::math::Scalar;
use tailless_core::propulsion::EscEfficiency;
use tailless_formats::atomic::write_atomic;
use tailless_formats::bench::BenchLog;
use tailless_formats::drive::{DriveFile, MotorFile};
use tailless_formats::units;
use tailless_studies::failures::group_failures;

/// The thesis's Table 4: its propulsion module and MotoCalc against bench tests, mean
/// absolute residuals in per cent.
const THESIS_TABLE4: [(&str, f64, f64); 3] = [
    ("rpm", 15.6, 14.2),
    ("thrust", 31.5, 18.2),
    ("current", 12.4, 26.2),
];

/// Measured values below these are left out of the per cents (near-idle steps).
const FLOORS: [(&str, f64); 5] = [
    ("rpm", 500.0),
    ("thrust_n", 0.5),
    ("torque_nm", 0.02),
    ("current_a", 0.5),
    ("power_w", 10.0),
];

fn supply(s: &str) -> Result<BenchSource> {
    if s.trim() == "measured" {
        return Ok(BenchSource::Measured);
    }
    let mut parts = s.split(',');
    let v = parts.next().unwrap_or("");
    let voltage_v = units::voltage_v(v).map_err(|e| anyhow!("--supply: {e}"))?;
    let resistance_ohm = match parts.next() {
        Some(r) => units::resistance_ohm(r).map_err(|e| anyhow!("--supply: {e}"))?,
        None => 0.0,
    };
    Ok(BenchSource::Supply {
        voltage_v,
        resistance_ohm,
    })
}

/// MODELS (20) as a formula.
fn law_text(law: &EscEfficiency) -> String {
    match *law {
        EscEfficiency::Constant(c) => format!("η = {c:.3}"),
        EscEfficiency::Throttle {
            a1_per_v,
            a0,
            b_per_a,
            c1_per_v,
            c0,
        } => format!(
            "η = δ·({a1_per_v:.5}·E {a0:+.4}) {b_per_a:+.5}·I {c1_per_v:+.5}·E {c0:+.4} (E V, I A)"
        ),
    }
}

type Getter = fn(&Quantities) -> Option<f64>;

fn getters() -> [(&'static str, Getter); 5] {
    [
        ("rpm", |q| Some(q.rpm)),
        ("thrust_n", |q| Some(q.thrust_n)),
        ("torque_nm", |q| q.torque_nm),
        ("current_a", |q| Some(q.current_a)),
        ("power_w", |q| Some(q.power_w)),
    ]
}

fn residuals(rows: &[CheckRow]) -> Vec<(&'static str, Option<Residual>)> {
    getters()
        .iter()
        .zip(FLOORS)
        .map(|((name, get), (_, floor))| (*name, residual(rows, get, floor)))
        .collect()
}

fn residuals_json(r: &[(&str, Option<Residual>)]) -> Value {
    Value::Object(r.iter().map(|(n, v)| (n.to_string(), json!(v))).collect())
}

/// One bench file checked: its steps, and the ESC's end points used (fitted, with the
/// duty's rms misfit and the ESC's median efficiency as the motor shows it, when asked).
pub struct Checked {
    pub path: PathBuf,
    pub rows: Vec<CheckRow>,
    pub endpoints: EscEndpoints,
    pub fitted: Option<(f64, f64)>,
    /// The ESC efficiency law fitted on the run, and its rms misfit.
    pub esc_law: Option<(EscEfficiency, f64)>,
}

/// `--esc-efficiency`: the drive file's, a constant, or fitted.
enum EfficiencyArg {
    Drive,
    Constant(f64),
    Fit,
}

fn efficiency_arg(s: &str) -> Result<EfficiencyArg> {
    match s.trim() {
        "drive" => Ok(EfficiencyArg::Drive),
        "fit" => Ok(EfficiencyArg::Fit),
        v => match v.parse::<f64>() {
            Ok(x) if x > 0.0 && x <= 1.0 => Ok(EfficiencyArg::Constant(x)),
            _ => bail!("--esc-efficiency '{s}': drive, fit, or a constant in (0, 1]"),
        },
    }
}

fn check_rows(a: &DriveCheckArgs) -> Result<Vec<Checked>> {
    let mut file = DriveFile::read(&a.drive)?;
    if let Some(m) = &a.motor {
        file = file.with_motor(&MotorFile::load(m)?);
    }
    let drive = file
        .build(a.drive.parent().unwrap_or(std::path::Path::new(".")))
        .with_context(|| format!("drive file {}", a.drive.display()))?;
    let source = supply(&a.supply)?;
    let ends = if a.esc_endpoints.trim() == "drive" {
        Some(file.esc.throttle_endpoints_us.map_or_else(
            EscEndpoints::default,
            |[low_us, high_us]| EscEndpoints { low_us, high_us },
        ))
    } else {
        esc_endpoints(&a.esc_endpoints)?
    };
    if !(a.density > 0.1 && a.density < 2.0) {
        bail!("--density {}: 0.1..2 kg/m³", a.density);
    }
    let d = drive.powertrain.drive();
    let efficiency = efficiency_arg(&a.esc_efficiency)?;
    a.bench
        .iter()
        .map(|p| {
            let mut log = BenchLog::load(p)?;
            log.rows = half(&log.rows, half_of(a.rows));
            let seen = esc_seen(&d.motor, Scalar::to_f64(d.esc.resistance_ohm), &log);
            let mut here = d.clone();
            let esc_law = match efficiency {
                EfficiencyArg::Drive => None,
                EfficiencyArg::Constant(x) => {
                    here.esc.efficiency = EscEfficiency::Constant(x as tailless_core::Real);
                    None
                }
                EfficiencyArg::Fit => {
                    let (law, rms) = fit_esc_efficiency(&seen, &log)
                        .map_err(|e| anyhow!("{}: --esc-efficiency fit: {e}", p.display()))?;
                    here.esc.efficiency = law;
                    Some((law, rms))
                }
            };
            let (endpoints, fitted) = match ends {
                Some(e) => (e, None),
                None => {
                    let (e, rms) = fit_endpoints(&seen)
                        .map_err(|e| anyhow!("{}: --esc-endpoints fit: {e}", p.display()))?;
                    let mut eff: Vec<f64> = seen.iter().map(|s| s.efficiency).collect();
                    eff.sort_by(f64::total_cmp);
                    (
                        e,
                        Some((rms, eff.get(eff.len() / 2).copied().unwrap_or(f64::NAN))),
                    )
                }
            };
            let rows = tailless_analyses::propulsion::bench::check(
                &here,
                &log,
                source,
                endpoints,
                a.density,
                a.temperature,
            )?;
            Ok(Checked {
                path: p.clone(),
                rows,
                endpoints,
                fitted,
                esc_law,
            })
        })
        .collect()
}

pub fn check(a: &DriveCheckArgs) -> Result<Output> {
    let checked = check_rows(a)?;
    let runs: Vec<(PathBuf, Vec<CheckRow>)> = checked
        .iter()
        .map(|c| (c.path.clone(), c.rows.clone()))
        .collect();
    let all: Vec<CheckRow> = runs.iter().flat_map(|r| r.1.clone()).collect();
    let mut text = format!(
        "{} bench steps from {} {} through {} ({} supply):\n",
        all.len(),
        runs.len(),
        if runs.len() == 1 { "file" } else { "files" },
        a.drive.display(),
        a.supply
    );
    let pct = |r: &Option<Residual>| {
        r.map_or("—".to_string(), |r| {
            format!("{:5.1} % ({:+.1})", r.mean_abs_pct, r.bias_pct)
        })
    };
    let mut files = vec![];
    for (c, (path, rows)) in checked.iter().zip(&runs) {
        let skipped: Vec<Value> = rows
            .iter()
            .filter_map(|r| {
                r.skipped
                    .as_ref()
                    .map(|why| json!({ "throttle": r.throttle, "reason": why }))
            })
            .collect();
        let res = residuals(rows);
        let _ = writeln!(
            text,
            "  {}: {} steps, {} skipped{}",
            path.display(),
            rows.len(),
            skipped.len(),
            skip_reasons(rows)
        );
        let e = c.endpoints;
        match c.fitted {
            Some((rms, eff)) => {
                let _ = writeln!(
                    text,
                    "    ESC end points fitted on this run through the drive's motor: {:.0} … {:.0} µs (duty rms {rms:.3}); its efficiency as the motor shows it, median {eff:.3}",
                    e.low_us, e.high_us
                );
            }
            None => {
                let _ = writeln!(
                    text,
                    "    ESC end points {:.0} … {:.0} µs",
                    e.low_us, e.high_us
                );
            }
        }
        if let Some((law, rms)) = &c.esc_law {
            let _ = writeln!(
                text,
                "    ESC efficiency fitted on this run: {} (rms {rms:.3})",
                law_text(law)
            );
        }
        for (name, r) in &res {
            let _ = writeln!(text, "    {name:<10} mean |error| (bias) {}", pct(r));
        }
        files.push(json!({
            "path": path.display().to_string(), "steps": rows.len(), "skipped": skipped,
            "residuals": residuals_json(&res), "esc_endpoints_us": [e.low_us, e.high_us],
            "esc_fit": c.fitted.map(|(rms, eff)| json!({ "duty_rms": rms, "median_efficiency": eff })),
            "esc_efficiency_fit": c.esc_law.map(|(law, rms)| json!({ "law": law, "rms": rms })),
        }));
    }
    let overall = residuals(&all);
    let _ = writeln!(
        text,
        "  all files, against the thesis's Table 4 (its module / MotoCalc):"
    );
    for (name, thesis, motocalc) in THESIS_TABLE4 {
        let key = match name {
            "thrust" => "thrust_n",
            "current" => "current_a",
            other => other,
        };
        let ours = overall.iter().find(|r| r.0 == key).and_then(|r| r.1);
        let _ = writeln!(
            text,
            "    {name:<8} ours {}   thesis {thesis:.1} %   MotoCalc {motocalc:.1} %",
            pct(&ours)
        );
    }
    if let Some(path) = &a.csv {
        write_atomic(path, csv(&runs).as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &a.svg {
        write_atomic(path, svg(&runs).as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    let table4: Vec<Value> = THESIS_TABLE4
        .iter()
        .map(|(n, t, m)| json!({ "quantity": n, "thesis_pct": t, "motocalc_pct": m }))
        .collect();
    Ok(Output {
        json: json!({
            "drive": a.drive.display().to_string(), "supply": a.supply,
            "esc_endpoints_us": a.esc_endpoints, "density_kg_m3": a.density,
            "files": files, "residuals": residuals_json(&overall), "thesis_table4": table4,
            "rows": runs.iter().map(|(p, rows)| json!({ "path": p.display().to_string(), "rows": rows })).collect::<Vec<_>>(),
        }),
        text,
    })
}

fn csv(runs: &[(PathBuf, Vec<CheckRow>)]) -> String {
    let mut out = String::from("throttle,bus_voltage_v");
    for (name, _) in getters() {
        let _ = write!(out, ",measured_{name},predicted_{name}");
    }
    out.push_str(",file\n");
    let cell = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
    for (path, rows) in runs {
        for r in rows {
            let _ = write!(out, "{},{}", r.throttle, r.bus_voltage_v);
            for (_, get) in getters() {
                let m = get(&r.measured);
                let p = r.predicted.as_ref().and_then(get);
                let _ = write!(out, ",{},{}", cell(m), cell(p));
            }
            let _ = writeln!(out, ",{}", path.display());
        }
    }
    out
}

/// ": 2 above the motor's 52 A rating" — the skipped steps' reasons, each once with its
/// count; empty when none was skipped.
fn skip_reasons(rows: &[CheckRow]) -> String {
    let groups = group_failures(
        rows.iter()
            .enumerate()
            .filter_map(|(k, r)| r.skipped.as_deref().map(|why| (k + 1, "", why))),
    );
    if groups.is_empty() {
        return String::new();
    }
    let said: Vec<String> = groups
        .iter()
        .map(|g| {
            let steps: Vec<String> = g.cases.iter().map(usize::to_string).collect();
            let noun = if g.cases.len() == 1 { "step" } else { "steps" };
            format!("{noun} {}: {}", steps.join(", "), short(&g.example))
        })
        .collect();
    format!(" ({})", said.join("; "))
}

/// A skip reason's last clause without its range, numbers to four figures: short enough
/// for a chart.
fn short(why: &str) -> String {
    let last = why.rsplit(": ").next().unwrap_or(why);
    let cut = last.split(", [").next().unwrap_or(last);
    crate::output::tidy_numbers(cut)
}

fn svg(runs: &[(PathBuf, Vec<CheckRow>)]) -> String {
    let charts: Vec<Chart> = [
        ("Rotation speed", "RPM", getters()[0].1),
        ("Thrust", "thrust (N)", getters()[1].1),
        ("Current", "ESC input current (A)", getters()[3].1),
    ]
    .iter()
    .map(|(title, y, get)| {
        let mut c = Chart::new(
            &format!("{title}: measured (markers) and predicted (lines)"),
            "duty",
            y,
        );
        for (k, (path, rows)) in runs.iter().enumerate() {
            let name = path
                .file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().into_owned());
            let name = name.trim_start_matches("T-motor_16x54_static_").to_string();
            c.add(
                format!("{name}, measured"),
                rows.iter()
                    .filter_map(|r| get(&r.measured).map(|v| (r.duty, v)))
                    .collect(),
                Style::Markers,
                k,
            );
            let line = c.add(
                format!("{name}, model"),
                rows.iter()
                    .filter_map(|r| r.predicted.as_ref().and_then(get).map(|v| (r.duty, v)))
                    .collect(),
                Style::Line,
                k,
            );
            // Where the model's line stops short of the run, why.
            let last = line.points.last().map_or(f64::NEG_INFINITY, |p| p.0);
            if let Some(why) = rows
                .iter()
                .filter(|r| r.duty > last)
                .find_map(|r| r.skipped.as_deref())
            {
                line.end_note = Some(format!("model stops: {}", short(why)));
            }
        }
        c
    })
    .collect();
    stack(&charts)
}
