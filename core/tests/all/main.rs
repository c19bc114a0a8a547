//! The core's integration tests: one binary, one module per model.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    // Compiled with Real = f32 and with Real = f64: each cast is needed in one of the two.
    clippy::unnecessary_cast,
    clippy::useless_conversion,
    clippy::disallowed_methods,
    clippy::panic
)]

mod atmosphere;
mod battery;
mod bundle;
mod estimator;
mod estimator_table;
mod load;
mod mission;
mod performance;
mod propulsion;
mod table;

/// Relative closeness with a stated tolerance.
#[track_caller]
pub fn assert_rel(actual: impl Into<f64>, expected: f64, rel_tol: f64) {
    let a: f64 = actual.into();
    let err = ((a - expected) / expected).abs();
    assert!(
        err <= rel_tol,
        "got {a}, expected {expected} (relative error {err:.2e} > {rel_tol:.1e})"
    );
}
