//! What the page's second module makes, in plain Rust (so it is tested natively): a
//! drive from a drive file's sections, a propeller map from geometry or from data, a
//! log's replay through the estimator, and a mission file read. A changed vehicle goes
//! back to the first module as a bundle (the core's checksummed, versioned format, so the
//! first module reads it as it reads any bundle); a mission as JSON of the core's
//! segments and settings.

use serde_json::{Value, json};
use std::path::Path;
use tailless_core::Real;
use tailless_core::estimator::EstimatorConfig;
use tailless_core::estimator::flight::FlightPower;
use tailless_core::math::Scalar;
use tailless_core::mission::MissionSpec;
use tailless_core::propulsion::{Powertrain, PropellerMap};
use tailless_core::vehicle::{Vehicle, VehicleSpec, VehicleStore};
use tailless_flight::replay::{
    Inputs, LOAD_MODELS, NAMES, Px4Settings, Scored, load_log, replay, runs_to_empty, score_fields,
    scores,
};
use tailless_formats::drive::{DriveFile, PropellerSpec};
use tailless_formats::{missionfile, propmap};

type Result<T> = std::result::Result<T, String>;

/// A propeller from its diameter, pitch, blades and style, and the map to compute, as
/// `tailless prop map --diameter … --pitch … --blades … --style … --rpm … --advance-ratio …`
/// takes them (SI; the ranges in the CLI's `a..b:step` syntax). An unknown field is
/// refused, as in every file the project reads.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PropellerGeometry {
    pub diameter_m: f64,
    pub pitch_m: f64,
    pub blades: u32,
    /// `apce` (APC thin electric) or `apcsf` (APC slow flyer).
    pub style: String,
    /// Speeds `a..b:step`, RPM.
    pub rpm: String,
    /// Advance ratios `a..b:step`.
    pub advance_ratio: String,
    /// Air of the map: geopotential altitude, m, and sea-level temperature offset, K.
    #[serde(default)]
    pub altitude_m: f64,
    #[serde(default)]
    pub temperature_offset_k: f64,
    /// Speeds kept for the drive, RPM (a drive file's `rpm_min`/`rpm_max`).
    #[serde(default)]
    pub rpm_min: Option<f64>,
    #[serde(default)]
    pub rpm_max: Option<f64>,
}

/// What a change made: the vehicle to fly now as a bundle (none: the loaded bundle's own),
/// and what the change reports (the drive's notes, the map's figures).
#[derive(Debug)]
pub struct Made {
    pub bundle: Option<Vec<u8>>,
    pub json: Value,
}

/// The loaded bundle's airframe and what the page changed of it.
#[derive(Debug)]
pub struct Workshop {
    store: Box<VehicleStore>,
    /// The page's drive sections, when it gave some.
    drive: Option<DriveFile>,
    /// The page's propeller map, when it made or read one.
    propeller: Option<Box<PropellerMap>>,
    /// The bundle's airframe with the page's drive and propeller.
    redriven: Option<Box<Vehicle>>,
}

impl Workshop {
    /// A workshop on a bundle (the one the page's first module flies).
    pub fn new(bundle: &[u8], name: &str) -> Result<Self> {
        let mut store = Box::<VehicleStore>::default();
        store.load(bundle).map_err(|e| format!("{name}: {e}"))?;
        Ok(Self {
            store,
            drive: None,
            propeller: None,
            redriven: None,
        })
    }

    /// The vehicle as the page has it: the bundle's with the page's drive and propeller.
    fn vehicle(&self) -> Result<&Vehicle> {
        match &self.redriven {
            Some(v) => Ok(v),
            None => self.bundled(),
        }
    }

    /// The vehicle as the bundle has it.
    fn bundled(&self) -> Result<&Vehicle> {
        self.store
            .vehicle()
            .ok_or_else(|| "no vehicle loaded".to_string())
    }

    /// What the page flies now, as a bundle (none: the loaded bundle as it is).
    fn made(&self, json: Value) -> Result<Made> {
        let bundle = match &self.redriven {
            Some(v) => Some(
                tailless_formats::bundle::to_vec(&*Box::new(VehicleSpec::of(v)))
                    .map_err(|e| format!("bundle: {e}"))?,
            ),
            None => None,
        };
        Ok(Made { bundle, json })
    }

    /// A new drive for the loaded airframe, from a drive file's sections (battery, motor,
    /// ESC, wire, gearbox, drives) in TOML; the propeller map stays the bundle's (or the
    /// page's). Cells are the built-in ones by name (`li-ion-8000-16c`, `molicel-p42a`,
    /// …). On an error the drive is unchanged and the message names the section, field
    /// and range. Reports `{notes}`: what the drive file left to estimates.
    pub fn set_drive(&mut self, toml: &str) -> Result<Made> {
        let file: DriveFile = toml::from_str(toml)
            .map_err(|e| tailless_formats::keys::toml_error("drive", toml, &e).to_string())?;
        let (v, notes) = self.rebuild(Some(&file), self.propeller.as_deref())?;
        self.drive = Some(file);
        self.redriven = v;
        self.made(json!({ "notes": notes }))
    }

    /// Back to the bundle's own drive (the page's propeller map, if any, stays).
    pub fn reset_drive(&mut self) -> Result<Made> {
        let (v, _) = self.rebuild(None, self.propeller.as_deref())?;
        self.drive = None;
        self.redriven = v;
        self.made(json!({}))
    }

    /// A propeller from its geometry: the parametric blade, solved by the native
    /// blade-element/vortex solver over the map's grid, written as `tailless prop map`
    /// writes its CSV and read back as a drive file reads it — so the drive flies the very
    /// map the CLI would. Reports the CLI's `prop map --json` fields and the CSV.
    pub fn set_propeller(&mut self, spec: &PropellerGeometry) -> Result<Made> {
        let made = propeller_map(spec).map_err(|e| format!("propeller: {e:#}"))?;
        let (v, _) = self.rebuild(self.drive.as_ref(), Some(&made.map))?;
        self.propeller = Some(made.map);
        self.redriven = v;
        self.made(made.report)
    }

    /// A propeller map from data, as a drive file's `[propeller]` names it (`spec`: format
    /// `apc-per3`, `uiuc` or `csv`, the file names, and optionally `diameter_m`,
    /// `density_kg_m3`, `rpm_min`, `rpm_max`), with the files' texts in the same order:
    /// a shipped APC table, or a user's own. Reports what the map covers.
    pub fn set_propeller_data(&mut self, spec: &PropellerSpec, texts: &[String]) -> Result<Made> {
        if texts.len() != spec.files.len() {
            return Err(format!(
                "propeller: {} files named, {} given",
                spec.files.len(),
                texts.len()
            ));
        }
        let files: Vec<(&str, &Path)> = texts
            .iter()
            .map(String::as_str)
            .zip(spec.files.iter().map(Path::new))
            .collect();
        let (map, coverage) = spec
            .measured_from(&files)
            .and_then(|m| m.to_map())
            .map_err(|e| format!("propeller {}: {e:#}", spec.files.join(", ")))?;
        let (v, _) = self.rebuild(self.drive.as_ref(), Some(&map))?;
        self.propeller = Some(Box::new(map));
        self.redriven = v;
        self.made(json!({
            "propeller": spec.files.join(", "),
            "coverage": coverage,
        }))
    }

    /// Back to the bundle's propeller map.
    pub fn reset_propeller(&mut self) -> Result<Made> {
        let (v, _) = self.rebuild(self.drive.as_ref(), None)?;
        self.propeller = None;
        self.redriven = v;
        self.made(json!({}))
    }

    /// The bundle's airframe with a drive and a propeller map, each the bundle's where not
    /// given (None when both are), and the notes on what the drive file left to estimates.
    fn rebuild(
        &self,
        drive: Option<&DriveFile>,
        propeller: Option<&PropellerMap>,
    ) -> Result<(Option<Box<Vehicle>>, Vec<String>)> {
        let base = self.bundled()?;
        if drive.is_none() && propeller.is_none() {
            return Ok((None, vec![]));
        }
        let own = base.powertrain();
        let map = propeller.unwrap_or(&own.drive().propeller).clone();
        let (powertrain, notes) = match drive {
            Some(file) => {
                let (pt, _, notes) = file
                    .assemble(Path::new("."), map)
                    .map_err(|e| format!("{e:#}"))?;
                (pt, notes)
            }
            None => {
                let mut d = own.drive().clone();
                d.propeller = map;
                let pt = Powertrain::new(*own.pack(), d, own.drives(), own.secondary_current_a())
                    .map_err(|e| format!("drive: {e}"))?;
                (pt, vec![])
            }
        };
        let mut parts = base.parts();
        parts.powertrain = powertrain;
        let v = Vehicle::new(parts).map_err(|e| e.to_string())?;
        Ok((Some(Box::new(v)), notes))
    }

    /// A log (discharge CSV, PX4 ULog, ArduPilot DataFlash) through the on-board
    /// estimator beside PX4's and ArduPilot's methods, as `tailless estimate` replays it:
    /// the vehicle's pack and its needs (`cell` empty), or a cell (a built-in name) with
    /// the log's wiring; scored where the log runs to empty; the remaining times for a
    /// chart (at most 600 points, minutes, held at 1.5 × the log's length).
    pub fn replay(
        &self,
        log: &[u8],
        name: &str,
        cell: &str,
        series: Option<u16>,
        parallel: Option<u16>,
    ) -> Result<Value> {
        let v = self.vehicle()?;
        let pack = *v.powertrain().pack();
        // The cells' own model, as `tailless estimate` takes it: their tables when they
        // have them.
        let (cell_name, the_cell, dynamics, tables, power) = if cell.is_empty() {
            let power = FlightPower::of(v, v.mass_kg()).ok();
            (
                "the vehicle's pack".to_string(),
                *pack.cell(),
                *pack.dynamics(),
                pack.equivalent_circuit().copied(),
                power,
            )
        } else {
            let f =
                tailless_formats::cellfile::CellFile::load(cell).map_err(|e| format!("{e:#}"))?;
            let c = f.cell().map_err(|e| format!("{e:#}"))?;
            let tables = f
                .equivalent_circuit(tailless_formats::cellfile::CellModel::Auto)
                .map_err(|e| format!("{e:#}"))?
                .copied();
            (
                f.name.clone(),
                c,
                f.dynamics.unwrap_or_default(),
                tables,
                None,
            )
        };
        let default_pack = cell.is_empty().then(|| (pack.series(), pack.parallel()));
        let l = load_log(log, Path::new(name), series, parallel, default_pack, 25.0)
            .map_err(|e| format!("{e:#}"))?;
        let d = &l.discharge;
        let mut pack = tailless_core::battery::Pack::new(the_cell, l.series, l.parallel)
            .and_then(|p| p.with_dynamics(dynamics))
            .map_err(|e| format!("pack {}S{}P: {e}", l.series, l.parallel))?;
        pack.set_equivalent_circuit(tables.as_ref())
            .map_err(|e| format!("pack {}S{}P: [ecm] {e}", l.series, l.parallel))?;
        let inputs = Inputs {
            altitude_m: l.altitude_m.clone(),
            airspeed_m_s: l.airspeed_m_s.clone(),
            ..Inputs::default()
        };
        let run = replay(
            d,
            pack,
            power,
            EstimatorConfig {
                current_offset_sigma_a: Real::of(tailless_flight::replay::offset_sigma_for(log)),
                ..EstimatorConfig::default()
            },
            Px4Settings::default(),
            &inputs,
        );
        let end_v = the_cell.cutoff_v().to_f64();
        let lowest = runs_to_empty(d, end_v, f64::INFINITY).ok_or("the log has no samples")?;
        let empty = runs_to_empty(d, end_v, 0.4).is_some();
        let np = f64::from(l.parallel);
        let mut scores_json = serde_json::Map::new();
        if empty {
            let capacity_ah = the_cell.nominal_capacity_ah().to_f64() * np;
            for ((n, points), load) in NAMES
                .iter()
                .zip(scores(d, &run.rows, lowest.0, np))
                .zip(LOAD_MODELS)
            {
                let mut fields = score_fields(&points, capacity_ah, load);
                let charge = |p: &Scored| finite(p.charge_error_pct(capacity_ah));
                fields.insert(
                    "charge_errors_pct".into(),
                    json!(points.iter().map(charge).collect::<Vec<_>>()),
                );
                fields.insert(
                    "time_errors_pct".into(),
                    json!(
                        points
                            .iter()
                            .map(|p| finite(p.time_error_pct()))
                            .collect::<Vec<_>>()
                    ),
                );
                scores_json.insert((*n).into(), Value::Object(fields));
            }
        }
        let t0 = d.time_s.first().copied().unwrap_or(0.0);
        let span_min = (d.time_s.last().copied().unwrap_or(t0) - t0) / 60.0;
        let cap = 1.5 * span_min;
        let step = d.len().div_ceil(600).max(1);
        let minutes = |s: f64| {
            if s.is_finite() {
                (s / 60.0).min(cap)
            } else {
                cap
            }
        };
        let pick: Vec<usize> = (0..d.len()).step_by(step).collect();
        let column = |j: usize| -> Vec<f64> {
            pick.iter()
                .map(|&k| minutes(run.rows[k][j].remaining_s.to_f64()))
                .collect()
        };
        let truth: Vec<Value> = pick
            .iter()
            .map(|&k| {
                if empty && k <= lowest.0 {
                    json!((d.time_s[lowest.0] - d.time_s[k]) / 60.0)
                } else {
                    Value::Null
                }
            })
            .collect();
        let last = run.estimates.last().copied().unwrap_or_default();
        let mut at_end: serde_json::Map<String, Value> = NAMES
            .iter()
            .zip(run.rows.last().copied().unwrap_or_default())
            .map(|(n, r)| {
                (
                    (*n).to_string(),
                    json!({
                        "state_of_charge": r.state_of_charge,
                        "remaining_ah": r.remaining_ah,
                        "remaining_s": finite(r.remaining_s.to_f64()),
                    }),
                )
            })
            .collect();
        if let Some(ours) = at_end.get_mut(NAMES[0]) {
            ours["remaining_wh"] = json!(last.remaining_wh);
        }
        Ok(json!({
            "log": name,
            "cell": cell_name,
            "series": l.series,
            "parallel": l.parallel,
            "samples": d.len(),
            "duration_s": span_min * 60.0,
            "runs_to_empty": empty,
            "scores": Value::Object(scores_json),
            "at_end": Value::Object(at_end),
            "loiter_remaining_s": power.map(|_| finite(last.loiter_remaining_s.to_f64())),
            "flagged_samples": run.estimates.iter().filter(|e| e.flags != 0).count(),
            "health": tailless_flight::replay::health(&run.estimates, d).json,
            "chart": {
                "time_min": pick.iter().map(|&k| (d.time_s[k] - t0) / 60.0).collect::<Vec<_>>(),
                "tailless": column(0),
                "px4": column(1),
                "ardupilot": column(2),
                "truth": truth,
            },
        }))
    }
}

/// A mission file (TOML) as the first module's `mission`/`start_mission` take it: a
/// mission bundle (the core's [`MissionSpec`]), which the core checks there again.
pub fn mission_bundle(toml: &str) -> Result<Vec<u8>> {
    let m = missionfile::parse(toml, Path::new("mission")).map_err(|e| format!("{e:#}"))?;
    tailless_formats::bundle::to_vec(&MissionSpec::of(&m)).map_err(|e| format!("mission: {e}"))
}

/// A propeller map made in the page, and what `tailless prop map --json` says of it.
struct MadeMap {
    map: Box<PropellerMap>,
    report: Value,
}

fn propeller_map(spec: &PropellerGeometry) -> anyhow::Result<MadeMap> {
    use anyhow::{anyhow, bail};
    use tailless_design::blade::Air;
    use tailless_formats::units::{number, values};
    use tailless_rotor::recipe;
    let rpms = values(&spec.rpm, number).map_err(|e| anyhow!("rpm: {e}"))?;
    let js = values(&spec.advance_ratio, number).map_err(|e| anyhow!("advance_ratio: {e}"))?;
    // The core's map holds so many speeds and advance ratios; refuse a bigger grid before
    // spending seconds on it.
    use tailless_core::propulsion::{MAP_ADVANCE_RATIOS, MAP_SPEEDS};
    if rpms.len() > MAP_SPEEDS || js.len() > MAP_ADVANCE_RATIOS {
        bail!(
            "a map of {} speeds × {} advance ratios: the core's holds at most {MAP_SPEEDS} × {MAP_ADVANCE_RATIOS}",
            rpms.len(),
            js.len()
        );
    }
    if !(2..=6).contains(&spec.blades) {
        bail!("blades {} outside 2..6", spec.blades);
    }
    let air = Air::standard(spec.altitude_m, spec.temperature_offset_k)?;
    let made = recipe::map(&recipe::Spec::parametric(
        spec.diameter_m,
        spec.pitch_m,
        spec.blades,
        &spec.style,
        air,
        rpms,
        recipe::Points::AdvanceRatios(js),
    )?)?;
    let csv = made.csv;
    let measured = propmap::parse_csv_grid(&csv, Path::new("propeller map"), None, None)?
        .rpm_between(
            spec.rpm_min.unwrap_or(0.0),
            spec.rpm_max.unwrap_or(f64::INFINITY),
        );
    let (map, _) = measured.to_map()?;
    let mut report = made.report;
    report["csv"] = json!(csv);
    Ok(MadeMap {
        map: Box::new(map),
        report,
    })
}

/// A number for JSON, or null where it is not finite (JSON has no infinity).
fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}
