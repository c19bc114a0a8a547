//! The propeller blade: its geometry (measured or parametric), its section model, and
//! the operating point every rotor analysis answers in.

pub mod family;
pub mod geometry;
mod operating;
pub mod section;

pub use operating::{Air, Performance};
