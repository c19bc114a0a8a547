//! A mission flown through the core and read as the pack's sensors would read it, one
//! sample a second: the log the on-board estimator is tested on when no real flight is
//! at hand (`tailless estimate --vehicle V --mission M`; noise is added by the caller).

use anyhow::{Result, anyhow, bail};
use std::path::Path;
use tailless_core::Real;
use tailless_core::math::Scalar;
use tailless_core::mission::{Mission, Recorder, SegmentKind, Step};
use tailless_core::vehicle::Vehicle;
use tailless_formats::discharge::Discharge;

/// A recorder that keeps every step.
#[derive(Debug, Default)]
pub struct Keep(pub Vec<Step>);

impl Recorder for Keep {
    fn record(&mut self, s: &Step) {
        self.0.push(*s);
    }
}

/// The flown mission as its sensors read it.
#[derive(Debug)]
pub struct SensorLog {
    /// Per cell: time, current, voltage, air temperature, charge used.
    pub log: Discharge,
    /// The pack's cells in series and in parallel.
    pub series: u16,
    pub parallel: u16,
    /// Per sample: altitude, m, and airspeed, m/s.
    pub altitude_m: Vec<f64>,
    pub airspeed_m_s: Vec<f64>,
    /// The samples of the loiter-until-discharged segment, first and last.
    pub loiter: Option<(usize, usize)>,
    /// That segment's end voltage as a multiple of the cutoff (1 where there is none).
    pub cutoff_multiple: f64,
}

/// `mission` flown by `vehicle` at one-second steps, on a day `temperature_offset_k`
/// from standard where given; `origin` names the mission in errors.
pub fn fly(
    vehicle: &Vehicle,
    mission: &Mission,
    temperature_offset_k: Option<f64>,
    origin: &Path,
) -> Result<SensorLog> {
    let mut settings = *mission.settings();
    if let Some(dt) = temperature_offset_k {
        settings.temperature_offset_k = Real::of(dt);
    }
    settings.level_step_s = 1.0;
    settings.climb_step_s = 1.0;
    let m = mission
        .with_settings(settings)
        .map_err(|e| anyhow!("mission {}: {e}", origin.display()))?;
    let mut rec = Keep::default();
    crate::flown::fly(vehicle, &m, &mut rec)
        .map_err(|e| anyhow!("mission {}, {e}", origin.display()))?;
    let pack = vehicle.powertrain().pack();
    let (series, parallel) = (pack.series(), pack.parallel());
    let np = f64::from(parallel);
    let mut d = Discharge::empty(origin, (series, parallel));
    let (mut alt, mut air) = (vec![], vec![]);
    let mut loiter: Option<(usize, usize)> = None;
    let mut cutoff_multiple = 1.0;
    let loiter_segment = m
        .segments()
        .iter()
        .position(|s| matches!(s.kind, SegmentKind::LoiterUntilDischarged { .. }));
    if let Some(SegmentKind::LoiterUntilDischarged {
        cutoff_multiple: c, ..
    }) = loiter_segment
        .and_then(|k| m.segments().get(k))
        .map(|s| s.kind)
    {
        cutoff_multiple = c.to_f64();
    }
    for st in &rec.0 {
        // The mission records a step's start and end: one sample a time.
        if d.time_s.last().is_some_and(|&t| st.time_s <= t) {
            continue;
        }
        let k = d.time_s.len();
        if Some(st.segment) == loiter_segment {
            loiter = Some((loiter.map_or(k, |l| l.0), k));
        }
        let air_k = tailless_core::atmosphere::air(st.altitude_m, settings.temperature_offset_k)
            .map_err(|e| anyhow!("mission {}: {e}", origin.display()))?;
        d.time_s.push(st.time_s);
        d.current_a.push(st.pack_current_a.to_f64() / np);
        d.voltage_v.push(st.cell_voltage_v.to_f64());
        d.temperature_k.push(air_k.temperature_k.to_f64());
        d.capacity_ah.push(st.capacity_used_ah / np);
        alt.push(st.altitude_m.to_f64());
        air.push(st.airspeed_m_s.to_f64());
    }
    if d.len() < 2 {
        bail!("mission {}: fewer than 2 steps", origin.display());
    }
    Ok(SensorLog {
        log: d,
        series,
        parallel,
        altitude_m: alt,
        airspeed_m_s: air,
        loiter,
        cutoff_multiple,
    })
}
