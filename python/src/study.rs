//! A design study's cases one at a time, for an optimiser to call: each case through the
//! whole chain (geometry, packing, mass, real Xfoil and AVL, the propeller map, the
//! bundle, the mission), as `tailless explore` runs it, with one AVL session and one
//! cache for all of them.

use crate::convert::serialized;
use crate::{refused, refused_chain};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Mutex;
use tailless_drivers::avl::AvlSession;
use tailless_pipeline::Tools;
use tailless_studies::explore::case::{self, Shared};
use tailless_studies::explore::study::Study as File;

/// A study file's variables, aircraft and mission, ready to run cases into `out`.
#[pyclass(module = "tailless._native")]
pub struct Study {
    shared: Shared,
    /// One AVL server for every case (a pyclass is shared between threads: behind a lock).
    avl: Mutex<AvlSession>,
    runs: usize,
}

#[pymethods]
impl Study {
    /// The study file at `path` (as `tailless explore` reads it), its cases' files under
    /// `out` (`cases/`, `props/`, and the Xfoil and AVL cache unless `cache` names one).
    #[new]
    #[pyo3(signature = (path, out, cache = None, timeout_s = 300.0))]
    fn new(path: PathBuf, out: PathBuf, cache: Option<PathBuf>, timeout_s: f64) -> PyResult<Self> {
        let study = File::load(&path).map_err(refused_chain)?;
        let tools = Tools {
            xfoil: None,
            avl: None,
            python: None,
            timeout_s,
        };
        let backend = tools.avl_backend().map_err(refused_chain)?;
        let shared =
            Shared::new(study, tools, &out, cache.as_deref(), false).map_err(refused_chain)?;
        Ok(Self {
            shared,
            avl: Mutex::new(AvlSession::new(backend, true)),
            runs: 0,
        })
    }

    /// Each variable: its name, range and unit (values are given in that unit).
    fn variables<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.shared
            .study
            .variables
            .iter()
            .map(|v| {
                let d = PyDict::new(py);
                d.set_item("name", &v.name)?;
                d.set_item("low", v.low)?;
                d.set_item("high", v.high)?;
                d.set_item("unit", v.unit.clone())?;
                Ok(d)
            })
            .collect()
    }

    /// The baseline aircraft's own value of each variable.
    fn baseline(&self) -> PyResult<Vec<f64>> {
        self.shared
            .study
            .baseline_values(&self.shared.aircraft, &self.shared.drive)
            .map_err(refused_chain)
    }

    /// One case at `values` (one per variable, in its unit): its record as `tailless
    /// explore` writes it (`inputs`, `responses` in SI, `failure` with the stage and
    /// reason where the chain stopped, `seconds` by stage). A failure is an answer, not
    /// an error: an optimiser steps away from it.
    fn evaluate<'py>(&mut self, py: Python<'py>, values: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
        let n = self.shared.study.variables.len();
        if values.len() != n {
            return Err(refused(format!(
                "{} values for {n} variables: give one per variable",
                values.len()
            )));
        }
        let index = self.runs;
        self.runs += 1;
        let (shared, avl) = (&self.shared, &self.avl);
        let record = py
            .detach(|| {
                avl.lock()
                    .map(|mut avl| case::run_case(shared, index, &values, &mut avl))
                    .map_err(|_| ())
            })
            .map_err(|_| refused("study: an earlier case panicked with the AVL session"))?;
        serialized(py, &record)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Study>()
}
