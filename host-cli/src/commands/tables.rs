//! `tailless tables AIRCRAFT -o DIR`: geometry, packing and mass; Xfoil polars of the
//! section airfoils; the parasite buildup; AVL stick-fixed and trimmed sweeps; stall and
//! CLmax against kinematic viscosity; the drive and its propeller map — into the vehicle
//! bundle the core reads (`bundle.bin`), its readable twin (`bundle.json`),
//! `provenance.toml` and `tables.svg`.
//!
//! The stages are `tailless_pipeline::build`'s; this command writes what they made and
//! draws it. Every external run is cached in `DIR/cache/`, keyed by a hash of its input
//! deck and request, so a rerun with nothing changed starts no program. Nothing in `DIR`
//! is replaced until every stage has succeeded, and then each file atomically.

use crate::cli::{StallArgs, TablesArgs, ToolArgs};
use crate::output::Output;
use anyhow::{Result, anyhow};
use serde_json::json;
use std::fmt::Write as _;
use std::time::Instant;
use tailless_analyses::aero::tables::{AeroTables, StallWing, stall_on};
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::stack;
use tailless_formats::atomic::write_atomic;
use tailless_pipeline::{Built, Settings, Tools, air_at, build, load};

fn settings(a: &TablesArgs) -> Settings {
    Settings {
        out: a.out.clone(),
        reference_altitude_m: a.reference_altitude,
        laminar_fraction: a.laminar_fraction,
        extra_cd0: a.extra_cd0,
        stall_reynolds: a.stall_reynolds.into(),
        viscous: a.viscous.into(),
        polars: a.polars.into(),
        resolution: tailless_pipeline::Resolution::TABLES,
        cache: None,
        quiet: false,
        tools: tools(&a.tools),
    }
}

pub(crate) fn tools(t: &ToolArgs) -> Tools {
    Tools {
        xfoil: t.xfoil.clone(),
        avl: t.avl.clone(),
        python: t.python.clone(),
        timeout_s: t.timeout,
    }
}

pub fn run(a: &TablesArgs) -> Result<Output> {
    let started = Instant::now();
    // A file where the output directory goes is said before the first Xfoil run, not
    // after the last.
    if a.out.is_file() {
        tailless_formats::atomic::make_dir(&a.out)?;
    }
    let (aircraft, drive) = load(&a.aircraft)?;
    let b = build(&aircraft, &drive, &settings(a))?;
    let (svg, polar_svg) = charts(&b);
    let out = &a.out;
    // Every stage succeeded: now, and only now, the outputs.
    tailless_formats::atomic::make_dir(out)?;
    write_atomic(&out.join("bundle.bin"), &b.bundle)?;
    write_atomic(
        &out.join("bundle.json"),
        serde_json::to_string_pretty(&b.twin)?.as_bytes(),
    )?;
    write_atomic(&out.join("provenance.toml"), b.provenance.as_bytes())?;
    write_atomic(&out.join("tables.svg"), svg.as_bytes())?;
    write_atomic(&out.join("polars.svg"), polar_svg.as_bytes())?;
    if let Some(p) = &b.profile {
        write_atomic(&out.join("profile.svg"), profile_svg(&b, p).as_bytes())?;
    }
    let secs = started.elapsed().as_secs_f64();
    let t = &b.tables;
    let n = b.bundle.len();
    let h = &b.headline;
    let mut text = format!(
        "{}: {} ({n} bytes) in {secs:.2} s ({} of {} external runs from the cache)\n",
        b.name,
        out.join("bundle.bin").display(),
        b.hits,
        b.runs
    );
    let _ = writeln!(
        text,
        "  neutral point {:.4} m, CG {:.4} m, static margin {:.1} % MAC; CLα {:.3}/rad",
        h["xnp_m"].as_f64().unwrap_or(f64::NAN),
        h["cg_m"][0].as_f64().unwrap_or(f64::NAN),
        100.0 * h["static_margin"].as_f64().unwrap_or(f64::NAN),
        h["cl_alpha_per_rad"].as_f64().unwrap_or(f64::NAN)
    );
    let _ = writeln!(
        text,
        "  CD0 = {:.4}·Re^{:.4} ({:.5} at Re 4e5; fit max error {:.2} %), CDi = {:.5}·CL + {:.5}·CL²",
        t.cd0_fit.a,
        t.cd0_fit.b,
        t.cd0_fit.a * 4e5f64.powf(t.cd0_fit.b),
        100.0 * t.cd0_fit.max_rel_error,
        t.induced.1,
        t.induced.2
    );
    let p = &t.parasite;
    let mut parts = format!("wing {:.5}", p.wing_cd0(4e5));
    for (name, cd) in p.body_cd0(4e5) {
        let _ = write!(parts, ", {name} {cd:.5}");
    }
    let _ = writeln!(text, "    at Re 4e5: {parts}, other {:.5}", p.extra_cd0);
    if let Some(p) = &b.profile {
        let l = &p.loiter;
        let bodies: String = l
            .bodies_cd
            .iter()
            .map(|(n, c)| format!(", {n} {c:.5}"))
            .collect();
        let _ = writeln!(
            text,
            "  loiter CL {:.3} at {:.2} m/s ({:.0} m), elevon {:+.1}°: induced {:.5}{bodies}, other {:.5}; wing profile {:.5} by the buildup, {:.5} strip by strip ({} of {} strips at a polar's edge): CD {:.5} against {:.5}",
            l.cl,
            l.speed_m_s,
            p.altitude_m,
            l.elevon_deg,
            l.induced_cd,
            l.other_cd,
            l.buildup_wing_cd,
            l.strips.cd,
            l.strips.clamped,
            l.strips.strips.len(),
            l.total_strips_cd,
            l.total_buildup_cd
        );
    }
    if let Some(s) = t
        .stall
        .iter()
        .find(|s| s.altitude_m == 0.0 && s.temperature_offset_k == 0.0)
    {
        let _ = writeln!(
            text,
            "  sea level: CLmax {:.3}, stall {:.2} m/s ({})",
            s.cl_max, s.stall_speed_m_s, s.method
        );
    }
    for n in &b.notes {
        let _ = writeln!(text, "  note: {n}");
    }
    for s in &t.skipped_cases {
        let _ = writeln!(text, "  skipped AVL case {s}");
    }
    Ok(Output {
        json: json!({
            "bundle": out.join("bundle.bin"), "bytes": n, "seconds": secs, "cache_hits": b.hits,
            "external_runs": b.runs, "headline": b.headline, "notes": b.notes,
            "skipped_cases": t.skipped_cases,
        }),
        text,
    })
}

/// tables.svg (the root airfoil's lift chart, then every table) and polars.svg.
fn charts(b: &Built) -> (String, String) {
    let root: Vec<_> = b.root_polars.iter().collect();
    let [lift, drag, moment] = super::polar::polar_charts(&b.root_airfoil, &root);
    let mut section = lift.clone();
    section.title = format!("Section polars — {}", b.root_airfoil);
    let polar_svg = stack(&[lift, drag, moment]);
    (plot(section, &b.tables, &b.name), polar_svg)
}

/// profile.svg: the wing's viscous drag both ways — the trimmed drag polar, L/D against
/// airspeed, each strip's cd along the span at loiter, and the loiter CD by part.
fn profile_svg(b: &Built, p: &tailless_pipeline::profile::ProfileTable) -> String {
    let t = &b.tables;
    let rest = |cl: f64| {
        t.trimmed
            .iter()
            .zip(&t.trimmed_cd)
            .find(|(q, _)| q.cl == cl)
            .map(|(q, cd)| (q.cdi, *cd))
    };
    // Total CD both ways: the table's (whichever method it holds) less its wing part,
    // plus each method's wing part.
    let both: Vec<(f64, f64, f64, f64)> = p
        .rows
        .iter()
        .filter_map(|r| {
            let (_, cd) = rest(r.cl)?;
            let wing_in_table = match b.viscous {
                tailless_pipeline::Viscous::Buildup => r.buildup_wing_cd,
                tailless_pipeline::Viscous::Strips => r.strips_cd,
            };
            let base = cd - wing_in_table;
            Some((
                r.cl,
                r.speed_m_s,
                base + r.buildup_wing_cd,
                base + r.strips_cd,
            ))
        })
        .collect();
    let mut polar = Chart::new(
        &format!("Trimmed drag polar, {:.0} m — {}", p.altitude_m, b.name),
        "CD",
        "CL",
    );
    polar.add(
        "flat-plate buildup",
        both.iter().map(|r| (r.2, r.0)).collect(),
        Style::Dashed,
        1,
    );
    polar.add(
        "strip by strip (Xfoil)",
        both.iter().map(|r| (r.3, r.0)).collect(),
        Style::Line,
        0,
    );
    let mut ld = Chart::new("Lift to drag against airspeed", "airspeed (m/s)", "L/D");
    ld.add(
        "flat-plate buildup",
        both.iter().map(|r| (r.1, r.0 / r.2)).collect(),
        Style::Dashed,
        1,
    );
    ld.add(
        "strip by strip (Xfoil)",
        both.iter().map(|r| (r.1, r.0 / r.3)).collect(),
        Style::Line,
        0,
    );
    let l = &p.loiter;
    let mut span = Chart::new(
        &format!(
            "Section cd along the span at loiter (CL {:.2}, {:.1} m/s)",
            l.cl, l.speed_m_s
        ),
        "y (m)",
        "cd",
    );
    span.add(
        "strip cd at its cl and Re",
        l.strips.strips.iter().map(|s| (s.y_m, s.cd)).collect(),
        Style::Line,
        0,
    );
    let flat = l.buildup_wing_cd * b.reference_area_m2
        / (2.0
            * l.strips
                .strips
                .iter()
                .map(|s| s.chord_m * s.width_m)
                .sum::<f64>());
    let ends = (
        l.strips.strips.first().map_or(0.0, |s| s.y_m),
        l.strips.strips.last().map_or(1.0, |s| s.y_m),
    );
    span.add(
        "the buildup's, on the planform",
        vec![(ends.0, flat), (ends.1, flat)],
        Style::Dashed,
        1,
    );
    span.add(
        "strip cl / 20",
        l.strips
            .strips
            .iter()
            .map(|s| (s.y_m, s.cl / 20.0))
            .collect(),
        Style::Markers,
        2,
    );
    let mut parts = Chart::new(
        "Loiter CD by part (left: buildup, right: strips)",
        "part",
        "CD",
    );
    let bodies = l.bodies_cd.iter().fold(0.0, |a, x| a + x.1);
    let stack_of = |wing: f64| {
        [
            ("induced", l.induced_cd),
            ("wing profile", wing),
            ("bodies", bodies),
            ("other", l.other_cd),
        ]
    };
    for (k, (name, _)) in stack_of(0.0).iter().enumerate() {
        let a = stack_of(l.buildup_wing_cd)[k].1;
        let s = stack_of(l.strips.cd)[k].1;
        parts.add(
            format!("{name}: {a:.5} / {s:.5}"),
            vec![(k as f64 + 0.8, a), (k as f64 + 1.2, s)],
            Style::Markers,
            k,
        );
    }
    let mut at_stall = Chart::new(
        "Strip cl and section clmax along the span at the stall, sea level",
        "y (m)",
        "cl",
    );
    for (k, st) in p.stall.iter().enumerate() {
        let how = if st.deflected {
            "elevon as trimmed"
        } else {
            "all plain"
        };
        let style = if st.deflected {
            Style::Line
        } else {
            Style::Dashed
        };
        let color = 2 * k;
        at_stall.add(
            format!("cl at CL {:.3} ({how})", st.cl_max),
            st.span.iter().map(|s| (s.0, s.1)).collect(),
            style,
            color,
        );
        at_stall.add(
            format!("clmax ({how}); first at y {:.2} m", st.limiting_y_m),
            st.span.iter().map(|s| (s.0, s.2)).collect(),
            style,
            color + 1,
        );
    }
    stack(&[polar, ld, span, parts, at_stall])
}

/// tables.svg: the section polars' lift chart, then every table.
fn plot(cl_a: Chart, t: &AeroTables, name: &str) -> String {
    let mut trim = Chart::new(&format!("Trimmed level flight — {name}"), "CL", "deg");
    trim.add(
        "α",
        t.trimmed.iter().map(|p| (p.cl, p.alpha_deg)).collect(),
        Style::Line,
        0,
    );
    trim.add(
        "elevon",
        t.trimmed.iter().map(|p| (p.cl, p.elevon_deg)).collect(),
        Style::Line,
        1,
    );
    let mut drag = Chart::new("Drag polar", "CD", "CL");
    drag.add(
        format!("trimmed (CD0 at {:.0} m)", t.trimmed_reference_altitude_m),
        t.trimmed
            .iter()
            .zip(&t.trimmed_cd)
            .map(|(p, cd)| (*cd, p.cl))
            .collect(),
        Style::Line,
        0,
    );
    let cd0 = t.cd0_fit.a * 4e5f64.powf(t.cd0_fit.b);
    drag.add(
        "stick fixed, Re 4e5",
        t.trimmed
            .iter()
            .map(|p| (cd0 + t.induced.1 * p.cl + t.induced.2 * p.cl * p.cl, p.cl))
            .collect(),
        Style::Dashed,
        1,
    );
    let mut st = Chart::new(
        "Stall: section clmax and largest strip cl",
        "Reynolds number (MAC) / 1e5",
        "cl",
    );
    st.add(
        "section clmax (Xfoil)",
        t.clmax.points.iter().map(|p| (p.0 / 1e5, p.1)).collect(),
        Style::Line,
        0,
    );
    st.add(
        "vehicle CLmax at stall",
        t.stall
            .iter()
            .map(|s| (s.reynolds / 1e5, s.cl_max))
            .collect(),
        Style::Markers,
        1,
    );
    let mut cd0 = Chart::new(
        "Parasite drag: buildup and CD0 = a·Re^b",
        "Reynolds number (MAC) / 1e5",
        "CD0",
    );
    cd0.add(
        "buildup",
        t.cd0_fit.points.iter().map(|p| (p.0 / 1e5, p.1)).collect(),
        Style::Markers,
        0,
    );
    cd0.add(
        format!("fit a {:.4}, b {:.4}", t.cd0_fit.a, t.cd0_fit.b),
        t.cd0_fit.points.iter().map(|p| (p.0 / 1e5, p.2)).collect(),
        Style::Line,
        1,
    );
    let mut nu = Chart::new(
        "CLmax against kinematic viscosity (the core's table)",
        "ν (1e-5 m²/s)",
        "CLmax",
    );
    nu.add(
        "CLmax",
        t.stall
            .iter()
            .map(|s| (s.kinematic_viscosity_m2_s * 1e5, s.cl_max))
            .collect(),
        Style::Line,
        0,
    );
    stack(&[cl_a, trim, drag, st, cd0, nu])
}

/// `tailless stall`: the chain's aerodynamic stages (cached in `--work-dir`), then stall
/// at one altitude on the trimmed sweep (stick-fixed fallback).
pub fn stall(a: &StallArgs) -> Result<Output> {
    let (aircraft, drive) = load(&a.aircraft)?;
    let b = build(
        &aircraft,
        &drive,
        &settings(&TablesArgs {
            aircraft: a.aircraft.clone(),
            out: a.work_dir.clone(),
            reference_altitude: 0.0,
            laminar_fraction: 0.5,
            extra_cd0: 0.005,
            stall_reynolds: a.stall_reynolds,
            viscous: crate::cli::ViscousArg::Buildup,
            polars: crate::cli::PolarsArg::Whole,
            tools: a.tools.clone(),
        }),
    )?;
    let air = air_at(a.altitude)?;
    let t = &b.tables;
    let wing = StallWing {
        weight_n: b.weight_n,
        area_m2: b.reference_area_m2,
        mac_m: b.mac_m,
        reynolds: a.stall_reynolds.into(),
    };
    let s = stall_on(&t.trimmed, &t.clmax, &wing, air, "trimmed")
        .ok_or_else(|| anyhow!("no stall within the trimmed sweep at {} m", a.altitude))?;
    let text = format!(
        "{} at {:.0} m: stall {:.2} m/s, CLmax {:.3} (Re {:.3e}, {})\n",
        b.name, a.altitude, s.stall_speed_m_s, s.cl_max, s.reynolds, s.method
    );
    Ok(Output {
        json: json!({
            "stall_speed_m_s": s.stall_speed_m_s, "clmax": s.cl_max, "altitude_m": a.altitude,
            "reynolds": s.reynolds, "method": s.method, "cache_hits": b.hits,
        }),
        text,
    })
}
