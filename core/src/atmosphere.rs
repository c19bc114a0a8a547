//! The 1976 US Standard Atmosphere (ISA) from −1 km to 47 km geopotential altitude,
//! with a sea-level temperature offset (MODELS §1).
//!
//! A temperature offset shifts the temperature and keeps the standard pressure at the
//! same geopotential altitude; density follows from the gas law (thesis eq. 40).

use crate::Real;
use crate::error::AtmosphereError;
use crate::math::Scalar;

/// Specific gas constant of dry air, J/(kg·K).
pub const GAS_CONSTANT_J_KG_K: f64 = 287.052_87;
/// Standard gravity, m/s².
pub const G0_M_S2: f64 = 9.806_65;
/// Ratio of specific heats of air.
pub const GAMMA_AIR: f64 = 1.4;
/// Sutherland reference viscosity (Pa·s) at `SUTHERLAND_TREF_K`, as the thesis uses it
/// (3.62e-7 lbf·s/ft²).
pub const SUTHERLAND_MU0_PA_S: f64 = 1.7333e-5;
/// Sutherland's reference temperature, K.
pub const SUTHERLAND_TREF_K: f64 = 288.15;
/// Sutherland's constant, K.
pub const SUTHERLAND_S_K: f64 = 110.4;

/// Lowest geopotential altitude modelled, m (below the Dead Sea shore).
pub const MIN_ALTITUDE_M: f64 = -1000.0;
/// Top of the modelled layers (the 47 km stratopause base), m.
pub const MAX_ALTITUDE_M: f64 = 47_000.0;
/// Allowed sea-level temperature offset, K (either sign).
pub const MAX_TEMPERATURE_OFFSET_K: f64 = 100.0;

/// One layer: base geopotential altitude (m), base temperature (K), lapse rate (K/m),
/// base pressure (Pa). The base pressures are the ones this file's own constants imply
/// (they round to the COESA 1976 table), so pressure is continuous across layer bases
/// to the last bit instead of jumping by a table's rounding.
struct Layer {
    base_m: f64,
    base_t_k: f64,
    lapse_k_m: f64,
    base_p_pa: f64,
}

const LAYERS: [Layer; 4] = [
    Layer {
        base_m: 0.0,
        base_t_k: 288.15,
        lapse_k_m: -0.0065,
        base_p_pa: 101_325.0,
    },
    Layer {
        base_m: 11_000.0,
        base_t_k: 216.65,
        lapse_k_m: 0.0,
        base_p_pa: 22_632.040,
    },
    Layer {
        base_m: 20_000.0,
        base_t_k: 216.65,
        lapse_k_m: 0.001,
        base_p_pa: 5_474.877_4,
    },
    Layer {
        base_m: 32_000.0,
        base_t_k: 228.65,
        lapse_k_m: 0.0028,
        base_p_pa: 868.015_78,
    },
];

/// The state of the air at one altitude.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Air {
    /// Geopotential altitude, m.
    pub altitude_m: Real,
    /// Static temperature, K.
    pub temperature_k: Real,
    /// Static pressure, Pa.
    pub pressure_pa: Real,
    /// Density, kg/m³.
    pub density_kg_m3: Real,
    /// Dynamic viscosity, Pa·s.
    pub viscosity_pa_s: Real,
    /// Kinematic viscosity, m²/s.
    pub kinematic_viscosity_m2_s: Real,
    /// Speed of sound, m/s.
    pub speed_of_sound_m_s: Real,
}

/// The air at geopotential `altitude_m` on a day whose sea-level temperature is
/// `temperature_offset_k` above standard.
///
/// ```
/// use tailless_core::atmosphere::air;
/// // ISA at 1000 m: 288.15 − 6.5 K = 281.65 K, 89 875 Pa, 1.1117 kg/m³.
/// let a = air(1000.0, 0.0)?;
/// assert!((a.temperature_k - 281.65).abs() < 1e-3);
/// assert!((a.density_kg_m3 - 1.1117).abs() < 1e-4);
/// // 10 K warmer at every altitude: thinner air.
/// assert!(air(1000.0, 10.0)?.density_kg_m3 < a.density_kg_m3);
/// // Outside the model's range it says so, with the range.
/// assert!(air(90_000.0, 0.0).is_err());
/// # Ok::<(), tailless_core::AtmosphereError>(())
/// ```
pub fn air(altitude_m: Real, temperature_offset_k: Real) -> Result<Air, AtmosphereError> {
    if !altitude_m.is_finite() {
        return Err(AtmosphereError::NonFinite {
            field: "altitude_m",
        });
    }
    if !temperature_offset_k.is_finite() {
        return Err(AtmosphereError::NonFinite {
            field: "temperature_offset_k",
        });
    }
    let (min_m, max_m) = (Real::of(MIN_ALTITUDE_M), Real::of(MAX_ALTITUDE_M));
    if altitude_m < min_m || altitude_m > max_m {
        return Err(AtmosphereError::AltitudeOutOfRange {
            altitude_m,
            min_m,
            max_m,
        });
    }
    let max_k = Real::of(MAX_TEMPERATURE_OFFSET_K);
    if temperature_offset_k.abs() > max_k {
        return Err(AtmosphereError::TemperatureOffsetOutOfRange {
            offset_k: temperature_offset_k,
            min_k: -max_k,
            max_k,
        });
    }
    let layer = LAYERS
        .iter()
        .rev()
        .find(|l| Real::of(l.base_m) <= altitude_m);
    let layer = layer.unwrap_or(&LAYERS[0]);
    let r = Real::of(GAS_CONSTANT_J_KG_K);
    let g0 = Real::of(G0_M_S2);
    let dh = altitude_m - Real::of(layer.base_m);
    let tb = Real::of(layer.base_t_k);
    let lapse = Real::of(layer.lapse_k_m);
    let t_std = tb + lapse * dh;
    let ratio = if layer.lapse_k_m == 0.0 {
        Scalar::exp(-g0 * dh / (r * tb))
    } else {
        Scalar::powf(t_std / tb, -g0 / (r * lapse))
    };
    let pressure_pa = Real::of(layer.base_p_pa) * ratio;
    let temperature_k = t_std + temperature_offset_k;
    let density_kg_m3 = pressure_pa / (r * temperature_k);
    let viscosity_pa_s = sutherland(temperature_k);
    Ok(Air {
        altitude_m,
        temperature_k,
        pressure_pa,
        density_kg_m3,
        viscosity_pa_s,
        kinematic_viscosity_m2_s: viscosity_pa_s / density_kg_m3,
        speed_of_sound_m_s: Scalar::sqrt(Real::of(GAMMA_AIR) * r * temperature_k),
    })
}

/// Dynamic viscosity of air at `temperature_k` by Sutherland's law (eq. 41), Pa·s.
pub fn sutherland(temperature_k: Real) -> Real {
    let tref = Real::of(SUTHERLAND_TREF_K);
    let s = Real::of(SUTHERLAND_S_K);
    Real::of(SUTHERLAND_MU0_PA_S) * Scalar::powf(temperature_k / tref, 1.5) * (tref + s)
        / (temperature_k + s)
}
