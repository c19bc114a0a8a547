use super::axis::Axis;
use super::grid1::{invert_row, pair};
use super::read::Reader;
use crate::Real;
use crate::error::{AxisId, LoadError, TableError};
use heapless::Vec;
use serde::Serialize;

/// `z(x, y)` on an `NX × NY` grid, stored as rows of constant `x`; bilinear between
/// points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grid2<const NX: usize, const NY: usize> {
    x: Axis<NX>,
    y: Axis<NY>,
    z: Vec<Vec<Real, NY>, NX>,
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

    /// Storage to read into; not a table until [`Grid2::read_into`] succeeds.
    pub(crate) const fn empty() -> Self {
        Self {
            x: Axis::empty(),
            y: Axis::empty(),
            z: Vec::new(),
        }
    }

    /// Reads the table from a payload into this storage, row by row into the rows it
    /// keeps, then checks it.
    pub fn read_into(&mut self, r: &mut Reader<'_>, table: &'static str) -> Result<(), LoadError> {
        self.x.read_into(r, table)?;
        self.y.read_into(r, table)?;
        self.z.clear();
        let rows = r.seq_len()?;
        for _ in 0..rows {
            self.z.push(Vec::new()).map_err(|_| LoadError::Table {
                table,
                error: TableError::CapacityExceeded {
                    len: rows,
                    capacity: NX,
                },
            })?;
            if let Some(row) = self.z.last_mut() {
                r.reals_into(row, table)?;
            }
        }
        Self::check(&self.x, &self.y, self.z.iter().map(|r| r.as_slice()), rows)
            .map_err(|error| LoadError::Table { table, error })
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

    /// The first axis (rows).
    pub fn x_axis(&self) -> &Axis<NX> {
        &self.x
    }

    /// The second axis (columns).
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
