//! The least-squares machinery every fit shares (layer: numerics, under everything on
//! the host; imports nalgebra and levenberg-marquardt only).
//!
//! - [`linear`]: `A·c ≈ y` by the SVD (the regressions, surrogates, ESC laws).
//! - [`Residuals`] and [`Fit`]: a nonlinear problem as its residuals as a function of
//!   the parameters θ, handed to the `levenberg-marquardt` crate with its Jacobian by
//!   central differences ([`jacobian`]).
//! - [`covariance`]: the parameters' `s²·(JᵀJ)⁻¹` at the optimum.
//! - [`line`] and [`quadratic`]: the closed-form fits several tables share.
//!
//! The equivalent-circuit table fit keeps its own solver
//! (`tailless_analyses::battery::ecm_fit::lm`): its Jacobian is block-sparse (a table
//! value moves only the logs near its temperature), which this dense one cannot use.

use levenberg_marquardt::LeastSquaresProblem;
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};

/// The least-squares solution of `a·c ≈ y` by the SVD (singular values below 1e-12
/// dropped), or why there is none.
pub fn linear(a: &DMatrix<f64>, y: &DVector<f64>) -> Result<DVector<f64>, &'static str> {
    a.clone().svd(true, true).solve(y, 1e-12)
}

/// A least-squares problem: the residuals at parameters `theta`, and where it stands.
pub trait Residuals {
    fn residuals_at(&self, theta: &DVector<f64>) -> DVector<f64>;
    /// The parameters the problem is at.
    fn theta(&self) -> &DVector<f64>;
    fn theta_mut(&mut self) -> &mut DVector<f64>;
}

/// The Jacobian of `f` at `theta` by central differences, the step `1e-6·max(|θⱼ|, 1)`.
pub fn jacobian(f: impl Fn(&DVector<f64>) -> DVector<f64>, theta: &DVector<f64>) -> DMatrix<f64> {
    let columns: Vec<DVector<f64>> = (0..theta.len())
        .map(|j| {
            let h = 1e-6 * theta[j].abs().max(1.0);
            let mut plus = theta.clone();
            plus[j] += h;
            let mut minus = theta.clone();
            minus[j] -= h;
            (f(&plus) - f(&minus)) / (2.0 * h)
        })
        .collect();
    if columns.is_empty() {
        return DMatrix::zeros(f(theta).len(), 0);
    }
    DMatrix::from_columns(&columns)
}

/// The parameters' covariance `s²·(JᵀJ)⁻¹` (a pseudo-inverse, singular values below
/// `tolerance` dropped), `s²` the residuals' sum of squares over the degrees of freedom
/// (`observations` − `parameters`). None where there are none or the inverse fails; a
/// direction the data do not fix shows as a large variance, not as an error.
pub fn covariance(
    j: &DMatrix<f64>,
    sum_of_squares: f64,
    observations: usize,
    parameters: usize,
    tolerance: f64,
) -> Option<DMatrix<f64>> {
    if observations <= parameters {
        return None;
    }
    let s2 = sum_of_squares / (observations - parameters) as f64;
    let inv = (j.transpose() * j)
        .svd(true, true)
        .pseudo_inverse(tolerance)
        .ok()?;
    Some(inv * s2)
}

/// A [`Residuals`] problem as the `levenberg-marquardt` crate takes it.
#[derive(Debug)]
pub struct Fit<P>(pub P);

impl<P: Residuals> LeastSquaresProblem<f64, Dyn, Dyn> for Fit<P> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.0.theta_mut().copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.0.theta().clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(self.0.residuals_at(self.0.theta()))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        Some(jacobian(|t| self.0.residuals_at(t), self.0.theta()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use levenberg_marquardt::LevenbergMarquardt;

    /// y = a·e^(b·x) through five points made with a = 2, b = −0.5 and known errors.
    struct Decay {
        x: Vec<f64>,
        y: Vec<f64>,
        theta: DVector<f64>,
    }

    impl Residuals for Decay {
        fn residuals_at(&self, t: &DVector<f64>) -> DVector<f64> {
            DVector::from_iterator(
                self.x.len(),
                self.x
                    .iter()
                    .zip(&self.y)
                    .map(|(x, y)| t[0] * (t[1] * x).exp() - y),
            )
        }
        fn theta(&self) -> &DVector<f64> {
            &self.theta
        }
        fn theta_mut(&mut self) -> &mut DVector<f64> {
            &mut self.theta
        }
    }

    /// The central-difference Jacobian of a known function, to the truncation error of
    /// a central difference (h² ≈ 1e-12), which a forward difference (h ≈ 1e-6) misses.
    #[test]
    fn the_jacobian_is_central() {
        let f = |t: &DVector<f64>| DVector::from_vec(vec![t[0] * t[0] * t[0], t[0] * t[1]]);
        let t = DVector::from_vec(vec![2.0, 3.0]);
        let j = jacobian(f, &t);
        let exact = [[12.0, 0.0], [3.0, 2.0]];
        for (r, row) in exact.iter().enumerate() {
            for (c, &want) in row.iter().enumerate() {
                assert!((j[(r, c)] - want).abs() < 1e-8, "{r},{c}: {}", j[(r, c)]);
            }
        }
    }

    /// The fit finds the parameters, and its covariance is the linear-regression one on
    /// a straight line worked by hand.
    #[test]
    fn the_fit_and_its_covariance() {
        let x: Vec<f64> = (0..5).map(f64::from).collect();
        let noise = [0.01, -0.02, 0.015, 0.0, -0.005];
        let y: Vec<f64> = x
            .iter()
            .zip(noise)
            .map(|(x, e)| 2.0 * (-0.5 * x).exp() + e)
            .collect();
        let p = Decay {
            x,
            y,
            theta: DVector::from_vec(vec![1.0, -0.1]),
        };
        let (Fit(p), report) = LevenbergMarquardt::new().minimize(Fit(p));
        assert!(report.termination.was_successful());
        assert!((p.theta[0] - 2.0).abs() < 0.03 && (p.theta[1] + 0.5).abs() < 0.02);

        let line = |t: &DVector<f64>| {
            DVector::from_vec(
                [0.1, 1.2, 1.9, 3.1]
                    .iter()
                    .enumerate()
                    .map(|(x, y)| t[0] + t[1] * x as f64 - y)
                    .collect(),
            )
        };
        // The least-squares line of (0, .1), (1, 1.2), (2, 1.9), (3, 3.1): x̄ 1.5,
        // Σ(x − x̄)² 5, Σ(x − x̄)(y − ȳ) 4.85, so b = 0.97, a = 0.12; residuals 0.02,
        // −0.11, 0.16, −0.07, S = 0.043; var(b) = S/2/5, var(a) = S/2·(1/4 + 1.5²/5).
        let t = DVector::from_vec(vec![0.12, 0.97]);
        let r = line(&t);
        assert!((r.norm_squared() - 0.043).abs() < 1e-12);
        let c = covariance(&jacobian(line, &t), r.norm_squared(), 4, 2, 1e-12).unwrap();
        assert!(
            (c[(1, 1)] - 0.043 / 2.0 / 5.0).abs() < 1e-9,
            "{}",
            c[(1, 1)]
        );
        assert!((c[(0, 0)] - 0.043 / 2.0 * (0.25 + 2.25 / 5.0)).abs() < 1e-9);
        assert!(covariance(&jacobian(line, &t), 0.0, 2, 2, 1e-12).is_none());
    }
}

// The closed-form fits several tables share: a straight line and a parabola.

/// `y = slope·x + intercept` through the points: (slope, intercept, Σ(x − x̄)²), or None
/// when the x values spread no more than `min_sxx` (the slope would be meaningless).
pub fn line(points: &[(f64, f64)], min_sxx: f64) -> Option<(f64, f64, f64)> {
    let n = points.len() as f64;
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx.is_nan() || sxx <= min_sxx {
        return None;
    }
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    Some((slope, my - slope * mx, sxx))
}

/// `y = c0 + c1·x + c2·x²` through the points by the normal equations, or None when
/// they are singular (fewer than three distinct x).
pub fn quadratic(points: &[(f64, f64)]) -> Option<[f64; 3]> {
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut y = nalgebra::Vector3::<f64>::zeros();
    for &(x, v) in points {
        let phi = nalgebra::Vector3::new(1.0, x, x * x);
        m += phi * phi.transpose();
        y += phi * v;
    }
    m.lu().solve(&y).map(|c| [c[0], c[1], c[2]])
}

#[cfg(test)]
mod small_fits {
    use super::*;

    #[test]
    fn line_and_parabola_recover_their_coefficients() {
        let pts: Vec<(f64, f64)> = (0..6).map(|k| (k as f64, 2.0 + 0.5 * k as f64)).collect();
        let (s, i, _) = line(&pts, 0.0).unwrap();
        assert!((s - 0.5).abs() < 1e-12 && (i - 2.0).abs() < 1e-12);
        assert_eq!(line(&[(1.0, 2.0), (1.0, 3.0)], 0.0), None);
        let q: Vec<(f64, f64)> = (0..6)
            .map(|k| {
                let x = 0.1 * k as f64;
                (x, 0.01 + 0.002 * x + 0.04 * x * x)
            })
            .collect();
        let c = quadratic(&q).unwrap();
        assert!((c[0] - 0.01).abs() < 1e-12 && (c[1] - 0.002).abs() < 1e-10);
        assert!((c[2] - 0.04).abs() < 1e-10);
        assert_eq!(quadratic(&[(1.0, 1.0), (1.0, 2.0)]), None);
    }
}
