//! The fits of MODELS §8 on an airfoil polar from Xfoil (its file format is in
//! `tailless-formats`): clmax, a linear lift fit over α ∈ [−2°, 8°], a quadratic drag
//! polar, and the points of best cl/cd and cl^1.5/cd.

use anyhow::{Result, anyhow, bail};
use serde::Serialize;
use tailless_formats::polar::{Polar, Row};

/// The fits of MODELS §8 on one polar.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fits {
    pub reynolds: f64,
    pub cl_max: f64,
    pub alpha_cl_max_deg: f64,
    /// `cl = lift_slope_per_deg·α + cl_at_zero_alpha` over α ∈ [−2°, 8°].
    pub lift_slope_per_deg: f64,
    pub cl_at_zero_alpha: f64,
    /// `cd = cd0 + k1·cl + k2·cl²` over the same points.
    pub cd0: f64,
    pub k1: f64,
    pub k2: f64,
    /// (α°, cl, cd, cl/cd) of the best glide ratio.
    pub best_cl_cd: (f64, f64, f64, f64),
    /// (α°, cl, cd, cl^1.5/cd) of the best endurance parameter.
    pub best_cl15_cd: (f64, f64, f64, f64),
}

/// The fits of §8 on a polar; needs 4 or more points within α −2°…8°.
pub fn fits(p: &Polar) -> Result<Fits> {
    {
        let pts: Vec<_> = p
            .rows
            .iter()
            .filter(|r| (-2.0..=8.0).contains(&r.0))
            .collect();
        if pts.len() < 4 {
            bail!(
                "polar at Re {:.0}: {} points within α −2°…8°; the fits need 4",
                p.reynolds,
                pts.len()
            );
        }
        let lift: Vec<(f64, f64)> = pts.iter().map(|r| (r.0, r.1)).collect();
        let (slope, cl_at_zero_alpha, _) = tailless_lsq::line(&lift, 0.0)
            .ok_or_else(|| anyhow!("polar at Re {:.0}: no α spread to fit", p.reynolds))?;
        let drag: Vec<(f64, f64)> = pts.iter().map(|r| (r.1, r.2)).collect();
        let c = tailless_lsq::quadratic(&drag)
            .ok_or_else(|| anyhow!("polar at Re {:.0}: drag fit is singular", p.reynolds))?;
        let max_by = |f: &dyn Fn(&Row) -> f64| {
            p.rows
                .iter()
                .filter(|r| r.2 > 0.0 && r.1 > 0.0)
                .map(|r| (r.0, r.1, r.2, f(r)))
                .fold((f64::NAN, f64::NAN, f64::NAN, f64::NEG_INFINITY), |b, x| {
                    if x.3 > b.3 { x } else { b }
                })
        };
        let top = p.rows.iter().fold((f64::NAN, f64::NEG_INFINITY), |b, r| {
            if r.1 > b.1 { (r.0, r.1) } else { b }
        });
        Ok(Fits {
            reynolds: p.reynolds,
            cl_max: top.1,
            alpha_cl_max_deg: top.0,
            lift_slope_per_deg: slope,
            cl_at_zero_alpha,
            cd0: c[0],
            k1: c[1],
            k2: c[2],
            best_cl_cd: max_by(&|r| r.1 / r.2),
            best_cl15_cd: max_by(&|r| r.1.powf(1.5) / r.2),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tailless_formats::polar::parse_pacc;

    const CLARKY: &str =
        include_str!("../../../../host-cli/tests/fixtures/xfoil/clarky_re200k.pol");

    #[test]
    fn fits_of_the_clark_y_fixture() {
        let f = fits(&parse_pacc(CLARKY, "x").unwrap()).unwrap();
        // Rows by hand: clmax 1.3968 at 12.5°; cl 0.1742 at −2° to 1.1919 at 8°.
        assert_eq!((f.cl_max, f.alpha_cl_max_deg), (1.3968, 12.5));
        assert!((f.lift_slope_per_deg - 0.1018).abs() < 0.003, "{f:?}");
        assert!(f.k2 > 0.0 && f.cd0 > 0.005 && f.cd0 < 0.02, "{f:?}");
        // Best cl/cd among the rows: 1.1919/0.01727 = 69.0 at 8°? The table decides:
        let best = parse_pacc(CLARKY, "x")
            .unwrap()
            .rows
            .iter()
            .map(|r| r.1 / r.2)
            .fold(0.0, f64::max);
        assert_eq!(f.best_cl_cd.3, best);
        assert!(
            f.best_cl15_cd.1 > f.best_cl_cd.1 - 1e-12,
            "endurance at higher cl"
        );
    }
}
