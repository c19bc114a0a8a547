//! Host-side battery tools: cell files and discharge logs (in `tailless-formats`), and
//! fitting.

pub mod ecm_fit;
pub mod fit;
