//! A vehicle bundle and what the page and the CLI say of it: the headline, the circuit
//! at a thrust or a throttle, point performance, the pack's cell, missions.

use crate::convert::answer;
use crate::mission::{Flight, Mission};
use crate::refused;
use pyo3::prelude::*;
use std::path::PathBuf;
use tailless_flight::session::{Session, Where};

/// A vehicle read from a bundle (`tailless tables` writes one), checked by its format
/// version and checksum and every table.
#[pyclass(module = "tailless._native", frozen)]
pub struct Vehicle {
    pub(crate) session: Session,
    pub(crate) bytes: Vec<u8>,
}

pub(crate) fn place(altitude_m: f64, temperature_offset_k: f64, capacity_used_ah: f64) -> Where {
    Where {
        altitude_m,
        temperature_offset_k,
        capacity_used_ah,
    }
}

#[pymethods]
impl Vehicle {
    /// The bundle at `path`; its name (the headline's `name`) is the file's, or its
    /// directory's for a `bundle.bin`.
    #[staticmethod]
    fn from_path(path: PathBuf) -> PyResult<Self> {
        let bytes = std::fs::read(&path)
            .map_err(|e| refused(format!("cannot read bundle {}: {e}", path.display())))?;
        // `tailless tables -o DIR` writes DIR/bundle.bin: the directory names the aircraft.
        let file = path.file_name().map(|n| n.to_string_lossy().into_owned());
        let dir = path
            .parent()
            .and_then(|d| d.file_name())
            .map(|n| n.to_string_lossy().into_owned());
        let name = match (file, dir) {
            (Some(f), Some(d)) if f == "bundle.bin" => d,
            (Some(f), _) => f,
            (None, _) => "bundle".into(),
        };
        Self::from_bytes(bytes, &name)
    }

    /// A bundle's bytes, named `name` in the headline.
    #[staticmethod]
    #[pyo3(signature = (data, name = "bundle"))]
    fn from_bytes(data: Vec<u8>, name: &str) -> PyResult<Self> {
        let session = Session::new(&data, name).map_err(refused)?;
        Ok(Self {
            session,
            bytes: data,
        })
    }

    /// The bundle's bytes, as read.
    fn bundle<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyBytes> {
        pyo3::types::PyBytes::new(py, &self.bytes)
    }

    /// Mass, geometry, pack and drive, full throttle standing still, sea-level speeds.
    fn headline<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        answer(py, || self.session.headline())
    }

    /// The circuit at a total thrust (N) or a throttle (0–1), every stage, as
    /// `tailless propulsion --json`.
    #[pyo3(signature = (airspeed_m_s, thrust_n = None, throttle = None, altitude_m = 0.0, temperature_offset_k = 0.0, capacity_used_ah = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn propulsion<'py>(
        &self,
        py: Python<'py>,
        airspeed_m_s: f64,
        thrust_n: Option<f64>,
        throttle: Option<f64>,
        altitude_m: f64,
        temperature_offset_k: f64,
        capacity_used_ah: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let w = place(altitude_m, temperature_offset_k, capacity_used_ah);
        answer(py, || {
            self.session
                .propulsion(&w, airspeed_m_s, thrust_n, throttle)
        })
    }

    /// Stall and the best speeds, a steady climb, the ceiling, Breguet's endurance and
    /// range, the maximum speed: `tailless performance … --json`.
    #[pyo3(signature = (throttle = 1.0, climb_speed_m_s = None, altitude_m = 0.0, temperature_offset_k = 0.0, capacity_used_ah = 0.0))]
    fn performance<'py>(
        &self,
        py: Python<'py>,
        throttle: f64,
        climb_speed_m_s: Option<f64>,
        altitude_m: f64,
        temperature_offset_k: f64,
        capacity_used_ah: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let w = place(altitude_m, temperature_offset_k, capacity_used_ah);
        answer(py, || {
            self.session.performance(&w, throttle, climb_speed_m_s)
        })
    }

    /// Thrust required and available (at `throttle`) at each airspeed (m/s).
    #[pyo3(signature = (airspeeds_m_s, throttle = 1.0, altitude_m = 0.0, temperature_offset_k = 0.0, capacity_used_ah = 0.0))]
    fn thrust_curve<'py>(
        &self,
        py: Python<'py>,
        airspeeds_m_s: Vec<f64>,
        throttle: f64,
        altitude_m: f64,
        temperature_offset_k: f64,
        capacity_used_ah: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let w = place(altitude_m, temperature_offset_k, capacity_used_ah);
        answer(py, || {
            self.session.thrust_curve(&w, throttle, &airspeeds_m_s)
        })
    }

    /// One cell of the pack discharged at constant cell currents (A) at `temperature_k`.
    #[pyo3(signature = (currents_a, temperature_k = 298.15, points = 50))]
    fn discharge<'py>(
        &self,
        py: Python<'py>,
        currents_a: Vec<f64>,
        temperature_k: f64,
        points: u32,
    ) -> PyResult<Bound<'py, PyAny>> {
        answer(py, || {
            self.session.discharge(&currents_a, temperature_k, points)
        })
    }

    /// What one cell of the pack delivers to its cutoff from `from_soc`, rested.
    #[pyo3(signature = (currents_a, temperature_k = 298.15, from_soc = 1.0))]
    fn charge_to_cutoff<'py>(
        &self,
        py: Python<'py>,
        currents_a: Vec<f64>,
        temperature_k: f64,
        from_soc: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        answer(py, || {
            self.session
                .charge_to_cutoff(&currents_a, temperature_k, from_soc)
        })
    }

    /// `mission` flown to its end: `tailless mission --json`'s summary, and the series.
    fn fly<'py>(&self, py: Python<'py>, mission: &Mission) -> PyResult<Bound<'py, PyAny>> {
        answer(py, || self.session.mission(&mission.bundle))
    }

    /// `mission` ready to fly a few steps at a time (`Flight.advance`).
    fn start(&self, mission: &Mission) -> PyResult<Flight> {
        let inner = self
            .session
            .start_mission(&mission.bundle)
            .map_err(refused)?;
        Ok(Flight { inner })
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Vehicle>()?;
    crate::sweep::register(m)
}
