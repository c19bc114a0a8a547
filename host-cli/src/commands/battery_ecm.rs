//! The equivalent-circuit cell at the command line: its fit's report, its scores against
//! logs, its plots, and `battery capacity` (charge and energy to cutoff).

use crate::cli::CapacityArgs;
use crate::output::Output;
use anyhow::{Context, Result};
use serde_json::json;
use std::fmt::Write;
use tailless_analyses::battery::ecm_fit::replay::{Score, predict_scaled};
use tailless_analyses::battery::ecm_fit::{self, EcmFitOptions, EcmFitReport, resync};
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::stack;
use tailless_core::Real;
use tailless_core::battery::{EcmParams, Held};
use tailless_core::math::Scalar;
use tailless_flight::report::{ChargeToCutoff, charge_to_cutoff, held_text};
use tailless_formats::atomic::write_atomic;
use tailless_formats::cellfile::CellFile;
use tailless_formats::discharge::Discharge;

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
                held_text(Held(s.held))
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

/// The model's voltage error against the charge used, one line per log and its last
/// tenth of charge in markers: where a model's end of discharge shows. `series` gives a
/// log's charge used (A·h) and the model's voltage (V) at each of its rows.
pub fn error_svg(
    cell_name: &str,
    files: &[Discharge],
    series: impl Fn(usize, &Discharge) -> (Vec<f64>, Vec<Option<f64>>),
) -> String {
    let title =
        format!("{cell_name}: voltage error against charge (last 10 % of each log in markers)");
    let mut chart = Chart::new(&title, "Charge used (A·h)", "Model − measured (mV)");
    for (k, d) in files.iter().enumerate() {
        let (charge_ah, model) = series(k, d);
        let q_end = charge_ah.iter().copied().fold(0.0, f64::max);
        let mut body = vec![];
        let mut tail = vec![];
        let stride = (d.len() / 1500).max(1);
        for (i, m) in model.iter().enumerate().step_by(stride) {
            let (Some(m), Some(&q)) = (m, charge_ah.get(i)) else {
                continue;
            };
            let point = (q, (m - d.voltage_v[i]) * 1e3);
            if q >= 0.9 * q_end {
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
    chart.level(0.0, "", tailless_chart::Axis::Left);
    chart.to_svg()
}

/// [`error_svg`]'s series of an equivalent circuit over a log, at the log's charge scale
/// (a slow discharge's own, from the fit).
pub fn ecm_series(
    p: &EcmParams<Real>,
    d: &Discharge,
    charge_scale: f64,
) -> (Vec<f64>, Vec<Option<f64>>) {
    let (model, _, plan) = predict_scaled(p, d, resync(p, d).as_deref(), charge_scale);
    (plan.charge_ah, model)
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
    let one = file.pack(1, 1, a.model.into(), None)?;
    let mut rows = vec![];
    let mut text = String::new();
    let _ = writeln!(
        text,
        "{}: charge and energy to the cutoff from {:.0} % charge, rested, {}",
        file.name,
        a.from_soc * 100.0,
        tailless_flight::report::cell_model_text(&one)
    );
    let _ = writeln!(
        text,
        "  current (A)   T (°C)   charge (A·h)   energy (W·h)   time (min)   note"
    );
    // A C-rate is of the label's capacity: the tables' at their warmest, else [params]'.
    let q0 = match one.equivalent_circuit() {
        Some(e) => e.rated_capacity_ah().to_f64(),
        None => file.cell()?.nominal_capacity_ah().to_f64(),
    };
    for &t in &a.temperature {
        for c in &a.current {
            let r = charge_to_cutoff(&one, a.from_soc, c.amperes(q0), t)
                .with_context(|| "--current, --temperature or --from-soc")?;
            let _ = writeln!(
                text,
                "  {:>11.3}   {:>6.1}   {:>12.4}   {:>12.3}   {:>10.1}   {}",
                r.current_a,
                r.temperature_k - 273.15,
                r.charge_ah,
                r.energy_wh,
                r.time_s / 60.0,
                r.note
            );
            rows.push(r);
        }
    }
    if let Some(path) = &a.csv {
        let mut csv = String::from("current_a,temperature_c,charge_ah,energy_wh,time_s,note\n");
        for r in &rows {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},\"{}\"",
                r.current_a,
                r.temperature_k - 273.15,
                r.charge_ah,
                r.energy_wh,
                r.time_s,
                r.note
            );
        }
        write_atomic(path, csv.as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    Ok(Output {
        json: json!({
            "cell": file.name,
            "model": tailless_flight::report::cell_model(&one),
            "from_soc": a.from_soc,
            "answers": rows.iter().map(ChargeToCutoff::to_json).collect::<Vec<_>>(),
        }),
        text,
    })
}
