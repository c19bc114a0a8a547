//! A propeller's operating point and the air it turns in: what every rotor analysis
//! (the native solver, XROTOR) takes and gives.

/// Thrust (N), torque (N·m), power (W) and the coefficients at one operating point;
/// CT = T/(ρn²D⁴), CP = P/(ρn³D⁵), J = V/(nD), n in rev/s.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Performance {
    pub airspeed_m_s: f64,
    pub rpm: f64,
    pub thrust_n: f64,
    pub torque_nm: f64,
    pub power_w: f64,
    pub efficiency: f64,
    pub ct: f64,
    pub cp: f64,
    pub j: f64,
    /// Elements whose section is stalled (cl at its limit).
    pub stalled_elements: usize,
    /// Elements where no circulation balance was found (their loads are left out).
    pub unsolved_elements: usize,
}

/// The air the propeller turns in.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Air {
    pub density_kg_m3: f64,
    pub viscosity_pa_s: f64,
    pub speed_of_sound_m_s: f64,
}

impl Air {
    /// Sea-level standard air.
    pub const SEA_LEVEL: Air = Air {
        density_kg_m3: 1.225,
        viscosity_pa_s: 1.789_4e-5,
        speed_of_sound_m_s: 340.294,
    };

    /// The standard atmosphere's air (core model) at an altitude (m) and offset (K).
    pub fn standard(altitude_m: f64, temperature_offset_k: f64) -> anyhow::Result<Air> {
        use tailless_core::math::Scalar;
        let a = tailless_core::atmosphere::air(
            Scalar::of(altitude_m),
            Scalar::of(temperature_offset_k),
        )
        .map_err(|e| anyhow::anyhow!("atmosphere: {e}"))?;
        // The shortest decimal of each f32, so 1.225 stays 1.225 and not 1.2250000238.
        let wide = |v: tailless_core::Real| format!("{v}").parse().unwrap_or(v.to_f64());
        Ok(Air {
            density_kg_m3: wide(a.density_kg_m3),
            viscosity_pa_s: wide(a.viscosity_pa_s),
            speed_of_sound_m_s: wide(a.speed_of_sound_m_s),
        })
    }
}
