//! Point performance (MODELS §9, thesis A.6): a two-degree-of-freedom point mass in the
//! vertical plane, quasi-steady, with the propulsion circuit behind every thrust.

mod breguet;
mod climb;
mod level;
mod turn;

pub use breguet::{Breguet, breguet};
pub use climb::{Climb, Glide, ceiling_m, glide, max_rate_of_climb, steady_climb};
pub use level::{
    Level, max_speed, min_power_speed_m_s, min_thrust_speed_m_s, stall_speed_m_s, steady_level,
    thrust_available_n, thrust_required_n,
};
pub use turn::{Turn, TurnSpec, TurnState, steady_turn};

use crate::Real;
use crate::atmosphere::{self, Air};
use crate::battery::DynamicState;
use crate::error::FlightError;
use crate::propulsion::Conditions;
use crate::vehicle::VehicleOf;

/// Standard gravity, m/s².
pub const G: Real = 9.806_65;

/// Where and how the vehicle flies, beyond its airspeed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flight {
    /// Geopotential altitude, m.
    pub altitude_m: Real,
    /// Sea-level temperature above standard, K.
    pub temperature_offset_k: Real,
    /// Pack capacity already used, A·h.
    pub capacity_used_ah: Real,
    /// Current mass (after any payload drops), kg.
    pub mass_kg: Real,
    /// Added to every drag coefficient (a pod, landing gear …).
    pub cd0_increment: Real,
    /// The cells' dynamic state ([`DynamicState::rest`]: rested, or a static cell model).
    pub cell_state: DynamicState<Real>,
}

impl Flight {
    /// The air the flight is in.
    pub fn air(&self) -> Result<Air, FlightError> {
        Ok(atmosphere::air(self.altitude_m, self.temperature_offset_k)?)
    }

    /// Weight, N.
    pub fn weight_n(&self) -> Real {
        self.mass_kg * G
    }
}

/// Aerodynamic state at one airspeed and lift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroPoint {
    /// Dynamic pressure, Pa.
    pub dynamic_pressure_pa: Real,
    /// Reynolds number on the MAC.
    pub reynolds: Real,
    /// Lift coefficient.
    pub cl: Real,
    /// Drag coefficient.
    pub cd: Real,
    /// Drag, N.
    pub drag_n: Real,
}

/// CL, CD and drag at an airspeed (m/s) for a lift (N); stall is an error.
pub(crate) fn aero_point<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    air: &Air,
    airspeed_m_s: Real,
    lift_n: Real,
    trimmed: bool,
) -> Result<AeroPoint, FlightError> {
    if !(airspeed_m_s.is_finite() && airspeed_m_s > 0.0) {
        return Err(FlightError::InvalidParameter {
            field: "airspeed_m_s",
            value: airspeed_m_s,
            min: 0.0,
            max: Real::MAX,
        });
    }
    let q = 0.5 * air.density_kg_m3 * airspeed_m_s * airspeed_m_s;
    let reynolds = airspeed_m_s * v.mac_m / air.kinematic_viscosity_m2_s;
    let cl = lift_n / (q * v.reference_area_m2);
    let cl_max = v.aero.cl_max(air.kinematic_viscosity_m2_s)?;
    if cl > cl_max {
        return Err(FlightError::Stall { cl, cl_max });
    }
    let cd = v.aero.cd(cl, reynolds, trimmed)? + f.cd0_increment;
    Ok(AeroPoint {
        dynamic_pressure_pa: q,
        reynolds,
        cl,
        cd,
        drag_n: q * v.reference_area_m2 * cd,
    })
}

/// The propulsion conditions at an airspeed: the cells sit at the air's temperature.
pub(crate) fn conditions(f: &Flight, air: &Air, airspeed_m_s: Real) -> Conditions {
    Conditions {
        airspeed_m_s,
        density_kg_m3: air.density_kg_m3,
        capacity_used_ah: f.capacity_used_ah,
        temperature_k: air.temperature_k,
        cell_state: f.cell_state,
    }
}
