//! What the page asks of the core, in plain Rust (so it is tested natively): a vehicle
//! read from a bundle, and its drive, performance and missions as JSON in the CLI's
//! `--json` form. Errors are the core's messages, which name the field, the value and the
//! allowed range.

use serde_json::{Value, json};
use std::path::Path;
use tailless_core::Real;
use tailless_core::atmosphere;
use tailless_core::battery::DynamicState;
use tailless_core::estimator::EstimatorConfig;
use tailless_core::estimator::flight::FlightPower;
use tailless_core::math::Scalar;
use tailless_core::mission::{Mission, MissionState, Progress, Recorder, Step};
use tailless_core::performance::{self as perf, Flight};
use tailless_core::propulsion::{Conditions, Powertrain, PropellerMap};
use tailless_core::vehicle::{Vehicle, VehicleStore};
use tailless_flight::flown;
use tailless_flight::replay::{
    Inputs, LOAD_MODELS, NAMES, Px4Settings, Scored, load_log, replay, runs_to_empty, score_fields,
    scores,
};
use tailless_flight::report::{
    CEILING_RATE_M_S, CEILING_TOP_M, breguet_estimate, ceiling_json, climb_json, curve_at, js,
    max_speed_json, rating_warnings, stall_json, state_json, summary_json,
};
use tailless_formats::drive::{DriveFile, PropellerSpec};
use tailless_formats::{missionfile, propmap};

/// The ITU example aircraft's bundle: what the page opens on.
pub const ITU_BUNDLE: &[u8] = include_bytes!("../../tables/itu-tailless/bundle.bin");
/// The ITU endurance mission, in the mission file format.
pub const ITU_MISSION: &str = include_str!("../../tables/itu-tailless/mission.toml");

type Result<T> = std::result::Result<T, String>;

/// The air and the pack's state an operating point is at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Where {
    /// Geopotential altitude, m.
    pub altitude_m: f64,
    /// Sea-level temperature above standard, K.
    pub temperature_offset_k: f64,
    /// Pack capacity already used, A·h.
    pub capacity_used_ah: f64,
}

/// One vehicle, in storage the page owns: the bundle's, or the bundle's with a drive or a
/// propeller map the page put together.
#[derive(Debug)]
pub struct Session {
    store: Box<VehicleStore>,
    name: String,
    /// The page's drive sections, when it gave some.
    drive: Option<DriveFile>,
    /// The page's propeller map (computed from D × P), when it made one.
    propeller: Option<Box<PropellerMap>>,
    /// The bundle's airframe with the page's drive and propeller.
    redriven: Option<Box<Vehicle>>,
}

/// A propeller from its diameter, pitch, blades and style, and the map to compute, as
/// `tailless prop map --diameter … --pitch … --blades … --style … --rpm … --advance-ratio …`
/// takes them (SI; the ranges in the CLI's `a..b:step` syntax).
#[derive(Debug, Clone, serde::Deserialize)]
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

fn real(v: f64) -> Real {
    Real::of(v)
}

impl Session {
    /// A session on the ITU example.
    pub fn itu() -> Result<Self> {
        let mut s = Self {
            store: Box::default(),
            name: String::new(),
            drive: None,
            propeller: None,
            redriven: None,
        };
        s.load(ITU_BUNDLE, "itu-tailless")?;
        Ok(s)
    }

    /// Reads a bundle (as `tailless tables` writes it); on an error the previous vehicle
    /// is gone and the message says why the bundle was refused.
    pub fn load(&mut self, bundle: &[u8], name: &str) -> Result<Value> {
        self.name.clear();
        self.drive = None;
        self.propeller = None;
        self.redriven = None;
        self.store
            .load(bundle)
            .map_err(|e| format!("{name}: {e}"))?;
        self.name = name.to_string();
        self.headline()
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

    /// A new drive for the loaded airframe, from a drive file's sections (battery, motor,
    /// ESC, wire, gearbox, drives) in TOML; the propeller map stays the bundle's (or the
    /// page's, from [`Session::set_propeller`]). Cells are the built-in ones by name
    /// (`li-ion-8000-16c`, `molicel-p42a`, …). On an error the drive is unchanged and the
    /// message names the section, field and range.
    pub fn set_drive(&mut self, toml: &str) -> Result<Value> {
        let file: DriveFile = toml::from_str(toml)
            .map_err(|e| tailless_formats::keys::toml_error("drive", toml, &e).to_string())?;
        let (v, notes) = self.rebuild(Some(&file), self.propeller.as_deref())?;
        self.drive = Some(file);
        self.redriven = v;
        let mut h = self.headline()?;
        h["notes"] = json!(notes);
        Ok(h)
    }

    /// Back to the bundle's own drive (the page's propeller map, if any, stays).
    pub fn reset_drive(&mut self) -> Result<Value> {
        let (v, _) = self.rebuild(None, self.propeller.as_deref())?;
        self.drive = None;
        self.redriven = v;
        self.headline()
    }

    /// A propeller from its geometry: the parametric blade, solved by the native
    /// blade-element/vortex solver over the map's grid, written as `tailless prop map`
    /// writes its CSV and read back as a drive file reads it — so the drive flies the very
    /// map the CLI would. Returns the CLI's `prop map --json` fields and the CSV.
    pub fn set_propeller(&mut self, spec: &PropellerGeometry) -> Result<Value> {
        let made = propeller_map(spec).map_err(|e| format!("propeller: {e:#}"))?;
        let (v, _) = self.rebuild(self.drive.as_ref(), Some(&made.map))?;
        self.propeller = Some(made.map);
        self.redriven = v;
        let mut out = made.report;
        out["headline"] = self.headline()?;
        Ok(out)
    }

    /// A propeller map from data, as a drive file's `[propeller]` names it (`spec`: format
    /// `apc-per3`, `uiuc` or `csv`, the file names, and optionally `diameter_m`,
    /// `density_kg_m3`, `rpm_min`, `rpm_max`), with the files' texts in the same order:
    /// a shipped APC table, or a user's own. Returns what the map covers.
    pub fn set_propeller_data(&mut self, spec: &PropellerSpec, texts: &[String]) -> Result<Value> {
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
        Ok(json!({
            "propeller": spec.files.join(", "),
            "coverage": coverage,
            "headline": self.headline()?,
        }))
    }

    /// Back to the bundle's propeller map.
    pub fn reset_propeller(&mut self) -> Result<Value> {
        let (v, _) = self.rebuild(self.drive.as_ref(), None)?;
        self.propeller = None;
        self.redriven = v;
        self.headline()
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

    /// The propeller map the vehicle flies (the bundle's, or the page's): at each of its
    /// speeds (RPM), CT, CP and η = J·CT/CP against the advance ratio J, for the page to
    /// draw before any other map is chosen.
    pub fn propeller_map(&self) -> Result<Value> {
        let p = &self.vehicle()?.powertrain().drive().propeller;
        let (ct, cp) = (p.ct_grid(), p.cp_grid());
        let j: Vec<f64> = ct.x_axis().points().iter().map(|x| js(*x)).collect();
        let curves: Vec<Value> = ct
            .y_axis()
            .points()
            .iter()
            .enumerate()
            .map(|(r, rpm)| {
                let col = |g: &tailless_core::table::Grid2<_, _>, i: usize| {
                    g.at(i, r).map_or(f64::NAN, js)
                };
                let cts: Vec<f64> = (0..j.len()).map(|i| col(ct, i)).collect();
                let cps: Vec<f64> = (0..j.len()).map(|i| col(cp, i)).collect();
                let eta: Vec<Option<f64>> = (0..j.len())
                    .map(|i| (cts[i] > 0.0 && cps[i] > 0.0).then(|| j[i] * cts[i] / cps[i]))
                    .collect();
                json!({ "rpm": js(*rpm), "ct": cts, "cp": cps, "efficiency": eta })
            })
            .collect();
        Ok(json!({ "advance_ratio": j, "curves": curves }))
    }

    /// Mass, geometry, pack and drive, and the sea-level point performance.
    pub fn headline(&self) -> Result<Value> {
        let v = self.vehicle()?;
        let pt = v.powertrain();
        let pack = pt.pack();
        let cell = pack.cell();
        let d = pt.drive();
        let f = self.flight(v, 0.0, 0.0, 0.0);
        let stall = perf::stall_speed_m_s(v, &f).ok().map(js);
        let fastest = perf::max_speed(v, &f, 1.0).ok();
        let climb = perf::max_rate_of_climb(v, &f, 1.0).ok();
        let (rpm_min, rpm_max) = d.propeller.rpm_range();
        // Full throttle standing still at sea level, the pack full: what a thrust stand shows.
        let still = Self::conditions(
            &Where {
                altitude_m: 0.0,
                temperature_offset_k: 0.0,
                capacity_used_ah: 0.0,
            },
            0.0,
        )
        .and_then(|(c, _, _)| pt.solve_throttle(1.0, &c).map_err(|e| e.to_string()));
        let static_full = match still {
            Ok(s) => {
                json!({"thrust_n": js(s.thrust_n), "pack_current_a": js(s.pack_current_a), "prop_rpm": js(s.prop_rpm), "warnings": rating_warnings(&s, pt)})
            }
            Err(e) => json!({ "error": e }),
        };
        Ok(json!({
            "name": self.name,
            "mass_kg": js(v.mass_kg()),
            "cg_m": v.cg_m().map(js),
            "reference_area_m2": js(v.reference_area_m2()),
            "span_m": js(v.span_m()),
            "mac_m": js(v.mac_m()),
            "aspect_ratio": js(v.aspect_ratio()),
            "payloads": v.payloads().iter().map(|p| json!({"name": p.name.as_str(), "mass_kg": js(p.mass_kg)})).collect::<Vec<_>>(),
            "pack": {
                "series": pack.series(),
                "parallel": pack.parallel(),
                "cell_capacity_ah": js(pack.rated_capacity_ah() / Real::from(pack.parallel())),
                "cell_cutoff_v": js(pack.cutoff_v()),
                "cell_model": tailless_flight::report::cell_model(pack),
                "cell_max_current_a": js(cell.max_current_a()),
            },
            "drive": {
                "drives": pt.drives(),
                "motor_kv_rpm_per_v": d.motor.kv_rad_s_per_v.to_f64() * 30.0 / std::f64::consts::PI,
                "motor_max_current_a": js(d.motor.max_current_a),
                "esc_max_current_a": js(d.esc.max_current_a),
                "propeller_diameter_m": js(d.propeller.diameter_m()),
                "propeller_rpm_range": [js(rpm_min), js(rpm_max)],
            },
            "static_full_throttle": static_full,
            "sea_level": {
                "stall_speed_m_s": stall,
                "max_speed_m_s": fastest.map(|l| js(l.airspeed_m_s)),
                "max_rate_of_climb_m_s": climb.map(|c| js(c.rate_of_climb_m_s)),
                "best_climb_speed_m_s": climb.map(|c| js(c.airspeed_m_s)),
            },
        }))
    }

    fn flight(&self, v: &Vehicle, altitude_m: f64, offset_k: f64, used_ah: f64) -> Flight {
        Flight {
            altitude_m: real(altitude_m),
            temperature_offset_k: real(offset_k),
            capacity_used_ah: real(used_ah),
            mass_kg: v.mass_kg(),
            cd0_increment: 0.0,
            cell_state: DynamicState::rest(),
        }
    }

    fn conditions(w: &Where, airspeed_m_s: f64) -> Result<(Conditions, Real, Real)> {
        let air = atmosphere::air(real(w.altitude_m), real(w.temperature_offset_k))
            .map_err(|e| e.to_string())?;
        Ok((
            Conditions {
                airspeed_m_s: real(airspeed_m_s),
                density_kg_m3: air.density_kg_m3,
                capacity_used_ah: real(w.capacity_used_ah),
                temperature_k: air.temperature_k,
                cell_state: DynamicState::rest(),
            },
            air.density_kg_m3,
            air.temperature_k,
        ))
    }

    /// The circuit at a total thrust (N) or at a throttle (0–1), every stage, as the CLI's
    /// `propulsion --json` gives it.
    pub fn propulsion(
        &self,
        w: &Where,
        airspeed_m_s: f64,
        thrust_n: Option<f64>,
        throttle: Option<f64>,
    ) -> Result<Value> {
        let pt = self.vehicle()?.powertrain();
        let (c, density, temperature) = Self::conditions(w, airspeed_m_s)?;
        let s = match (thrust_n, throttle) {
            (Some(t), None) => pt.solve_thrust(real(t), &c),
            (None, Some(d)) => pt.solve_throttle(real(d), &c),
            _ => return Err("give a thrust or a throttle, not both".into()),
        }
        .map_err(|e| e.to_string())?;
        let mut obj = state_json(&s);
        obj.insert("airspeed_m_s".into(), json!(airspeed_m_s));
        obj.insert("altitude_m".into(), json!(w.altitude_m));
        obj.insert("density_kg_m3".into(), json!(js(density)));
        obj.insert("temperature_k".into(), json!(js(temperature)));
        obj.insert("capacity_used_ah".into(), json!(w.capacity_used_ah));
        obj.insert("warnings".into(), json!(rating_warnings(&s, pt)));
        Ok(Value::Object(obj))
    }

    /// The circuit at a throttle over airspeeds, or at an airspeed over throttles; points
    /// the drive cannot reach are listed with the reason, not dropped silently.
    pub fn sweep(
        &self,
        w: &Where,
        over_airspeed: bool,
        fixed: f64,
        values: &[f64],
    ) -> Result<Value> {
        let pt = self.vehicle()?.powertrain();
        let (name, mut points, mut skipped) = (
            if over_airspeed {
                "airspeed_m_s"
            } else {
                "throttle"
            },
            vec![],
            vec![],
        );
        for &x in values {
            let (airspeed, throttle) = if over_airspeed {
                (x, fixed)
            } else {
                (fixed, x)
            };
            let (c, _, _) = Self::conditions(w, airspeed)?;
            match pt.solve_throttle(real(throttle), &c) {
                Ok(s) => {
                    let mut o = state_json(&s);
                    o.insert(name.into(), json!(x));
                    points.push(Value::Object(o));
                }
                Err(e) => skipped.push(json!({ name: x, "reason": e.to_string() })),
            }
        }
        Ok(json!({ "points": points, "skipped": skipped }))
    }

    /// Stall and the best speeds, a steady climb at a throttle (at `climb_speed_m_s`, or the
    /// minimum-power speed), the service ceiling at that throttle, and the Breguet
    /// endurance and range, as the CLI's `performance stall | climb | ceiling | breguet --json`.
    pub fn performance(
        &self,
        w: &Where,
        throttle: f64,
        climb_speed_m_s: Option<f64>,
    ) -> Result<Value> {
        let v = self.vehicle()?;
        let f = self.flight(v, w.altitude_m, w.temperature_offset_k, w.capacity_used_ah);
        let e = |e: tailless_core::FlightError| e.to_string();
        if !(0.0..=1.0).contains(&throttle) {
            return Err(format!("throttle {throttle} is outside [0, 1]"));
        }
        let vs = perf::stall_speed_m_s(v, &f).map_err(e)?;
        let vp = perf::min_power_speed_m_s(v, &f).map_err(e)?;
        let vt = perf::min_thrust_speed_m_s(v, &f).map_err(e)?;
        let air = f.air().map_err(e)?;
        let clmax = v.aero().cl_max(air.kinematic_viscosity_m2_s).map_err(e)?;
        let speed = climb_speed_m_s.map_or(vp, real);
        let climb = perf::steady_climb(v, &f, speed, real(throttle))
            .map(|c| climb_json(speed, &c))
            .unwrap_or_else(|err| json!({ "error": err.to_string() }));
        let ceiling = perf::ceiling_m(v, &f, real(throttle), real(CEILING_RATE_M_S), CEILING_TOP_M)
            .map(|h| ceiling_json(h, CEILING_TOP_M, CEILING_RATE_M_S))
            .unwrap_or_else(|err| json!({ "error": err.to_string() }));
        // The CLI's default: 80 % of the pack's energy used.
        let breguet = breguet_estimate(v, &f, 0.8)
            .map(|b| b.to_json())
            .unwrap_or_else(|err| json!({ "error": format!("{err:#}") }));
        let max_speed = max_speed_json(v, &f, real(throttle))
            .unwrap_or_else(|err| json!({ "error": err.to_string() }));
        Ok(json!({
            "max_speed": max_speed,
            "stall": stall_json(vs, clmax, vp, vt),
            "climb": climb,
            "ceiling": ceiling,
            "breguet": breguet,
        }))
    }

    /// Thrust required and available (at a throttle) against airspeed, at an altitude.
    pub fn thrust_curve(&self, w: &Where, throttle: f64, airspeeds: &[f64]) -> Result<Value> {
        let v = self.vehicle()?;
        let f = self.flight(v, w.altitude_m, w.temperature_offset_k, w.capacity_used_ah);
        let curve: Vec<Value> = airspeeds
            .iter()
            .map(|&s| {
                let req = perf::thrust_required_n(v, &f, real(s)).ok().map(js);
                let avail = perf::thrust_available_n(v, &f, real(s), real(throttle))
                    .ok()
                    .map(js);
                json!({ "airspeed_m_s": s, "thrust_required_n": req, "thrust_available_n": avail })
            })
            .collect();
        Ok(json!({ "curve": curve }))
    }

    /// The pack's cell discharged at constant cell currents (A) at a temperature (K).
    pub fn discharge(&self, currents_a: &[f64], temperature_k: f64, points: u32) -> Result<Value> {
        let one = self.one_cell()?;
        let curves = currents_a
            .iter()
            .map(|&i| curve_at(&one, i, temperature_k, points).map(|c| c.to_json()))
            .collect::<anyhow::Result<Vec<_>>>()
            .map_err(|e| format!("{e:#}"))?;
        Ok(json!({ "temperature_k": temperature_k, "curves": curves }))
    }

    /// One cell of the vehicle's pack, of its kind (a 1S1P pack).
    fn one_cell(&self) -> Result<tailless_core::battery::Pack> {
        let pack = self.vehicle()?.powertrain().pack();
        let mut one = tailless_core::battery::Pack::new(*pack.cell(), 1, 1)
            .and_then(|p| p.with_dynamics(*pack.dynamics()))
            .map_err(|e| format!("{e}"))?;
        one.set_equivalent_circuit(pack.equivalent_circuit())
            .map_err(|e| format!("{e}"))?;
        Ok(one)
    }

    /// What one cell of the pack still delivers to its cutoff from `from_soc` (fraction)
    /// rested, at each cell current (A) and a temperature (K): `battery capacity`'s
    /// answers, the number the estimator uses.
    pub fn charge_to_cutoff(
        &self,
        currents_a: &[f64],
        temperature_k: f64,
        from_soc: f64,
    ) -> Result<Value> {
        let one = self.one_cell()?;
        let answers = currents_a
            .iter()
            .map(|&i| {
                tailless_flight::report::charge_to_cutoff(&one, from_soc, i, temperature_k)
                    .map(|r| r.to_json())
            })
            .collect::<anyhow::Result<Vec<_>>>()
            .map_err(|e| format!("{e:#}"))?;
        Ok(json!({
            "model": tailless_flight::report::cell_model(&one),
            "from_soc": from_soc,
            "temperature_k": temperature_k,
            "answers": answers,
        }))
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

    /// A mission (the mission file format) flown to its end: the CLI's summary and every
    /// step's time series.
    pub fn mission(&self, toml: &str) -> Result<Value> {
        let mut f = self.start_mission(toml)?;
        if !f.advance(u32::MAX)?.finished {
            return Err(format!(
                "mission: segment {} did not end within its step limit",
                f.state.segment()
            ));
        }
        f.result()
    }

    /// A mission to fly a few steps at a time (the resumable runner), so the page can draw
    /// it as it goes; it flies the vehicle as it is now, whatever the page changes later.
    pub fn start_mission(&self, toml: &str) -> Result<MissionFlight> {
        let vehicle = Box::new(self.vehicle()?.clone());
        let mission =
            Box::new(missionfile::parse(toml, Path::new("mission")).map_err(|e| format!("{e:#}"))?);
        let state = Box::new(MissionState::new(&vehicle, &mission));
        Ok(MissionFlight {
            vehicle,
            mission,
            state,
            series: Series::default(),
        })
    }
}

/// A mission in flight, owning what it flies: the page's handle on the resumable runner.
#[derive(Debug)]
pub struct MissionFlight {
    vehicle: Box<Vehicle>,
    mission: Box<Mission>,
    state: Box<MissionState>,
    series: Series,
}

/// How far a [`MissionFlight`] has come.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightProgress {
    pub finished: bool,
    /// Mission time, s; the segment being flown, of how many.
    pub time_s: f64,
    pub segment: usize,
    pub segments: usize,
    /// Steps flown so far.
    pub steps: usize,
}

impl MissionFlight {
    /// Flies at most `max_steps` more steps; an error (the core's, naming the segment) ends
    /// the flight and comes back on every later call.
    pub fn advance(&mut self, max_steps: u32) -> Result<FlightProgress> {
        let p = self
            .state
            .advance(&self.vehicle, &self.mission, &mut self.series, max_steps)
            .map_err(|e| {
                format!(
                    "mission, {}",
                    flown::failure(&self.vehicle, &self.mission, &self.state, &e)
                )
            })?;
        Ok(FlightProgress {
            finished: p == Progress::Finished,
            time_s: self.state.time_s(),
            segment: self.state.segment(),
            segments: self.mission.segments().len(),
            steps: self.series.time_s.len(),
        })
    }

    /// The summary so far (the mission's, once finished) and the time series, in the
    /// CLI's `mission --json` form.
    /// The cell voltage with the model's values between the steps where it moved, as the
    /// CLI's `mission --svg` draws it: `{ time_s: [...], cell_voltage_v: [...] }`.
    fn dense_cell_voltage(&self) -> Value {
        let rec = &self.series;
        let offset = self.mission.settings().temperature_offset_k;
        let (mut t, mut v) = (vec![], vec![]);
        let mut pending = rec.moved.iter().peekable();
        for (i, (&ti, &vi)) in rec.time_s.iter().zip(&rec.cell_voltage_v).enumerate() {
            while let Some((_, a, b)) = pending.next_if(|(at, _, _)| *at == i) {
                for (tb, vb) in flown::cell_voltage_between(&self.vehicle, offset, a, b) {
                    t.push(tb);
                    v.push(vb);
                }
            }
            t.push(ti);
            v.push(vi);
        }
        json!({ "time_s": t, "cell_voltage_v": v })
    }

    pub fn result(&self) -> Result<Value> {
        let rec = &self.series;
        let mut out = summary_json(&self.state.summary(), rec.time_s.len());
        out["series"] = json!({
            "time_s": rec.time_s,
            "altitude_m": rec.altitude_m,
            "airspeed_m_s": rec.airspeed_m_s,
            "cell_voltage_v": rec.cell_voltage_v,
            "pack_current_a": rec.pack_current_a,
            "capacity_used_ah": rec.capacity_used_ah,
            "throttle": rec.throttle,
            "cell_voltage_dense": self.dense_cell_voltage(),
        });
        Ok(out)
    }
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

/// The time series a chart draws, one column a quantity.
#[derive(Debug, Default)]
struct Series {
    time_s: Vec<f64>,
    altitude_m: Vec<f64>,
    airspeed_m_s: Vec<f64>,
    cell_voltage_v: Vec<f64>,
    pack_current_a: Vec<f64>,
    capacity_used_ah: Vec<f64>,
    throttle: Vec<f64>,
    /// The step before, and the pairs of steps the cell voltage moved between (with the
    /// second's index), for [`flown::cell_voltage_between`] once the flight is read.
    last: Option<Step>,
    moved: Vec<(usize, Step, Step)>,
}

impl Recorder for Series {
    fn record(&mut self, s: &Step) {
        if let Some(a) = self.last.take()
            && flown::voltage_moved(&a, s)
        {
            self.moved.push((self.time_s.len(), a, *s));
        }
        self.last = Some(*s);
        self.time_s.push(s.time_s);
        self.altitude_m.push(js(s.altitude_m));
        self.airspeed_m_s.push(js(s.airspeed_m_s));
        self.cell_voltage_v.push(js(s.cell_voltage_v));
        self.pack_current_a.push(js(s.pack_current_a));
        self.capacity_used_ah.push(s.capacity_used_ah);
        self.throttle.push(js(s.throttle));
    }
}

/// A number for JSON, or null where it is not finite (JSON has no infinity).
fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}
