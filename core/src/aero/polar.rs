use crate::Real;
use crate::error::{BundleError, FlightError, LoadError};
use crate::math::Scalar;
use crate::table::read::Reader;
use crate::table::{Grid1, Grid2};
use serde::{Deserialize, Serialize};

/// Capacity of the trimmed tables' CL axis and of the CLmax table.
pub const TRIM_POINTS: usize = 32;
/// Capacity of the trimmed drag table's Reynolds-number axis.
pub const TRIM_REYNOLDS_POINTS: usize = 8;

/// `CD = CD0(Re) + K1·CL + K2·CL²`, with `CD0 = a·Re^b` (b = 0: constant), `Re` on the MAC.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QuadraticPolar {
    /// `a` of `CD0 = a·Re^b`.
    pub cd0_a: Real,
    /// `b` of `CD0 = a·Re^b` (negative: skin friction falls with Reynolds number).
    pub cd0_b: Real,
    /// `k1` of `CD = CD0 + k1·CL + k2·CL²`.
    pub k1: Real,
    /// `k2` of `CD = CD0 + k1·CL + k2·CL²`.
    pub k2: Real,
}

/// The maximum lift coefficient: constant, or tabulated against kinematic viscosity
/// (m²/s), which fixes the Reynolds number at stall for a given wing loading.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[allow(clippy::large_enum_variant)] // no allocation in core: the table lives inline
pub enum ClMax {
    /// The same at every Reynolds number.
    Constant(Real),
    /// Against kinematic viscosity, m²/s.
    Table(Grid1<TRIM_POINTS>),
}

/// Trimmed level-flight data against CL: angle of attack (rad), elevon (rad), total CD,
/// Cm about the CG (≈ 0 when trimmed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrimmedPolar {
    /// Angle of attack against CL, rad.
    pub alpha_rad: Grid1<TRIM_POINTS>,
    /// Elevon deflection against CL, rad.
    pub elevon_rad: Grid1<TRIM_POINTS>,
    /// Total CD against CL (rows) and `ln` of the MAC's Reynolds number (columns): the
    /// profile drag falls with Reynolds number as a power law, which is nearly linear in
    /// `ln Re`, so a few columns span sea level to ceiling. Held at the axis's ends in
    /// Reynolds number (the drag changes slowly there), an error in CL.
    pub cd: Grid2<TRIM_POINTS, TRIM_REYNOLDS_POINTS>,
    /// Pitching moment about the CG against CL (≈ 0 when trimmed).
    pub cm: Grid1<TRIM_POINTS>,
}

/// Everything aerodynamic the core needs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Aerodynamics {
    /// The stick-fixed quadratic polar.
    pub stick_fixed: QuadraticPolar,
    /// The maximum lift coefficient.
    pub cl_max: ClMax,
    /// Trimmed tables, when the host made them (else the stick-fixed polar flies).
    pub trimmed: Option<TrimmedPolar>,
}

impl QuadraticPolar {
    /// Parasite drag coefficient at a Reynolds number.
    pub fn cd0(&self, reynolds: Real) -> Real {
        if self.cd0_b == 0.0 {
            self.cd0_a
        } else {
            self.cd0_a * Scalar::powf(reynolds, self.cd0_b)
        }
    }

    /// Drag coefficient at a lift coefficient and Reynolds number.
    pub fn cd(&self, cl: Real, reynolds: Real) -> Real {
        self.cd0(reynolds) + self.k1 * cl + self.k2 * cl * cl
    }

    /// CL of the minimum-power point, max `CL^1.5/CD`: `K2·CL² − K1·CL − 3·CD0 = 0`.
    pub fn cl_min_power(&self, cd0: Real) -> Real {
        (self.k1 + Scalar::sqrt(self.k1 * self.k1 + 12.0 * self.k2 * cd0)) / (2.0 * self.k2)
    }

    /// CL of the minimum-thrust point, max `CL/CD`: `CL = √(CD0/K2)`.
    pub fn cl_min_thrust(&self, cd0: Real) -> Real {
        Scalar::sqrt(cd0 / self.k2)
    }
}

impl TrimmedPolar {
    const fn empty() -> Self {
        Self {
            alpha_rad: Grid1::empty(),
            elevon_rad: Grid1::empty(),
            cd: Grid2::empty(),
            cm: Grid1::empty(),
        }
    }
}

impl Aerodynamics {
    /// Storage to read into; not valid until [`Aerodynamics::read_into`] succeeds.
    pub(crate) const fn empty() -> Self {
        Self {
            stick_fixed: QuadraticPolar {
                cd0_a: 0.0,
                cd0_b: 0.0,
                k1: 0.0,
                k2: 0.0,
            },
            cl_max: ClMax::Constant(0.0),
            trimmed: None,
        }
    }

    /// Reads the aerodynamics from a bundle payload into this storage (the tables into
    /// the tables already here), then checks them.
    pub(crate) fn read_into(&mut self, r: &mut Reader<'_>) -> Result<(), LoadError> {
        self.stick_fixed = QuadraticPolar {
            cd0_a: r.real()?,
            cd0_b: r.real()?,
            k1: r.real()?,
            k2: r.real()?,
        };
        match r.varint()? {
            0 => self.cl_max = ClMax::Constant(r.real()?),
            1 => {
                if !matches!(self.cl_max, ClMax::Table(_)) {
                    self.cl_max = ClMax::Table(Grid1::empty());
                }
                if let ClMax::Table(t) = &mut self.cl_max {
                    t.read_into(r, "aero.cl_max")?;
                }
            }
            _ => return Err(BundleError::Payload.into()),
        }
        if r.some()? {
            let t = self.trimmed.get_or_insert_with(TrimmedPolar::empty);
            t.alpha_rad.read_into(r, "aero.trimmed.alpha_rad")?;
            t.elevon_rad.read_into(r, "aero.trimmed.elevon_rad")?;
            t.cd.read_into(r, "aero.trimmed.cd")?;
            t.cm.read_into(r, "aero.trimmed.cm")?;
        } else {
            self.trimmed = None;
        }
        Ok(self.check()?)
    }

    /// These aerodynamics, every table and coefficient checked.
    pub fn validated(self) -> Result<Self, FlightError> {
        self.check()?;
        Ok(self)
    }

    /// Checks the polar's coefficients and a constant CLmax against their ranges.
    pub fn check(&self) -> Result<(), FlightError> {
        let p = &self.stick_fixed;
        for (field, value, min, max) in [
            ("aero.cd0_a", p.cd0_a, 0.0, 100.0),
            ("aero.cd0_b", p.cd0_b, -1.0, 0.5),
            ("aero.k1", p.k1, -1.0, 1.0),
            ("aero.k2", p.k2, 1e-4, 10.0),
        ] {
            FlightError::check(field, value, min, max)?;
        }
        if let ClMax::Constant(c) = self.cl_max
            && !(c.is_finite() && c > 0.05 && c < 5.0)
        {
            return Err(FlightError::InvalidParameter {
                field: "aero.cl_max",
                value: c,
                min: 0.05,
                max: 5.0,
            });
        }
        Ok(())
    }

    /// CLmax at a kinematic viscosity (m²/s).
    pub fn cl_max(&self, kinematic_viscosity_m2_s: Real) -> Result<Real, FlightError> {
        match &self.cl_max {
            ClMax::Constant(c) => Ok(*c),
            ClMax::Table(t) => Ok(t.interpolate(kinematic_viscosity_m2_s)?),
        }
    }

    /// Drag coefficient at a CL and Reynolds number: trimmed when `trimmed` and the
    /// tables exist, stick-fixed otherwise.
    pub fn cd(&self, cl: Real, reynolds: Real, trimmed: bool) -> Result<Real, FlightError> {
        match (&self.trimmed, trimmed) {
            (Some(t), true) => {
                let axis = t.cd.y_axis();
                let ln_re = Scalar::min(Scalar::max(Scalar::ln(reynolds), axis.min()), axis.max());
                Ok(t.cd.interpolate(cl, ln_re)?)
            }
            _ => Ok(self.stick_fixed.cd(cl, reynolds)),
        }
    }
}
