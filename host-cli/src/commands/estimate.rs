//! `tailless estimate`: a log through the core's on-board estimator and the two
//! autopilots' methods, sample by sample, each scored against the log's own end.

use crate::cli::EstimateArgs;
use crate::output::Output;
use anyhow::{Result, anyhow, bail};
use serde_json::{Value, json};
use std::fmt::Write;
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_core::Real;
use tailless_core::battery::Pack;
use tailless_core::battery::{Cell, Dynamics, EcmParams};
use tailless_core::estimator::baseline::Remaining;
use tailless_core::estimator::flight::FlightPower;
use tailless_core::estimator::{EstimatorConfig, Measurement};
use tailless_core::math::Scalar;
use tailless_core::mission::{SegmentKind, SpeedChoice};
use tailless_flight::replay::{
    Inputs, LOAD_MODELS, NAMES, Px4Settings, SCORED_AT, Scored, load_log, mean_worst,
    offset_sigma_for, replay, runs_to_empty, score_fields, scores,
};
use tailless_formats::atomic::write_atomic;
use tailless_formats::cellfile::CellModel;
use tailless_formats::cellfile::{CellFile, DEFAULT_CELL};
use tailless_formats::discharge::Discharge;
use tailless_formats::missionfile;
use tailless_formats::vehicle::{LoadedVehicle, VehicleFile};

/// The estimator's flag bits by name, bit 0 first.
const FLAG_NAMES: [&str; 13] = [
    "non_finite_input",
    "time_not_advancing",
    "time_jump",
    "voltage_rejected",
    "charging",
    "outside_model",
    "sample_dropped",
    "current_stuck",
    "current_offset",
    "model_mismatch",
    "scale_at_bound",
    "not_rested",
    "beyond_tables",
];
/// A log runs to empty when its lowest voltage comes this close to the cell's cutoff, V.
const EMPTY_WITHIN_V: f64 = 0.4;

/// One sample's three answers.
type Row = [Remaining; 3];

/// Where the pack and (with a vehicle) its needs come from.
struct Source {
    name: String,
    cell: Cell,
    dynamics: Dynamics<Real>,
    /// The cells' tabulated equivalent circuit, when they have one.
    ecm: Option<EcmParams<Real>>,
    vehicle: Option<LoadedVehicle>,
}

impl Source {
    /// The equivalent circuit on the model asked for (as [`CellFile::equivalent_circuit`]).
    fn equivalent_circuit(&self, model: CellModel) -> Result<Option<EcmParams<Real>>> {
        match (model, self.ecm) {
            (CellModel::Tremblay, _) => Ok(None),
            (CellModel::Ecm, None) => bail!(
                "--model ecm: cell {} has no [ecm] tables (fit them with `tailless battery fit --model ecm`)",
                self.name
            ),
            (_, e) => Ok(e),
        }
    }
}

fn source(a: &EstimateArgs) -> Result<Source> {
    if let Some(path) = &a.vehicle {
        if a.cell.is_some() {
            bail!("--cell and --vehicle: the vehicle's pack is its cell; give one of them");
        }
        let lv = VehicleFile::load(path)?;
        let pack = *lv.vehicle.powertrain().pack();
        return Ok(Source {
            name: lv.name.clone(),
            cell: *pack.cell(),
            dynamics: *pack.dynamics(),
            ecm: pack.equivalent_circuit().copied(),
            vehicle: Some(lv),
        });
    }
    let file = CellFile::load(a.cell.as_deref().unwrap_or(DEFAULT_CELL))?;
    Ok(Source {
        name: file.name.clone(),
        cell: file.cell()?,
        dynamics: file.dynamics.unwrap_or_default(),
        ecm: file.equivalent_circuit(CellModel::Auto)?.copied(),
        vehicle: None,
    })
}

/// What the samples carry beyond a discharge log: the altitude and airspeed (NaN where
/// the log has none), and where a simulated mission's loiter runs (its sample range).
struct Flown {
    altitude_m: Vec<f64>,
    airspeed_m_s: Vec<f64>,
    loiter: Option<(usize, usize)>,
    /// The end voltage as a multiple of the cutoff (a mission's loiter ends at its own).
    cutoff_multiple: f64,
    /// Sensor noise to add (pack V, pack A, 1σ).
    noise: (f64, f64),
    /// The current sensor's offset 1σ the log's kind allows, A.
    offset_sigma_a: f64,
}

pub fn run(a: &EstimateArgs) -> Result<Output> {
    let src = source(a)?;
    let cell = src.cell;
    let (d, series, parallel, flown) = match &a.mission {
        Some(m) => simulate(a, &src, m)?,
        None => read_log(a, &src)?,
    };
    let log_name = a
        .log
        .as_ref()
        .or(a.mission.as_ref())
        .map_or(String::new(), |p| p.display().to_string());
    // The estimators' cells: the pack's own, or the wrong file a fault case gives them.
    let model = CellModel::from(a.model);
    let (est_name, est_cell, est_dynamics, est_ecm) = match &a.estimator_cell {
        Some(c) => {
            let f = CellFile::load(c)?;
            let ecm = f.equivalent_circuit(model)?.copied();
            (
                f.name.clone(),
                f.cell()?,
                f.dynamics.unwrap_or_default(),
                ecm,
            )
        }
        None => (
            src.name.clone(),
            cell,
            src.dynamics,
            src.equivalent_circuit(model)?,
        ),
    };
    let mut pack = Pack::new(est_cell, series, parallel)
        .and_then(|p| p.with_dynamics(est_dynamics))
        .map_err(|e| anyhow!("pack {series}S{parallel}P of {est_name}: {e}"))?;
    pack.set_equivalent_circuit(est_ecm.as_ref())
        .map_err(|e| anyhow!("pack {series}S{parallel}P of {est_name}: [ecm] {e}"))?;
    if !a.current_offset.is_finite() {
        bail!("--current-offset {}: not a number", a.current_offset);
    }
    let np = f64::from(parallel);
    let capacity_ah = cell.nominal_capacity_ah().to_f64() * np;
    let offset_sigma = match a.offset_sigma {
        Some(s) if !(s.is_finite() && (0.0..=100.0).contains(&s)) => {
            bail!("--offset-sigma {s}: must be 0–100 A")
        }
        Some(s) => s,
        None => flown.offset_sigma_a,
    };
    let cfg = EstimatorConfig {
        cutoff_multiple: Real::of(flown.cutoff_multiple),
        current_offset_sigma_a: Real::of(offset_sigma),
        ..EstimatorConfig::default()
    };
    let power = match &src.vehicle {
        Some(lv) => {
            let loiter = a
                .mission
                .as_ref()
                .and_then(|_| loiter_speed(a).ok().flatten());
            Some(
                FlightPower::with_loiter_speed(&lv.vehicle, lv.vehicle.mass_kg(), loiter)
                    .map_err(|e| anyhow!("{}: level flight: {e}", src.name))?,
            )
        }
        None => None,
    };
    let px4 = Px4Settings {
        v_empty: a.px4_v_empty,
        v_charged: a.px4_v_charged,
        r_internal_ohm: a.px4_r_internal,
    };
    let inputs = Inputs {
        current_offset_a: a.current_offset,
        noise: flown.noise,
        altitude_m: flown.altitude_m.clone(),
        airspeed_m_s: flown.airspeed_m_s.clone(),
    };
    let run = replay(&d, pack, power, cfg, px4, &inputs);
    let rows = &run.rows;
    let flight: Vec<[Real; 3]> = run
        .estimates
        .iter()
        .map(|e| [e.loiter_remaining_s, e.cruise_remaining_s, e.range_m])
        .collect();
    let learned = run.estimates.last().copied().unwrap_or_default();
    let mut flag_counts = [0usize; FLAG_NAMES.len()];
    for e in &run.estimates {
        for (bit, count) in flag_counts.iter_mut().enumerate() {
            *count += usize::from(e.flags & (1 << bit) != 0);
        }
    }
    let flagged = run.estimates.iter().filter(|e| e.flags != 0).count();
    let measurements = &run.measurements;
    // The truth: the log's own end, where it runs to empty (its lowest voltage near the
    // cutoff): the charge and time left from each sample to there.
    let end_v = flown.cutoff_multiple * cell.cutoff_v().to_f64();
    let lowest =
        runs_to_empty(&d, end_v, f64::INFINITY).ok_or_else(|| anyhow!("{log_name}: no samples"))?;
    let (end, v_min) = lowest;
    let empty = runs_to_empty(&d, end_v, EMPTY_WITHIN_V).is_some();
    let truth = |k: usize| -> Option<(f64, f64)> {
        (empty && k <= end).then(|| {
            (
                (d.capacity_ah[end] - d.capacity_ah[k]) * np,
                d.time_s[end] - d.time_s[k],
            )
        })
    };
    let mut scores_json = serde_json::Map::new();
    let mut text = format!(
        "{} as {series}S{parallel}P ({:.3} A·h), {} samples over {:.0} s; {}\n",
        src.name,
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
    if a.estimator_cell.is_some() {
        let _ = writeln!(
            text,
            "the estimators are given {est_name}'s cell file, not the pack's own (a fault case)"
        );
    }
    if empty {
        let all = scores(&d, rows, end, np);
        let _ = writeln!(
            text,
            "\n  remaining-charge error (% of pack) at {}\n  (the pack's {capacity_ah:.3} A·h; the charge left is known whatever the load)",
            SCORED_AT.map(|f| format!("{:>6.0} %", 100.0 * f)).join(" ")
        );
        for (name, points) in NAMES.iter().zip(&all) {
            let (mean, worst) = mean_worst(points, |p| p.charge_error_pct(capacity_ah));
            let _ = writeln!(
                text,
                "  {name:<35} {}   (mean |error| {mean:.1} %, worst {worst:.1} %)",
                points
                    .iter()
                    .map(|p| format!("{:>+8.1}", p.charge_error_pct(capacity_ah)))
                    .collect::<Vec<_>>()
                    .join("")
            );
        }
        let _ = writeln!(
            text,
            "\n  remaining-time error (%) at          {}\n  (each under its load model; a drive cycle's or a flight's next minutes may not keep it)",
            SCORED_AT.map(|f| format!("{:>6.0} %", 100.0 * f)).join(" ")
        );
        for ((name, points), load) in NAMES.iter().zip(all).zip(LOAD_MODELS) {
            let at: Vec<Value> = points
                .iter()
                .map(|p| {
                    json!({
                        "discharged_fraction": p.discharged_fraction,
                        "time_s": d.time_s[p.index],
                        "true_remaining_s": p.true_remaining_s,
                        "remaining_s": finite_f64(p.remaining_s),
                        "remaining_time_error_pct": finite_f64(p.time_error_pct()),
                        "true_remaining_ah": p.true_remaining_ah,
                        "remaining_ah": p.remaining_ah,
                        "remaining_charge_error_ah": p.remaining_ah - p.true_remaining_ah,
                        "remaining_charge_error_pct": p.charge_error_pct(capacity_ah),
                    })
                })
                .collect();
            let (mean, worst) = mean_worst(&points, Scored::time_error_pct);
            let _ = writeln!(
                text,
                "  {name:<35} {}   (mean |error| {mean:.1} %, worst {worst:.1} %)",
                points
                    .iter()
                    .map(|p| format!("{:>+8.1}", p.time_error_pct()))
                    .collect::<Vec<_>>()
                    .join("")
            );
            let mut fields = score_fields(&points, capacity_ah, load);
            fields.insert("at".into(), Value::Array(at));
            scores_json.insert((*name).into(), Value::Object(fields));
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
        // Ours knows the energy too: the model's voltage from here to the cutoff.
        if let (Some(e), Some(ours)) = (run.estimates.last(), last.get_mut(NAMES[0])) {
            ours["remaining_wh"] = json!(e.remaining_wh);
            let _ = writeln!(
                text,
                "  {:<22} {:.2} W·h of energy left at the averaged power",
                NAMES[0], e.remaining_wh
            );
        }
    }
    // A simulated mission's loiter: the time it truly flew from each sample to its end,
    // against ours at the vehicle's loiter power (the autopilots have no such answer).
    let mut loiter_score = Value::Null;
    if let Some((k0, k1)) = flown.loiter {
        let span = d.time_s[k1] - d.time_s[k0];
        let mut at = vec![];
        let _ = writeln!(
            text,
            "\n  loiter: {:.1} min flown to {:.2} × cutoff; ours at the tables' loiter power\n  \
             at loiter time   true (min)   predicted (min)   error",
            span / 60.0,
            flown.cutoff_multiple
        );
        for f in SCORED_AT {
            let t = d.time_s[k0] + f * span;
            let Some(k) = (k0..=k1).find(|&k| d.time_s[k] >= t) else {
                continue;
            };
            let true_s = d.time_s[k1] - d.time_s[k];
            let predicted = flight[k][0].to_f64();
            let err = 100.0 * (predicted - true_s) / true_s;
            let _ = writeln!(
                text,
                "  {:>13.0} % {:>12.1} {:>17.1} {:>+8.1} %",
                100.0 * f,
                true_s / 60.0,
                predicted / 60.0,
                err
            );
            at.push(json!({
                "loiter_fraction": f,
                "time_s": d.time_s[k],
                "true_remaining_s": true_s,
                "loiter_remaining_s": predicted,
                "error_pct": err,
            }));
        }
        let errs: Vec<f64> = at.iter().filter_map(|v| v["error_pct"].as_f64()).collect();
        let mean = errs.iter().map(|e| e.abs()).sum::<f64>() / errs.len().max(1) as f64;
        let worst = errs.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        let _ = writeln!(text, "  mean |error| {mean:.1} %, worst {worst:.1} %");
        loiter_score = json!({
            "duration_s": span,
            "at": at,
            "mean_abs_error_pct": mean,
            "worst_abs_error_pct": worst,
        });
    }
    let health = tailless_flight::replay::health(&run.estimates, &d);
    let _ = write!(text, "{}", health.text);
    let _ = writeln!(text, "  samples the estimator flagged: {flagged}");
    let mut flag_json = serde_json::Map::new();
    for (name, &count) in FLAG_NAMES.iter().zip(&flag_counts) {
        if count > 0 {
            let _ = writeln!(text, "    {name}: {count}");
        }
        flag_json.insert((*name).into(), json!(count));
    }
    if let Some(path) = &a.samples_csv {
        write_atomic(path, samples_csv(measurements).as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &a.csv {
        let with_vehicle = src.vehicle.is_some();
        write_atomic(
            path,
            csv(&d, rows, &truth, &flight, &flown, with_vehicle).as_bytes(),
        )?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &a.svg {
        write_atomic(
            path,
            plot(&d, rows, &truth, &src.name, &flight, &flown).as_bytes(),
        )?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &a.charge_svg {
        if !empty {
            bail!(
                "--charge-svg: the log does not run to empty, so there is no truth to plot against"
            );
        }
        write_atomic(
            path,
            charge_plot(&d, rows, &truth, end, capacity_ah, &src.name).as_bytes(),
        )?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    Ok(Output {
        json: json!({
            "log": log_name,
            "cell": src.name,
            "estimator_cell": est_name,
            "series": series,
            "parallel": parallel,
            "samples": d.len(),
            "current_offset_a": a.current_offset,
            "runs_to_empty": empty,
            "end_time_s": empty.then(|| d.time_s[end]),
            "flagged_samples": flagged,
            "health": health.json,
            "flags": Value::Object(flag_json),
            "scores": Value::Object(scores_json),
            "at_end": Value::Object(last),
            "loiter": loiter_score,
            "learned": {
                "current_offset_a": learned.current_offset_a,
                "resistance_scale": learned.resistance_scale,
                "capacity_scale": learned.capacity_scale,
                "power_scale": learned.power_scale,
            },
        }),
        text,
    })
}

/// The log as a discharge of its pack, and the pack's cells: a discharge CSV as it is, a
/// flight log converted (its series count from the flags or the log).
fn read_log(a: &EstimateArgs, src: &Source) -> Result<(Discharge, u16, u16, Flown)> {
    let path = a
        .log
        .as_deref()
        .ok_or_else(|| anyhow!("give --log or --mission"))?;
    let bytes = std::fs::read(path).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let bundled = src.vehicle.as_ref().map(|lv| {
        let p = lv.vehicle.powertrain().pack();
        (p.series(), p.parallel())
    });
    let log = load_log(
        &bytes,
        path,
        a.series,
        a.parallel,
        bundled,
        a.ambient - 273.15,
    )
    .map_err(|e| {
        if e.to_string().contains("give the series count") {
            anyhow!("{e}: --series")
        } else {
            e
        }
    })?;
    Ok((
        log.discharge,
        log.series,
        log.parallel,
        Flown {
            altitude_m: log.altitude_m,
            airspeed_m_s: log.airspeed_m_s,
            loiter: None,
            cutoff_multiple: 1.0,
            noise: (0.0, 0.0),
            offset_sigma_a: offset_sigma_for(&bytes),
        },
    ))
}

/// The loiter speed of the mission's loiter-until-discharged segment, when it sets one.
fn loiter_speed(a: &EstimateArgs) -> Result<Option<Real>> {
    let Some(path) = &a.mission else {
        return Ok(None);
    };
    let m = missionfile::load(path)?;
    Ok(m.segments().iter().find_map(|s| match s.kind {
        SegmentKind::LoiterUntilDischarged {
            speed: SpeedChoice::Fixed(v),
            ..
        } => Some(v),
        _ => None,
    }))
}

/// The mission flown through the core at one-second steps, on the day `--temperature-offset`
/// sets: what its pack's sensors would read, each step a sample (noise added later).
fn simulate(
    a: &EstimateArgs,
    src: &Source,
    path: &std::path::Path,
) -> Result<(Discharge, u16, u16, Flown)> {
    let lv = src
        .vehicle
        .as_ref()
        .ok_or_else(|| anyhow!("--mission needs --vehicle"))?;
    let m = missionfile::load(path)?;
    let s = tailless_flight::sensors::fly(&lv.vehicle, &m, a.temperature_offset, path)?;
    Ok((
        s.log,
        s.series,
        s.parallel,
        Flown {
            altitude_m: s.altitude_m,
            airspeed_m_s: s.airspeed_m_s,
            loiter: s.loiter,
            cutoff_multiple: s.cutoff_multiple,
            noise: (a.noise_voltage, a.noise_current),
            offset_sigma_a: EstimatorConfig::default().current_offset_sigma_a.to_f64(),
        },
    ))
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
/// With a vehicle, ours adds its loiter and cruise times and range; a simulated mission,
/// the loiter's true remaining time.
fn csv(
    d: &Discharge,
    rows: &[Row],
    truth: &dyn Fn(usize) -> Option<(f64, f64)>,
    flight: &[[Real; 3]],
    flown: &Flown,
    with_vehicle: bool,
) -> String {
    let mut out = String::from("time_s");
    for name in NAMES {
        let _ = write!(out, ",{name}_soc,{name}_remaining_ah,{name}_remaining_s");
    }
    out.push_str(",true_remaining_ah,true_remaining_s");
    if with_vehicle {
        out.push_str(",tailless_loiter_remaining_s,tailless_cruise_remaining_s,tailless_range_m");
    }
    if flown.loiter.is_some() {
        out.push_str(",true_loiter_remaining_s");
    }
    out.push('\n');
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
        let _ = write!(out, ",{},{}", cell(t.map(|x| x.0)), cell(t.map(|x| x.1)));
        if with_vehicle {
            let [l, c, r] = flight[k];
            let _ = write!(
                out,
                ",{},{},{}",
                cell(finite(l)),
                cell(finite(c)),
                cell(finite(r))
            );
        }
        if let Some((k0, k1)) = flown.loiter {
            let _ = write!(
                out,
                ",{}",
                cell((k0..=k1).contains(&k).then(|| d.time_s[k1] - d.time_s[k]))
            );
        }
        out.push('\n');
    }
    out
}

fn plot(
    d: &Discharge,
    rows: &[Row],
    truth: &dyn Fn(usize) -> Option<(f64, f64)>,
    cell: &str,
    flight: &[[Real; 3]],
    flown: &Flown,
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
    // The autopilots' first and ours over them, the truth on top: ArduPilot's time jumps
    // to the cap at every stop of a drive cycle and would hide the rest.
    for (j, name) in NAMES.iter().enumerate().rev() {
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
        c.add(*name, pts, style_of(name), j + 1);
    }
    if !true_pts.is_empty() {
        c.add("true (the log's own end)", true_pts, Style::Dashed, 0);
    }
    // A simulated mission: the loiter time, true and ours at the tables' loiter power.
    if let Some((k0, k1)) = flown.loiter {
        let step = ((k1 - k0) / 2000).max(1);
        let truth: Vec<(f64, f64)> = (k0..=k1)
            .step_by(step)
            .map(|k| (t_min(k), (d.time_s[k1] - d.time_s[k]) / 60.0))
            .collect();
        c.add("true loiter (the mission's end)", truth, Style::Dashed, 4);
        let ours: Vec<(f64, f64)> = (k0..=k1)
            .step_by(step)
            .map(|k| (t_min(k), (flight[k][0].to_f64() / 60.0).min(cap)))
            .collect();
        c.add("tailless loiter", ours, Style::Line, 5);
    }
    c.to_svg()
}

/// The autopilots' methods pale, under ours: they are what it is read against.
fn style_of(estimator: &str) -> Style {
    if estimator == NAMES[0] {
        Style::Line
    } else {
        Style::Faint
    }
}

/// Each estimator's remaining-charge error, % of the pack's `capacity_ah`, against the
/// fraction of the log's charge delivered (to its end at `end`), the ±2 % band marked.
fn charge_plot(
    d: &Discharge,
    rows: &[Row],
    truth: &dyn Fn(usize) -> Option<(f64, f64)>,
    end: usize,
    capacity_ah: f64,
    cell: &str,
) -> String {
    let mut c = Chart::new(
        &format!("Remaining-charge error: {cell}"),
        "Discharged (fraction of the log's charge)",
        "Remaining-charge error (% of the pack)",
    );
    let q_end = d.capacity_ah[end].max(1e-9);
    let step = (end / 2000).max(1);
    for (j, name) in NAMES.iter().enumerate().rev() {
        let pts: Vec<(f64, f64)> = (0..=end)
            .step_by(step)
            .filter_map(|k| {
                let (true_ah, _) = truth(k)?;
                let err = 100.0 * (rows[k][j].remaining_ah.to_f64() - true_ah) / capacity_ah;
                Some((d.capacity_ah[k] / q_end, err.clamp(-50.0, 50.0)))
            })
            .collect();
        c.add(*name, pts, style_of(name), j + 1);
    }
    for (label, y) in [("+2 % of the pack", 2.0), ("−2 %", -2.0)] {
        c.add(label, vec![(0.0, y), (1.0, y)], Style::Dashed, 0);
    }
    c.to_svg()
}
