use super::check;
use crate::Real;
use crate::error::BundleError;
use crate::error::PropulsionError;
use crate::math::Scalar;
use crate::table::read::Reader;
use serde::{Deserialize, Serialize};

/// The leads between pack and ESC (22)–(25): copper by default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wire {
    /// Total conductor length, both leads, m.
    pub length_m: Real,
    /// Conductor diameter, m.
    pub diameter_m: Real,
    /// Resistivity `ε0` at the reference temperature, Ω·m (copper 15.4e-9 at 0 °C).
    pub resistivity_ohm_m: Real,
    /// Temperature coefficient `α`, 1/K (copper 0.00451).
    pub temperature_coefficient_per_k: Real,
    /// Self-heating `kw`, K/A² (usually 0).
    pub heating_k_per_a2: Real,
    /// Reference temperature `T0` of `ε0`, K.
    pub reference_temperature_k: Real,
    /// Conductor density, kg/m³ (copper 8960).
    pub density_kg_m3: Real,
    /// Ampacity, A: given, or from the silicone-wire fit (25) of the diameter.
    pub ampacity_a: Real,
}

const INCH_M: Real = 0.0254;
/// Fit (25): `aw = 1367.7·D² + 590.74·D`, `D` in inches, `aw` in A (R² 0.9989).
const AMP_D2: Real = 1367.7;
const AMP_D1: Real = 590.74;

impl Wire {
    /// Reads one from a bundle payload, field by field in the order declared above
    /// (postcard's layout of the serde derive; the load round-trip tests keep them in step).
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, BundleError> {
        Ok(Self {
            length_m: r.real()?,
            diameter_m: r.real()?,
            resistivity_ohm_m: r.real()?,
            temperature_coefficient_per_k: r.real()?,
            heating_k_per_a2: r.real()?,
            reference_temperature_k: r.real()?,
            density_kg_m3: r.real()?,
            ampacity_a: r.real()?,
        })
    }

    /// Copper leads of a length (m) and diameter (m), ampacity from (25).
    pub fn copper(length_m: Real, diameter_m: Real) -> Result<Self, PropulsionError> {
        Self {
            length_m,
            diameter_m,
            resistivity_ohm_m: 15.4e-9,
            temperature_coefficient_per_k: 0.004_51,
            heating_k_per_a2: 0.0,
            reference_temperature_k: 273.15,
            density_kg_m3: 8960.0,
            ampacity_a: Self::ampacity_from_diameter_a(diameter_m),
        }
        .validated()
    }

    /// This wire, its resistance and ampacity checked.
    pub fn validated(self) -> Result<Self, PropulsionError> {
        check("wire.length_m", self.length_m, 0.0, 100.0)?;
        check("wire.diameter_m", self.diameter_m, 1e-5, 0.05)?;
        check("wire.resistivity_ohm_m", self.resistivity_ohm_m, 1e-9, 1e-5)?;
        check(
            "wire.temperature_coefficient_per_k",
            self.temperature_coefficient_per_k,
            0.0,
            0.1,
        )?;
        check("wire.heating_k_per_a2", self.heating_k_per_a2, 0.0, 10.0)?;
        check(
            "wire.reference_temperature_k",
            self.reference_temperature_k,
            100.0,
            500.0,
        )?;
        check("wire.density_kg_m3", self.density_kg_m3, 100.0, 30_000.0)?;
        check("wire.ampacity_a", self.ampacity_a, 0.01, 1e5)?;
        Ok(self)
    }

    /// Resistance (Ω) at a current (A) and ambient temperature (K), (22)(23).
    pub fn resistance_ohm(&self, current_a: Real, temperature_k: Real) -> Real {
        let rise = temperature_k - self.reference_temperature_k
            + self.heating_k_per_a2 * current_a * current_a;
        let eps = self.resistivity_ohm_m * (1.0 + self.temperature_coefficient_per_k * rise);
        4.0 * eps * self.length_m
            / (core::f64::consts::PI as Real * self.diameter_m * self.diameter_m)
    }

    /// Conductor mass, kg (24).
    pub fn mass_kg(&self) -> Real {
        self.density_kg_m3
            * self.length_m
            * core::f64::consts::PI as Real
            * self.diameter_m
            * self.diameter_m
            / 4.0
    }

    /// Ampacity (A) of a silicone-insulated wire of this diameter (m), fit (25).
    pub fn ampacity_from_diameter_a(diameter_m: Real) -> Real {
        let d = diameter_m / INCH_M;
        AMP_D2 * d * d + AMP_D1 * d
    }

    /// The diameter (m) whose ampacity is `ampacity_a` (A): (25) solved for `D`.
    pub fn diameter_from_ampacity_m(ampacity_a: Real) -> Real {
        let disc = AMP_D1 * AMP_D1 + 4.0 * AMP_D2 * ampacity_a.max(0.0);
        (Scalar::sqrt(disc) - AMP_D1) / (2.0 * AMP_D2) * INCH_M
    }
}
