use super::check;
use crate::Real;
use crate::error::{BundleError, PropulsionError};
use crate::math::Scalar;
use crate::table::read::Reader;
use serde::{Deserialize, Serialize};

/// How the ESC's efficiency is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum EscEfficiency {
    /// The same efficiency at every operating point (0.95–1.0 at full throttle).
    Constant(Real),
    /// Gong et al.'s throttle-dependent form (20):
    /// `η = δ·(a1·E + a0) + b·I + c1·E + c0`, `E` the ESC input voltage (V), `I` its
    /// current (A), `δ` the throttle.
    Throttle {
        /// `a1`, 1/V.
        a1_per_v: Real,
        /// `a0`.
        a0: Real,
        /// `b`, 1/A.
        b_per_a: Real,
        /// `c1`, 1/V.
        c1_per_v: Real,
        /// `c0`.
        c0: Real,
    },
}

/// An electronic speed controller: an efficiency model, a series resistance, a rating.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Esc {
    /// Its efficiency law.
    pub efficiency: EscEfficiency,
    /// Series resistance, Ω (see [`esc_resistance_from_rating_ohm`] when unknown).
    pub resistance_ohm: Real,
    /// Rated maximum current, A.
    pub max_current_a: Real,
}

/// ESC resistance from its current rating (21), after eCalc: `0.1589·Imax^−0.905` Ω.
pub fn esc_resistance_from_rating_ohm(max_current_a: Real) -> Real {
    0.1589 * Scalar::powf(max_current_a, -0.905)
}

impl Esc {
    /// Reads one from a bundle payload: the efficiency model (its variant's index, then
    /// its fields), the resistance, the rating.
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, BundleError> {
        let efficiency = match r.varint()? {
            0 => EscEfficiency::Constant(r.real()?),
            1 => EscEfficiency::Throttle {
                a1_per_v: r.real()?,
                a0: r.real()?,
                b_per_a: r.real()?,
                c1_per_v: r.real()?,
                c0: r.real()?,
            },
            _ => return Err(BundleError::Payload),
        };
        Ok(Self {
            efficiency,
            resistance_ohm: r.real()?,
            max_current_a: r.real()?,
        })
    }

    /// This ESC, its law and resistance checked.
    pub fn validated(self) -> Result<Self, PropulsionError> {
        if let EscEfficiency::Constant(e) = self.efficiency {
            check("esc.efficiency", e, 0.01, 1.0)?;
        }
        check("esc.resistance_ohm", self.resistance_ohm, 0.0, 10.0)?;
        check("esc.max_current_a", self.max_current_a, 0.01, 1e4)?;
        Ok(self)
    }

    /// Efficiency at a throttle, input voltage (V) and current (A); an error when the
    /// throttle model leaves (0, 1].
    pub fn efficiency_at(
        &self,
        throttle: Real,
        voltage_v: Real,
        current_a: Real,
    ) -> Result<Real, PropulsionError> {
        let e = match self.efficiency {
            EscEfficiency::Constant(e) => e,
            EscEfficiency::Throttle {
                a1_per_v,
                a0,
                b_per_a,
                c1_per_v,
                c0,
            } => {
                throttle * (a1_per_v * voltage_v + a0)
                    + b_per_a * current_a
                    + c1_per_v * voltage_v
                    + c0
            }
        };
        if e.is_finite() && e > 0.0 && e <= 1.0 {
            Ok(e)
        } else {
            Err(PropulsionError::EscEfficiencyOutOfRange { efficiency: e })
        }
    }
}
