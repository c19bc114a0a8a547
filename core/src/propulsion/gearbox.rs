use super::check;
use crate::Real;
use crate::error::{BundleError, PropulsionError};
use crate::table::read::Reader;
use serde::{Deserialize, Serialize};

/// A gearbox without slip (14)(15): `Ωp = Ωm/k`, `Qp = Qm·k·η`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gearbox {
    /// Reduction ratio `k = Ωm/Ωp` (1: direct drive).
    pub ratio: Real,
    /// Mechanical efficiency `η` in (0, 1].
    pub efficiency: Real,
}

impl Gearbox {
    /// No gearbox: ratio 1, no loss.
    pub const DIRECT: Gearbox = Gearbox {
        ratio: 1.0,
        efficiency: 1.0,
    };

    /// Reads one from a bundle payload: ratio, then efficiency.
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, BundleError> {
        Ok(Self {
            ratio: r.real()?,
            efficiency: r.real()?,
        })
    }

    /// A gearbox of `ratio` (motor turns per propeller turn) and `efficiency` (0, 1].
    pub fn new(ratio: Real, efficiency: Real) -> Result<Self, PropulsionError> {
        Ok(Self {
            ratio: check("gearbox.ratio", ratio, 0.01, 100.0)?,
            efficiency: check("gearbox.efficiency", efficiency, 0.01, 1.0)?,
        })
    }

    /// Motor speed (rad/s) and torque (N·m) that turn the propeller at `prop_speed_rad_s`
    /// against `prop_torque_nm`.
    pub fn motor_side(&self, prop_speed_rad_s: Real, prop_torque_nm: Real) -> (Real, Real) {
        (
            prop_speed_rad_s * self.ratio,
            prop_torque_nm / (self.ratio * self.efficiency),
        )
    }

    /// Propeller speed (rad/s) and torque (N·m) from the motor's.
    pub fn prop_side(&self, motor_speed_rad_s: Real, motor_torque_nm: Real) -> (Real, Real) {
        (
            motor_speed_rad_s / self.ratio,
            motor_torque_nm * self.ratio * self.efficiency,
        )
    }
}
