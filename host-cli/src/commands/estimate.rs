//! `tailless estimate`: a log through the core's on-board estimator and the two
//! autopilots' methods, sample by sample, each scored against the log's own end.

use super::real;
use crate::battery::cellfile::CellFile;
use crate::battery::discharge::Discharge;
use crate::cli::EstimateArgs;
use crate::output::{Output, write_atomic};
use crate::plot::{Chart, Style};
use anyhow::{Result, anyhow, bail};
use serde_json::{Value, json};
use std::fmt::Write;
use tailless_core::Real;
use tailless_core::battery::Pack;
use tailless_core::estimator::baseline::{ArduPilot, ArduPilotParams, Px4, Px4Params, Remaining};
use tailless_core::estimator::{Estimator, EstimatorConfig, Measurement};
use tailless_core::math::Scalar;
use tailless_formats::flightlog::FlightLog;

const NAMES: [&str; 3] = ["tailless", "px4", "ardupilot"];
/// Where in the discharge (fraction of the charge the log delivers) the estimates are scored.
const SCORED_AT: [f64; 4] = [0.2, 0.4, 0.6, 0.8];
/// A log runs to empty when its lowest voltage comes this close to the cell's cutoff, V.
const EMPTY_WITHIN_V: f64 = 0.4;

/// One sample's three answers.
type Row = [Remaining; 3];

pub fn run(a: &EstimateArgs) -> Result<Output> {
    let file = CellFile::load(&a.cell.cell)?;
    let cell = file.cell()?;
    let (d, series, parallel) = read_log(a)?;
    let pack = Pack::new(cell, series, parallel)
        .and_then(|p| p.with_dynamics(file.dynamics.unwrap_or_default()))
        .map_err(|e| anyhow!("pack {series}S{parallel}P of {}: {e}", file.name))?;
    if !a.current_offset.is_finite() {
        bail!("--current-offset {}: not a number", a.current_offset);
    }
    let (ns, np) = (f64::from(series), f64::from(parallel));
    let capacity_ah = cell.nominal_capacity_ah().to_f64() * np;
    let mut ours = Estimator::new(pack, EstimatorConfig::default());
    let mut px4 = Px4::new(Px4Params {
        n_cells: series,
        v_empty: real(a.px4_v_empty),
        v_charged: real(a.px4_v_charged),
        capacity_ah: real(capacity_ah),
        r_internal_ohm: real(a.px4_r_internal),
    });
    let mut ardupilot = ArduPilot::new(ArduPilotParams {
        capacity_ah: real(capacity_ah),
        reserve_ah: 0.0,
    });
    let mut rows: Vec<Row> = Vec::with_capacity(d.len());
    let mut flagged = 0usize;
    let mut measurements = Vec::with_capacity(d.len());
    for k in 0..d.len() {
        let m = Measurement::new(
            d.time_s[k],
            real(d.voltage_v[k] * ns),
            real(d.current_a[k] * np + a.current_offset),
            real(d.temperature_k[k]),
        );
        measurements.push(m);
        let e = *ours.update(&m);
        flagged += usize::from(e.flags != 0);
        rows.push([
            Remaining {
                state_of_charge: e.state_of_charge,
                remaining_ah: e.remaining_ah,
                remaining_s: e.remaining_s,
            },
            px4.update(&m),
            ardupilot.update(&m),
        ]);
    }
    // The truth: the log's own end, where it runs to empty (its lowest voltage near the
    // cutoff): the charge and time left from each sample to there.
    let (end, v_min) = d
        .voltage_v
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1))
        .map(|(k, v)| (k, *v))
        .ok_or_else(|| anyhow!("{}: no samples", a.log.display()))?;
    let empty = v_min <= cell.cutoff_v().to_f64() + EMPTY_WITHIN_V;
    let truth = |k: usize| -> Option<(f64, f64)> {
        (empty && k <= end).then(|| {
            (
                (d.capacity_ah[end] - d.capacity_ah[k]) * np,
                d.time_s[end] - d.time_s[k],
            )
        })
    };
    let mut scores = serde_json::Map::new();
    let mut text = format!(
        "{} as {series}S{parallel}P ({:.3} A·h), {} samples over {:.0} s; {}\n",
        file.name,
        capacity_ah,
        d.len(),
        d.time_s.last().copied().unwrap_or(0.0) - d.time_s.first().copied().unwrap_or(0.0),
        if empty {
            format!(
                "runs to empty at {:.0} s ({:.3} V a cell, the cutoff {:.2} V)",
                d.time_s[end],
                v_min,
                cell.cutoff_v()
            )
        } else {
            format!("does not run to empty (lowest {v_min:.3} V a cell): not scored",)
        }
    );
    if empty {
        let q_end = d.capacity_ah[end];
        let _ = writeln!(
            text,
            "\n  remaining-time error (%) at          {}",
            SCORED_AT.map(|f| format!("{:>6.0} %", 100.0 * f)).join(" ")
        );
        for (j, name) in NAMES.iter().enumerate() {
            let mut at = vec![];
            for f in SCORED_AT {
                let Some(k) = d.capacity_ah.iter().position(|&q| q >= f * q_end) else {
                    continue;
                };
                let Some((true_ah, true_s)) = truth(k) else {
                    continue;
                };
                let r = rows[k][j];
                let time_err = 100.0 * (r.remaining_s.to_f64() - true_s) / true_s;
                at.push(json!({
                    "discharged_fraction": f,
                    "time_s": d.time_s[k],
                    "true_remaining_s": true_s,
                    "remaining_s": finite(r.remaining_s),
                    "remaining_time_error_pct": finite_f64(time_err),
                    "true_remaining_ah": true_ah,
                    "remaining_ah": r.remaining_ah,
                    "remaining_charge_error_ah": r.remaining_ah.to_f64() - true_ah,
                }));
            }
            let errs: Vec<f64> = at
                .iter()
                .filter_map(|v| v["remaining_time_error_pct"].as_f64())
                .collect();
            let mean = errs.iter().map(|e| e.abs()).sum::<f64>() / errs.len().max(1) as f64;
            let worst = errs.iter().fold(0.0f64, |m, e| m.max(e.abs()));
            let _ = writeln!(
                text,
                "  {name:<35} {}   (mean |error| {mean:.1} %, worst {worst:.1} %)",
                errs.iter()
                    .map(|e| format!("{e:>+8.1}"))
                    .collect::<Vec<_>>()
                    .join("")
            );
            scores.insert(
                (*name).into(),
                json!({ "at": at, "mean_abs_time_error_pct": mean, "worst_abs_time_error_pct": worst }),
            );
        }
    }
    // Where the log ends: what each would tell the pilot then.
    let mut last = serde_json::Map::new();
    if let Some(row) = rows.last() {
        let _ = writeln!(
            text,
            "\n  at the log's end        state of charge   remaining A·h   remaining min"
        );
        for (name, r) in NAMES.iter().zip(row) {
            let _ = writeln!(
                text,
                "  {name:<22} {:>14.1} % {:>15.3} {:>15}",
                100.0 * r.state_of_charge.to_f64(),
                r.remaining_ah,
                finite(r.remaining_s).map_or("—".into(), |s| format!("{:.1}", s / 60.0))
            );
            last.insert(
                (*name).into(),
                json!({
                    "state_of_charge": r.state_of_charge,
                    "remaining_ah": r.remaining_ah,
                    "remaining_s": finite(r.remaining_s),
                }),
            );
        }
    }
    let _ = writeln!(text, "  samples the estimator flagged: {flagged}");
    if let Some(path) = &a.samples_csv {
        write_atomic(path, samples_csv(&measurements).as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &a.csv {
        write_atomic(path, csv(&d, &rows, &truth).as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &a.svg {
        write_atomic(path, plot(&d, &rows, &truth, &file.name).as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    Ok(Output {
        json: json!({
            "log": a.log.display().to_string(),
            "cell": file.name,
            "series": series,
            "parallel": parallel,
            "samples": d.len(),
            "current_offset_a": a.current_offset,
            "runs_to_empty": empty,
            "end_time_s": empty.then(|| d.time_s[end]),
            "flagged_samples": flagged,
            "scores": Value::Object(scores),
            "at_end": Value::Object(last),
        }),
        text,
    })
}

/// The log as a discharge of its pack, and the pack's cells: a discharge CSV as it is, a
/// flight log converted (its series count from the flags or the log).
fn read_log(a: &EstimateArgs) -> Result<(Discharge, u16, u16)> {
    let bytes = std::fs::read(&a.log).map_err(|e| anyhow!("{}: {e}", a.log.display()))?;
    if !FlightLog::sniff(&bytes) {
        let d = Discharge::read(&a.log)?;
        let (s, p) = (a.series.unwrap_or(d.pack.0), a.parallel.unwrap_or(d.pack.1));
        return Ok((d, s, p));
    }
    let log = FlightLog::parse(&bytes).map_err(|e| anyhow!("{}: {e}", a.log.display()))?;
    let series = a.series.or(log.cell_count).ok_or_else(|| {
        anyhow!(
            "{}: the log does not say how many cells are in series: give --series",
            a.log.display()
        )
    })?;
    let parallel = a.parallel.unwrap_or(1);
    if log.len() < 2 {
        bail!("{}: fewer than 2 battery samples", a.log.display());
    }
    let csv = log.to_discharge_csv(series, parallel, a.ambient - 273.15);
    Ok((Discharge::parse(&csv, &a.log)?, series, parallel))
}

/// The measurements exactly as the estimators took them: Rust prints the shortest text
/// that reads back to the same bits, so a C `strtof`/`strtod` replay starts from them.
fn samples_csv(ms: &[Measurement]) -> String {
    let mut s = String::from("time_s,pack_voltage_v,pack_current_a,temperature_k\n");
    for m in ms {
        let _ = writeln!(
            s,
            "{:?},{:?},{:?},{:?}",
            m.time_s, m.pack_voltage_v, m.pack_current_a, m.temperature_k
        );
    }
    s
}

fn finite(v: Real) -> Option<f64> {
    finite_f64(v.to_f64())
}

fn finite_f64(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Tidy: one row per sample, the estimators side by side, the truth where there is one.
fn csv(d: &Discharge, rows: &[Row], truth: &dyn Fn(usize) -> Option<(f64, f64)>) -> String {
    let mut out = String::from("time_s");
    for name in NAMES {
        let _ = write!(out, ",{name}_soc,{name}_remaining_ah,{name}_remaining_s");
    }
    out.push_str(",true_remaining_ah,true_remaining_s\n");
    let cell = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for (k, row) in rows.iter().enumerate() {
        let _ = write!(out, "{}", d.time_s[k]);
        for r in row {
            let _ = write!(
                out,
                ",{},{},{}",
                r.state_of_charge,
                r.remaining_ah,
                cell(finite(r.remaining_s))
            );
        }
        let t = truth(k);
        let _ = writeln!(out, ",{},{}", cell(t.map(|x| x.0)), cell(t.map(|x| x.1)));
    }
    out
}

fn plot(
    d: &Discharge,
    rows: &[Row],
    truth: &dyn Fn(usize) -> Option<(f64, f64)>,
    cell: &str,
) -> String {
    let mut c = Chart::new(
        &format!("Remaining time: {cell}"),
        "Time (min)",
        "Remaining time (min)",
    );
    let t_min = |k: usize| d.time_s[k] / 60.0;
    // A remaining time divided by an average current near zero (a pause in the cycle) runs
    // off to hours: held at one and a half times the log's length, so the plot stays read.
    let cap = 1.5
        * (d.time_s.last().copied().unwrap_or(0.0) - d.time_s.first().copied().unwrap_or(0.0))
        / 60.0;
    let true_pts: Vec<(f64, f64)> = (0..rows.len())
        .filter_map(|k| truth(k).map(|(_, s)| (t_min(k), s / 60.0)))
        .collect();
    if !true_pts.is_empty() {
        c.add("true (the log's own end)", true_pts, Style::Dashed, 0);
    }
    for (j, name) in NAMES.iter().enumerate() {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .enumerate()
            .step_by((rows.len() / 2000).max(1))
            .map(|(k, r)| {
                (
                    t_min(k),
                    finite(r[j].remaining_s).map_or(cap, |s| (s / 60.0).min(cap)),
                )
            })
            .collect();
        c.add(*name, pts, Style::Line, j + 1);
    }
    c.to_svg()
}
