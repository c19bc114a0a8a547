//! The browser calculator's second module, which the page loads the first time it is
//! needed: the file formats (drive and mission files, propeller tables, flight logs, the
//! built-in cells) and the propeller solver. The first module (`tailless-wasm`) holds
//! what the first screen needs; what this one makes goes back to it as a vehicle bundle
//! (`Calculator::set_vehicle`) or a mission bundle (`Calculator::start_mission`). The
//! logic is in [`workshop`], plain Rust tested natively.
//!
//! Layer: the page's program (its second module). Imports: `tailless-core`,
//! `tailless-formats`, `tailless-flight`, `tailless-design`, `tailless-rotor`; never
//! `tailless-wasm`, whose exports would then ship twice.

pub mod workshop;

use wasm_bindgen::prelude::*;

fn err(e: String) -> JsError {
    JsError::new(&e)
}

/// A built-in cell (`li-ion-8000-16c`, `molicel-p42a`, …) as JSON: its name, chemistry,
/// source and `params`, the fields a drive's `[battery.params]` takes.
#[wasm_bindgen]
pub fn builtin_cell_json(name: &str) -> Result<String, JsError> {
    tailless_formats::cellfile::CellFile::load(name)
        .map_err(|e| JsError::new(&format!("{e:#}")))
        .and_then(|c| serde_json::to_string(&c).map_err(|e| JsError::new(&e.to_string())))
}

/// A mission file (TOML) read and checked, as the first module's `mission` and
/// `start_mission` take it (a mission bundle); the error names the line, field, value
/// and range.
#[wasm_bindgen]
pub fn mission_bundle(toml: &str) -> Result<Vec<u8>, JsError> {
    workshop::mission_bundle(toml).map_err(err)
}

/// What a change made: the vehicle to fly now (`bundle`, for `Calculator::set_vehicle`;
/// undefined: the loaded bundle's own, `Calculator::reset_vehicle`) and its report (JSON).
#[wasm_bindgen]
#[derive(Debug)]
pub struct Made {
    bundle: Option<Vec<u8>>,
    json: String,
}

#[wasm_bindgen]
impl Made {
    /// The vehicle bundle to fly, or undefined for the loaded bundle as it is.
    #[wasm_bindgen(getter)]
    pub fn bundle(&self) -> Option<Vec<u8>> {
        self.bundle.clone()
    }

    /// What the change reports, as JSON.
    #[wasm_bindgen(getter)]
    pub fn json(&self) -> String {
        self.json.clone()
    }
}

fn made(r: Result<workshop::Made, String>) -> Result<Made, JsError> {
    r.map(|m| Made {
        bundle: m.bundle,
        json: m.json.to_string(),
    })
    .map_err(err)
}

/// The loaded bundle's airframe and what the page changes of it.
#[wasm_bindgen]
#[derive(Debug)]
pub struct Workshop {
    inner: workshop::Workshop,
}

#[wasm_bindgen]
impl Workshop {
    /// A workshop on the bundle the first module flies (its bytes and file name).
    #[wasm_bindgen(constructor)]
    pub fn new(bundle: &[u8], name: &str) -> Result<Workshop, JsError> {
        workshop::Workshop::new(bundle, name)
            .map(|inner| Workshop { inner })
            .map_err(err)
    }

    /// A drive for the airframe from a drive file's sections (TOML, no `[propeller]`: the
    /// map stays); reports `{notes}`.
    pub fn set_drive(&mut self, toml: &str) -> Result<Made, JsError> {
        made(self.inner.set_drive(toml))
    }

    /// Back to the bundle's own drive.
    pub fn reset_drive(&mut self) -> Result<Made, JsError> {
        made(self.inner.reset_drive())
    }

    /// A propeller from its geometry (JSON: `diameter_m`, `pitch_m`, `blades`, `style`,
    /// `rpm` and `advance_ratio` as `a..b:step`, and optionally `altitude_m`,
    /// `temperature_offset_k`, `rpm_min`, `rpm_max`): its map computed here by the native
    /// solver, as `tailless prop map` computes it. Reports the CLI's `prop map --json`
    /// fields and the map as CSV.
    pub fn set_propeller(&mut self, spec_json: &str) -> Result<Made, JsError> {
        let spec = serde_json::from_str(spec_json)
            .map_err(|e| JsError::new(&format!("propeller: {e}")))?;
        made(self.inner.set_propeller(&spec))
    }

    /// A propeller map from data: `spec_json` a drive file's `[propeller]` as JSON
    /// (`format`, `files`, optional `diameter_m`, `density_kg_m3`, `rpm_min`, `rpm_max`),
    /// `texts` the files' contents in that order. Reports what the map covers.
    pub fn set_propeller_data(
        &mut self,
        spec_json: &str,
        texts: Vec<String>,
    ) -> Result<Made, JsError> {
        let spec = serde_json::from_str(spec_json)
            .map_err(|e| JsError::new(&format!("propeller: {e}")))?;
        made(self.inner.set_propeller_data(&spec, &texts))
    }

    /// Back to the bundle's propeller map.
    pub fn reset_propeller(&mut self) -> Result<Made, JsError> {
        made(self.inner.reset_propeller())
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
        self.inner
            .replay(log, name, cell, given(series), given(parallel))
            .map(|v| v.to_string())
            .map_err(err)
    }
}
