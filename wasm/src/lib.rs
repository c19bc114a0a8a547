//! The tailless core through wasm-bindgen, for the browser calculator: the very core the
//! CLI and the autopilot run. This is the page's first module, what the first screen
//! needs: the bundle, its headline, the propulsion point, performance, the cell's
//! curves and the mission runner. The charts are a module of their own
//! (`tailless-wasm-charts`, fetched beside this one); the file formats and the propeller
//! solver are the second module's (`tailless-wasm-tools`, loaded when first used), which
//! hands back a vehicle bundle ([`Calculator::set_vehicle`]) or a mission bundle.
//!
//! Every result is a JSON string in the CLI's `--json` form (`JSON.parse` it); every
//! error a message naming the field, the value and the allowed range. The logic is
//! `tailless_flight::session` (plain Rust tested natively, and the Python package's too);
//! this file only turns its `Result<Value, String>` into what JavaScript receives.
//!
//! Layer: the page's program (its first module). Imports: `tailless-core`, `tailless-flight`;
//! nothing that reads files (the second module's), so none of it ships here.

/// The page's session (`tailless_flight::session`) and the ITU example it opens on.
pub mod session {
    pub use tailless_flight::session::*;

    /// The ITU example aircraft's bundle: what the page opens on (it fetches the file; the
    /// native tests take it from here).
    pub const ITU_BUNDLE: &[u8] = include_bytes!("../../tables/itu-tailless/bundle.bin");
    /// The ITU endurance mission, in the mission file format (to show and edit).
    pub const ITU_MISSION: &str = include_str!("../../tables/itu-tailless/mission.toml");
    /// The same mission as [`Session::mission`] takes it, a mission bundle: [`ITU_MISSION`]
    /// read by the second module (`mission_bundle`; its tests keep the two the same), so the
    /// first screen flies it without the file reader.
    pub const ITU_MISSION_BUNDLE: &[u8] = include_bytes!("itu_mission.bin");
}

use session::{ITU_MISSION_BUNDLE, Session, Where};
use tailless_core::{Real, atmosphere};
use tailless_flight::obj;
use wasm_bindgen::prelude::*;

// Talc over the standard library's dlmalloc: 7 KB smaller on the first screen's module,
// and faster at the JSON's many small allocations.
#[cfg(all(not(target_feature = "atomics"), target_family = "wasm"))]
#[global_allocator]
static TALC: talc::wasm::WasmDynamicTalc = talc::wasm::new_wasm_dynamic_allocator();

fn place(altitude_m: f64, temperature_offset_k: f64, capacity_used_ah: f64) -> Where {
    Where {
        altitude_m,
        temperature_offset_k,
        capacity_used_ah,
    }
}

fn to_js(r: Result<serde_json::Value, String>) -> Result<String, JsError> {
    // serde_json's writer, not Value's Display (which goes through core::fmt).
    r.and_then(|v| serde_json::to_string(&v).map_err(|e| e.to_string()))
        .map_err(|e| JsError::new(&e))
}

/// Air density (kg/m³) at a geopotential altitude (m) and sea-level temperature
/// offset (K) in the standard atmosphere.
#[wasm_bindgen]
pub fn air_density_kg_m3(altitude_m: Real, temperature_offset_k: Real) -> Result<Real, JsError> {
    atmosphere::air(altitude_m, temperature_offset_k)
        .map(|a| a.density_kg_m3)
        .map_err(|e| JsError::new(&e.to_string()))
}

/// The same mission as [`Calculator::mission`] takes it, a mission bundle (what the
/// second module's `mission_bundle` makes of `tables/itu-tailless/mission.toml`, which
/// the page fetches to show), so the first screen flies it without the file reader.
#[wasm_bindgen]
pub fn itu_mission_bundle() -> Vec<u8> {
    ITU_MISSION_BUNDLE.to_vec()
}

/// One vehicle and what the page asks of it.
#[wasm_bindgen]
#[derive(Debug)]
pub struct Calculator {
    session: Session,
}

#[wasm_bindgen]
impl Calculator {
    /// A calculator on a vehicle bundle (its bytes and file name): the page fetches the
    /// ITU example's `bundle.bin` beside this module rather than carrying it.
    #[wasm_bindgen(constructor)]
    pub fn new(bundle: &[u8], name: &str) -> Result<Calculator, JsError> {
        Session::new(bundle, name)
            .map(|session| Calculator { session })
            .map_err(|e| JsError::new(&e))
    }

    /// Reads a user's `bundle.bin`; returns its headline, or why it was refused.
    pub fn load_bundle(&mut self, bytes: &[u8], name: &str) -> Result<String, JsError> {
        to_js(self.session.load(bytes, name))
    }

    /// Flies a vehicle the second module made from the loaded bundle's airframe (a drive,
    /// a propeller map: its `Made::bundle`); the loaded bundle stays. Returns the headline.
    pub fn set_vehicle(&mut self, bundle: &[u8]) -> Result<String, JsError> {
        to_js(self.session.set_vehicle(bundle))
    }

    /// Back to the loaded bundle's own vehicle; returns the headline.
    pub fn reset_vehicle(&mut self) -> Result<String, JsError> {
        to_js(self.session.reset_vehicle())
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

    /// A mission bundle (the second module's `mission_bundle` of a mission file, or
    /// [`itu_mission_bundle`]): its summary and time series.
    pub fn mission(&self, bundle: &[u8]) -> Result<String, JsError> {
        to_js(self.session.mission(bundle))
    }

    /// A mission to fly a few steps at a time ([`Flight::advance`]), for a page that draws
    /// it as it goes; it flies the vehicle as it is now.
    pub fn start_mission(&self, bundle: &[u8]) -> Result<Flight, JsError> {
        self.session
            .start_mission(bundle)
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
            obj! {
                "finished" => p.finished,
                "time_s" => p.time_s,
                "segment" => p.segment,
                "segments" => p.segments,
                "steps" => p.steps,
            }
        }))
    }

    /// The summary so far (the mission's once finished) and the time series, as
    /// `tailless mission --json` gives them.
    pub fn result(&self) -> Result<String, JsError> {
        to_js(self.inner.result())
    }
}
