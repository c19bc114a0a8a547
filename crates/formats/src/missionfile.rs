//! Mission files (`mission.toml`): `[settings]` and `[[segment]]` tables. Quantities take
//! units as text ("1000 ft", "65 ft/s", "10 deg", "30 min") or SI numbers; speeds may be
//! "min_power" or "min_thrust".

use crate::fields::Fields;
use crate::units::{duration_s, fraction};
use crate::{keys, units};
use anyhow::{Result, anyhow, bail};
use std::path::Path;
use tailless_core::Real;
use tailless_core::math::Scalar;
use tailless_core::mission::{Mission, MissionSettings, Segment, SegmentKind};
use toml::{Table, Value};

fn energy_j(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let (n, f) = if let Some(n) = t.strip_suffix("kJ") {
        (n, 1000.0)
    } else {
        (t.strip_suffix('J').unwrap_or(t), 1.0)
    };
    n.trim()
        .parse::<f64>()
        .map(|v| v * f)
        .map_err(|_| format!("'{s}' is not an energy (J, kJ)"))
}

/// The keys each segment kind takes, beside [`SEGMENT_KEYS`].
const KIND_KEYS: [(&str, &[&str]); 10] = [
    ("launch", &["energy", "angle", "throttle", "max_sink"]),
    (
        "takeoff",
        &[
            "throttle",
            "ground_cl",
            "rolling_friction",
            "wing_height",
            "rotation",
            "obstacle",
        ],
    ),
    ("climb", &["to_altitude", "speed", "throttle"]),
    ("accelerate", &["to_speed", "throttle"]),
    ("turn", &["angle", "speed", "load_factor"]),
    ("cruise", &["distance", "speed"]),
    ("loiter", &["duration", "speed"]),
    (
        "loiter_until_discharged",
        &["cutoff_multiple", "reserve", "speed", "max_duration"],
    ),
    ("glide", &["to_altitude", "speed"]),
    ("landing", &["ground_cl", "braking_friction", "free_roll"]),
];

/// The keys every segment takes.
const SEGMENT_KEYS: [&str; 3] = ["kind", "start_altitude", "drop_payload"];

/// The keys of `[settings]`.
const SETTINGS_KEYS: [&str; 8] = [
    "headwind",
    "temperature_offset",
    "cd0_increment",
    "start_altitude",
    "start_capacity_used",
    "level_step_s",
    "climb_step_s",
    "dynamic_step_s",
];

pub fn parse(text: &str, origin: &Path) -> Result<Mission> {
    let table: Table = toml::from_str(text)
        .map_err(|e| keys::toml_error(&format!("mission file {}", origin.display()), text, &e))?;
    read(&table, origin).map_err(|e| keys::locate(e, &table, text))
}

fn read(table: &Table, origin: &Path) -> Result<Mission> {
    keys::only(
        table,
        &format!("mission file {}", origin.display()),
        &["settings", "segment"],
    )?;
    let empty = Table::new();
    let st = match table.get("settings") {
        Some(Value::Table(t)) => t,
        None => &empty,
        Some(_) => bail!(
            "mission file {}: settings must be a table",
            origin.display()
        ),
    };
    let f = Fields {
        t: st,
        at: format!("mission file {} [settings]", origin.display()),
    };
    keys::only(st, &f.at, &SETTINGS_KEYS)?;
    let d = MissionSettings::default();
    let settings = MissionSettings {
        headwind_m_s: Real::of(f.quantity("headwind", units::speed_m_s)?.unwrap_or(0.0)),
        temperature_offset_k: Real::of(
            f.quantity("temperature_offset", units::temperature_delta_k)?
                .unwrap_or(0.0),
        ),
        cd0_increment: Real::of(f.number("cd0_increment", Some(0.0), 0.0, 1.0)?),
        start_altitude_m: Real::of(
            f.quantity("start_altitude", units::length_m)?
                .unwrap_or(0.0),
        ),
        start_capacity_used_ah: Real::of(
            f.quantity("start_capacity_used", units::capacity_ah)?
                .unwrap_or(0.0),
        ),
        level_step_s: Real::of(f.number(
            "level_step_s",
            Some(d.level_step_s.to_f64()),
            0.01,
            3600.0,
        )?),
        climb_step_s: Real::of(f.number(
            "climb_step_s",
            Some(d.climb_step_s.to_f64()),
            0.01,
            600.0,
        )?),
        dynamic_step_s: Real::of(f.number(
            "dynamic_step_s",
            Some(d.dynamic_step_s.to_f64()),
            1e-4,
            1.0,
        )?),
    };
    let segs = match table.get("segment") {
        Some(Value::Array(a)) => a,
        _ => bail!("mission file {}: no [[segment]] tables", origin.display()),
    };
    let mut segments: heapless::Vec<Segment, { tailless_core::mission::MAX_SEGMENTS }> =
        heapless::Vec::new();
    for (k, s) in segs.iter().enumerate() {
        let Value::Table(t) = s else {
            bail!(
                "mission file {}: segment {k} is not a table",
                origin.display()
            )
        };
        let kind_name = t.get("kind").and_then(Value::as_str).unwrap_or("");
        let f = Fields {
            t,
            at: format!(
                "mission file {} segment {k} ({kind_name})",
                origin.display()
            ),
        };
        if let Some((_, own)) = KIND_KEYS.iter().find(|(name, _)| *name == kind_name) {
            let known: Vec<&str> = SEGMENT_KEYS.iter().chain(own.iter()).copied().collect();
            keys::only(t, &f.at, &known)?;
        }
        let r = |v: f64| Real::of(v);
        let kind = match kind_name {
            "launch" => SegmentKind::Launch {
                energy_j: r(f.need("energy", energy_j)?),
                angle_rad: r(f.quantity("angle", units::angle_rad)?.unwrap_or(0.0)),
                throttle: r(f.number("throttle", Some(1.0), 0.0, 1.0)?),
                max_sink_m: r(f.quantity("max_sink", units::length_m)?.unwrap_or(5.0)),
            },
            "takeoff" => SegmentKind::Takeoff {
                throttle: r(f.number("throttle", Some(1.0), 0.0, 1.0)?),
                ground_cl: r(f.number("ground_cl", Some(0.3), -1.0, 3.0)?),
                rolling_friction: r(f.number("rolling_friction", Some(0.04), 0.0, 1.0)?),
                wing_height_m: r(f.quantity("wing_height", units::length_m)?.unwrap_or(0.3)),
                rotation_s: r(f.quantity("rotation", duration_s)?.unwrap_or(1.0)),
                obstacle_m: r(f.quantity("obstacle", units::length_m)?.unwrap_or(10.7)),
            },
            "climb" => SegmentKind::Climb {
                to_altitude_m: r(f.need("to_altitude", units::length_m)?),
                speed: f.speed()?,
                throttle: r(f.number("throttle", Some(1.0), 0.0, 1.0)?),
            },
            "accelerate" => SegmentKind::Accelerate {
                to_speed_m_s: f.quantity("to_speed", units::speed_m_s)?.map(r),
                throttle: r(f.number("throttle", Some(1.0), 0.0, 1.0)?),
            },
            "turn" => SegmentKind::Turn {
                angle_rad: r(f.need("angle", units::angle_rad)?),
                speed: f.speed()?,
                load_factor: r(f.number("load_factor", None, 1.0001, 10.0)?),
            },
            "cruise" => SegmentKind::Cruise {
                distance_m: r(f.need("distance", units::length_m)?),
                speed: f.speed()?,
            },
            "loiter" => SegmentKind::Loiter {
                duration_s: r(f.need("duration", duration_s)?),
                speed: f.speed()?,
            },
            "loiter_until_discharged" => SegmentKind::LoiterUntilDischarged {
                cutoff_multiple: r(f.number("cutoff_multiple", Some(1.0), 1.0, 2.0)?),
                reserve_fraction: r(reserve(&f)?),
                speed: f.speed()?,
                max_duration_s: r(f.quantity("max_duration", duration_s)?.unwrap_or(86_400.0)),
            },
            "glide" => SegmentKind::Glide {
                to_altitude_m: r(f.need("to_altitude", units::length_m)?),
                speed: f.speed()?,
            },
            "landing" => SegmentKind::Landing {
                ground_cl: r(f.number("ground_cl", Some(0.3), -1.0, 3.0)?),
                braking_friction: r(f.number("braking_friction", Some(0.3), 0.0, 1.0)?),
                free_roll_s: r(f.quantity("free_roll", duration_s)?.unwrap_or(1.0)),
            },
            other => {
                let names: Vec<&str> = KIND_KEYS.iter().map(|(n, _)| *n).collect();
                let near = keys::closest(other, &names)
                    .map(|n| format!(" (did you mean '{n}'?)"))
                    .unwrap_or_default();
                bail!("{}: kind = '{other}'{near}: use {}", f.at, names.join(", "))
            }
        };
        let drop_payload = match t.get("drop_payload") {
            Some(Value::String(s)) => Some(
                heapless::String::try_from(s.as_str())
                    .map_err(|_| f.err("drop_payload", "longer than 24 bytes"))?,
            ),
            None => None,
            Some(_) => return Err(f.err("drop_payload", "must be a payload name")),
        };
        let start_altitude_m = f.quantity("start_altitude", units::length_m)?.map(r);
        segments
            .push(Segment {
                kind,
                start_altitude_m,
                drop_payload,
            })
            .map_err(|_| {
                anyhow!(
                    "mission file {}: more than {} segments",
                    origin.display(),
                    tailless_core::mission::MAX_SEGMENTS
                )
            })?;
    }
    // The core checks every setting and segment field against its range; the file says
    // which kind of segment it was.
    Mission::new(&segments, settings).map_err(|e| {
        let kind = match e {
            tailless_core::error::FlightError::InvalidSegment { segment, .. } => segments
                .get(segment)
                .map(|s| format!(" ({})", s.kind.name()))
                .unwrap_or_default(),
            _ => String::new(),
        };
        anyhow!("mission file {}{kind}: {e}", origin.display())
    })
}

/// A discharge's landing reserve, a fraction of the pack's rated capacity (its range
/// the core's to check, as every field's).
fn reserve(f: &Fields) -> Result<f64> {
    Ok(f.quantity("reserve", fraction)?.unwrap_or(0.0))
}

pub fn load(path: &Path) -> Result<Mission> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow!("cannot read mission file {}: {e}", path.display()))?;
    parse(&text, path)
}
