//! The design studies' engines, called with values: explorations over a design space
//! (each case's aircraft and drive written in memory and handed to the table pipeline,
//! the propeller map from the one recipe), the endurance budget's cases, and a study's
//! failures grouped. The CLI's `explore` and `budget` commands read the files, call
//! these and write the reports.
//!
//! Layer: studies. Imports: `tailless-core`, `tailless-formats`, `tailless-flight`, `tailless-design`,
//! `tailless-drivers`, `tailless-rotor`, `tailless-analyses`, `tailless-pipeline`,
//! `tailless-lsq`.

pub mod budget;
pub mod explore;
pub mod failures;
