//! Host-side propulsion: drive files and propeller data importers (in
//! `tailless-formats`).

pub mod bench;
pub mod motor_fit;
