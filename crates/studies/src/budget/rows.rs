//! A budget's rows: each option of each choice, what its case gave, and the share of a
//! target's distance an endurance closes (what the run fills and the report prints).

use super::case::{Case, Outcome};
use super::file::Target;

/// One option of one choice.
pub(super) struct Row {
    pub(super) choice: &'static str,
    pub(super) option: String,
    /// The option the aircraft's files take.
    pub(super) baseline: bool,
    pub(super) slug: String,
    pub(super) case: Case,
}

/// A row with what its case gave.
pub(super) struct Done {
    pub(super) row: Row,
    pub(super) outcome: std::result::Result<Outcome, String>,
}

/// Share of the distance from the baseline to `target` that an endurance closes.
pub(super) fn share(baseline_s: f64, endurance_s: f64, target: &Target) -> f64 {
    (baseline_s - endurance_s) / (baseline_s - target.endurance_s)
}
