//! The tailless core through wasm-bindgen, for the browser calculator.

use tailless_core::{Real, atmosphere};
use wasm_bindgen::prelude::*;

/// Air density (kg/m³) at a geopotential altitude (m) and sea-level temperature
/// offset (K) in the standard atmosphere.
#[wasm_bindgen]
pub fn air_density_kg_m3(altitude_m: Real, temperature_offset_k: Real) -> Result<Real, JsError> {
    atmosphere::air(altitude_m, temperature_offset_k)
        .map(|a| a.density_kg_m3)
        .map_err(|e| JsError::new(&e.to_string()))
}
