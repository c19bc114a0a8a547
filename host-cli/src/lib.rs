//! The `tailless` command-line tool: everything around the core that needs a host —
//! files, external programs, fitting, plots.

pub mod cli;
pub mod commands;
pub mod output;
pub mod plot;

pub use commands::run;
// The layers below, under the paths the commands (and users of this library) know:
// formats and units; the design; the external-program drivers; the analyses.
pub use tailless_analyses::{aero, battery, fit, flight, prop, propulsion};
pub use tailless_design::{definition, geometry, mass, packing};
pub use tailless_drivers as tools;
pub use tailless_formats::{bench, fields, flightlog, units};
