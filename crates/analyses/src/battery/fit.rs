//! Least-squares fit of the cell model to measured discharges (Levenberg–Marquardt).
//!
//! The fit runs the core's own equations ([`Coefficients`]) in `f64`: voltage residuals
//! scaled by a noise of [`SIGMA_V`], with two parameters that only discharges at two or
//! more distinct currents can decide:
//! - resistance: at one current `E0` and `R·I` are one number, so `R0` is held at its
//!   prior — the datasheet value (`--resistance`) or estimate (60) from the C rating
//!   (`--c-rating`). With several currents it is fitted, and the prior stays as a weak
//!   penalty on `ln R0`;
//! - Peukert: at one current `p` only trades against `Q0`, so it is held at 1 (or
//!   `--peukert`). With several currents it is fitted, weakly pulled towards 1.
//!
//! - temperature: with logs at two or more temperatures α, β and γ are fitted, each
//!   transformed into the range a cell accepts; at one they are held at 0;
//! - dynamics (`--dynamics`): fitted with everything else through a replay of each log
//!   stepped with its own current, time and temperature (the dynamic resistances follow
//!   (59)'s Arrhenius factor); with no current change in any log the time constants are
//!   held at their defaults;
//! - heating (`--ambient`): the cell's heat capacity and thermal resistance, its
//!   temperature a state heated by its losses from the log's chamber (`chamber_c`, the
//!   measured cell temperature then fitted to as well) or from the log's temperature.
//!
//! `E0` is held above the cutoff by a steep penalty, so no fit ends on a cell the core
//! refuses; what was held, and each parameter's standard deviation, is reported.
//!
//! Scores ([`score`]) use the validated core cell on [`Real`], as a mission would; a
//! voltage the model reaches only past its domain (below half the cutoff, next to the
//! singularity at `q → Q`) is counted as beyond the model, not scored.

use levenberg_marquardt::LevenbergMarquardt;
use nalgebra::DVector;
use serde::Serialize;
use tailless_core::Real;
use tailless_core::battery::dynamics::{MAX_HEAT_CAPACITY_J_PER_K, MAX_THERMAL_RESISTANCE_K_PER_W};
use tailless_core::battery::{Cell, CellParams, Coefficients, DynamicState, Dynamics};
use tailless_core::math::Scalar;
use tailless_formats::discharge::Discharge;
use tailless_lsq::{Fit, Residuals, covariance, jacobian};

/// Voltage noise the residuals are scaled by, V.
pub const SIGMA_V: f64 = 0.005;
/// The measured cell temperature's weight beside the voltage's: a residual of this (K)
/// counts as one of [`SIGMA_V`].
pub const SIGMA_T_K: f64 = 0.5;
/// Fit points per file: files are thinned evenly to at most this many.
const FIT_POINTS: usize = 400;
/// Two files are at different currents when their mean currents differ by this ratio.
const DISTINCT_CURRENT_RATIO: f64 = 1.2;

#[derive(Debug, Clone, Default)]
pub struct FitOptions {
    /// Nominal capacity, A·h: what "1C" means and the start of the capacity fit.
    pub nominal_capacity_ah: Option<f64>,
    pub cutoff_v: Option<f64>,
    /// Maximum continuous C rating, 1/h (for estimate (60) and the cell file).
    pub c_rating_per_h: Option<f64>,
    /// Datasheet internal resistance, Ω: the resistance prior when given.
    pub resistance_ohm: Option<f64>,
    /// Fix the Peukert exponent instead of fitting it.
    pub peukert_p: Option<f64>,
    /// The polarization dynamics to fit beside the static model.
    pub dynamics: DynamicsFit,
    /// Per file, in order, how much its residuals count (1 each when empty): a user's say
    /// in which data matter most.
    pub weights: Vec<f64>,
    /// Fit the cell's heat capacity and thermal resistance, its temperature a state heated
    /// from each log's `chamber_k` (its temperature then the cell's, fitted to as well), or
    /// from the log's temperature as the ambient.
    pub thermal: bool,
}

/// Which dynamics [`fit`] adds to the static model (a cell file's `[dynamics]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DynamicsFit {
    /// The static model alone.
    #[default]
    None,
    /// Tremblay–Dessaint's polarization resistance on the filtered current.
    Filter,
    /// One RC branch.
    Rc,
    /// Two RC branches (a fast and a slow one).
    Rc2,
    /// The filter and one RC branch.
    Both,
}

impl DynamicsFit {
    fn filter(self) -> bool {
        matches!(self, Self::Filter | Self::Both)
    }

    /// RC branches fitted.
    fn rc_branches(self) -> usize {
        match self {
            Self::Rc | Self::Both => 1,
            Self::Rc2 => 2,
            Self::None | Self::Filter => 0,
        }
    }

    /// Where branch `j`'s time constant starts and is pulled towards, s: one branch at
    /// [`PRIOR_TAU_RC_S`], two split into a fast and a slow one.
    fn rc_prior_tau_s(self, j: usize) -> f64 {
        match (self.rc_branches(), j) {
            (2, 0) => PRIOR_TAU_RC_FAST_S,
            (2, _) => PRIOR_TAU_RC_SLOW_S,
            _ => PRIOR_TAU_RC_S,
        }
    }
}

/// C rating assumed for estimate (60) when none is given, 1/h.
pub const DEFAULT_C_RATING: f64 = 5.0;

#[derive(Debug, Clone, Serialize)]
pub struct Prior {
    /// "datasheet" or "estimate (60)".
    pub source: &'static str,
    pub r0_ohm: f64,
    /// Standard deviation of ln R0 around the prior.
    pub sigma_ln: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct FileScore {
    pub path: String,
    pub points: usize,
    pub rms_mv: f64,
    pub max_mv: f64,
    /// Points the model cannot reach: its capacity ends before the data's.
    pub beyond_model_points: usize,
    pub mean_current_a: f64,
    /// A thermal cell against a log with its chamber's temperature: the RMS and maximum
    /// error of the cell temperature it predicts against the one measured, K, and the
    /// measured rise (maximum less first), K.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub temperature: Option<TemperatureScore>,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct TemperatureScore {
    pub rms_k: f64,
    pub max_k: f64,
    pub measured_rise_k: f64,
    pub predicted_rise_k: f64,
}

/// How well a thermal cell's temperature follows the one measured on it (a log with a
/// `chamber_k`); None for other cells and logs.
pub fn score_temperature(
    cell: &Cell,
    dynamics: Option<&Dynamics<Real>>,
    d: &Discharge,
) -> Option<TemperatureScore> {
    let dy = dynamics.filter(|dy| dy.is_thermal())?;
    d.chamber_k?;
    let all: Vec<usize> = (0..d.len()).collect();
    let model: Vec<f64> = replay(cell.coefficients(), dy, d, &all)
        .into_iter()
        .map(|(_, _, t)| t)
        .collect();
    let errors: Vec<f64> = model
        .iter()
        .zip(&d.temperature_k)
        .map(|(m, t)| m - t)
        .collect();
    let n = errors.len().max(1) as f64;
    let rise = |t: &[f64]| {
        t.iter().copied().fold(f64::NEG_INFINITY, f64::max) - t.first().copied().unwrap_or(0.0)
    };
    Some(TemperatureScore {
        rms_k: (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
        max_k: errors.iter().fold(0.0, |m: f64, e| m.max(e.abs())),
        measured_rise_k: rise(&d.temperature_k),
        predicted_rise_k: rise(&model),
    })
}

#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    pub params: CellParams,
    pub files: Vec<FileScore>,
    pub resistance_prior: Prior,
    /// Distinct discharge currents in the data; below 2, `r0_ohm` and `peukert_p` come
    /// from their priors.
    pub distinct_currents: usize,
    pub evaluations: usize,
    pub termination: String,
    /// The dynamics fitted, when asked for.
    pub dynamics: Option<Dynamics<Real>>,
    /// What the data could not decide and where a parameter was held.
    pub notes: Vec<String>,
    /// One standard deviation of each fitted parameter (the cell file's names), from the
    /// Jacobian at the solution and the residuals' own scatter; held parameters are absent.
    pub uncertainty: Vec<(String, f64)>,
}

/// How θ maps to coefficients: `[E0, ln K0, ln A, ln B, ln C, ln Q0]`, then `ln R0`
/// unless the resistance is fixed, then `s` with `p = 1 + s²` unless `p` is fixed, then
/// `α, β, γ, δ` as `2·10⁴ K·σ(θ)`, `2·10⁴ K·σ(θ)`, `0.1·Q0·tanh(θ)`, `0.01 V/K·tanh(θ)`
/// (the ranges a cell accepts, so no fit can leave them) when the logs span
/// temperatures, then the dynamics.
#[derive(Debug, Clone)]
struct Problem<'a> {
    files: Vec<(&'a Discharge, Vec<usize>, f64)>,
    theta: DVector<f64>,
    fixed_r: Option<f64>,
    fixed_p: Option<f64>,
    prior_ln_r: f64,
    prior_sigma_ln_r: f64,
    t0: f64,
    /// The lowest `E0` a valid cell may have (above its cutoff), V: the fit is held above
    /// it by a steep penalty, so it never ends on a cell the core refuses.
    e0_floor_v: f64,
    /// Whether the temperature terms α, β, γ (56)(57)(59) and E0's δ are fitted (logs at
    /// two or more temperatures); else 0.
    temperature: bool,
    /// Whether δ is fitted too ([`E0_SLOPE_TEMPERATURES`] or more); else held at 0.
    e0_slope: bool,
    /// Dynamics fitted, their parameters after the static ones.
    dynamics: DynamicsFit,
    /// How far ln τ may leave its prior: [`SIGMA_LN_TAU`], or next to nothing when no log's
    /// current changes (a time constant is then not in the data).
    sigma_ln_tau: f64,
    /// Whether the cell's heat capacity and thermal resistance are fitted (after the
    /// dynamics: ln C, ln Rth).
    thermal: bool,
}

/// `max·σ(x)`: from 0 to `max`, like `exp(x)` well below it (so a prior on `x` reads as
/// one on the value's logarithm there).
fn bounded_ln(x: f64, max: f64) -> f64 {
    max / (1.0 + max * (-x).exp())
}

/// Where a thermal fit starts and what it is pulled towards: an 18650's heat capacity
/// (45 g at ~1 kJ/(kg·K)) and free convection from its surface, each within a factor of ten.
const PRIOR_HEAT_CAPACITY_J_PER_K: f64 = 45.0;
const PRIOR_THERMAL_RESISTANCE_K_PER_W: f64 = 15.0;

/// The largest Arrhenius constant a cell accepts, K; γ within ±10 % of Q0 per kelvin.
const MAX_ARRHENIUS_K: f64 = 2e4;
const MAX_GAMMA_PER_Q0: f64 = 0.1;
/// The largest change of E0 with temperature a fit gives, V/K: lithium-ion cells'
/// entropic coefficients lie within a few tenths of a millivolt per kelvin.
const MAX_E0_V_PER_K: f64 = 0.001;
/// Temperatures needed before E0's slope δ is fitted: at two, δ trades against E0 and the
/// Arrhenius terms (on the Panasonic 25 + 10 °C logs a free δ took the 0 °C prediction
/// from 39.6 to 45.4 mV).
const E0_SLOPE_TEMPERATURES: usize = 3;
/// Where the temperature terms start: σ(−4)·2·10⁴ ≈ 360 K, γ = 0, δ = 0.
const TEMPERATURE_START: [f64; 4] = [-4.0, -4.0, 0.0, 0.0];
/// How steeply `E0` is held above its floor: a millivolt under it weighs as one
/// residual of [`SIGMA_V`]·5.
const E0_FLOOR_SIGMA_V: f64 = 0.001;
/// `E0` stays this far above the cutoff, V.
const E0_ABOVE_CUTOFF_V: f64 = 0.05;
/// Two logs are at different temperatures when their means differ by this, K.
const DISTINCT_TEMPERATURE_K: f64 = 5.0;

const SIGMA_P: f64 = 0.05;
/// Weak priors that keep the dynamics where one file's data leave them loose: ln τ (s)
/// around these, within a factor of ten either way.
const PRIOR_TAU_FILTER_S: f64 = 30.0;
const PRIOR_TAU_RC_S: f64 = 300.0;
const PRIOR_TAU_RC_FAST_S: f64 = 20.0;
const PRIOR_TAU_RC_SLOW_S: f64 = 600.0;
const SIGMA_LN_TAU: f64 = std::f64::consts::LN_10;

impl Problem<'_> {
    fn ln_r(&self, th: &DVector<f64>) -> f64 {
        self.fixed_r.map_or_else(|| th[6], f64::ln)
    }

    fn s_index(&self) -> usize {
        if self.fixed_r.is_some() { 6 } else { 7 }
    }

    fn coefficients(&self, th: &DVector<f64>) -> Coefficients<f64> {
        let p = self
            .fixed_p
            .unwrap_or_else(|| 1.0 + th[self.s_index()].powi(2));
        Coefficients {
            e0: th[0],
            k0: th[1].exp(),
            a: th[2].exp(),
            b: th[3].exp(),
            c: th[4].exp(),
            r0: self.ln_r(th).exp(),
            q0: th[5].exp(),
            p,
            h: 1.0,
            t0: self.t0,
            alpha: self.temperature_term(th, 0),
            beta: self.temperature_term(th, 1),
            gamma: self.temperature_term(th, 2),
            e0_t: self.temperature_term(th, 3),
        }
    }

    /// Each fitted parameter's standard deviation: `s²·(JᵀJ)⁻¹` in θ (`s²` the residuals'
    /// mean square over the degrees of freedom), carried to the parameter through the
    /// derivative of its transform. A direction the data do not determine comes out as a
    /// large σ, not as an error.
    fn uncertainty(&self) -> Vec<(String, f64)> {
        let r = self.residuals_at(&self.theta);
        let j = jacobian(|t| self.residuals_at(t), &self.theta);
        let Some(c) = covariance(&j, r.norm_squared(), r.len(), self.theta.len(), 1e-12) else {
            return vec![];
        };
        let sd = |k: usize| c[(k, k)].max(0.0).sqrt();
        let th = &self.theta;
        let logistic = |x: f64| 1.0 / (1.0 + (-x).exp());
        let mut out = vec![("e0_v".to_string(), sd(0))];
        for (k, name) in [
            (1, "k0_v"),
            (2, "a_v"),
            (3, "b_per_ah"),
            (4, "c_v_per_ah"),
            (5, "capacity_ah"),
        ] {
            out.push((name.into(), th[k].exp() * sd(k)));
        }
        if self.fixed_r.is_none() {
            out.push(("r0_ohm".into(), th[6].exp() * sd(6)));
        }
        if self.fixed_p.is_none() {
            let k = self.s_index();
            out.push(("peukert_p".into(), 2.0 * th[k].abs() * sd(k)));
        }
        let k = self.temperature_index();
        if self.temperature {
            for (j, name) in [(0, "alpha_k"), (1, "beta_k")] {
                let g = logistic(th[k + j]);
                out.push((name.into(), MAX_ARRHENIUS_K * g * (1.0 - g) * sd(k + j)));
            }
            let t = th[k + 2].tanh();
            out.push((
                "gamma_ah_per_k".into(),
                MAX_GAMMA_PER_Q0 * th[5].exp() * (1.0 - t * t) * sd(k + 2),
            ));
        }
        if self.e0_slope {
            let t = th[k + 3].tanh();
            out.push((
                "e0_v_per_k".into(),
                MAX_E0_V_PER_K * (1.0 - t * t) * sd(k + 3),
            ));
        }
        let mut k = self.dynamics_index();
        let mut names: Vec<[String; 2]> = vec![];
        if self.dynamics.filter() {
            names.push(["polarization_ohm".into(), "polarization_tau_s".into()]);
        }
        for j in 0..self.dynamics.rc_branches() {
            names.push([format!("rc_ohm[{j}]"), format!("rc_tau_s[{j}]")]);
        }
        for pair in names {
            for (j, name) in pair.into_iter().enumerate() {
                out.push((name, th[k + j].exp() * sd(k + j)));
            }
            k += 2;
        }
        if self.thermal {
            for (j, (name, max)) in [
                ("heat_capacity_j_per_k", MAX_HEAT_CAPACITY_J_PER_K),
                ("thermal_resistance_k_per_w", MAX_THERMAL_RESISTANCE_K_PER_W),
            ]
            .iter()
            .enumerate()
            {
                let v = bounded_ln(th[k + j], *max);
                out.push(((*name).into(), v * (1.0 - v / max) * sd(k + j)));
            }
        }
        out
    }

    /// Index of the first temperature term.
    fn temperature_index(&self) -> usize {
        self.s_index() + usize::from(self.fixed_p.is_none())
    }

    /// α, β (K), γ (A·h/K) or δ (V/K), within the ranges a cell accepts.
    fn temperature_term(&self, th: &DVector<f64>, k: usize) -> f64 {
        if !self.temperature || (k == 3 && !self.e0_slope) {
            return 0.0;
        }
        let x = th[self.temperature_index() + k];
        match k {
            2 => MAX_GAMMA_PER_Q0 * th[5].exp() * x.tanh(),
            3 => MAX_E0_V_PER_K * x.tanh(),
            _ => MAX_ARRHENIUS_K / (1.0 + (-x).exp()),
        }
    }

    /// Index of the first dynamic parameter.
    fn dynamics_index(&self) -> usize {
        self.temperature_index() + if self.temperature { 4 } else { 0 }
    }

    fn dynamics_of(&self, th: &DVector<f64>) -> Dynamics<f64> {
        let mut d = Dynamics::default();
        let mut k = self.dynamics_index();
        if self.dynamics.filter() {
            d.polarization_ohm = th[k].exp();
            d.polarization_tau_s = th[k + 1].exp();
            k += 2;
        }
        for j in 0..self.dynamics.rc_branches() {
            if let (Some(r), Some(tau)) = (d.rc_ohm.get_mut(j), d.rc_tau_s.get_mut(j)) {
                *r = th[k].exp();
                *tau = th[k + 1].exp();
            }
            k += 2;
        }
        if self.thermal {
            // Within the ranges a cell accepts (a logistic in ln), so no fit leaves them.
            d.heat_capacity_j_per_k = bounded_ln(th[k], MAX_HEAT_CAPACITY_J_PER_K);
            d.thermal_resistance_k_per_w = bounded_ln(th[k + 1], MAX_THERMAL_RESISTANCE_K_PER_W);
        }
        d
    }

    /// Whether residuals come from the time-stepped replay (any state to carry).
    fn sequential(&self) -> bool {
        self.dynamics != DynamicsFit::None || self.thermal
    }

    fn residuals_at(&self, th: &DVector<f64>) -> DVector<f64> {
        let c = self.coefficients(th);
        let mut r = Vec::new();
        if self.sequential() {
            let dy = self.dynamics_of(th);
            for (d, idx, w) in &self.files {
                // A measured cell temperature beside a chamber's: the heating is fitted to
                // it as well as to the voltage.
                let measured_t = self.thermal && d.chamber_k.is_some();
                for (k, (v, _, t)) in idx.iter().zip(replay(&c, &dy, d, idx)) {
                    r.push(w * (v - d.voltage_v[*k]) / SIGMA_V);
                    if measured_t {
                        r.push(w * (t - d.temperature_k[*k]) / SIGMA_T_K);
                    }
                }
            }
            let mut k = self.dynamics_index();
            let taus = self
                .dynamics
                .filter()
                .then_some(PRIOR_TAU_FILTER_S)
                .into_iter()
                .chain((0..self.dynamics.rc_branches()).map(|j| self.dynamics.rc_prior_tau_s(j)));
            for tau in taus {
                r.push((th[k + 1] - tau.ln()) / self.sigma_ln_tau);
                k += 2;
            }
            if self.thermal {
                r.push((th[k] - PRIOR_HEAT_CAPACITY_J_PER_K.ln()) / SIGMA_LN_TAU);
                r.push((th[k + 1] - PRIOR_THERMAL_RESISTANCE_K_PER_W.ln()) / SIGMA_LN_TAU);
            }
        } else {
            for (d, idx, w) in &self.files {
                for &k in idx {
                    let (q, i, t) = (d.capacity_ah[k], d.current_a[k], d.temperature_k[k]);
                    let qmax = c.max_capacity_ah(i, t);
                    let (qe, penalty) = clamp_to_capacity(q, qmax);
                    let v = c.equilibrium_v(qe, qmax, t) - c.resistance_ohm(t) * i;
                    r.push(w * (v - penalty - d.voltage_v[k]) / SIGMA_V);
                }
            }
        }
        r.push((self.e0_floor_v - th[0]).max(0.0) / E0_FLOOR_SIGMA_V);
        if self.fixed_r.is_none() {
            r.push((th[6] - self.prior_ln_r) / self.prior_sigma_ln_r);
        }
        if self.fixed_p.is_none() {
            r.push(th[self.s_index()].powi(2) / SIGMA_P);
        }
        // Terms held at 0 inside the block: their θ pinned where they start.
        let k = self.temperature_index();
        if self.temperature && !self.e0_slope {
            r.push(th[k + 3] * 1e3);
        }
        DVector::from_vec(
            r.into_iter()
                .map(|x| if x.is_finite() { x } else { 1e6 })
                .collect(),
        )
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

/// Beyond the model's capacity the equations are singular: the capacity used (A·h) to
/// evaluate them at — clamped just short of `Q` — and a penalty (V) that grows with the
/// overshoot, so a fit's objective stays continuous and pushes the capacity out.
fn clamp_to_capacity(q_ah: f64, max_capacity_ah: f64) -> (f64, f64) {
    let q_clamp = 0.999 * max_capacity_ah;
    if q_ah > q_clamp {
        (q_clamp, 10.0 * (q_ah - q_clamp) / max_capacity_ah)
    } else {
        (q_ah, 0.0)
    }
}

/// The model's voltage at the samples `at` (ascending) of `d`, the dynamics stepped
/// through every sample with the log's own current, time and temperature (a gap in the
/// log is a rest the cell has recovered from), each with whether it lies within the
/// model's capacity (past it, [`clamp_to_capacity`]'s clamp and penalty are applied), and
/// the cell's temperature there (K). A thermal cell heats from the log's `chamber_k` when
/// it has one (the log's temperature is then the cell's measured one), else from the
/// log's temperature as the ambient.
fn replay<S: Scalar>(
    c: &Coefficients<S>,
    dy: &Dynamics<S>,
    d: &Discharge,
    at: &[usize],
) -> Vec<(f64, bool, f64)> {
    let mut out = Vec::with_capacity(at.len());
    let mut state = DynamicState::<S>::rest();
    let mut next = at.iter().peekable();
    let mut gaps = d.gaps.iter().peekable();
    let thermal = dy.is_thermal();
    // The losses over the step just ended, W: what heats a thermal cell.
    let mut heat = S::ZERO;
    for k in 0..d.len() {
        let Some(&&want) = next.peek() else { break };
        let i = S::of(d.current_a[k]);
        let ambient = S::of(match d.chamber_k {
            Some(t) if thermal => t,
            _ => d.temperature_k[k],
        });
        let gap = gaps.peek() == Some(&&k);
        let t = if gap {
            gaps.next();
            // A rest long enough to be a gap: back at rest and at the ambient, or where the
            // cell's temperature was measured.
            state = DynamicState::rest();
            if thermal && d.chamber_k.is_some() {
                state.temperature_k = S::of(d.temperature_k[k]);
            }
            dy.cell_temperature_k(&state, ambient)
        } else if k > 0 {
            let dt = S::of(d.time_s[k] - d.time_s[k - 1]);
            dy.advance(c, &mut state, i, ambient, heat, dt)
        } else {
            // A log with its chamber's temperature starts the cell where it was measured
            // (a cell still cooling to the chamber, say), not at the chamber's.
            if thermal && d.chamber_k.is_some() {
                state.temperature_k = S::of(d.temperature_k[k]);
            }
            dy.cell_temperature_k(&state, ambient)
        };
        if k != want && !thermal {
            continue;
        }
        let q = d.capacity_ah[k];
        let qmax = c.max_capacity_ah(i, t).to_f64();
        let (qe, penalty) = clamp_to_capacity(q.max(0.0), qmax);
        let (qs, qm) = (S::of(qe), S::of(qmax));
        heat = dy.heat_w(c, &state, i, t, qs, qm);
        if k != want {
            continue;
        }
        next.next();
        let drop = c.resistance_ohm(t) * i + dy.overpotential_v(&state, qs, qm);
        let v = c.equilibrium_v(qs, qm, t) - drop;
        out.push((v.to_f64() - penalty, q < 0.999 * qmax, t.to_f64()));
    }
    out
}

/// The model's voltage at every sample of `d` through the dynamics (a charging current
/// included), on the core's scalar as a mission would; None past the model's capacity.
pub fn predict_dynamic(cell: &Cell, dy: &Dynamics<Real>, d: &Discharge) -> Vec<Option<f64>> {
    let all: Vec<usize> = (0..d.len()).collect();
    replay(cell.coefficients(), dy, d, &all)
        .into_iter()
        .map(|(v, within, _)| (within && v.is_finite()).then_some(v))
        .collect()
}

fn thin(n: usize) -> Vec<usize> {
    if n <= FIT_POINTS {
        return (0..n).collect();
    }
    (0..FIT_POINTS)
        .map(|k| k * (n - 1) / (FIT_POINTS - 1))
        .collect()
}

/// ln τ's prior width when it is held.
const HELD_SIGMA_LN_TAU: f64 = 1e-6;

/// Whether a log's current changes (pulses, a drive cycle, a rest): its samples spread
/// by more than 5 % of their mean, or it stops.
fn current_changes(d: &Discharge) -> bool {
    let mean = d.mean_current_a();
    let var = d.current_a.iter().map(|i| (i - mean).powi(2)).sum::<f64>() / d.len() as f64;
    var.sqrt() > 0.05 * mean.abs().max(1e-3)
}

fn distinct_temperatures(files: &[Discharge]) -> usize {
    let mut means: Vec<f64> = files
        .iter()
        .map(|d| d.temperature_k.iter().sum::<f64>() / d.len() as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    means.dedup_by(|b, a| *b - *a < DISTINCT_TEMPERATURE_K);
    means.len()
}

fn distinct_currents(files: &[Discharge]) -> usize {
    let mut means: Vec<f64> = files.iter().map(Discharge::mean_current_a).collect();
    means.sort_by(f64::total_cmp);
    let mut count = 0;
    let mut last = f64::NEG_INFINITY;
    for m in means {
        if m > last * DISTINCT_CURRENT_RATIO || count == 0 {
            count += 1;
            last = m;
        }
    }
    count
}

/// Fits one cell to all `files` at once.
pub fn fit(files: &[Discharge], opts: &FitOptions) -> anyhow::Result<FitReport> {
    anyhow::ensure!(!files.is_empty(), "no discharge files to fit");
    anyhow::ensure!(
        opts.weights.is_empty() || opts.weights.len() == files.len(),
        "{} weights for {} files: give one per file, in order",
        opts.weights.len(),
        files.len()
    );
    if let Some(w) = opts
        .weights
        .iter()
        .find(|w| !(w.is_finite() && **w > 0.0 && **w <= 1e3))
    {
        anyhow::bail!("weight {w} outside (0, 1000]");
    }
    let lowest = files
        .iter()
        .min_by(|a, b| a.mean_current_a().total_cmp(&b.mean_current_a()))
        .ok_or_else(|| anyhow::anyhow!("no discharge files"))?;
    let q_data = lowest.total_capacity_ah();
    anyhow::ensure!(
        q_data > 0.0,
        "{}: no charge was drawn",
        lowest.path.display()
    );
    let q_start = opts.nominal_capacity_ah.unwrap_or(q_data).max(q_data) * 1.02;
    let v_min = files
        .iter()
        .flat_map(|d| d.voltage_v.iter().copied())
        .fold(f64::INFINITY, f64::min);
    let cutoff = opts.cutoff_v.unwrap_or((v_min * 100.0).floor() / 100.0);
    let c_rating = opts.c_rating_per_h.unwrap_or(DEFAULT_C_RATING);
    let mid = lowest.len() / 2;
    let v_mid = lowest.voltage_v[mid];
    let i_low = lowest.mean_current_a();
    let t0 = files
        .iter()
        .map(|d| d.temperature_k.iter().sum::<f64>() / d.len() as f64)
        .sum::<f64>()
        / files.len() as f64;
    let e0_guess = v_mid + 0.05;
    let prior = match opts.resistance_ohm {
        Some(r) => Prior {
            source: "datasheet",
            r0_ohm: r,
            sigma_ln: 1.5f64.ln(),
        },
        None => Prior {
            source: "estimate (60)",
            r0_ohm: ((e0_guess - cutoff)
                / (opts.nominal_capacity_ah.unwrap_or(q_start) * c_rating))
                .max(1e-4),
            sigma_ln: 2.0f64.ln(),
        },
    };
    let n_currents = distinct_currents(files);
    let one_current = n_currents < 2;
    let fixed_r = one_current.then_some(prior.r0_ohm);
    let fixed_p = opts.peukert_p.or(one_current.then_some(1.0));
    let v0 = lowest.voltage_v[0];
    let a_guess = (v0 - lowest.voltage_v[lowest.len() / 10]).max(0.02);
    let weights: Vec<f64> = {
        let sizes: Vec<usize> = files.iter().map(|d| thin(d.len()).len()).collect();
        let mean = sizes.iter().sum::<usize>() as f64 / sizes.len() as f64;
        sizes
            .iter()
            .enumerate()
            .map(|(k, &n)| {
                (mean / n as f64).sqrt() * opts.weights.get(k).copied().unwrap_or(1.0).sqrt()
            })
            .collect()
    };
    let base = Problem {
        files: files
            .iter()
            .zip(&weights)
            .map(|(d, &w)| (d, thin(d.len()), w))
            .collect(),
        theta: DVector::zeros(0),
        fixed_r,
        fixed_p,
        prior_ln_r: prior.r0_ohm.ln(),
        prior_sigma_ln_r: prior.sigma_ln,
        t0,
        e0_floor_v: (cutoff + E0_ABOVE_CUTOFF_V).max(0.1),
        temperature: distinct_temperatures(files) >= 2,
        e0_slope: distinct_temperatures(files) >= E0_SLOPE_TEMPERATURES,
        dynamics: DynamicsFit::None,
        sigma_ln_tau: if files.iter().any(current_changes) {
            SIGMA_LN_TAU
        } else {
            HELD_SIGMA_LN_TAU
        },
        // Heating is fitted from the first start: the static optimum, found with the
        // chamber's temperature as the cell's, is a poor place to begin it.
        thermal: opts.thermal,
    };
    let mut best: Option<(Problem, f64, usize, String)> = None;
    let mut evaluations = 0;
    // Multi-start over the exponential zone's width: the one shape parameter LM
    // tends to get stuck on.
    for bq in [10.0, 30.0, 100.0] {
        let mut p = base.clone();
        let mut th = vec![
            e0_guess + prior.r0_ohm * i_low,
            0.02f64.ln(),
            a_guess.ln(),
            (bq / q_start).ln(),
            (0.05 / q_start).ln(),
            q_start.ln(),
        ];
        if fixed_r.is_none() {
            th.push(prior.r0_ohm.ln());
        }
        if fixed_p.is_none() {
            th.push(0.1);
        }
        if base.temperature {
            th.extend(TEMPERATURE_START);
        }
        if base.thermal {
            th.extend([
                PRIOR_HEAT_CAPACITY_J_PER_K.ln(),
                PRIOR_THERMAL_RESISTANCE_K_PER_W.ln(),
            ]);
        }
        p.theta = DVector::from_vec(th);
        let (Fit(p), report) = LevenbergMarquardt::new()
            .with_patience(200)
            .minimize(Fit(p));
        evaluations += report.number_of_evaluations;
        let obj = report.objective_function;
        if obj.is_finite() && best.as_ref().is_none_or(|b| obj < b.1) {
            best = Some((
                p,
                obj,
                report.number_of_evaluations,
                format!("{:?}", report.termination),
            ));
        }
    }
    let (mut p, _, _, mut termination) =
        best.ok_or_else(|| anyhow::anyhow!("the fit diverged from every start"))?;
    let mut dynamics = None;
    if opts.dynamics != DynamicsFit::None || opts.thermal {
        // From the first fit, the dynamics added (before the thermal terms, where θ keeps
        // them) and everything fitted together through the time-stepped replay.
        let r0 = p.ln_r(&p.theta).exp();
        let static_obj = 0.5 * p.residuals_at(&p.theta).norm_squared();
        let split = p.dynamics_index();
        let mut th: Vec<f64> = p.theta.iter().take(split).copied().collect();
        if opts.dynamics.filter() {
            th.extend([(0.5 * r0).ln(), PRIOR_TAU_FILTER_S.ln()]);
        }
        for j in 0..opts.dynamics.rc_branches() {
            th.extend([(0.5 * r0).ln(), opts.dynamics.rc_prior_tau_s(j).ln()]);
        }
        th.extend(p.theta.iter().skip(split).copied());
        let mut q = p.clone();
        q.dynamics = opts.dynamics;
        q.theta = DVector::from_vec(th);
        let (Fit(q), report) = LevenbergMarquardt::new()
            .with_patience(100)
            .minimize(Fit(q));
        evaluations += report.number_of_evaluations;
        let obj = 0.5 * q.residuals_at(&q.theta).norm_squared();
        anyhow::ensure!(
            obj.is_finite(),
            "the dynamics fit diverged ({:?})",
            report.termination
        );
        let dy = q.dynamics_of(&q.theta);
        let real_dy = Dynamics {
            polarization_ohm: Real::of(dy.polarization_ohm),
            polarization_tau_s: Real::of(dy.polarization_tau_s),
            rc_ohm: dy.rc_ohm.map(Real::of),
            rc_tau_s: dy.rc_tau_s.map(Real::of),
            heat_capacity_j_per_k: Real::of(dy.heat_capacity_j_per_k),
            thermal_resistance_k_per_w: Real::of(dy.thermal_resistance_k_per_w),
        };
        real_dy
            .validate()
            .map_err(|e| anyhow::anyhow!("the fitted dynamics are not valid: {e}"))?;
        termination = format!(
            "{termination}; dynamics: {:?} (objective {static_obj:.3e} static, {obj:.3e} dynamic)",
            report.termination
        );
        p = q;
        dynamics = Some(real_dy);
    }
    let c = p.coefficients(&p.theta);
    let uncertainty = p.uncertainty();
    let mut notes = vec![];
    let temperatures = distinct_temperatures(files);
    notes.push(if p.temperature {
        format!(
            "temperature terms fitted from {temperatures} temperatures: alpha {:.0} K, beta {:.0} K, gamma {:.4} Ah/K, {} ({})",
            c.alpha,
            c.beta,
            c.gamma,
            if p.e0_slope {
                format!("E0 {:+.2} mV/K", 1e3 * c.e0_t)
            } else {
                format!("e0_v_per_k held at 0 (fitted from {E0_SLOPE_TEMPERATURES} temperatures)")
            },
            if p.thermal {
                "the cell's own temperature a state, heated from the logs' chamber_c or, without it, their temperature"
            } else {
                "the logs' temperature taken as the cell's"
            }
        )
    } else {
        "one temperature: alpha_k, beta_k, gamma_ah_per_k and e0_v_per_k held at 0".into()
    });
    if p.dynamics != DynamicsFit::None && p.sigma_ln_tau == HELD_SIGMA_LN_TAU {
        notes.push(format!(
            "no log's current changes: the time constants are held at their defaults ({PRIOR_TAU_FILTER_S} s filter, {PRIOR_TAU_RC_S} s RC) and only the resistances fitted; a pulse test or a drive cycle determines them"
        ));
    }
    if c.e0 < p.e0_floor_v + 0.005 {
        notes.push(format!(
            "e0_v held at its floor {:.3} V (the cutoff + {E0_ABOVE_CUTOFF_V} V): the model cannot follow these logs with a cell the core accepts — cell temperatures that differ from the logged ones (self-heating in the cold) are the usual cause",
            p.e0_floor_v
        ));
    }
    let params = CellParams {
        c_v_per_ah: Real::of(c.c),
        r0_ohm: Some(Real::of(c.r0)),
        nominal_capacity_ah: opts.nominal_capacity_ah.map(Real::of),
        peukert_p: Real::of(c.p),
        reference_temperature_k: Real::of(t0),
        alpha_k: Real::of(c.alpha),
        beta_k: Real::of(c.beta),
        gamma_ah_per_k: Real::of(c.gamma),
        e0_v_per_k: Real::of(c.e0_t),
        ..CellParams::basic(
            Real::of(c.e0),
            Real::of(cutoff),
            Real::of(c.q0),
            Real::of(c.k0),
            Real::of(c.a),
            Real::of(c.b),
            Real::of(c_rating),
        )
    };
    let cell =
        Cell::new(params).map_err(|e| anyhow::anyhow!("the fitted cell is not valid: {e}"))?;
    Ok(FitReport {
        params,
        files: files
            .iter()
            .map(|d| score_with(&cell, dynamics.as_ref(), d))
            .collect(),
        resistance_prior: prior,
        distinct_currents: n_currents,
        evaluations,
        termination,
        dynamics,
        notes,
        uncertainty,
    })
}

/// The model's voltage at every sample of `d` (None where the model's capacity has ended).
pub fn predict(cell: &Cell, d: &Discharge) -> Vec<Option<f64>> {
    (0..d.len())
        .map(|k| {
            cell.voltage_v(
                Real::of(d.capacity_ah[k]),
                Real::of(d.current_a[k]),
                Real::of(d.temperature_k[k]),
            )
            .ok()
            .map(Scalar::to_f64)
        })
        .collect()
}

/// A model voltage below this fraction of the cutoff is past the model's domain (the
/// polarization term's singularity at `q → Q`), not a prediction to score.
const DOMAIN_FLOOR_OF_CUTOFF: f64 = 0.5;

/// [`predict`], or [`predict_dynamic`] for a cell with dynamics; a voltage the model only
/// reaches past its domain (below half the cutoff) is None, counted as beyond the model.
pub fn predict_with(
    cell: &Cell,
    dynamics: Option<&Dynamics<Real>>,
    d: &Discharge,
) -> Vec<Option<f64>> {
    let floor = DOMAIN_FLOOR_OF_CUTOFF * cell.cutoff_v().to_f64();
    let pred = match dynamics {
        Some(dy) => predict_dynamic(cell, dy, d),
        None => predict(cell, d),
    };
    pred.into_iter()
        .map(|v| v.filter(|&v| v >= floor))
        .collect()
}

/// RMS and maximum voltage error of `cell` against every sample of `d`, mV.
pub fn score(cell: &Cell, d: &Discharge) -> FileScore {
    score_with(cell, None, d)
}

/// [`score`] through the dynamics when a cell has them.
pub fn score_with(cell: &Cell, dynamics: Option<&Dynamics<Real>>, d: &Discharge) -> FileScore {
    let pred = predict_with(cell, dynamics, d);
    let mut sum = 0.0;
    let mut max: f64 = 0.0;
    let mut n = 0;
    for (p, v) in pred.iter().zip(&d.voltage_v) {
        if let Some(p) = p {
            let e = (p - v) * 1000.0;
            sum += e * e;
            max = max.max(e.abs());
            n += 1;
        }
    }
    FileScore {
        path: d.path.display().to_string(),
        points: d.len(),
        rms_mv: if n > 0 {
            (sum / n as f64).sqrt()
        } else {
            f64::NAN
        },
        max_mv: max,
        beyond_model_points: d.len() - n,
        mean_current_a: d.mean_current_a(),
        temperature: score_temperature(cell, dynamics, d),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// The cell the synthetic logs are made with: an 18650-like 2.6 A·h, its resistance's
    /// Arrhenius constant `beta` (K) and E0's temperature slope `e0_t` (V/K) given.
    fn truth(beta: f64, e0_t: f64) -> Coefficients<f64> {
        Coefficients {
            e0: 3.7,
            k0: 0.02,
            a: 0.4,
            b: 3.0,
            c: 0.01,
            r0: 0.05,
            q0: 2.6,
            p: 1.0,
            h: 1.0,
            t0: 298.15,
            alpha: 0.0,
            beta,
            gamma: 0.0,
            e0_t,
        }
    }

    /// A log made by the model itself: a 3 A discharge at an ambient temperature, the
    /// cell heated by its losses (45 J/K behind 15 K/W) and its resistance following a
    /// β of 3000 K. Sampled every 5 s for 50 min.
    fn synthetic(ambient_k: f64, truth: &Coefficients<f64>, dy: &Dynamics<f64>) -> Discharge {
        let n = 600;
        let time_s: Vec<f64> = (0..n).map(|k| 5.0 * k as f64).collect();
        let current_a = vec![3.0; n];
        let capacity_ah: Vec<f64> = time_s.iter().map(|t| 3.0 * t / 3600.0).collect();
        let mut d = Discharge {
            path: PathBuf::from(format!("synthetic_{ambient_k}.csv")),
            time_s,
            current_a,
            voltage_v: vec![0.0; n],
            temperature_k: vec![ambient_k; n],
            capacity_ah,
            pack: (1, 1),
            gaps: vec![],
            gap_charge_given: false,
            chamber_k: None,
        };
        let all: Vec<usize> = (0..n).collect();
        d.voltage_v = replay(truth, dy, &d, &all)
            .into_iter()
            .map(|(v, _, _)| v)
            .collect();
        d
    }

    #[test]
    fn a_thermal_fit_recovers_the_heating_the_log_was_made_with() {
        let truth = truth(3000.0, 0.0);
        let dy = Dynamics {
            heat_capacity_j_per_k: 45.0,
            thermal_resistance_k_per_w: 15.0,
            ..Dynamics::default()
        };
        let files = [
            synthetic(298.15, &truth, &dy),
            synthetic(263.15, &truth, &dy),
        ];
        // The cold log's losses (about 1.7 W at first, R0 tripled by the cold) heat it by
        // tens of kelvin over its 675 s time constant: what the static model, taking the
        // ambient as the cell's temperature, cannot follow.
        let opts = FitOptions {
            nominal_capacity_ah: Some(2.5),
            cutoff_v: Some(2.5),
            resistance_ohm: Some(0.05),
            ..FitOptions::default()
        };
        let cold = |r: &FitReport| r.files.get(1).map_or(f64::NAN, |f| f.rms_mv);
        let flat = fit(&files, &opts).unwrap();
        let warm = fit(
            &files,
            &FitOptions {
                thermal: true,
                ..opts
            },
        )
        .unwrap();
        let d = warm.dynamics.unwrap();
        // Measured: 22.1 mV without the heating, 0.14 mV with it; C 51.6 J/K, Rth 13.9 K/W.
        assert!(
            cold(&warm) < 1.0 && cold(&flat) > 10.0,
            "{} mV thermal, {} mV not",
            cold(&warm),
            cold(&flat)
        );
        let tau = d.heat_capacity_j_per_k * d.thermal_resistance_k_per_w;
        assert!(
            (tau - 675.0).abs() < 0.1 * 675.0,
            "thermal time constant {tau} s"
        );
    }

    #[test]
    fn three_temperatures_fit_e0s_slope_and_two_hold_it() {
        // Made with δ = −0.4 mV/K (E0 12 mV higher at 5 °C than at 35 °C) and β 2000 K.
        let truth = truth(2000.0, -4e-4);
        let dy = Dynamics::default();
        let opts = FitOptions {
            nominal_capacity_ah: Some(2.5),
            cutoff_v: Some(2.5),
            resistance_ohm: Some(0.05),
            ..FitOptions::default()
        };
        // At one current an E0 shift and a resistance shift are the same offset; 3 A and
        // 2 A in turn, 5 min each, tell them apart (to 80 % of the capacity).
        let files: Vec<Discharge> = [308.15, 298.15, 278.15]
            .iter()
            .map(|&t| {
                let mut d = synthetic(t, &truth, &dy);
                d.current_a = (0..d.len())
                    .map(|k| if (k / 60) % 2 == 0 { 3.0 } else { 2.0 })
                    .collect();
                let mut q = 0.0;
                d.capacity_ah = (0..d.len())
                    .map(|k| {
                        if k > 0 {
                            q += d.current_a[k] * (d.time_s[k] - d.time_s[k - 1]) / 3600.0;
                        }
                        q
                    })
                    .collect();
                let all: Vec<usize> = (0..d.len()).collect();
                d.voltage_v = replay(&truth, &dy, &d, &all)
                    .into_iter()
                    .map(|(v, _, _)| v)
                    .collect();
                d
            })
            .collect();
        let three = fit(&files, &opts).unwrap();
        let delta = three.params.e0_v_per_k.to_f64();
        // Measured: −0.47 mV/K. The static fit itself stops 1.5–1.9 mV RMS short of these
        // noise-free logs (K and C trade), which is what leaves δ 20 % off.
        assert!((delta + 4e-4).abs() < 1e-4, "δ {delta} V/K");
        let two = fit(&files[..2], &opts).unwrap();
        assert_eq!(two.params.e0_v_per_k, 0.0);
        assert!(
            two.notes.iter().any(|n| n.contains("e0_v_per_k held at 0")),
            "{:?}",
            two.notes
        );
    }
}
