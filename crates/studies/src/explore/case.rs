//! One case through the whole chain: the baseline's aircraft and drive files with the
//! case's values written in, the propeller's map (shared between cases with the same
//! propeller), the table pipeline (geometry, packing, mass, Xfoil, AVL, stall, bundle;
//! its external runs cached by content across the study), then the mission in-process.
//! A case never fails the study: what went wrong is its record's `failure`.

use super::records::{Failure, Record};
use super::study::{Key, Propeller, Study, Target, component_mass_kg, quantity, set, si};
use anyhow::{Context, Result, anyhow};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tailless_analyses::aero::tables::StallReynolds;
use tailless_core::math::Scalar;
use tailless_core::mission::{Mission, NullRecorder};
use tailless_core::vehicle::Vehicle;
use tailless_design::blade::Air;
use tailless_design::definition::Aircraft;
use tailless_drivers::avl::AvlSession;
use tailless_formats::atomic::write_atomic;
use tailless_formats::units;
use tailless_pipeline::{Built, Drive, Settings, Tools, Viscous, build_with, hash};
use tailless_rotor::recipe::{Points, Spec};

/// What every case shares.
#[derive(Debug)]
pub struct Shared {
    pub study: Study,
    pub aircraft: toml::Table,
    pub drive: toml::Table,
    pub mission: Mission,
    pub tools: Tools,
    /// Xfoil and AVL results, by content.
    pub cache: PathBuf,
    /// Propeller maps, by content.
    pub props: PathBuf,
    /// Each case's files and runs (`cases/<index>`).
    pub cases: PathBuf,
    pub keep_work: bool,
}

impl Shared {
    pub fn new(
        study: Study,
        tools: Tools,
        out: &Path,
        cache: Option<&Path>,
        keep_work: bool,
    ) -> Result<Self> {
        let read = |p: &Path| -> Result<toml::Table> {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            toml::from_str(&text).with_context(|| format!("{}", p.display()))
        };
        let ac_dir = study
            .aircraft
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let mut aircraft = read(&study.aircraft)?;
        absolutize(&mut aircraft, &ac_dir);
        let drive_path = aircraft
            .get("drive")
            .and_then(|d| d.as_str())
            .map(PathBuf::from)
            .ok_or_else(|| anyhow!("aircraft file: no drive"))?;
        let mut drive = read(&drive_path)?;
        absolutize(&mut drive, drive_path.parent().unwrap_or(Path::new(".")));
        let mission = tailless_formats::missionfile::load(&study.mission)?;
        // Every path a case writes into its drive file or sends to the AVL server (which
        // changes into each design's directory) must name the same file from anywhere.
        let absolute = |p: &Path| {
            std::path::absolute(p).with_context(|| format!("cannot resolve {}", p.display()))
        };
        let out = absolute(out)?;
        let cache = cache.map(absolute).transpose()?;
        Ok(Self {
            study,
            aircraft,
            drive,
            mission,
            tools,
            cache: cache.unwrap_or_else(|| out.join("cache")),
            props: out.join("props"),
            cases: out.join("cases"),
            keep_work,
        })
    }
}

/// File paths in a definition made absolute (those naming a file beside it), so the
/// case's copy, written elsewhere, names the same files.
pub fn absolutize(t: &mut toml::Table, dir: &Path) {
    fn walk(v: &mut toml::Value, dir: &Path) {
        match v {
            toml::Value::String(s) => {
                let p = dir.join(&*s);
                if !s.is_empty() && p.is_file() {
                    *s = std::path::absolute(&p)
                        .unwrap_or(p)
                        .to_string_lossy()
                        .into_owned();
                }
            }
            toml::Value::Array(a) => a.iter_mut().for_each(|x| walk(x, dir)),
            toml::Value::Table(t) => t.iter_mut().for_each(|(_, x)| walk(x, dir)),
            _ => {}
        }
    }
    t.iter_mut().for_each(|(_, v)| walk(v, dir));
}

/// The value as the field takes it: text with the unit where one is given and the field
/// reads units (the aircraft file), SI otherwise; an integer where the field is one.
fn field_value(
    old: Option<&toml::Value>,
    v: f64,
    unit: Option<&str>,
    reads_units: bool,
) -> Result<toml::Value> {
    Ok(match (unit, old) {
        (Some(u), _) if reads_units => toml::Value::String(format!("{v} {u}")),
        (Some(u), _) => toml::Value::Float(si(v, u).map_err(|e| anyhow!(e))?),
        (None, Some(toml::Value::Integer(_))) => toml::Value::Integer(v.round() as i64),
        (None, _) => toml::Value::Float(v),
    })
}

/// The propeller's map CSV for `p`, computed once per distinct propeller and RPM band.
fn propeller_map(sh: &Shared, p: &Propeller, rpm_max: f64) -> Result<PathBuf> {
    let rpm_max = (rpm_max / 500.0).ceil() * 500.0;
    let step = ((rpm_max - 1000.0) / 20.0 / 100.0).ceil().max(1.0) * 100.0;
    let key = hash(&[&format!(
        "parametric {} m × {} m, {} blades, {}, 1000..{rpm_max}:{step} RPM, J 0..0.99:0.03",
        p.diameter_m, p.pitch_m, p.blades, p.style
    )]);
    let path = sh.props.join(format!("prop-{key}.csv"));
    if path.is_file() {
        return Ok(path);
    }
    let spec = Spec::parametric(
        p.diameter_m,
        p.pitch_m,
        p.blades,
        p.style,
        Air::standard(0.0, 0.0)?,
        units::stepped(1000.0, rpm_max, step).map_err(|e| anyhow!("propeller map RPM {e}"))?,
        Points::AdvanceRatios(units::stepped(0.0, 0.99, 0.03).map_err(|e| anyhow!(e))?),
    )?;
    let made = tailless_rotor::recipe::map(&spec)?;
    std::fs::create_dir_all(&sh.props)?;
    write_atomic(&path, made.csv.as_bytes())?;
    Ok(path)
}

/// Runs case `index` with `values` (the study's variables, in their units).
pub fn run_case(sh: &Shared, index: usize, values: &[f64], avl: &mut AvlSession) -> Record {
    run_in(
        sh,
        index,
        values,
        &sh.cases.join(format!("{index:06}")),
        avl,
    )
}

/// The baseline itself (its own values), as case `index` (one past the study's last),
/// in `cases/baseline`, or `cases/baseline-K-of-N` for shard K of N: shards writing into
/// one output directory (GNU parallel, a job array) may each run it at once, and one's
/// clean-up must not take the other's files away mid-run.
pub fn run_baseline(
    sh: &Shared,
    index: usize,
    shard: Option<(usize, usize)>,
    avl: &mut AvlSession,
) -> Result<Record> {
    let values = sh.study.baseline_values(&sh.aircraft, &sh.drive)?;
    let dir = match shard {
        Some((k, n)) => format!("baseline-{k}-of-{n}"),
        None => "baseline".into(),
    };
    Ok(run_in(sh, index, &values, &sh.cases.join(dir), avl))
}

fn run_in(sh: &Shared, index: usize, values: &[f64], dir: &Path, avl: &mut AvlSession) -> Record {
    let mut rec = Record::new(&sh.study, index, values);
    let dir = dir.to_path_buf();
    let result = chain(sh, values, &dir, avl, &mut rec);
    if let Err((stage, e)) = result {
        rec.failure = Some(Failure {
            stage: stage.into(),
            reason: format!("{e:#}"),
        });
    }
    if rec.failure.is_none() && !sh.keep_work {
        let _ = std::fs::remove_dir_all(&dir);
    }
    rec
}

/// A case's aircraft and drive definitions and propeller: the baseline's with the case's
/// values written in and the study's rules applied (all but the rating, which needs the
/// drive solved).
#[derive(Debug)]
pub struct Applied {
    pub aircraft: toml::Table,
    pub drive: toml::Table,
    pub propeller: Option<Propeller>,
    pub structure_mass_kg: Option<f64>,
}

pub fn apply(sh: &Shared, values: &[f64]) -> Result<Applied> {
    let mut aircraft = sh.aircraft.clone();
    let mut drive = sh.drive.clone();
    let mut prop = sh.study.propeller;
    let mut pitch_to_diameter = None;
    for (v, &x) in sh.study.variables.iter().zip(values) {
        let unit = v.unit.as_deref();
        let r = match &v.target {
            Target::Aircraft(keys) => write(&mut aircraft, keys, x, unit, true),
            Target::Drive(keys) => write(&mut drive, keys, x, unit, false),
            Target::PropellerDiameter | Target::PropellerPitch => {
                let m = match unit {
                    Some(u) => si(x, u).map_err(|e| anyhow!(e)),
                    None => Ok(x),
                };
                m.map(|m| {
                    if let Some(p) = prop.as_mut() {
                        if v.target == Target::PropellerDiameter {
                            p.diameter_m = m;
                        } else {
                            p.pitch_m = m;
                        }
                    }
                })
            }
            Target::PropellerPitchToDiameter => {
                pitch_to_diameter = Some(x);
                Ok(())
            }
        };
        r.with_context(|| format!("variable {}", v.name))?;
    }
    if let (Some(p), Some(r)) = (prop.as_mut(), pitch_to_diameter) {
        p.pitch_m = r * p.diameter_m;
    }
    let rules = sh.study.rules;
    let mut structure_mass_kg = None;
    if rules.motor_from_kv {
        let mass = component_mass_kg(&aircraft, "motor");
        if let Some(m) = drive.get_mut("motor").and_then(toml::Value::as_table_mut) {
            m.remove("resistance_ohm");
            m.remove("no_load_current_a");
            if let Some(kg) = mass {
                m.insert("mass_kg".into(), toml::Value::Float(kg));
            }
        }
    }
    if rules.structure_scales_with_area {
        let area = |t: &toml::Table| {
            t.get("wing")
                .and_then(|w| w.get("target_area"))
                .and_then(|a| quantity(a, units::area_m2))
        };
        let scaled = (|| {
            let base = area(&sh.aircraft)?;
            let now = area(&aircraft)?;
            let m = quantity(sh.aircraft.get("structure")?.get("mass")?, units::mass_kg)?;
            Some(m * now / base)
        })();
        let kg = scaled.ok_or_else(|| {
            anyhow!("rules.structure_scales_with_area: no wing.target_area or structure.mass")
        })?;
        if let Some(st) = aircraft
            .get_mut("structure")
            .and_then(toml::Value::as_table_mut)
        {
            st.insert("mass".into(), toml::Value::String(format!("{kg} kg")));
        }
        structure_mass_kg = Some(kg);
    }
    Ok(Applied {
        aircraft,
        drive,
        propeller: prop,
        structure_mass_kg,
    })
}

type Staged<T> = std::result::Result<T, (&'static str, anyhow::Error)>;

fn at<T>(stage: &'static str, r: Result<T>) -> Staged<T> {
    r.map_err(|e| (stage, e))
}

fn chain(
    sh: &Shared,
    values: &[f64],
    dir: &Path,
    avl: &mut AvlSession,
    rec: &mut Record,
) -> Staged<()> {
    let t = Instant::now();
    let Applied {
        mut aircraft,
        mut drive,
        propeller: prop,
        structure_mass_kg,
    } = at("files", apply(sh, values))?;
    if let Some(kg) = structure_mass_kg {
        rec.responses.insert("structure_mass_kg".into(), kg);
    }
    at("files", std::fs::create_dir_all(dir).map_err(Into::into))?;
    rec.seconds
        .insert("files".into(), t.elapsed().as_secs_f64());
    if let Some(p) = &prop {
        let t = Instant::now();
        let kv = drive
            .get("motor")
            .and_then(|m| m.get("kv_rpm_per_v"))
            .and_then(toml::Value::as_float)
            .unwrap_or(1000.0);
        let series = drive
            .get("battery")
            .and_then(|b| b.get("series"))
            .and_then(toml::Value::as_integer)
            .unwrap_or(4) as f64;
        // The fastest the motor can turn the propeller: Kv at a full cell's 4.2 V.
        let rpm_max = (kv * series * 4.2).clamp(3000.0, 40_000.0);
        let path = at("propeller", propeller_map(sh, p, rpm_max))?;
        let table = toml::Value::Table(toml::Table::from_iter([
            ("format".to_string(), toml::Value::String("csv".into())),
            (
                "files".to_string(),
                toml::Value::Array(vec![toml::Value::String(path.display().to_string())]),
            ),
        ]));
        drive.insert("propeller".into(), table);
        rec.seconds
            .insert("propeller".into(), t.elapsed().as_secs_f64());
    }
    let rules = sh.study.rules;
    let drive_path = dir.join("drive.toml");
    let ac_path = dir.join("aircraft.toml");
    if let Some(k) = rules.rating_from_static_current {
        let t = Instant::now();
        let (motor_a, esc_a) = at("rating", static_currents(&drive, &drive_path))?;
        rec.responses
            .insert("static_motor_current_a".into(), motor_a);
        let rated = |d: &toml::Table, part: &str| {
            d.get(part)
                .and_then(|p| p.get("max_current_a"))
                .and_then(toml::Value::as_float)
        };
        for (part, current) in [("motor", motor_a), ("esc", esc_a)] {
            if rated(&drive, part).is_some_and(|r| current > r)
                && let Some(p) = drive.get_mut(part).and_then(toml::Value::as_table_mut)
            {
                p.insert("max_current_a".into(), toml::Value::Float(k * current));
            }
        }
        if let Some(r) = rated(&drive, "motor") {
            rec.responses.insert("motor_rating_a".into(), r);
        }
        rec.seconds
            .insert("rating".into(), t.elapsed().as_secs_f64());
    }
    aircraft.insert(
        "drive".into(),
        toml::Value::String(drive_path.display().to_string()),
    );
    aircraft.insert(
        "mission".into(),
        toml::Value::String(sh.study.mission.display().to_string()),
    );
    let written = toml::to_string(&drive)
        .map_err(anyhow::Error::from)
        .and_then(|d| write_atomic(&drive_path, d.as_bytes()))
        .and_then(|()| {
            toml::to_string(&aircraft)
                .map_err(anyhow::Error::from)
                .and_then(|a| write_atomic(&ac_path, a.as_bytes()))
        });
    at("files", written)?;
    // The files are for inspection: the pipeline is given the values (read as the
    // pipeline would read the files, so a failure is put down to the same stage).
    let staged = |e: anyhow::Error| (stage_of(&e), e);
    let drive = Drive::from_table(&drive, dir, &drive_path).map_err(staged)?;
    let aircraft = Aircraft::from_table(&aircraft, dir, &ac_path).map_err(staged)?;
    let settings = Settings {
        out: dir.to_path_buf(),
        reference_altitude_m: units::length_m(&sh.study.tables.reference_altitude).unwrap_or(0.0),
        laminar_fraction: sh.study.tables.laminar_fraction,
        extra_cd0: sh.study.tables.extra_cd0,
        stall_reynolds: StallReynolds::Mac,
        viscous: Viscous::Buildup,
        polars: sh.study.tables.polars,
        resolution: sh.study.resolution,
        cache: Some(sh.cache.clone()),
        quiet: true,
        tools: sh.tools.clone(),
    };
    let built = build_with(&aircraft, &drive, &settings, avl).map_err(staged)?;
    for (stage, s) in &built.timings {
        rec.seconds.insert((*stage).into(), *s);
    }
    table_responses(&built, &mut rec.responses);
    let t = Instant::now();
    let vehicle = at(
        "mission",
        Vehicle::from_bundle(&built.bundle)
            .map(Box::new)
            .map_err(|e| anyhow!("bundle: {e}")),
    )?;
    let pack = vehicle.powertrain().pack();
    rec.responses.insert(
        "cells".into(),
        f64::from(pack.series()) * f64::from(pack.parallel()),
    );
    let flown = at(
        "mission",
        tailless_flight::flown::fly(&vehicle, &sh.mission, &mut NullRecorder),
    )?;
    let r = &mut rec.responses;
    r.insert("endurance_s".into(), flown.total_time_s);
    r.insert("time_to_climb_s".into(), flown.time_to_climb_s);
    r.insert("energy_wh".into(), flown.energy_wh);
    r.insert(
        "min_cell_voltage_v".into(),
        Scalar::to_f64(flown.min_cell_voltage_v),
    );
    r.insert(
        "max_pack_current_a".into(),
        Scalar::to_f64(flown.max_pack_current_a),
    );
    rec.seconds
        .insert("mission".into(), t.elapsed().as_secs_f64());
    Ok(())
}

/// The motor's and ESC's currents at full throttle, standing still at sea level, with a
/// full pack (the drive read as a mission would, called `path` in errors).
fn static_currents(drive: &toml::Table, path: &Path) -> Result<(f64, f64)> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let d = Drive::from_table(drive, dir, path)?.loaded;
    let c = tailless_core::propulsion::Conditions {
        airspeed_m_s: Scalar::of(0.0),
        density_kg_m3: Scalar::of(1.225),
        capacity_used_ah: Scalar::of(0.0),
        temperature_k: Scalar::of(288.15),
        cell_state: tailless_core::battery::DynamicState::rest(),
    };
    let s = d
        .powertrain
        .solve_throttle(Scalar::of(1.0), &c)
        .map_err(|e| anyhow!("full-throttle static point: {e}"))?;
    Ok((
        Scalar::to_f64(s.motor_current_a),
        Scalar::to_f64(s.esc_current_a),
    ))
}

fn write(
    t: &mut toml::Table,
    keys: &[Key],
    x: f64,
    unit: Option<&str>,
    reads_units: bool,
) -> Result<()> {
    let old = super::study::lookup(t, keys).cloned();
    set(t, keys, field_value(old.as_ref(), x, unit, reads_units)?)
}

/// Which stage of the table pipeline an error came from, by its message.
fn stage_of(e: &anyhow::Error) -> &'static str {
    let text = format!("{e:#}");
    if text.contains("AVL trimmed only") {
        "no trim"
    } else if text.contains("pack") && (text.contains("cells") || text.contains("region")) {
        "packing"
    } else if text.contains("AVL") || text.contains("optvl") {
        "avl"
    } else if text.contains("Xfoil") || text.contains("xfoil") {
        "xfoil"
    } else {
        "tables"
    }
}

/// What the tables tell of the design, SI.
fn table_responses(b: &Built, r: &mut BTreeMap<String, f64>) {
    let h = &b.headline;
    let mut put = |name: &str, v: Option<f64>| {
        if let Some(v) = v.filter(|v| v.is_finite()) {
            r.insert(name.into(), v);
        }
    };
    put("mass_kg", h["mass_kg"].as_f64());
    put("area_m2", Some(b.reference_area_m2));
    put("mac_m", Some(b.mac_m));
    put("static_margin", h["static_margin"].as_f64());
    put("xnp_m", h["xnp_m"].as_f64());
    put("cg_x_m", h["cg_m"][0].as_f64());
    put("cl_alpha_per_rad", h["cl_alpha_per_rad"].as_f64());
    let modes = h["modes"].as_array();
    put(
        "max_mode_real_per_s",
        modes.and_then(|m| {
            m.iter()
                .filter_map(|m| m["real_per_s"].as_f64())
                .reduce(f64::max)
        }),
    );
    put("cl_max_sea_level", h["sea_level_stall"]["cl_max"].as_f64());
    put(
        "stall_speed_m_s",
        h["sea_level_stall"]["stall_speed_m_s"].as_f64(),
    );
    let cd0 = b.tables.cd0_fit.a * 4e5f64.powf(b.tables.cd0_fit.b);
    put("cd0_re_4e5", Some(cd0));
    put("span_m", Some(b.span_m));
    put(
        "aspect_ratio",
        Some(b.span_m * b.span_m / b.reference_area_m2),
    );
}
