//! Maps over airspeed × RPM: the grid, the one rule for which points count, and the map
//! CSV the drive files read (`airspeed_m_s,rpm,thrust_n,torque_nm`, plus coefficients).

use crate::bemt::{ELEMENTS, Rotor};

use tailless_design::blade::Air;

use std::fmt::Write as _;
use tailless_design::blade::Performance;

/// The native solver's name, as the map CSV's header gives it.
pub const NATIVE_SOLVER: &str = "native blade-element/vortex (QPROP formulation)";

/// The fastest propeller the solver is asked about, RPM.
pub const MAX_RPM: f64 = 100_000.0;

/// Whether a speed (RPM) is one to solve: in (0, [`MAX_RPM`]].
pub fn check_rpm(rpm: f64) -> Result<(), String> {
    if rpm > 0.0 && rpm <= MAX_RPM {
        Ok(())
    } else {
        Err(format!("rpm {rpm} outside (0, {MAX_RPM}]"))
    }
}

/// A point not solved: airspeed (m/s), RPM and why.
pub type Skipped = (f64, f64, String);

/// Points computed, and what was skipped.
#[derive(Debug, Clone)]
pub struct Computed {
    /// The solved points, in the order asked.
    pub points: Vec<Performance>,
    /// Per point asked, in order: its result, or None when it was skipped.
    pub per_point: Vec<Option<Performance>>,
    pub skipped: Vec<Skipped>,
    pub notes: Vec<String>,
}

/// Every point by the native solver, one after another (the browser's way; the CLI
/// spreads them over threads), calling `done` after each.
pub fn native(
    rotor: &Rotor,
    air: &Air,
    points: &[(f64, f64)],
    mut done: impl FnMut(usize),
) -> Vec<Option<Performance>> {
    points
        .iter()
        .enumerate()
        .map(|(k, &(v, rpm))| {
            let p = rotor.point(v, rpm, air);
            done(k);
            Some(p)
        })
        .collect()
}

/// Sorts solver results (one per point asked, None when the solver gave none) into the
/// points kept and the points skipped: a point with more than half its blade elements
/// unbalanced is skipped; one with fewer is kept with a note.
pub fn collect(
    results: Vec<Option<Performance>>,
    points: &[(f64, f64)],
    mut skipped: Vec<Skipped>,
    mut notes: Vec<String>,
) -> Computed {
    let mut out = vec![];
    let mut per_point = vec![None; points.len()];
    for ((p, &(v, rpm)), slot) in results.into_iter().zip(points).zip(&mut per_point) {
        match p {
            Some(p) if p.unsolved_elements > ELEMENTS / 2 => skipped.push((
                v,
                rpm,
                format!(
                    "{} of {} blade elements found no circulation balance",
                    p.unsolved_elements, ELEMENTS
                ),
            )),
            Some(p) => {
                if p.unsolved_elements > 0 {
                    notes.push(format!(
                        "{v:.2} m/s, {rpm:.0} RPM: {} blade elements unsolved, their loads left out",
                        p.unsolved_elements
                    ));
                }
                *slot = Some(p);
                out.push(p);
            }
            None => {}
        }
    }
    if !skipped.is_empty() {
        notes.push(format!("{} points skipped (see skipped)", skipped.len()));
    }
    Computed {
        points: out,
        per_point,
        skipped,
        notes,
    }
}

/// What `tailless prop map --json` says of a map computed (the CLI adds where it wrote
/// it): solver, propeller, diameter (m), density (kg/m³), counts, skipped points and
/// warnings.
pub fn report_json(
    c: &Computed,
    solver: &str,
    source: &str,
    diameter_m: f64,
    air: &Air,
    rpms: usize,
    warnings: &[String],
) -> serde_json::Value {
    let skipped: Vec<serde_json::Value> = c
        .skipped
        .iter()
        .map(|(v, r, why)| serde_json::json!({"airspeed_m_s": v, "rpm": r, "reason": why}))
        .collect();
    serde_json::json!({
        "solver": solver, "propeller": source,
        "diameter_m": diameter_m, "density_kg_m3": air.density_kg_m3,
        "points": c.points.len(), "rpms": rpms, "skipped": skipped,
        "warnings": warnings.iter().chain(&c.notes).collect::<Vec<_>>(),
    })
}

/// The grid: every RPM with every airspeed (m/s), or with every advance ratio J
/// (airspeed = J·n·D), RPM outer, airspeed ascending inner.
pub fn grid(
    rpms: &[f64],
    airspeeds: Option<&[f64]>,
    advance_ratios: Option<&[f64]>,
    diameter_m: f64,
) -> Vec<(f64, f64)> {
    let mut out = vec![];
    for &rpm in rpms {
        match (airspeeds, advance_ratios) {
            (Some(vs), _) => out.extend(vs.iter().map(|&v| (v, rpm))),
            (None, Some(js)) => out.extend(js.iter().map(|&j| (j * rpm / 60.0 * diameter_m, rpm))),
            (None, None) => {}
        }
    }
    out
}

/// What each element of the blade read, for the map's header: one line of the sections'
/// family, then per element its r/R, t/c, the sheets it read (t/c × weight) and the
/// Reynolds numbers it met over the map's points (from the speeds before induction).
/// Empty for a blade of one section.
pub fn sections_read(rotor: &Rotor, points: &[Performance], air: &Air) -> Vec<String> {
    let Some(s) = &rotor.sections else {
        return vec![];
    };
    let ladder: Vec<String> = s
        .family
        .polars
        .iter()
        .filter(|p| {
            (p.thickness, p.camber) == (s.family.polars[0].thickness, s.family.polars[0].camber)
        })
        .map(|p| format!("{:.0}", p.reynolds))
        .collect();
    let mut out = vec![format!(
        "sections: {} family, polars at Re {} per sheet; r/R, t/c, sheets read (t/c × weight), Re met",
        s.family.airfoil,
        ladder.join(" ")
    )];
    let g = &rotor.geometry;
    for (k, &(x, t, _)) in s.stations.iter().enumerate() {
        let c = g.at(x).0 * g.radius_m;
        let r = x * g.radius_m;
        let re = |p: &Performance| {
            let w = p
                .airspeed_m_s
                .hypot(p.rpm * std::f64::consts::PI / 30.0 * r);
            air.density_kg_m3 * w * c / air.viscosity_pa_s
        };
        let lo = points.iter().map(re).fold(f64::INFINITY, f64::min);
        let hi = points.iter().map(re).fold(0.0, f64::max);
        let sheets: Vec<String> = s
            .readings
            .get(k)
            .map(|r| {
                r.sheets
                    .iter()
                    .filter(|q| q.2 > 0.0)
                    .filter_map(|q| s.family.polars.get(q.0))
                    .zip(r.sheets.iter().filter(|q| q.2 > 0.0))
                    .map(|(p, q)| format!("{}×{:.2}", p.thickness, q.2))
                    .collect()
            })
            .unwrap_or_default();
        out.push(format!(
            "  {x:.3} {t:.3} {} Re {lo:.0}–{hi:.0}",
            sheets.join("+")
        ));
    }
    out
}

/// The map as CSV: header comments give the source, diameter and density so the file
/// can be read back without them, then `notes` (what the blade's sections read).
pub fn to_csv(
    points: &[Performance],
    source: &str,
    solver: &str,
    diameter_m: f64,
    air: &Air,
    notes: &[String],
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# tailless prop map: {source}; solver: {solver}");
    let _ = writeln!(s, "# diameter_m = {diameter_m}");
    let _ = writeln!(s, "# density_kg_m3 = {}", air.density_kg_m3);
    for n in notes {
        let _ = writeln!(s, "# {n}");
    }
    let _ = writeln!(
        s,
        "airspeed_m_s,rpm,thrust_n,torque_nm,power_w,ct,cp,j,efficiency"
    );
    for p in points {
        let _ = writeln!(
            s,
            "{:.6},{:.1},{:.6},{:.7},{:.5},{:.6},{:.6},{:.5},{:.5}",
            p.airspeed_m_s,
            p.rpm,
            p.thrust_n,
            p.torque_nm,
            p.power_w,
            p.ct,
            p.cp,
            p.j,
            p.efficiency
        );
    }
    s
}
