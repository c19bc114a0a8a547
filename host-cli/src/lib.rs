//! The `tailless` command-line tool: everything around the core that needs a host —
//! files, external programs, fitting, plots.

pub mod cli;
pub mod commands;
pub mod output;
pub mod plot;

pub use commands::run;
