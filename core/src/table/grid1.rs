use super::axis::Axis;
use super::read::Reader;
use crate::Real;
use crate::error::{AxisId, LoadError, TableError};
use heapless::Vec;
use serde::Serialize;

/// `y(x)` sampled on an axis of at most `N` points; linear between points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grid1<const N: usize> {
    x: Axis<N>,
    y: Vec<Real, N>,
}

impl<const N: usize> Grid1<N> {
    /// The table of values `y` at points `x`, both checked.
    pub fn try_new(x: &[Real], y: &[Real]) -> Result<Self, TableError> {
        Self::from_axis(Axis::try_new(x)?, y)
    }

    /// The table of values `y` on an axis already checked.
    pub fn from_axis(x: Axis<N>, y: &[Real]) -> Result<Self, TableError> {
        check(&x, y)?;
        let y = Vec::from_slice(y).map_err(|_| TableError::CapacityExceeded {
            len: y.len(),
            capacity: N,
        })?;
        Ok(Self { x, y })
    }

    /// Storage to read into; not a table until [`Grid1::read_into`] succeeds.
    pub(crate) const fn empty() -> Self {
        Self {
            x: Axis::empty(),
            y: Vec::new(),
        }
    }

    /// Reads the table from a payload into this storage, then checks it.
    pub fn read_into(&mut self, r: &mut Reader<'_>, table: &'static str) -> Result<(), LoadError> {
        self.x.read_into(r, table)?;
        r.reals_into(&mut self.y, table)?;
        check(&self.x, &self.y).map_err(|error| LoadError::Table { table, error })
    }

    /// The axis.
    pub fn axis(&self) -> &Axis<N> {
        &self.x
    }

    /// The values, one per point.
    pub fn values(&self) -> &[Real] {
        &self.y
    }

    /// Linear interpolation; `x` outside the axis is an error.
    pub fn interpolate(&self, x: Real) -> Result<Real, TableError> {
        let cell = self.x.locate(x, AxisId::X)?;
        let (y0, y1) = pair(&self.y, cell.index)?;
        Ok(y0 + cell.fraction * (y1 - y0))
    }

    /// The `x` at which the (strictly monotone) values reach `y`.
    pub fn inverse(&self, y: Real) -> Result<Real, TableError> {
        invert_row(self.x.points(), &self.y, y)
    }
}

/// As many finite values as the axis has points.
fn check<const N: usize>(x: &Axis<N>, y: &[Real]) -> Result<(), TableError> {
    if y.len() != x.len() {
        return Err(TableError::ShapeMismatch {
            expected: x.len(),
            found: y.len(),
        });
    }
    match y.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(TableError::NonFinite { index }),
        None => Ok(()),
    }
}

/// Values at `i` and `i + 1`.
pub(super) fn pair(v: &[Real], i: usize) -> Result<(Real, Real), TableError> {
    match (v.get(i), v.get(i + 1)) {
        (Some(&a), Some(&b)) => Ok((a, b)),
        _ => Err(TableError::ShapeMismatch {
            expected: i + 2,
            found: v.len(),
        }),
    }
}

/// Solves `x` for `row(x) = target` on a piecewise-linear, strictly monotone row.
pub(super) fn invert_row(xs: &[Real], row: &[Real], target: Real) -> Result<Real, TableError> {
    if !target.is_finite() {
        return Err(TableError::NonFiniteQuery { axis: AxisId::Y });
    }
    let (first, last) = match (row.first(), row.last()) {
        (Some(&a), Some(&b)) if row.len() == xs.len() && row.len() >= 2 => (a, b),
        _ => {
            return Err(TableError::ShapeMismatch {
                expected: xs.len(),
                found: row.len(),
            });
        }
    };
    let increasing = last > first;
    if row.windows(2).any(|w| match w {
        [a, b] => (b > a) != increasing || a == b,
        _ => true,
    }) {
        return Err(TableError::NotMonotone);
    }
    let (min, max) = if increasing {
        (first, last)
    } else {
        (last, first)
    };
    if target < min || target > max {
        return Err(TableError::TargetOutOfRange { target, min, max });
    }
    let upper = if increasing {
        row.partition_point(|&v| v <= target)
    } else {
        row.partition_point(|&v| v >= target)
    };
    let i = upper.max(1).min(row.len() - 1) - 1;
    let (y0, y1) = pair(row, i)?;
    let (x0, x1) = pair(xs, i)?;
    Ok(x0 + (target - y0) / (y1 - y0) * (x1 - x0))
}
