//! # tailless-core
//!
//! The physics of small electric flying wings, written once and run everywhere: on the
//! host for design studies, in the browser through wasm, and on the autopilot's
//! microcontroller for on-board endurance prediction.
//!
//! ## Data flow
//! The host builds tables (propeller maps, polars, cells) and packs them into a
//! [`table::bundle`] envelope: magic bytes, a format version, a postcard payload and a
//! CRC-32. The core decodes that envelope without allocating, validates every table at
//! construction ([`table::Axis::try_new`]) and from then on trusts it. Models read air
//! from [`atmosphere`] and charge from [`battery`].
//!
//! ## The panic contract
//! No function in this crate panics, allocates or loops without a bound. Every fallible
//! operation returns a `Result` whose error is a small `Copy` enum that says what was
//! wrong (a field name, the value, the allowed range). Indexing goes through `get`, and
//! the clippy lints `unwrap_used`, `expect_used`, `panic` and `indexing_slicing` are
//! denied for the whole crate. Every iterative solver has a fixed iteration cap and
//! reports non-convergence as an error.
//!
//! ## Features
//! - default: the scalar [`Real`] is `f32`; every transcendental goes through `libm`,
//!   so x86_64, wasm32 and thumbv7em produce the same bits.
//! - `f64`: [`Real`] is `f64`, for host studies where the extra precision matters.
//!
//! ## Units
//! SI inside (m, kg, s, N, W, V, A, K, Pa), except battery capacity, which is in A·h as
//! the battery model is written. Every name or doc line says its unit.
//!
//! Layer: physics, the bottom of every target. Imports: libm, heapless, nalgebra, serde,
//! postcard (all without std).
#![no_std]
// Every public item says what it is, in its unit.
#![deny(missing_docs)]

pub mod aero;
pub mod atmosphere;
pub mod battery;
pub mod error;
pub mod estimator;
pub mod math;
pub mod mission;
pub mod performance;
pub mod propulsion;
pub mod solve;
pub mod table;
pub mod vehicle;

pub use error::{
    AtmosphereError, BatteryError, BundleError, FlightError, LoadError, PropulsionError,
    SolveError, TableError,
};
pub use math::Real;
