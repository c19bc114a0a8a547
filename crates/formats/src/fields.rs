//! Reading hand-written TOML tables: quantities as SI numbers or text with units.

use crate::units;
use anyhow::{Result, anyhow};
use tailless_core::Real;
use tailless_core::math::Scalar;
use tailless_core::mission::SpeedChoice;
use toml::{Table, Value};

/// A TOML table read field by field, each error naming where it is and which field.
#[derive(Debug)]
pub struct Fields<'a> {
    pub t: &'a Table,
    pub at: String,
}

impl Fields<'_> {
    pub fn err(&self, key: &str, msg: impl std::fmt::Display) -> anyhow::Error {
        anyhow!("{}: {key}: {msg}", self.at)
    }

    /// A number (SI) or a quantity with units parsed by `parse`.
    pub fn quantity(
        &self,
        key: &str,
        parse: fn(&str) -> Result<f64, String>,
    ) -> Result<Option<f64>> {
        match self.t.get(key) {
            None => Ok(None),
            Some(Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(Value::Float(f)) => Ok(Some(*f)),
            Some(Value::String(s)) => parse(s).map(Some).map_err(|e| self.err(key, e)),
            Some(v) => Err(self.err(
                key,
                format!("expected a number or a quantity with units, got {v}"),
            )),
        }
    }

    pub fn need(&self, key: &str, parse: fn(&str) -> Result<f64, String>) -> Result<f64> {
        self.quantity(key, parse)?
            .ok_or_else(|| self.err(key, "missing: this table needs it"))
    }

    pub fn number(&self, key: &str, default: Option<f64>, min: f64, max: f64) -> Result<f64> {
        let v = match (
            self.quantity(key, |s| s.trim().parse::<f64>().map_err(|e| e.to_string()))?,
            default,
        ) {
            (Some(v), _) => v,
            (None, Some(d)) => d,
            (None, None) => return Err(self.err(key, "missing")),
        };
        if !(min..=max).contains(&v) {
            return Err(self.err(key, format!("{v} is outside [{min}, {max}]")));
        }
        Ok(v)
    }

    pub fn speed(&self) -> Result<SpeedChoice> {
        match self.t.get("speed") {
            Some(Value::String(s)) if s == "min_power" => Ok(SpeedChoice::MinPower),
            Some(Value::String(s)) if s == "min_thrust" => Ok(SpeedChoice::MinThrust),
            _ => Ok(SpeedChoice::Fixed(Real::of(
                self.need("speed", units::speed_m_s)?,
            ))),
        }
    }
}
