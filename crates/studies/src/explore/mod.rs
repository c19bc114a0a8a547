//! A design study (`tailless explore`): the study file, each case through the whole
//! chain, the records, and the response surfaces fitted to them.

pub mod case;
pub mod records;
pub mod report;
pub mod study;
pub mod surrogate;
