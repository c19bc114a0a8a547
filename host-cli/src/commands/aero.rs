//! `tailless aero AIRCRAFT`: one AVL case, trimmed or stick fixed.

use crate::cli::AeroArgs;
use crate::output::Output;
use anyhow::{Result, anyhow, bail};
use serde_json::json;
use std::fmt::Write as _;
use std::time::Duration;
use tailless_analyses::aero::vlm::prepare;
use tailless_design::blade::Air;
use tailless_design::definition::Aircraft;
use tailless_drivers::avl::{Backend, Case};

const G: f64 = 9.80665;

pub fn run(a: &AeroArgs) -> Result<Output> {
    if !(a.airspeed > 0.0 && a.airspeed < 150.0) {
        bail!("--airspeed {} m/s outside (0, 150)", a.airspeed);
    }
    if !(a.timeout > 0.0 && a.timeout <= 3600.0) {
        bail!("--timeout {} s outside (0, 3600]", a.timeout);
    }
    let ac = Aircraft::load(&a.aircraft)?;
    let air = Air::standard(a.altitude, 0.0)?;
    let prep = prepare(
        &ac,
        air.density_kg_m3,
        tailless_drivers::avl::deck::Lattice::TABLES,
    )?;
    let q = 0.5 * air.density_kg_m3 * a.airspeed * a.airspeed;
    if a.bank.abs() >= 80f64.to_radians() || a.climb_angle.abs() >= 60f64.to_radians() {
        bail!("--bank must be within ±80° and --climb-angle within ±60°");
    }
    let cl_trim =
        prep.mass.mass_kg * G * a.climb_angle.cos() / (q * prep.planform.area_m2 * a.bank.cos());
    let case = if a.trim {
        let mut c = Case::trim("trim", a.airspeed, air.density_kg_m3, cl_trim, true);
        c.bank_deg = a.bank.to_degrees();
        c
    } else {
        let mut c = Case::alpha(
            "stick fixed",
            a.airspeed,
            air.density_kg_m3,
            a.alpha.to_degrees(),
        );
        c.eigen = true;
        c
    };
    let backend = Backend::choose(
        a.avl.clone(),
        a.python.clone(),
        Duration::from_secs_f64(a.timeout),
    )?;
    let batch = backend.run(&a.work_dir, &prep.input, &[case])?;
    let s = batch
        .results
        .into_iter()
        .next()
        .ok_or_else(|| anyhow!("AVL returned no case"))?
        .map_err(|e| anyhow!("AVL ({}) failed: {e}", batch.backend))?;
    let elevon = s.controls.get("elevon").copied();
    let xcg = prep.mass.cg_m[0];
    let margin = (s.xnp_m - xcg) / prep.planform.mac_m;
    let max_strip_cl = s
        .strips
        .iter()
        .map(|t| t.2)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut text = format!(
        "{} in AVL ({}, precision {}), {} at {:.2} m/s, {:.0} m (ρ {:.4} kg/m³); files in {}\n",
        ac.name,
        batch.backend,
        batch.precision,
        match (a.trim, a.bank != 0.0 || a.climb_angle != 0.0) {
            (false, _) => "stick fixed".to_string(),
            (true, false) => "trimmed level flight".to_string(),
            (true, true) => format!(
                "trimmed, bank {:.1}°, climb {:.1}°",
                a.bank.to_degrees(),
                a.climb_angle.to_degrees()
            ),
        },
        a.airspeed,
        a.altitude,
        air.density_kg_m3,
        batch.work_dir.display()
    );
    let _ = writeln!(
        text,
        "  alpha {:.3}°, CL {:.4}, CDi {:.5} (Trefftz {:.5}, e {:.3}), Cm {:.5}",
        s.alpha_deg, s.cl, s.cdi, s.cdff, s.e, s.cm
    );
    for (name, d) in &s.controls {
        let _ = writeln!(text, "  {name} {d:.3}°");
    }
    let _ = writeln!(
        text,
        "  neutral point {:.4} m, CG {:.4} m: static margin {:.1} % MAC; CLa {:.3}/rad, Cma {:.3}/rad; largest strip cl {:.3}",
        s.xnp_m,
        xcg,
        100.0 * margin,
        s.derivatives.get("CLa").copied().unwrap_or(f64::NAN),
        s.derivatives.get("Cma").copied().unwrap_or(f64::NAN),
        max_strip_cl
    );
    for m in &s.modes {
        let _ = write!(
            text,
            "  {:<18} {:>9.4} {:+.4}i 1/s, ζ {:.3}",
            m.name, m.real_per_s, m.imag_per_s, m.damping_ratio
        );
        if let Some(p) = m.period_s {
            let _ = write!(text, ", period {p:.2} s");
        }
        let _ = writeln!(text);
    }
    let json = json!({
        "alpha_deg": s.alpha_deg, "beta_deg": s.beta_deg, "elevon_deg": elevon,
        "aileron_deg": s.controls.get("aileron"), "cl": s.cl, "cdi": s.cdi, "cdff": s.cdff,
        "cm": s.cm, "e": s.e, "xnp_m": s.xnp_m, "cg_m": prep.mass.cg_m, "static_margin": margin,
        "controls_deg": s.controls, "eigenvalues": s.eigenvalues, "derivatives": s.derivatives,
        "modes": s.modes, "strips": s.strips, "max_strip_cl": max_strip_cl,
        "backend": batch.backend, "precision": batch.precision,
        "airspeed_m_s": a.airspeed, "density_kg_m3": air.density_kg_m3, "work_dir": batch.work_dir,
    });
    Ok(Output { json, text })
}
