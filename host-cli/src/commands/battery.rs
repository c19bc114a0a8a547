use crate::cli::{CheckArgs, CurveArgs, FitArgs, SocArgs};
use crate::output::Output;
use anyhow::{Context, Result, bail};
use serde_json::json;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use tailless_analyses::battery::fit::{self, DynamicsFit, FileScore, FitOptions};
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_core::Real;
use tailless_core::battery::{Cell, CellParams, Dynamics, Saturation};
use tailless_core::math::Scalar;
use tailless_flight::report::js;
use tailless_flight::report::{Curve, curve_at};
use tailless_formats::atomic::write_atomic;
use tailless_formats::cellfile::CellFile;
use tailless_formats::discharge::Discharge;

pub fn curve(a: &CurveArgs) -> Result<Output> {
    let file = CellFile::load(&a.cell.cell)?;
    let cell = file.cell()?;
    let one = file.pack(1, 1, a.model.into(), None)?;
    let q0 = Scalar::to_f64(cell.nominal_capacity_ah());
    // Each current's failure names it as typed (a zero one, refused by `curve_at`, too).
    let curves: Vec<Curve> = a
        .current
        .iter()
        .map(|c| {
            curve_at(&one, c.amperes(q0), a.temperature, a.points).with_context(|| match c {
                tailless_formats::units::Current::Amperes(x) => format!("--current {x} A"),
                tailless_formats::units::Current::CRate(x) => format!("--current {x}C"),
            })
        })
        .collect::<Result<_>>()?;
    let first = &curves[0];
    let pr = &file.params;
    let table = one.equivalent_circuit().is_some();
    let mut warnings: Vec<String> = Vec::new();
    if !table
        && pr.alpha_k == 0.0
        && pr.beta_k == 0.0
        && pr.gamma_ah_per_k == 0.0
        && (a.temperature - pr.reference_temperature_k.to_f64()).abs() > 0.5
    {
        warnings.push(format!(
            "cell {} has no temperature terms (alpha_k, beta_k, gamma_ah_per_k are 0): {:.1} °C discharges as {:.1} °C",
            file.name,
            a.temperature - 273.15,
            pr.reference_temperature_k.to_f64() - 273.15
        ));
    }
    let model = tailless_flight::report::cell_model_text(&one);
    let mut text = format!(
        "{} ({}), {:.3} Ah nominal, cutoff {:.2} V, at {:.1} °C, {model}\n\n  current (A)   C-rate   to cutoff (Ah)   energy (Wh)   mean voltage (V)\n",
        file.name,
        file.chemistry,
        q0,
        one.cutoff_v(),
        a.temperature - 273.15
    );
    for c in &curves {
        let _ = writeln!(
            text,
            "  {:>11.3}   {:>6.2}   {:>14.4}   {:>11.4}   {:>16.4}",
            c.current_a,
            c.current_a / q0,
            c.capacity_to_cutoff_ah,
            c.energy_wh,
            c.energy_wh / c.capacity_to_cutoff_ah
        );
    }
    if let Some(path) = &a.csv {
        let mut csv = String::from("current_a,capacity_ah,voltage_v\n");
        for c in &curves {
            for (q, v) in c.capacity_ah.iter().zip(&c.voltage_v) {
                let _ = writeln!(csv, "{},{q},{v}", c.current_a);
            }
        }
        write_atomic(path, csv.as_bytes())?;
        let _ = writeln!(text, "\nwrote {}", path.display());
    }
    if let Some(path) = &a.svg {
        let mut chart = Chart::new(
            &format!(
                "{}: discharge at {:.0} °C",
                file.name,
                a.temperature - 273.15
            ),
            "Capacity used (A·h)",
            "Cell voltage (V)",
        );
        for (k, c) in curves.iter().enumerate() {
            let pts = c
                .capacity_ah
                .iter()
                .copied()
                .zip(c.voltage_v.iter().copied())
                .collect();
            chart.add(
                format!(
                    "{:.2} A ({:.2}C): {:.3} Ah, {:.2} Wh",
                    c.current_a,
                    c.current_a / q0,
                    c.capacity_to_cutoff_ah,
                    c.energy_wh
                ),
                pts,
                Style::Line,
                k,
            );
        }
        write_atomic(path, chart.to_svg().as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    let mut json = first.to_json();
    json["cell"] = json!(file.name);
    json["model"] = json!(tailless_flight::report::cell_model(&one));
    json["temperature_k"] = json!(a.temperature);
    json["curves"] = curves.iter().map(Curve::to_json).collect();
    json["warnings"] = json!(warnings);
    for w in &warnings {
        let _ = writeln!(text, "note: {w}");
    }
    Ok(Output { json, text })
}

pub fn soc(a: &SocArgs) -> Result<Output> {
    let file = CellFile::load(&a.cell.cell)?;
    let cell = file.cell()?;
    let one = file.pack(1, 1, a.model.into(), None)?;
    let i = a
        .current
        .amperes(Scalar::to_f64(cell.nominal_capacity_ah()));
    plausible_cell_voltage(&one, &file.name, a.voltage, a.temperature)?;
    let est =
        one.capacity_used_from_voltage(Real::of(a.voltage), Real::of(i), Real::of(a.temperature))?;
    let saturation = match est.saturation {
        Saturation::None => "none",
        Saturation::Full => "full",
        Saturation::Empty => "empty",
    };
    let note = match est.saturation {
        Saturation::None => "",
        Saturation::Full => " (voltage above the full cell's: reported full)",
        Saturation::Empty => " (voltage below the model's usable range: reported empty)",
    };
    let model = tailless_flight::report::cell_model(&one);
    let text = format!(
        "{} ({model}): {:.3} V at {:.3} A, {:.1} °C\ncapacity used    {:.4} Ah\nstate of charge  {:.1} %{note}\n",
        file.name,
        a.voltage,
        i,
        a.temperature - 273.15,
        est.capacity_used_ah,
        100.0 * est.state_of_charge
    );
    let json = json!({
        "capacity_used_ah": js(est.capacity_used_ah),
        "state_of_charge": js(est.state_of_charge),
        "saturation": saturation,
        "model": model,
    });
    Ok(Output { json, text })
}

/// A voltage no cell of this kind shows (a pack's, most likely) is refused, with the
/// series counts that would make it a cell's: taken as given it reads "full" or "empty".
fn plausible_cell_voltage(
    cell: &tailless_core::battery::Pack,
    name: &str,
    v: f64,
    temperature_k: f64,
) -> Result<()> {
    let full = cell
        .voltage_v(Real::of(0.0), Real::of(0.0), Real::of(temperature_k))?
        .to_f64();
    let cutoff = cell.cutoff_v().to_f64();
    // A rested full cell, a little above; a loaded one sags, but not to half its cutoff.
    let (lo, hi) = (0.5 * cutoff, 1.1 * full);
    if (lo..=hi).contains(&v) {
        return Ok(());
    }
    let mut hint = String::new();
    if v > hi {
        let mid = 0.5 * (full + cutoff);
        let n = (v / mid).round().max(2.0);
        let counts: Vec<String> = [n - 1.0, n, n + 1.0]
            .iter()
            .filter(|&&k| k >= 2.0 && v / k <= full * 1.02 && v / k >= cutoff)
            .map(|&k| format!("{k:.0}S → {:.3} V", v / k))
            .collect();
        if !counts.is_empty() {
            hint = format!(
                "; a pack's voltage? Divide by its cells in series: {}",
                counts.join(", ")
            );
        }
    }
    bail!(
        "--voltage {v} V is not a voltage cell {name} shows: it lies outside {lo:.2}–{hi:.2} V (half its {cutoff:.2} V cutoff to 1.1 × its {full:.3} V full){hint}"
    )
}

fn read_all(paths: &[PathBuf]) -> Result<Vec<Discharge>> {
    paths.iter().map(|p| Ok(Discharge::read(p)?)).collect()
}

/// What a reader of the scores should know about the logs: pack logs read per cell, and
/// gaps (the charge across them given by the file, or unknown).
fn log_notes(files: &[Discharge]) -> Vec<String> {
    let mut out = vec![];
    for d in files {
        let name = d.path.display();
        if d.pack != (1, 1) {
            out.push(format!(
                "{name}: a {}S{}P pack's log, read per cell",
                d.pack.0, d.pack.1
            ));
        }
        if !d.gaps.is_empty() {
            out.push(if d.gap_charge_given {
                format!(
                    "{name}: {} gaps in time; the charge after each from its capacity_after_gaps_ah",
                    d.gaps.len()
                )
            } else {
                format!(
                    "{name}: {} gaps in time and no capacity_after_gaps_ah: the charge across them is unknown and counted as none, so the model's charge after them runs short",
                    d.gaps.len()
                )
            });
        }
    }
    out
}

fn scores_text(scores: &[FileScore]) -> String {
    let mut t = String::from(
        "  file                                      points   mean I (A)   rms (mV)   max (mV)   beyond model\n",
    );
    for s in scores {
        let _ = writeln!(
            t,
            "  {:<40}  {:>6}   {:>10.3}   {:>8.1}   {:>8.1}   {:>12}",
            s.path, s.points, s.mean_current_a, s.rms_mv, s.max_mv, s.beyond_model_points
        );
    }
    for s in scores {
        if let Some(th) = &s.temperature {
            let _ = writeln!(
                t,
                "  {}: cell temperature {:.2} K rms, {:.2} K max against the measured (rise {:.1} K measured, {:.1} K model)",
                s.path, th.rms_k, th.max_k, th.measured_rise_k, th.predicted_rise_k
            );
        }
    }
    t
}

fn scores_json(scores: &[FileScore]) -> serde_json::Value {
    scores
        .iter()
        .map(|s| {
            let mut v = json!({
                "path": s.path,
                "points": s.points,
                "rms_mv": s.rms_mv,
                "max_mv": s.max_mv,
                "beyond_model_points": s.beyond_model_points,
                "mean_current_a": s.mean_current_a,
            });
            if let Some(th) = &s.temperature {
                v["temperature"] = json!(th);
            }
            v
        })
        .collect()
}

/// Every sample of every file with the model's voltage and error, for a person to
/// inspect. With the cell's tables, `model_v` is theirs (as `check` and `fit` score them)
/// and the Tremblay cell's follows in `tremblay_v`, `tremblay_error_mv`.
fn residuals_csv(
    (cell, dynamics): Model<'_>,
    ecm: Option<Tables<'_>>,
    files: &[Discharge],
) -> String {
    let mut out = String::from("path,time_s,current_a,capacity_ah,voltage_v,model_v,error_mv");
    out.push_str(if ecm.is_some() {
        ",tremblay_v,tremblay_error_mv\n"
    } else {
        "\n"
    });
    let cells = |m: Option<f64>, v: f64| {
        m.map_or((String::new(), String::new()), |m| {
            (format!("{m}"), format!("{:.3}", (m - v) * 1000.0))
        })
    };
    for (f, d) in files.iter().enumerate() {
        let tremblay = fit::predict_with(cell, dynamics, d);
        let table = ecm.map(|(p, scales)| {
            super::battery_ecm::ecm_series(p, d, scales.get(f).copied().unwrap_or(1.0)).1
        });
        for (k, t) in tremblay.into_iter().enumerate() {
            let v = d.voltage_v[k];
            let _ = write!(
                out,
                "{},{},{},{},{v}",
                d.path.display(),
                d.time_s[k],
                d.current_a[k],
                d.capacity_ah[k],
            );
            let (tm, te) = cells(t, v);
            match &table {
                Some(table) => {
                    let (m, e) = cells(table.get(k).copied().flatten(), v);
                    let _ = writeln!(out, ",{m},{e},{tm},{te}");
                }
                None => {
                    let _ = writeln!(out, ",{tm},{te}");
                }
            }
        }
    }
    out
}

/// The optional plot and per-sample CSV of a model against measured discharges.
/// The cell and its dynamics (if any), as a comparison needs them.
type Model<'a> = (&'a Cell, Option<&'a Dynamics<Real>>);
/// The cell's tables and, per log, the charge scale a fit gave it (1 where none).
type Tables<'a> = (&'a tailless_core::battery::EcmParams<Real>, &'a [f64]);

fn write_comparison(
    text: &mut String,
    title: &str,
    model: Model<'_>,
    ecm: Option<Tables<'_>>,
    files: &[Discharge],
    svg: Option<&Path>,
    csv: Option<&Path>,
) -> Result<()> {
    if let Some(path) = svg {
        write_atomic(path, comparison_svg(title, model, files).as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = csv {
        write_atomic(path, residuals_csv(model, ecm, files).as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    Ok(())
}

/// Measured and modelled voltage: against the capacity used for the static model (the
/// discharge curve), against time with dynamics (a pulse test or a drive cycle is read
/// along its clock).
fn comparison_svg(title: &str, (cell, dynamics): Model<'_>, files: &[Discharge]) -> String {
    let x_label = if dynamics.is_some() {
        "Time (min)"
    } else {
        "Capacity used (A·h)"
    };
    let mut chart = Chart::new(title, x_label, "Cell voltage (V)");
    for (k, d) in files.iter().enumerate() {
        let name = d.path.file_name().map_or_else(
            || d.path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let xs: Vec<f64> = if dynamics.is_some() {
            d.time_s.iter().map(|t| t / 60.0).collect()
        } else {
            d.capacity_ah.clone()
        };
        let measured = xs
            .iter()
            .copied()
            .zip(d.voltage_v.iter().copied())
            .collect();
        chart.add(
            format!("{name} (measured, {:.2} A)", d.mean_current_a()),
            measured,
            Style::Markers,
            k,
        );
        let model: Vec<(f64, f64)> = xs
            .iter()
            .zip(fit::predict_with(cell, dynamics, d))
            .filter_map(|(&x, v)| v.map(|v| (x, v)))
            .collect();
        chart.add(format!("{name} (model)"), model, Style::Line, k);
    }
    chart.to_svg()
}

pub fn check(a: &CheckArgs) -> Result<Output> {
    let file = CellFile::load(&a.cell.cell)?;
    let cell = file.cell()?;
    let files = read_all(&a.files)?;
    let scores: Vec<FileScore> = files
        .iter()
        .map(|d| fit::score_with(&cell, file.dynamics.as_ref(), d))
        .collect();
    let mut notes = log_notes(&files);
    if file.dynamics.is_some() {
        notes.push(
            "replayed through the cell's [dynamics], time-stepped with each log's own current"
                .into(),
        );
    }
    let mut text = format!(
        "{} against {} discharge log(s)\n{}",
        file.name,
        files.len(),
        scores_text(&scores)
    );
    for n in &notes {
        let _ = writeln!(text, "  note: {n}");
    }
    let mut json = json!({ "files": scores_json(&scores), "notes": notes });
    if let Some(p) = &file.ecm {
        let ecm = super::battery_ecm::scores(p, &files);
        text = format!(
            "{} against {} discharge log(s)\nequivalent circuit ([ecm]):\n{}Tremblay ([params]), the same logs:\n{}",
            file.name,
            files.len(),
            super::battery_ecm::scores_text(&ecm),
            scores_text(&scores)
        );
        for n in &notes {
            let _ = writeln!(text, "  note: {n}");
        }
        json["ecm"] = json!({ "files": ecm });
        if let Some(path) = &a.svg {
            let svg = super::battery_ecm::error_svg(&file.name, &files, |_, d| {
                super::battery_ecm::ecm_series(p, d, 1.0)
            });
            write_atomic(path, svg.as_bytes())?;
            let _ = writeln!(text, "wrote {}", path.display());
        }
        write_comparison(
            &mut text,
            "",
            (&cell, file.dynamics.as_ref()),
            Some((p, &[])),
            &files,
            None,
            a.csv.as_deref(),
        )?;
        return Ok(Output { json, text });
    }
    // The error against the charge, its last tenth marked: where the Tremblay form is
    // weakest, as the equivalent circuit's check draws it.
    if let Some(path) = &a.svg {
        let svg = super::battery_ecm::error_svg(&file.name, &files, |_, d| {
            (
                d.capacity_ah.clone(),
                fit::predict_with(&cell, file.dynamics.as_ref(), d),
            )
        });
        write_atomic(path, svg.as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    write_comparison(
        &mut text,
        "",
        (&cell, file.dynamics.as_ref()),
        None,
        &files,
        None,
        a.csv.as_deref(),
    )?;
    Ok(Output { json, text })
}

pub fn fit(a: &FitArgs) -> Result<Output> {
    let files = read_all(&a.files)?;
    let opts = FitOptions {
        nominal_capacity_ah: a.nominal_capacity,
        cutoff_v: a.cutoff,
        c_rating_per_h: a.c_rating,
        resistance_ohm: a.resistance,
        peukert_p: a.peukert,
        dynamics: match a.dynamics.as_str() {
            "filter" => DynamicsFit::Filter,
            "rc" => DynamicsFit::Rc,
            "rc2" => DynamicsFit::Rc2,
            "both" => DynamicsFit::Both,
            _ => DynamicsFit::None,
        },
        weights: a.weight.clone(),
        thermal: a.ambient,
    };
    let report = fit::fit(&files, &opts)?;
    let cell = Cell::new(report.params).map_err(anyhow::Error::msg)?;
    let prior = &report.resistance_prior;
    let identified = report.distinct_currents >= 2;
    let p_held = report.params.peukert_p;
    let resistance_note = if identified {
        format!(
            "r0_ohm fitted from {} distinct currents",
            report.distinct_currents
        )
    } else {
        format!(
            "one discharge current: r0_ohm held at its prior, {} = {:.4} ohm, and peukert_p at {}",
            prior.source, prior.r0_ohm, p_held
        )
    };
    let p = &report.params;
    let mut text = format!(
        "fitted {} log(s): E0 {:.4} V, K0 {:.5} V, A {:.4} V, B {:.3} /Ah, C {:.5} V/Ah, R0 {:.4} ohm, Q0 {:.4} Ah, p {:.4}, cutoff {:.2} V\n{resistance_note}\n{}",
        files.len(),
        p.e0_v,
        p.k0_v,
        p.a_v,
        p.b_per_ah,
        p.c_v_per_ah,
        cell.r0_ohm(),
        p.capacity_ah,
        p.peukert_p,
        p.cutoff_v,
        scores_text(&report.files)
    );
    if let Some(d) = &report.dynamics {
        let _ = writeln!(
            text,
            "dynamics: polarization {:.4} ohm on the current filtered over {:.1} s; RC {:.4} ohm, {:.1} s and {:.4} ohm, {:.1} s; heat capacity {:.1} J/K, thermal resistance {:.2} K/W",
            d.polarization_ohm,
            d.polarization_tau_s,
            d.rc_ohm[0],
            d.rc_tau_s[0],
            d.rc_ohm[1],
            d.rc_tau_s[1],
            d.heat_capacity_j_per_k,
            d.thermal_resistance_k_per_w
        );
    }
    if !report.uncertainty.is_empty() {
        let parts: Vec<String> = report
            .uncertainty
            .iter()
            .map(|(name, sd)| format!("{name} ±{sd:.3e}"))
            .collect();
        let _ = writeln!(text, "one standard deviation: {}", parts.join(", "));
    }
    let mut notes = report.notes.clone();
    notes.extend(log_notes(&files));
    for n in &notes {
        let _ = writeln!(text, "  note: {n}");
    }
    let use_ecm = match a.model.as_str() {
        "ecm" => true,
        "tremblay" => false,
        _ => super::battery_ecm::wants_ecm(&files),
    };
    let ecm = if use_ecm {
        let r = super::battery_ecm::fit(&files, a.nominal_capacity, a.cutoff, a.branches)?;
        let p = tailless_analyses::battery::ecm_fit::to_real(&r.params);
        p.validate()
            .map_err(|e| anyhow::anyhow!("the fitted equivalent circuit: {e}"))?;
        let why = if a.model == "auto" {
            " (auto: the logs carry current steps or several temperatures)"
        } else {
            ""
        };
        let _ = writeln!(
            text,
            "equivalent circuit{why}: {} temperature(s), {} charge points, {} RC branch(es); {} iterations\n{}{}",
            p.temperature_points,
            p.soc_points,
            a.branches,
            r.iterations,
            super::battery_ecm::scores_text(&r.files),
            super::battery_ecm::tables_text(&r)
        );
        for n in &r.notes {
            let _ = writeln!(text, "  note: {n}");
        }
        Some((r, p))
    } else {
        if a.model == "auto" {
            let _ = writeln!(
                text,
                "model: Tremblay (auto: one temperature and no current steps in the logs; --model ecm for the tables)"
            );
        }
        None
    };
    if let Some(path) = &a.out {
        let names: Vec<String> = a.files.iter().map(|f| f.display().to_string()).collect();
        let rms: Vec<String> = report
            .files
            .iter()
            .map(|s| format!("{:.1}", s.rms_mv))
            .collect();
        let source = format!(
            "tailless battery fit {} ({resistance_note}; rms {} mV)",
            names.join(" "),
            rms.join("/")
        );
        let params = CellParams {
            mass_kg: a.mass.map(Real::of),
            ..report.params
        };
        let cf = CellFile {
            name: a.name.clone(),
            chemistry: a.chemistry.clone(),
            source,
            params,
            dynamics: report.dynamics,
            ecm: ecm.as_ref().map(|(_, p)| *p),
        };
        let mut comment = a.note.join("\n");
        comment.push_str("\nFitted by `tailless battery fit`; temperature terms (alpha_k, beta_k, gamma_ah_per_k)\nare not fitted when the logs are all at one temperature.");
        write_atomic(path, cf.to_toml(comment.trim_start())?.as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    let title = format!("{}: fit against measured discharges", a.name);
    let svg = match &ecm {
        Some((r, p)) => {
            if let Some(path) = &a.svg {
                let svg = super::battery_ecm::error_svg(&a.name, &files, |k, d| {
                    let scale = r.charge_scales.get(k).copied().unwrap_or(1.0);
                    super::battery_ecm::ecm_series(p, d, scale)
                });
                write_atomic(path, svg.as_bytes())?;
                let _ = writeln!(text, "wrote {}", path.display());
            }
            None
        }
        None => a.svg.as_deref(),
    };
    if let Some(path) = &a.tables_svg {
        let Some((_, p)) = &ecm else {
            bail!("--tables-svg draws the equivalent circuit's tables: fit with --model ecm");
        };
        write_atomic(path, super::battery_ecm::tables_svg(&a.name, p).as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    write_comparison(
        &mut text,
        &title,
        (&cell, report.dynamics.as_ref()),
        ecm.as_ref().map(|(r, p)| (p, r.charge_scales.as_slice())),
        &files,
        svg,
        a.csv.as_deref(),
    )?;
    let json = json!({
        "model": if ecm.is_some() { "ecm" } else { "tremblay" },
        "ecm": ecm.as_ref().map(|(r, _)| json!({
            "params": r.params, "files": r.files, "tables": r.tables, "notes": r.notes,
            "iterations": r.iterations, "converged": r.converged,
        })),
        "params": report.params,
        "files": scores_json(&report.files),
        "resistance_prior": prior,
        "distinct_currents": report.distinct_currents,
        "evaluations": report.evaluations,
        "termination": report.termination,
        "notes": notes,
        "dynamics": report.dynamics,
        "uncertainty": report.uncertainty.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<String, serde_json::Value>>(),
    });
    Ok(Output { json, text })
}
