//! One module per command; each returns an [`Output`].

mod aero;
mod atmosphere;
mod battery;
mod battery_ecm;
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
        Command::Robustness(a) => {
            let said = tailless_studies::robustness::run(&tailless_studies::robustness::Request {
                study: a.study.clone(),
                cases: a.cases,
                seed: a.seed,
                csv: a.csv.clone(),
                svg: a.svg.clone(),
                report: a.report.clone(),
            })?;
            Ok(Output {
                json: said.json,
                text: said.text,
            })
        }
        Command::Budget(a) => {
            let said =
                tailless_studies::budget::run::run(&tailless_studies::budget::run::Request {
                    budget: a.budget.clone(),
                    out: a.out.clone(),
                    cache: a.cache.clone(),
                    readme: a.readme.clone(),
                    tools: tables::tools(&a.tools),
                })?;
            Ok(Output {
                json: said.json,
                text: said.text,
            })
        }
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
