//! Aerodynamics on the host: airfoil polars (Xfoil), the vehicle's (AVL), parasite drag
//! and stall — what `tailless tables` turns into the core's aerodynamic tables.

pub mod body;
pub mod parasite;
pub mod polar;
pub mod polar_fit;
pub mod profile;
pub mod tables;
pub mod vlm;
