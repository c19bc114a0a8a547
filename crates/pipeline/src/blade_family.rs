//! A blade-section family from Xfoil: the airfoil re-proportioned to each sheet's
//! thickness and camber, a polar at each Reynolds number (in parallel, each from the
//! cache when it was run before), and the section model fitted to each. A polar Xfoil
//! could not give, or whose drag has no minimum to fit, is left out and reported: the
//! sheet's neighbours then span it.

use crate::cache::{cached, hash};
use crate::polars::run_polar;
use crate::{Dirs, Tools};
use anyhow::Result;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tailless_analyses::propeller::polar;
use tailless_design::blade::family::{Family, FamilyPolar};
use tailless_design::geometry::airfoil::Airfoil;
use tailless_drivers::avl::deck::selig;
use tailless_drivers::xfoil::{PolarRequest, sweep_identity};
use tailless_formats::polar::Polar;

/// α of every polar, degrees; the sweep stops 2° past the first stall. From −3°: the fit
/// wants −2° up, and the thin cambered sheets' lower surfaces separate at the leading
/// edge below that, where Xfoil can spin without an answer.
fn alphas() -> Vec<f64> {
    (0..=42).map(|k| -3.0 + 0.5 * k as f64).collect()
}

/// What was made, and what was left out.
#[derive(Debug)]
pub struct Made {
    pub family: Family,
    /// One line per polar left out: sheet, Reynolds number and why.
    pub skipped: Vec<String>,
    pub runs: usize,
    pub hits: usize,
    /// Xfoil's banner and path, from the runs (cached ones keep theirs).
    pub programs: Vec<String>,
}

/// Every sheet (t/c, camber) at every Reynolds number.
pub fn make(
    airfoil: &Airfoil,
    sheets: &[(f64, f64)],
    reynolds: &[f64],
    ncrit: f64,
    tools: &Tools,
    dirs: &Dirs,
    show_progress: bool,
) -> Result<Made> {
    let timeout = std::time::Duration::from_secs_f64(tools.timeout_s);
    let foils: Vec<String> = sheets
        .iter()
        .map(|&(t, c)| selig(&airfoil.reproportioned(t, c)))
        .collect();
    // Lowest Reynolds numbers first: they take longest.
    let mut jobs: Vec<(usize, f64)> = reynolds
        .iter()
        .flat_map(|&re| (0..sheets.len()).map(move |i| (i, re)))
        .collect();
    jobs.sort_by(|a, b| a.1.total_cmp(&b.1));
    let setting = format!("family n{ncrit} a-3..18:0.5 stall+2 {}", sweep_identity());
    let bar = ProgressBar::new(jobs.len() as u64).with_style(
        ProgressStyle::with_template("  Xfoil {bar:30} {pos}/{len} section polars")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    if !show_progress {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    type Job = Result<(Polar, String, bool)>;
    let results: Vec<Job> = crate::queue::in_order(&jobs, |&(i, re)| {
        let key = format!("xfoil-{}", hash(&[&foils[i], &re.to_string(), &setting]));
        let mut h = 0;
        let r: Result<(Polar, String)> = cached(&dirs.cache, &key, &mut h, || {
            let run = run_polar(
                tools,
                timeout,
                &dirs.work.join(format!("xfoil/sheet{i}-re{re:.0}")),
                &foils[i],
                &PolarRequest {
                    reynolds: re,
                    mach: 0.0,
                    ncrit,
                    xtr_top: 1.0,
                    xtr_bottom: 1.0,
                    flap: None,
                    alphas_deg: alphas(),
                    past_stall_deg: Some(2.0),
                    coarse_every: None,
                },
            )?;
            Ok((run.polar, run.program))
        });
        bar.inc(1);
        r.map(|(p, prog)| (p, prog, h > 0))
    });
    bar.finish_and_clear();
    let mut skipped = vec![];
    let mut programs: Vec<String> = vec![];
    let mut hits = 0;
    let mut fitted: Vec<FamilyPolar> = vec![];
    for (&(i, re), r) in jobs.iter().zip(results) {
        let (t, c) = sheets[i];
        let at = format!("t/c {t}, camber {c}, Re {re:.0}");
        match r {
            Err(e) => skipped.push(format!("{at}: Xfoil gave no polar ({e:#})")),
            Ok((p, prog, hit)) => {
                hits += usize::from(hit);
                if !programs.contains(&prog) {
                    programs.push(prog);
                }
                let mut points: Vec<(f64, f64, f64)> = p
                    .rows
                    .iter()
                    .map(|r| (r.0.to_radians(), r.1, r.2))
                    .filter(|q| q.2 > 0.0 && q.2 < 2.0 && q.1.abs() < 5.0)
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                points.dedup_by(|b, a| b.0 <= a.0);
                match polar::fit(std::slice::from_ref(&p)) {
                    Ok(f) => fitted.push(FamilyPolar::new(t, c, re, f.section, points)),
                    Err(e) => skipped.push(format!("{at}: not fitted ({e:#})")),
                }
            }
        }
    }
    fitted.sort_by(|a, b| {
        (a.thickness, a.camber, a.reynolds)
            .partial_cmp(&(b.thickness, b.camber, b.reynolds))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    local_reynolds_exponents(&mut fitted);
    Ok(Made {
        family: Family {
            airfoil: airfoil.name.clone(),
            polars: fitted,
        },
        skipped,
        runs: jobs.len(),
        hits,
        programs,
    })
}

/// Each polar's REexp from its sheet's neighbours (the slope of ln CDmin on ln Re to the
/// next polar; the last one's to the one before), so drag read beyond the sheet's ends
/// goes on as the sheet's own last step did. A single polar keeps the fit's.
fn local_reynolds_exponents(polars: &mut [FamilyPolar]) {
    let n = polars.len();
    for k in 0..n {
        let same =
            |a: &FamilyPolar, b: &FamilyPolar| (a.thickness, a.camber) == (b.thickness, b.camber);
        let pair = if k + 1 < n && same(&polars[k], &polars[k + 1]) {
            Some((k, k + 1))
        } else if k > 0 && same(&polars[k - 1], &polars[k]) {
            Some((k - 1, k))
        } else {
            None
        };
        if let Some((a, b)) = pair {
            let (pa, pb) = (&polars[a], &polars[b]);
            let slope =
                (pb.section.cd_min / pa.section.cd_min).ln() / (pb.reynolds / pa.reynolds).ln();
            // A rising drag with Reynolds number is a laminar bubble's quirk between two
            // polars, not a trend to carry past the sheet's end.
            polars[k].section.re_exp = slope.min(0.0);
        }
    }
}
