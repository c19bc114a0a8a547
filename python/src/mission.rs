//! Missions: a mission file read and checked into the mission bundle the core flies, and
//! a flight stepped a few steps at a time.

use crate::convert::to_py;
use crate::refused;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use tailless_core::mission::MissionSpec;
use tailless_flight::session::MissionFlight;

/// A mission (its file's segments and settings), checked; flown by `Vehicle.fly`.
#[pyclass(module = "tailless._native", frozen)]
pub struct Mission {
    pub(crate) bundle: Vec<u8>,
    pub(crate) segments: usize,
}

fn of(m: &tailless_core::mission::Mission) -> PyResult<Mission> {
    let bundle = tailless_formats::bundle::to_vec(&MissionSpec::of(m))
        .map_err(|e| refused(format!("mission: {e}")))?;
    Ok(Mission {
        bundle,
        segments: m.segments().len(),
    })
}

#[pymethods]
impl Mission {
    /// A mission file (TOML: `[settings]` and `[[segment]]`s, in the units you type).
    #[staticmethod]
    fn from_path(path: PathBuf) -> PyResult<Self> {
        let m = tailless_formats::missionfile::load(&path).map_err(crate::refused_chain)?;
        of(&m)
    }

    /// A mission file's text; `origin` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "mission"))]
    fn from_text(text: &str, origin: &str) -> PyResult<Self> {
        let m = tailless_formats::missionfile::parse(text, Path::new(origin))
            .map_err(crate::refused_chain)?;
        of(&m)
    }

    /// A mission bundle's bytes (`Mission.bundle` of another, or the page's).
    #[staticmethod]
    fn from_bundle(data: Vec<u8>) -> PyResult<Self> {
        let spec = tailless_core::table::bundle::decode::<MissionSpec>(&data)
            .map_err(|e| refused(format!("mission: {e}")))?;
        let m = spec.build().map_err(|e| refused(format!("mission: {e}")))?;
        of(&m)
    }

    /// The mission as the core's bundle (checksummed, versioned).
    fn bundle<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyBytes> {
        pyo3::types::PyBytes::new(py, &self.bundle)
    }

    /// Its segments and settings as the core holds them (SI), as `read_mission` gives.
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let spec = tailless_core::table::bundle::decode::<MissionSpec>(&self.bundle)
            .map_err(|e| refused(format!("mission: {e}")))?;
        to_py(py, &serde_json::to_value(&spec).map_err(refused)?)
    }

    /// How many segments it flies.
    #[getter]
    fn segments(&self) -> usize {
        self.segments
    }
}

/// A mission in flight: `advance` flies some steps, `result` says where it is.
#[pyclass(module = "tailless._native")]
pub struct Flight {
    pub(crate) inner: MissionFlight,
}

#[pymethods]
impl Flight {
    /// Flies at most `max_steps` more steps; how far it has come (`finished`, `time_s`,
    /// `segment`, `segments`, `steps`). A failure ends it, with the core's reason.
    #[pyo3(signature = (max_steps = 1000))]
    fn advance<'py>(&mut self, py: Python<'py>, max_steps: u32) -> PyResult<Bound<'py, PyAny>> {
        let inner = &mut self.inner;
        let p = py.detach(|| inner.advance(max_steps)).map_err(refused)?;
        let d = pyo3::types::PyDict::new(py);
        d.set_item("finished", p.finished)?;
        d.set_item("time_s", p.time_s)?;
        d.set_item("segment", p.segment)?;
        d.set_item("segments", p.segments)?;
        d.set_item("steps", p.steps)?;
        Ok(d.into_any())
    }

    /// The summary so far (the mission's once finished) and the series.
    fn result<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.result().map_err(refused)?)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Mission>()?;
    m.add_class::<Flight>()
}
