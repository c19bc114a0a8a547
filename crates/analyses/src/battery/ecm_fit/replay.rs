//! A log replayed through an equivalent-circuit cell: the steps it takes (rows of a
//! steady current merged into one exact step, cut where a residual is read), the charge
//! after each gap, and the scores of a prediction.

use serde::Serialize;
use tailless_core::battery::{EcmParams, EcmState, Held};
use tailless_core::math::Scalar;
use tailless_formats::discharge::Discharge;

/// A cell whose temperature column moves less than this (K) has no measured temperature:
/// the column is the chamber's, and a thermal cell heats itself from it.
pub const MEASURED_SPREAD_K: f64 = 0.5;

/// How a log's temperature reaches the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Heat {
    /// The log's own cell temperature, row by row.
    Measured,
    /// A constant ambient, K: a thermal cell warms from it, another sits at it.
    Ambient(f64),
}

/// One exact step: `dt_s` at `current_a` held, the tables read at `temperature_k` (a
/// measured log's) and the charge set to `charge_ah` first (the log's own count).
#[derive(Debug, Clone, Copy)]
pub struct Step {
    pub dt_s: f64,
    pub current_a: f64,
    pub temperature_k: f64,
    pub charge_ah: f64,
    /// The cell rested long enough to start over (a gap): branches at 0.
    pub rest: bool,
    /// Read the voltage after this step: the row's index.
    pub observe: Option<usize>,
}

#[derive(Debug, Clone)]
pub struct Plan {
    pub steps: Vec<Step>,
    pub heat: Heat,
    /// Charge used at each row, A·h, with every gap's charge resynchronised.
    pub charge_ah: Vec<f64>,
}

impl Heat {
    pub fn of(d: &Discharge) -> Self {
        let (lo, hi) = d
            .temperature_k
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &t| {
                (l.min(t), h.max(t))
            });
        match d.chamber_k {
            Some(_) if hi - lo >= MEASURED_SPREAD_K => Heat::Measured,
            Some(c) => Heat::Ambient(c),
            None if hi - lo >= MEASURED_SPREAD_K => Heat::Measured,
            None => Heat::Ambient(0.5 * (lo + hi)),
        }
    }
}

/// The file's temperature, K: its chamber's, else its rows' median.
pub fn file_temperature_k(d: &Discharge) -> f64 {
    if let Some(c) = d.chamber_k {
        return c;
    }
    let mut t = d.temperature_k.clone();
    t.sort_by(f64::total_cmp);
    t.get(t.len() / 2).copied().unwrap_or(298.15)
}

/// The rows a fit reads residuals at: every row within five of a change of current (a
/// pulse's edge and its first relaxation), thinned to `max` with evenly spaced rows added.
pub fn observed_rows(d: &Discharge, max: usize) -> Vec<usize> {
    let n = d.len();
    let scale = d
        .current_a
        .iter()
        .fold(0.0f64, |m, i| m.max(i.abs()))
        .max(1e-3);
    let mut near = vec![false; n];
    for k in 1..n {
        if (d.current_a[k] - d.current_a[k - 1]).abs() > 0.05 * scale {
            for flag in &mut near[k..(k + 5).min(n)] {
                *flag = true;
            }
            near[k - 1] = true;
        }
    }
    let events: Vec<usize> = (0..n).filter(|&k| near[k]).collect();
    let keep_events = (max * 2 / 3).max(1);
    let mut rows: Vec<usize> = if events.len() > keep_events {
        let stride = events.len() as f64 / keep_events as f64;
        (0..keep_events)
            .map(|j| events[(j as f64 * stride) as usize])
            .collect()
    } else {
        events
    };
    let fill = max.saturating_sub(rows.len()).max(1);
    let stride = (n as f64 / fill as f64).max(1.0);
    let mut x = 0.0;
    while (x as usize) < n {
        rows.push(x as usize);
        x += stride;
    }
    if n > 0 {
        rows.push(n - 1);
    }
    rows.sort_unstable();
    rows.dedup();
    rows
}

/// The plan of `d`, its charge after each gap from `charge_after_gaps` (one per gap),
/// residuals at `observe` (sorted rows).
pub fn plan(d: &Discharge, charge_after_gaps: Option<&[f64]>, observe: &[usize]) -> Plan {
    let heat = Heat::of(d);
    let mut charge = d.capacity_ah.clone();
    if let Some(after) = charge_after_gaps {
        // Each gap's charge replaces the count from there on, shifted by the same amount.
        for (g, (&start, &q)) in d.gaps.iter().zip(after).enumerate() {
            let end = d.gaps.get(g + 1).copied().unwrap_or(d.len());
            let shift = q - d.capacity_ah[start];
            for c in &mut charge[start..end] {
                *c += shift;
            }
        }
    }
    let mut steps: Vec<Step> = Vec::with_capacity(observe.len() * 2);
    let mut obs = observe.iter().peekable();
    let mut gaps = d.gaps.iter().peekable();
    for k in 0..d.len() {
        let watch = obs.peek() == Some(&&k);
        if watch {
            obs.next();
        }
        let gap = gaps.peek() == Some(&&k);
        if gap {
            gaps.next();
        }
        let dt = if k == 0 || gap {
            0.0
        } else {
            d.time_s[k] - d.time_s[k - 1]
        };
        let step = Step {
            dt_s: dt,
            current_a: d.current_a[k],
            temperature_k: d.temperature_k[k],
            charge_ah: if k == 0 { charge[0] } else { charge[k - 1] },
            rest: k == 0 || gap,
            observe: watch.then_some(k),
        };
        // Merge into the step before when nothing tells them apart: same current and
        // temperature, no residual read between, no restart.
        if let Some(last) = steps.last_mut()
            && !step.rest
            && last.observe.is_none()
            && !last.rest
            && (last.current_a - step.current_a).abs() <= 1e-3 + 0.002 * step.current_a.abs()
            && (last.temperature_k - step.temperature_k).abs() < 0.1
        {
            last.dt_s += step.dt_s;
            last.observe = step.observe;
            continue;
        }
        if gap {
            // The gap's first row sets the charge; it is read rested.
            steps.push(Step {
                charge_ah: charge[k],
                ..step
            });
        } else {
            steps.push(step);
        }
    }
    Plan {
        steps,
        heat,
        charge_ah: charge,
    }
}

/// The model's voltage at each observed row of the plan, in order, and every edge held.
pub fn run<S: Scalar>(p: &EcmParams<S>, plan: &Plan) -> (Vec<(usize, f64)>, Held, EcmState<S>) {
    run_scaled(p, plan, 1.0)
}

/// [`run`] with the log's charge count scaled by `charge_scale`: a fit's allowance for a
/// log of the same cell tested at another age (labs run their tests over months).
pub fn run_scaled<S: Scalar>(
    p: &EcmParams<S>,
    plan: &Plan,
    charge_scale: f64,
) -> (Vec<(usize, f64)>, Held, EcmState<S>) {
    let mut out = Vec::new();
    let mut state = EcmState::<S>::rested(0.0);
    let mut held = Held::NONE;
    for s in &plan.steps {
        let ambient = match plan.heat {
            Heat::Measured => s.temperature_k,
            Heat::Ambient(t) => t,
        };
        if s.rest {
            let temperature = state.temperature_k;
            state = EcmState::rested(s.charge_ah * charge_scale);
            // A measured log restarts the thermal state where it was measured; an
            // ambient one where it was.
            state.temperature_k = match plan.heat {
                Heat::Measured => S::of(s.temperature_k),
                Heat::Ambient(_) if temperature > S::ZERO => temperature,
                Heat::Ambient(t) => S::of(t),
            };
        } else {
            state.charge_used_ah = s.charge_ah * charge_scale;
        }
        if plan.heat == Heat::Measured {
            state.temperature_k = S::of(s.temperature_k);
        }
        let i = S::of(s.current_a);
        if s.dt_s > 0.0 {
            p.step(&mut state, i, S::of(ambient), S::of(s.dt_s));
        }
        if let Some(row) = s.observe {
            state.charge_used_ah = plan.charge_ah[row] * charge_scale;
            let (v, h) = p.terminal_v(&state, i, S::of(ambient));
            held = held.with(h);
            out.push((row, v.to_f64()));
        }
    }
    (out, held, state)
}

/// How a prediction fares on one log.
#[derive(Debug, Clone, Serialize)]
pub struct Score {
    pub path: String,
    pub temperature_c: f64,
    pub points: usize,
    pub rms_mv: f64,
    pub max_mv: f64,
    /// RMS over the samples in the last tenth of the charge the log delivers, mV.
    pub last_tenth_rms_mv: f64,
    /// The charge the log delivered to its end, A·h, and the model's charge to its
    /// cutoff on the same load, when the log ends at its cutoff.
    pub charge_to_cutoff: Option<ChargeToCutoff>,
    /// Edges of the tables the prediction was held at (a [`Held`] mask).
    pub held: u8,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct ChargeToCutoff {
    pub measured_ah: f64,
    pub model_ah: f64,
    /// (model − measured) / the cell's capacity, %.
    pub error_percent: f64,
}

/// The lowest voltage a log shows under load (above 50 mA), V.
fn lowest_loaded_v(d: &Discharge) -> f64 {
    d.voltage_v
        .iter()
        .zip(&d.current_a)
        .filter(|(_, i)| **i > 0.05)
        .map(|(v, _)| *v)
        .fold(f64::INFINITY, f64::min)
}

/// A log ends at its cutoff when its lowest loaded voltage comes within this of it, V.
pub const REACHES_CUTOFF_V: f64 = 0.12;

/// The model's voltage at every row of `d` (None before the first), and the plan used.
pub fn predict<S: Scalar>(
    p: &EcmParams<S>,
    d: &Discharge,
    after_gaps: Option<&[f64]>,
) -> (Vec<Option<f64>>, Held, Plan) {
    predict_scaled(p, d, after_gaps, 1.0)
}

/// [`predict`] with the log's charge count scaled (see [`run_scaled`]).
pub fn predict_scaled<S: Scalar>(
    p: &EcmParams<S>,
    d: &Discharge,
    after_gaps: Option<&[f64]>,
    charge_scale: f64,
) -> (Vec<Option<f64>>, Held, Plan) {
    let all: Vec<usize> = (0..d.len()).collect();
    let plan = plan(d, after_gaps, &all);
    let (v, held, _) = run_scaled(p, &plan, charge_scale);
    let mut out = vec![None; d.len()];
    for (row, v) in v {
        out[row] = Some(v);
    }
    (out, held, plan)
}

/// Scores a prediction of `d` by the cell `p` of capacity `capacity_ah` (for the charge
/// error's percentage).
pub fn score<S: Scalar>(
    p: &EcmParams<S>,
    d: &Discharge,
    after_gaps: Option<&[f64]>,
    capacity_ah: f64,
) -> Score {
    score_scaled(p, d, after_gaps, capacity_ah, 1.0)
}

/// [`score`] of a log whose charge count the fit scaled (the slow discharge's).
pub fn score_scaled<S: Scalar>(
    p: &EcmParams<S>,
    d: &Discharge,
    after_gaps: Option<&[f64]>,
    capacity_ah: f64,
    charge_scale: f64,
) -> Score {
    // One replay for the voltages and the charge to cutoff alike, at the log's scale.
    let all_rows: Vec<usize> = (0..d.len()).collect();
    let plan = plan(d, after_gaps, &all_rows);
    let (replayed, held, end) = run_scaled(p, &plan, charge_scale);
    let mut model = vec![None; d.len()];
    for &(row, v) in &replayed {
        model[row] = Some(v);
    }
    let q_end = plan.charge_ah.iter().copied().fold(0.0, f64::max);
    let mut all = (0.0, 0usize, 0.0f64);
    let mut tail = (0.0, 0usize);
    for (k, m) in model.iter().enumerate() {
        let Some(m) = m else { continue };
        let e = (m - d.voltage_v[k]) * 1000.0;
        all.0 += e * e;
        all.1 += 1;
        all.2 = all.2.max(e.abs());
        if plan.charge_ah[k] >= 0.9 * q_end {
            tail.0 += e * e;
            tail.1 += 1;
        }
    }
    let cutoff = p.cutoff_v.to_f64();
    let lowest_loaded = lowest_loaded_v(d);
    let charge_to_cutoff = (lowest_loaded < cutoff + REACHES_CUTOFF_V).then(|| {
        let model_ah =
            charge_at_model_cutoff(p, d, &plan, &replayed, &end, charge_scale).unwrap_or(q_end);
        ChargeToCutoff {
            measured_ah: q_end,
            model_ah,
            error_percent: 100.0 * (model_ah - q_end) / capacity_ah,
        }
    });
    Score {
        path: d.path.display().to_string(),
        temperature_c: file_temperature_k(d) - 273.15,
        points: all.1,
        rms_mv: (all.0 / all.1.max(1) as f64).sqrt(),
        max_mv: all.2,
        last_tenth_rms_mv: (tail.0 / tail.1.max(1) as f64).sqrt(),
        charge_to_cutoff,
        held: held.0,
    }
}

/// The charge at which the model, replaying the log's load, first comes down to the
/// voltage the log ended at under load (its lowest loaded voltage, or the cutoff if that
/// is higher: a 1 Hz average of a test stopped at 2.5 V reads a little above it), going on
/// at the log's last loaded current past its end if it has not by then, A·h.
fn charge_at_model_cutoff<S: Scalar>(
    p: &EcmParams<S>,
    d: &Discharge,
    plan: &Plan,
    replayed: &[(usize, f64)],
    end: &EcmState<S>,
    charge_scale: f64,
) -> Option<f64> {
    let lowest_loaded = lowest_loaded_v(d);
    let level = lowest_loaded.max(p.cutoff_v.to_f64());
    let mut prev: Option<(f64, f64)> = None;
    for &(row, m) in replayed {
        let q = plan.charge_ah[row];
        if d.current_a[row] > 0.05 && m <= level {
            // Between the last loaded row above the level and this one, linearly.
            return Some(match prev {
                Some((q0, v0)) if v0 > m => q0 + (q - q0) * (v0 - level) / (v0 - m),
                _ => q,
            });
        }
        if d.current_a[row] > 0.05 {
            prev = Some((q, m));
        }
    }
    let last = d.current_a.iter().rev().find(|i| **i > 0.05).copied()?;
    let ambient = S::of(match plan.heat {
        Heat::Measured => d.temperature_k.last().copied().unwrap_or(298.15),
        Heat::Ambient(t) => t,
    });
    let to = EcmParams {
        cutoff_v: S::of(level),
        ..*p
    };
    let r = to.to_cutoff(end, S::of(last), ambient).ok()?;
    // Back in the log's own count (the replay's charge is the scaled one).
    Some((end.charge_used_ah + r.charge_ah) / charge_scale)
}
