//! A propeller's map from its geometry: the parametric blade of a diameter and pitch,
//! solved by the native blade-element/vortex solver, as `tailless prop map --json`.

use crate::convert::to_py;
use crate::refused_chain;
use pyo3::prelude::*;
use tailless_design::blade::Air;
use tailless_rotor::recipe::{self, Points};

/// CT, CP and η over advance ratios at each speed (RPM) of the parametric blade of
/// `diameter_m` × `pitch_m` (`style`: apce, sf, e, …), in the standard air at an
/// altitude (m) and temperature offset (K). The answer carries the map's CSV (`csv`),
/// the table a drive file reads.
#[pyfunction]
#[pyo3(signature = (diameter_m, pitch_m, rpms, advance_ratios, blades = 2, style = "apce", altitude_m = 0.0, temperature_offset_k = 0.0))]
#[allow(clippy::too_many_arguments)]
pub fn propeller_map<'py>(
    py: Python<'py>,
    diameter_m: f64,
    pitch_m: f64,
    rpms: Vec<f64>,
    advance_ratios: Vec<f64>,
    blades: u32,
    style: &str,
    altitude_m: f64,
    temperature_offset_k: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let made = py
        .detach(|| -> anyhow::Result<recipe::Made> {
            let air = Air::standard(altitude_m, temperature_offset_k)?;
            let spec = recipe::Spec::parametric(
                diameter_m,
                pitch_m,
                blades,
                style,
                air,
                rpms,
                Points::AdvanceRatios(advance_ratios),
            )?;
            recipe::map(&spec)
        })
        .map_err(refused_chain)?;
    let mut report = made.report;
    if let serde_json::Value::Object(m) = &mut report {
        m.insert("csv".into(), serde_json::Value::String(made.csv));
    }
    to_py(py, &report)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(propeller_map, m)?)
}
