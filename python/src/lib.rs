//! tailless in Python: the compiled half of the `tailless` package (`tailless._native`).
//! Every figure comes from the same Rust the CLI, the browser and the autopilot run (the
//! f32 core, bit for bit); this crate only turns Python's arguments into those calls and
//! their answers into Python objects: JSON-shaped answers into dicts (number lists as
//! numpy arrays), the loops a user sweeps run here in Rust, long calls without the GIL.
//! Every error is a `tailless.TaillessError` carrying the core's message (the field, the
//! value and the allowed range); nothing panics across the boundary.
//!
//! Layer: a program over the crates (as the CLI is). Imports: core, flight, formats,
//! design, rotor, pipeline, studies, drivers, the C ABI's estimator set-up, the golden
//! vectors.

use pyo3::prelude::*;

mod cell;
mod convert;
mod estimator;
mod mission;
mod propeller;
mod readers;
mod study;
mod sweep;
mod vehicle;

pyo3::create_exception!(
    tailless,
    TaillessError,
    pyo3::exceptions::PyValueError,
    "What tailless refused, in the core's words: the field, the value and the allowed range."
);

/// A refusal as Python sees it: the message the CLI would print.
pub(crate) fn refused(e: impl std::fmt::Display) -> PyErr {
    TaillessError::new_err(e.to_string())
}

/// An anyhow error with its context chain, as the CLI prints it.
pub(crate) fn refused_chain(e: anyhow::Error) -> PyErr {
    TaillessError::new_err(format!("{e:#}"))
}

/// The golden vectors (the lines of `tests/golden/core-f32.txt`), computed here: the same
/// bits on x86_64, wasm32, thumbv7em and in Python.
#[pyfunction]
fn golden_vectors() -> PyResult<String> {
    let mut out = String::new();
    tailless_tests::render(&mut out).map_err(refused)?;
    Ok(out)
}

/// The width of the core's scalar, bits (32: the f32 core every target shares).
#[pyfunction]
fn real_bits() -> usize {
    8 * size_of::<tailless_core::Real>()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("TaillessError", m.py().get_type::<TaillessError>())?;
    m.add_function(wrap_pyfunction!(golden_vectors, m)?)?;
    m.add_function(wrap_pyfunction!(real_bits, m)?)?;
    vehicle::register(m)?;
    cell::register(m)?;
    mission::register(m)?;
    estimator::register(m)?;
    readers::register(m)?;
    propeller::register(m)?;
    study::register(m)?;
    Ok(())
}
