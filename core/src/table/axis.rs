use crate::Real;
use crate::error::{AxisId, TableError};
use heapless::Vec;
use serde::{Deserialize, Serialize};

/// A strictly increasing, finite axis of at most `N` points (at least two).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawAxis<N>")]
pub struct Axis<const N: usize> {
    points: Vec<Real, N>,
}

#[derive(Deserialize)]
struct RawAxis<const N: usize> {
    points: Vec<Real, N>,
}

impl<const N: usize> TryFrom<RawAxis<N>> for Axis<N> {
    type Error = TableError;
    fn try_from(raw: RawAxis<N>) -> Result<Self, TableError> {
        Self::try_new(&raw.points)
    }
}

/// Where a query falls on an axis: the lower point's index and the fraction
/// `t ∈ [0, 1]` of the way to the next point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    pub index: usize,
    pub fraction: Real,
}

impl<const N: usize> Axis<N> {
    /// Checks the points: 2 ≤ len ≤ N, all finite, strictly increasing.
    pub fn try_new(points: &[Real]) -> Result<Self, TableError> {
        if points.len() < 2 {
            return Err(TableError::TooFewPoints { len: points.len() });
        }
        let mut v = Vec::new();
        for (i, &p) in points.iter().enumerate() {
            if !p.is_finite() {
                return Err(TableError::NonFinite { index: i });
            }
            if let Some(&prev) = v.last()
                && p <= prev
            {
                return Err(TableError::NotIncreasing { index: i });
            }
            v.push(p).map_err(|_| TableError::CapacityExceeded {
                len: points.len(),
                capacity: N,
            })?;
        }
        Ok(Self { points: v })
    }

    pub fn points(&self) -> &[Real] {
        &self.points
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: an axis has at least two points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    pub fn min(&self) -> Real {
        self.points.first().copied().unwrap_or(0.0)
    }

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
