//! A propeller, its solver (native or XROTOR), and maps over airspeed × RPM: computed in
//! parallel (native) or in one XROTOR session, and written as the propeller-map CSV the
//! drive files read (`airspeed_m_s,rpm,thrust_n,torque_nm`, plus coefficients).

use super::bemt::{Air, Performance, Rotor};
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::PathBuf;
use tailless_drivers::xrotor::Xrotor;

/// Which program computes the points.
#[derive(Debug, Clone)]
pub enum Solver {
    Native,
    /// The real XROTOR, with the directory its files are kept in.
    Xrotor(Xrotor, PathBuf),
}

impl Solver {
    pub fn name(&self) -> &'static str {
        match self {
            Solver::Native => "native blade-element/vortex (QPROP formulation)",
            Solver::Xrotor(..) => "XROTOR",
        }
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

/// Computes `points` (airspeed m/s, RPM): native points in parallel with a progress bar
/// on a terminal, XROTOR points in one session.
pub fn compute(
    rotor: &Rotor,
    air: &Air,
    solver: &Solver,
    points: &[(f64, f64)],
    progress: bool,
) -> Result<Computed> {
    let mut notes = vec![];
    let (results, mut skipped): (Vec<Option<Performance>>, Vec<Skipped>) = match solver {
        Solver::Native => {
            let bar = if progress {
                ProgressBar::new(points.len() as u64).with_style(
                    ProgressStyle::with_template("{prefix} {bar:40} {pos}/{len} points {eta}")
                        .unwrap_or_else(|_| ProgressStyle::default_bar()),
                )
            } else {
                ProgressBar::hidden()
            };
            bar.set_prefix("propeller map");
            let r: Vec<Option<Performance>> = points
                .par_iter()
                .map(|&(v, rpm)| {
                    let p = rotor.point(v, rpm, air);
                    bar.inc(1);
                    Some(p)
                })
                .collect();
            bar.finish_and_clear();
            (r, vec![])
        }
        Solver::Xrotor(x, dir) => {
            let run = x.run(&rotor.geometry, &rotor.section, air, points, dir)?;
            notes.push(format!("XROTOR files kept in {}", run.work_dir.display()));
            if run.retried > 0 {
                notes.push(format!(
                    "{} points converged only on the retry session",
                    run.retried
                ));
            }
            (run.results, run.skipped)
        }
    };
    let mut out = vec![];
    let mut per_point = vec![None; points.len()];
    for ((p, &(v, rpm)), slot) in results.into_iter().zip(points).zip(&mut per_point) {
        match p {
            Some(p) if p.unsolved_elements > super::bemt::ELEMENTS / 2 => skipped.push((
                v,
                rpm,
                format!(
                    "{} of {} blade elements found no circulation balance",
                    p.unsolved_elements,
                    super::bemt::ELEMENTS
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
    Ok(Computed {
        points: out,
        per_point,
        skipped,
        notes,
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

/// The map as CSV: header comments give the source, diameter and density so the file
/// can be read back without them.
pub fn to_csv(
    points: &[Performance],
    source: &str,
    solver: &str,
    diameter_m: f64,
    air: &Air,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# tailless prop map: {source}; solver: {solver}");
    let _ = writeln!(s, "# diameter_m = {diameter_m}");
    let _ = writeln!(s, "# density_kg_m3 = {}", air.density_kg_m3);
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
