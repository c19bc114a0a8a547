//! Battery cells and packs: the Tremblay–Dessaint "generic battery" discharge model
//! with Peukert's law and temperature dependence (MODELS §2, thesis A.4).
//!
//! [`model`] holds the equations once, generic over the scalar so the host can fit
//! them in `f64`; [`Cell`] is a validated cell on [`crate::Real`] with the queries a
//! mission and an autopilot need; [`Pack`] is `ns × np` identical cells.

mod cell;
mod datasheet;
pub mod dynamics;
pub mod ecm;
pub mod model;
mod pack;
pub mod presets;

pub use cell::{Cell, CellParams, Saturation, SocEstimate};
pub use datasheet::DatasheetCurve;
pub use dynamics::{DynamicState, Dynamics};
pub use ecm::{EcmParams, EcmState, Held, ToCutoff};
pub use model::{AtState, Coefficients, OperatingPoint};
pub use pack::{Pack, PackAt};

/// 0 °C in kelvin.
pub const ZERO_CELSIUS_K: f64 = 273.15;
