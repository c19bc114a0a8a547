//! The small least-squares fits several tables share: a straight line and a parabola.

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
mod tests {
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
