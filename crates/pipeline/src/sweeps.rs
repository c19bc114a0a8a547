//! Stage 4: one AVL (or optvl) session for the stick-fixed sweep, the trimmed sweep and a
//! trimmed stability case; the induced polar from the stick-fixed one.

use super::{Dirs, Geometry, cached, hash};
use anyhow::{Result, anyhow, bail};
use serde::Serialize;
use tailless_analyses::aero::tables::{TrimPoint, induced_polar};
use tailless_drivers::avl::deck::Lattice;
use tailless_drivers::avl::{self, AvlSession, Case, Solution};

/// What the AVL stage found.
#[derive(Debug)]
pub struct Sweeps {
    /// The stick-fixed sweep, α −4° to 20°.
    pub stick: Vec<Solution>,
    /// The trimmed sweep within the elevon's ±25°, in CL order.
    pub trimmed: Vec<TrimPoint>,
    /// The trimmed case at the loiter CL, with derivatives and modes.
    pub stability: Solution,
    /// (c0, k1, k2) of the stick-fixed induced polar.
    pub induced: (f64, f64, f64),
    /// Cases AVL did not solve, and why.
    pub skipped_cases: Vec<String>,
    /// Which AVL, version and precision.
    pub backend: String,
    pub hits: usize,
}

/// How finely AVL sees the wing and the sweeps: the lattice, the stick-fixed α step and
/// the trimmed CL step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Resolution {
    pub lattice: Lattice,
    /// Stick-fixed sweep step, deg, over −4° … 20°.
    pub alpha_step_deg: f64,
    /// Trimmed sweep step in CL, from one step up to 1.30.
    pub cl_step: f64,
}

impl Resolution {
    /// `tailless tables`'s: 12 × 26, 1°, 0.05 (25 + 26 cases).
    pub const TABLES: Resolution = Resolution {
        lattice: Lattice::TABLES,
        alpha_step_deg: 1.0,
        cl_step: 0.05,
    };

    pub fn check(&self) -> Result<()> {
        self.lattice.check().map_err(|e| anyhow!(e))?;
        if !(0.25..=4.0).contains(&self.alpha_step_deg) {
            bail!("AVL α step {} deg outside 0.25..4", self.alpha_step_deg);
        }
        if !(0.01..=0.2).contains(&self.cl_step) {
            bail!("AVL CL step {} outside 0.01..0.2", self.cl_step);
        }
        Ok(())
    }

    /// Trimmed CLs asked for: one step to 1.30.
    fn trim_cls(&self) -> Vec<f64> {
        let n = (1.30 / self.cl_step + 1e-9).floor() as usize;
        (1..=n).map(|k| self.cl_step * k as f64).collect()
    }
}

fn cases(g: &Geometry, r: &Resolution) -> Vec<Case> {
    let rho = g.reference.density;
    let v_ref = 20.0;
    // Stick fixed to 20°: far enough that the fallback stall is found on nose-heavy wings
    // whose elevon cannot trim to stall.
    let n_alpha = (24.0 / r.alpha_step_deg + 1e-9).floor() as usize;
    let mut cases: Vec<Case> = (0..=n_alpha)
        .map(|k| {
            let al = -4.0 + r.alpha_step_deg * k as f64;
            Case::alpha(&format!("alpha {al}"), v_ref, rho, al)
        })
        .collect();
    let speed = |cl: f64| (2.0 * g.weight_n / (rho * g.area_m2 * cl)).sqrt();
    for cl in r.trim_cls() {
        cases.push(Case::trim(
            &format!("trim CL {cl:.2}"),
            speed(cl),
            rho,
            cl,
            false,
        ));
    }
    let cl_loiter = 0.4;
    cases.push(Case::trim(
        "stability",
        speed(cl_loiter),
        rho,
        cl_loiter,
        true,
    ));
    cases
}

pub fn avl_sweeps(
    avl: &mut AvlSession,
    resolution: &Resolution,
    g: &Geometry,
    dirs: &Dirs,
) -> Result<Sweeps> {
    let cases = cases(g, resolution);
    let avl_dir = dirs.work.join("avl");
    // Which AVL (and its version and settings) is part of the key: one backend's results
    // are never another's.
    let input = &g.prep.input;
    let identity = avl.identity(&avl_dir, input)?;
    // The airfoils in file-name order, as the key has always taken them.
    let mut airfoils: Vec<&(String, String)> = input.deck.airfoils.iter().collect();
    airfoils.sort_by(|a, b| a.0.cmp(&b.0));
    let airfoils: String = airfoils.iter().map(|(_, text)| text.as_str()).collect();
    let key = format!(
        "avl-{}",
        hash(&[
            avl::BRIDGE,
            &identity.key(),
            &input.deck.avl,
            input.mass.as_deref().unwrap_or_default(),
            &serde_json::to_string(&cases)?,
            &airfoils
        ])
    );
    let mut hits = 0;
    let (backend, solutions): (String, Vec<Result<Solution, String>>) =
        cached(&dirs.cache, &key, &mut hits, || {
            let batch = avl.run(&avl_dir, input, &cases)?;
            Ok((
                format!("{} (precision: {})", batch.backend, batch.precision),
                batch.results,
            ))
        })?;
    let mut skipped_cases = vec![];
    let mut stick = vec![];
    let mut trimmed = vec![];
    let mut stability = None;
    for (c, r) in cases.iter().zip(&solutions) {
        match r {
            Err(e) => skipped_cases.push(format!("{}: {e}", c.name)),
            Ok(s) if c.kind == "alpha" => stick.push(s.clone()),
            Ok(s) if c.name == "stability" => stability = Some(s.clone()),
            Ok(s) => trimmed.push(TrimPoint::of(s)),
        }
    }
    let stability = stability.ok_or_else(|| {
        let why = cases
            .iter()
            .zip(&solutions)
            .find(|(c, _)| c.name == "stability")
            .and_then(|(_, r)| r.as_ref().err())
            .map_or("no result", String::as_str);
        anyhow!("AVL: the trimmed stability case failed: {why}")
    })?;
    let induced = induced_polar(&stick.iter().map(|s| (s.cl, s.cdi)).collect::<Vec<_>>())?;
    // Trim beyond what the elevon can do is not flight: keep a monotone CL run.
    trimmed.retain(|t| t.elevon_deg.abs() < 25.0);
    trimmed.sort_by(|x, y| x.cl.total_cmp(&y.cl));
    if trimmed.len() < 4 {
        bail!(
            "AVL trimmed only {} of {} CL values",
            trimmed.len(),
            resolution.trim_cls().len()
        );
    }
    Ok(Sweeps {
        stick,
        trimmed,
        stability,
        induced,
        skipped_cases,
        backend,
        hits,
    })
}
