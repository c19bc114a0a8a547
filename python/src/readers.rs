//! The file readers, each as the CLI reads its file: drive, aircraft, mission, thrust
//! bench and flight logs (PX4 ULog, ArduPilot DataFlash), into Python values.

use crate::convert::{serialized, to_py};
use crate::{refused, refused_chain};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use tailless_flight::report::js;
use tailless_formats::flightlog::{Autopilot, FlightLog};

/// A drive file (pack, wires, ESC, motor, gearbox, propeller) as the CLI builds it: the
/// cell, each part's values (SI) and the notes on estimated fields.
#[pyfunction]
pub fn read_drive<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let d = tailless_formats::drive::DriveFile::load(&path).map_err(refused_chain)?;
    let pt = &d.powertrain;
    let pack = pt.pack();
    let drive = pt.drive();
    let (rpm_min, rpm_max) = drive.propeller.rpm_range();
    let out = PyDict::new(py);
    out.set_item("cell", &d.cell_name)?;
    out.set_item("cell_model", tailless_flight::report::cell_model(pack))?;
    out.set_item("cell_params", serialized(py, &pack.cell().params())?)?;
    out.set_item("series", pack.series())?;
    out.set_item("parallel", pack.parallel())?;
    out.set_item("drives", pt.drives())?;
    out.set_item("secondary_current_a", js(pt.secondary_current_a()))?;
    out.set_item("wire", serialized(py, &drive.wire)?)?;
    out.set_item("esc", serialized(py, &drive.esc)?)?;
    out.set_item("motor", serialized(py, &drive.motor)?)?;
    out.set_item("gearbox", serialized(py, &drive.gearbox)?)?;
    let prop = PyDict::new(py);
    prop.set_item("diameter_m", js(drive.propeller.diameter_m()))?;
    prop.set_item("rpm_range", (js(rpm_min), js(rpm_max)))?;
    out.set_item("propeller", prop)?;
    out.set_item("notes", d.notes.clone())?;
    Ok(out)
}

/// An aircraft file: its planform (as `tailless geometry`), its mass table and totals (as
/// `tailless mass`), and the drive and mission files it names.
#[pyfunction]
pub fn read_aircraft<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let ac = tailless_design::definition::Aircraft::load(&path).map_err(refused_chain)?;
    let items = tailless_design::mass::mass_table(&ac).map_err(refused_chain)?;
    let out = PyDict::new(py);
    out.set_item("name", &ac.name)?;
    out.set_item("planform", serialized(py, &ac.wing.planform())?)?;
    out.set_item(
        "mass",
        serialized(py, &tailless_design::mass::properties(&items))?,
    )?;
    out.set_item("components", serialized(py, &items)?)?;
    out.set_item("drive", ac.drive.as_ref().map(|p| p.display().to_string()))?;
    out.set_item(
        "mission",
        ac.mission.as_ref().map(|p| p.display().to_string()),
    )?;
    Ok(out)
}

/// A thrust-stand run (CSV: Tyto/RCbenchmark's or plain columns): every row in SI and
/// the counts of rows kept and left out.
#[pyfunction]
pub fn read_bench<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let b = tailless_formats::bench::BenchLog::load(&path).map_err(refused)?;
    serialized(py, &b)
}

/// A flight log's pack samples (PX4 ULog or ArduPilot DataFlash, told apart by their
/// bytes): time, voltage, current, temperature (°C, NaN where none), airspeed, altitude.
#[pyfunction]
pub fn read_flight_log<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let log = py.detach(|| FlightLog::read(&path)).map_err(refused)?;
    let out = PyDict::new(py);
    out.set_item(
        "autopilot",
        match log.autopilot {
            Autopilot::Px4 => "px4",
            Autopilot::ArduPilot => "ardupilot",
        },
    )?;
    out.set_item("time_s", PyArray1::from_slice(py, &log.time_s))?;
    out.set_item("voltage_v", PyArray1::from_slice(py, &log.voltage_v))?;
    out.set_item("current_a", PyArray1::from_slice(py, &log.current_a))?;
    out.set_item(
        "temperature_c",
        PyArray1::from_slice(py, &log.temperature_c),
    )?;
    out.set_item("airspeed_m_s", PyArray1::from_slice(py, &log.airspeed_m_s))?;
    out.set_item("altitude_m", PyArray1::from_slice(py, &log.altitude_m))?;
    out.set_item("cell_count", log.cell_count)?;
    out.set_item("dropped", log.dropped)?;
    Ok(out)
}

/// A mission file's segments and settings as the core holds them (SI).
#[pyfunction]
pub fn read_mission<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let m = tailless_formats::missionfile::load(&path).map_err(refused_chain)?;
    let spec = tailless_core::mission::MissionSpec::of(&m);
    to_py(py, &serde_json::to_value(&spec).map_err(refused)?)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_drive, m)?)?;
    m.add_function(wrap_pyfunction!(read_aircraft, m)?)?;
    m.add_function(wrap_pyfunction!(read_bench, m)?)?;
    m.add_function(wrap_pyfunction!(read_flight_log, m)?)?;
    m.add_function(wrap_pyfunction!(read_mission, m)?)
}
