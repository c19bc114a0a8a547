//! Propellers from their geometry: blade geometry (measured or parametric), the section
//! model, the native blade-element/vortex solver, the XROTOR driver, maps and checks
//! against data.

pub mod compare;
pub mod map;
pub mod polar;
pub mod survey;
