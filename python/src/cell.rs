//! Battery cells: the shipped ones by name, cell files, either model (Tremblay–Dessaint's
//! or the tabulated equivalent circuit); voltage, discharge curves, charge to cutoff.

use crate::convert::{serialized, to_py};
use crate::{refused, refused_chain};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use tailless_core::Real;
use tailless_core::battery::Pack;
use tailless_core::math::Scalar;
use tailless_flight::report::js;
use tailless_formats::cellfile::{BUILTIN, CellFile, CellModel};

/// One cell (a 1S1P pack of it) on the model its file gives or `model` asks for.
#[pyclass(module = "tailless._native", frozen)]
pub struct Cell {
    file: CellFile,
    one: Pack,
}

fn model_of(model: &str) -> PyResult<CellModel> {
    match model {
        "auto" => Ok(CellModel::Auto),
        "tremblay" => Ok(CellModel::Tremblay),
        "ecm" => Ok(CellModel::Ecm),
        _ => Err(refused(format!(
            "model '{model}': give auto, tremblay or ecm"
        ))),
    }
}

fn of(file: CellFile, model: &str) -> PyResult<Cell> {
    let one = file
        .pack(1, 1, model_of(model)?, None)
        .map_err(refused_chain)?;
    Ok(Cell { file, one })
}

#[pymethods]
impl Cell {
    /// A shipped cell by name (`Cell.builtins()`), or a cell file's path.
    #[staticmethod]
    #[pyo3(signature = (spec, model = "auto"))]
    fn load(spec: &str, model: &str) -> PyResult<Self> {
        of(CellFile::load(spec).map_err(refused_chain)?, model)
    }

    /// A cell file's text (TOML); `origin` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "cell", model = "auto"))]
    fn from_text(text: &str, origin: &str, model: &str) -> PyResult<Self> {
        of(CellFile::parse(text, origin).map_err(refused_chain)?, model)
    }

    /// The shipped cells' names.
    #[staticmethod]
    fn builtins() -> Vec<&'static str> {
        BUILTIN.iter().map(|(n, _)| *n).collect()
    }

    #[getter]
    fn name(&self) -> &str {
        &self.file.name
    }

    /// `tremblay` or `ecm`: the model this cell flies.
    #[getter]
    fn model(&self) -> &'static str {
        tailless_flight::report::cell_model(&self.one)
    }

    /// The cell file as read: name, source, `params`, `dynamics`, `ecm`.
    fn file<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        serialized(py, &self.file)
    }

    /// The cell file's text (TOML), as `battery fit` writes one.
    fn to_toml(&self) -> PyResult<String> {
        self.file.to_toml("").map_err(refused_chain)
    }

    /// Terminal voltage (V) at each capacity used (A·h), current (A, discharge positive)
    /// and temperature (K), rested (static): NaN where the cell refuses the point.
    fn voltage<'py>(
        &self,
        py: Python<'py>,
        capacity_used_ah: PyReadonlyArray1<'py, f64>,
        current_a: PyReadonlyArray1<'py, f64>,
        temperature_k: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, i, t) = (
            capacity_used_ah.as_slice()?,
            current_a.as_slice()?,
            temperature_k.as_slice()?,
        );
        if q.len() != i.len() || q.len() != t.len() {
            return Err(refused(format!(
                "capacity_used_ah, current_a and temperature_k have {}, {} and {} points: give one of each per point",
                q.len(),
                i.len(),
                t.len()
            )));
        }
        let one = &self.one;
        let v: Vec<f64> = py.detach(|| {
            q.iter()
                .zip(i)
                .zip(t)
                .map(|((&q, &i), &t)| {
                    one.voltage_v(Real::of(q), Real::of(i), Real::of(t))
                        .map_or(f64::NAN, js)
                })
                .collect()
        });
        Ok(PyArray1::from_vec(py, v))
    }

    /// A constant-current discharge (A) at `temperature_k` to the cutoff, as
    /// `tailless battery curve --json` gives each current.
    #[pyo3(signature = (current_a, temperature_k = 298.15, points = 50))]
    fn curve<'py>(
        &self,
        py: Python<'py>,
        current_a: f64,
        temperature_k: f64,
        points: u32,
    ) -> PyResult<Bound<'py, PyAny>> {
        let c = py
            .detach(|| {
                tailless_flight::report::curve_at(&self.one, current_a, temperature_k, points)
            })
            .map_err(refused)?;
        to_py(py, &c.to_json())
    }

    /// What the cell delivers to its cutoff from `from_soc` rested at a constant current
    /// (A) and temperature (K): `tailless battery capacity --json`'s answer.
    #[pyo3(signature = (current_a, temperature_k = 298.15, from_soc = 1.0))]
    fn charge_to_cutoff<'py>(
        &self,
        py: Python<'py>,
        current_a: f64,
        temperature_k: f64,
        from_soc: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = py
            .detach(|| {
                tailless_flight::report::charge_to_cutoff(
                    &self.one,
                    from_soc,
                    current_a,
                    temperature_k,
                )
            })
            .map_err(refused)?;
        to_py(py, &r.to_json())
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Cell>()
}
