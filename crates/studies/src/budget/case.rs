//! One case of the budget: the aircraft, drive and mission with the case's options written
//! in, through the table pipeline (its external runs cached by content across the cases)
//! and the mission in the core.

use super::file::{Blades, Budget};
use anyhow::{Context, Result, anyhow};
use std::path::{Path, PathBuf};
use tailless_analyses::aero::tables::StallReynolds;
use tailless_core::math::Scalar;
use tailless_core::mission::{Mission, NullRecorder, Segment, SegmentKind, Summary};
use tailless_core::vehicle::Vehicle;
use tailless_design::definition::Aircraft;
use tailless_drivers::avl::AvlSession;
use tailless_formats::atomic::write_atomic;
use tailless_formats::cellfile::CellFile;
use tailless_pipeline::{Drive, PolarExtent, Resolution, Settings, Tools, Viscous, build_with};

/// The propeller a case flies.
#[derive(Debug, Clone, PartialEq)]
pub enum Propeller {
    /// The drive's own map.
    AsDrive,
    /// A map CSV made here (the drive's recipe solved again another way).
    Map(PathBuf),
    /// APC's PER3 table taken at a diameter (m).
    Per3(PathBuf, f64),
}

/// The cell a case flies.
#[derive(Debug, Clone, PartialEq)]
pub enum CellChoice {
    AsDrive,
    /// Another cell file, at the drive cell's nominal capacity (A·h), on one model.
    Fitted {
        cell: String,
        capacity_ah: f64,
        model: &'static str,
    },
}

/// Every modelling choice of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub viscous: Viscous,
    /// Parasite drag not on the wing, on the wing area.
    pub extra_cd0: f64,
    /// The budget's `[[pod.body]]` described in the aircraft.
    pub body: bool,
    pub propeller: Propeller,
    pub cell: CellChoice,
    /// A.
    pub secondary_current_a: f64,
    /// Fraction of the rated capacity the loiter keeps.
    pub reserve: Option<f64>,
}

/// What every case shares: the definitions as read, paths made absolute.
#[derive(Debug)]
pub struct Shared {
    pub budget: Budget,
    pub aircraft: toml::Table,
    pub drive: toml::Table,
    pub mission: Mission,
    pub tools: Tools,
    pub cache: PathBuf,
    pub cases: PathBuf,
}

/// What one case gave.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Outcome {
    pub endurance_s: f64,
    pub energy_wh: f64,
    /// The last segment's: why it ended, how long, its mean pack power (W).
    pub end_reason: &'static str,
    pub last_segment_s: f64,
    pub last_segment_power_w: f64,
    pub min_cell_voltage_v: f64,
}

/// A case's outcome and its external runs: taken from the cache, and in all.
#[derive(Debug)]
pub struct Ran {
    pub outcome: Outcome,
    pub cache_hits: usize,
    pub external_runs: usize,
}

fn read_toml(p: &Path) -> Result<toml::Table> {
    let text =
        std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
    toml::from_str(&text).with_context(|| p.display().to_string())
}

impl Shared {
    pub fn new(budget: Budget, tools: Tools, out: &Path, cache: Option<&Path>) -> Result<Self> {
        let ac_dir = budget
            .aircraft
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let mut aircraft = read_toml(&budget.aircraft)?;
        crate::explore::case::absolutize(&mut aircraft, &ac_dir);
        let path_of = |key: &str| {
            aircraft
                .get(key)
                .and_then(toml::Value::as_str)
                .map(PathBuf::from)
                .ok_or_else(|| anyhow!("{}: no {key} file", budget.aircraft.display()))
        };
        let drive_path = path_of("drive")?;
        let mission = tailless_formats::missionfile::load(&path_of("mission")?)?;
        let drive_dir = drive_path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let mut drive = read_toml(&drive_path)?;
        crate::explore::case::absolutize(&mut drive, &drive_dir);
        // The drive is read whole here, so a bad one is said before any external run.
        tailless_formats::drive::DriveFile::load(&drive_path)?;
        let out = std::path::absolute(out)?;
        let cache = match cache {
            Some(c) => std::path::absolute(c)?,
            None => out.join("cache"),
        };
        Ok(Self {
            budget,
            aircraft,
            drive,
            mission,
            tools,
            cache,
            cases: out.join("cases"),
        })
    }

    /// The case the files describe, as `tailless tables` and `tailless mission` take them.
    pub fn baseline(&self) -> Case {
        Case {
            viscous: Viscous::Buildup,
            extra_cd0: 0.005,
            body: false,
            propeller: Propeller::AsDrive,
            cell: CellChoice::AsDrive,
            secondary_current_a: self
                .drive
                .get("secondary_current_a")
                .and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
                .unwrap_or(0.0),
            reserve: None,
        }
    }

    /// The drive cell's nominal capacity, A·h (what a fitted cell is taken at).
    pub fn drive_cell_capacity_ah(&self) -> Result<f64> {
        let spec = self
            .drive
            .get("battery")
            .and_then(|b| b.get("cell"))
            .and_then(toml::Value::as_str)
            .ok_or_else(|| anyhow!("drive: no battery.cell"))?;
        let f = CellFile::load(spec)?;
        let p = &f.params;
        Ok(p.nominal_capacity_ah.unwrap_or(p.capacity_ah).to_f64())
    }

    /// The recipe's map with `blade` along the blade, its CSV written to `path` (which
    /// the cases' drives read).
    pub fn map(&self, blade: Blades, path: &Path) -> Result<()> {
        let Some(recipe) = &self.budget.map_recipe else {
            return Err(anyhow!("budget file: no [propeller.map] recipe"));
        };
        let made = tailless_rotor::recipe::map(&recipe.spec(blade)?)?;
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        write_atomic(path, made.csv.as_bytes())
    }

    /// Case `case` in `cases/<slug>`: its files, its bundle, its mission.
    pub fn run(&self, slug: &str, case: &Case, avl: &mut AvlSession) -> Result<Ran> {
        let dir = self.cases.join(slug);
        std::fs::create_dir_all(&dir)?;
        let (aircraft, drive) = self.definitions(case, &dir)?;
        let (ac_path, drive_path) = (dir.join("aircraft.toml"), dir.join("drive.toml"));
        // For inspection: the pipeline is given the values.
        write_atomic(&drive_path, toml::to_string(&drive)?.as_bytes())?;
        write_atomic(&ac_path, toml::to_string(&aircraft)?.as_bytes())?;
        let drive = Drive::from_table(&drive, &dir, &drive_path)?;
        let aircraft = Aircraft::from_table(&aircraft, &dir, &ac_path)?;
        let settings = Settings {
            out: dir.clone(),
            reference_altitude_m: 0.0,
            laminar_fraction: 0.5,
            extra_cd0: case.extra_cd0,
            stall_reynolds: StallReynolds::Mac,
            viscous: case.viscous,
            polars: PolarExtent::Whole,
            resolution: Resolution::TABLES,
            cache: Some(self.cache.clone()),
            quiet: true,
            tools: self.tools.clone(),
        };
        let built = build_with(&aircraft, &drive, &settings, avl)?;
        write_atomic(&dir.join("bundle.bin"), &built.bundle)?;
        let vehicle = Vehicle::from_bundle(&built.bundle)
            .map(Box::new)
            .map_err(|e| anyhow!("bundle: {e}"))?;
        let mission = self.mission_with(case.reserve)?;
        let s: Summary = tailless_flight::flown::fly(&vehicle, &mission, &mut NullRecorder)?;
        let last = s
            .segments
            .last()
            .ok_or_else(|| anyhow!("mission: no segments"))?;
        let outcome = Outcome {
            endurance_s: s.total_time_s,
            energy_wh: s.energy_wh,
            end_reason: last.end_reason.name(),
            last_segment_s: last.duration_s,
            last_segment_power_w: last.energy_wh * 3600.0 / last.duration_s.max(1e-9),
            min_cell_voltage_v: s.min_cell_voltage_v.to_f64(),
        };
        Ok(Ran {
            outcome,
            cache_hits: built.hits,
            external_runs: built.runs,
        })
    }

    /// The aircraft and drive definitions of `case`.
    fn definitions(&self, case: &Case, dir: &Path) -> Result<(toml::Table, toml::Table)> {
        let mut aircraft = self.aircraft.clone();
        let mut drive = self.drive.clone();
        if case.body {
            let bodies = aircraft
                .entry("body")
                .or_insert_with(|| toml::Value::Array(vec![]));
            if let toml::Value::Array(a) = bodies {
                a.extend(self.budget.body.iter().cloned().map(toml::Value::Table));
            }
        }
        let float = toml::Value::Float;
        let text = |s: &str| toml::Value::String(s.to_string());
        drive.insert(
            "secondary_current_a".into(),
            float(case.secondary_current_a),
        );
        let map_table = |format: &str, file: &Path, diameter: Option<f64>| {
            let mut t = toml::Table::new();
            t.insert("format".into(), text(format));
            t.insert(
                "files".into(),
                toml::Value::Array(vec![text(&file.display().to_string())]),
            );
            if let Some(d) = diameter {
                t.insert("diameter_m".into(), float(d));
            }
            // The speed band the drive keeps from its own map.
            if let Some(own) = self.drive.get("propeller").and_then(toml::Value::as_table) {
                for k in ["rpm_min", "rpm_max"] {
                    if let Some(v) = own.get(k) {
                        t.insert(k.into(), v.clone());
                    }
                }
            }
            toml::Value::Table(t)
        };
        match &case.propeller {
            Propeller::AsDrive => {}
            Propeller::Map(p) => {
                drive.insert("propeller".into(), map_table("csv", p, None));
            }
            Propeller::Per3(p, d) => {
                drive.insert("propeller".into(), map_table("apc-per3", p, Some(*d)));
            }
        }
        if let CellChoice::Fitted {
            cell,
            capacity_ah,
            model,
        } = &case.cell
            && let Some(b) = drive.get_mut("battery").and_then(toml::Value::as_table_mut)
        {
            b.insert("cell".into(), text(cell));
            b.insert("cell_capacity".into(), text(&format!("{capacity_ah} Ah")));
            b.insert("model".into(), text(model));
        }
        aircraft.insert(
            "drive".into(),
            text(&dir.join("drive.toml").display().to_string()),
        );
        Ok((aircraft, drive))
    }

    /// The mission, its discharge keeping `reserve` of the rated capacity when given.
    fn mission_with(&self, reserve: Option<f64>) -> Result<Mission> {
        let Some(fraction) = reserve else {
            return Ok(self.mission.clone());
        };
        let mut segments: Vec<Segment> = self.mission.segments().to_vec();
        let mut found = false;
        for s in &mut segments {
            if let SegmentKind::LoiterUntilDischarged {
                reserve_fraction, ..
            } = &mut s.kind
            {
                *reserve_fraction = tailless_core::Real::of(fraction);
                found = true;
            }
        }
        if !found {
            return Err(anyhow!(
                "end.reserve: the mission has no loiter_until_discharged segment to end on it"
            ));
        }
        Mission::new(&segments, *self.mission.settings()).map_err(|e| anyhow!("mission: {e}"))
    }
}
