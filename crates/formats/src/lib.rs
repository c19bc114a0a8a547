//! The files tailless reads and writes, and the units people type — the layer below the
//! analyses, the external-program drivers and the CLI. Every parser names the file, the
//! field, the value and what is allowed.
//!
//! Layer: files and units. Imports: `tailless-core`, `tailless-lsq`.

pub mod atomic;
pub mod bench;
pub mod bundle;
pub mod cellfile;
pub mod comments;
pub mod discharge;
pub mod drive;
pub mod fields;
pub mod flightlog;
pub mod keys;
pub mod lines;
pub mod missionfile;
pub mod polar;
pub mod propmap;
pub mod regress;
pub mod units;
pub mod vehicle;
