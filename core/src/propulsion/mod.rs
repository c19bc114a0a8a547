//! The electric drive: battery → wires → ESC → motor → gearbox → propeller
//! (MODELS §3, §4; thesis ch. 7), and the circuit that ties them to the pack.
//!
//! Speeds are in rad/s inside (`*_rad_s`); users' RPM converts once at the boundary
//! ([`rpm_to_rad_s`]). Motor `Kv` is stored in rad/(s·V).

mod circuit;
mod esc;
mod gearbox;
mod motor;
mod propeller;
mod wire;

pub use circuit::{
    CircuitState, Conditions, Drive, DriveOf, Powertrain, PowertrainOf, RatingFlags,
};
pub use esc::{Esc, EscEfficiency, esc_resistance_from_rating_ohm};
pub use gearbox::Gearbox;
pub use motor::{Motor, MotorState};
pub use propeller::{MAP_ADVANCE_RATIOS, MAP_SPEEDS, PropellerMap, PropellerMapOf, PropellerPoint};
pub use wire::Wire;

use crate::Real;
use crate::error::PropulsionError;

/// rev/min → rad/s.
pub fn rpm_to_rad_s(rpm: Real) -> Real {
    rpm * (core::f64::consts::PI / 30.0) as Real
}

/// rad/s → rev/min.
pub fn rad_s_to_rpm(rad_s: Real) -> Real {
    rad_s * (30.0 / core::f64::consts::PI) as Real
}

/// `value` if it is finite and in `[min, max]`, else the error naming `field`.
#[inline(always)]
pub(crate) fn check(
    field: &'static str,
    value: Real,
    min: Real,
    max: Real,
) -> Result<Real, PropulsionError> {
    crate::error::in_range(field, value, min, max)
}
