use super::{AeroPoint, Flight, aero_point, conditions};
use crate::Real;
use crate::error::FlightError;
use crate::math::Scalar;
use crate::propulsion::CircuitState;
use crate::solve::find_root;
use crate::vehicle::VehicleOf;

/// Steady level flight: `L = W`, `T = D`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Level {
    /// True airspeed, m/s.
    pub airspeed_m_s: Real,
    /// The aerodynamic point.
    pub aero: AeroPoint,
    /// The propulsion circuit at the thrust that holds it.
    pub circuit: CircuitState,
}

/// Steady level flight at an airspeed (m/s), trimmed polar when the vehicle has one.
pub fn steady_level<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    airspeed_m_s: Real,
) -> Result<Level, FlightError> {
    let air = f.air()?;
    let aero = aero_point(v, f, &air, airspeed_m_s, f.weight_n(), true)?;
    let circuit = v
        .powertrain
        .solve_thrust(aero.drag_n, &conditions(f, &air, airspeed_m_s))?;
    Ok(Level {
        airspeed_m_s,
        aero,
        circuit,
    })
}

/// Drag in level flight at an airspeed (m/s), N.
pub fn thrust_required_n<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    airspeed_m_s: Real,
) -> Result<Real, FlightError> {
    let air = f.air()?;
    Ok(aero_point(v, f, &air, airspeed_m_s, f.weight_n(), true)?.drag_n)
}

/// Thrust at an airspeed (m/s) and throttle, N.
pub fn thrust_available_n<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    airspeed_m_s: Real,
    throttle: Real,
) -> Result<Real, FlightError> {
    let air = f.air()?;
    Ok(v.powertrain
        .solve_throttle(throttle, &conditions(f, &air, airspeed_m_s))?
        .thrust_n)
}

/// `√(2W/(ρ·S·CLmax))`, m/s.
pub fn stall_speed_m_s<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
) -> Result<Real, FlightError> {
    let air = f.air()?;
    let cl_max = v.aero.cl_max(air.kinematic_viscosity_m2_s)?;
    Ok(Scalar::sqrt(
        2.0 * f.weight_n() / (air.density_kg_m3 * v.reference_area_m2 * cl_max),
    ))
}

/// The speed of a polar point whose CL depends on the parasite drag, which depends on the
/// speed through the Reynolds number: a short fixed-point iteration (it contracts fast,
/// `CD0` varying as `Re^b` with |b| ≪ 1).
fn polar_point_speed<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    cl_of: fn(&crate::aero::QuadraticPolar, Real) -> Real,
) -> Result<Real, FlightError> {
    let air = f.air()?;
    let p = &v.aero.stick_fixed;
    let cl_max = v.aero.cl_max(air.kinematic_viscosity_m2_s)?;
    let speed = |cl: Real| {
        Scalar::sqrt(2.0 * f.weight_n() / (air.density_kg_m3 * v.reference_area_m2 * cl))
    };
    // A polar point beyond CLmax is flown at CLmax; a hair below, so that rounding
    // cannot tip the point into a stall error.
    let cl_cap = cl_max * 0.999;
    let mut cl = cl_of(p, p.cd0(1e6) + f.cd0_increment).min(cl_cap);
    for _ in 0..8 {
        let re = speed(cl) * v.mac_m / air.kinematic_viscosity_m2_s;
        cl = cl_of(p, p.cd0(re) + f.cd0_increment).min(cl_cap);
    }
    Ok(speed(cl))
}

/// Minimum-power (max `CL^1.5/CD`, stick-fixed) speed, m/s: best endurance, best climb.
pub fn min_power_speed_m_s<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
) -> Result<Real, FlightError> {
    polar_point_speed(v, f, crate::aero::QuadraticPolar::cl_min_power)
}

/// Minimum-thrust (max `CL/CD`, stick-fixed) speed, m/s: best range, best glide.
pub fn min_thrust_speed_m_s<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
) -> Result<Real, FlightError> {
    polar_point_speed(v, f, crate::aero::QuadraticPolar::cl_min_thrust)
}

/// Maximum level speed at a throttle: the highest speed where the thrust available
/// still covers the drag; scanned from stall to the propeller map's limit, then bracketed.
pub fn max_speed<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    throttle: Real,
) -> Result<Level, FlightError> {
    const STEPS: u32 = 48;
    let lo = stall_speed_m_s(v, f)? * 1.001;
    let map = &v.powertrain.drive.propeller;
    let (_, j_max) = map.advance_ratio_range();
    let (_, rpm_max) = map.rpm_range();
    let hi = j_max * rpm_max / 60.0 * map.diameter_m() * 0.999;
    if hi <= lo {
        return Err(FlightError::NoSolution);
    }
    let excess = |speed: Real| -> Result<Real, FlightError> {
        let t = match thrust_available_n(v, f, speed, throttle) {
            Ok(t) => t,
            Err(FlightError::Propulsion(_)) => return Ok(-1.0),
            Err(e) => return Err(e),
        };
        Ok(t - thrust_required_n(v, f, speed)?)
    };
    let mut best = None;
    let mut prev = (lo, excess(lo)?);
    for k in 1..=STEPS {
        let s = lo + (hi - lo) * k as Real / STEPS as Real;
        let e = excess(s)?;
        if prev.1 >= 0.0 && e < 0.0 {
            best = Some((prev.0, s));
        }
        prev = (s, e);
    }
    let (a, b) = best.ok_or(FlightError::NoSolution)?;
    let speed = find_root::<Real, FlightError, _>(excess, a, b, (b - a) * 1e-5, 80)?;
    steady_level(v, f, speed).or_else(|_| steady_level(v, f, a))
}
