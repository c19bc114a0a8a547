//! The circuit over many points in one call, one column per stage: what a user sweeps
//! (the Python package's `circuit_sweep`, the loop in Rust). A point the drive cannot
//! reach is NaN in every column, with its reason listed, never dropped silently. Each
//! value is the f32's shortest decimal ([`js`]), as in the CLI's JSON.

use crate::report::{STATE_FIELDS, js, state_values};
use tailless_core::Real;
use tailless_core::battery::DynamicState;
use tailless_core::math::Scalar;
use tailless_core::propulsion::Conditions;
use tailless_core::vehicle::Vehicle;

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

/// The sweep's answer: `values[c][k]` is column [`STATE_FIELDS`]`[c]` at point `k`.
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
        values: STATE_FIELDS.iter().map(|_| Vec::with_capacity(n)).collect(),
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
                for (col, x) in out.values.iter_mut().zip(state_values(&st)) {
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
