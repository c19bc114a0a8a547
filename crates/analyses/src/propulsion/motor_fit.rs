//! A motor (MODELS §3) and its ESC's throttle law fitted to thrust-stand steps.
//!
//! A stand measures the shaft (speed `Ω`, torque `Q`) and the ESC's input (bus voltage
//! `V`, current `I`), never the motor's terminals. Each step gives two equations:
//! ```text
//! δ(pulse)·V        = Ω/Kv + Im·(R0 + R2·Im²)     the motor's voltage (the ESC's duty)
//! Vm·Im / (η·V)     = I                           the ESC's input current
//! Im = Kv·Q + i0 + i1·Ω + i2·Ω²                   the motor's current
//! ```
//! How the ESC's loss is told from the motor's: the motor's current is fixed by the
//! measured torque (its torque constant is its Kv), and its voltage by the measured speed
//! (its back-EMF constant is the same Kv); whatever input power exceeds `Vm·Im` is the
//! ESC's. What the stand cannot tell is the scale between Kv and the ESC's duty: doubling
//! Kv, halving the duty, doubling `I0` and quartering `R` leave every measured quantity
//! unchanged. One of them must be known — the datasheet's Kv (`kv_rpm_per_v`), or the
//! ESC's calibrated end points — and the fit says which it took. The ESC's resistance is
//! taken as 0: its loss is in its efficiency.
//!
//! The higher-order terms (R2, i1, i2) are tried one at a time after the first-order fit
//! and kept only where the data carry them: the estimate at least three times its
//! standard deviation (three terms tried at two would keep noise one run in five) and the
//! misfit reduced.

use super::bench::{EscEndpoints, duty};
use anyhow::{Result, anyhow, bail};
use levenberg_marquardt::LevenbergMarquardt;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use tailless_formats::bench::{BenchRow, ThrottleUnit};
use tailless_lsq::{Fit, Residuals, covariance, jacobian};

/// Steps below these are left out (near idle, the sensors' offsets dominate).
pub const MIN_RPM: f64 = 500.0;
pub const MIN_CURRENT_A: f64 = 0.5;

/// The ESC efficiency law to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EscForm {
    /// One efficiency at every step.
    Constant,
    /// Gong et al.'s `η = a0·δ + b·I + c0` (MODELS (20) at one supply voltage: its
    /// voltage terms cannot be told from the constants on a run at one voltage).
    Gong,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// The motor's Kv, RPM/V, when known (a datasheet's): the ESC's end points are fitted.
    pub kv_rpm_per_v: Option<f64>,
    /// The ESC's end points, when known: Kv is fitted.
    pub endpoints: Option<EscEndpoints>,
    pub esc: EscForm,
    /// Try R2, i1 and i2 after the first-order fit.
    pub higher_order: bool,
}

/// The parameters, in the order of the fit's vector; each with its scale (the fit works
/// in value/scale so every column of the Jacobian is of one size).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Param {
    KvRpmPerV,
    ResistanceOhm,
    NoLoadCurrentA,
    ResistanceR2OhmPerA2,
    NoLoadI1ASPerRad,
    NoLoadI2AS2PerRad2,
    EscLowUs,
    EscHighUs,
    /// Constant η, or Gong's `c0`.
    EscC0,
    EscA0,
    EscBPerA,
}

impl Param {
    const ALL: [Param; 11] = [
        Param::KvRpmPerV,
        Param::ResistanceOhm,
        Param::NoLoadCurrentA,
        Param::ResistanceR2OhmPerA2,
        Param::NoLoadI1ASPerRad,
        Param::NoLoadI2AS2PerRad2,
        Param::EscLowUs,
        Param::EscHighUs,
        Param::EscC0,
        Param::EscA0,
        Param::EscBPerA,
    ];

    fn scale(self) -> f64 {
        match self {
            Param::KvRpmPerV => 100.0,
            Param::ResistanceOhm => 0.01,
            Param::NoLoadCurrentA => 0.1,
            Param::ResistanceR2OhmPerA2 => 1e-5,
            Param::NoLoadI1ASPerRad => 1e-3,
            Param::NoLoadI2AS2PerRad2 => 1e-6,
            Param::EscLowUs | Param::EscHighUs => 100.0,
            Param::EscC0 | Param::EscA0 => 0.1,
            Param::EscBPerA => 1e-3,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Param::KvRpmPerV => "kv_rpm_per_v",
            Param::ResistanceOhm => "resistance_ohm",
            Param::NoLoadCurrentA => "no_load_current_a",
            Param::ResistanceR2OhmPerA2 => "resistance_r2_ohm_per_a2",
            Param::NoLoadI1ASPerRad => "no_load_i1_a_s_per_rad",
            Param::NoLoadI2AS2PerRad2 => "no_load_i2_a_s2_per_rad2",
            Param::EscLowUs => "esc_low_us",
            Param::EscHighUs => "esc_high_us",
            Param::EscC0 => "esc_c0",
            Param::EscA0 => "esc_a0",
            Param::EscBPerA => "esc_b_per_a",
        }
    }
}

/// A parameter's value, its standard deviation, and whether it was fitted (else given).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    pub param: Param,
    pub value: f64,
    pub sigma: f64,
    pub fitted: bool,
}

impl Estimate {
    /// Whether the fit stopped at a wall: a resistance or no-load current of 0, a
    /// constant efficiency of 1.
    pub fn at_bound(&self, esc: EscForm) -> bool {
        self.fitted
            && match self.param {
                Param::ResistanceOhm | Param::NoLoadCurrentA => self.value <= 0.0,
                Param::EscC0 => esc == EscForm::Constant && self.value >= 1.0,
                _ => false,
            }
    }
}

/// A higher-order term tried: its estimate, and whether the fit kept it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TermTried {
    pub param: Param,
    pub value: f64,
    pub sigma: f64,
    pub rms_before: f64,
    pub rms_after: f64,
    pub kept: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotorFit {
    pub estimates: Vec<Estimate>,
    pub esc: EscForm,
    pub throttle_unit: ThrottleUnit,
    pub steps: usize,
    /// The duty's misfit `(Vm − δ·V)/V`, rms, per cent of the bus voltage.
    pub rms_voltage_pct: f64,
    /// The ESC input current's misfit, rms, per cent.
    pub rms_current_pct: f64,
    pub terms: Vec<TermTried>,
    pub iterations: usize,
    /// The ESC's efficiency at the steps, lowest and highest.
    pub efficiency_range: (f64, f64),
}

impl MotorFit {
    pub fn value(&self, p: Param) -> f64 {
        self.estimates
            .iter()
            .find(|e| e.param == p)
            .map_or(0.0, |e| e.value)
    }

    pub fn endpoints(&self) -> EscEndpoints {
        EscEndpoints {
            low_us: self.value(Param::EscLowUs),
            high_us: self.value(Param::EscHighUs),
        }
    }
}

/// Which of a log's steps (in throttle order) a fit or a check takes: every one, or
/// alternate ones (the first, third, … or the second, fourth, …) — a fit on one half
/// checked on the other interpolates between the steps it was fitted on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Half {
    All,
    Odd,
    Even,
}

pub fn half(rows: &[BenchRow], which: Half) -> Vec<BenchRow> {
    rows.iter()
        .enumerate()
        .filter(|(k, _)| match which {
            Half::All => true,
            Half::Odd => k % 2 == 0,
            Half::Even => k % 2 == 1,
        })
        .map(|(_, r)| *r)
        .collect()
}

/// The steps a fit uses: torque measured, turning, drawing current.
pub fn usable(rows: &[BenchRow]) -> Vec<BenchRow> {
    rows.iter()
        .filter(|r| r.torque_nm.is_some() && r.rpm >= MIN_RPM && r.current_a >= MIN_CURRENT_A)
        .copied()
        .collect()
}

/// The ESC's part of a fit, solved in closed form for a given motor (a variable
/// projection: the nonlinear search runs over the motor alone, which keeps it from the
/// valleys where the ESC's end points and efficiency trade against R and I0). The end
/// points make the duty the least-squares line through the steps' `Vm/V` over the
/// pulse — steps that line puts above full duty are the ESC saturated, at duty 1 — and
/// the efficiency law is linear in its coefficients once the duty is known.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EscSolved {
    ends: EscEndpoints,
    /// `c0`, `a0`, `b` (the last two 0 for a constant efficiency).
    coef: [f64; 3],
    ends_sigma: [f64; 2],
    coef_sigma: [f64; 3],
}

struct Problem<'a> {
    rows: &'a [BenchRow],
    unit: ThrottleUnit,
    esc: EscForm,
    given_ends: Option<EscEndpoints>,
    /// The motor's six values in [`Param::ALL`]'s order; the free ones are `theta`.
    motor: [f64; 6],
    free: Vec<Param>,
    theta: DVector<f64>,
}

fn idx(p: Param) -> usize {
    Param::ALL.iter().position(|q| *q == p).unwrap_or(0)
}

/// The motor's terminal voltage and current at a step's measured speed and torque.
fn terminals(m: &[f64; 6], r: &BenchRow) -> (f64, f64) {
    let kv = m[0] * std::f64::consts::PI / 30.0;
    let w = r.rpm * std::f64::consts::PI / 30.0;
    let q = r.torque_nm.unwrap_or(0.0).max(0.0);
    let im = kv * q + m[2] + m[4] * w + m[5] * w * w;
    (w / kv + im * (m[1] + m[3] * im * im), im)
}

/// Least squares `A·c ≈ y`: the coefficients and their standard deviations.
fn linear(a: &DMatrix<f64>, y: &DVector<f64>) -> Option<(DVector<f64>, DVector<f64>)> {
    let (m, n) = a.shape();
    let c = tailless_lsq::linear(a, y).ok()?;
    // As many points as coefficients: an exact fit, its spread zero.
    let sum_of_squares = if m > n {
        (a * &c - y).norm_squared()
    } else {
        0.0
    };
    let cov = covariance(a, sum_of_squares, m.max(n + 1), n, 1e-14)?;
    let sd = DVector::from_iterator(n, (0..n).map(|k| cov[(k, k)].max(0.0).sqrt()));
    Some((c, sd))
}

impl Problem<'_> {
    fn motor_at(&self, theta: &DVector<f64>) -> [f64; 6] {
        let mut m = self.motor;
        for (k, p) in self.free.iter().enumerate() {
            m[idx(*p)] = theta[k] * p.scale();
        }
        m
    }

    fn esc_for(&self, vm_over_v: &[f64]) -> EscSolved {
        let mut out = EscSolved {
            ends: self.given_ends.unwrap_or_default(),
            coef: [0.9, 0.0, 0.0],
            ends_sigma: [0.0; 2],
            coef_sigma: [0.0; 3],
        };
        if self.given_ends.is_none() && self.unit == ThrottleUnit::Microseconds {
            let mut saturated = vec![false; self.rows.len()];
            for _ in 0..4 {
                let pts: Vec<(f64, f64)> = self
                    .rows
                    .iter()
                    .zip(vm_over_v)
                    .zip(&saturated)
                    .filter(|(_, s)| !**s)
                    .map(|((r, d), _)| (r.throttle, *d))
                    .collect();
                let a = DMatrix::from_fn(pts.len(), 2, |k, j| if j == 0 { pts[k].0 } else { 1.0 });
                let y = DVector::from_iterator(pts.len(), pts.iter().map(|p| p.1));
                let Some((c, sd)) = (pts.len() >= 3).then(|| linear(&a, &y)).flatten() else {
                    break;
                };
                let (alpha, beta) = (c[0], c[1]);
                if alpha <= 0.0 {
                    break;
                }
                out.ends = EscEndpoints {
                    low_us: -beta / alpha,
                    high_us: (1.0 - beta) / alpha,
                };
                // σ of the end points from the line's, by their derivatives (the
                // covariance of slope and intercept left out: a bound's worth).
                let (sa, sb) = (sd[0], sd[1]);
                out.ends_sigma = [
                    ((beta / alpha.powi(2) * sa).powi(2) + (sb / alpha).powi(2)).sqrt(),
                    (((1.0 - beta) / alpha.powi(2) * sa).powi(2) + (sb / alpha).powi(2)).sqrt(),
                ];
                let now: Vec<bool> = self
                    .rows
                    .iter()
                    .map(|r| alpha * r.throttle + beta > 1.0)
                    .collect();
                if now == saturated {
                    break;
                }
                saturated = now;
            }
        }
        out
    }

    /// The ESC's efficiency law for the steps' duties and `P = Vm·Im/V` (its output
    /// power over the bus voltage): `η·I/P ≈ 1`, linear in the law's coefficients.
    fn efficiency_for(&self, esc: &mut EscSolved, duties: &[f64], p: &[f64]) {
        let basis = |d: f64, i: f64| -> [f64; 3] { [1.0, d, i] };
        let n = if self.esc == EscForm::Gong { 3 } else { 1 };
        let a = DMatrix::from_fn(self.rows.len(), n, |k, j| {
            let r = &self.rows[k];
            basis(duties[k], r.current_a)[j] * r.current_a / p[k].max(1e-9)
        });
        let y = DVector::from_element(self.rows.len(), 1.0);
        if let Some((c, sd)) = linear(&a, &y) {
            for j in 0..n {
                esc.coef[j] = c[j];
                esc.coef_sigma[j] = sd[j];
            }
        }
    }

    /// The motor at `theta`, the ESC solved for it, and two residuals a step: the duty's
    /// misfit `Vm/V − δ` (a fraction of the bus voltage) and the current's `η·I/P − 1`
    /// (the measured current over the model's, less 1).
    fn solved_at(&self, theta: &DVector<f64>) -> (EscSolved, DVector<f64>) {
        let m = self.motor_at(theta);
        let vi: Vec<(f64, f64)> = self.rows.iter().map(|r| terminals(&m, r)).collect();
        let vm_over_v: Vec<f64> = self
            .rows
            .iter()
            .zip(&vi)
            .map(|(r, (vm, _))| vm / r.voltage_v)
            .collect();
        let mut esc = self.esc_for(&vm_over_v);
        let duties: Vec<f64> = self
            .rows
            .iter()
            .map(|r| duty(r.throttle, self.unit, esc.ends))
            .collect();
        let p: Vec<f64> = self
            .rows
            .iter()
            .zip(&vi)
            .map(|(r, (vm, im))| vm * im / r.voltage_v)
            .collect();
        self.efficiency_for(&mut esc, &duties, &p);
        let n = self.rows.len();
        let mut out = vec![0.0; 3 * n + 2];
        // Walls at a negative resistance or no-load current: where the steps do not fix
        // them (a Kv given a few per cent off moves R a long way) the fit stops at 0.
        out[3 * n] = 100.0 * (-m[1]).max(0.0);
        out[3 * n + 1] = 10.0 * (-m[2]).max(0.0);
        for (k, r) in self.rows.iter().enumerate() {
            let eta = esc.coef[0] + esc.coef[1] * duties[k] + esc.coef[2] * r.current_a;
            out[2 * k] = vm_over_v[k] - duties[k];
            out[2 * k + 1] = eta * r.current_a / p[k].max(1e-9) - 1.0;
            // An efficiency above 1 is a motor that draws more current than the ESC gives
            // it: the wall that keeps the search from the valley where I0 and η grow
            // together without bound (the current's ratio unchanged).
            out[2 * n + k] = 10.0 * (eta - 1.0).max(0.0);
        }
        (esc, DVector::from_vec(out))
    }

    fn residuals_at(&self, theta: &DVector<f64>) -> DVector<f64> {
        self.solved_at(theta).1
    }

    /// Each free motor parameter's standard deviation, `s²·(JᵀJ)⁻¹` on the projected
    /// problem (`s²` the mean square residual over the degrees of freedom, the ESC's
    /// coefficients counted among them); a direction the data do not fix shows as a
    /// large σ.
    fn sigmas(&self, esc_params: usize) -> Vec<f64> {
        let r = self.residuals_at(&self.theta);
        let (m, n) = (2 * self.rows.len(), self.theta.len() + esc_params);
        if m <= n {
            return vec![f64::INFINITY; self.theta.len()];
        }
        let j = jacobian(|t| self.residuals_at(t), &self.theta);
        let Some(c) = covariance(&j, r.norm_squared(), m, n, 1e-14) else {
            return vec![f64::INFINITY; self.theta.len()];
        };
        self.free
            .iter()
            .enumerate()
            .map(|(k, p)| c[(k, k)].max(0.0).sqrt() * p.scale())
            .collect()
    }
}

impl Residuals for Problem<'_> {
    fn residuals_at(&self, theta: &DVector<f64>) -> DVector<f64> {
        Problem::residuals_at(self, theta)
    }

    fn theta(&self) -> &DVector<f64> {
        &self.theta
    }

    fn theta_mut(&mut self) -> &mut DVector<f64> {
        &mut self.theta
    }
}

/// The rms of the duty's and the current's residuals, per cent (the efficiency wall's
/// entries after them left out).
fn rms_pair(r: &DVector<f64>) -> (f64, f64) {
    let n = ((r.len() - 2) / 3).max(1);
    let (mut sv, mut si) = (0.0, 0.0);
    let n_f = n as f64;
    for (k, x) in r.iter().take(2 * n).enumerate() {
        if k % 2 == 0 {
            sv += x * x;
        } else {
            si += x * x;
        }
    }
    (100.0 * (sv / n_f).sqrt(), 100.0 * (si / n_f).sqrt())
}

fn rms_total(p: &Problem<'_>) -> f64 {
    let r = p.residuals_at(&p.theta);
    (r.norm_squared() / (2 * p.rows.len()).max(1) as f64).sqrt()
}

/// Whether a motor is one: resistance and no-load current non-negative at every step.
fn physical(m: &[f64; 6], rows: &[BenchRow]) -> bool {
    m[1] >= 0.0
        && m[3] >= 0.0
        && rows.iter().all(|r| {
            let w = r.rpm * std::f64::consts::PI / 30.0;
            m[2] + m[4] * w + m[5] * w * w >= 0.0
        })
}

struct Setup<'a> {
    rows: &'a [BenchRow],
    unit: ThrottleUnit,
    esc: EscForm,
    given_ends: Option<EscEndpoints>,
}

impl<'a> Setup<'a> {
    /// The motor's `free` values fitted from `start`; the problem after the fit and the
    /// evaluations used.
    fn solve(&self, start: [f64; 6], free: Vec<Param>) -> (Problem<'a>, usize) {
        let theta =
            DVector::from_iterator(free.len(), free.iter().map(|p| start[idx(*p)] / p.scale()));
        let p = Problem {
            rows: self.rows,
            unit: self.unit,
            esc: self.esc,
            given_ends: self.given_ends,
            motor: start,
            free,
            theta,
        };
        let (Fit(mut p), report) = LevenbergMarquardt::new()
            .with_patience(200)
            .with_ftol(1e-12)
            .with_xtol(1e-12)
            .minimize(Fit(p));
        p.motor = p.motor_at(&p.theta);
        (p, report.number_of_evaluations)
    }
}

/// The motor and ESC of `rows` (a bench run's steps; those below [`MIN_RPM`] or
/// [`MIN_CURRENT_A`], or without torque, are left out).
pub fn fit_motor(rows: &[BenchRow], unit: ThrottleUnit, o: FitOptions) -> Result<MotorFit> {
    let rows = usable(rows);
    let given_ends = match unit {
        ThrottleUnit::Fraction => Some(EscEndpoints::default()),
        ThrottleUnit::Microseconds => o.endpoints,
    };
    if o.kv_rpm_per_v.is_none() && given_ends.is_none() {
        bail!(
            "a stand that measures the ESC's input cannot tell the motor's Kv from the ESC's \
             duty (doubling Kv and halving the duty changes no measured value): give the \
             datasheet's Kv (--kv) or the ESC's calibrated end points (--esc-endpoints LOW,HIGH)"
        );
    }
    if let Some(kv) = o.kv_rpm_per_v
        && !(1.0..1e5).contains(&kv)
    {
        bail!("--kv {kv} RPM/V: 1 .. 100000");
    }
    let esc_params = match o.esc {
        EscForm::Constant => 1,
        EscForm::Gong => 3,
    } + if given_ends.is_none() { 2 } else { 0 };
    let mut free = vec![Param::ResistanceOhm, Param::NoLoadCurrentA];
    if o.kv_rpm_per_v.is_none() {
        free.insert(0, Param::KvRpmPerV);
    }
    let need = (free.len() + esc_params) / 2 + 2;
    if rows.len() < need {
        bail!(
            "the fit of {} parameters needs {need} or more running steps with torque (above \
             {MIN_RPM} rpm and {MIN_CURRENT_A} A), got {}",
            free.len() + esc_params,
            rows.len()
        );
    }
    let top = rows
        .iter()
        .max_by(|a, b| a.throttle.total_cmp(&b.throttle))
        .ok_or_else(|| anyhow!("no running steps"))?;
    let ends0 = given_ends.unwrap_or_default();
    let mut start = [0.0, 0.05, 0.5, 0.0, 0.0, 0.0];
    start[0] = match o.kv_rpm_per_v {
        Some(kv) => kv,
        None => top.rpm / (duty(top.throttle, unit, ends0).max(0.05) * top.voltage_v),
    };
    let setup = Setup {
        rows: &rows,
        unit,
        esc: o.esc,
        given_ends,
    };
    let (mut best, mut evals) = setup.solve(start, free);
    let mut terms = vec![];
    if o.higher_order {
        for term in [
            Param::ResistanceR2OhmPerA2,
            Param::NoLoadI1ASPerRad,
            Param::NoLoadI2AS2PerRad2,
        ] {
            let mut with = best.free.clone();
            with.push(term);
            if rows.len() * 2 <= with.len() + esc_params + 2 {
                continue;
            }
            let before = rms_total(&best);
            // The term's own start matters (the first-order fit's R0 and I0 have already
            // absorbed part of it): from 0 and a few of its scales either way, the best.
            let mut trial: Option<Problem<'_>> = None;
            for s0 in [0.0, 1.0, -1.0, 10.0, -10.0] {
                let mut from = best.motor;
                from[idx(term)] = s0 * term.scale();
                let (t, e) = setup.solve(from, with.clone());
                evals += e;
                if physical(&t.motor, &rows)
                    && trial.as_ref().is_none_or(|b| rms_total(&t) < rms_total(b))
                {
                    trial = Some(t);
                }
            }
            let Some(trial) = trial else { continue };
            let after = rms_total(&trial);
            let value = trial.motor[idx(term)];
            let sigma = trial
                .sigmas(esc_params)
                .last()
                .copied()
                .unwrap_or(f64::INFINITY);
            let kept = value.abs() > 3.0 * sigma && after < before;
            terms.push(TermTried {
                param: term,
                value,
                sigma,
                rms_before: before,
                rms_after: after,
                kept,
            });
            if kept {
                best = trial;
            }
        }
    }
    let sig = best.sigmas(esc_params);
    // The walls' own give (a few µΩ or µA below 0) is not a value to write.
    best.motor[1] = best.motor[1].max(0.0);
    best.motor[2] = best.motor[2].max(0.0);
    let (mut esc, residuals) = best.solved_at(&best.theta);
    if o.esc == EscForm::Constant {
        esc.coef[0] = esc.coef[0].min(1.0);
    }
    let esc_value = |p: Param| -> (f64, f64, bool) {
        match p {
            Param::EscLowUs => (esc.ends.low_us, esc.ends_sigma[0], given_ends.is_none()),
            Param::EscHighUs => (esc.ends.high_us, esc.ends_sigma[1], given_ends.is_none()),
            Param::EscC0 => (esc.coef[0], esc.coef_sigma[0], true),
            Param::EscA0 => (esc.coef[1], esc.coef_sigma[1], true),
            _ => (esc.coef[2], esc.coef_sigma[2], true),
        }
    };
    let estimates = Param::ALL
        .iter()
        .filter(|p| o.esc == EscForm::Gong || !matches!(p, Param::EscA0 | Param::EscBPerA))
        .filter(|p| {
            unit == ThrottleUnit::Microseconds || !matches!(p, Param::EscLowUs | Param::EscHighUs)
        })
        .map(|p| {
            let k = idx(*p);
            if k < 6 {
                let f = best.free.iter().position(|q| q == p);
                Estimate {
                    param: *p,
                    value: best.motor[k],
                    sigma: f.and_then(|f| sig.get(f).copied()).unwrap_or(0.0),
                    fitted: f.is_some(),
                }
            } else {
                let (value, sigma, fitted) = esc_value(*p);
                Estimate {
                    param: *p,
                    value,
                    sigma: if fitted { sigma } else { 0.0 },
                    fitted,
                }
            }
        })
        .collect();
    let (rv, ri) = rms_pair(&residuals);
    let eta: Vec<f64> = rows
        .iter()
        .map(|r| {
            let d = duty(r.throttle, unit, esc.ends);
            esc.coef[0] + esc.coef[1] * d + esc.coef[2] * r.current_a
        })
        .collect();
    let fit = MotorFit {
        efficiency_range: eta
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), e| {
                (a.min(*e), b.max(*e))
            }),
        estimates,
        esc: o.esc,
        throttle_unit: unit,
        steps: rows.len(),
        rms_voltage_pct: rv,
        rms_current_pct: ri,
        terms,
        iterations: evals,
    };
    sanity(&fit)?;
    Ok(fit)
}

/// A fit that lands outside a motor's physics is reported, not written (the walls keep R
/// and I0 from going far below 0; a few µΩ under is the wall's own give).
fn sanity(f: &MotorFit) -> Result<()> {
    let kv = f.value(Param::KvRpmPerV);
    let r = f.value(Param::ResistanceOhm);
    if !(kv > 1.0 && kv < 1e5) {
        bail!("the fit's Kv {kv:.1} RPM/V is not a motor's: the steps do not fix it");
    }
    if !(r.is_finite() && r >= -1e-3) {
        bail!(
            "the fit's winding resistance {r:.4} Ω is negative: the steps do not fix it \
             (too few, or the ESC's law too free: try --esc-efficiency constant)"
        );
    }
    let (lo, hi) = f.efficiency_range;
    if !(lo > 0.2 && hi <= 1.01) {
        bail!(
            "the fit's ESC efficiency runs {lo:.3} … {hi:.3} over the steps, not an ESC's: \
             the steps do not fix the law (too few for Gong's three terms: try \
             --esc-efficiency constant)"
        );
    }
    Ok(())
}

impl MotorFit {
    fn estimate(&self, p: Param) -> Option<&Estimate> {
        self.estimates.iter().find(|e| e.param == p)
    }

    /// The fit as a motor file (a drive file's `[motor]` and the bench-determined part of
    /// its `[esc]`), each value with its standard deviation; `header` lines go first as
    /// comments.
    pub fn motor_file(&self, max_current_a: f64, header: &[String]) -> String {
        let mut out = String::new();
        for h in header {
            out.push_str(&format!("# {h}\n"));
        }
        out.push_str(&format!(
            "# {} steps; rms misfit: duty {:.2} % of the bus voltage, ESC input current {:.2} %\n",
            self.steps, self.rms_voltage_pct, self.rms_current_pct
        ));
        let note = |e: &Estimate| {
            if e.at_bound(self.esc) {
                "# at its bound: the steps would put it past (σ means nothing there)".to_string()
            } else if e.fitted {
                format!("# ± {:.3e} (1σ)", e.sigma)
            } else {
                "# given".to_string()
            }
        };
        out.push_str("\n[motor]\n");
        for p in [
            Param::KvRpmPerV,
            Param::ResistanceOhm,
            Param::NoLoadCurrentA,
            Param::ResistanceR2OhmPerA2,
            Param::NoLoadI1ASPerRad,
            Param::NoLoadI2AS2PerRad2,
        ] {
            if let Some(e) = self.estimate(p)
                && (e.fitted || p == Param::KvRpmPerV)
            {
                out.push_str(&format!("{} = {:.6e}  {}\n", p.name(), e.value, note(e)));
            }
        }
        out.push_str(&format!(
            "max_current_a = {max_current_a:.1}  # a rating, not fitted\n\n[esc]\n\
             resistance_ohm = 0.0  # its loss is in its efficiency\n"
        ));
        if self.throttle_unit == ThrottleUnit::Microseconds {
            let (lo, hi) = (
                self.estimate(Param::EscLowUs),
                self.estimate(Param::EscHighUs),
            );
            if let (Some(lo), Some(hi)) = (lo, hi) {
                let sig = if lo.fitted {
                    format!("# ± {:.1}, ± {:.1} µs (1σ)", lo.sigma, hi.sigma)
                } else {
                    "# given".into()
                };
                out.push_str(&format!(
                    "throttle_endpoints_us = [{:.1}, {:.1}]  {sig}\n",
                    lo.value, hi.value
                ));
            }
        }
        let c0 = self.estimate(Param::EscC0).copied();
        match (self.esc, c0) {
            (EscForm::Constant, Some(c0)) => {
                out.push_str(&format!("efficiency = {:.5}  {}\n", c0.value, note(&c0)));
            }
            (EscForm::Gong, Some(c0)) => {
                out.push_str("\n[esc.throttle_efficiency]  # η = a0·δ + b·I + c0 (one supply voltage)\na1_per_v = 0.0\n");
                for p in [Param::EscA0, Param::EscBPerA] {
                    if let Some(e) = self.estimate(p) {
                        let key = if p == Param::EscA0 { "a0" } else { "b_per_a" };
                        out.push_str(&format!("{key} = {:.6}  {}\n", e.value, note(e)));
                    }
                }
                out.push_str(&format!(
                    "c1_per_v = 0.0\nc0 = {:.6}  {}\n",
                    c0.value,
                    note(&c0)
                ));
            }
            _ => {}
        }
        out
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use tailless_core::Real;
    use tailless_core::math::Scalar;
    use tailless_core::propulsion::Motor;

    /// Steps of a known motor and ESC at a propeller's `Q = k·Ω²`, solved by fixed point.
    /// `noise`: a stand's scatter, a fraction, on speed and current (a fixed pseudo-random
    /// sequence).
    fn steps(
        motor: &Motor,
        ends: EscEndpoints,
        eta: impl Fn(f64, f64) -> f64,
        noise: f64,
    ) -> Vec<BenchRow> {
        (0..14)
            .map(|k| {
                let pulse = 1150.0 + 50.0 * k as f64;
                let d = duty(pulse, ThrottleUnit::Microseconds, ends);
                let v = 24.5 - 0.02 * k as f64;
                let mut w: f64 = 100.0;
                let mut st = motor.operate(w as Real, 0.0).unwrap();
                for _ in 0..400 {
                    st = motor.operate(w as Real, (1.3e-6 * w * w) as Real).unwrap();
                    w += 0.5 * (d * v - Scalar::to_f64(st.voltage_v)) * 30.0;
                }
                let p = Scalar::to_f64(st.voltage_v) * Scalar::to_f64(st.current_a) / v;
                // I = p/η(δ, I): a fixed point in I.
                let mut i = p;
                for _ in 0..50 {
                    i = p / eta(d, i);
                }
                let jitter = |seed: f64| 1.0 + noise * (seed * (k as f64 + 1.0)).sin();
                BenchRow {
                    time_s: None,
                    throttle: pulse,
                    rpm: w * 30.0 / std::f64::consts::PI * jitter(12.9898),
                    thrust_n: 1.0,
                    torque_nm: Some(Scalar::to_f64(st.torque_nm)),
                    voltage_v: v,
                    current_a: i * jitter(78.233),
                    airspeed_m_s: None,
                }
            })
            .collect()
    }

    fn opts(kv: Option<f64>, ends: Option<EscEndpoints>, esc: EscForm) -> FitOptions {
        FitOptions {
            kv_rpm_per_v: kv,
            endpoints: ends,
            esc,
            higher_order: false,
        }
    }

    const ENDS: EscEndpoints = EscEndpoints {
        low_us: 1070.0,
        high_us: 1990.0,
    };

    #[test]
    fn a_known_motor_and_esc_are_recovered_given_the_kv() {
        let m = Motor::first_order(490.0, 0.021, 1.1, 44.0).unwrap();
        let rows = steps(&m, ENDS, |d, i| 0.5 * d - 0.005 * i + 0.6, 0.0);
        let f = fit_motor(
            &rows,
            ThrottleUnit::Microseconds,
            opts(Some(490.0), None, EscForm::Gong),
        )
        .unwrap();
        let near = |p: Param, want: f64, tol: f64| {
            let v = f.value(p);
            assert!(
                (v - want).abs() <= tol,
                "{p:?} {v} want {want} ± {tol}: {f:#?}"
            );
        };
        near(Param::ResistanceOhm, 0.021, 5e-4);
        near(Param::NoLoadCurrentA, 1.1, 0.02);
        near(Param::EscLowUs, 1070.0, 0.5);
        near(Param::EscHighUs, 1990.0, 0.5);
        near(Param::EscA0, 0.5, 2e-3);
        near(Param::EscBPerA, -0.005, 1e-4);
        near(Param::EscC0, 0.6, 2e-3);
        assert!(
            f.rms_current_pct < 0.01 && f.rms_voltage_pct < 0.01,
            "{f:#?}"
        );
    }

    #[test]
    fn the_kv_is_recovered_given_the_end_points() {
        let m = Motor::first_order(330.0, 0.08, 0.6, 30.0).unwrap();
        let rows = steps(&m, ENDS, |_, _| 0.9, 0.0);
        let f = fit_motor(
            &rows,
            ThrottleUnit::Microseconds,
            opts(None, Some(ENDS), EscForm::Constant),
        )
        .unwrap();
        assert!((f.value(Param::KvRpmPerV) - 330.0).abs() < 0.05, "{f:#?}");
        assert!(
            (f.value(Param::ResistanceOhm) - 0.08).abs() < 1e-3,
            "{f:#?}"
        );
        assert!((f.value(Param::EscC0) - 0.9).abs() < 1e-4, "{f:#?}");
        let kv = f
            .estimates
            .iter()
            .find(|e| e.param == Param::KvRpmPerV)
            .unwrap();
        assert!(kv.fitted && kv.sigma < 0.05, "{kv:?}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]
        /// Any first-order motor and constant-efficiency ESC in the range of the Tyto
        /// runs' comes back from its own steps, Kv given.
        #[test]
        fn any_motor_and_esc_come_back_from_their_steps(
            kv in 200.0f64..500.0,
            r in 0.01f64..0.2,
            i0 in 0.3f64..2.0,
            eta in 0.8f64..0.99,
            low in 1000.0f64..1100.0,
            high in 1900.0f64..2050.0,
        ) {
            let m = Motor::first_order(kv as Real, r as Real, i0 as Real, 60.0).unwrap();
            let ends = EscEndpoints { low_us: low, high_us: high };
            let rows = steps(&m, ends, |_, _| eta, 0.0);
            let f = fit_motor(&rows, ThrottleUnit::Microseconds, opts(Some(kv), None, EscForm::Constant))
                .unwrap();
            let near = |p: Param, want: f64, tol: f64| (f.value(p) - want).abs() <= tol;
            proptest::prop_assert!(near(Param::ResistanceOhm, r, 0.02 * r + 1e-3), "{f:?}");
            proptest::prop_assert!(near(Param::NoLoadCurrentA, i0, 0.05), "{f:?}");
            proptest::prop_assert!(near(Param::EscLowUs, low, 2.0), "{f:?}");
            proptest::prop_assert!(near(Param::EscHighUs, high, 2.0), "{f:?}");
            proptest::prop_assert!(near(Param::EscC0, eta, 2e-3), "{f:?}");
        }
    }

    #[test]
    fn neither_kv_nor_end_points_is_refused_with_the_reason() {
        let m = Motor::first_order(490.0, 0.021, 1.1, 44.0).unwrap();
        let rows = steps(&m, ENDS, |_, _| 0.9, 0.0);
        let e = fit_motor(
            &rows,
            ThrottleUnit::Microseconds,
            opts(None, None, EscForm::Constant),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("--kv") && e.contains("--esc-endpoints"), "{e}");
    }

    #[test]
    fn a_quadratic_resistance_is_kept_only_when_the_steps_carry_it() {
        let base = Motor::first_order(490.0, 0.021, 1.1, 44.0).unwrap();
        let with_r2 = Motor {
            resistance_r2_ohm_per_a2: 4e-5,
            ..base
        };
        let o = FitOptions {
            higher_order: true,
            ..opts(Some(490.0), None, EscForm::Constant)
        };
        let f = fit_motor(
            &steps(&with_r2, ENDS, |_, _| 0.9, 0.003),
            ThrottleUnit::Microseconds,
            o,
        )
        .unwrap();
        let r2 = f
            .terms
            .iter()
            .find(|t| t.param == Param::ResistanceR2OhmPerA2)
            .unwrap();
        assert!(r2.kept && (r2.value - 4e-5).abs() < 4e-6, "{f:#?}");
        let f = fit_motor(
            &steps(&base, ENDS, |_, _| 0.9, 0.003),
            ThrottleUnit::Microseconds,
            o,
        )
        .unwrap();
        assert!(f.terms.iter().all(|t| !t.kept), "{f:#?}");
    }
}
