//! A response surface per response: the full quadratic in the design variables (each
//! scaled to [−1, 1] over its range), fitted by least squares on four cases in five and
//! scored on the fifth it never saw (held-out R²), as JMP's standard least-squares
//! screening fit is in the thesis. Its gradient at a point gives the sensitivities.

use anyhow::{Result, bail};
use nalgebra::{DMatrix, DVector};

#[derive(Debug, Clone)]
pub struct Surface {
    /// Low and high of each variable.
    ranges: Vec<(f64, f64)>,
    coefficients: Vec<f64>,
    /// R² on the cases held out (every fifth), and on the cases fitted.
    pub held_out_r2: f64,
    pub fit_r2: f64,
    pub fitted: usize,
    pub held_out: usize,
}

fn scaled(ranges: &[(f64, f64)], x: &[f64]) -> Vec<f64> {
    ranges
        .iter()
        .zip(x)
        .map(|(&(lo, hi), &v)| {
            if hi > lo {
                2.0 * (v - lo) / (hi - lo) - 1.0
            } else {
                0.0
            }
        })
        .collect()
}

/// 1, each u_i, each u_i·u_j (i ≤ j).
fn terms(u: &[f64]) -> Vec<f64> {
    let mut t = Vec::with_capacity(1 + u.len() * (u.len() + 3) / 2);
    t.push(1.0);
    t.extend_from_slice(u);
    for i in 0..u.len() {
        for j in i..u.len() {
            t.push(u[i] * u[j]);
        }
    }
    t
}

fn r2(pred: &[f64], y: &[f64]) -> f64 {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let ss_tot: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    let ss_res: f64 = pred.iter().zip(y).map(|(p, v)| (p - v).powi(2)).sum();
    if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        f64::NAN
    }
}

impl Surface {
    /// Fits `y` at points `x` (each a value per variable); case `k` of the list is held
    /// out when `k % 5 == 4`.
    pub fn fit(ranges: &[(f64, f64)], x: &[Vec<f64>], y: &[f64]) -> Result<Self> {
        let p = terms(&vec![0.0; ranges.len()]).len();
        let (mut fit_rows, mut fit_y, mut held) = (vec![], vec![], vec![]);
        for (k, (xi, &yi)) in x.iter().zip(y).enumerate() {
            let t = terms(&scaled(ranges, xi));
            if k % 5 == 4 {
                held.push((t, yi));
            } else {
                fit_rows.push(t);
                fit_y.push(yi);
            }
        }
        if fit_rows.len() < 2 * p {
            bail!(
                "{} cases to fit {p} terms: at least {} needed",
                fit_rows.len(),
                2 * p
            );
        }
        let a = DMatrix::from_fn(fit_rows.len(), p, |i, j| fit_rows[i][j]);
        let b = DVector::from_vec(fit_y.clone());
        let c = tailless_lsq::linear(&a, &b).map_err(|e| anyhow::anyhow!("least squares: {e}"))?;
        let coefficients: Vec<f64> = c.iter().copied().collect();
        let dot = |t: &[f64]| t.iter().zip(&coefficients).map(|(a, b)| a * b).sum::<f64>();
        let fit_pred: Vec<f64> = fit_rows.iter().map(|t| dot(t)).collect();
        let held_pred: Vec<f64> = held.iter().map(|(t, _)| dot(t)).collect();
        let held_y: Vec<f64> = held.iter().map(|h| h.1).collect();
        Ok(Self {
            ranges: ranges.to_vec(),
            held_out_r2: r2(&held_pred, &held_y),
            fit_r2: r2(&fit_pred, &fit_y),
            fitted: fit_rows.len(),
            held_out: held.len(),
            coefficients,
        })
    }

    pub fn predict(&self, x: &[f64]) -> f64 {
        terms(&scaled(&self.ranges, x))
            .iter()
            .zip(&self.coefficients)
            .map(|(a, b)| a * b)
            .sum()
    }

    /// At `x`, the change in the response per variable over its whole range at the local
    /// slope (∂y/∂x · (high − low)), by central differences on the surface.
    pub fn sensitivities(&self, x: &[f64]) -> Vec<f64> {
        (0..x.len())
            .map(|i| {
                let (lo, hi) = self.ranges[i];
                let h = 1e-3 * (hi - lo).max(1e-12);
                let mut a = x.to_vec();
                let mut b = x.to_vec();
                a[i] -= h;
                b[i] += h;
                (self.predict(&b) - self.predict(&a)) / (2.0 * h) * (hi - lo)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quadratic in two variables comes back exactly (R² 1 held out), and its
    /// sensitivities are the slope times the range, worked by hand.
    #[test]
    fn a_quadratic_is_recovered_and_its_slopes_are_the_ranges_times_the_gradient() {
        let ranges = [(0.0, 10.0), (-1.0, 1.0)];
        let f = |x: &[f64]| 3.0 + 0.5 * x[0] - 2.0 * x[1] + 0.1 * x[0] * x[0] + x[0] * x[1];
        let x: Vec<Vec<f64>> = tailless_analyses::sampling::sobol(64, 2)
            .unwrap()
            .into_iter()
            .map(|u| vec![10.0 * u[0], 2.0 * u[1] - 1.0])
            .collect();
        let y: Vec<f64> = x.iter().map(|p| f(p)).collect();
        let s = Surface::fit(&ranges, &x, &y).unwrap();
        assert!((s.held_out_r2 - 1.0).abs() < 1e-9, "{}", s.held_out_r2);
        assert!((s.predict(&[4.0, 0.5]) - f(&[4.0, 0.5])).abs() < 1e-9);
        // ∂f/∂x0 = 0.5 + 0.2·x0 + x1 = 1.8 at (4, 0.5), × 10; ∂f/∂x1 = −2 + x0 = 2, × 2.
        let g = s.sensitivities(&[4.0, 0.5]);
        assert!(
            (g[0] - 18.0).abs() < 1e-6 && (g[1] - 4.0).abs() < 1e-6,
            "{g:?}"
        );
        // Noise the surface cannot follow shows in the held-out R², not only the fit's.
        let noisy: Vec<f64> = y
            .iter()
            .enumerate()
            .map(|(k, v)| v + if k % 2 == 0 { 3.0 } else { -3.0 })
            .collect();
        let n = Surface::fit(&ranges, &x, &noisy).unwrap();
        assert!(n.held_out_r2 < 0.9, "{}", n.held_out_r2);
        assert!(Surface::fit(&ranges, &x[..8], &y[..8]).is_err());
    }
}
