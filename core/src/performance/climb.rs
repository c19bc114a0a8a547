use super::{AeroPoint, Flight, aero_point, conditions, min_power_speed_m_s};
use crate::Real;
use crate::error::FlightError;
use crate::math::Scalar;
use crate::propulsion::CircuitState;
use crate::solve::find_root;
use crate::vehicle::VehicleOf;

const HALF_PI: Real = core::f64::consts::FRAC_PI_2 as Real;

/// A steady climb: along the path `T − D − W·sin γ = 0`, normal to it `L = W·cos γ`
/// (the horizontal and vertical balances of MODELS §9, rotated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Climb {
    /// True airspeed, m/s.
    pub airspeed_m_s: Real,
    /// Flight-path angle, rad.
    pub gamma_rad: Real,
    /// Rate of climb, m/s.
    pub rate_of_climb_m_s: Real,
    /// The aerodynamic point.
    pub aero: AeroPoint,
    /// The propulsion circuit at the climb's throttle.
    pub circuit: CircuitState,
}

/// Solves `W·sin γ = T − D(γ)` on `[lo, hi]`: `D` depends on γ through `CL = W·cos γ/(q·S)`.
fn path_angle<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    air: &crate::atmosphere::Air,
    speed: Real,
    thrust_n: Real,
    lo: Real,
    hi: Real,
) -> Result<(Real, AeroPoint), FlightError> {
    let w = f.weight_n();
    let residual = |g: Real| -> Result<Real, FlightError> {
        let a = aero_point(v, f, air, speed, w * Scalar::cos(g), false)?;
        Ok(w * Scalar::sin(g) - (thrust_n - a.drag_n))
    };
    let g = find_root::<Real, FlightError, _>(residual, lo, hi, 1e-6, 80)?;
    Ok((g, aero_point(v, f, air, speed, w * Scalar::cos(g), false)?))
}

/// Steady climb at an airspeed (m/s) and throttle. "Cannot climb" and "vertical" are errors.
pub fn steady_climb<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    airspeed_m_s: Real,
    throttle: Real,
) -> Result<Climb, FlightError> {
    let air = f.air()?;
    let circuit = v
        .powertrain
        .solve_throttle(throttle, &conditions(f, &air, airspeed_m_s))?;
    let t = circuit.thrust_n;
    let w = f.weight_n();
    let level = aero_point(v, f, &air, airspeed_m_s, w, false)?;
    if t <= level.drag_n {
        return Err(FlightError::CannotClimb {
            excess_thrust_n: t - level.drag_n,
        });
    }
    let vertical = aero_point(v, f, &air, airspeed_m_s, 0.0, false)?;
    if t - vertical.drag_n >= w {
        return Err(FlightError::Vertical);
    }
    let (gamma_rad, aero) = path_angle(v, f, &air, airspeed_m_s, t, 0.0, HALF_PI)?;
    Ok(Climb {
        airspeed_m_s,
        gamma_rad,
        rate_of_climb_m_s: airspeed_m_s * Scalar::sin(gamma_rad),
        aero,
        circuit,
    })
}

/// The steepest steady climb rate at a throttle: at the minimum-power speed (stick-fixed).
pub fn max_rate_of_climb<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    throttle: Real,
) -> Result<Climb, FlightError> {
    steady_climb(v, f, min_power_speed_m_s(v, f)?, throttle)
}

/// Service ceiling (m): the altitude where the best climb rate at a throttle falls to
/// `min_rate_m_s` (0.508 m/s = 100 ft/min is the usual definition). Scanned in 250 m
/// steps up to `max_altitude_m`, then bracketed.
pub fn ceiling_m<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    throttle: Real,
    min_rate_m_s: Real,
    max_altitude_m: Real,
) -> Result<Real, FlightError> {
    let rate = |h: Real| -> Result<Real, FlightError> {
        match max_rate_of_climb(
            v,
            &Flight {
                altitude_m: h,
                ..*f
            },
            throttle,
        ) {
            Ok(c) => Ok(c.rate_of_climb_m_s - min_rate_m_s),
            Err(
                FlightError::CannotClimb { .. }
                | FlightError::Propulsion(_)
                | FlightError::Stall { .. },
            ) => Ok(-min_rate_m_s - 1.0),
            Err(e) => Err(e),
        }
    };
    let mut a = f.altitude_m;
    if rate(a)? < 0.0 {
        return Ok(a);
    }
    let mut h = a;
    while h < max_altitude_m {
        h = (h + 250.0).min(max_altitude_m);
        if rate(h)? < 0.0 {
            return find_root::<Real, FlightError, _>(rate, a, h, 0.5, 80);
        }
        a = h;
    }
    Ok(max_altitude_m)
}

/// An unpowered steady glide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Glide {
    /// True airspeed, m/s.
    pub airspeed_m_s: Real,
    /// Negative: descending.
    pub gamma_rad: Real,
    /// Sink rate, m/s (positive down).
    pub sink_rate_m_s: Real,
    /// Horizontal distance per height lost, `−1/tan γ` (= L/D).
    pub glide_ratio: Real,
    /// The aerodynamic point.
    pub aero: AeroPoint,
}

/// The unpowered steady glide at an airspeed (m/s): the climb balance with `T = 0`.
pub fn glide<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    airspeed_m_s: Real,
) -> Result<Glide, FlightError> {
    let air = f.air()?;
    let (gamma_rad, aero) = path_angle(v, f, &air, airspeed_m_s, 0.0, -HALF_PI * 0.999, 0.0)?;
    Ok(Glide {
        airspeed_m_s,
        gamma_rad,
        sink_rate_m_s: -airspeed_m_s * Scalar::sin(gamma_rad),
        glide_ratio: -Scalar::cos(gamma_rad) / Scalar::sin(gamma_rad),
        aero,
    })
}
