//! Host-side propulsion: drive files and propeller data importers (in
//! `tailless-formats`).

pub use tailless_formats::{drive, propmap, regress};
pub mod bench;
pub mod motor_fit;
