//! What the aircraft needs from its pack to stay up: the electric power of level flight at
//! the minimum-power speed (loiter) and at the minimum-drag speed (best range, still air),
//! by altitude, from the vehicle's own tables — computed once when the estimator is made,
//! so an update only interpolates (the vehicle's 11 KB of tables need not stay in RAM).

use crate::Real;
use crate::battery::DynamicState;
use crate::error::FlightError;
use crate::performance::{
    Flight, min_power_speed_m_s, min_thrust_speed_m_s, stall_speed_m_s, steady_level,
};
use crate::vehicle::VehicleOf;

/// A loiter or a cruise no slower than this multiple of the stall speed: the
/// minimum-power speed of a flying wing's polar often lies at or past CLmax, where no
/// autopilot flies.
pub const LOITER_STALL_MARGIN: Real = 1.3;

/// Altitudes of the table, m: sea level to 3500 m, where a small electric wing flies.
pub const ALTITUDES: usize = 8;
const ALTITUDE_STEP_M: Real = 500.0;

/// The two speeds' airspeed (m/s) and pack power (W) at each tabulated altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightPower {
    /// Altitudes solved (from sea level up, [`ALTITUDE_STEP_M`] apart): fewer than
    /// [`ALTITUDES`] where the vehicle cannot fly level higher up.
    levels: usize,
    loiter_speed_m_s: [Real; ALTITUDES],
    loiter_power_w: [Real; ALTITUDES],
    cruise_speed_m_s: [Real; ALTITUDES],
    cruise_power_w: [Real; ALTITUDES],
    /// The mass the table is for, kg.
    pub mass_kg: Real,
}

/// Level flight's needs at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Needs {
    /// Minimum-power airspeed, m/s.
    pub loiter_speed_m_s: Real,
    /// Pack power at it, W.
    pub loiter_power_w: Real,
    /// Best-range airspeed, m/s.
    pub cruise_speed_m_s: Real,
    /// Pack power at it, W.
    pub cruise_power_w: Real,
}

impl FlightPower {
    /// The table for the vehicle at `mass_kg` in the standard atmosphere, the pack half
    /// used (its power at a mid-flight voltage), loitering at the minimum-power speed or
    /// [`LOITER_STALL_MARGIN`] × stall, whichever is faster. An error when not even sea
    /// level solves.
    pub fn of<const NJ: usize, const NR: usize>(
        v: &VehicleOf<NJ, NR>,
        mass_kg: Real,
    ) -> Result<Self, FlightError> {
        Self::with_loiter_speed(v, mass_kg, None)
    }

    /// As [`FlightPower::of`], loitering at a set true airspeed (m/s) where given: the
    /// speed the autopilot's loiter flies.
    pub fn with_loiter_speed<const NJ: usize, const NR: usize>(
        v: &VehicleOf<NJ, NR>,
        mass_kg: Real,
        loiter_speed_m_s: Option<Real>,
    ) -> Result<Self, FlightError> {
        let half = 0.5
            * v.powertrain().pack().cell().rated_capacity_ah()
            * Real::from(v.powertrain().pack().parallel());
        let mut t = Self {
            levels: 0,
            loiter_speed_m_s: [0.0; ALTITUDES],
            loiter_power_w: [0.0; ALTITUDES],
            cruise_speed_m_s: [0.0; ALTITUDES],
            cruise_power_w: [0.0; ALTITUDES],
            mass_kg,
        };
        for k in 0..ALTITUDES {
            let f = Flight {
                altitude_m: k as Real * ALTITUDE_STEP_M,
                temperature_offset_k: 0.0,
                capacity_used_ah: half,
                mass_kg,
                cd0_increment: 0.0,
                cell_state: DynamicState::rest(),
            };
            let point = |speed: Real| -> Result<(Real, Real), FlightError> {
                let l = steady_level(v, &f, speed)?;
                Ok((speed, l.circuit.electrical_power_w))
            };
            let loiter = match loiter_speed_m_s {
                Some(s) => Ok(s),
                None => min_power_speed_m_s(v, &f)
                    .and_then(|s| Ok(s.max(LOITER_STALL_MARGIN * stall_speed_m_s(v, &f)?))),
            };
            // Best range flies the minimum-drag speed, with the same margin over stall.
            let cruise = min_thrust_speed_m_s(v, &f)
                .and_then(|s| Ok(s.max(LOITER_STALL_MARGIN * stall_speed_m_s(v, &f)?)));
            let solved = loiter
                .and_then(point)
                .and_then(|lo| Ok((lo, cruise.and_then(point)?)));
            match solved {
                Ok(((vl, pl), (vc, pc))) => {
                    let put = |a: &mut [Real; ALTITUDES], x: Real| {
                        if let Some(s) = a.get_mut(k) {
                            *s = x;
                        }
                    };
                    put(&mut t.loiter_speed_m_s, vl);
                    put(&mut t.loiter_power_w, pl);
                    put(&mut t.cruise_speed_m_s, vc);
                    put(&mut t.cruise_power_w, pc);
                    t.levels = k + 1;
                }
                Err(e) if k == 0 => return Err(e),
                Err(_) => break,
            }
        }
        Ok(t)
    }

    /// The needs at an altitude (m), linear between the tabulated ones and held beyond
    /// them (below sea level, above the highest solved).
    pub fn at(&self, altitude_m: Real) -> Needs {
        let top = self.levels.saturating_sub(1);
        let x = (altitude_m / ALTITUDE_STEP_M).clamp(0.0, top as Real);
        let k = (x as usize).min(top.saturating_sub(1));
        let w = if top == 0 { 0.0 } else { x - k as Real };
        let lerp = |a: &[Real; ALTITUDES]| {
            let lo = a.get(k).copied().unwrap_or(0.0);
            let hi = a.get(k + 1).copied().unwrap_or(lo);
            lo + w * (hi - lo)
        };
        Needs {
            loiter_speed_m_s: lerp(&self.loiter_speed_m_s),
            loiter_power_w: lerp(&self.loiter_power_w),
            cruise_speed_m_s: lerp(&self.cruise_speed_m_s),
            cruise_power_w: lerp(&self.cruise_power_w),
        }
    }

    /// The highest altitude tabulated, m.
    pub fn ceiling_m(&self) -> Real {
        self.levels.saturating_sub(1) as Real * ALTITUDE_STEP_M
    }
}
