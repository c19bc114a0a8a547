//! The equivalent-circuit cell at the command line: its fit's report, its scores against
//! logs, its plots, and `battery capacity` (charge and energy to cutoff).

use crate::battery::cellfile::CellFile;
use crate::battery::discharge::Discharge;
use crate::battery::ecm_fit::replay::{Score, predict_scaled};
use crate::battery::ecm_fit::{self, EcmFitOptions, EcmFitReport, resync};
use crate::cli::CapacityArgs;
use crate::output::{Output, write_atomic};
use crate::plot::{Chart, Style, stack};
use anyhow::{Result, anyhow};
use serde_json::json;
use std::fmt::Write;
use tailless_core::Real;
use tailless_core::battery::{EcmParams, EcmState, Held};
use tailless_core::math::Scalar;

/// Whether `auto` picks the equivalent circuit: the logs carry current steps (pulses, a
/// drive cycle) or lie at several temperatures.
pub fn wants_ecm(files: &[Discharge]) -> bool {
    let steps = ecm_fit::has_current_steps(files);
    let mut temps: Vec<f64> = files
        .iter()
        .map(ecm_fit::replay::file_temperature_k)
        .collect();
    temps.sort_by(f64::total_cmp);
    let several = temps
        .windows(2)
        .any(|w| w[1] - w[0] > ecm_fit::SAME_TEMPERATURE_K);
    steps || several
}

pub fn fit(
    files: &[Discharge],
    nominal_capacity_ah: Option<f64>,
    cutoff_v: Option<f64>,
    branches: u8,
) -> Result<EcmFitReport> {
    ecm_fit::fit(
        files,
        &EcmFitOptions {
            nominal_capacity_ah,
            cutoff_v,
            branches: usize::from(branches),
            max_iterations: 0,
        },
    )
}

/// The held-edge mask in words.
fn held_text(h: u8) -> String {
    let h = Held(h);
    let mut out = vec![];
    for (flag, name) in [
        (Held::SOC_LOW, "below the lowest charge"),
        (Held::SOC_HIGH, "above full"),
        (
            Held::COLD,
            "colder than the tables (resistances on the Arrhenius law)",
        ),
        (
            Held::HOT,
            "warmer than the tables (resistances on the Arrhenius law)",
        ),
    ] {
        if h.contains(flag) {
            out.push(name);
        }
    }
    out.join(", ")
}

pub fn scores_text(scores: &[Score]) -> String {
    let mut t = String::from(
        "  file                                      T (°C)   points   rms (mV)   max (mV)   last 10 % rms (mV)   charge to cutoff: log / model (A·h), error (% of capacity)\n",
    );
    for s in scores {
        let cut = s.charge_to_cutoff.map_or("—".to_string(), |c| {
            format!(
                "{:.3} / {:.3}, {:+.2} %",
                c.measured_ah, c.model_ah, c.error_percent
            )
        });
        let _ = writeln!(
            t,
            "  {:<40}  {:>6.1}   {:>6}   {:>8.1}   {:>8.1}   {:>18.1}   {cut}",
            short(&s.path),
            s.temperature_c,
            s.points,
            s.rms_mv,
            s.max_mv,
            s.last_tenth_rms_mv
        );
    }
    for s in scores {
        if s.held != 0 {
            let _ = writeln!(
                t,
                "  note: {}: read where the tables are held: {}",
                short(&s.path),
                held_text(s.held)
            );
        }
    }
    t
}

fn short(path: &str) -> String {
    std::path::Path::new(path)
        .file_name()
        .map_or_else(|| path.to_string(), |n| n.to_string_lossy().into_owned())
}

/// The fit's own report: what each table's data left, and where none reached.
pub fn tables_text(r: &EcmFitReport) -> String {
    let mut t = String::new();
    for tab in &r.tables {
        let unreached = if tab.unreached.is_empty() {
            "every cell reached".to_string()
        } else {
            let cells: Vec<String> = tab
                .unreached
                .iter()
                .map(|(t, z)| format!("{t:.0} °C/{:.0} %", z * 100.0))
                .collect();
            format!(
                "no data at {} (held by neighbours and the prior)",
                cells.join(", ")
            )
        };
        let _ = writeln!(
            t,
            "  table {:<16} residual {:>6.1} mV; {unreached}",
            tab.table, tab.residual_mv
        );
    }
    t
}

/// Scores of the cell's tables against logs (the HPPC-style gaps resynchronised through
/// its own OCV).
pub fn scores(p: &EcmParams<Real>, files: &[Discharge]) -> Vec<Score> {
    let capacity = p.rated_capacity_ah().to_f64();
    files
        .iter()
        .map(|d| ecm_fit::replay::score(p, d, resync(p, d).as_deref(), capacity))
        .collect()
}

/// The voltage error against the charge used, one colour per log, its last tenth of the
/// charge drawn in markers: where the cutoff is decided.
pub fn error_svg(
    title: &str,
    p: &EcmParams<Real>,
    files: &[Discharge],
    charge_scales: Option<&[f64]>,
) -> String {
    let mut chart = Chart::new(title, "Charge used (A·h)", "Model − measured (mV)");
    for (k, d) in files.iter().enumerate() {
        let scale = charge_scales.and_then(|s| s.get(k)).copied().unwrap_or(1.0);
        let (model, _, plan) = predict_scaled(p, d, resync(p, d).as_deref(), scale);
        let q_end = plan.charge_ah.iter().copied().fold(0.0, f64::max);
        let mut body = vec![];
        let mut tail = vec![];
        let stride = (d.len() / 1500).max(1);
        for (i, m) in model.iter().enumerate().step_by(stride) {
            let Some(m) = m else { continue };
            let point = (plan.charge_ah[i], (m - d.voltage_v[i]) * 1e3);
            if plan.charge_ah[i] >= 0.9 * q_end {
                tail.push(point);
            } else {
                body.push(point);
            }
        }
        let name = short(&d.path.display().to_string());
        chart.add(name.clone(), body, Style::Line, k);
        chart.add(
            format!("{name}, last 10 % of its charge"),
            tail,
            Style::Markers,
            k,
        );
    }
    chart.level(0.0, "", crate::plot::Axis::Left);
    chart.to_svg()
}

/// OCV, R0 and R1 against the state of charge, one curve per temperature of the tables.
#[allow(clippy::needless_range_loop)] // a table row and its axis read together
pub fn tables_svg(name: &str, p: &EcmParams<Real>) -> String {
    let nt = usize::from(p.temperature_points);
    let nz = usize::from(p.soc_points);
    let mut charts = vec![];
    for (table, label, log, values) in [
        ("open-circuit voltage", "OCV (V)", false, &p.ocv_v),
        (
            "series resistance R0",
            "R0 (mΩ, log scale)",
            true,
            &p.r0_ohm,
        ),
        ("first RC branch R1", "R1 (mΩ, log scale)", true, &p.r1_ohm),
        ("second RC branch R2", "R2 (mΩ, log scale)", true, &p.r2_ohm),
    ] {
        if log && (0..nt).all(|t| values[t][..nz].iter().all(|v| *v <= 0.0)) {
            continue;
        }
        let mut c = Chart::new(&format!("{name}: {table}"), "State of charge (%)", label);
        // Resistances span decades towards empty: drawn on a log axis, ticks named in mΩ.
        let y = |v: f64| if log { (v * 1e3).max(1e-3).log10() } else { v };
        if log {
            // Names only within the values drawn: one outside the axis would be drawn
            // outside the plot (into the next chart of the stack).
            let drawn: Vec<f64> = (0..nt)
                .flat_map(|t| values[t][..nz].iter().map(|v| y(v.to_f64())))
                .collect();
            let lo = drawn.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = drawn.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            c.y_names = (-1..=4)
                .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
                .filter(|v| (lo..=hi).contains(&v.log10()))
                .map(|v| (v.log10(), format!("{v}")))
                .collect();
        }
        for t in 0..nt {
            let pts: Vec<(f64, f64)> = (0..nz)
                .map(|j| (p.soc[j].to_f64() * 100.0, y(values[t][j].to_f64())))
                .collect();
            c.add(
                format!("{:.0} °C", p.temperature_k[t].to_f64() - 273.15),
                pts,
                Style::Line,
                t,
            );
        }
        charts.push(c);
    }
    stack(&charts)
}

pub fn capacity(a: &CapacityArgs) -> Result<Output> {
    let file = CellFile::load(&a.cell.cell)?;
    let mut rows = vec![];
    let mut text = String::new();
    let model = if file.ecm.is_some() {
        "equivalent circuit ([ecm])"
    } else {
        "Tremblay ([params]; no [ecm] tables)"
    };
    let _ = writeln!(
        text,
        "{}: charge and energy to the cutoff from {:.0} % charge, rested, {model}",
        file.name,
        a.from_soc * 100.0
    );
    let _ = writeln!(
        text,
        "  current (A)   T (°C)   charge (A·h)   energy (W·h)   time (min)   note"
    );
    for &t in &a.temperature {
        for c in &a.current {
            let row = match &file.ecm {
                Some(p) => {
                    let q0 = p.rated_capacity_ah().to_f64();
                    let i = c.amperes(q0);
                    let from = (1.0 - a.from_soc) * p.capacity_at_ah(Real::of(t)).to_f64();
                    let r = p
                        .to_cutoff(&EcmState::rested(from), Real::of(i), Real::of(t))
                        .map_err(|e| anyhow!("--current {i} A at {:.1} °C: {e}", t - 273.15))?;
                    let mut note = held_text(r.held.0);
                    if !r.reached_cutoff {
                        note = format!("tables' empty end before the cutoff; {note}");
                    }
                    (i, t, r.charge_ah, r.energy_wh, r.time_s, note)
                }
                None => {
                    let cell = file.cell()?;
                    let q0 = cell.nominal_capacity_ah().to_f64();
                    let i = c.amperes(q0);
                    let full = cell
                        .capacity_to_cutoff_ah(Real::of(i), Real::of(t))
                        .map_err(|e| anyhow!("--current {i} A at {:.1} °C: {e}", t - 273.15))?
                        .to_f64();
                    let energy = cell
                        .energy_to_cutoff_wh(Real::of(i), Real::of(t))
                        .map_err(|e| anyhow!("--current {i} A at {:.1} °C: {e}", t - 273.15))?
                        .to_f64();
                    let used = (1.0 - a.from_soc) * cell.rated_capacity_ah().to_f64();
                    let q = (full - used).max(0.0);
                    let e = energy * q / full.max(1e-9);
                    let note = if a.from_soc < 1.0 {
                        "energy pro rata from full".to_string()
                    } else {
                        String::new()
                    };
                    (i, t, q, e, q / i * 3600.0, note)
                }
            };
            let _ = writeln!(
                text,
                "  {:>11.3}   {:>6.1}   {:>12.4}   {:>12.3}   {:>10.1}   {}",
                row.0,
                row.1 - 273.15,
                row.2,
                row.3,
                row.4 / 60.0,
                row.5
            );
            rows.push(row);
        }
    }
    if let Some(path) = &a.csv {
        let mut csv = String::from("current_a,temperature_c,charge_ah,energy_wh,time_s,note\n");
        for r in &rows {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},\"{}\"",
                r.0,
                r.1 - 273.15,
                r.2,
                r.3,
                r.4,
                r.5
            );
        }
        write_atomic(path, csv.as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    Ok(Output {
        json: json!({
            "cell": file.name,
            "model": if file.ecm.is_some() { "ecm" } else { "tremblay" },
            "from_soc": a.from_soc,
            "answers": rows.iter().map(|r| json!({
                "current_a": r.0, "temperature_c": r.1 - 273.15, "charge_ah": r.2,
                "energy_wh": r.3, "time_s": r.4, "note": r.5,
            })).collect::<Vec<_>>(),
        }),
        text,
    })
}
