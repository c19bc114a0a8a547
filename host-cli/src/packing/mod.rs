//! Battery-cell packing (MODELS §7).

pub mod section;
pub mod wing;
