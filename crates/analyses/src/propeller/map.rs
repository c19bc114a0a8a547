//! A propeller's map computed by its solver: native points in parallel, XROTOR's in one
//! session; the grid, the rule for skipped points and the CSV are `tailless_rotor::map`'s.

use tailless_rotor::bemt::Rotor;

use tailless_design::blade::Air;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::PathBuf;
use tailless_design::blade::Performance;
use tailless_drivers::xrotor::Xrotor;
use tailless_rotor::map;
use tailless_rotor::map::{Computed, NATIVE_SOLVER, Skipped};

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
            Solver::Native => NATIVE_SOLVER,
            Solver::Xrotor(..) => "XROTOR",
        }
    }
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
    let (results, skipped): (Vec<Option<Performance>>, Vec<Skipped>) = match solver {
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
    Ok(map::collect(results, points, skipped, notes))
}
