//! One module per command; each returns an [`Output`].

mod aero;
mod atmosphere;
mod battery;
mod battery_ecm;
pub mod budget;
mod drive;
mod estimate;
mod explore;
mod flight;
mod geometry;
mod mass;
mod motor;
mod pack;
mod polar;
mod prop;
mod prop_sections;
mod prop_survey;
mod propulsion;
mod robustness;
mod tables;

use crate::cli::{
    BatteryCommand, Command, DriveCommand, ExploreCommand, MotorCommand, PropCommand,
    PropulsionCommand,
};
use crate::output::Output;
use anyhow::Result;

pub fn run(command: &Command) -> Result<Output> {
    match command {
        Command::Atmosphere(a) => atmosphere::run(a),
        Command::Battery(BatteryCommand::Curve(a)) => battery::curve(a),
        Command::Battery(BatteryCommand::Soc(a)) => battery::soc(a),
        Command::Battery(BatteryCommand::Check(a)) => battery::check(a),
        Command::Battery(BatteryCommand::Fit(a)) => battery::fit(a),
        Command::Battery(BatteryCommand::Capacity(a)) => battery_ecm::capacity(a),
        Command::Mission(a) => flight::mission(a),
        Command::Estimate(a) => estimate::run(a),
        Command::Bundle(a) => flight::bundle(a),
        Command::Geometry(a) => geometry::run(a),
        Command::Mass(a) => mass::run(a),
        Command::Pack(a) => pack::run(a),
        Command::Performance(p) => flight::performance(p),
        Command::Aero(a) => aero::run(a),
        Command::Tables(a) => tables::run(a),
        Command::Stall(a) => tables::stall(a),
        Command::Polar(a) => polar::run(a),
        Command::Prop(PropCommand::Point(a)) => prop::point(a),
        Command::Prop(PropCommand::Map(a)) => prop::map(a),
        Command::Prop(PropCommand::Check(a)) => prop::check(a),
        Command::Prop(PropCommand::Geometry(a)) => prop::geometry(a),
        Command::Prop(PropCommand::Sections(a)) => prop_sections::sections(a),
        Command::Prop(PropCommand::Regressions) => prop::regressions(),
        Command::Drive(DriveCommand::Check(a)) => drive::check(a),
        Command::Motor(MotorCommand::Fit(a)) => motor::fit(a),
        Command::Robustness(a) => robustness::run(a),
        Command::Budget(a) => budget::run(a),
        Command::Explore(a) => match &a.command {
            Some(ExploreCommand::Merge(m)) => explore::merge(m),
            Some(ExploreCommand::Report(r)) => explore::report(r),
            None => explore::run(&a.run),
        },
        Command::Propulsion(a) => match &a.sweep {
            Some(PropulsionCommand::Sweep(s)) => propulsion::sweep(s),
            Some(PropulsionCommand::Regressions) => propulsion::regressions(),
            None => propulsion::point(&a.point),
        },
    }
}

/// Failed cases of a study counted together where their reasons differ only in their
/// numbers, each group shown in its first case's own words.
#[derive(Debug, Clone)]
pub(crate) struct FailureGroup {
    /// The stage it failed at (explore's), empty where there is one.
    pub stage: String,
    /// The first case's reason, as it was said.
    pub example: String,
    /// The cases, by index, in order.
    pub cases: Vec<usize>,
}

impl FailureGroup {
    /// "12 cases (3, 17, 40, …), e.g. case 3: <reason>".
    pub fn line(&self) -> String {
        let shown: Vec<String> = self.cases.iter().take(5).map(usize::to_string).collect();
        let more = if self.cases.len() > 5 { ", …" } else { "" };
        let n = self.cases.len();
        let plural = if n == 1 { "case" } else { "cases" };
        format!(
            "{n} {plural} ({}{more}), e.g. case {}: {}",
            shown.join(", "),
            self.cases.first().copied().unwrap_or(0),
            self.example
        )
    }

    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "stage": self.stage,
            "reason": self.example,
            "cases": self.cases.len(),
            "case_indices": self.cases,
        })
    }
}

/// `(case, stage, reason)` of each failed case, grouped.
pub(crate) fn group_failures<'a>(
    failed: impl Iterator<Item = (usize, &'a str, &'a str)>,
) -> Vec<FailureGroup> {
    let mut groups: Vec<(String, FailureGroup)> = vec![];
    for (case, stage, reason) in failed {
        let key = format!("{stage}\u{0}{}", failure_pattern(reason));
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, g)) => g.cases.push(case),
            None => groups.push((
                key,
                FailureGroup {
                    stage: stage.to_string(),
                    example: reason.to_string(),
                    cases: vec![case],
                },
            )),
        }
    }
    groups.into_iter().map(|(_, g)| g).collect()
}

/// A failure's reason with its numbers taken out (each run of digits one `#`), so that
/// like failures of a study's cases count together; a key only, never shown.
fn failure_pattern(reason: &str) -> String {
    let mut key = String::new();
    for ch in reason.chars() {
        let digit = ch.is_ascii_digit() || ch == '.' || ch == '-' || ch == 'e';
        match (digit, key.ends_with('#')) {
            (true, true) => {}
            (true, false) if ch.is_ascii_digit() => key.push('#'),
            (true, false) => key.push(ch),
            (false, _) => key.push(ch),
        }
    }
    key
}

/// A core scalar from a host `f64` (the CLI parses in f64, the core computes in `Real`).
fn real(v: f64) -> tailless_core::Real {
    tailless_core::math::Scalar::of(v)
}

use tailless_formats::report::js;
