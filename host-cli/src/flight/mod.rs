//! Host-side flight: vehicle and mission files.

pub mod missionfile;
pub mod vehicle;
