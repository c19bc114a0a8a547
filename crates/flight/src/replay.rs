//! A log through the on-board estimator and the two autopilots' methods, sample by
//! sample: the part of `tailless estimate` the browser page runs too, so both replay the
//! same core the same way.

use serde_json::{Value, json};
use std::fmt::Write as _;
use tailless_core::Real;
use tailless_core::battery::Pack;
use tailless_core::estimator::baseline::{ArduPilot, ArduPilotParams, Px4, Px4Params, Remaining};
use tailless_core::estimator::flight::FlightPower;
use tailless_core::estimator::{Estimate, Estimator, EstimatorConfig, Measurement};
use tailless_core::math::Scalar;
use tailless_formats::discharge::Discharge;

/// The estimators' names, in the order of [`Replay::rows`].
pub const NAMES: [&str; 3] = ["tailless", "px4", "ardupilot"];

/// The autopilots' settings a replay gives PX4's method (cell voltages, V; resistance,
/// ohm, negative: estimated online).
#[derive(Debug, Clone, Copy)]
pub struct Px4Settings {
    pub v_empty: f64,
    pub v_charged: f64,
    pub r_internal_ohm: f64,
}

impl Default for Px4Settings {
    fn default() -> Self {
        Self {
            v_empty: 3.5,
            v_charged: 4.05,
            r_internal_ohm: -1.0,
        }
    }
}

/// What a replay adds to the log's samples: a biased current sensor (A), the simulated
/// sensors' noise (1σ: pack V, pack A), and the altitude and airspeed each sample flew at
/// (NaN where unknown; empty: none).
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    pub current_offset_a: f64,
    pub noise: (f64, f64),
    pub altitude_m: Vec<f64>,
    pub airspeed_m_s: Vec<f64>,
}

/// Every sample's answers.
#[derive(Debug, Clone, Default)]
pub struct Replay {
    /// Ours, PX4's, ArduPilot's, as [`NAMES`].
    pub rows: Vec<[Remaining; 3]>,
    /// Ours in full.
    pub estimates: Vec<Estimate>,
    /// The samples as the estimators took them.
    pub measurements: Vec<Measurement>,
}

/// The pack (its cells and wiring) and its needs (a vehicle's) replayed over `d`.
pub fn replay(
    d: &Discharge,
    pack: Pack,
    power: Option<FlightPower>,
    cfg: EstimatorConfig,
    px4: Px4Settings,
    inputs: &Inputs,
) -> Replay {
    let (series, parallel) = (pack.series(), pack.parallel());
    let (ns, np) = (f64::from(series), f64::from(parallel));
    let capacity_ah = pack.cell().nominal_capacity_ah().to_f64() * np;
    let real = |x: f64| Real::of(x);
    let mut ours = Estimator::new(pack, cfg);
    if let Some(p) = power {
        ours.set_flight_power(p);
    }
    let mut px4 = Px4::new(Px4Params {
        n_cells: series,
        v_empty: real(px4.v_empty),
        v_charged: real(px4.v_charged),
        capacity_ah: real(capacity_ah),
        r_internal_ohm: real(px4.r_internal_ohm),
    });
    let mut ardupilot = ArduPilot::new(ArduPilotParams {
        capacity_ah: real(capacity_ah),
        reserve_ah: 0.0,
    });
    let mut out = Replay::default();
    let mut noise = Noise(0x2545_f491_4f6c_dd1d);
    let at = |x: &[f64], k: usize| x.get(k).copied().unwrap_or(f64::NAN);
    for k in 0..d.len() {
        let (nv, ni) = if inputs.noise == (0.0, 0.0) {
            (0.0, 0.0)
        } else {
            (
                inputs.noise.0 * noise.gaussian(),
                inputs.noise.1 * noise.gaussian(),
            )
        };
        let mut m = Measurement::new(
            d.time_s[k],
            real(d.voltage_v[k] * ns + nv),
            real(d.current_a[k] * np + inputs.current_offset_a + ni),
            real(d.temperature_k[k]),
        );
        m.altitude_m = real(at(&inputs.altitude_m, k));
        m.airspeed_m_s = real(at(&inputs.airspeed_m_s, k));
        let e = *ours.update(&m);
        out.rows.push([
            Remaining {
                state_of_charge: e.state_of_charge,
                remaining_ah: e.remaining_ah,
                remaining_s: e.remaining_s,
            },
            px4.update(&m),
            ardupilot.update(&m),
        ]);
        out.estimates.push(e);
        out.measurements.push(m);
    }
    out
}

/// A discharge CSV's optional column (`altitude_m`, `airspeed_m_s`), one value a data row
/// (the rows [`Discharge::parse`] took), NaN where absent or not a number.
fn optional_column(text: &str, name: &str, rows: usize) -> Vec<f64> {
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    let Some(j) = lines
        .next()
        .and_then(|h| h.split(',').map(str::trim).position(|c| c == name))
    else {
        return vec![f64::NAN; rows];
    };
    let mut out: Vec<f64> = lines
        .map(|l| {
            l.split(',')
                .nth(j)
                .and_then(|x| x.trim().parse().ok())
                .unwrap_or(f64::NAN)
        })
        .collect();
    out.resize(rows, f64::NAN);
    out
}

/// Where a log runs to empty: its lowest voltage (index, V a cell), when that comes within
/// `within_v` of the end voltage (V a cell).
pub fn runs_to_empty(d: &Discharge, end_v: f64, within_v: f64) -> Option<(usize, f64)> {
    let (k, v) = d
        .voltage_v
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1))
        .map(|(k, v)| (k, *v))?;
    (v <= end_v + within_v).then_some((k, v))
}

/// The simulated sensors' noise: a fixed-seed xorshift, Gaussian by the sum of four
/// uniforms (σ 1), so a replay is the same every run.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn gaussian(&mut self) -> f64 {
        // Four uniforms: mean 2, variance 4/12; scaled to σ 1.
        ((0..4).map(|_| self.uniform()).sum::<f64>() - 2.0) * 3f64.sqrt()
    }
}

/// Where in the discharge (fraction of the charge the log delivers) the estimates are
/// scored.
pub const SCORED_AT: [f64; 4] = [0.2, 0.4, 0.6, 0.8];

/// One estimator's answer at a scored point, beside the truth (the log's own end).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scored {
    pub discharged_fraction: f64,
    pub index: usize,
    pub true_remaining_s: f64,
    pub true_remaining_ah: f64,
    pub remaining_s: f64,
    pub remaining_ah: f64,
}

impl Scored {
    /// `100 (predicted − true) / true`; infinite where the estimator said forever.
    pub fn time_error_pct(&self) -> f64 {
        100.0 * (self.remaining_s - self.true_remaining_s) / self.true_remaining_s
    }

    /// The remaining charge's error, % of the pack's capacity `capacity_ah` (A·h): what
    /// an operator reads off a gauge, and known whatever the future load.
    pub fn charge_error_pct(&self, capacity_ah: f64) -> f64 {
        100.0 * (self.remaining_ah - self.true_remaining_ah) / capacity_ah
    }
}

/// How each estimator ([`NAMES`]) turns its charge into a remaining time: the load it
/// assumes for the future, which a drive cycle's or a flight's next minutes may not keep.
pub const LOAD_MODELS: [&str; 3] = [
    "the power averaged over the last 300 s (the current, where it holds constant), run through the cell model to its cutoff (a table cell's checked in the recent peak current)",
    "PX4: the charge left divided by the current averaged over 50 s",
    "ArduPilot: the charge left divided by the current averaged over 10 s",
];

/// Each estimator ([`NAMES`]) at [`SCORED_AT`] of a log that runs to empty at `end`; the
/// pack's parallel count turns the log's cell charge into the pack's.
pub fn scores(
    d: &Discharge,
    rows: &[[Remaining; 3]],
    end: usize,
    parallel: f64,
) -> [Vec<Scored>; 3] {
    let q_end = d.capacity_ah.get(end).copied().unwrap_or(0.0);
    let mut out: [Vec<Scored>; 3] = Default::default();
    for f in SCORED_AT {
        let Some(k) = d.capacity_ah.iter().position(|&q| q >= f * q_end) else {
            continue;
        };
        if k > end {
            continue;
        }
        for (j, list) in out.iter_mut().enumerate() {
            let r = rows[k][j];
            list.push(Scored {
                discharged_fraction: f,
                index: k,
                true_remaining_s: d.time_s[end] - d.time_s[k],
                true_remaining_ah: (q_end - d.capacity_ah[k]) * parallel,
                remaining_s: r.remaining_s.to_f64(),
                remaining_ah: r.remaining_ah.to_f64(),
            });
        }
    }
    out
}

/// Mean and worst |error| of one estimator's scored points (finite ones) on a metric:
/// [`Scored::time_error_pct`] or a [`Scored::charge_error_pct`].
pub fn mean_worst(points: &[Scored], metric: impl Fn(&Scored) -> f64) -> (f64, f64) {
    let errs: Vec<f64> = points
        .iter()
        .map(metric)
        .filter(|e| e.is_finite())
        .collect();
    let mean = errs.iter().map(|e| e.abs()).sum::<f64>() / errs.len().max(1) as f64;
    (mean, errs.iter().fold(0.0f64, |m, e| m.max(e.abs())))
}

/// The current sensor's offset 1σ a replay of `log` allows, A: none for a discharge CSV (a
/// lab cycler's current, which has no offset to learn), the estimator's default for a
/// flight log (a power module's).
pub fn offset_sigma_for(log: &[u8]) -> f64 {
    if tailless_formats::flightlog::FlightLog::sniff(log) {
        EstimatorConfig::default().current_offset_sigma_a.to_f64()
    } else {
        0.0
    }
}

/// A log as a replay takes it: the pack's discharge, its cells (series, parallel), and
/// the altitude and airspeed at each sample (NaN where the log has none).
#[derive(Debug, Clone)]
pub struct LoadedLog {
    pub discharge: Discharge,
    pub series: u16,
    pub parallel: u16,
    pub altitude_m: Vec<f64>,
    pub airspeed_m_s: Vec<f64>,
}

/// A discharge CSV, a PX4 ULog or an ArduPilot DataFlash log (told apart by their first
/// bytes). The cells: `series`/`parallel` where given, else a CSV's `# pack =` line, a
/// ULog's `cell_count`, or `default_pack` (a vehicle's); a flight log's parallel count is 1
/// unless given. Where a flight log has no battery temperature, `ambient_c`.
pub fn load_log(
    bytes: &[u8],
    path: &std::path::Path,
    series: Option<u16>,
    parallel: Option<u16>,
    default_pack: Option<(u16, u16)>,
    ambient_c: f64,
) -> anyhow::Result<LoadedLog> {
    use tailless_formats::flightlog::FlightLog;
    let name = path.display();
    if !FlightLog::sniff(bytes) {
        let text = std::str::from_utf8(bytes)
            .map_err(|_| anyhow::anyhow!("{name}: neither a discharge CSV nor a flight log"))?;
        let d = Discharge::parse(text, path)?;
        let (s, p) = match default_pack {
            Some(b) if d.pack == (1, 1) => (series.unwrap_or(b.0), parallel.unwrap_or(b.1)),
            _ => (series.unwrap_or(d.pack.0), parallel.unwrap_or(d.pack.1)),
        };
        return Ok(LoadedLog {
            altitude_m: optional_column(text, "altitude_m", d.len()),
            airspeed_m_s: optional_column(text, "airspeed_m_s", d.len()),
            discharge: d,
            series: s,
            parallel: p,
        });
    }
    let log = FlightLog::parse(bytes).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    let series = series
        .or(log.cell_count)
        .or(default_pack.map(|b| b.0))
        .ok_or_else(|| {
            anyhow::anyhow!(
                "{name}: the log does not say how many cells are in series: give the series count"
            )
        })?;
    let parallel = parallel.unwrap_or(1);
    if log.len() < 2 {
        anyhow::bail!("{name}: fewer than 2 battery samples");
    }
    let csv = log.to_discharge_csv(series, parallel, ambient_c);
    let d = Discharge::parse(&csv, path)?;
    // The conversion keeps every sample (the reader dropped the bad ones), so the
    // altitude and airspeed line up with the discharge's rows.
    let same = |x: &Vec<f64>| {
        if x.len() == d.len() {
            x.clone()
        } else {
            vec![f64::NAN; d.len()]
        }
    };
    Ok(LoadedLog {
        altitude_m: same(&log.altitude_m),
        airspeed_m_s: same(&log.airspeed_m_s),
        discharge: d,
        series,
        parallel,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_csv_log_carries_its_altitude_and_airspeed() {
        let text = "# pack = 2S1P\ntime_s,current_a,voltage_v,temperature_c,altitude_m,airspeed_m_s\n\
                    0,1,8.2,20,100,\n1,1,8.1,20,105.5,17\n";
        let l = load_log(
            text.as_bytes(),
            std::path::Path::new("f.csv"),
            None,
            None,
            None,
            25.0,
        )
        .unwrap();
        assert_eq!((l.series, l.parallel), (2, 1));
        assert_eq!(l.altitude_m, vec![100.0, 105.5]);
        assert!(l.airspeed_m_s[0].is_nan() && l.airspeed_m_s[1] == 17.0);
        // Without the columns: NaN, one a row.
        let bare = "time_s,current_a,voltage_v,temperature_c\n0,1,4.1,20\n1,1,4.0,20\n";
        let l = load_log(
            bare.as_bytes(),
            std::path::Path::new("c.csv"),
            None,
            None,
            None,
            25.0,
        )
        .unwrap();
        assert!(l.altitude_m.len() == 2 && l.altitude_m.iter().all(|a| a.is_nan()));
    }
}

/// One estimator's scores as the replay's JSON gives them: the mean and worst |error| of
/// its remaining charge (% of the pack's `capacity_ah`, A·h) and time over its scored
/// points, and the load model its time is under.
pub fn score_fields(
    points: &[Scored],
    capacity_ah: f64,
    load_model: &str,
) -> serde_json::Map<String, Value> {
    let (charge_mean, charge_worst) = mean_worst(points, |p| p.charge_error_pct(capacity_ah));
    let (time_mean, time_worst) = mean_worst(points, Scored::time_error_pct);
    let mut m = serde_json::Map::new();
    for (k, v) in [
        ("mean_abs_charge_error_pct", json!(charge_mean)),
        ("worst_abs_charge_error_pct", json!(charge_worst)),
        ("mean_abs_time_error_pct", json!(time_mean)),
        ("worst_abs_time_error_pct", json!(time_worst)),
        ("load_model", json!(load_model)),
    ] {
        m.insert(k.into(), v);
    }
    m
}

/// What the estimator's health said over the log: the largest windowed innovation ratio,
/// and each span it flagged the model and the pack as disagreeing, with why.
#[derive(Debug, Clone)]
pub struct HealthReport {
    pub text: String,
    pub json: Value,
}

pub fn health(estimates: &[Estimate], d: &Discharge) -> HealthReport {
    use tailless_core::estimator::flag;
    let worst = estimates
        .iter()
        .map(|e| e.innovation_ratio.to_f64())
        .fold(0.0f64, f64::max);
    let t0 = d.time_s.first().copied().unwrap_or(0.0);
    let q_end = d.capacity_ah.last().copied().unwrap_or(0.0).max(1e-9);
    let mut spans: Vec<Value> = vec![];
    let mut text = String::new();
    let mut open: Option<usize> = None;
    for (k, e) in estimates.iter().enumerate() {
        let on = e.flags & flag::MODEL_MISMATCH != 0;
        match (on, open) {
            (true, None) => open = Some(k),
            (false, Some(a)) => {
                spans.push(span_json(estimates, d, a, k - 1, t0, q_end, &mut text));
                open = None;
            }
            _ => {}
        }
    }
    if let Some(a) = open {
        spans.push(span_json(
            estimates,
            d,
            a,
            estimates.len() - 1,
            t0,
            q_end,
            &mut text,
        ));
    }
    let pinned = estimates
        .iter()
        .position(|e| e.flags & flag::SCALE_AT_BOUND != 0);
    if let Some(k) = pinned {
        let e = &estimates[k];
        let _ = writeln!(
            text,
            "  a learned scale reached its bound at {:.0} s (resistance ×{:.2}, capacity ×{:.2}): the cell file cannot follow this pack",
            d.time_s[k] - t0,
            e.resistance_scale,
            e.capacity_scale
        );
    }
    let beyond = estimates
        .iter()
        .position(|e| e.flags & flag::BEYOND_TABLES != 0);
    if let Some(k) = beyond {
        let _ = writeln!(
            text,
            "  the cells were more than {:.0} K outside their tables' temperatures from {:.0} s ({:.1} °C): the resistances carried along the Arrhenius law, not measured there",
            tailless_core::estimator::BEYOND_TABLES_K,
            d.time_s[k] - t0,
            d.temperature_k[k] - 273.15
        );
    }
    let _ = writeln!(
        text,
        "\n  health: the voltage's innovation averaged over the window, at most {worst:.2} (about 1 when the model fits; the limit {:.1})",
        tailless_core::estimator::HEALTH_LIMIT
    );
    HealthReport {
        text,
        json: json!({
            "worst_innovation_ratio": worst,
            "limit": tailless_core::estimator::HEALTH_LIMIT,
            "model_mismatch": spans,
            "scale_at_bound_from_s": pinned.map(|k| d.time_s[k] - t0),
            "beyond_tables_from_s": beyond.map(|k| d.time_s[k] - t0),
        }),
    }
}

fn span_json(
    estimates: &[Estimate],
    d: &Discharge,
    a: usize,
    b: usize,
    t0: f64,
    q_end: f64,
    text: &mut String,
) -> Value {
    let e = &estimates[a];
    let _ = writeln!(
        text,
        "\n  model mismatch from {:.0} s to {:.0} s ({:.1} % into the log's charge): the cell model and the pack disagree (the voltage's innovation ratio {:.2} against the limit {:.1}, or the filter's charge run off the sensor's count by over a third of it); counting the current alone at capacity ×{:.3}",
        d.time_s[a] - t0,
        d.time_s[b] - t0,
        100.0 * d.capacity_ah[a] / q_end,
        e.innovation_ratio,
        tailless_core::estimator::HEALTH_LIMIT,
        e.capacity_scale
    );
    json!({
        "from_s": d.time_s[a] - t0,
        "to_s": d.time_s[b] - t0,
        "from_discharged_fraction": d.capacity_ah[a] / q_end,
        "innovation_ratio": e.innovation_ratio,
        "capacity_scale": e.capacity_scale,
    })
}
