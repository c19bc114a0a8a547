//! The `tailless` command-line tool: everything around the core that needs a host —
//! files, external programs, fitting, plots.
//!
//! Layer: the program (arguments → load → call → output), one module a command.
//! Imports: every crate below it (`docs/architecture.md`) and clap.

pub mod cli;
pub mod commands;
pub mod output;

pub use commands::run;
