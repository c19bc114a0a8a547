use super::check;
use crate::Real;
use crate::error::BundleError;
use crate::error::PropulsionError;
use crate::table::read::Reader;
use serde::{Deserialize, Serialize};

/// A DC-equivalent brushless motor: QPROP's first-order model (16)(17) with the
/// higher-order terms (18)(19): `R(I) = R0 + R2·I²`, `I0(Ω) = i0 + i1·Ω + i2·Ω²`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Motor {
    /// Speed constant `Kv`, rad/(s·V) (users' RPM/V × π/30).
    pub kv_rad_s_per_v: Real,
    /// Winding resistance `R0`, Ω.
    pub resistance_ohm: Real,
    /// Quadratic resistance term `R2`, Ω/A².
    pub resistance_r2_ohm_per_a2: Real,
    /// No-load current `i0`, A.
    pub no_load_current_a: Real,
    /// Linear no-load term `i1`, A·s/rad.
    pub no_load_i1_a_s_per_rad: Real,
    /// Quadratic no-load term `i2`, A·s²/rad².
    pub no_load_i2_a_s2_per_rad2: Real,
    /// Rated maximum current, A.
    pub max_current_a: Real,
}

/// The motor at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorState {
    /// Shaft speed, rad/s.
    pub speed_rad_s: Real,
    /// Shaft torque, N·m.
    pub torque_nm: Real,
    /// Current, A.
    pub current_a: Real,
    /// Terminal voltage `Ω/Kv + I·R(I)`, V.
    pub voltage_v: Real,
    /// Shaft power `Ω·Q`, W.
    pub shaft_power_w: Real,
    /// Electrical power `V·I`, W.
    pub electrical_power_w: Real,
    /// `shaft/electrical`; 0 when there is no shaft power.
    pub efficiency: Real,
}

impl Motor {
    /// Reads one from a bundle payload, field by field in the order declared above
    /// (postcard's layout of the serde derive; the load round-trip tests keep them in step).
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, BundleError> {
        Ok(Self {
            kv_rad_s_per_v: r.real()?,
            resistance_ohm: r.real()?,
            resistance_r2_ohm_per_a2: r.real()?,
            no_load_current_a: r.real()?,
            no_load_i1_a_s_per_rad: r.real()?,
            no_load_i2_a_s2_per_rad2: r.real()?,
            max_current_a: r.real()?,
        })
    }

    /// The first-order motor of a datasheet: Kv in RPM/V, resistance Ω, no-load current A.
    pub fn first_order(
        kv_rpm_per_v: Real,
        resistance_ohm: Real,
        no_load_current_a: Real,
        max_current_a: Real,
    ) -> Result<Self, PropulsionError> {
        Self {
            kv_rad_s_per_v: check("motor.kv_rpm_per_v", kv_rpm_per_v, 1.0, 1e5)?
                * (core::f64::consts::PI / 30.0) as Real,
            resistance_ohm,
            resistance_r2_ohm_per_a2: 0.0,
            no_load_current_a,
            no_load_i1_a_s_per_rad: 0.0,
            no_load_i2_a_s2_per_rad2: 0.0,
            max_current_a,
        }
        .validated()
    }

    /// Checks every parameter's range.
    pub fn validated(self) -> Result<Self, PropulsionError> {
        check("motor.kv_rad_s_per_v", self.kv_rad_s_per_v, 0.1, 1e4)?;
        check("motor.resistance_ohm", self.resistance_ohm, 0.0, 100.0)?;
        check(
            "motor.resistance_r2_ohm_per_a2",
            self.resistance_r2_ohm_per_a2,
            0.0,
            1.0,
        )?;
        check(
            "motor.no_load_current_a",
            self.no_load_current_a,
            0.0,
            100.0,
        )?;
        check(
            "motor.no_load_i1_a_s_per_rad",
            self.no_load_i1_a_s_per_rad,
            0.0,
            1.0,
        )?;
        check(
            "motor.no_load_i2_a_s2_per_rad2",
            self.no_load_i2_a_s2_per_rad2,
            0.0,
            1.0,
        )?;
        check("motor.max_current_a", self.max_current_a, 0.01, 1e4)?;
        Ok(self)
    }

    /// Kv in RPM/V.
    pub fn kv_rpm_per_v(&self) -> Real {
        self.kv_rad_s_per_v * (30.0 / core::f64::consts::PI) as Real
    }

    /// The current, voltage and powers that hold `speed_rad_s` against `torque_nm`
    /// (torque ≥ 0: the motor drives; negative torque is windmilling, not modelled).
    pub fn operate(
        &self,
        speed_rad_s: Real,
        torque_nm: Real,
    ) -> Result<MotorState, PropulsionError> {
        check("motor speed_rad_s", speed_rad_s, 0.0, 1e5)?;
        check("motor torque_nm", torque_nm, 0.0, 1e4)?;
        let w = speed_rad_s;
        let i0 = self.no_load_current_a
            + self.no_load_i1_a_s_per_rad * w
            + self.no_load_i2_a_s2_per_rad2 * w * w;
        let current_a = self.kv_rad_s_per_v * torque_nm + i0;
        let r = self.resistance_ohm + self.resistance_r2_ohm_per_a2 * current_a * current_a;
        let voltage_v = w / self.kv_rad_s_per_v + current_a * r;
        let shaft_power_w = w * torque_nm;
        let electrical_power_w = voltage_v * current_a;
        let efficiency = if electrical_power_w > 0.0 {
            shaft_power_w / electrical_power_w
        } else {
            0.0
        };
        Ok(MotorState {
            speed_rad_s,
            torque_nm,
            current_a,
            voltage_v,
            shaft_power_w,
            electrical_power_w,
            efficiency,
        })
    }
}
