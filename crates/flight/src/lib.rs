//! Flying, said for a person, the same in the CLI and the browser: a mission flown with
//! its failure explained ([`flown`]), a log replayed through the on-board estimator and
//! the autopilots' methods ([`replay`]), a mission read as its pack's sensors would
//! read it ([`sensors`]), and the machine-readable report both print ([`report`]).
//!
//! Layer: flight (wasm32 builds it). Imports: `tailless-core`, `tailless-formats`.

pub mod flown;
pub mod replay;
pub mod report;
pub mod sensors;
