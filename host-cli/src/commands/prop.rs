//! `tailless prop …`: propellers from their geometry.

use crate::cli::{
    PropCheckArgs, PropGeometryArgs, PropMapArgs, PropPointArgs, PropellerArgs, blade_sections,
};
use crate::output::Output;
use anyhow::{Context, Result, anyhow, bail};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;
use tailless_analyses::propeller::compare::{self, Errors, Reference};
use tailless_analyses::propeller::map::{self, Solver};
use tailless_analyses::propeller::polar;
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::stack;
use tailless_design::blade::Air;
use tailless_design::blade::Performance;
use tailless_design::blade::geometry::read_geometry;
use tailless_design::blade::section::SectionModel;
use tailless_drivers::xrotor::{self, Xrotor};
use tailless_formats::atomic::write_atomic;
use tailless_formats::keys;
use tailless_formats::units::{self, number};
use tailless_rotor::bemt::Rotor;
use tailless_rotor::parametric::{Parametric, Regressions, measured_of_style, section_for_style};
use tailless_rotor::recipe::{self, Blade, Points, Sections, Spec};

const INCH: f64 = 0.0254;

/// A propeller ready to compute: rotor, air, solver and what the user should know.
struct Setup {
    rotor: Rotor,
    air: Air,
    solver: Solver,
    source: String,
    warnings: Vec<String>,
}

fn style_of(a: &PropellerArgs, name: &str) -> String {
    a.style.clone().unwrap_or_else(|| {
        if name.starts_with("apcsf") || name.to_ascii_uppercase().contains("SF") {
            "apcsf".into()
        } else {
            "apce".into()
        }
    })
}

fn read_section(path: &Path) -> Result<SectionModel> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read section file {}", path.display()))?;
    let s: SectionModel = toml::from_str(&text)
        .map_err(|e| keys::toml_error(&format!("section file {}", path.display()), &text, &e))?;
    if !(s.cl_alpha_per_rad > 0.0 && s.cl_max > s.cl_min && s.cd_min > 0.0 && s.re_ref > 0.0) {
        bail!(
            "section file {}: needs cl_alpha_per_rad > 0, cl_max > cl_min, cd_min > 0, re_ref > 0",
            path.display()
        );
    }
    Ok(s)
}

/// The propeller the arguments describe, its files read, as the map recipe takes it.
fn spec(a: &PropellerArgs, rpms: Vec<f64>, points: Points) -> Result<Spec> {
    let mut notes = vec![];
    let (blade, deck_section) = match &a.geometry {
        Some(path) => {
            let file = path.file_name().map_or_else(
                || path.display().to_string(),
                |n| n.to_string_lossy().into(),
            );
            let is_deck = path.extension().is_some_and(|e| e == "xrotor");
            let (geometry, section, source) = if is_deck {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read {}", path.display()))?;
                let (g, s, _) = xrotor::parse_deck(&text, &path.display().to_string())?;
                (g, Some(s), format!("XROTOR deck {file}"))
            } else {
                let g = read_geometry(path, a.diameter)?;
                (g, None, format!("measured geometry {file}"))
            };
            let style = style_of(a, &geometry.name);
            let blade = Blade::Measured {
                geometry,
                source,
                style,
            };
            (blade, section)
        }
        None => {
            let (Some(d), Some(p)) = (a.diameter, a.pitch) else {
                bail!(
                    "give --geometry FILE, or --diameter and --pitch for the parametric propeller"
                );
            };
            let propeller = Parametric {
                diameter_m: d,
                pitch_m: p,
                blades: a.blades,
                hub_radius_m: a.hub_radius.unwrap_or(0.15 * d / 2.0),
                style: a.style.clone().unwrap_or_else(|| "apce".into()),
                solidity_scale: a.solidity_scale.unwrap_or(1.0),
                material: a.material.clone(),
            };
            let held_out = a.hold_out.clone();
            (
                Blade::Parametric {
                    propeller,
                    held_out,
                },
                None,
            )
        }
    };
    let style = match &blade {
        Blade::Parametric { propeller, .. } => propeller.style.clone(),
        Blade::Measured { style, .. } => style.clone(),
    };
    let sections = if !a.polar.is_empty() {
        let polars = a
            .polar
            .iter()
            .map(|p| {
                let text = std::fs::read_to_string(p)
                    .with_context(|| format!("cannot read polar {}", p.display()))?;
                tailless_formats::polar::parse_pacc(&text, &p.display().to_string())
            })
            .collect::<Result<Vec<_>>>()?;
        let fit = polar::fit(&polars)?;
        notes.push(format!(
            "section fitted to {} Xfoil polar(s): cl rms {:.3}, cd rms {:.1} % over α −2°…8°",
            polars.len(),
            fit.cl_rms,
            100.0 * fit.cd_rms_rel
        ));
        notes.extend(fit.notes);
        Sections::One(fit.section)
    } else if let Some(p) = &a.section {
        Sections::One(read_section(p)?)
    } else if let Some(s) = deck_section {
        Sections::One(s)
    } else {
        match blade_sections(&a.blade_sections)? {
            Some(s) => s,
            None => Sections::One(section_for_style(&style)),
        }
    };
    Ok(Spec {
        blade,
        sections,
        air: Air::standard(a.altitude, a.temperature_offset)?,
        rpms,
        points,
        notes,
    })
}

/// The solver the arguments pick: XROTOR where one is found and not refused, else the
/// native one.
fn solver(a: &PropellerArgs, default_work_dir: PathBuf) -> Result<Solver> {
    if !(a.xrotor_timeout > 0.0 && a.xrotor_timeout <= 86_400.0) {
        bail!("--xrotor-timeout {} s outside (0, 86400]", a.xrotor_timeout);
    }
    let timeout = Duration::from_secs_f64(a.xrotor_timeout);
    let work_dir = a.work_dir.clone().unwrap_or(default_work_dir);
    Ok(match Xrotor::find(a.xrotor.clone(), timeout) {
        Some(x) if !a.native => Solver::Xrotor(x, work_dir),
        _ => Solver::Native,
    })
}

fn setup(a: &PropellerArgs, default_work_dir: PathBuf) -> Result<Setup> {
    let spec = spec(a, vec![], Points::Airspeeds(vec![]))?;
    let solver = solver(a, default_work_dir)?;
    let ready = spec.ready()?;
    Ok(Setup {
        rotor: ready.rotor,
        air: spec.air,
        solver,
        source: ready.source,
        warnings: ready.warnings,
    })
}

fn performance_json(p: &Performance) -> Value {
    json!({
        "thrust_n": p.thrust_n, "torque_nm": p.torque_nm, "power_w": p.power_w,
        "efficiency": p.efficiency, "ct": p.ct, "cp": p.cp, "j": p.j,
        "airspeed_m_s": p.airspeed_m_s, "rpm": p.rpm,
        "stalled_elements": p.stalled_elements,
    })
}

fn check_rpm(rpm: f64) -> Result<()> {
    tailless_rotor::map::check_rpm(rpm).map_err(|e| anyhow!("--{e}"))
}

pub fn point(a: &PropPointArgs) -> Result<Output> {
    check_rpm(a.rpm)?;
    if !(0.0..=300.0).contains(&a.airspeed) {
        bail!("--airspeed {} m/s outside [0, 300]", a.airspeed);
    }
    let st = setup(&a.propeller, PathBuf::from("xrotor-run"))?;
    let c = map::compute(
        &st.rotor,
        &st.air,
        &st.solver,
        &[(a.airspeed, a.rpm)],
        false,
    )?;
    let Some(p) = c.points.first() else {
        let why = c
            .skipped
            .first()
            .map_or("no result".to_string(), |s| s.2.clone());
        bail!(
            "{} found no solution at {} m/s, {} RPM: {why}",
            st.solver.name(),
            a.airspeed,
            a.rpm
        );
    };
    let mut json = performance_json(p);
    json["solver"] = json!(st.solver.name());
    json["propeller"] = json!(st.source);
    json["diameter_m"] = json!(st.rotor.geometry.diameter_m());
    json["density_kg_m3"] = json!(st.air.density_kg_m3);
    json["warnings"] = json!(st.warnings.iter().chain(&c.notes).collect::<Vec<_>>());
    let mut text = format!(
        "{} ({}), {:.2} m/s at {:.0} RPM, ρ {:.4} kg/m³\n",
        st.source,
        st.solver.name(),
        p.airspeed_m_s,
        p.rpm,
        st.air.density_kg_m3
    );
    let _ = writeln!(
        text,
        "  thrust {:.3} N, torque {:.4} N·m, power {:.1} W, efficiency {:.3}",
        p.thrust_n, p.torque_nm, p.power_w, p.efficiency
    );
    let _ = writeln!(
        text,
        "  J {:.4}, CT {:.5}, CP {:.5}; {} of {} elements stalled",
        p.j,
        p.ct,
        p.cp,
        p.stalled_elements,
        tailless_rotor::bemt::ELEMENTS
    );
    for w in st.warnings.iter().chain(&c.notes) {
        let _ = writeln!(text, "  note: {w}");
    }
    Ok(Output { json, text })
}

fn parse_range(s: &str, what: &str, one: fn(&str) -> Result<f64, String>) -> Result<Vec<f64>> {
    units::values(s, one).map_err(|e| anyhow!("{what}: {e}"))
}

pub fn map(a: &PropMapArgs) -> Result<Output> {
    let rpms = parse_range(&a.rpm, "--rpm", number)?;
    for &r in &rpms {
        check_rpm(r)?;
    }
    let airspeeds = a
        .airspeed
        .as_deref()
        .map(|s| parse_range(s, "--airspeed", units::speed_m_s))
        .transpose()?;
    let js = a
        .advance_ratio
        .as_deref()
        .map(|s| parse_range(s, "--advance-ratio", number))
        .transpose()?;
    if airspeeds.is_none() && js.is_none() {
        bail!("give --airspeed a..b:step or --advance-ratio a..b:step");
    }
    if airspeeds
        .iter()
        .flatten()
        .chain(js.iter().flatten())
        .any(|&v| v < 0.0)
    {
        bail!("--airspeed and --advance-ratio must not be negative");
    }
    let stem = a.out.with_extension("");
    let points = match (&airspeeds, &js) {
        (Some(v), _) => Points::Airspeeds(v.clone()),
        (None, Some(j)) => Points::AdvanceRatios(j.clone()),
        (None, None) => Points::Airspeeds(vec![]),
    };
    let spec = spec(&a.propeller, rpms.clone(), points)?;
    let solver = solver(
        &a.propeller,
        PathBuf::from(format!("{}.xrotor-run", stem.display())),
    )?;
    let made = recipe::map_with(&spec, solver.name(), |rotor, air, grid| {
        map::compute(rotor, air, &solver, grid, true)
    })?;
    write_atomic(&a.out, made.csv.as_bytes())?;
    let st = Setup {
        rotor: made.ready.rotor,
        air: spec.air,
        solver,
        source: made.ready.source,
        warnings: made.ready.warnings,
    };
    let c = made.computed;
    let mut measured = vec![];
    for p in &a.measured {
        let text =
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        measured.push(compare::parse_uiuc_reference(&text, &name)?);
    }
    if let Some(svg) = &a.svg {
        let mut lines: Vec<(String, Vec<Performance>)> = vec![];
        let pick = rpms.len().div_ceil(6).max(1);
        for &rpm in rpms.iter().step_by(pick) {
            let pts: Vec<Performance> = c.points.iter().filter(|p| p.rpm == rpm).copied().collect();
            lines.push((format!("{rpm:.0} RPM"), pts));
        }
        let overlay = overlay(&st, &measured)?;
        write_atomic(
            svg,
            coefficient_plot(&st.source, &lines, &overlay).as_bytes(),
        )?;
    }
    let mut json = made.report;
    json["out"] = json!(a.out);
    json["svg"] = json!(a.svg);
    let mut text = format!(
        "{} ({}): {} points over {} RPMs written to {}\n",
        st.source,
        st.solver.name(),
        c.points.len(),
        rpms.len(),
        a.out.display()
    );
    for (v, r, why) in &c.skipped {
        let _ = writeln!(text, "  skipped {v:.2} m/s, {r:.0} RPM: {why}");
    }
    for w in st.warnings.iter().chain(&c.notes) {
        let _ = writeln!(text, "  note: {w}");
    }
    if let Some(s) = &a.svg {
        let _ = writeln!(text, "plot: {}", s.display());
    }
    Ok(Output { json, text })
}

/// For each measured reference: its points and the solver's line at its RPM.
struct Overlay {
    label: String,
    rpm: f64,
    measured: Vec<(f64, f64, f64)>,
    computed: Vec<Performance>,
}

fn overlay(st: &Setup, refs: &[Reference]) -> Result<Vec<Overlay>> {
    let d = st.rotor.geometry.diameter_m();
    let mut out = vec![];
    for r in refs {
        let j_max = r.points.iter().map(|p| p.0).fold(0.0, f64::max);
        let pts: Vec<(f64, f64)> = if j_max > 0.0 {
            (0..=30)
                .map(|k| {
                    let j = j_max * k as f64 / 30.0;
                    (j * r.rpm / 60.0 * d, r.rpm)
                })
                .collect()
        } else {
            compare::operating_points(r, d)
        };
        let c = map::compute(&st.rotor, &st.air, &st.solver, &pts, false)?;
        out.push(Overlay {
            label: r.source.trim_end_matches(".txt").to_string(),
            rpm: r.rpm,
            measured: r.points.clone(),
            computed: c.points,
        });
    }
    Ok(out)
}

/// "12.000 × 8.000 in" as a person writes it, "12 × 8 in": a decimal's trailing zeros
/// dropped (the map CSV's header keeps the name as it is, for the page to match).
fn plain_numbers(s: &str) -> String {
    let mut out = String::new();
    for word in s.split(' ') {
        if !out.is_empty() {
            out.push(' ');
        }
        match word.parse::<f64>() {
            Ok(_) if word.contains('.') => {
                out.push_str(word.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => out.push_str(word),
        }
    }
    out
}

fn coefficient_plot(title: &str, lines: &[(String, Vec<Performance>)], over: &[Overlay]) -> String {
    let title = plain_numbers(title);
    let mut ct = Chart::new(&format!("CT — {title}"), "Advance ratio J", "CT");
    let mut cp = Chart::new("CP", "Advance ratio J", "CP");
    let mut eta = Chart::new("Efficiency", "Advance ratio J", "η");
    // Lines of one propeller at rising speeds are a family in order: one ramp of colours.
    for c in [&mut ct, &mut cp, &mut eta] {
        c.sequential = over.is_empty();
    }
    for (k, (label, pts)) in lines.iter().enumerate() {
        let xy = |f: fn(&Performance) -> f64| pts.iter().map(|p| (p.j, f(p))).collect();
        ct.add(label.clone(), xy(|p| p.ct), Style::Line, k);
        cp.add(label.clone(), xy(|p| p.cp), Style::Line, k);
        eta.add(
            label.clone(),
            pts.iter()
                .filter(|p| p.ct > 0.0)
                .map(|p| (p.j, p.efficiency))
                .collect(),
            Style::Line,
            k,
        );
    }
    for (i, o) in over.iter().enumerate() {
        let k = lines.len() + i;
        let m = &o.measured;
        ct.add(
            format!("{} measured", o.label),
            m.iter().map(|p| (p.0, p.1)).collect(),
            Style::Markers,
            k,
        );
        cp.add(
            format!("{} measured", o.label),
            m.iter().map(|p| (p.0, p.2)).collect(),
            Style::Markers,
            k,
        );
        eta.add(
            format!("{} measured", o.label),
            m.iter()
                .filter(|p| p.0 > 0.0 && p.1 > 0.0)
                .map(|p| (p.0, p.0 * p.1 / p.2))
                .collect(),
            Style::Markers,
            k,
        );
        let c = &o.computed;
        if c.iter().any(|p| p.j > 0.0) {
            let label = format!("computed at {:.0} RPM", o.rpm);
            ct.add(
                label.clone(),
                c.iter().map(|p| (p.j, p.ct)).collect(),
                Style::Dashed,
                k,
            );
            cp.add(
                label.clone(),
                c.iter().map(|p| (p.j, p.cp)).collect(),
                Style::Dashed,
                k,
            );
            eta.add(
                label,
                c.iter()
                    .filter(|p| p.ct > 0.0)
                    .map(|p| (p.j, p.efficiency))
                    .collect(),
                Style::Dashed,
                k,
            );
        }
    }
    stack(&[ct, cp, eta])
}

pub fn check(a: &PropCheckArgs) -> Result<Output> {
    if let Some(dir) = &a.survey {
        return super::prop_survey::survey(a, dir);
    }
    if a.measured.is_empty() && a.apc.is_empty() {
        bail!("give --measured UIUC files and/or --apc PER3 files to check against");
    }
    let band = parse_range(&format!("{}:1", a.apc_rpm), "--apc-rpm", number)
        .ok()
        .filter(|v| v.len() >= 2)
        .map(|v| (v[0], v[v.len() - 1]))
        .ok_or_else(|| anyhow!("--apc-rpm '{}' is not a band like 2000..10000", a.apc_rpm))?;
    let st = setup(&a.propeller, PathBuf::from("xrotor-run"))?;
    let paths: Vec<&Path> = a.measured.iter().map(PathBuf::as_path).collect();
    let mut refs = compare::read_uiuc_references(&paths)?;
    let n_uiuc = refs.len();
    let mut per3: Vec<Vec<Reference>> = vec![];
    for p in &a.apc {
        // All blocks for APC's own prediction against the measurements; the band's for
        // the solver against APC.
        let blocks = compare::per3_references(p, 0.0, f64::INFINITY)?;
        refs.extend(
            blocks
                .iter()
                .filter(|b| b.rpm >= band.0 && b.rpm <= band.1)
                .cloned(),
        );
        per3.push(blocks);
    }
    // Data against data: APC's PER3 prediction at each UIUC point, so the solver's
    // distance from PER3 can be read against PER3's own distance from the wind tunnel.
    let apc_vs_uiuc: Vec<Errors> = per3
        .iter()
        .flat_map(|blocks| {
            refs[..n_uiuc].iter().map(move |r| {
                let c: Vec<Option<(f64, f64)>> = r
                    .points
                    .iter()
                    .zip(&r.rpms)
                    .map(|(p, &rpm)| compare::per3_at(blocks, p.0, rpm))
                    .collect();
                let mut e = compare::errors(r, &c);
                e.source = format!("PER3 vs {}", r.source);
                e
            })
        })
        .collect();
    let d = st.rotor.geometry.diameter_m();
    let mut rows: Vec<Errors> = vec![];
    for r in &refs {
        let computed: Vec<Option<(f64, f64)>> = match &st.solver {
            Solver::Native => compare::native(&st.rotor, &st.air, r),
            Solver::Xrotor(..) => {
                let pts = compare::operating_points(r, d);
                let c = map::compute(&st.rotor, &st.air, &st.solver, &pts, false)?;
                // By position: a program's printed speed need not equal the one asked.
                c.per_point
                    .iter()
                    .map(|p| p.map(|p| (p.ct, p.cp)))
                    .collect()
            }
        };
        rows.push(compare::errors(r, &computed));
    }
    let summary = |rs: &[Errors]| {
        // Over the files that compared anything: a file with no point compared has no
        // error, not a zero one.
        let finite = |f: fn(&Errors) -> f64| -> Vec<f64> {
            rs.iter().map(f).filter(|v| v.is_finite()).collect()
        };
        let mean = |v: Vec<f64>| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
        let max = |v: Vec<f64>| v.into_iter().reduce(f64::max);
        json!({
            "ct_mean_rel": mean(finite(|e| e.ct_mean_rel)),
            "cp_mean_rel": mean(finite(|e| e.cp_mean_rel)),
            "ct_max_rel": max(finite(|e| e.ct_max_rel)),
            "cp_max_rel": max(finite(|e| e.cp_max_rel)),
            "files": rs.len(),
            "files_compared": rs.iter().filter(|e| e.points > 0).count(),
            "points": rs.iter().map(|e| e.points).sum::<usize>(),
        })
    };
    let (uiuc, apc) = rows.split_at(n_uiuc);
    let mut text = format!(
        "{} ({}), ρ {:.4} kg/m³; CT and CP errors leave out points with measured CT < {}\n",
        st.source,
        st.solver.name(),
        st.air.density_kg_m3,
        compare::CT_FLOOR
    );
    let _ = writeln!(
        text,
        "{:<34} {:>6} {:>4} {:>11}  {:>13}  {:>13}",
        "source", "RPM", "n", "J", "CT mean/max", "CP mean/max"
    );
    for e in &rows {
        error_row(&mut text, e);
    }
    for e in &apc_vs_uiuc {
        error_row(&mut text, e);
    }
    let (su, sa, sx) = (summary(uiuc), summary(apc), summary(&apc_vs_uiuc));
    for (name, s, n) in [
        ("solver vs UIUC", &su, uiuc.len()),
        ("solver vs APC PER3", &sa, apc.len()),
        (
            "APC PER3 vs UIUC (data against data)",
            &sx,
            apc_vs_uiuc.len(),
        ),
    ] {
        let pct = |k: &str| {
            s[k].as_f64()
                .map_or("—".to_string(), |v| format!("{:.1} %", 100.0 * v))
        };
        if n > 0 {
            let _ = writeln!(
                text,
                "{name}: mean of per-file means CT {}, CP {} over {} of {n} files/blocks ({} points compared)",
                pct("ct_mean_rel"),
                pct("cp_mean_rel"),
                s["files_compared"],
                s["points"]
            );
        }
    }
    if let Some(svg) = &a.svg {
        let uiuc_refs = &refs[..n_uiuc];
        let over = overlay(&st, uiuc_refs)?;
        write_atomic(svg, coefficient_plot(&st.source, &[], &over).as_bytes())?;
        let _ = writeln!(text, "plot: {}", svg.display());
    }
    for w in &st.warnings {
        let _ = writeln!(text, "note: {w}");
    }
    let json = json!({
        "propeller": st.source, "solver": st.solver.name(), "ct_floor": compare::CT_FLOOR,
        "rows": rows, "uiuc": su, "apc": sa,
        "apc_vs_uiuc_rows": apc_vs_uiuc, "apc_vs_uiuc": sx, "warnings": st.warnings,
    });
    Ok(Output { json, text })
}

/// One line of the error table: source, RPM, points, J range, CT and CP mean/max (%).
fn error_row(text: &mut String, e: &Errors) {
    let _ = writeln!(
        text,
        "{:<34} {:>6.0} {:>4} {:>5.2}–{:<5.2}  {:>5.1}/{:>5.1} %  {:>5.1}/{:>5.1} %",
        e.source,
        e.rpm,
        e.points,
        e.j_min,
        e.j_max,
        100.0 * e.ct_mean_rel,
        100.0 * e.ct_max_rel,
        100.0 * e.cp_mean_rel,
        100.0 * e.cp_max_rel
    );
}

pub fn geometry(a: &PropGeometryArgs) -> Result<Output> {
    let st = setup(&a.propeller, PathBuf::from("xrotor-run"))?;
    let g = &st.rotor.geometry;
    if let Some(deck) = &a.deck {
        let design = (20.0, 0.2);
        write_atomic(
            deck,
            xrotor::deck(g, &st.rotor.section, &st.air, design).as_bytes(),
        )?;
    }
    if let Some(svg) = &a.svg {
        let mut c = Chart::new(&format!("Chord — {}", st.source), "r/R", "c/R");
        let mut b = Chart::new("Blade angle", "r/R", "β (deg)");
        c.add(
            g.name.clone(),
            g.stations.iter().map(|s| (s.0, s.1)).collect(),
            Style::Line,
            0,
        );
        b.add(
            g.name.clone(),
            g.stations.iter().map(|s| (s.0, s.2.to_degrees())).collect(),
            Style::Line,
            0,
        );
        if a.propeller.geometry.is_none() {
            let style = a.propeller.style.as_deref().unwrap_or("apce");
            for (k, (name, st)) in measured_of_style(style).into_iter().enumerate() {
                c.add(
                    name.clone(),
                    st.iter().map(|s| (s.0, s.1)).collect(),
                    Style::Markers,
                    k + 1,
                );
                b.add(
                    name,
                    st.iter().map(|s| (s.0, s.2)).collect(),
                    Style::Markers,
                    k + 1,
                );
            }
        }
        write_atomic(svg, stack(&[c, b]).as_bytes())?;
    }
    let mut text = format!(
        "{}: diameter {:.4} m ({:.2} in), {} blades, hub radius {:.4} m, pitch at 75 % {:.2} in\n",
        st.source,
        g.diameter_m(),
        g.diameter_m() / INCH,
        g.blades,
        g.hub_radius_m,
        g.pitch_m(0.75) / INCH
    );
    if let Some(m) = g.mass_kg {
        let _ = writeln!(text, "mass {:.1} g", m * 1000.0);
    }
    let _ = writeln!(text, "{:>6} {:>7} {:>8}", "r/R", "c/R", "β (deg)");
    for s in &g.stations {
        let _ = writeln!(text, "{:>6.3} {:>7.4} {:>8.2}", s.0, s.1, s.2.to_degrees());
    }
    for w in &st.warnings {
        let _ = writeln!(text, "note: {w}");
    }
    let json = json!({
        "propeller": st.source, "geometry": g, "section": st.rotor.section,
        "pitch_at_75_percent_m": g.pitch_m(0.75), "deck": a.deck, "svg": a.svg,
        "warnings": st.warnings,
    });
    Ok(Output { json, text })
}

pub fn regressions() -> Result<Output> {
    let r = Regressions::fit()?;
    let held = Regressions::fit_excluding(&["apce_11x7"])?;
    let mut text = format!("blade geometry regressions ({})\n", r.source);
    for s in &r.styles {
        let _ = writeln!(
            text,
            "  {:<6} {} {} ({}), {} stations: c/R R² {:.4}, β R² {:.4}; D {:.0}–{:.0} in, P/D {:.2}–{:.2}",
            s.style,
            s.propellers.len(),
            if s.propellers.len() == 1 {
                "propeller"
            } else {
                "propellers"
            },
            s.propellers.join(", "),
            s.points,
            s.chord_r2,
            s.beta_r2,
            s.diameter_range_in.0,
            s.diameter_range_in.1,
            s.pitch_ratio_range.0,
            s.pitch_ratio_range.1
        );
    }
    for m in &r.masses {
        let _ = writeln!(
            text,
            "  mass {:<6} m = ρ·{:.4e} m³·D[in]^{:.3} ({} points{})",
            m.style,
            m.ln_volume_m3.exp(),
            m.exponent,
            m.points,
            if m.exponent_fitted {
                ""
            } else {
                ", exponent borrowed from apce"
            }
        );
    }
    let _ = writeln!(
        text,
        "  materials (kg/m³): {}",
        r.materials
            .iter()
            .map(|(n, d)| format!("{n} {d:.0}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let json = json!({ "fits": r, "held_out_apce_11x7": held.styles });
    Ok(Output { json, text })
}

#[cfg(test)]
mod tests {
    #[test]
    fn titles_say_numbers_plainly() {
        assert_eq!(
            super::plain_numbers("parametric 12.000 × 8.000 in, 2 blades, style apce"),
            "parametric 12 × 8 in, 2 blades, style apce"
        );
        assert_eq!(super::plain_numbers("9.000 × 6.300 in"), "9 × 6.3 in");
        assert_eq!(super::plain_numbers("apce_11x7 10.0"), "apce_11x7 10");
    }
}
