//! The tailless core through wasm-bindgen, for the browser calculator: the very core the
//! CLI and the autopilot run. Every result is a JSON string in the CLI's `--json` form
//! (`JSON.parse` it); every error a message naming the field, the value and the allowed
//! range. The logic is in [`session`], plain Rust tested natively; this file only turns
//! its `Result<Value, String>` into what JavaScript receives.
//!
//! Layer: the page's program. Imports: `tailless-core`, `tailless-formats`, `tailless-flight`, `tailless-chart`, `tailless-design`, `tailless-rotor`.

pub mod charts;
pub mod session;

use session::{ITU_MISSION, Session, Where};
use tailless_core::{Real, atmosphere};
use wasm_bindgen::prelude::*;

fn place(altitude_m: f64, temperature_offset_k: f64, capacity_used_ah: f64) -> Where {
    Where {
        altitude_m,
        temperature_offset_k,
        capacity_used_ah,
    }
}

fn to_js(r: Result<serde_json::Value, String>) -> Result<String, JsError> {
    r.map(|v| v.to_string()).map_err(|e| JsError::new(&e))
}

/// Air density (kg/m³) at a geopotential altitude (m) and sea-level temperature
/// offset (K) in the standard atmosphere.
#[wasm_bindgen]
pub fn air_density_kg_m3(altitude_m: Real, temperature_offset_k: Real) -> Result<Real, JsError> {
    atmosphere::air(altitude_m, temperature_offset_k)
        .map(|a| a.density_kg_m3)
        .map_err(|e| JsError::new(&e.to_string()))
}

/// A chart described in JSON (see [`charts`]) as SVG: the CLI's plotting, in the page.
#[wasm_bindgen]
pub fn chart_svg(spec_json: &str) -> Result<String, JsError> {
    charts::chart_svg(spec_json).map_err(|e| JsError::new(&e))
}

/// The ITU endurance mission in the mission file format, to show and edit.
#[wasm_bindgen]
pub fn itu_mission_toml() -> String {
    ITU_MISSION.to_string()
}

/// A built-in cell (`li-ion-8000-16c`, `molicel-p42a`, …) as JSON: its name, chemistry,
/// source and `params`, the fields a drive's `[battery.params]` takes.
#[wasm_bindgen]
pub fn builtin_cell_json(name: &str) -> Result<String, JsError> {
    tailless_formats::cellfile::CellFile::load(name)
        .map_err(|e| JsError::new(&format!("{e:#}")))
        .and_then(|c| serde_json::to_string(&c).map_err(|e| JsError::new(&e.to_string())))
}

/// The ITU aircraft's planform for the page to draw (sections, packed cells, CG,
/// C-point): the CLI's `geometry`, `pack` and `mass --json`, gathered. A bundle carries
/// no planform, so a user's bundle is drawn without one.
#[wasm_bindgen]
pub fn itu_planform_json() -> String {
    include_str!("../../tables/itu-tailless/planform.json").to_string()
}

/// One vehicle and what the page asks of it.
#[wasm_bindgen]
#[derive(Debug)]
pub struct Calculator {
    session: Session,
}

#[wasm_bindgen]
impl Calculator {
    /// A calculator on the ITU example aircraft.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Result<Calculator, JsError> {
        Session::itu()
            .map(|session| Calculator { session })
            .map_err(|e| JsError::new(&e))
    }

    /// Reads a user's `bundle.bin`; returns its headline, or why it was refused.
    pub fn load_bundle(&mut self, bytes: &[u8], name: &str) -> Result<String, JsError> {
        to_js(self.session.load(bytes, name))
    }

    /// A drive for the loaded airframe from a drive file's sections (TOML, no
    /// `[propeller]`: the bundle's map stays); returns the new headline.
    pub fn set_drive(&mut self, toml: &str) -> Result<String, JsError> {
        to_js(self.session.set_drive(toml))
    }

    /// Back to the bundle's own drive.
    pub fn reset_drive(&mut self) -> Result<String, JsError> {
        to_js(self.session.reset_drive())
    }

    /// A propeller from its geometry (JSON: `diameter_m`, `pitch_m`, `blades`, `style`,
    /// `rpm` and `advance_ratio` as `a..b:step`, and optionally `altitude_m`,
    /// `temperature_offset_k`, `rpm_min`, `rpm_max`): its map computed here by the native
    /// solver, as `tailless prop map` computes it, and flown by the drive. Returns the
    /// CLI's `prop map --json` fields, the map as CSV and the new headline.
    pub fn set_propeller(&mut self, spec_json: &str) -> Result<String, JsError> {
        let spec = serde_json::from_str(spec_json)
            .map_err(|e| JsError::new(&format!("propeller: {e}")))?;
        to_js(self.session.set_propeller(&spec))
    }

    /// A propeller map from data: `spec_json` a drive file's `[propeller]` as JSON
    /// (`format`, `files`, optional `diameter_m`, `density_kg_m3`, `rpm_min`, `rpm_max`),
    /// `texts` the files' contents in that order. Returns what the map covers and the
    /// new headline.
    pub fn set_propeller_data(
        &mut self,
        spec_json: &str,
        texts: Vec<String>,
    ) -> Result<String, JsError> {
        let spec = serde_json::from_str(spec_json)
            .map_err(|e| JsError::new(&format!("propeller: {e}")))?;
        to_js(self.session.set_propeller_data(&spec, &texts))
    }

    /// Back to the bundle's propeller map.
    pub fn reset_propeller(&mut self) -> Result<String, JsError> {
        to_js(self.session.reset_propeller())
    }

    /// The propeller map flown now: CT, CP and η against J at each of its speeds.
    pub fn propeller_map(&self) -> Result<String, JsError> {
        to_js(self.session.propeller_map())
    }

    /// Mass, geometry, pack, drive and sea-level performance.
    pub fn headline(&self) -> Result<String, JsError> {
        to_js(self.session.headline())
    }

    /// The circuit at a total thrust (N) at an airspeed (m/s), altitude (m), temperature
    /// offset (K) and capacity used (A·h).
    pub fn at_thrust(
        &self,
        thrust_n: f64,
        airspeed_m_s: f64,
        altitude_m: f64,
        temperature_offset_k: f64,
        capacity_used_ah: f64,
    ) -> Result<String, JsError> {
        let w = place(altitude_m, temperature_offset_k, capacity_used_ah);
        to_js(
            self.session
                .propulsion(&w, airspeed_m_s, Some(thrust_n), None),
        )
    }

    /// The circuit at a throttle (0–1), otherwise as [`Calculator::at_thrust`].
    pub fn at_throttle(
        &self,
        throttle: f64,
        airspeed_m_s: f64,
        altitude_m: f64,
        temperature_offset_k: f64,
        capacity_used_ah: f64,
    ) -> Result<String, JsError> {
        let w = place(altitude_m, temperature_offset_k, capacity_used_ah);
        to_js(
            self.session
                .propulsion(&w, airspeed_m_s, None, Some(throttle)),
        )
    }

    /// The circuit at a throttle over airspeeds (m/s) (`over_airspeed`), or at an
    /// airspeed over throttles.
    pub fn sweep(
        &self,
        over_airspeed: bool,
        fixed: f64,
        values: &[f64],
        altitude_m: f64,
        capacity_used_ah: f64,
    ) -> Result<String, JsError> {
        let w = place(altitude_m, 0.0, capacity_used_ah);
        to_js(self.session.sweep(&w, over_airspeed, fixed, values))
    }

    /// Stall and best speeds, a climb at a throttle (at `climb_speed_m_s`, or NaN for the
    /// minimum-power speed) and the service ceiling, at an altitude (m).
    pub fn performance(
        &self,
        throttle: f64,
        climb_speed_m_s: f64,
        altitude_m: f64,
        temperature_offset_k: f64,
    ) -> Result<String, JsError> {
        let w = place(altitude_m, temperature_offset_k, 0.0);
        let speed = climb_speed_m_s.is_finite().then_some(climb_speed_m_s);
        to_js(self.session.performance(&w, throttle, speed))
    }

    /// Thrust required and available at a throttle against airspeed (m/s).
    pub fn thrust_curve(
        &self,
        throttle: f64,
        airspeeds: &[f64],
        altitude_m: f64,
    ) -> Result<String, JsError> {
        to_js(
            self.session
                .thrust_curve(&place(altitude_m, 0.0, 0.0), throttle, airspeeds),
        )
    }

    /// The pack's cell at constant cell currents (A) and a temperature (K).
    pub fn discharge(&self, currents_a: &[f64], temperature_k: f64) -> Result<String, JsError> {
        to_js(self.session.discharge(currents_a, temperature_k, 60))
    }

    /// What one cell of the pack delivers to its cutoff from a rested state of charge
    /// `from_soc` (fraction) at each cell current (A) and a temperature (K): charge (A·h),
    /// energy (W·h), time (s), and what the answer leans on.
    pub fn charge_to_cutoff(
        &self,
        currents_a: &[f64],
        temperature_k: f64,
        from_soc: f64,
    ) -> Result<String, JsError> {
        to_js(
            self.session
                .charge_to_cutoff(currents_a, temperature_k, from_soc),
        )
    }

    /// A log (discharge CSV, PX4 ULog, ArduPilot DataFlash) through the on-board estimator
    /// and the autopilots' methods: `cell` empty for the vehicle's pack, else a built-in
    /// cell; `series`/`parallel` 0 for the log's (or the vehicle's) own.
    pub fn replay(
        &self,
        log: &[u8],
        name: &str,
        cell: &str,
        series: u16,
        parallel: u16,
    ) -> Result<String, JsError> {
        let given = |n: u16| (n > 0).then_some(n);
        to_js(
            self.session
                .replay(log, name, cell, given(series), given(parallel)),
        )
    }

    /// A mission in the mission file format: its summary and time series.
    pub fn mission(&self, toml: &str) -> Result<String, JsError> {
        to_js(self.session.mission(toml))
    }

    /// A mission to fly a few steps at a time ([`Flight::advance`]), for a page that draws
    /// it as it goes; it flies the vehicle as it is now.
    pub fn start_mission(&self, toml: &str) -> Result<Flight, JsError> {
        self.session
            .start_mission(toml)
            .map(|inner| Flight { inner })
            .map_err(|e| JsError::new(&e))
    }
}

/// A mission in flight (the core's resumable runner).
#[wasm_bindgen]
#[derive(Debug)]
pub struct Flight {
    inner: session::MissionFlight,
}

#[wasm_bindgen]
impl Flight {
    /// Flies at most `max_steps` more steps; returns `{finished, time_s, segment,
    /// segments, steps}`. An error ends the flight.
    pub fn advance(&mut self, max_steps: u32) -> Result<String, JsError> {
        to_js(self.inner.advance(max_steps).map(|p| {
            serde_json::json!({
                "finished": p.finished, "time_s": p.time_s, "segment": p.segment,
                "segments": p.segments, "steps": p.steps,
            })
        }))
    }

    /// The summary so far (the mission's once finished) and the time series, as
    /// `tailless mission --json` gives them.
    pub fn result(&self) -> Result<String, JsError> {
        to_js(self.inner.result())
    }
}

/// The cases the wasm-bindgen tests check on wasm32 against `wasm/tests/golden-api.json`,
/// which the native tests check against the host's session (and `host-cli`'s tests the
/// session against the CLI): the CLI's thrust and throttle points, point performance, the
/// ITU mission with its series, and a 10×6 in three-blade propeller from D × P with the
/// drive on its map.
pub fn golden_cases(calc: &mut Calculator) -> Result<serde_json::Value, JsError> {
    let parse = |s: String| {
        serde_json::from_str::<serde_json::Value>(&s).map_err(|e| JsError::new(&e.to_string()))
    };
    let thrust_point = parse(calc.at_thrust(6.5, 19.812, 304.8, 0.0, 2.0)?)?;
    let throttle_point = parse(calc.at_throttle(0.8, 15.0, 304.8, 0.0, 2.0)?)?;
    let performance = parse(calc.performance(0.8, 16.764, 304.8, 0.0)?)?;
    let mission = parse(calc.mission(ITU_MISSION)?)?;
    let propeller = parse(calc.set_propeller(
        r#"{"diameter_m": 0.254, "pitch_m": 0.1524, "blades": 3, "style": "apce",
            "rpm": "3000..12000:1500", "advance_ratio": "0..0.7:0.05"}"#,
    )?)?;
    let throttle_on_10x6 = parse(calc.at_throttle(0.8, 15.0, 304.8, 0.0, 2.0)?)?;
    calc.reset_propeller()?;
    Ok(serde_json::json!({
        "thrust_point": thrust_point,
        "throttle_point": throttle_point,
        "performance": performance,
        "mission": mission,
        "propeller": propeller,
        "throttle_on_10x6": throttle_on_10x6,
    }))
}
