//! The on-board remaining-endurance estimator, stepped over arrays of samples: the
//! estimator an autopilot makes through the C ABI (`tailless_estimator_init`), the same
//! answers.

use crate::refused;
use crate::vehicle::Vehicle;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tailless_core::Real;
use tailless_core::estimator::{Estimate, Estimator as Core, Measurement};
use tailless_core::math::Scalar;
use tailless_core::vehicle::VehicleStore;

/// The estimator for a vehicle's cells (wired as its bundle says, or `series`S
/// `parallel`P), the vehicle's flight needs computed once.
#[pyclass(module = "tailless._native")]
pub struct Estimator {
    inner: Box<Core>,
}

/// Each estimate field, its name (and unit) as `Estimate` has it.
fn fields(e: &Estimate) -> [(&'static str, f64); 29] {
    // As the CLI's JSON gives an f32: its shortest decimal (`numpy.float32` of it is the
    // core's bits).
    let r = tailless_flight::report::js;
    [
        ("time_s", e.time_s),
        ("charge_used_ah", e.charge_used_ah),
        ("charge_used_sigma_ah", r(e.charge_used_sigma_ah)),
        ("state_of_charge", r(e.state_of_charge)),
        ("state_of_charge_sigma", r(e.state_of_charge_sigma)),
        ("resistance_scale", r(e.resistance_scale)),
        ("capacity_scale", r(e.capacity_scale)),
        ("remaining_ah", r(e.remaining_ah)),
        ("remaining_s", r(e.remaining_s)),
        ("remaining_sigma_s", r(e.remaining_sigma_s)),
        ("remaining_wh", r(e.remaining_wh)),
        ("loiter_speed_m_s", r(e.loiter_speed_m_s)),
        ("loiter_power_w", r(e.loiter_power_w)),
        ("loiter_remaining_s", r(e.loiter_remaining_s)),
        ("loiter_remaining_sigma_s", r(e.loiter_remaining_sigma_s)),
        ("cruise_speed_m_s", r(e.cruise_speed_m_s)),
        ("cruise_power_w", r(e.cruise_power_w)),
        ("cruise_remaining_s", r(e.cruise_remaining_s)),
        ("cruise_remaining_sigma_s", r(e.cruise_remaining_sigma_s)),
        ("power_scale", r(e.power_scale)),
        ("range_m", r(e.range_m)),
        ("range_sigma_m", r(e.range_sigma_m)),
        ("return_margin_wh", r(e.return_margin_wh)),
        ("return_margin_sigma_wh", r(e.return_margin_sigma_wh)),
        ("average_current_a", r(e.average_current_a)),
        ("current_offset_a", r(e.current_offset_a)),
        ("current_offset_sigma_a", r(e.current_offset_sigma_a)),
        ("innovation_ratio", r(e.innovation_ratio)),
        ("flags", f64::from(e.flags)),
    ]
}

/// The optional sensors of a sample, NaN where absent.
#[derive(Clone, Copy)]
struct Optional {
    cell_temperature_k: f64,
    airspeed_m_s: f64,
    altitude_m: f64,
    throttle: f64,
}

fn measurement(t: f64, v: f64, i: f64, k: f64, o: Optional) -> Measurement {
    let mut m = Measurement::new(t, Real::of(v), Real::of(i), Real::of(k));
    m.cell_temperature_k = Real::of(o.cell_temperature_k);
    m.airspeed_m_s = Real::of(o.airspeed_m_s);
    m.altitude_m = Real::of(o.altitude_m);
    m.throttle = Real::of(o.throttle);
    m
}

fn column<'py>(
    a: &'py Option<PyReadonlyArray1<'py, f64>>,
    n: usize,
    name: &str,
) -> PyResult<Option<&'py [f64]>> {
    match a {
        None => Ok(None),
        Some(a) => {
            let s = a.as_slice()?;
            if s.len() != n {
                return Err(refused(format!(
                    "{name} has {} samples, time_s {n}: give one of each per sample",
                    s.len()
                )));
            }
            Ok(Some(s))
        }
    }
}

#[pymethods]
impl Estimator {
    #[new]
    #[pyo3(signature = (vehicle, series = 0, parallel = 0))]
    fn new(vehicle: &Vehicle, series: u16, parallel: u16) -> PyResult<Self> {
        let mut store = Box::<VehicleStore>::default();
        store.load(&vehicle.bytes).map_err(refused)?;
        let inner = tailless_capi::estimator_for(&store, series, parallel).map_err(|s| {
            refused(format!(
                "estimator: {s:?} (series {series}, parallel {parallel}: 1..32 and 1..64, 0 for the bundle's)"
            ))
        })?;
        Ok(Self {
            inner: Box::new(inner),
        })
    }

    /// One sample: time (s), pack voltage (V), pack current (A, discharge positive), the
    /// air's temperature (K), and what the autopilot also measures (NaN: none). A bad
    /// sample is flagged in `flags`, never an error.
    #[pyo3(signature = (time_s, pack_voltage_v, pack_current_a, temperature_k, cell_temperature_k = f64::NAN, airspeed_m_s = f64::NAN, altitude_m = f64::NAN, throttle = f64::NAN))]
    #[allow(clippy::too_many_arguments)]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        time_s: f64,
        pack_voltage_v: f64,
        pack_current_a: f64,
        temperature_k: f64,
        cell_temperature_k: f64,
        airspeed_m_s: f64,
        altitude_m: f64,
        throttle: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let o = Optional {
            cell_temperature_k,
            airspeed_m_s,
            altitude_m,
            throttle,
        };
        let e = *self.inner.update(&measurement(
            time_s,
            pack_voltage_v,
            pack_current_a,
            temperature_k,
            o,
        ));
        let d = PyDict::new(py);
        for (k, v) in fields(&e) {
            if k == "flags" {
                d.set_item(k, e.flags)?;
            } else {
                d.set_item(k, v)?;
            }
        }
        Ok(d)
    }

    /// Every sample of the arrays in turn (the loop in Rust): each estimate field as an
    /// array, one entry a sample.
    #[pyo3(signature = (time_s, pack_voltage_v, pack_current_a, temperature_k, cell_temperature_k = None, airspeed_m_s = None, altitude_m = None, throttle = None))]
    #[allow(clippy::too_many_arguments)]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        time_s: PyReadonlyArray1<'py, f64>,
        pack_voltage_v: PyReadonlyArray1<'py, f64>,
        pack_current_a: PyReadonlyArray1<'py, f64>,
        temperature_k: PyReadonlyArray1<'py, f64>,
        cell_temperature_k: Option<PyReadonlyArray1<'py, f64>>,
        airspeed_m_s: Option<PyReadonlyArray1<'py, f64>>,
        altitude_m: Option<PyReadonlyArray1<'py, f64>>,
        throttle: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let t = time_s.as_slice()?;
        let n = t.len();
        let need = |a: &PyReadonlyArray1<'py, f64>, name: &str| -> PyResult<Vec<f64>> {
            let s = a.as_slice()?;
            if s.len() != n {
                return Err(refused(format!(
                    "{name} has {} samples, time_s {n}: give one of each per sample",
                    s.len()
                )));
            }
            Ok(s.to_vec())
        };
        let v = need(&pack_voltage_v, "pack_voltage_v")?;
        let i = need(&pack_current_a, "pack_current_a")?;
        let k = need(&temperature_k, "temperature_k")?;
        let opt = [
            column(&cell_temperature_k, n, "cell_temperature_k")?,
            column(&airspeed_m_s, n, "airspeed_m_s")?,
            column(&altitude_m, n, "altitude_m")?,
            column(&throttle, n, "throttle")?,
        ];
        let at =
            |c: Option<&[f64]>, j: usize| c.and_then(|c| c.get(j).copied()).unwrap_or(f64::NAN);
        let opts: Vec<Optional> = (0..n)
            .map(|j| Optional {
                cell_temperature_k: at(opt[0], j),
                airspeed_m_s: at(opt[1], j),
                altitude_m: at(opt[2], j),
                throttle: at(opt[3], j),
            })
            .collect();
        let inner = &mut self.inner;
        let cols = py.detach(|| {
            let mut cols: Vec<Vec<f64>> = (0..29).map(|_| Vec::with_capacity(n)).collect();
            for j in 0..n {
                let e = inner.update(&measurement(t[j], v[j], i[j], k[j], opts[j]));
                for (c, (_, x)) in cols.iter_mut().zip(fields(e)) {
                    c.push(x);
                }
            }
            cols
        });
        let d = PyDict::new(py);
        let names = fields(&Estimate::default()).map(|(n, _)| n);
        for (name, c) in names.iter().zip(cols) {
            d.set_item(*name, PyArray1::from_vec(py, c))?;
        }
        Ok(d)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Estimator>()
}
