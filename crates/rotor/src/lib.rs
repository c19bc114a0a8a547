//! Propellers from their geometry, as the CLI and the browser both compute them: the
//! native blade-element/vortex solver, the parametric propeller (diameter, pitch, blades,
//! style), and maps over airspeed × RPM with the points the solver could not balance
//! left out by one rule. Threads (rayon), progress bars and XROTOR stay in
//! `tailless-analyses`, so this builds for wasm32.
//!
//! Layer: propellers from geometry (builds for wasm32). Imports: `tailless-formats`, `tailless-design`, `tailless-lsq`.

pub mod bemt;
pub mod map;
pub mod parametric;
pub mod recipe;
pub mod sections;
