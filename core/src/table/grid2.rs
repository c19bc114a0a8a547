use super::axis::Axis;
use super::grid1::{invert_row, pair};
use crate::Real;
use crate::error::{AxisId, TableError};
use heapless::Vec;
use serde::{Deserialize, Serialize};

/// `z(x, y)` on an `NX × NY` grid, stored as rows of constant `x`; bilinear between
/// points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawGrid2<NX, NY>")]
pub struct Grid2<const NX: usize, const NY: usize> {
    x: Axis<NX>,
    y: Axis<NY>,
    z: Vec<Vec<Real, NY>, NX>,
}

#[derive(Deserialize)]
struct RawGrid2<const NX: usize, const NY: usize> {
    x: Axis<NX>,
    y: Axis<NY>,
    z: Vec<Vec<Real, NY>, NX>,
}

impl<const NX: usize, const NY: usize> TryFrom<RawGrid2<NX, NY>> for Grid2<NX, NY> {
    type Error = TableError;
    fn try_from(raw: RawGrid2<NX, NY>) -> Result<Self, TableError> {
        Self::check(
            &raw.x,
            &raw.y,
            raw.z.iter().map(|row| row.as_slice()),
            raw.z.len(),
        )?;
        Ok(Self {
            x: raw.x,
            y: raw.y,
            z: raw.z,
        })
    }
}

impl<const NX: usize, const NY: usize> Grid2<NX, NY> {
    /// `z` is row-major: `z[i * y.len() + j]` is the value at `(x[i], y[j])`.
    pub fn try_new(x: &[Real], y: &[Real], z: &[Real]) -> Result<Self, TableError> {
        let x = Axis::<NX>::try_new(x)?;
        let y = Axis::<NY>::try_new(y)?;
        let expected = x.len() * y.len();
        if z.len() != expected {
            return Err(TableError::ShapeMismatch {
                expected,
                found: z.len(),
            });
        }
        let mut rows: Vec<Vec<Real, NY>, NX> = Vec::new();
        for row in z.chunks(y.len()) {
            let row = Vec::from_slice(row).map_err(|_| TableError::CapacityExceeded {
                len: row.len(),
                capacity: NY,
            })?;
            rows.push(row).map_err(|_| TableError::CapacityExceeded {
                len: x.len(),
                capacity: NX,
            })?;
        }
        Self::check(&x, &y, rows.iter().map(|r| r.as_slice()), rows.len())?;
        Ok(Self { x, y, z: rows })
    }

    fn check<'a>(
        x: &Axis<NX>,
        y: &Axis<NY>,
        rows: impl Iterator<Item = &'a [Real]>,
        n_rows: usize,
    ) -> Result<(), TableError> {
        if n_rows != x.len() {
            return Err(TableError::ShapeMismatch {
                expected: x.len(),
                found: n_rows,
            });
        }
        for (i, row) in rows.enumerate() {
            if row.len() != y.len() {
                return Err(TableError::ShapeMismatch {
                    expected: y.len(),
                    found: row.len(),
                });
            }
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                return Err(TableError::NonFinite {
                    index: i * y.len() + j,
                });
            }
        }
        Ok(())
    }

    pub fn x_axis(&self) -> &Axis<NX> {
        &self.x
    }

    pub fn y_axis(&self) -> &Axis<NY> {
        &self.y
    }

    /// The value at grid point `(i, j)`, if it exists.
    pub fn at(&self, i: usize, j: usize) -> Option<Real> {
        self.z.get(i).and_then(|row| row.get(j)).copied()
    }

    /// Bilinear interpolation; a point outside either axis is an error.
    pub fn interpolate(&self, x: Real, y: Real) -> Result<Real, TableError> {
        let cx = self.x.locate(x, AxisId::X)?;
        let cy = self.y.locate(y, AxisId::Y)?;
        let (r0, r1) = self.rows(cx.index)?;
        let (z00, z01) = pair(r0, cy.index)?;
        let (z10, z11) = pair(r1, cy.index)?;
        let z0 = z00 + cy.fraction * (z01 - z00);
        let z1 = z10 + cy.fraction * (z11 - z10);
        Ok(z0 + cx.fraction * (z1 - z0))
    }

    /// The `y` at which `z(x, y) = target`, on the row interpolated at `x`, which must
    /// be strictly monotone in `y` (e.g. the rotational speed that gives a thrust at an
    /// airspeed).
    pub fn inverse_y(&self, x: Real, target: Real) -> Result<Real, TableError> {
        let cx = self.x.locate(x, AxisId::X)?;
        let (r0, r1) = self.rows(cx.index)?;
        let mut row = [0.0 as Real; NY];
        for ((out, &a), &b) in row.iter_mut().zip(r0.iter()).zip(r1.iter()) {
            *out = a + cx.fraction * (b - a);
        }
        let n = self.y.len();
        let row = row.get(..n).ok_or(TableError::ShapeMismatch {
            expected: n,
            found: NY,
        })?;
        invert_row(self.y.points(), row, target)
    }

    fn rows(&self, i: usize) -> Result<(&[Real], &[Real]), TableError> {
        match (self.z.get(i), self.z.get(i + 1)) {
            (Some(a), Some(b)) => Ok((a, b)),
            _ => Err(TableError::ShapeMismatch {
                expected: i + 2,
                found: self.z.len(),
            }),
        }
    }
}
