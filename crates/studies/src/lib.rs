//! The design studies, called with values: explorations over a design space (each
//! case's aircraft and drive made in memory and handed to the table pipeline, the
//! propeller map from the one recipe) and their report page, robustness studies and
//! theirs, the endurance budget's cases, and a study's failures grouped. The CLI's
//! commands turn their arguments into these requests and print what they say.
//!
//! Layer: studies. Imports: `tailless-core`, `tailless-formats`, `tailless-flight`,
//! `tailless-chart`, `tailless-design`,
//! `tailless-drivers`, `tailless-rotor`, `tailless-analyses`, `tailless-pipeline`,
//! `tailless-lsq`.

pub mod budget;
pub mod explore;
pub mod failures;
pub mod robustness;

/// What a study says when it is done: one JSON object for machines, text for a person.
#[derive(Debug)]
pub struct Said {
    pub json: serde_json::Value,
    pub text: String,
}
