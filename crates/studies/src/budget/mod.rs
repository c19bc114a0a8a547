//! The endurance budget (`tailless budget`): the budget file and each case through the
//! tables and the mission.

pub mod case;
pub mod file;
