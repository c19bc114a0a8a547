//! The `tailless` command-line tool: everything around the core that needs a host —
//! files, external programs, fitting, plots.
//!
//! Layer: the program (arguments → load → call → output) and the studies' reports.
//! Imports: every crate below it (`docs/architecture.md`) and clap.

pub mod cli;
pub mod commands;
pub mod output;
pub mod plot;

pub use commands::run;
