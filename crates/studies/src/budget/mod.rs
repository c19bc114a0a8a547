//! The endurance budget (`tailless budget`): the budget file, each case through the
//! tables and the mission, and the table, plot and README section of the result.

pub mod case;
pub mod file;
mod report;
mod rows;
pub mod run;
