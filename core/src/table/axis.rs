use super::read::Reader;
use crate::Real;
use crate::error::{AxisId, LoadError, TableError};
use heapless::Vec;
use serde::Serialize;

/// A strictly increasing, finite axis of at most `N` points (at least two).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis<const N: usize> {
    /// The points.
    points: Vec<Real, N>,
}

/// 2 ≤ len, all finite, strictly increasing.
fn check(points: &[Real]) -> Result<(), TableError> {
    if points.len() < 2 {
        return Err(TableError::TooFewPoints { len: points.len() });
    }
    if let Some(index) = points.iter().position(|p| !p.is_finite()) {
        return Err(TableError::NonFinite { index });
    }
    match points
        .windows(2)
        .position(|w| !matches!(w, [a, b] if b > a))
    {
        Some(i) => Err(TableError::NotIncreasing { index: i + 1 }),
        None => Ok(()),
    }
}

/// Where a query falls on an axis: the lower point's index and the fraction
/// `t ∈ [0, 1]` of the way to the next point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// The lower point's index.
    pub index: usize,
    /// How far towards the next point, 0..1.
    pub fraction: Real,
}

impl<const N: usize> Axis<N> {
    /// Checks the points: 2 ≤ len ≤ N, all finite, strictly increasing.
    pub fn try_new(points: &[Real]) -> Result<Self, TableError> {
        check(points)?;
        let points = Vec::from_slice(points).map_err(|_| TableError::CapacityExceeded {
            len: points.len(),
            capacity: N,
        })?;
        Ok(Self { points })
    }

    /// Storage to read into; not an axis until [`Axis::read_into`] succeeds.
    pub(crate) const fn empty() -> Self {
        Self { points: Vec::new() }
    }

    /// Reads the axis from a payload into this storage, then checks it.
    pub fn read_into(&mut self, r: &mut Reader<'_>, table: &'static str) -> Result<(), LoadError> {
        r.reals_into(&mut self.points, table)?;
        check(&self.points).map_err(|error| LoadError::Table { table, error })
    }

    /// The points.
    pub fn points(&self) -> &[Real] {
        &self.points
    }

    /// How many points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: an axis has at least two points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The first point.
    pub fn min(&self) -> Real {
        self.points.first().copied().unwrap_or(0.0)
    }

    /// The last point.
    pub fn max(&self) -> Real {
        self.points.last().copied().unwrap_or(0.0)
    }

    /// Locates `x` on the axis. Both end points are inside; anything beyond is
    /// `OutOfDomain`, reported against `axis`.
    pub fn locate(&self, x: Real, axis: AxisId) -> Result<Cell, TableError> {
        if !x.is_finite() {
            return Err(TableError::NonFiniteQuery { axis });
        }
        let (min, max) = (self.min(), self.max());
        if x < min || x > max {
            return Err(TableError::OutOfDomain {
                axis,
                value: x,
                min,
                max,
            });
        }
        // Index of the first point above x, clamped so the last point maps onto the
        // final segment with fraction 1.
        let upper = self
            .points
            .partition_point(|&p| p <= x)
            .max(1)
            .min(self.points.len().saturating_sub(1));
        let index = upper - 1;
        match (self.points.get(index), self.points.get(upper)) {
            (Some(&x0), Some(&x1)) => Ok(Cell {
                index,
                fraction: (x - x0) / (x1 - x0),
            }),
            _ => Err(TableError::OutOfDomain {
                axis,
                value: x,
                min,
                max,
            }),
        }
    }
}
