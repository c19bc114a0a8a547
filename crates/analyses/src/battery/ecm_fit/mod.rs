//! Fitting the tabulated equivalent-circuit cell ([`EcmParams`]) to the tests labs run:
//! a slow (C/20) discharge or OCV test, HPPC pulses, constant-current discharges at several
//! rates and temperatures, drive cycles — all files at once.
//!
//! Every table value is a parameter of one least-squares fit that replays each log through
//! the core's own cell (exact branch steps, the log's own current, time and temperature):
//! - the temperature axis is the logs' temperatures (a chamber's, else the rows' median),
//!   clustered within [`SAME_TEMPERATURE_K`]; the state-of-charge axis is [`SOC_NODES`],
//!   dense towards empty, where the cutoff is decided;
//! - the OCV at the reference temperature (the slow discharge's, else the warmest) is
//!   parameterised by its increments from the cutoff at state of charge 0 (empty is the
//!   rested cell at its cutoff), so it rises with the charge; at the others it is that
//!   row plus a smooth offset;
//! - resistances and time constants are fitted in `ln`; time constants per temperature
//!   (they vary little with the charge);
//! - each temperature's accessible capacity (where its resistance tables reach empty; the
//!   OCV stays on the charge over the rated capacity) is fitted too, loosely tied to the
//!   reference's ([`CAPACITY_T_SIGMA`]), never more when colder and smooth in `1/T`;
//! - regularisation: second differences along the charge and along `1/T` are residuals
//!   too, so sparse data cannot make a table wiggle, and each value has a weak prior (the
//!   documented [`PRIOR_R0_V_PER_C`], [`PRIOR_TAU_S`], [`PRIOR_ACTIVATION_K`]) that holds
//!   what no data reach;
//! - an HPPC log whose time jumps over the discharges between its pulse sets (as labs
//!   publish it) has its charge after each gap resynchronised from the rested voltage
//!   there, through the slow discharge's OCV, unless the file gives it
//!   (`capacity_after_gaps_ah`);
//! - a log whose temperature column does not move is a chamber's: the cell's temperature
//!   is then a state heated by its losses, and its heat capacity and thermal resistance
//!   are fitted beside the tables.

mod lm;
pub mod replay;

use replay::{Heat, Plan, Score, file_temperature_k, observed_rows, plan, run_scaled};
use serde::Serialize;
use tailless_core::battery::EcmParams;
use tailless_core::battery::ecm::{ECM_SOC_POINTS, ECM_TEMPERATURES, EcmTable};
use tailless_formats::discharge::Discharge;

/// The state-of-charge points of a fitted table, fraction.
pub const SOC_NODES: [f64; ECM_SOC_POINTS] = [
    0.0, 0.03, 0.06, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.65, 0.8, 1.0,
];
/// Logs within this of each other (K) share a temperature of the tables.
pub const SAME_TEMPERATURE_K: f64 = 4.0;
/// The series resistance's prior: this voltage (V) at a 1C current.
pub const PRIOR_R0_V_PER_C: f64 = 0.08;
/// The branches' resistances' prior, fraction of R0's.
pub const PRIOR_BRANCH_OF_R0: f64 = 0.5;
/// The branches' time constants' priors, s: one branch, then a fast and a slow one.
pub const PRIOR_TAU_S: [f64; 3] = [60.0, 15.0, 600.0];
/// `E/R` of the resistances when the logs are at one temperature, K (about 25 kJ/mol,
/// the middle of what Li-ion cells' series resistances show).
pub const PRIOR_ACTIVATION_K: f64 = 3000.0;
/// The heat capacity's prior, J/K per A·h of capacity (an 18650's 45 J/K at 3 A·h), and
/// the thermal resistance's, K/W.
pub const PRIOR_HEAT_J_PER_K_PER_AH: f64 = 15.0;
pub const PRIOR_THERMAL_K_PER_W: f64 = 12.0;
/// Without current steps, the `ln` change of a resistance across the whole charge that
/// counts as one sigma (a random walk over the charge nodes).
pub const FLAT_SLOPE: f64 = 0.3;
/// The `ln` change across the whole charge of a resistance's ratio between two
/// temperatures that counts as one sigma.
pub const RATIO_SLOPE: f64 = 0.5;
/// How far a temperature's accessible capacity may sit from the reference's (`ln`, one
/// sigma): loosely tied, as cold cells reach 10–30 % less of their charge.
pub const CAPACITY_T_SIGMA: f64 = 0.2;
/// A colder temperature's accessible capacity above a warmer one's, `ln`, that counts as
/// one sigma: nearly a constraint (a colder cell never reaches more of its charge).
pub const CAPACITY_MONOTONE_SIGMA: f64 = 0.003;
/// A middle temperature's accessible capacity off the line in `1/T` through its
/// neighbours, `ln`, one sigma.
pub const CAPACITY_SMOOTH_SIGMA: f64 = 0.05;
/// How far (`ln`) a resistance row may sit off its table's Arrhenius law, one sigma.
pub const ARRHENIUS_SIGMA: f64 = 0.15;
/// What one log's residuals count as against the priors: this many independent points.
/// Its samples are hundreds, but their errors run together along a smooth discharge; counted
/// as independent they would outvote every prior and the tables would fit each log's
/// quirks (and read nonsense between them).
pub const EFFECTIVE_POINTS: f64 = 60.0;
/// Voltage noise the residuals are scaled by, V.
pub const SIGMA_V: f64 = 0.005;
/// How far the slow discharge's charge count may scale from the tables' (`ln`, one
/// sigma).
pub const SLOW_SCALE_SIGMA: f64 = 0.05;
/// Residuals read per log.
const OBSERVED_PER_FILE: usize = 700;
/// A log at most this C-rate (mean loaded current over capacity, 1/h) is a slow
/// discharge: its voltage is the OCV but for a few millivolts.
pub const SLOW_C_RATE: f64 = 0.1;

#[derive(Debug, Clone, Default)]
pub struct EcmFitOptions {
    /// Nominal capacity, A·h: what "1C" means; the largest charge a log delivers when
    /// absent.
    pub nominal_capacity_ah: Option<f64>,
    pub cutoff_v: Option<f64>,
    /// RC branches, 1 or 2.
    pub branches: usize,
    /// Iterations of the fit at most.
    pub max_iterations: usize,
}

/// How far data reached one table.
#[derive(Debug, Clone, Serialize)]
pub struct TableReport {
    pub table: &'static str,
    /// RMS voltage residual of the rows that inform it, mV.
    pub residual_mv: f64,
    /// Cells (temperature °C, state of charge) no data reached: held by their neighbours
    /// and the prior.
    pub unreached: Vec<(f64, f64)>,
}

#[derive(Debug, Clone, Serialize)]
pub struct EcmFitReport {
    pub params: EcmParams<f64>,
    pub files: Vec<Score>,
    pub tables: Vec<TableReport>,
    pub notes: Vec<String>,
    pub iterations: usize,
    pub evaluations: usize,
    pub converged: bool,
    /// Each log's charge after its gaps as the fit took it, A·h (resynchronised or given).
    #[serde(skip)]
    pub charge_after_gaps: Vec<Option<Vec<f64>>>,
    /// Each log's charge scale the fit allowed it (1: the tables' own cell).
    pub charge_scales: Vec<f64>,
}

/// Where each parameter sits in θ.
#[derive(Debug, Clone)]
struct Layout {
    temps: Vec<f64>,
    reference: usize,
    branches: usize,
    thermal: bool,
    butler_volmer: bool,
    cutoff_v: f64,
    /// The log whose charge count is scaled (the slow discharge).
    scaled: Option<usize>,
}

const OFFSET_KNOTS: [f64; 4] = [0.0, 0.2, 0.5, 1.0];

impl Layout {
    fn nt(&self) -> usize {
        self.temps.len()
    }

    /// A middle temperature node `t`'s place between its neighbours, in `1/T` (0 at the
    /// colder, 1 at the warmer): where the line through them is read for the smoothness
    /// priors.
    fn inner_weight(&self, t: usize) -> f64 {
        let x = |k: usize| 1.0 / self.temps[k];
        (x(t - 1) - x(t)) / (x(t - 1) - x(t + 1))
    }
    // θ: [ocv0, ln Δocv (11)], [offsets (nt−1)·4], [ln R0 nt·12], [ln R1 nt·12],
    // [ln τ1 nt], ([ln R2 nt·12], [ln τ2 nt]), [ln Q nt], (ln I*), (ln C, ln Rth).
    fn ocv(&self) -> usize {
        0
    }
    fn offsets(&self) -> usize {
        ECM_SOC_POINTS
    }
    fn r0(&self) -> usize {
        self.offsets() + (self.nt() - 1) * OFFSET_KNOTS.len()
    }
    fn branch(&self, k: usize) -> usize {
        self.r0() + self.nt() * ECM_SOC_POINTS + k * (self.nt() * ECM_SOC_POINTS + self.nt())
    }
    fn capacity(&self) -> usize {
        self.branch(self.branches)
    }
    fn bv(&self) -> usize {
        self.capacity() + self.nt()
    }
    fn heat(&self) -> usize {
        self.bv() + usize::from(self.butler_volmer)
    }
    /// The slow discharge's charge scale (`ln`), when there is one beside other logs.
    fn scale(&self) -> usize {
        self.heat() + if self.thermal { 2 } else { 0 }
    }
    /// `ln E/R` of each resistance table (R0, then the branches), with two temperatures
    /// or more.
    fn arrhenius(&self) -> usize {
        self.scale() + usize::from(self.scaled.is_some())
    }
    fn arrhenius_count(&self) -> usize {
        if self.nt() >= 2 { 1 + self.branches } else { 0 }
    }
    fn len(&self) -> usize {
        self.arrhenius() + self.arrhenius_count()
    }

    /// The temperature node a parameter belongs to, None for those of every node.
    fn node_of(&self, p: usize) -> Option<usize> {
        let nt = self.nt();
        if p < self.offsets() {
            return None;
        }
        if p < self.r0() {
            // Offsets of the nodes other than the reference.
            let j = (p - self.offsets()) / OFFSET_KNOTS.len();
            return Some(if j >= self.reference { j + 1 } else { j });
        }
        for k in 0..self.branches + 1 {
            let (start, rows) = if k == 0 {
                (self.r0(), nt * ECM_SOC_POINTS)
            } else {
                (self.branch(k - 1), nt * ECM_SOC_POINTS)
            };
            if p >= start && p < start + rows {
                return Some((p - start) / ECM_SOC_POINTS);
            }
            if k > 0 && p >= start + rows && p < start + rows + nt {
                return Some(p - start - rows);
            }
        }
        if p >= self.capacity() && p < self.bv() {
            return Some(p - self.capacity());
        }
        None
    }

    fn params(&self, th: &[f64]) -> EcmParams<f64> {
        let nt = self.nt();
        let zero: EcmTable<f64> = [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES];
        let mut ocv_ref = [0.0; ECM_SOC_POINTS];
        // State of charge 0 is the rested cell at its cutoff: the OCV's first point is
        // the cutoff, and the capacity the charge from full to there.
        let mut v = self.cutoff_v;
        for (j, o) in ocv_ref.iter_mut().enumerate() {
            if j > 0 {
                v += th[self.ocv() + j].exp();
            }
            *o = v;
        }
        let mut ocv = zero;
        let mut r0 = zero;
        let mut rb = [zero; 2];
        let mut tau = [zero; 2];
        let mut capacity = [1.0; ECM_TEMPERATURES];
        for t in 0..nt {
            let off = if t == self.reference {
                [0.0; 4]
            } else {
                let j = if t > self.reference { t - 1 } else { t };
                let s = self.offsets() + j * OFFSET_KNOTS.len();
                // Empty is the cutoff at every temperature too.
                [0.0, th[s + 1], th[s + 2], th[s + 3]]
            };
            // Every value inside the range a cell accepts, whatever the solver tries: a fit
            // never ends on a cell the core refuses.
            for (j, &z) in SOC_NODES.iter().enumerate() {
                ocv[t][j] = (ocv_ref[j] + hat_interp(&OFFSET_KNOTS, &off, z)).clamp(0.6, 4.9);
                r0[t][j] = th[self.r0() + t * ECM_SOC_POINTS + j]
                    .exp()
                    .clamp(2e-6, 9.0);
            }
            for k in 0..self.branches {
                let s = self.branch(k);
                for j in 0..ECM_SOC_POINTS {
                    rb[k][t][j] = th[s + t * ECM_SOC_POINTS + j].exp().clamp(0.0, 9.0);
                    tau[k][t][j] = th[s + nt * ECM_SOC_POINTS + t].exp().clamp(0.05, 80_000.0);
                }
            }
            capacity[t] = th[self.capacity() + t].exp().clamp(1e-3, 900.0);
            // The OCV strictly rising along the charge at every temperature.
            for j in 1..ECM_SOC_POINTS {
                ocv[t][j] = ocv[t][j].max(ocv[t][j - 1] + 1e-4);
            }
        }
        let mut temperature_k = [0.0; ECM_TEMPERATURES];
        temperature_k[..nt].copy_from_slice(&self.temps);
        // Beyond the logs' temperatures the resistances go on along the law of the
        // coldest two: a cell's ln R steepens against 1/T as it gets colder (the
        // electrolyte's conductivity is not one Arrhenius law), so the coldest interval is
        // the best guess for colder still. The total resistance's slope, its median over
        // the charge.
        let activation_k = if nt >= 2 {
            let (a, b) = (self.temps[0], self.temps[1]);
            let total = |t: usize, j: usize| r0[t][j] + rb[0][t][j] + rb[1][t][j];
            let mut slopes: Vec<f64> = (0..ECM_SOC_POINTS)
                .map(|j| (total(0, j) / total(1, j)).ln() / (1.0 / a - 1.0 / b))
                .collect();
            slopes.sort_by(f64::total_cmp);
            slopes[ECM_SOC_POINTS / 2].clamp(0.0, 2e4)
        } else {
            PRIOR_ACTIVATION_K
        };
        let (heat_c, heat_r) = if self.thermal {
            (
                th[self.heat()].exp().clamp(0.1, 1900.0),
                th[self.heat() + 1].exp().clamp(0.01, 900.0),
            )
        } else {
            (0.0, 0.0)
        };
        EcmParams {
            cutoff_v: self.cutoff_v,
            soc: SOC_NODES,
            soc_points: ECM_SOC_POINTS as u8,
            temperature_k,
            temperature_points: nt as u8,
            ocv_v: ocv,
            r0_ohm: r0,
            r1_ohm: rb[0],
            tau1_s: tau[0],
            r2_ohm: rb[1],
            tau2_s: tau[1],
            capacity_ah: capacity,
            activation_k,
            r0_current_a: if self.butler_volmer {
                th[self.bv()].exp().clamp(1e-3, 9e3)
            } else {
                0.0
            },
            hysteresis_v: 0.0,
            hysteresis_per_ah: 0.0,
            heat_capacity_j_per_k: heat_c,
            thermal_resistance_k_per_w: heat_r,
        }
    }
}

/// Piecewise-linear interpolation of `ys` over `xs` at `x` (held outside).
fn hat_interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if x <= xs[0] {
        return ys[0];
    }
    for k in 1..n {
        if x <= xs[k] {
            let w = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
            return ys[k - 1] + (ys[k] - ys[k - 1]) * w;
        }
    }
    ys[n - 1]
}

/// Clusters the logs' temperatures (K) into at most [`ECM_TEMPERATURES`] table points.
fn temperature_nodes(files: &[Discharge]) -> anyhow::Result<Vec<f64>> {
    let mut t: Vec<f64> = files.iter().map(file_temperature_k).collect();
    t.sort_by(f64::total_cmp);
    let mut nodes: Vec<Vec<f64>> = vec![];
    for x in t {
        match nodes.last_mut() {
            Some(c) if x - c[0] <= SAME_TEMPERATURE_K => c.push(x),
            _ => nodes.push(vec![x]),
        }
    }
    let nodes: Vec<f64> = nodes
        .iter()
        .map(|c| (c.iter().sum::<f64>() / c.len() as f64 * 10.0).round() / 10.0)
        .collect();
    if nodes.len() > ECM_TEMPERATURES {
        anyhow::bail!(
            "the logs are at {} temperatures ({}); a cell's tables hold at most {ECM_TEMPERATURES}: fit on fewer",
            nodes.len(),
            nodes
                .iter()
                .map(|t| format!("{:.1} °C", t - 273.15))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(nodes)
}

fn mean_loaded_current(d: &Discharge) -> f64 {
    let loaded: Vec<f64> = d.current_a.iter().copied().filter(|i| *i > 0.01).collect();
    loaded.iter().sum::<f64>() / loaded.len().max(1) as f64
}

/// The voltage of a slow discharge at charge used `q` (A·h), linearly between rows.
fn along(d: &Discharge, q: f64) -> f64 {
    let qs = &d.capacity_ah;
    let n = qs.len();
    if n == 0 {
        return 3.7;
    }
    if q <= qs[0] {
        return d.voltage_v[0];
    }
    for k in 1..n {
        if q <= qs[k] && qs[k] > qs[k - 1] {
            let w = (q - qs[k - 1]) / (qs[k] - qs[k - 1]);
            return d.voltage_v[k - 1] + (d.voltage_v[k] - d.voltage_v[k - 1]) * w;
        }
    }
    d.voltage_v[n - 1]
}

/// Charge used (A·h) at which an OCV curve `ocv(q)` reads `v`, by bisection on
/// `[0, q_max]`; the curve falls with the charge.
fn invert(ocv: impl Fn(f64) -> f64, v: f64, q_max: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, q_max);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if ocv(mid) > v {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

struct FitProblem<'a> {
    layout: Layout,
    plans: Vec<Plan>,
    files: &'a [Discharge],
    /// Observed rows' measured voltages and weights, per file.
    weights: Vec<f64>,
    /// Per file, the temperature nodes its rows can read.
    nodes: Vec<Vec<usize>>,
    theta0: Vec<f64>,
    prior_sigma: Vec<f64>,
    /// Whether any log steps its current.
    steps: bool,
    /// The OCV of the full cell, V, when a log at the reference temperature starts rested.
    full_ocv_v: Option<f64>,
}

impl FitProblem<'_> {
    fn priors(&self, th: &[f64]) -> Vec<f64> {
        let l = &self.layout;
        let nt = l.nt();
        let mut r: Vec<f64> = th
            .iter()
            .zip(&self.theta0)
            .zip(&self.prior_sigma)
            .filter(|(_, s)| s.is_finite())
            .map(|((t, t0), s)| (t - t0) / s)
            .collect();
        // Smoothness along the charge of each ln-resistance row: second differences over
        // the node spacing, 0.15 in ln per 0.1 of charge squared.
        let smooth = |start: usize, sigma: f64, r: &mut Vec<f64>| {
            for t in 0..nt {
                let row = &th[start + t * ECM_SOC_POINTS..start + (t + 1) * ECM_SOC_POINTS];
                for j in 1..ECM_SOC_POINTS - 1 {
                    let (h0, h1) = (
                        SOC_NODES[j] - SOC_NODES[j - 1],
                        SOC_NODES[j + 1] - SOC_NODES[j],
                    );
                    let d2 =
                        ((row[j + 1] - row[j]) / h1 - (row[j] - row[j - 1]) / h0) * 0.5 * (h0 + h1);
                    r.push(d2 / sigma);
                }
            }
            // Along 1/T: the middle temperatures on the Arrhenius line through their
            // neighbours, loosely.
            for t in 1..nt.saturating_sub(1) {
                let w = l.inner_weight(t);
                for j in 0..ECM_SOC_POINTS {
                    let at = |k: usize| th[start + k * ECM_SOC_POINTS + j];
                    r.push((at(t) - (at(t - 1) + (at(t + 1) - at(t - 1)) * w)) / (3.0 * sigma));
                }
            }
        };
        // Each temperature's row against the reference's: their ratio smooth and nearly
        // flat in the charge, so where a colder log never reached (a test stopped at 80 %
        // depth of discharge) the row follows the reference's shape, not the prior's.
        let ratio = |start: usize, r: &mut Vec<f64>| {
            for t in (0..nt).filter(|&t| t != l.reference) {
                let d = |j: usize| {
                    th[start + t * ECM_SOC_POINTS + j]
                        - th[start + l.reference * ECM_SOC_POINTS + j]
                };
                for j in 1..ECM_SOC_POINTS {
                    let dz = SOC_NODES[j] - SOC_NODES[j - 1];
                    r.push((d(j) - d(j - 1)) / (RATIO_SLOPE * dz.sqrt()));
                }
            }
        };
        ratio(l.r0(), &mut r);
        for k in 0..l.branches {
            ratio(l.branch(k), &mut r);
        }
        // Each resistance table on an Arrhenius law through its reference row, E/R its
        // own (fitted), a row off it by ARRHENIUS_SIGMA in ln costing one sigma: across
        // temperatures a table is one law and small departures, so a temperature between
        // or beyond the logs' reads what the law says.
        if l.arrhenius_count() > 0 {
            let x_ref = 1.0 / l.temps[l.reference];
            for (k, start) in core::iter::once(l.r0())
                .chain((0..l.branches).map(|k| l.branch(k)))
                .enumerate()
            {
                let e = th[l.arrhenius() + k].exp();
                for t in (0..nt).filter(|&t| t != l.reference) {
                    let shift = e * (1.0 / l.temps[t] - x_ref);
                    for j in 0..ECM_SOC_POINTS {
                        let d = th[start + t * ECM_SOC_POINTS + j]
                            - th[start + l.reference * ECM_SOC_POINTS + j];
                        r.push((d - shift) / ARRHENIUS_SIGMA);
                    }
                }
            }
        }
        smooth(l.r0(), 0.15, &mut r);
        for k in 0..l.branches {
            smooth(l.branch(k), 0.3, &mut r);
        }
        if !self.steps {
            // Constant currents alone cannot tell a resistance rising towards empty from
            // an OCV falling there (both lower the voltage alike at one current): the
            // resistances are then held nearly flat in the charge, and the OCV takes the
            // shape. A ln-slope of FLAT_SLOPE over the whole charge is one sigma.
            for start in core::iter::once(l.r0()).chain((0..l.branches).map(|k| l.branch(k))) {
                for t in 0..nt {
                    let row = &th[start + t * ECM_SOC_POINTS..start + (t + 1) * ECM_SOC_POINTS];
                    for j in 1..ECM_SOC_POINTS {
                        let dz = SOC_NODES[j] - SOC_NODES[j - 1];
                        r.push((row[j] - row[j - 1]) / (FLAT_SLOPE * dz.sqrt()));
                    }
                }
            }
        }
        // The accessible capacities: near the reference's, never more when colder, and
        // smooth in 1/T, so that where one table's knee sits the next temperature's follows.
        let lnq = |t: usize| th[l.capacity() + t];
        for t in (0..nt).filter(|&t| t != l.reference) {
            r.push((lnq(t) - lnq(l.reference)) / CAPACITY_T_SIGMA);
        }
        for t in 1..nt {
            r.push((lnq(t - 1) - lnq(t)).max(0.0) / CAPACITY_MONOTONE_SIGMA);
        }
        for t in 1..nt.saturating_sub(1) {
            let w = l.inner_weight(t);
            r.push((lnq(t) - (lnq(t - 1) + (lnq(t + 1) - lnq(t - 1)) * w)) / CAPACITY_SMOOTH_SIGMA);
        }
        if let Some(v) = self.full_ocv_v {
            // A log that starts rested reads the full cell's OCV.
            let top: f64 = th[1..ECM_SOC_POINTS].iter().map(|x| x.exp()).sum::<f64>() + l.cutoff_v;
            r.push((top - v) / 0.005);
        }
        // The OCV's increments along the charge: smooth in ln but free to steepen near empty.
        for j in 2..ECM_SOC_POINTS {
            r.push((th[j] - th[j - 1]) / 1.5);
        }
        r
    }

    fn file_residuals(&self, f: usize, th: &[f64]) -> Vec<f64> {
        let p = self.layout.params(th);
        let scale = if self.layout.scaled == Some(f) {
            th[self.layout.scale()].exp()
        } else {
            1.0
        };
        let (v, _, _) = run_scaled(&p, &self.plans[f], scale);
        let d = &self.files[f];
        let w = self.weights[f] / SIGMA_V;
        v.into_iter()
            .map(|(row, m)| {
                let e = (m - d.voltage_v[row]) * w;
                if e.is_finite() { e } else { 1e3 }
            })
            .collect()
    }
}

impl lm::Problem for FitProblem<'_> {
    fn blocks(&self) -> usize {
        self.files.len() + 1
    }

    fn block(&self, b: usize, theta: &[f64]) -> Vec<f64> {
        if b == self.files.len() {
            self.priors(theta)
        } else {
            self.file_residuals(b, theta)
        }
    }

    fn touches(&self, p: usize) -> Vec<usize> {
        if let Some(f) = self.layout.scaled
            && p == self.layout.scale()
        {
            return vec![f, self.files.len()];
        }
        let mut out: Vec<usize> = match self.layout.node_of(p) {
            None => (0..self.files.len()).collect(),
            Some(t) => (0..self.files.len())
                .filter(|&f| self.nodes[f].contains(&t))
                .collect(),
        };
        out.push(self.files.len());
        out
    }
}

/// The temperature nodes a log's rows read (with their neighbours' weights).
fn nodes_read(d: &Discharge, heat: Heat, temps: &[f64]) -> Vec<usize> {
    let (lo, hi) = match heat {
        Heat::Ambient(t) => (t, t + 40.0),
        Heat::Measured => d
            .temperature_k
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &t| {
                (l.min(t), h.max(t))
            }),
    };
    let n = temps.len();
    (0..n)
        .filter(|&t| {
            let below = if t == 0 {
                f64::NEG_INFINITY
            } else {
                temps[t - 1]
            };
            let above = if t + 1 == n {
                f64::INFINITY
            } else {
                temps[t + 1]
            };
            hi > below && lo < above
        })
        .collect()
}

/// Fits the cell's tables to `files`.
pub fn fit(files: &[Discharge], opts: &EcmFitOptions) -> anyhow::Result<EcmFitReport> {
    if files.is_empty() {
        anyhow::bail!("no discharge logs to fit");
    }
    let mut notes = vec![];
    let temps = temperature_nodes(files)?;
    let capacity = opts.nominal_capacity_ah.unwrap_or_else(|| {
        files
            .iter()
            .map(Discharge::total_capacity_ah)
            .fold(0.0, f64::max)
    });
    if capacity.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        anyhow::bail!("the logs deliver no charge: give --nominal-capacity");
    }
    let cutoff = opts.cutoff_v.unwrap_or_else(|| {
        let lowest = files
            .iter()
            .flat_map(|d| d.voltage_v.iter().copied())
            .fold(f64::INFINITY, f64::min);
        ((lowest - 0.005) * 100.0).floor() / 100.0
    });
    let slow = files
        .iter()
        .enumerate()
        .filter(|(_, d)| d.gaps.is_empty() && mean_loaded_current(d) <= SLOW_C_RATE * capacity)
        .min_by(|a, b| mean_loaded_current(a.1).total_cmp(&mean_loaded_current(b.1)));
    let reference_t = slow.map_or(*temps.last().unwrap_or(&298.15), |(_, d)| {
        file_temperature_k(d)
    });
    let reference = temps
        .iter()
        .enumerate()
        .min_by(|a, b| {
            (a.1 - reference_t)
                .abs()
                .total_cmp(&(b.1 - reference_t).abs())
        })
        .map_or(0, |(k, _)| k);
    let r0_prior = PRIOR_R0_V_PER_C / capacity;
    // The OCV's start: the slow discharge with its small drop put back, else the gentlest
    // log with the prior resistance's.
    let (q_ref, ocv_of): (f64, Box<dyn Fn(f64) -> f64>) = match slow {
        Some((_, d)) => {
            let i = mean_loaded_current(d);
            let q = d.total_capacity_ah();
            let dd = d.clone();
            notes.push(format!(
                "OCV from the slow discharge {} ({:.3} A, C/{:.0}), its {:.1} mV drop added back",
                d.path.display(),
                i,
                capacity / i,
                i * r0_prior * 1e3
            ));
            (q, Box::new(move |q: f64| along(&dd, q) + i * r0_prior))
        }
        None => {
            let (_, d) = files
                .iter()
                .enumerate()
                .min_by(|a, b| mean_loaded_current(a.1).total_cmp(&mean_loaded_current(b.1)))
                .ok_or_else(|| anyhow::anyhow!("no logs"))?;
            let i = mean_loaded_current(d);
            let q = d.total_capacity_ah().max(0.5 * capacity) * 1.02;
            let dd = d.clone();
            notes.push(format!(
                "no slow (≤ C/{:.0}) discharge: the OCV starts from {} with the prior resistance's drop ({:.1} mV) added back, and is fitted with everything else; OCV and R0 are then told apart only by the rests and the current steps",
                1.0 / SLOW_C_RATE,
                d.path.display(),
                i * r0_prior * 1e3
            ));
            (q, Box::new(move |q: f64| along(&dd, q) + i * r0_prior))
        }
    };
    // Charge after each gap: the file's, or from the rested voltage through the OCV.
    let mut charge_after_gaps: Vec<Option<Vec<f64>>> = vec![];
    for d in files {
        if d.gaps.is_empty() || d.gap_charge_given {
            charge_after_gaps.push(None);
            continue;
        }
        let after = gap_charges(d, 0.01 * capacity, |v| invert(&ocv_of, v, q_ref));
        notes.push(format!(
            "{}: {} gaps in time; the charge after each resynchronised from its rested voltage through the OCV ({})",
            d.path.display(),
            after.len(),
            after
                .iter()
                .map(|q| format!("{q:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        charge_after_gaps.push(Some(after));
    }
    let steps = has_current_steps(files);
    // Self-heating shows in the voltage only through the resistance's temperature
    // dependence, which logs at one temperature cannot give: there the cell is held at
    // the chamber's.
    let thermal = temps.len() >= 2
        && files
            .iter()
            .any(|d| matches!(Heat::of(d), Heat::Ambient(_)));
    // Pulses at three or more amplitudes tell a resistance falling with the current.
    let mut levels: Vec<i64> = files
        .iter()
        .flat_map(|d| d.current_a.iter().copied())
        .filter(|i| *i > 0.1 * capacity)
        .map(|i| (i.ln() / 0.3).round() as i64)
        .collect();
    levels.sort_unstable();
    levels.dedup();
    let butler_volmer = steps && levels.len() >= 5;
    let branches = opts.branches.clamp(1, 2);
    let layout = Layout {
        temps: temps.clone(),
        reference,
        branches,
        thermal,
        butler_volmer,
        cutoff_v: cutoff,
        scaled: slow.map(|(k, _)| k).filter(|_| files.len() > 1),
    };
    let n = layout.len();
    let mut th = vec![0.0; n];
    let mut sigma = vec![f64::INFINITY; n];
    // OCV increments from the starting curve.
    let ocv_nodes: Vec<f64> = SOC_NODES
        .iter()
        .map(|z| ocv_of((1.0 - z) * q_ref))
        .collect();
    th[0] = cutoff;
    sigma[0] = 1e-3;
    let mut last = cutoff;
    for j in 1..ECM_SOC_POINTS {
        let inc = (ocv_nodes[j] - last).max(2e-3);
        th[j] = inc.ln();
        last += inc;
    }
    for s in &mut sigma[layout.offsets()..layout.r0()] {
        *s = 0.015;
    }
    for t in 0..temps.len() {
        // Colder, higher: the prior follows PRIOR_ACTIVATION_K from the reference.
        let warm = (PRIOR_ACTIVATION_K * (1.0 / temps[t] - 1.0 / temps[reference])).exp();
        for j in 0..ECM_SOC_POINTS {
            th[layout.r0() + t * ECM_SOC_POINTS + j] = (r0_prior * warm).ln();
            sigma[layout.r0() + t * ECM_SOC_POINTS + j] = 1.5;
        }
        for k in 0..branches {
            let s = layout.branch(k);
            for j in 0..ECM_SOC_POINTS {
                th[s + t * ECM_SOC_POINTS + j] = (r0_prior * PRIOR_BRANCH_OF_R0 * warm).ln();
                sigma[s + t * ECM_SOC_POINTS + j] = if steps { 1.5 } else { 0.3 };
            }
            let tau = if branches == 1 {
                PRIOR_TAU_S[0]
            } else {
                PRIOR_TAU_S[1 + k]
            };
            th[s + temps.len() * ECM_SOC_POINTS + t] = tau.ln();
            sigma[s + temps.len() * ECM_SOC_POINTS + t] = if steps { 1.0 } else { 0.2 };
        }
        th[layout.capacity() + t] = q_ref.ln();
        // The other temperatures' accessible capacities are tied to the reference's in
        // the priors (loosely: a cold cell reaches less of its charge, and its resistance
        // knee comes sooner; its OCV stays on the charge).
        sigma[layout.capacity() + t] = if t == reference { 0.05 } else { f64::INFINITY };
    }
    for k in 0..layout.arrhenius_count() {
        th[layout.arrhenius() + k] = PRIOR_ACTIVATION_K.ln();
        sigma[layout.arrhenius() + k] = 0.7;
    }
    if butler_volmer {
        th[layout.bv()] = (3.0 * capacity).ln();
        sigma[layout.bv()] = 2.0;
    }
    if thermal {
        th[layout.heat()] = (PRIOR_HEAT_J_PER_K_PER_AH * capacity).ln();
        sigma[layout.heat()] = 0.5;
        th[layout.heat() + 1] = PRIOR_THERMAL_K_PER_W.ln();
        sigma[layout.heat() + 1] = 0.7;
    }
    if layout.scaled.is_some() {
        // The slow discharge gives the OCV's shape over the state of charge; it is often
        // run weeks from the other tests, on a cell aged by then (the Panasonic set's C/20
        // is two months after its drive cycles): its charge count may scale, and the
        // tables' capacity is the other logs'.
        sigma[layout.scale()] = SLOW_SCALE_SIGMA;
    }
    let observed: Vec<Vec<usize>> = files
        .iter()
        .map(|d| observed_rows(d, OBSERVED_PER_FILE))
        .collect();
    let plans: Vec<Plan> = files
        .iter()
        .zip(&observed)
        .zip(&charge_after_gaps)
        .map(|((d, o), g)| plan(d, g.as_deref(), o))
        .collect();
    let weights: Vec<f64> = observed
        .iter()
        .map(|o| (EFFECTIVE_POINTS / o.len().max(1) as f64).sqrt())
        .collect();
    let nodes: Vec<Vec<usize>> = files
        .iter()
        .zip(&plans)
        .map(|(d, p)| nodes_read(d, p.heat, &temps))
        .collect();
    let problem = FitProblem {
        layout: layout.clone(),
        plans,
        files,
        weights,
        nodes,
        theta0: th.clone(),
        prior_sigma: sigma,
        steps,
        full_ocv_v: files
            .iter()
            .filter(|d| (file_temperature_k(d) - temps[reference]).abs() <= SAME_TEMPERATURE_K)
            .filter(|d| d.current_a.first().is_some_and(|i| i.abs() < 1e-3))
            .filter_map(|d| d.voltage_v.first().copied())
            .reduce(f64::max),
    };
    let max_iter = if opts.max_iterations == 0 {
        40
    } else {
        opts.max_iterations
    };
    let sol = lm::solve(&problem, th, max_iter);
    let params = layout.params(&sol.theta);
    if temps.len() < 2 {
        notes.push(format!(
            "one temperature ({:.1} °C): the tables have one row, and a reading at another temperature carries the resistances along the Arrhenius law with the prior activation_k = {PRIOR_ACTIVATION_K} K, flagged",
            temps[0] - 273.15
        ));
    }
    if !steps {
        notes.push(format!(
            "no current steps in any log: the RC branches are held near their priors ({:.0} % of R0, τ {} s)",
            PRIOR_BRANCH_OF_R0 * 100.0,
            if branches == 1 { format!("{}", PRIOR_TAU_S[0]) } else { format!("{} and {}", PRIOR_TAU_S[1], PRIOR_TAU_S[2]) }
        ));
    }
    if butler_volmer {
        notes.push(format!(
            "pulses at {} current levels: R0 falls with the current, r0_current_a = {:.2} A",
            levels.len(),
            params.r0_current_a
        ));
    }
    if thermal {
        notes.push(format!(
            "logs without a measured cell temperature: the cell heats itself from the chamber's, heat capacity {:.1} J/K, thermal resistance {:.2} K/W fitted",
            params.heat_capacity_j_per_k, params.thermal_resistance_k_per_w
        ));
    }
    if !sol.converged {
        notes.push(format!(
            "the fit stopped after {} iterations before converging",
            sol.iterations
        ));
    }
    let charge_scales: Vec<f64> = (0..files.len())
        .map(|f| {
            if layout.scaled == Some(f) {
                sol.theta[layout.scale()].exp()
            } else {
                1.0
            }
        })
        .collect();
    if let Some(f) = layout.scaled {
        notes.push(format!(
            "{}: the slow discharge's charge count scaled by {:.4} to the other logs' cell (its OCV shape kept, its capacity theirs)",
            files[f].path.display(),
            charge_scales[f]
        ));
    }
    let scores: Vec<Score> = files
        .iter()
        .zip(&charge_after_gaps)
        .zip(&charge_scales)
        .map(|((d, g), &k)| replay::score_scaled(&params, d, g.as_deref(), capacity, k))
        .collect();
    let tables = coverage(
        &params,
        files,
        &observed,
        &charge_after_gaps,
        &charge_scales,
    );
    Ok(EcmFitReport {
        params,
        files: scores,
        tables,
        notes,
        iterations: sol.iterations,
        evaluations: sol.evaluations,
        converged: sol.converged,
        charge_after_gaps,
        charge_scales,
    })
}

/// Which table cells the observed rows reached, and the residual of the rows that
/// inform each table.
#[allow(clippy::needless_range_loop)] // rows of several columns read together
fn coverage(
    p: &EcmParams<f64>,
    files: &[Discharge],
    observed: &[Vec<usize>],
    after_gaps: &[Option<Vec<f64>>],
    charge_scales: &[f64],
) -> Vec<TableReport> {
    let nt = usize::from(p.temperature_points);
    let temps = &p.temperature_k[..nt];
    let mut reach = [
        vec![[0.0f64; ECM_SOC_POINTS]; nt],
        vec![[0.0f64; ECM_SOC_POINTS]; nt],
        vec![[0.0f64; ECM_SOC_POINTS]; nt],
    ];
    let mut sums = [(0.0f64, 0usize); 3];
    for ((d, &charge_scale), (rows, g)) in files
        .iter()
        .zip(charge_scales)
        .zip(observed.iter().zip(after_gaps))
    {
        let (model, _, full) = replay::predict_scaled(p, d, g.as_deref(), charge_scale);
        let scale = d
            .current_a
            .iter()
            .fold(0.0f64, |m, i| m.max(i.abs()))
            .max(1e-3);
        let mut since_step = f64::INFINITY;
        for k in 0..d.len() {
            if k > 0 && (d.current_a[k] - d.current_a[k - 1]).abs() > 0.05 * scale {
                since_step = 0.0;
            } else if k > 0 {
                since_step += d.time_s[k] - d.time_s[k - 1];
            }
            if rows.binary_search(&k).is_err() {
                continue;
            }
            let Some(m) = model[k] else { continue };
            let t = match full.heat {
                Heat::Measured => d.temperature_k[k],
                Heat::Ambient(a) => a,
            };
            let (z, z_ocv) = (p.soc(full.charge_ah[k], t), p.ocv_soc(full.charge_ah[k]));
            let e2 = ((m - d.voltage_v[k]) * 1e3).powi(2);
            let loaded = d.current_a[k].abs() > 0.05 * scale;
            for (kind, on) in [(0, true), (1, loaded), (2, since_step < 600.0)] {
                if !on {
                    continue;
                }
                sums[kind].0 += e2;
                sums[kind].1 += 1;
                for (ti, wt) in
                    hat_weights(&temps.iter().map(|t| 1.0 / t).collect::<Vec<_>>(), 1.0 / t)
                {
                    let z = if kind == 0 { z_ocv } else { z };
                    for (zi, wz) in hat_weights(&SOC_NODES, z) {
                        reach[kind][ti][zi] += wt * wz;
                    }
                }
            }
        }
    }
    let names = ["ocv_v", "r0_ohm", "r1_ohm / tau1_s"];
    (0..3)
        .map(|kind| TableReport {
            table: names[kind],
            residual_mv: (sums[kind].0 / sums[kind].1.max(1) as f64).sqrt(),
            unreached: (0..nt)
                .flat_map(|t| (0..ECM_SOC_POINTS).map(move |z| (t, z)))
                .filter(|&(t, z)| reach[kind][t][z] < 1.0)
                .map(|(t, z)| (temps[t] - 273.15, SOC_NODES[z]))
                .collect(),
        })
        .collect()
}

/// The hat-function weights of `x` on the axis `xs` (ascending or descending).
fn hat_weights(xs: &[f64], x: f64) -> Vec<(usize, f64)> {
    let n = xs.len();
    if n == 1 {
        return vec![(0, 1.0)];
    }
    let (first, last) = (xs[0], xs[n - 1]);
    let up = last > first;
    let before = |a: f64, b: f64| if up { a <= b } else { a >= b };
    if before(x, first) {
        return vec![(0, 1.0)];
    }
    for k in 1..n {
        if before(x, xs[k]) {
            let w = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
            return vec![(k - 1, 1.0 - w), (k, w)];
        }
    }
    vec![(n - 1, 1.0)]
}

/// The cell on the core's scalar, as a cell file and the core hold it.
pub fn to_real(p: &EcmParams<f64>) -> EcmParams<tailless_core::Real> {
    p.map(<tailless_core::Real as tailless_core::math::Scalar>::of)
}

/// Whether any log steps its current (pulses, a drive cycle): at least two changes of a
/// tenth of its largest current from one row to the next.
pub fn has_current_steps(files: &[Discharge]) -> bool {
    files.iter().any(|d| {
        let scale = d.current_a.iter().fold(0.0f64, |m, i| m.max(i.abs()));
        d.current_a
            .windows(2)
            .filter(|w| (w[1] - w[0]).abs() > 0.1 * scale)
            .count()
            >= 2
    })
}

/// A log's charge after each of its gaps, from the rested voltage there through the
/// cell's own OCV at the log's temperature; None when the log has no gaps or gives them.
pub fn resync<S: tailless_core::math::Scalar>(p: &EcmParams<S>, d: &Discharge) -> Option<Vec<f64>> {
    if d.gaps.is_empty() || d.gap_charge_given {
        return None;
    }
    let t = S::of(file_temperature_k(d));
    let q = p.rated_capacity_ah().to_f64();
    Some(gap_charges(d, 0.01 * q, |v| {
        invert(|qq| p.at(qq, t).ocv_v.to_f64(), v, q)
    }))
}

/// The charge (A·h) at each gap's first row, from the OCV read there when the log is at
/// rest (an HPPC set starts rested), else the log's own count. `charge_of` inverts the
/// OCV; a current within `rest_a` (A) of 0 is a rest. (The 20-minute rest at the end of
/// a set reads lower still against the OCV than its first row does: the Panasonic cell's
/// relaxation outlasts it near empty. Tried and left.)
fn gap_charges(d: &Discharge, rest_a: f64, charge_of: impl Fn(f64) -> f64) -> Vec<f64> {
    d.gaps
        .iter()
        .map(|&k| {
            if d.current_a[k].abs() <= rest_a {
                charge_of(d.voltage_v[k])
            } else {
                d.capacity_ah[k]
            }
        })
        .collect()
}

#[cfg(test)]
mod tests;
