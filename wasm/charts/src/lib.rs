//! The browser calculator's charts, its own module: the page fetches it beside the first
//! one, whose first result (numbers) then need not wait for a JSON reader and the SVG
//! writer. The charts are drawn by the CLI's own plotting module ([`tailless_chart`]),
//! so a chart in the browser and the same chart from `--svg` follow one set of rules.
//!
//! Layer: the page's program (its charts module). Imports: `tailless-chart`.

pub mod spec;

use wasm_bindgen::prelude::*;

/// A chart described in JSON (see [`spec`]) as SVG: the CLI's plotting, in the page.
#[wasm_bindgen]
pub fn chart_svg(spec_json: &str) -> Result<String, JsError> {
    spec::chart_svg(spec_json).map_err(|e| JsError::new(&e))
}
