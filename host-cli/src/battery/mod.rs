//! Host-side battery tools: cell files, discharge logs and fitting.

pub mod cellfile;
pub mod discharge;
pub mod fit;
