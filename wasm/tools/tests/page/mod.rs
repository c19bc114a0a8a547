//! The page as a whole, in Rust: the first module's session flying what the second
//! module's workshop makes, handed over as the page hands it (a vehicle bundle, a mission
//! bundle), behind the methods the page's one module once had. For the tests here (the
//! golden file, natively and on wasm32) and the CLI's (`host-cli/tests/cli/browser_api.rs`
//! includes this file).
#![allow(dead_code)]

use serde_json::Value;
use std::ops::{Deref, DerefMut};
use tailless_formats::drive::PropellerSpec;
use tailless_wasm::session::{ITU_BUNDLE, MissionFlight, Session};
use tailless_wasm_tools::workshop::{Made, PropellerGeometry, Workshop, mission_bundle};

type Result<T> = std::result::Result<T, String>;

/// The two modules on one vehicle.
pub struct Page {
    session: Session,
    workshop: Workshop,
}

impl Deref for Page {
    type Target = Session;
    fn deref(&self) -> &Session {
        &self.session
    }
}

impl DerefMut for Page {
    fn deref_mut(&mut self) -> &mut Session {
        &mut self.session
    }
}

fn insert(mut v: Value, key: &str, x: Value) -> Value {
    if let Value::Object(m) = &mut v {
        m.insert(key.into(), x);
    }
    v
}

impl Page {
    /// The page on the ITU example.
    pub fn itu() -> Result<Self> {
        Ok(Self {
            session: Session::new(ITU_BUNDLE, "itu-tailless")?,
            workshop: Workshop::new(ITU_BUNDLE, "itu-tailless")?,
        })
    }

    /// A user's bundle, in both modules.
    pub fn load(&mut self, bundle: &[u8], name: &str) -> Result<Value> {
        let h = self.session.load(bundle, name)?;
        self.workshop = Workshop::new(bundle, name)?;
        Ok(h)
    }

    /// What the workshop made, flown: its report and the headline.
    fn adopt(&mut self, made: Made) -> Result<(Value, Value)> {
        let h = match &made.bundle {
            Some(b) => self.session.set_vehicle(b)?,
            None => self.session.reset_vehicle()?,
        };
        Ok((made.json, h))
    }

    /// A drive from a drive file's sections: the headline, with the drive's notes.
    pub fn set_drive(&mut self, toml: &str) -> Result<Value> {
        let made = self.workshop.set_drive(toml)?;
        let (report, h) = self.adopt(made)?;
        Ok(insert(h, "notes", report["notes"].clone()))
    }

    pub fn reset_drive(&mut self) -> Result<Value> {
        let made = self.workshop.reset_drive()?;
        Ok(self.adopt(made)?.1)
    }

    /// A propeller from geometry: `prop map --json`'s fields, the CSV and the headline.
    pub fn set_propeller(&mut self, spec: &PropellerGeometry) -> Result<Value> {
        let made = self.workshop.set_propeller(spec)?;
        let (report, h) = self.adopt(made)?;
        Ok(insert(report, "headline", h))
    }

    /// A propeller from data: what the map covers and the headline.
    pub fn set_propeller_data(&mut self, spec: &PropellerSpec, texts: &[String]) -> Result<Value> {
        let made = self.workshop.set_propeller_data(spec, texts)?;
        let (report, h) = self.adopt(made)?;
        Ok(insert(report, "headline", h))
    }

    pub fn reset_propeller(&mut self) -> Result<Value> {
        let made = self.workshop.reset_propeller()?;
        Ok(self.adopt(made)?.1)
    }

    /// A log through the estimators, on the vehicle flown.
    pub fn replay(
        &self,
        log: &[u8],
        name: &str,
        cell: &str,
        series: Option<u16>,
        parallel: Option<u16>,
    ) -> Result<Value> {
        self.workshop.replay(log, name, cell, series, parallel)
    }

    /// A mission file flown to its end.
    pub fn mission(&self, toml: &str) -> Result<Value> {
        self.session.mission(&mission_bundle(toml)?)
    }

    /// A mission file, to fly a few steps at a time.
    pub fn start_mission(&self, toml: &str) -> Result<MissionFlight> {
        self.session.start_mission(&mission_bundle(toml)?)
    }
}

/// The cases the golden file holds, natively and on wasm32 (`golden-api.json`, which
/// `host-cli`'s tests check against the CLI): the CLI's thrust and throttle points, point
/// performance, the ITU mission with its series, and a 10×6 in three-blade propeller from
/// D × P with the drive on its map.
pub fn golden_cases(page: &mut Page) -> Result<Value> {
    use tailless_wasm::session::{ITU_MISSION, Where};
    let w = Where {
        altitude_m: 304.8,
        temperature_offset_k: 0.0,
        capacity_used_ah: 2.0,
    };
    let thrust_point = page.propulsion(&w, 19.812, Some(6.5), None)?;
    let throttle_point = page.propulsion(&w, 15.0, None, Some(0.8))?;
    let performance = page.performance(
        &Where {
            capacity_used_ah: 0.0,
            ..w
        },
        0.8,
        Some(16.764),
    )?;
    let mission = page.mission(ITU_MISSION)?;
    let spec: PropellerGeometry = serde_json::from_str(
        r#"{"diameter_m": 0.254, "pitch_m": 0.1524, "blades": 3, "style": "apce",
            "rpm": "3000..12000:1500", "advance_ratio": "0..0.7:0.05"}"#,
    )
    .map_err(|e| e.to_string())?;
    let propeller = page.set_propeller(&spec)?;
    let throttle_on_10x6 = page.propulsion(&w, 15.0, None, Some(0.8))?;
    page.reset_propeller()?;
    Ok(serde_json::json!({
        "thrust_point": thrust_point,
        "throttle_point": throttle_point,
        "performance": performance,
        "mission": mission,
        "propeller": propeller,
        "throttle_on_10x6": throttle_on_10x6,
    }))
}
