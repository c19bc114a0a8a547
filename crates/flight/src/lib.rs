//! Flying, said for a person, the same in the CLI and the browser: a mission flown with
//! its failure explained ([`flown`]), a log replayed through the on-board estimator and
//! the autopilots' methods ([`replay`]), a mission read as its pack's sensors would
//! read it ([`sensors`]), the machine-readable report both print ([`report`]), and a
//! vehicle's figures as the page and the Python package ask for them ([`session`]), and
//! the circuit over many points in one call ([`sweep`]).
//!
//! Layer: flight (wasm32 builds it). Imports: `tailless-core`, `tailless-formats`.

pub mod flown;
/// Builds a JSON object from `key => value` pairs (each value through
/// [`report::to_json`]): `serde_json::json!` for this crate's reports and the browser's,
/// without the `unwrap` json! puts on every value, whose panic would carry serde_json's
/// error printer (and the Unicode tables its `Debug` needs) into the page's first module.
#[macro_export]
macro_rules! obj {
    ($($k:expr => $v:expr),* $(,)?) => {{
        #[allow(unused_mut)]
        let mut m = $crate::__json::Map::new();
        $( m.insert(::std::string::String::from($k), $crate::report::to_json(&$v)); )*
        $crate::__json::Value::Object(m)
    }};
}
#[doc(hidden)]
pub use serde_json as __json;

pub mod replay;
pub mod report;
pub mod sensors;
pub mod session;
pub mod sweep;
