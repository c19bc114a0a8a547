//! The autopilots' own remaining-battery arithmetic, written from their descriptions (our
//! code, not theirs) so that ours can be scored beside them on the same logs.
//!
//! - [`Px4`]: PX4's `src/lib/battery/battery.cpp`. The cell voltage compensated by `R·I`
//!   (`BAT1_R_INTERNAL`, or when it is negative an online recursive least-squares estimate
//!   of the open-circuit voltage and `R` with forgetting factor 0.95), filtered with
//!   τ = 1 s and mapped linearly between `BAT1_V_EMPTY` and `BAT1_V_CHARGED`; fused with
//!   the discharged charge as `SoC ← (1 − w)·SoC + w·SoC_v − Δq/BAT1_CAPACITY`,
//!   `w = 3·10⁻²·(1 − SoC_v)` a sample; remaining time `SoC·capacity/I_avg`, `I_avg`
//!   filtered with τ = 50 s from 15 A (PX4 updates it only while armed, and for fixed wings
//!   in level flight: a log replay is taken as armed and level throughout).
//! - [`ArduPilot`]: `AP_BattMonitor`: remaining by counting against `BATT_CAPACITY`, no
//!   voltage fusion; remaining time as its scripts compute it,
//!   `(capacity − reserve − consumed)/filtered current` (filtered here with τ = 10 s).

use super::Measurement;
use crate::Real;
use crate::math::{Scalar, r, wide};

/// What a baseline reports after a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Remaining {
    /// State of charge in [0, 1].
    pub state_of_charge: Real,
    /// Pack charge left, A·h.
    pub remaining_ah: Real,
    /// Time left at the averaged current, s (infinite at no current).
    pub remaining_s: Real,
}

/// `1 − exp(−dt/τ)`: a first-order filter's gain over a step.
fn gain(dt: Real, tau: Real) -> Real {
    1.0 - Scalar::exp(-dt / tau.max(1e-6))
}

fn time_left(remaining_ah: Real, current_a: Real) -> Real {
    if current_a > 1e-3 {
        remaining_ah * 3600.0 / current_a
    } else {
        Real::INFINITY
    }
}

/// PX4's parameters (the `BAT1_*` names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Px4Params {
    /// `BAT1_N_CELLS`.
    pub n_cells: u16,
    /// `BAT1_V_EMPTY`, `BAT1_V_CHARGED`: a cell's empty and full voltage, V.
    pub v_empty: Real,
    /// `BAT1_V_CHARGED`: a cell's full voltage, V.
    pub v_charged: Real,
    /// `BAT1_CAPACITY`, A·h (PX4 takes mA·h).
    pub capacity_ah: Real,
    /// `BAT1_R_INTERNAL`, Ω a cell; negative: estimated online.
    pub r_internal_ohm: Real,
}

/// PX4's estimate, fed sample by sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Px4 {
    p: Px4Params,
    last_t: Option<f64>,
    v_filtered: Real,
    i_average: Real,
    soc: Real,
    /// RLS on `V = OCV − R·I` (a cell): θ = (OCV, R), its covariance.
    theta: [Real; 2],
    cov: [[Real; 2]; 2],
    out: Remaining,
}

impl Px4 {
    /// PX4's estimator with parameters `p`, before its first sample.
    pub fn new(p: Px4Params) -> Self {
        Self {
            p,
            last_t: None,
            v_filtered: 0.0,
            i_average: 15.0,
            soc: 0.0,
            theta: [p.v_charged, 0.005],
            cov: [[10.0, 0.0], [0.0, 10.0]],
            out: Remaining::default(),
        }
    }

    /// The resistance the compensation uses, Ω a cell.
    pub fn resistance_ohm(&self) -> Real {
        if self.p.r_internal_ohm >= 0.0 {
            self.p.r_internal_ohm
        } else {
            self.theta[1].max(0.0)
        }
    }

    fn rls(&mut self, v_cell: Real, i: Real) {
        const LAMBDA: Real = 0.95;
        let phi = [1.0, -i];
        let [[a, b], [c, d]] = self.cov;
        let pphi = [a * phi[0] + b * phi[1], c * phi[0] + d * phi[1]];
        let denom = LAMBDA + phi[0] * pphi[0] + phi[1] * pphi[1];
        if !(denom.is_finite() && denom > 0.0) {
            return;
        }
        let k = [pphi[0] / denom, pphi[1] / denom];
        let err = v_cell - (phi[0] * self.theta[0] + phi[1] * self.theta[1]);
        self.theta = [self.theta[0] + k[0] * err, self.theta[1] + k[1] * err];
        // P ← (P − k·φᵀ·P)/λ, with φᵀ·P = (P·φ)ᵀ as P is symmetric.
        self.cov = [
            [(a - k[0] * pphi[0]) / LAMBDA, (b - k[0] * pphi[1]) / LAMBDA],
            [(c - k[1] * pphi[0]) / LAMBDA, (d - k[1] * pphi[1]) / LAMBDA],
        ];
    }

    /// The estimate after measurement `m`.
    pub fn update(&mut self, m: &Measurement) -> Remaining {
        if !(m.pack_voltage_v.is_finite() && m.pack_current_a.is_finite() && m.time_s.is_finite()) {
            return self.out;
        }
        let n = Real::from(self.p.n_cells.max(1));
        let i = m.pack_current_a;
        let v_cell = m.pack_voltage_v / n;
        let range = (self.p.v_charged - self.p.v_empty).max(1e-3);
        let v_empty = self.p.v_empty;
        let soc_of = move |v: Real| ((v - v_empty) / range).clamp(0.0, 1.0);
        match self.last_t {
            None => {
                self.v_filtered = v_cell;
                self.rls(v_cell, i);
                self.soc = soc_of(v_cell + self.resistance_ohm() * i);
            }
            Some(t0) => {
                let dt = r(m.time_s - t0);
                if dt <= 0.0 {
                    return self.out;
                }
                self.rls(v_cell, i);
                self.v_filtered += gain(dt, 1.0) * (v_cell - self.v_filtered);
                self.i_average += gain(dt, 50.0) * (i - self.i_average);
                let soc_v = soc_of(self.v_filtered + self.resistance_ohm() * i);
                let w = 3e-2 * (1.0 - soc_v);
                let used_ah = i.max(0.0) * dt / 3600.0;
                self.soc = ((1.0 - w) * self.soc + w * soc_v - used_ah / self.p.capacity_ah)
                    .clamp(0.0, 1.0);
            }
        }
        self.last_t = Some(m.time_s);
        let remaining_ah = self.soc * self.p.capacity_ah;
        self.out = Remaining {
            state_of_charge: self.soc,
            remaining_ah,
            remaining_s: time_left(remaining_ah, self.i_average),
        };
        self.out
    }
}

/// ArduPilot's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArduPilotParams {
    /// `BATT_CAPACITY`, A·h (ArduPilot takes mA·h).
    pub capacity_ah: Real,
    /// The reserve a script keeps back, A·h.
    pub reserve_ah: Real,
}

/// ArduPilot's estimate: counting against the set capacity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArduPilot {
    p: ArduPilotParams,
    last: Option<(f64, Real)>,
    consumed_ah: f64,
    i_filtered: Real,
    out: Remaining,
}

impl ArduPilot {
    /// ArduPilot's estimator with parameters `p`, before its first sample.
    pub fn new(p: ArduPilotParams) -> Self {
        Self {
            p,
            last: None,
            consumed_ah: 0.0,
            i_filtered: 0.0,
            out: Remaining::default(),
        }
    }

    /// The estimate after measurement `m`.
    pub fn update(&mut self, m: &Measurement) -> Remaining {
        if !(m.pack_current_a.is_finite() && m.time_s.is_finite()) {
            return self.out;
        }
        let i = m.pack_current_a;
        match self.last {
            None => self.i_filtered = i,
            Some((t0, i0)) => {
                let dt = r(m.time_s - t0);
                if dt <= 0.0 {
                    return self.out;
                }
                self.consumed_ah += wide(0.5 * (i0 + i) * dt) / 3600.0;
                self.i_filtered += gain(dt, 10.0) * (i - self.i_filtered);
            }
        }
        self.last = Some((m.time_s, i));
        let cap = self.p.capacity_ah;
        let left = (cap - r(self.consumed_ah)).max(0.0);
        let usable = (left - self.p.reserve_ah).max(0.0);
        self.out = Remaining {
            state_of_charge: (left / cap).clamp(0.0, 1.0),
            remaining_ah: usable,
            remaining_s: time_left(usable, self.i_filtered),
        };
        self.out
    }
}
