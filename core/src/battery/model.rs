//! The discharge equations (54)–(59), once, generic over the scalar.

use crate::Real;
use crate::error::BatteryError;
use crate::math::Scalar;

/// Below this C-rate Peukert's law (58) is evaluated at this C-rate: the law's
/// capacity grows without bound as the current falls to zero, which no cell does.
pub const PEUKERT_MIN_C_RATE: f64 = 0.05;

/// The cell is treated as exhausted once the capacity left, `Q − q`, is below this
/// fraction of `Q`: the polarization term `K·Q/(Q − q)` is singular at `q = Q`.
pub const EXHAUSTED_FRACTION: f64 = 1e-4;

/// Coefficients of one cell, in the units of the equations (V, A·h, Ω, K, h), with
/// ageing already applied to the capacity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients<S> {
    /// Constant voltage `E0`, V.
    pub e0: S,
    /// Polarization constant `K0` at `t0`, V.
    pub k0: S,
    /// Exponential-zone amplitude `A`, V.
    pub a: S,
    /// Exponential-zone rate `B`, 1/(A·h).
    pub b: S,
    /// Linear slope `C`, V/(A·h).
    pub c: S,
    /// Internal resistance `R0` at `t0`, Ω.
    pub r0: S,
    /// Rated capacity `Q0`, A·h.
    pub q0: S,
    /// Peukert exponent `p` (1: no Peukert effect).
    pub p: S,
    /// Rated discharge time `H`, h.
    pub h: S,
    /// Reference temperature `T0`, K.
    pub t0: S,
    /// Arrhenius constant of the polarization `α`, K.
    pub alpha: S,
    /// Arrhenius constant of the resistance `β`, K.
    pub beta: S,
    /// Capacity change with temperature `γ`, A·h/K.
    pub gamma: S,
    /// `E0`'s change with temperature `δ`, V/K.
    pub e0_t: S,
}

fn real<S: Scalar>(v: S) -> Real {
    Real::of(v.to_f64())
}

/// `value·exp(k·(1/T − 1/T0))`; exactly `value` when `k` is 0 (most cells), without
/// spending an exponential on it.
fn arrhenius<S: Scalar>(value: S, k: S, t: S, t0: S) -> S {
    if k == S::ZERO {
        value
    } else {
        value * (k * (S::ONE / t - S::ONE / t0)).exp()
    }
}

fn finite<S: Scalar>(v: S, field: &'static str) -> Result<S, BatteryError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(BatteryError::NonFiniteInput { field })
    }
}

impl<S: Scalar> Coefficients<S> {
    /// The current (A) that discharges the rated capacity in the rated time.
    pub fn rated_current_a(&self) -> S {
        self.q0 / self.h
    }

    /// Maximum capacity `Q` (A·h) at a discharge current (A) and temperature (K),
    /// (57)(58). May be ≤ 0 for extreme temperatures; callers check.
    pub fn max_capacity_ah(&self, current_a: S, temperature_k: S) -> S {
        let floor = self.rated_current_a() * S::of(PEUKERT_MIN_C_RATE);
        let i = current_a.max(floor);
        let qp = if self.p == S::ONE {
            self.q0
        } else {
            self.q0 * (self.q0 / (i * self.h)).powf(self.p - S::ONE)
        };
        qp + self.gamma * (temperature_k - self.t0)
    }

    /// `E0` (V) at a temperature (K): `E0 + δ·(T − T0)`; exactly `E0` when `δ` is 0.
    pub fn e0_v(&self, temperature_k: S) -> S {
        if self.e0_t == S::ZERO {
            self.e0
        } else {
            self.e0 + self.e0_t * (temperature_k - self.t0)
        }
    }

    /// Polarization constant `K` (V) at a temperature (K), (56).
    pub fn polarization_v(&self, temperature_k: S) -> S {
        arrhenius(self.k0, self.alpha, temperature_k, self.t0)
    }

    /// Internal resistance `R` (Ω) at a temperature (K), (59).
    pub fn resistance_ohm(&self, temperature_k: S) -> S {
        arrhenius(self.r0, self.beta, temperature_k, self.t0)
    }

    /// `Eq` (55) without the singularity checks, for a `q` the caller keeps below `Q`.
    pub fn equilibrium_v(&self, q_ah: S, max_capacity_ah: S, temperature_k: S) -> S {
        let k = self.polarization_v(temperature_k);
        self.e0_v(temperature_k) - k * max_capacity_ah / (max_capacity_ah - q_ah)
            + self.a * (-self.b * q_ah).exp()
            - self.c * q_ah
    }

    /// Terminal voltage `V = Eq − R·I` (54), V, at capacity used `q_ah` (A·h), discharge
    /// current `current_a` (A, ≥ 0) and temperature `temperature_k` (K).
    pub fn voltage_v(&self, q_ah: S, current_a: S, temperature_k: S) -> Result<S, BatteryError> {
        self.at(current_a, temperature_k)?.voltage_v(q_ah)
    }

    /// The cell at one current (A, ≥ 0) and temperature (K): everything in (54)–(59)
    /// that does not depend on the capacity used, evaluated once. Searches along the
    /// discharge curve (cutoff, inverse) then cost one exponential per step.
    pub fn at(&self, current_a: S, temperature_k: S) -> Result<OperatingPoint<S>, BatteryError> {
        let (i, t, qmax) = self.checked_capacity(current_a, temperature_k)?;
        Ok(OperatingPoint {
            offset_v: self.e0_v(t) - self.resistance_ohm(t) * i,
            k_v: self.polarization_v(t),
            a: self.a,
            b: self.b,
            c: self.c,
            max_capacity_ah: qmax,
        })
    }

    /// The current (A) and temperature (K) checked, and `Q` (A·h) at them.
    fn checked_capacity(&self, current_a: S, temperature_k: S) -> Result<(S, S, S), BatteryError> {
        let i = finite(current_a, "current_a")?;
        let t = finite(temperature_k, "temperature_k")?;
        if i < S::ZERO {
            return Err(BatteryError::NegativeCurrent { current_a: real(i) });
        }
        if t <= S::ZERO {
            return Err(BatteryError::InvalidParameter {
                field: "temperature_k",
                value: real(t),
                min: 0.0,
                max: Real::INFINITY,
            });
        }
        let qmax = self.max_capacity_ah(i, t);
        if !qmax.is_finite() || qmax <= S::ZERO {
            return Err(BatteryError::NoCapacity {
                capacity_ah: real(qmax),
            });
        }
        Ok((i, t, qmax))
    }
}

/// (54)(55) at capacity used `q_ah` (A·h), checked to be below `Q`: `offset_v` is
/// `E0 − R·I` (V), `exponential_v` gives `A·exp(−B·q)` (V) for the checked `q`.
fn discharge_v<S: Scalar>(
    q_ah: S,
    max_capacity_ah: S,
    offset_v: S,
    k_v: S,
    c: S,
    exponential_v: impl FnOnce(S) -> S,
) -> Result<S, BatteryError> {
    let q = finite(q_ah, "capacity_used_ah")?;
    if q < S::ZERO {
        return Err(BatteryError::NegativeCapacityUsed {
            capacity_used_ah: real(q),
        });
    }
    let qmax = max_capacity_ah;
    if qmax - q <= qmax * S::of(EXHAUSTED_FRACTION) {
        return Err(BatteryError::Exhausted {
            capacity_used_ah: real(q),
            max_capacity_ah: real(qmax),
        });
    }
    let v = offset_v - k_v * qmax / (qmax - q) + exponential_v(q) - c * q;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(BatteryError::NonFiniteResult)
    }
}

/// The cell at a fixed current and temperature; see [`Coefficients::at`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint<S> {
    /// `E0 − R·I`, V.
    offset_v: S,
    /// Polarization `K` at the temperature, V.
    k_v: S,
    a: S,
    b: S,
    c: S,
    /// Maximum capacity `Q` at this current and temperature, A·h.
    pub max_capacity_ah: S,
}

impl<S: Scalar> OperatingPoint<S> {
    /// The last capacity used (A·h) the equations are evaluated at: just short of `Q`.
    pub fn usable_end_ah(&self) -> S {
        self.max_capacity_ah * (S::ONE - S::of(2.0 * EXHAUSTED_FRACTION))
    }

    /// Terminal voltage (V) at capacity used `q_ah` (A·h).
    pub fn voltage_v(&self, q_ah: S) -> Result<S, BatteryError> {
        discharge_v(
            q_ah,
            self.max_capacity_ah,
            self.offset_v,
            self.k_v,
            self.c,
            |q| self.a * (-self.b * q).exp(),
        )
    }
}

/// The cell at one capacity used and temperature: the terms of (54)–(59) that do not
/// depend on the current, evaluated once for a search over the current (the circuit's
/// solve tries a dozen currents at one battery state). Its voltage at a current is
/// [`Coefficients::voltage_v`]'s to the bit: the same operations in the same order,
/// with the same checks in the same order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtState<'a, S> {
    coefficients: &'a Coefficients<S>,
    q_ah: S,
    temperature_k: S,
    e0_v: S,
    resistance_ohm: S,
    k_v: S,
    /// `A·exp(−B·q)`, V.
    exponential_v: S,
}

impl<S: Scalar> Coefficients<S> {
    /// The cell at capacity used `q_ah` (A·h) and temperature `temperature_k` (K); nothing
    /// is checked until [`AtState::voltage_v`].
    pub fn at_state(&self, q_ah: S, temperature_k: S) -> AtState<'_, S> {
        AtState {
            coefficients: self,
            q_ah,
            temperature_k,
            e0_v: self.e0_v(temperature_k),
            resistance_ohm: self.resistance_ohm(temperature_k),
            k_v: self.polarization_v(temperature_k),
            exponential_v: self.a * (-self.b * q_ah).exp(),
        }
    }
}

impl<S: Scalar> AtState<'_, S> {
    /// Terminal voltage (V) and maximum capacity `Q` (A·h) at a discharge current (A, ≥ 0).
    pub fn voltage_v(&self, current_a: S) -> Result<(S, S), BatteryError> {
        let c = self.coefficients;
        let (i, _, qmax) = c.checked_capacity(current_a, self.temperature_k)?;
        let offset_v = self.e0_v - self.resistance_ohm * i;
        let v = discharge_v(self.q_ah, qmax, offset_v, self.k_v, c.c, |_| {
            self.exponential_v
        })?;
        Ok((v, qmax))
    }
}
