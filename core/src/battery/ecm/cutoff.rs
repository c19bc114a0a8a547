//! The cutoff search of [`EcmParams::to_cutoff`], resumable: an estimator runs it a few
//! steps per sample, within its budget, and a mission to its end at once, the same steps
//! and bisections either way.

use super::{CUTOFF_BISECTIONS, CUTOFF_STEPS, EcmParams, EcmState, ReadTables, ToCutoff, invalid};
use crate::Real;
use crate::error::BatteryError;
use crate::math::Scalar;

/// A constant-current discharge from a state to the cutoff, part way.
#[derive(Debug, Clone, Copy)]
pub struct CutoffRun<S> {
    state: EcmState<S>,
    current_a: S,
    /// The current the cutoff is checked at (A): the load's own, or the peaks a varying
    /// load reaches on top of its mean (the cutoff comes in a peak).
    peak_a: S,
    /// The share of the fast branch's settled voltage a peak adds (its length's).
    fast_share: S,
    ambient_k: S,
    dt_s: S,
    /// The state of charge (on the rated capacity) below which the tables' empty end
    /// ends the run.
    lowest: f64,
    steps: u32,
    v_prev: f64,
    /// The bisection of the step that crossed: its bracket (fractions of the step), the
    /// voltages at its upper end (at the current; at the peak) and the bisections done.
    bisect: Option<(f64, f64, (f64, S), u32)>,
    /// Steps across the full charge and bisections of the last.
    steps_full: u32,
    bisections: u32,
    done: bool,
    pub(super) answer: ToCutoff,
}

impl<S: Scalar> CutoffRun<S> {
    /// A run from `from` at `current_a` (A, > 0) and the ambient `ambient_k` (K), its
    /// tables read through `tables`; done at once when the voltage is at the cutoff.
    /// [`CUTOFF_STEPS`] steps across the full charge, 24 bisections of the last.
    pub fn start(
        cell: &EcmParams<S>,
        tables: &impl ReadTables<S>,
        from: &EcmState<S>,
        current_a: S,
        ambient_k: S,
    ) -> Result<Self, BatteryError> {
        Self::start_with(
            cell,
            tables,
            from,
            (current_a, ambient_k),
            (CUTOFF_STEPS, CUTOFF_BISECTIONS),
        )
    }

    /// [`Self::start`] with `steps` across the full charge and `bisections` of the last
    /// (coarser for an estimator's budget: each step is exact for the branches whatever
    /// its length).
    pub fn start_with(
        cell: &EcmParams<S>,
        tables: &impl ReadTables<S>,
        from: &EcmState<S>,
        (current_a, ambient_k): (S, S),
        (steps, bisections): (u32, u32),
    ) -> Result<Self, BatteryError> {
        let steps_full = steps.max(1);
        if !(current_a.is_finite() && ambient_k.is_finite()) {
            return Err(BatteryError::NonFiniteInput {
                field: "current_a or temperature_k",
            });
        }
        if current_a <= S::ZERO {
            return Err(invalid(
                "current_a",
                Real::of(current_a.to_f64()),
                Real::MIN_POSITIVE,
                Real::INFINITY,
            ));
        }
        let i = current_a.to_f64();
        // Steps of the rated capacity: the run may go past the accessible one.
        let q_full = tables.rated_ah(cell).to_f64();
        let dt_s = S::of(q_full / f64::from(steps_full) * 3600.0 / i);
        let (v0, held) = cell.terminal_v_on(tables, from, current_a, ambient_k);
        Ok(Self {
            state: *from,
            current_a,
            peak_a: current_a,
            fast_share: S::ZERO,
            ambient_k,
            dt_s,
            lowest: cell.soc_axis().first().copied().unwrap_or(S::ZERO).to_f64() - 0.1,
            steps: 0,
            v_prev: v0.to_f64(),
            bisect: None,
            steps_full,
            bisections: bisections.max(1),
            done: v0 <= cell.cutoff_v,
            answer: ToCutoff {
                charge_ah: 0.0,
                energy_wh: 0.0,
                time_s: 0.0,
                reached_cutoff: true,
                held,
            },
        })
    }

    /// The run with the cutoff checked at `peak_a` (A, above the run's current: a varying
    /// load's peaks), which charge the fast branch by `fast_share` (0–1) of the way to its
    /// settled voltage; the charge and energy still drawn at the run's current.
    pub fn with_peak(
        mut self,
        cell: &EcmParams<S>,
        tables: &impl ReadTables<S>,
        (peak_a, fast_share): (S, S),
    ) -> Self {
        if peak_a.is_finite() && peak_a > self.current_a {
            self.peak_a = peak_a;
            self.fast_share = fast_share.max(S::ZERO).min(S::ONE);
            let peak = (peak_a, self.fast_share);
            let (_, w, _) =
                cell.terminal_pair_on(tables, &self.state, self.current_a, peak, self.ambient_k);
            self.done = self.done || w <= cell.cutoff_v;
        }
        self
    }

    /// At most `work` steps or bisections more; the answer once the run has it.
    pub fn advance(
        &mut self,
        cell: &EcmParams<S>,
        tables: &impl ReadTables<S>,
        work: u32,
    ) -> Option<ToCutoff> {
        let (cutoff, i) = (cell.cutoff_v, self.current_a.to_f64());
        let (current, ambient) = (self.current_a, self.ambient_k);
        let peak = (self.peak_a, self.fast_share);
        let mut work = work;
        while !self.done && work > 0 {
            work -= 1;
            if let Some((lo, hi, v_end, k)) = self.bisect {
                let mid = 0.5 * (lo + hi);
                let mut probe = self.state;
                cell.step_on(tables, &mut probe, current, ambient, self.dt_s * S::of(mid));
                let (vm, wm, _) = cell.terminal_pair_on(tables, &probe, current, peak, ambient);
                let (lo, hi, v_end) = if wm <= cutoff {
                    (lo, mid, (vm.to_f64(), wm))
                } else {
                    (mid, hi, v_end)
                };
                if k + 1 < self.bisections {
                    self.bisect = Some((lo, hi, v_end, k + 1));
                    continue;
                }
                let part = self.dt_s.to_f64() * hi;
                let a = &mut self.answer;
                a.time_s += part;
                a.energy_wh += 0.5 * (self.v_prev + v_end.0) * i * part / 3600.0;
                a.charge_ah = a.time_s * i / 3600.0;
                self.done = true;
                break;
            }
            self.steps += 1;
            let mut next = self.state;
            cell.step_on(tables, &mut next, current, ambient, self.dt_s);
            let (v, w, h) = cell.terminal_pair_on(tables, &next, current, peak, ambient);
            self.answer.held = self.answer.held.with(h);
            if w <= cutoff {
                self.bisect = Some((0.0, 1.0, (v.to_f64(), w), 0));
                continue;
            }
            let dt = self.dt_s.to_f64();
            self.answer.time_s += dt;
            self.answer.energy_wh += 0.5 * (self.v_prev + v.to_f64()) * i * dt / 3600.0;
            self.v_prev = v.to_f64();
            self.state = next;
            // The tables' empty end: past the OCV's (on the rated capacity), whose fall
            // brings the cutoff; past the resistances' (on the capacity accessible at the
            // temperature, less when cold) they are held and the OCV still falls.
            let q = tables.rated_ah(cell).to_f64();
            let empty = S::of(1.0 - self.state.charge_used_ah / q).to_f64() < self.lowest;
            if empty || self.steps >= self.steps_full + self.steps_full / 10 {
                self.answer.charge_ah = self.answer.time_s * i / 3600.0;
                self.answer.reached_cutoff = false;
                self.done = true;
            }
        }
        self.done.then_some(self.answer)
    }
}
