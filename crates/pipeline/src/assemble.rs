//! Stages 5 and 6: stall and CLmax over altitude; then the core's aerodynamics, the
//! vehicle, its bundle and readable twin, and the headline figures.

use super::{Geometry, STALL_ALTITUDES_M, SectionPolars, Settings, Sweeps, air_at, real};
use anyhow::{Result, anyhow, bail};
use serde_json::json;
use tailless_analyses::aero::parasite::{Buildup, Cd0Fit};
use tailless_analyses::aero::tables::{
    AeroTables, ClmaxCurve, Stall, StallWing, TrimPoint, stall_on,
};
use tailless_core::aero::{
    Aerodynamics, ClMax, QuadraticPolar, TRIM_POINTS, TRIM_REYNOLDS_POINTS, TrimmedPolar,
};
use tailless_core::table::{Grid1, Grid2};
use tailless_core::vehicle::{Vehicle, VehicleParts, VehicleSpec};
use tailless_design::definition::Aircraft;

/// Stage 5: stall on the trimmed sweep (the stick-fixed one where trim does not reach it)
/// at every altitude of the table; altitudes without a stall are noted.
pub fn stall_table(
    s: &Settings,
    g: &Geometry,
    sweeps: &Sweeps,
    clmax: &ClmaxCurve,
    notes: &mut Vec<String>,
) -> Result<Vec<Stall>> {
    let stick_points: Vec<TrimPoint> = {
        let mut v: Vec<TrimPoint> = sweeps.stick.iter().map(TrimPoint::of).collect();
        v.sort_by(|x, y| x.cl.total_cmp(&y.cl));
        v
    };
    let wing = StallWing {
        weight_n: g.weight_n,
        area_m2: g.area_m2,
        mac_m: g.mac_m,
        reynolds: s.stall_reynolds,
    };
    let mut stall: Vec<Stall> = vec![];
    for air in crate::stall_airs()? {
        let h = air.altitude_m;
        let found = stall_on(&sweeps.trimmed, clmax, &wing, air, "trimmed")
            .or_else(|| stall_on(&stick_points, clmax, &wing, air, "stick-fixed"));
        match found {
            Some(st) => stall.push(st),
            None => notes.push(format!(
                "no stall found at {h} m ({:+} K): the strips stay below clmax over the swept CL",
                air.temperature_offset_k
            )),
        }
    }
    if stall.len() < 2 {
        bail!(
            "stall found at {} altitudes; the CLmax table needs 2",
            stall.len()
        );
    }
    Ok(stall)
}

/// What stage 6 made.
#[derive(Debug)]
pub struct Assembled {
    pub tables: AeroTables,
    pub profile: Option<crate::profile::ProfileTable>,
    pub bundle: Vec<u8>,
    pub twin: serde_json::Value,
    pub headline: serde_json::Value,
    pub notes: Vec<String>,
}

fn grid(x: &[f64], y: &[f64], what: &str) -> Result<Grid1<TRIM_POINTS>> {
    let xr: Vec<_> = x.iter().map(|&v| real(v)).collect();
    let yr: Vec<_> = y.iter().map(|&v| real(v)).collect();
    Grid1::try_new(&xr, &yr).map_err(|e| anyhow!("{what} table: {e}"))
}

/// The trimmed CD table's columns: MAC Reynolds numbers, geometric, from level flight at
/// the highest trimmed CL at the top of the stall table's altitudes to the lowest at its
/// bottom, so every level flight in that envelope reads between columns.
pub fn reynolds_columns(g: &Geometry, trimmed: &[TrimPoint]) -> Result<Vec<f64>> {
    let cls = trimmed.iter().map(|t| t.cl).filter(|&c| c > 0.0);
    let (lo_cl, hi_cl) = cls.fold((f64::INFINITY, 0.0f64), |(a, b), c| (a.min(c), b.max(c)));
    if hi_cl <= lo_cl {
        bail!("the trimmed sweep needs two positive CLs for its Reynolds-number columns");
    }
    let re = |h: f64, cl: f64| -> Result<f64> {
        Ok(air_at(h)?.level_reynolds(g.weight_n, g.area_m2, g.mac_m, cl))
    };
    let (low, high) = (
        re(STALL_ALTITUDES_M[STALL_ALTITUDES_M.len() - 1], hi_cl)?,
        re(STALL_ALTITUDES_M[0], lo_cl)?,
    );
    let n = TRIM_REYNOLDS_POINTS;
    Ok((0..n)
        .map(|k| low * (high / low).powf(k as f64 / (n - 1) as f64))
        .collect())
}

/// Stage 6: the core's aerodynamics from the fits and sweeps, the vehicle with the
/// aircraft's drive and payloads, its bundle, the readable twin and the headline.
#[allow(clippy::too_many_arguments)] // the stages' results, each named
pub fn assemble(
    s: &Settings,
    ac: &Aircraft,
    drive: &crate::Drive,
    g: &Geometry,
    sections: &SectionPolars,
    controls: &[crate::flaps::ControlPolars],
    parasite: Buildup,
    cd0_fit: Cd0Fit,
    sweeps: &Sweeps,
    stall: Vec<Stall>,
    mut notes: Vec<String>,
) -> Result<Assembled> {
    let (weight, s_ref, mac, reference) = (g.weight_n, g.area_m2, g.mac_m, g.reference);
    let trimmed = &sweeps.trimmed;
    let induced = sweeps.induced;
    let columns = reynolds_columns(g, trimmed)?;
    let n_columns = columns.len();
    let profile = crate::profile::table(
        ac,
        sections,
        controls,
        trimmed,
        &sweeps.stick.iter().map(TrimPoint::of).collect::<Vec<_>>(),
        &TrimPoint::of(&sweeps.stability),
        &parasite,
        weight,
        s_ref,
        mac,
        reference,
        &columns,
    )?;
    let row_of = |cl: f64| {
        profile
            .as_ref()
            .and_then(|p| p.rows.iter().find(|r| r.cl == cl))
            .ok_or_else(|| anyhow!("no strip profile drag at trimmed CL {cl} (AVL gave no strips)"))
    };
    let strips_wanted = s.viscous == crate::Viscous::Strips;
    let mut trimmed_cd = vec![];
    let mut cd_by_reynolds = vec![];
    for t in trimmed {
        let re = reference.level_reynolds(weight, s_ref, mac, t.cl);
        let row = if strips_wanted {
            Some(row_of(t.cl)?)
        } else {
            None
        };
        trimmed_cd.push(parasite.total_cd(t.cdi, re, row.map(|r| r.strips_cd)));
        for (k, &re) in columns.iter().enumerate() {
            let wing = row.map(|r| r.strips_cd_by_reynolds.get(k).copied());
            cd_by_reynolds.push(parasite.total_cd(t.cdi, re, wing.flatten()));
        }
    }
    // With the strips' drag, the strips' stall too: each strip's clmax at its own
    // Reynolds number, the elevon's as deflected at each trim.
    let stall = match (&profile, s.viscous) {
        (Some(p), crate::Viscous::Strips) if p.stall_by_altitude.len() >= 2 => {
            let rows = STALL_ALTITUDES_M.len() + 1;
            if p.stall_by_altitude.len() < rows {
                notes.push(format!(
                    "the strips' stall found at {} of {rows} rows: the CLmax table covers those",
                    p.stall_by_altitude.len()
                ));
            }
            p.stall_by_altitude.clone()
        }
        (_, crate::Viscous::Strips) => bail!(
            "--viscous strips: the strips' stall was found at fewer than 2 altitudes ({})",
            profile.as_ref().map_or(0, |p| p.stall_by_altitude.len())
        ),
        (_, crate::Viscous::Buildup) => stall,
    };
    let cls: Vec<f64> = trimmed.iter().map(|t| t.cl).collect();
    let column = |f: fn(&TrimPoint) -> f64| trimmed.iter().map(f).collect::<Vec<_>>();
    // The buildup's CD0 and AVL's induced polar; with the strips' drag, the parabola
    // fitted to the stick-fixed strips instead (its fit error in `profile_drag`).
    let stick_fixed = match (s.viscous, profile.as_ref().and_then(|p| p.stick_fixed)) {
        (crate::Viscous::Buildup, _) => (cd0_fit.a, cd0_fit.b, induced.1, induced.2),
        (crate::Viscous::Strips, Some(q)) => (q.a, q.b, q.k1, q.k2),
        (crate::Viscous::Strips, None) => {
            bail!("--viscous strips: the stick-fixed strips' drag could not be fitted")
        }
    };
    let aero = Aerodynamics {
        stick_fixed: QuadraticPolar {
            cd0_a: real(stick_fixed.0),
            cd0_b: real(stick_fixed.1),
            k1: real(stick_fixed.2),
            k2: real(stick_fixed.3),
        },
        cl_max: ClMax::Table(grid(
            &stall
                .iter()
                .map(|s| s.kinematic_viscosity_m2_s)
                .collect::<Vec<_>>(),
            &stall.iter().map(|s| s.cl_max).collect::<Vec<_>>(),
            "CLmax",
        )?),
        trimmed: Some(TrimmedPolar {
            alpha_rad: grid(&cls, &column(|t| t.alpha_deg.to_radians()), "trimmed alpha")?,
            elevon_rad: grid(
                &cls,
                &column(|t| t.elevon_deg.to_radians()),
                "trimmed elevon",
            )?,
            cd: Grid2::try_new(
                &cls.iter().map(|&c| real(c)).collect::<Vec<_>>(),
                &columns.iter().map(|&r| real(r.ln())).collect::<Vec<_>>(),
                &cd_by_reynolds.iter().map(|&c| real(c)).collect::<Vec<_>>(),
            )
            .map_err(|e| anyhow!("trimmed CD table: {e}"))?,
            cm: grid(&cls, &column(|t| t.cm), "trimmed Cm")?,
        }),
    };
    let payloads = tailless_formats::vehicle::payloads(
        ac.components
            .iter()
            .filter(|c| c.payload)
            .map(|c| (c.name.as_str(), c.mass_kg)),
    )?;
    let prep = &g.prep;
    let cg = prep.mass.cg_m;
    let vehicle = Vehicle::new(VehicleParts {
        mass_kg: real(prep.mass.mass_kg),
        cg_m: [real(cg[0]), real(cg[1]), real(cg[2])],
        reference_area_m2: real(s_ref),
        span_m: real(prep.planform.span_m),
        mac_m: real(mac),
        aero,
        powertrain: drive.loaded.powertrain.clone(),
        payloads,
    })
    .map_err(|e| anyhow!("vehicle: {e}"))?;
    let spec = VehicleSpec::of(&vehicle);
    let bundle = tailless_formats::bundle::to_vec(&spec).map_err(|e| anyhow!("bundle: {e}"))?;
    let stability = &sweeps.stability;
    let margin = (stability.xnp_m - cg[0]) / mac;
    let lateral: serde_json::Map<String, serde_json::Value> =
        ["CYb", "Clb", "Cnb", "Clp", "Cnp", "Clr", "Cnr"]
            .iter()
            .map(|k| (k.to_string(), json!(stability.derivatives.get(*k))))
            .collect();
    let headline = json!({
        "mass_kg": prep.mass.mass_kg, "cg_m": cg, "xnp_m": stability.xnp_m,
        "static_margin": margin, "cl_alpha_per_rad": stability.derivatives.get("CLa"),
        "cm_alpha_per_rad": stability.derivatives.get("Cma"),
        "lateral_derivatives": lateral,
        "modes": stability.modes,
        "cd0_a": stick_fixed.0, "cd0_b": stick_fixed.1, "k1": stick_fixed.2,
        "k2": stick_fixed.3,
        "sea_level_stall": stall.iter().find(|s| s.altitude_m == 0.0 && s.temperature_offset_k == 0.0),
        "eigenvalues": stability.eigenvalues,
    });
    let tables = AeroTables {
        clmax: sections.clmax.clone(),
        parasite,
        cd0_fit,
        induced,
        trimmed: trimmed.clone(),
        trimmed_reference_altitude_m: s.reference_altitude_m,
        trimmed_cd,
        trimmed_reynolds_columns: columns,
        trimmed_cd_by_reynolds: cd_by_reynolds
            .chunks(n_columns.max(1))
            .map(<[f64]>::to_vec)
            .collect(),
        stall,
        skipped_cases: sweeps.skipped_cases.clone(),
    };
    let twin = json!({
        "headline": headline, "section_polars": sections.summaries, "tables": tables,
        "vehicle": spec, "notes": notes, "viscous": s.viscous, "profile_drag": profile,
    });
    Ok(Assembled {
        tables,
        profile,
        bundle,
        twin,
        headline,
        notes,
    })
}
