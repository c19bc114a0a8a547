//! Stage 2: Xfoil polars of every distinct section airfoil at every Reynolds number, in
//! parallel, their fits (MODELS §8) and the section clmax curve.

use super::{Dirs, POLAR_REYNOLDS, PolarExtent, Progress, Tools, cached, hash};
use anyhow::Result;
use serde_json::json;
use std::time::Duration;
use tailless_analyses::aero::polar::{Fits, fits};
use tailless_analyses::aero::tables::ClmaxCurve;
use tailless_design::definition::Aircraft;
use tailless_design::definition::BoundaryLayer;
use tailless_drivers::avl::deck::selig;
use tailless_drivers::xfoil::{Flap, PolarRequest, PolarRun, Xfoil, sweep_identity};
use tailless_formats::polar::Polar;

/// What the Xfoil stage found.
#[derive(Debug)]
pub struct SectionPolars {
    /// Each distinct root airfoil: its name and its Selig-format text.
    pub foils: Vec<(String, String)>,
    /// (airfoil index, polar), every one Xfoil gave.
    pub polars: Vec<(usize, Polar)>,
    pub clmax: ClmaxCurve,
    /// One JSON object per polar: airfoil, Reynolds number, fits, points, skipped α.
    pub summaries: Vec<serde_json::Value>,
    pub notes: Vec<String>,
    /// Which Xfoil made them.
    pub xfoil_tools: Vec<String>,
    pub hits: usize,
    pub runs: usize,
}

impl SectionPolars {
    pub fn root_airfoil(&self) -> String {
        self.foils.first().map_or_else(String::new, |f| f.0.clone())
    }

    pub fn root_polars(&self) -> Vec<Polar> {
        self.polars
            .iter()
            .filter(|(i, _)| *i == 0)
            .map(|(_, p)| p.clone())
            .collect()
    }
}

/// The request for one polar at `re` with the aircraft's boundary layer, every α of
/// `alphas` asked.
pub(crate) fn request(
    re: f64,
    bl: &BoundaryLayer,
    flap: Option<Flap>,
    alphas: &[f64],
) -> PolarRequest {
    PolarRequest {
        reynolds: re,
        mach: 0.0,
        ncrit: bl.ncrit,
        xtr_top: bl.xtr_top,
        xtr_bottom: bl.xtr_bottom,
        flap,
        alphas_deg: alphas.to_vec(),
        past_stall_deg: None,
        coarse_every: None,
    }
}

/// One Xfoil polar of the Selig-format `text` in `dir`. Xfoil is found only here, when a
/// run is needed: a warm cache needs none.
pub(crate) fn run_polar(
    tools: &Tools,
    timeout: Duration,
    dir: &std::path::Path,
    text: &str,
    req: &PolarRequest,
) -> Result<PolarRun> {
    let x = Xfoil::find(tools.xfoil.clone(), timeout)?;
    std::fs::create_dir_all(dir)?;
    let foil = dir.join("input.dat");
    std::fs::write(&foil, text)?;
    x.polar(&foil, req, dir)
}

/// One Xfoil job's outcome: airfoil index, Reynolds number, polar, skipped α, from cache,
/// and which Xfoil made it.
type PolarJob = (usize, f64, Polar, Vec<f64>, bool, String);

/// Degrees past the first stall a [`PolarExtent::ToStall`] sweep goes on: at Re 3.4e5
/// the MH 78's cl dips 1.5 % below its peak for a degree and comes back within 0.2 %
/// of it before it falls for good.
const PAST_STALL_DEG: f64 = 2.0;

/// Below the stall a [`PolarExtent::ToStall`] sweep goes up every 2° (every 4th α) first
/// (see [`PolarRequest::coarse_every`]).
const COARSE_EVERY: usize = 4;

/// Every polar of every section airfoil, from the cache or Xfoil. `checked` is sent
/// once Xfoil is known to be there, or not needed (every polar cached); it is dropped
/// unsent if Xfoil is needed and cannot be started, so a caller waiting on it learns at
/// once.
pub fn section_polars(
    ac: &Aircraft,
    extent: PolarExtent,
    tools: &Tools,
    timeout: Duration,
    dirs: &Dirs,
    progress: &Progress,
    checked: std::sync::mpsc::Sender<()>,
) -> Result<SectionPolars> {
    let mut foils: Vec<(String, String)> = vec![];
    for s in &ac.wing.sections {
        let text = selig(&s.root_airfoil);
        if !foils.iter().any(|f| f.1 == text) {
            foils.push((s.root_airfoil.name.clone(), text));
        }
    }
    let (alphas, past_stall, coarse, extent_key): (Vec<f64>, _, _, _) = match extent {
        PolarExtent::Whole => (
            (0..=44).map(|k| -4.0 + 0.5 * k as f64).collect(),
            None,
            None,
            "a-4..18:0.5".to_string(),
        ),
        PolarExtent::ToStall => (
            (0..=36).map(|k| 0.5 * k as f64).collect(),
            Some(PAST_STALL_DEG),
            Some(COARSE_EVERY),
            format!("a0..18:0.5 stall+{PAST_STALL_DEG} coarse{COARSE_EVERY}"),
        ),
    };
    // Reynolds number first: the lowest take the longest (non-converging points near
    // stall), so they are started first and the fast ones fill in after.
    let jobs: Vec<(usize, f64)> = POLAR_REYNOLDS
        .iter()
        .flat_map(|&re| (0..foils.len()).map(move |i| (i, re)))
        .collect();
    let bl = &ac.boundary_layer;
    let setting = format!(
        "n{} xtr{} {} {extent_key} {}",
        bl.ncrit,
        bl.xtr_top,
        bl.xtr_bottom,
        sweep_identity()
    );
    let key_of =
        |i: usize, re: f64| format!("xfoil-{}", hash(&[&foils[i].1, &re.to_string(), &setting]));
    if jobs
        .iter()
        .any(|&(i, re)| !crate::cache::is_cached(&dirs.cache, &key_of(i, re)))
    {
        Xfoil::find(tools.xfoil.clone(), timeout)?;
    }
    let _ = checked.send(());
    let runs_bar = progress.runs(jobs.len(), "  Xfoil {bar:30} {pos}/{len} polars");
    let results: Vec<Result<PolarJob>> = crate::queue::in_order(&jobs, |&(i, re)| {
        let key = key_of(i, re);
        let mut h = 0;
        // The tool's identity travels with its cached result, for the provenance.
        let (polar, skipped, tool): (Polar, Vec<f64>, String) =
            cached(&dirs.cache, &key, &mut h, || {
                let r = run_polar(
                    tools,
                    timeout,
                    &dirs.work.join(format!("xfoil/{}-re{re:.0}", i)),
                    &foils[i].1,
                    &PolarRequest {
                        past_stall_deg: past_stall,
                        coarse_every: coarse,
                        ..request(re, bl, None, &alphas)
                    },
                )?;
                Ok((r.polar, r.skipped_alphas_deg, r.program))
            })?;
        runs_bar.inc(1);
        Ok((i, re, polar, skipped, h > 0, tool))
    });
    runs_bar.finish_and_clear();
    let mut xfoil_tools: Vec<String> = vec![];
    let mut summaries: Vec<serde_json::Value> = vec![];
    let mut per_re: Vec<(f64, Vec<Option<Fits>>)> = POLAR_REYNOLDS
        .iter()
        .map(|&re| (re, vec![None; foils.len()]))
        .collect();
    let mut polars = vec![];
    let mut notes = vec![];
    let mut hits = 0;
    for r in results {
        let (i, re, polar, skipped, hit, tool) = r?;
        if !xfoil_tools.contains(&tool) {
            xfoil_tools.push(tool);
        }
        hits += usize::from(hit);
        if !skipped.is_empty() {
            notes.push(format!(
                "Xfoil {} at Re {re:.0}: {} α not converged, skipped",
                foils[i].0,
                skipped.len()
            ));
        }
        let fitted = fits(&polar).ok();
        if let Some(slot) = per_re.iter_mut().find(|p| p.0 == re) {
            slot.1[i] = fitted;
        }
        summaries.push(json!({
            "airfoil": foils[i].0, "reynolds": re, "fits": fitted,
            "points": polar.rows.len(), "skipped_alpha_deg": skipped,
        }));
        polars.push((i, polar));
    }
    summaries.sort_by(|x, y| {
        (x["airfoil"].as_str(), x["reynolds"].as_f64())
            .partial_cmp(&(y["airfoil"].as_str(), y["reynolds"].as_f64()))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let clmax = ClmaxCurve::from_fits(&per_re);
    for re in &clmax.failed {
        notes.push(format!(
            "Xfoil gave no clmax at Re {re:.0}: 1.0 used there (MODELS §8)"
        ));
    }
    Ok(SectionPolars {
        runs: jobs.len(),
        foils,
        polars,
        clmax,
        summaries,
        notes,
        xfoil_tools,
        hits,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The MH 78 polar at `re` every 0.5° from `from`°, whole or to the stall.
    fn polar(dir: &std::path::Path, re: f64, from: f64, to_stall: bool) -> PolarRun {
        let root =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tables/itu-tailless");
        let text = std::fs::read_to_string(root.join("mh78.dat")).unwrap();
        let bl = BoundaryLayer {
            ncrit: 9.0,
            xtr_top: 1.0,
            xtr_bottom: 1.0,
        };
        let steps = ((18.0 - from) / 0.5) as usize;
        let alphas: Vec<f64> = (0..=steps).map(|k| from + 0.5 * k as f64).collect();
        let req = PolarRequest {
            past_stall_deg: to_stall.then_some(PAST_STALL_DEG),
            coarse_every: to_stall.then_some(COARSE_EVERY),
            ..request(re, &bl, None, &alphas)
        };
        let tools = Tools {
            xfoil: None,
            avl: None,
            python: None,
            timeout_s: 120.0,
        };
        let tag = if to_stall { "to-stall" } else { "whole" };
        run_polar(
            &tools,
            Duration::from_secs(120),
            &dir.join(format!("{tag}-{re}")),
            &text,
            &req,
        )
        .unwrap()
    }

    /// With real Xfoil: the sweep to the stall finds the whole sweep's clmax on MH 78 at
    /// Re 1e5 (an abrupt stall at 6°) and 5e5 (a gradual one at 16.5°, between the 2°
    /// steps, after a 2° step that fails at 10°), every point it gives is the whole
    /// sweep's to the printed digits, and it costs far fewer Newton iterations. A sweep
    /// in 2° steps alone would miss 16.5°; one stopped at the first failure, 10°.
    #[test]
    fn the_sweep_to_the_stall_finds_the_whole_sweeps_clmax() {
        if tailless_drivers::on_path("xfoil").is_none() {
            assert!(
                std::env::var_os("TAILLESS_REQUIRE_TOOLS").is_none(),
                "xfoil is required (TAILLESS_REQUIRE_TOOLS) but not on PATH"
            );
            eprintln!("xfoil not on PATH: test skipped");
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        for (re, clmax, at) in [(1e5, 0.7706, 6.0), (5e5, 1.4747, 16.5)] {
            let whole = polar(dir.path(), re, -4.0, false);
            let to_stall = polar(dir.path(), re, 0.0, true);
            let top = |p: &PolarRun| {
                p.polar.rows.iter().fold(
                    (0.0, f64::MIN),
                    |b, r| if r.1 > b.1 { (r.0, r.1) } else { b },
                )
            };
            assert_eq!(top(&whole), (at, clmax), "Re {re}: the whole sweep's clmax");
            assert_eq!(top(&to_stall), (at, clmax), "Re {re}");
            for r in &to_stall.polar.rows {
                assert!(
                    whole.polar.rows.contains(r),
                    "Re {re}: {r:?} is not the whole sweep's row there"
                );
            }
            assert!(
                (to_stall.iterations as f64) < 0.75 * whole.iterations as f64,
                "Re {re}: {} iterations to the stall against {} whole",
                to_stall.iterations,
                whole.iterations
            );
        }
    }
}
