//! The `tailless` command-line tool: everything around the core that needs a host —
//! files, external programs, fitting, plots.

pub mod aero;
pub mod battery;
pub mod cli;
pub mod commands;
pub mod definition;
pub mod fit;
pub mod flight;
pub mod geometry;
pub mod mass;
pub mod output;
pub mod packing;
pub mod plot;
pub mod prop;
pub mod propulsion;
pub mod tools;

pub use commands::run;
// The file formats and units live in `tailless-formats`; here under their old paths.
pub use tailless_formats::{fields, units};
