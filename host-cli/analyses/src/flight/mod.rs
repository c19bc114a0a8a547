//! Host-side flight: vehicle and mission files (in `tailless-formats`).

pub use tailless_formats::{missionfile, vehicle};
pub mod robustness;
