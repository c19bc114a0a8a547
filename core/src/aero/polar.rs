use crate::Real;
use crate::error::FlightError;
use crate::math::Scalar;
use crate::table::Grid1;
use serde::{Deserialize, Serialize};

/// Capacity of the trimmed tables' CL axis and of the CLmax table.
pub const TRIM_POINTS: usize = 32;

/// `CD = CD0(Re) + K1·CL + K2·CL²`, with `CD0 = a·Re^b` (b = 0: constant), `Re` on the MAC.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QuadraticPolar {
    /// `a` of `CD0 = a·Re^b`.
    pub cd0_a: Real,
    /// `b` of `CD0 = a·Re^b` (negative: skin friction falls with Reynolds number).
    pub cd0_b: Real,
    pub k1: Real,
    pub k2: Real,
}

/// The maximum lift coefficient: constant, or tabulated against kinematic viscosity
/// (m²/s), which fixes the Reynolds number at stall for a given wing loading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)] // no allocation in core: the table lives inline
pub enum ClMax {
    Constant(Real),
    Table(Grid1<TRIM_POINTS>),
}

/// Trimmed level-flight data against CL: angle of attack (rad), elevon (rad), total CD,
/// Cm about the CG (≈ 0 when trimmed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrimmedPolar {
    pub alpha_rad: Grid1<TRIM_POINTS>,
    pub elevon_rad: Grid1<TRIM_POINTS>,
    pub cd: Grid1<TRIM_POINTS>,
    pub cm: Grid1<TRIM_POINTS>,
}

/// Everything aerodynamic the core needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Aerodynamics {
    pub stick_fixed: QuadraticPolar,
    pub cl_max: ClMax,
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

impl Aerodynamics {
    pub fn validated(self) -> Result<Self, FlightError> {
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
        Ok(self)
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
            (Some(t), true) => Ok(t.cd.interpolate(cl)?),
            _ => Ok(self.stick_fixed.cd(cl, reynolds)),
        }
    }
}
