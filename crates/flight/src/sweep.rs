//! The circuit over many points in one call, one column per stage: what a user sweeps
//! (the Python package's `circuit_sweep`, the loop in Rust). A point the drive cannot
//! reach is NaN in every column, with its reason listed, never dropped silently. Each
//! value is the f32's shortest decimal ([`js`]), as in the CLI's JSON.

use crate::report::js;
use tailless_core::Real;
use tailless_core::battery::DynamicState;
use tailless_core::math::Scalar;
use tailless_core::propulsion::{CircuitState, Conditions};
use tailless_core::vehicle::Vehicle;

/// The columns, in `tailless propulsion --json`'s names and units.
pub const COLUMNS: [&str; 27] = [
    "pack_current_a",
    "pack_voltage_v",
    "cell_current_a",
    "cell_voltage_v",
    "secondary_current_a",
    "esc_current_a",
    "esc_voltage_v",
    "esc_efficiency",
    "throttle",
    "motor_current_a",
    "motor_voltage_v",
    "motor_efficiency",
    "motor_rpm",
    "motor_torque_nm",
    "prop_rpm",
    "prop_torque_nm",
    "prop_efficiency",
    "advance_ratio",
    "thrust_n",
    "thrust_per_drive_n",
    "shaft_power_w",
    "electrical_power_w",
    "battery_loss_w",
    "wire_loss_w",
    "esc_loss_w",
    "motor_loss_w",
    "gearbox_loss_w",
];

fn row(s: &CircuitState) -> [Real; 27] {
    [
        s.pack_current_a,
        s.pack_voltage_v,
        s.cell_current_a,
        s.cell_voltage_v,
        s.secondary_current_a,
        s.esc_current_a,
        s.esc_voltage_v,
        s.esc_efficiency,
        s.throttle,
        s.motor_current_a,
        s.motor_voltage_v,
        s.motor_efficiency,
        s.motor_rpm,
        s.motor_torque_nm,
        s.prop_rpm,
        s.prop_torque_nm,
        s.prop_efficiency,
        s.advance_ratio,
        s.thrust_n,
        s.thrust_per_drive_n,
        s.shaft_power_w,
        s.electrical_power_w,
        s.battery_loss_w,
        s.wire_loss_w,
        s.esc_loss_w,
        s.motor_loss_w,
        s.gearbox_loss_w,
    ]
}

/// What each point is held to: a throttle (0–1) or a total thrust (N).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Held {
    Throttle,
    Thrust,
}

/// The air and the pack all the points share.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shared {
    pub density_kg_m3: Real,
    pub temperature_k: Real,
    pub capacity_used_ah: Real,
}

/// The sweep's answer: `values[c][k]` is column [`COLUMNS`]`[c]` at point `k`.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    pub values: Vec<Vec<f64>>,
    pub ok: Vec<bool>,
    /// (point, the core's reason) for each point not reached.
    pub skipped: Vec<(usize, String)>,
}

/// Point `k` at `airspeeds_m_s[k]` and `targets[k]` (a throttle or a thrust, as `held`);
/// the two of one length (the shorter sets it).
pub fn circuit(
    v: &Vehicle,
    airspeeds_m_s: &[f64],
    targets: &[f64],
    held: Held,
    at: Shared,
) -> Columns {
    let pt = v.powertrain();
    let n = airspeeds_m_s.len().min(targets.len());
    let mut out = Columns {
        values: COLUMNS.iter().map(|_| Vec::with_capacity(n)).collect(),
        ok: Vec::with_capacity(n),
        skipped: vec![],
    };
    for (k, (&s, &x)) in airspeeds_m_s.iter().zip(targets).enumerate() {
        let c = Conditions {
            airspeed_m_s: Real::of(s),
            density_kg_m3: at.density_kg_m3,
            capacity_used_ah: at.capacity_used_ah,
            temperature_k: at.temperature_k,
            cell_state: DynamicState::rest(),
        };
        let solved = match held {
            Held::Thrust => pt.solve_thrust(Real::of(x), &c),
            Held::Throttle => pt.solve_throttle(Real::of(x), &c),
        };
        match solved {
            Ok(st) => {
                for (col, x) in out.values.iter_mut().zip(row(&st)) {
                    col.push(js(x));
                }
                out.ok.push(true);
            }
            Err(e) => {
                for col in &mut out.values {
                    col.push(f64::NAN);
                }
                out.ok.push(false);
                out.skipped.push((k, e.to_string()));
            }
        }
    }
    out
}
