//! Airfoils and the wing's geometry (MODELS §5).

pub mod airfoil;
pub mod wing;
