//! The host's analyses, between the external-program drivers and the CLI: airfoil
//! polars and their fits, the vehicle's aerodynamics from AVL, parasite drag and stall,
//! propeller maps from XROTOR or the native blade-element solver and their checks
//! against data, and the fits of battery models to discharge logs.
//!
//! Layer: analyses and fits. Imports: `tailless-core`, `tailless-formats`, `tailless-flight`, `tailless-design`, `tailless-drivers`, `tailless-rotor`, `tailless-lsq`.

pub mod aero;
pub mod battery;
pub mod flight;
pub mod propeller;
pub mod propulsion;
pub mod sampling;
