//! Stage 4b: polars of every control's section with the control deflected (Xfoil's
//! `GDES` `FLAP` at the aircraft file's hinge), over the deflections the trimmed sweep
//! needs (its elevon range, out to the next 5°), at every polar Reynolds number, in
//! parallel sessions and cached like the plain polars.

use super::{Dirs, POLAR_REYNOLDS, Progress, Tools, cached, hash};
use crate::polars::{request, run_polar};
use anyhow::Result;
use rayon::prelude::*;
use std::time::Duration;
use tailless_analyses::aero::tables::TrimPoint;
use tailless_design::definition::Aircraft;
use tailless_design::geometry::wing::ControlKind;
use tailless_drivers::avl::deck::selig;
use tailless_drivers::xfoil::{Flap, sweep_identity};
use tailless_formats::polar::Polar;

/// One trailing-edge control, where it is and its section's polars deflected.
#[derive(Debug, Clone)]
pub struct ControlPolars {
    pub name: &'static str,
    /// Spanwise extent (starboard y, m).
    pub y_m: (f64, f64),
    /// Hinge, chord fraction (1 − the control's chord ratio at its inboard end).
    pub hinge_x: f64,
    /// (deflection deg, its polars), rising in deflection; 0 is not among them (the plain
    /// section's polars are).
    pub deflected: Vec<(f64, Vec<Polar>)>,
}

/// The deflections (deg, 5° apart, no 0) that bracket the trimmed sweep's elevon angles.
pub fn deflections(trimmed: &[TrimPoint]) -> Vec<f64> {
    let (lo, hi) = trimmed.iter().fold((0.0f64, 0.0f64), |(a, b), t| {
        (a.min(t.elevon_deg), b.max(t.elevon_deg))
    });
    // ±20°: past it a plain flap's flow is separated and Xfoil's answers (when it gives
    // any) are not a polar.
    let lo = ((lo / 5.0).floor() as i32).max(-4);
    let hi = ((hi / 5.0).ceil() as i32).min(4);
    (lo..=hi)
        .filter(|&k| k != 0)
        .map(|k| 5.0 * k as f64)
        .collect()
}

/// Xfoil sessions started, taken from the cache, and the notes of skipped points.
#[derive(Debug, Default)]
pub struct Runs {
    pub runs: usize,
    pub hits: usize,
    pub notes: Vec<String>,
}

pub fn control_polars(
    ac: &Aircraft,
    trimmed: &[TrimPoint],
    tools: &Tools,
    timeout: Duration,
    dirs: &Dirs,
    progress: &Progress,
) -> Result<(Vec<ControlPolars>, Runs)> {
    let angles = deflections(trimmed);
    let mut controls = vec![];
    for (si, s) in ac.wing.sections.iter().enumerate() {
        let width = s.tip_le[1] - s.root_le[1];
        for c in &s.controls {
            if c.kind == ControlKind::Slat {
                continue;
            }
            let name = match c.kind {
                ControlKind::Elevon => "elevon",
                ControlKind::Aileron => "aileron",
                _ => "flap",
            };
            let y = (
                s.root_le[1] + c.span_start * width,
                s.root_le[1] + c.span_end * width,
            );
            controls.push((si, name, y, 1.0 - c.root_chord_ratio));
        }
    }
    let bl = ac.boundary_layer;
    let jobs: Vec<(usize, f64, f64)> = (0..controls.len())
        .flat_map(|c| {
            let angles = angles.clone();
            angles
                .into_iter()
                .flat_map(move |d| POLAR_REYNOLDS.iter().map(move |&re| (c, d, re)))
        })
        .collect();
    let bar = progress.runs(jobs.len(), "  Xfoil {bar:30} {pos}/{len} deflected polars");
    type Job = (usize, f64, Polar, Vec<f64>, bool);
    let results: Vec<(usize, f64, f64, Result<Job>)> = jobs
        .par_iter()
        .map(|&(c, d, re)| {
            let (si, name, _, hinge) = controls[c];
            let text = selig(&ac.wing.sections[si].root_airfoil);
            // A flap down lifts the whole polar: its α start as far below the plain one's
            // −4° as it is deflected, so the trims' low cl stay on it; a flap up, its top
            // later.
            let (a0, a1) = (-4.0 - d.max(0.0), 18.0 + 0.5 * (-d).max(0.0));
            let alphas: Vec<f64> = (0..)
                .map(|k| a0 + 0.5 * k as f64)
                .take_while(|a| *a <= a1 + 1e-9)
                .collect();
            let setting = format!(
                "n{} xtr{} {} flap{hinge}:{d} a{a0}..{a1}:0.5 {}",
                bl.ncrit,
                bl.xtr_top,
                bl.xtr_bottom,
                sweep_identity()
            );
            let key = format!("xfoil-{}", hash(&[&text, &re.to_string(), &setting]));
            let mut h = 0;
            let run = cached(&dirs.cache, &key, &mut h, || {
                // A plain session takes seconds; a deflected one that has not ended in a
                // minute is stuck (a flap's separated flow at low Re), and is skipped.
                let flap = Flap {
                    hinge_x: hinge,
                    deflection_deg: d,
                };
                let r = run_polar(
                    tools,
                    timeout.min(Duration::from_secs(60)),
                    &dirs
                        .work
                        .join(format!("xfoil/{si}-{name}{d:+.0}-re{re:.0}")),
                    &text,
                    &request(re, &bl, Some(flap), &alphas),
                )?;
                Ok((r.polar, r.skipped_alphas_deg))
            });
            bar.inc(1);
            let job = run.map(|(polar, skipped): (Polar, Vec<f64>)| (c, d, polar, skipped, h > 0));
            (c, d, re, job)
        })
        .collect();
    bar.finish_and_clear();
    let mut out: Vec<ControlPolars> = controls
        .iter()
        .map(|&(_, name, y, hinge)| ControlPolars {
            name,
            y_m: y,
            hinge_x: hinge,
            deflected: angles.iter().map(|&d| (d, vec![])).collect(),
        })
        .collect();
    let mut runs = Runs {
        runs: jobs.len(),
        hits: 0,
        notes: vec![],
    };
    for (c, d, re, r) in results {
        // A deflected session that fails or times out is a point skipped, not the run
        // lost: the strips there read the nearest deflection that has polars.
        let (c, d, polar, skipped, hit) = match r {
            Ok(j) => j,
            Err(e) => {
                runs.notes.push(format!(
                    "Xfoil {} {d:+.0}° at Re {re:.0}: no polar ({e}); skipped",
                    out[c].name
                ));
                continue;
            }
        };
        runs.hits += usize::from(hit);
        if !skipped.is_empty() {
            runs.notes.push(format!(
                "Xfoil {} {d:+.0}° at Re {:.0}: {} α not converged, skipped",
                out[c].name,
                polar.reynolds,
                skipped.len()
            ));
        }
        if let Some(slot) = out[c].deflected.iter_mut().find(|x| x.0 == d) {
            slot.1.push(polar);
        }
    }
    Ok((out, runs))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deflections_bracket_the_trims_in_five_degree_steps() {
        let at = |e: f64| TrimPoint {
            cl: 0.5,
            alpha_deg: 0.0,
            elevon_deg: e,
            cdi: 0.0,
            cm: 0.0,
            max_strip_cl: 0.5,
            strips: vec![],
        };
        assert_eq!(
            deflections(&[at(5.2), at(-10.1)]),
            vec![-15.0, -10.0, -5.0, 5.0, 10.0]
        );
        assert_eq!(deflections(&[at(0.0)]), Vec::<f64>::new());
        assert_eq!(deflections(&[at(-45.0)]).first(), Some(&-20.0));
    }
}
