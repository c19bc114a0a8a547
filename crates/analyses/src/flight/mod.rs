//! Host-side flight: vehicle and mission files (in `tailless-formats`).

pub mod robustness;
