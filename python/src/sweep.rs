//! The circuit over numpy arrays: `tailless_flight::sweep::circuit`'s columns, each a
//! numpy array (a value is the f32's shortest decimal: `numpy.float32(x)` gives the
//! core's bits back).

use crate::refused;
use crate::vehicle::Vehicle;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tailless_core::Real;
use tailless_core::atmosphere;
use tailless_core::math::Scalar;
use tailless_flight::report::STATE_FIELDS;
use tailless_flight::sweep::{self, Held, Shared};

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
    let at = Shared {
        density_kg_m3: air.density_kg_m3,
        temperature_k: air.temperature_k,
        capacity_used_ah: Real::of(capacity_used_ah),
    };
    let held = if by_thrust {
        Held::Thrust
    } else {
        Held::Throttle
    };
    let cols = py.detach(|| sweep::circuit(v, speeds, target, held, at));
    let d = PyDict::new(py);
    d.set_item("airspeed_m_s", PyArray1::from_slice(py, speeds))?;
    for (name, col) in STATE_FIELDS.iter().zip(cols.values) {
        d.set_item(*name, PyArray1::from_vec(py, col))?;
    }
    d.set_item("ok", PyArray1::from_vec(py, cols.ok))?;
    d.set_item("skipped", cols.skipped)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(circuit_sweep, m)?)
}
