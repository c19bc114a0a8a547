//! Bounded, bracketed root finding.

use crate::error::SolveError;
use crate::math::Scalar;

/// Finds `x` in `[lo, hi]` with `f(x) = 0`, given that `f` changes sign over the bracket.
///
/// Illinois false position (superlinear on smooth functions) safeguarded by bisection
/// whenever a step would leave the bracket or the bracket stops shrinking fast enough,
/// so convergence is guaranteed for any continuous `f`. Stops when the bracket is
/// narrower than `x_tol` or than the float spacing, at an exact zero, or after
/// `max_iter` evaluations (an error).
pub fn find_root<S, E, F>(mut f: F, lo: S, hi: S, x_tol: S, max_iter: u32) -> Result<S, E>
where
    S: Scalar,
    E: From<SolveError>,
    F: FnMut(S) -> Result<S, E>,
{
    let fa = f(lo)?;
    let fb = f(hi)?;
    find_root_from(f, (lo, fa), (hi, fb), x_tol, max_iter)
}

/// [`find_root`] when `f` at both ends of the bracket is already known (saves two
/// evaluations where each one is expensive, e.g. an integration step).
pub fn find_root_from<S, E, F>(
    mut f: F,
    (a, fa): (S, S),
    (b, fb): (S, S),
    x_tol: S,
    max_iter: u32,
) -> Result<S, E>
where
    S: Scalar,
    E: From<SolveError>,
    F: FnMut(S) -> Result<S, E>,
{
    if !fa.is_finite() || !fb.is_finite() {
        return Err(SolveError::NonFinite.into());
    }
    if fa == S::ZERO {
        return Ok(a);
    }
    if fb == S::ZERO {
        return Ok(b);
    }
    if (fa < S::ZERO) == (fb < S::ZERO) {
        return Err(SolveError::NotBracketed.into());
    }
    // Keep the bracket as (lo, f_lo) < (hi, f_hi) with a sign change between.
    let (mut lo, mut f_lo, mut hi, mut f_hi) = (a, fa, b, fb);
    if hi < lo {
        (lo, f_lo, hi, f_hi) = (hi, f_hi, lo, f_lo);
    }
    let half = S::of(0.5);
    let mut force_bisect = false;
    // Which end the last step kept; Illinois halves the kept end's value when the same
    // end is kept twice, so false position cannot stall.
    let mut kept_lo_before = None;
    for _ in 0..max_iter {
        let width_before = hi - lo;
        let mut c = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        let bisect = force_bisect || !c.is_finite() || c <= lo || c >= hi;
        if bisect {
            c = half * (lo + hi);
            // The bracket is down to adjacent floats: no tolerance finer than this exists.
            if c <= lo || c >= hi {
                return Ok(if f_lo.abs() < f_hi.abs() { lo } else { hi });
            }
        }
        let fc = f(c)?;
        if !fc.is_finite() {
            return Err(SolveError::NonFinite.into());
        }
        if fc == S::ZERO {
            return Ok(c);
        }
        let kept_lo = (fc < S::ZERO) != (f_lo < S::ZERO);
        if kept_lo {
            hi = c;
            f_hi = fc;
            if kept_lo_before == Some(true) {
                f_lo = f_lo * half;
            }
        } else {
            lo = c;
            f_lo = fc;
            if kept_lo_before == Some(false) {
                f_hi = f_hi * half;
            }
        }
        kept_lo_before = Some(kept_lo);
        let width = hi - lo;
        if width <= x_tol {
            return Ok(if f_lo.abs() < f_hi.abs() { lo } else { hi });
        }
        // A false-position step that did not halve the bracket is followed by a
        // bisection, so the bracket at least halves every two steps.
        force_bisect = !bisect && width > half * width_before;
    }
    Err(SolveError::NotConverged {
        iterations: max_iter,
    }
    .into())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn root(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Result<f64, SolveError> {
        find_root::<f64, SolveError, _>(|x| Ok(f(x)), lo, hi, 1e-12, 100)
    }

    #[test]
    fn finds_sqrt2() {
        let x = root(|x| x * x - 2.0, 0.0, 2.0).unwrap();
        assert!((x - core::f64::consts::SQRT_2).abs() < 1e-11);
    }

    #[test]
    fn finds_root_of_kinked_and_flat_functions() {
        // A kink next to the root and a long flat tail: false position alone stalls here.
        let x = root(|x| if x < 0.3 { 1.0 } else { 0.3 - x }, 0.0, 10.0).unwrap();
        assert!((x - 0.3).abs() < 1e-10, "{x}");
        let x = root(|x| libm::exp(-x) - 1e-6, 0.0, 50.0).unwrap();
        assert!((x - 13.815_510_557_964_274).abs() < 1e-9, "{x}");
    }

    #[test]
    fn reports_missing_bracket_and_cap() {
        assert_eq!(
            root(|x| x * x + 1.0, -1.0, 1.0),
            Err(SolveError::NotBracketed)
        );
        let r = find_root::<f64, SolveError, _>(|x| Ok(x * x * x - 0.3), 0.0, 1.0, 0.0, 3);
        assert_eq!(r, Err(SolveError::NotConverged { iterations: 3 }));
    }

    #[test]
    fn stops_at_float_resolution() {
        // A tolerance below f32 spacing at 9000 still terminates, at the nearest float.
        let r = find_root::<f32, SolveError, _>(|x| Ok(x - 9_000.000_3), 8000.0, 9500.0, 1e-9, 100);
        assert!((r.unwrap() - 9000.0).abs() <= 0.001);
    }

    #[test]
    fn reports_non_finite() {
        assert_eq!(
            root(|x| if x > 0.5 { f64::NAN } else { -1.0 }, 0.0, 1.0),
            Err(SolveError::NonFinite)
        );
    }
}
