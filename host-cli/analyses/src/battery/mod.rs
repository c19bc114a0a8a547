//! Host-side battery tools: cell files and discharge logs (in `tailless-formats`), and
//! fitting.

pub use tailless_formats::{cellfile, discharge};
pub mod ecm_fit;
pub mod fit;
