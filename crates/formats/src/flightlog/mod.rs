//! Autopilots' flight logs as a battery replay sees them: the pack's voltage and current
//! over time, with the temperature, airspeed and altitude where the log has them.
//!
//! - PX4 ULog: `battery_status` (`voltage_v`, `current_a`, `temperature` °C, `cell_count`),
//!   airspeed from `airspeed_validated` (`true_airspeed_m_s`) or `airspeed`, altitude from
//!   `vehicle_air_data` (`baro_alt_meter`) or `vehicle_global_position` (`alt`);
//! - ArduPilot DataFlash: `BAT` (`Volt`, `Curr`, `Temp`, instance 0), `ARSP` (`Airspeed`),
//!   `BARO` (`Alt`) or `POS` (`Alt`).
//!
//! Airspeed and altitude are taken at each battery sample from the latest earlier sample
//! of theirs (NaN before their first). A temperature of exactly 0 °C is taken as "no
//! sensor": both autopilots log that where none is fitted. Samples with no voltage (a battery not connected,
//! NaN in the log) are left out, and counted.

pub mod dataflash;
pub mod ulog;

use std::fmt::Write;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("{0}")]
    Format(String),
    #[error("{0}: {1}")]
    Io(String, std::io::Error),
}

/// One topic's (ULog) or message type's (DataFlash) decoded samples: each field's values
/// in the order the data came.
#[derive(Debug, Clone, Default)]
pub struct Records {
    pub fields: Vec<String>,
    /// `rows[k][j]`: sample `k`, field `j`.
    pub rows: Vec<Vec<f64>>,
}

impl Records {
    /// One field's values (None when there is no such field).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.fields.iter().position(|f| f == name)?;
        Some(
            self.rows
                .iter()
                .map(|r| r.get(j).copied().unwrap_or(f64::NAN))
                .collect(),
        )
    }
}

/// The first of `names` (record, field) that the log has samples of: its times (the
/// record's `time` field) and values.
fn first_series(
    records: &std::collections::HashMap<String, Records>,
    time: &str,
    names: &[(&str, &str)],
) -> Option<(Vec<f64>, Vec<f64>)> {
    names.iter().find_map(|(record, field)| {
        let r = records.get(*record)?;
        let x = r.column(field)?;
        (!x.is_empty()).then(|| (r.column(time).unwrap_or_default(), x))
    })
}

/// Which autopilot wrote it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Autopilot {
    Px4,
    ArduPilot,
}

/// The pack's samples from a flight log, in the log's time order.
#[derive(Debug, Clone)]
pub struct FlightLog {
    pub autopilot: Autopilot,
    /// Time since the log's start, s.
    pub time_s: Vec<f64>,
    pub voltage_v: Vec<f64>,
    /// Discharge positive, A.
    pub current_a: Vec<f64>,
    /// The battery's temperature where the log has one, °C (NaN where not).
    pub temperature_c: Vec<f64>,
    pub airspeed_m_s: Vec<f64>,
    pub altitude_m: Vec<f64>,
    /// The series count the autopilot was set to (PX4's `cell_count`), if it says.
    pub cell_count: Option<u16>,
    /// Battery samples left out: no voltage, or time not increasing.
    pub dropped: usize,
}

/// `values` (with `times`) at each of `at`: the latest earlier value, NaN before the first.
fn hold(times: &[f64], values: &[f64], at: &[f64]) -> Vec<f64> {
    let mut k = 0usize;
    at.iter()
        .map(|&t| {
            while times.get(k + 1).is_some_and(|&tn| tn <= t) {
                k += 1;
            }
            match (times.get(k), values.get(k)) {
                (Some(&tk), Some(&v)) if tk <= t => v,
                _ => f64::NAN,
            }
        })
        .collect()
}

impl FlightLog {
    pub fn read(path: &Path) -> Result<Self, LogError> {
        let bytes = std::fs::read(path).map_err(|e| LogError::Io(path.display().to_string(), e))?;
        Self::parse(&bytes)
    }

    /// A ULog or a DataFlash log, told apart by their first bytes.
    pub fn parse(bytes: &[u8]) -> Result<Self, LogError> {
        if bytes.starts_with(b"ULog") {
            Self::from_ulog(bytes)
        } else if bytes.starts_with(&[0xA3, 0x95]) {
            Self::from_dataflash(bytes)
        } else {
            Err(LogError::Format(
                "neither a PX4 ULog nor an ArduPilot DataFlash log (by its first bytes)".into(),
            ))
        }
    }

    /// Whether `bytes` look like one of the two logs.
    pub fn sniff(bytes: &[u8]) -> bool {
        bytes.starts_with(b"ULog") || bytes.starts_with(&[0xA3, 0x95])
    }

    fn from_ulog(bytes: &[u8]) -> Result<Self, LogError> {
        let topics = [
            "battery_status",
            "airspeed_validated",
            "airspeed",
            "vehicle_air_data",
            "vehicle_global_position",
        ];
        let log = ulog::read(bytes, &topics)?;
        let bat = log
            .topics
            .get("battery_status")
            .ok_or_else(|| LogError::Format("the ULog has no battery_status topic".into()))?;
        let col = |t: &ulog::Topic, f: &str| t.column(f);
        let need = |f: &str| {
            col(bat, f)
                .ok_or_else(|| LogError::Format(format!("battery_status has no field '{f}'")))
        };
        let (t, v, i) = (need("timestamp")?, need("voltage_v")?, need("current_a")?);
        let temp = col(bat, "temperature").unwrap_or_else(|| vec![f64::NAN; t.len()]);
        let cells = col(bat, "cell_count")
            .and_then(|c| c.into_iter().rev().find(|n| (1.0..=32.0).contains(n)))
            .map(|n| n as u16);
        let series = |names: &[(&str, &str)]| first_series(&log.topics, "timestamp", names);
        let air = series(&[
            ("airspeed_validated", "true_airspeed_m_s"),
            ("airspeed", "true_airspeed_m_s"),
        ]);
        let alt = series(&[
            ("vehicle_air_data", "baro_alt_meter"),
            ("vehicle_global_position", "alt"),
        ]);
        let start = log.start_us as f64;
        Ok(Self::assemble(
            Autopilot::Px4,
            [t, v, i, temp],
            air,
            alt,
            cells,
            |us| (us - start) * 1e-6,
        ))
    }

    fn from_dataflash(bytes: &[u8]) -> Result<Self, LogError> {
        let log = dataflash::read(bytes, &["BAT", "ARSP", "BARO", "POS"])?;
        let bat = log
            .messages
            .get("BAT")
            .ok_or_else(|| LogError::Format("the DataFlash log has no BAT messages".into()))?;
        let need = |f: &str| {
            bat.column(f)
                .ok_or_else(|| LogError::Format(format!("BAT has no column '{f}'")))
        };
        let (mut t, mut v, mut i) = (need("TimeUS")?, need("Volt")?, need("Curr")?);
        // ArduPilot logs 0 °C exactly where no sensor is fitted.
        let mut temp: Vec<f64> = bat
            .column("Temp")
            .map(|c| {
                c.into_iter()
                    .map(|x| if x == 0.0 { f64::NAN } else { x })
                    .collect()
            })
            .unwrap_or_else(|| vec![f64::NAN; t.len()]);
        // The first battery only: `Inst` 0 (older logs have one battery and no column).
        if let Some(inst) = bat.column("Instance").or_else(|| bat.column("Inst")) {
            let keep: Vec<bool> = inst.iter().map(|&n| n == 0.0).collect();
            for col in [&mut t, &mut v, &mut i, &mut temp] {
                let mut k = 0;
                col.retain(|_| {
                    k += 1;
                    keep.get(k - 1).copied().unwrap_or(false)
                });
            }
        }
        let series = |names: &[(&str, &str)]| first_series(&log.messages, "TimeUS", names);
        let air = series(&[("ARSP", "Airspeed")]);
        let alt = series(&[("BARO", "Alt"), ("POS", "Alt")]);
        let t0 = t.first().copied().unwrap_or(0.0);
        Ok(Self::assemble(
            Autopilot::ArduPilot,
            [t, v, i, temp],
            air,
            alt,
            None,
            |us| (us - t0) * 1e-6,
        ))
    }

    fn assemble(
        autopilot: Autopilot,
        [t, v, i, temp]: [Vec<f64>; 4],
        air: Option<(Vec<f64>, Vec<f64>)>,
        alt: Option<(Vec<f64>, Vec<f64>)>,
        cell_count: Option<u16>,
        seconds: impl Fn(f64) -> f64,
    ) -> Self {
        let mut out = FlightLog {
            autopilot,
            time_s: vec![],
            voltage_v: vec![],
            current_a: vec![],
            temperature_c: vec![],
            airspeed_m_s: vec![],
            altitude_m: vec![],
            cell_count,
            dropped: 0,
        };
        for k in 0..t.len() {
            let (tk, vk, ik) = (seconds(t[k]), v[k], i[k]);
            let ok = tk.is_finite()
                && vk.is_finite()
                && vk > 0.0
                && ik.is_finite()
                && out.time_s.last().is_none_or(|&p| tk > p);
            if !ok {
                out.dropped += 1;
                continue;
            }
            out.time_s.push(tk);
            out.voltage_v.push(vk);
            out.current_a.push(ik);
            // Both autopilots log exactly 0 °C where no sensor is fitted (PX4 before it
            // took NaN for "unknown").
            let tc = temp.get(k).copied().unwrap_or(f64::NAN);
            out.temperature_c
                .push(if tc == 0.0 { f64::NAN } else { tc });
        }
        let resample = |s: Option<(Vec<f64>, Vec<f64>)>, times: &[f64]| match s {
            Some((ts, x)) => {
                let ts: Vec<f64> = ts.into_iter().map(&seconds).collect();
                hold(&ts, &x, times)
            }
            None => vec![f64::NAN; times.len()],
        };
        out.airspeed_m_s = resample(air, &out.time_s);
        out.altitude_m = resample(alt, &out.time_s);
        out
    }

    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// The log as a discharge CSV of a `series`S`parallel`P pack, for [`crate::discharge`]:
    /// the temperature where the log has none is `ambient_c`; the airspeed and altitude
    /// ride along as extra columns.
    pub fn to_discharge_csv(&self, series: u16, parallel: u16, ambient_c: f64) -> String {
        let mut s = format!(
            "# pack = {series}S{parallel}P\n# converted from a {} log\n\
             time_s,current_a,voltage_v,temperature_c,airspeed_m_s,altitude_m\n",
            match self.autopilot {
                Autopilot::Px4 => "PX4 ULog",
                Autopilot::ArduPilot => "ArduPilot DataFlash",
            }
        );
        for k in 0..self.len() {
            let temp = self.temperature_c[k];
            let temp = if temp.is_finite() && (-60.0..=100.0).contains(&temp) {
                temp
            } else {
                ambient_c
            };
            let _ = writeln!(
                s,
                "{},{},{},{},{},{}",
                self.time_s[k],
                self.current_a[k],
                self.voltage_v[k],
                temp,
                self.airspeed_m_s[k],
                self.altitude_m[k]
            );
        }
        s
    }
}
