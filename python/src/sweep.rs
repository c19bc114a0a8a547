//! The circuit over arrays, the loop in Rust: one column per stage, each a numpy array,
//! a point the drive cannot reach NaN with its reason listed (never dropped silently).

use crate::refused;
use crate::vehicle::Vehicle;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tailless_core::Real;
use tailless_core::atmosphere;
use tailless_core::battery::DynamicState;
use tailless_core::math::Scalar;
use tailless_core::propulsion::{CircuitState, Conditions};

/// The columns, in `tailless propulsion --json`'s names and units.
const COLUMNS: [&str; 27] = [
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

/// What the loop gives back before it becomes Python.
struct Columns {
    values: Vec<Vec<f64>>,
    ok: Vec<bool>,
    skipped: Vec<(usize, String)>,
}

/// Each point `k` at `airspeeds[k]` and either `throttles[k]` or `thrusts[k]` (one of
/// them given, of the airspeeds' length), in the air at one altitude.
fn solve(
    v: &tailless_core::vehicle::Vehicle,
    airspeeds: &[f64],
    target: &[f64],
    by_thrust: bool,
    air: (Real, Real, Real),
) -> Columns {
    let pt = v.powertrain();
    let n = airspeeds.len();
    let mut out = Columns {
        values: vec![Vec::with_capacity(n); COLUMNS.len()],
        ok: Vec::with_capacity(n),
        skipped: vec![],
    };
    let (density, temperature, used) = air;
    for (k, (&s, &x)) in airspeeds.iter().zip(target).enumerate() {
        let c = Conditions {
            airspeed_m_s: Real::of(s),
            density_kg_m3: density,
            capacity_used_ah: used,
            temperature_k: temperature,
            cell_state: DynamicState::rest(),
        };
        let solved = if by_thrust {
            pt.solve_thrust(Real::of(x), &c)
        } else {
            pt.solve_throttle(Real::of(x), &c)
        };
        match solved {
            Ok(st) => {
                for (col, x) in out.values.iter_mut().zip(row(&st)) {
                    col.push(x.to_f64());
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

/// The circuit at each airspeed (m/s) and throttle (0–1) or total thrust (N): arrays of
/// one length; one altitude, temperature offset and capacity used for all.
#[pyfunction]
#[pyo3(signature = (vehicle, airspeeds_m_s, throttle = None, thrust_n = None, altitude_m = 0.0, temperature_offset_k = 0.0, capacity_used_ah = 0.0))]
#[allow(clippy::too_many_arguments)]
pub fn circuit_sweep<'py>(
    py: Python<'py>,
    vehicle: &Vehicle,
    airspeeds_m_s: PyReadonlyArray1<'py, f64>,
    throttle: Option<PyReadonlyArray1<'py, f64>>,
    thrust_n: Option<PyReadonlyArray1<'py, f64>>,
    altitude_m: f64,
    temperature_offset_k: f64,
    capacity_used_ah: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let (target, by_thrust) = match (&throttle, &thrust_n) {
        (Some(t), None) => (t, false),
        (None, Some(t)) => (t, true),
        _ => return Err(refused("give a throttle or a thrust_n, not both")),
    };
    let speeds = airspeeds_m_s.as_slice()?;
    let target = target.as_slice()?;
    if speeds.len() != target.len() {
        return Err(refused(format!(
            "airspeeds_m_s has {} points and {} {}: give one of each per point",
            speeds.len(),
            target.len(),
            if by_thrust { "thrust_n" } else { "throttle" }
        )));
    }
    let v = vehicle.session.vehicle().map_err(refused)?;
    let air =
        atmosphere::air(Real::of(altitude_m), Real::of(temperature_offset_k)).map_err(refused)?;
    let air = (
        air.density_kg_m3,
        air.temperature_k,
        Real::of(capacity_used_ah),
    );
    let cols = py.detach(|| solve(v, speeds, target, by_thrust, air));
    let d = PyDict::new(py);
    d.set_item("airspeed_m_s", PyArray1::from_slice(py, speeds))?;
    for (name, col) in COLUMNS.iter().zip(cols.values) {
        d.set_item(*name, PyArray1::from_vec(py, col))?;
    }
    d.set_item("ok", PyArray1::from_vec(py, cols.ok))?;
    d.set_item("skipped", cols.skipped)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(circuit_sweep, m)?)
}
