//! Blade sections from Xfoil: read PACC polar files and fit the section model of
//! MODELS §3 (52)(53) to them, the way the thesis estimated its Clark Y constants
//! (A.3.2) but automatically and for any airfoil.
//!
//! Lift: a straight line through α ∈ [−2°, 8°] (the thesis's interval). Drag: the
//! quadratic `cd = CDmin + CD2·(cl − CLCDmin)²` through the same points. CLmax is the
//! polar's largest cl; CLmin its smallest if the polar reaches negative stall, else the
//! Table 15 value. With polars at two or more Reynolds numbers, REexp is the slope of
//! ln CDmin against ln Re; with one, Table 15's.

use crate::aero::polar::fits;
use anyhow::{Result, bail};
use serde::Serialize;
use tailless_design::blade::section::SectionModel;
use tailless_formats::polar::Polar;

/// How well the fitted section reproduces its polars.
#[derive(Debug, Clone, Serialize)]
pub struct PolarFit {
    pub section: SectionModel,
    /// Over the fitted α range: rms error of cl and rms relative error of cd.
    pub cl_rms: f64,
    pub cd_rms_rel: f64,
    pub notes: Vec<String>,
}

fn linear_range(p: &Polar) -> Vec<(f64, f64, f64, f64)> {
    p.rows
        .iter()
        .copied()
        .filter(|r| (-2.0..=8.0).contains(&r.0))
        .collect()
}

/// Fits the section model to one or more polars of one airfoil.
pub fn fit(polars: &[Polar]) -> Result<PolarFit> {
    let table15 = SectionModel::default();
    let mut notes = vec![];
    let (mut cl0s, mut slopes, mut cdmins, mut cd2s, mut clcds) =
        (vec![], vec![], vec![], vec![], vec![]);
    let (mut clmaxs, mut clmins) = (vec![], vec![]);
    for p in polars {
        // The fits of MODELS §8 (the same points), rewritten in the section model's terms.
        let f = fits(p)?;
        slopes.push(f.lift_slope_per_deg.to_degrees());
        cl0s.push(f.cl_at_zero_alpha);
        let (a, b, c) = (f.cd0, f.k1, f.k2);
        if c <= 0.0 {
            bail!(
                "polar at Re {:.0}: cd does not grow on both sides of its minimum in α −2°…8°",
                p.reynolds
            );
        }
        cd2s.push(c);
        clcds.push(-b / (2.0 * c));
        cdmins.push(a - b * b / (4.0 * c));
        clmaxs.push(p.rows.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max));
        let (imin, clmin) = p
            .rows
            .iter()
            .enumerate()
            .map(|(i, r)| (i, r.1))
            .fold((0, f64::INFINITY), |m, x| if x.1 < m.1 { x } else { m });
        if imin > 0 {
            clmins.push(clmin);
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let re_ref = match polars {
        [one] => one.reynolds,
        _ => (polars.iter().map(|p| p.reynolds.ln()).sum::<f64>() / polars.len() as f64).exp(),
    };
    let re_exp = if polars.len() >= 2 {
        let logs: Vec<(f64, f64)> = polars
            .iter()
            .zip(&cdmins)
            .map(|(p, c)| (p.reynolds.ln(), c.ln()))
            .collect();
        tailless_lsq::line(&logs, 1e-6).map_or(table15.re_exp, |l| l.0)
    } else {
        notes.push(format!(
            "one Reynolds number: REexp kept at Table 15's {}",
            table15.re_exp
        ));
        table15.re_exp
    };
    let cl_min = if clmins.is_empty() {
        notes.push(format!(
            "the polars do not reach negative stall: CLmin kept at Table 15's {}",
            table15.cl_min
        ));
        table15.cl_min
    } else {
        mean(&clmins)
    };
    let section = SectionModel {
        cl0: mean(&cl0s),
        cl_alpha_per_rad: mean(&slopes),
        cl_max: mean(&clmaxs),
        cl_min,
        cd_min: (cdmins
            .iter()
            .zip(polars)
            .map(|(c, p)| c.ln() - re_exp * (p.reynolds / re_ref).ln())
            .sum::<f64>()
            / polars.len() as f64)
            .exp(),
        cd2: mean(&cd2s),
        cl_cd_min: mean(&clcds),
        re_ref,
        re_exp,
        ..table15
    };
    let (mut e_cl, mut e_cd, mut n) = (0.0, 0.0, 0.0);
    for p in polars {
        for r in linear_range(p) {
            let c = section.at(r.0.to_radians(), p.reynolds, p.mach);
            e_cl += (c.cl - r.1).powi(2);
            e_cd += ((c.cd - r.2) / r.2).powi(2);
            n += 1.0;
        }
    }
    Ok(PolarFit {
        section,
        cl_rms: (e_cl / n).sqrt(),
        cd_rms_rel: (e_cd / n).sqrt(),
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use tailless_formats::polar::parse_pacc;

    const CLARKY: &str =
        include_str!("../../../../host-cli/tests/fixtures/xfoil/clarky_re200k.pol");

    #[test]
    fn fitted_clark_y_reproduces_its_polar() {
        let p = parse_pacc(CLARKY, "clarky_re200k.pol").unwrap();
        let f = fit(&[p]).unwrap();
        let s = f.section;
        // By hand from the rows: cl rises 0.1742 → 1.1919 from −2° to 8°, 0.1018/deg.
        assert!(
            (s.cl_alpha_per_rad.to_radians() - 0.1018).abs() < 0.003,
            "{s:?}"
        );
        assert!((s.cl0 - 0.42).abs() < 0.03, "{}", s.cl0);
        assert_eq!(s.cl_max, 1.3968);
        assert!(s.cd_min > 0.009 && s.cd_min < 0.0105, "{}", s.cd_min);
        assert!(f.cl_rms < 0.03 && f.cd_rms_rel < 0.08, "{f:?}");
        assert_eq!(
            f.notes.len(),
            2,
            "REexp and CLmin from Table 15: {:?}",
            f.notes
        );
    }
}
