//! The core's quadratic polar `CD = a·Re^b + k1·CL + k2·CL²` fitted to drag known on a
//! grid of CL and Reynolds number (the strips' stick-fixed drag), so the flight the core
//! solves stick-fixed (climbs, turns, the polar points' speeds) sees the same profile drag
//! as the trimmed tables.
//!
//! The fit minimises the relative error (a climb at CL 0.3 matters as much as one at 1.0):
//! for each `b` on a 0.0025 grid over [−0.6, 0] the rest is linear least squares; the
//! best `b` is then refined by golden section within a step either side.

use serde::Serialize;

/// The fitted coefficients and how well they follow the points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QuadraticFit {
    pub a: f64,
    pub b: f64,
    pub k1: f64,
    pub k2: f64,
    pub max_rel_error: f64,
    pub rms_rel_error: f64,
    pub points: usize,
}

impl QuadraticFit {
    pub fn cd(&self, cl: f64, re: f64) -> f64 {
        self.a * re.powf(self.b) + self.k1 * cl + self.k2 * cl * cl
    }
}

/// Fits `(CL, Re, CD)` points; None with fewer than three distinct CLs or two distinct
/// Reynolds numbers, a non-positive CD or Reynolds number, or a singular system.
pub fn fit_quadratic_polar(points: &[(f64, f64, f64)]) -> Option<QuadraticFit> {
    let distinct = |f: fn(&(f64, f64, f64)) -> f64| {
        let mut v: Vec<f64> = points.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v.len()
    };
    if distinct(|p| p.0) < 3
        || distinct(|p| p.1) < 2
        || points.iter().any(|p| !(p.1 > 0.0 && p.2 > 0.0))
    {
        return None;
    }
    let solve = |b: f64| -> Option<([f64; 3], f64)> {
        let mut m = nalgebra::Matrix3::<f64>::zeros();
        let mut y = nalgebra::Vector3::<f64>::zeros();
        for &(cl, re, cd) in points {
            let phi = nalgebra::Vector3::new(re.powf(b), cl, cl * cl) / cd;
            m += phi * phi.transpose();
            y += phi;
        }
        let c = m.lu().solve(&y)?;
        let c = [c[0], c[1], c[2]];
        let ss = points
            .iter()
            .map(|&(cl, re, cd)| {
                ((c[0] * re.powf(b) + c[1] * cl + c[2] * cl * cl) / cd - 1.0).powi(2)
            })
            .sum::<f64>();
        ss.is_finite().then_some((c, ss))
    };
    let (b0, _) = (0..=240)
        .map(|k| -0.0025 * k as f64)
        .filter_map(|b| solve(b).map(|s| (b, s)))
        .min_by(|x, y| x.1.1.total_cmp(&y.1.1))?;
    let cost = |b: f64| solve(b).map_or(f64::INFINITY, |s| s.1);
    let (mut lo, mut hi) = (b0 - 0.0025, (b0 + 0.0025).min(0.0));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if cost(x1) < cost(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    let b = 0.5 * (lo + hi);
    let (c, _) = solve(b)?;
    let fit = QuadraticFit {
        a: c[0],
        b,
        k1: c[1],
        k2: c[2],
        max_rel_error: 0.0,
        rms_rel_error: 0.0,
        points: points.len(),
    };
    let rel: Vec<f64> = points
        .iter()
        .map(|&(cl, re, cd)| (fit.cd(cl, re) / cd - 1.0).abs())
        .collect();
    Some(QuadraticFit {
        max_rel_error: rel.iter().copied().fold(0.0, f64::max),
        rms_rel_error: (rel.iter().map(|r| r * r).sum::<f64>() / rel.len() as f64).sqrt(),
        ..fit
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(f: impl Fn(f64, f64) -> f64) -> Vec<(f64, f64, f64)> {
        let mut out = vec![];
        for i in 1..=10 {
            for re in [2e5, 3e5, 5e5, 8e5, 1.2e6] {
                let cl = 0.1 * i as f64;
                out.push((cl, re, f(cl, re)));
            }
        }
        out
    }

    #[test]
    fn recovers_a_polar_of_its_own_form() {
        let f = grid(|cl, re| 0.2 * re.powf(-0.2) - 0.002 * cl + 0.04 * cl * cl);
        let q = fit_quadratic_polar(&f).unwrap();
        assert!((q.b + 0.2).abs() < 1e-6, "{q:?}");
        assert!((q.a / 0.2 - 1.0).abs() < 2e-5 && (q.k1 + 0.002).abs() < 1e-7);
        assert!((q.k2 - 0.04).abs() < 1e-7 && q.max_rel_error < 1e-6);
        // b between the coarse grid's points: the refinement finds it (the grid alone
        // would leave 0.14 % in the drag).
        let f = grid(|cl, re| 0.3 * re.powf(-0.2312) + 0.035 * cl * cl);
        let q = fit_quadratic_polar(&f).unwrap();
        assert!((q.b + 0.2312).abs() < 1e-6, "{q:?}");
        assert!(q.max_rel_error < 1e-6, "{q:?}");
    }

    #[test]
    fn says_how_far_a_drag_bucket_is_from_a_parabola() {
        // A laminar bucket: cd flat to CL 0.5, then rising fast; a parabola misses it by
        // per cents, and the fit says so.
        let f = grid(|cl, re| {
            0.25 * re.powf(-0.25) + 0.03 * cl * cl + 0.02 * (cl - 0.5).max(0.0).powi(3)
        });
        let q = fit_quadratic_polar(&f).unwrap();
        assert!(q.max_rel_error > 0.002 && q.max_rel_error < 0.05, "{q:?}");
        assert!(fit_quadratic_polar(&f[..3]).is_none());
        let one_cl: Vec<_> = f.iter().filter(|p| p.0 == 0.5).copied().collect();
        assert!(fit_quadratic_polar(&one_cl).is_none());
    }
}
