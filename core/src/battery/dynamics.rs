//! Polarization dynamics: what the static equations (54)–(59) leave out when the current
//! changes — the voltage sagging for a while after a step up and recovering for minutes
//! after the load stops.
//!
//! Two forms, usable together, both zero (the static model) unless a cell gives them:
//! - Tremblay–Dessaint's (the Simulink "generic battery"): a polarization resistance
//!   `Kp·Q/(Q − q)` acting on the current filtered by a first-order lag of time constant
//!   `τp`, `i*`;
//! - the battery-management equivalent circuit's RC branches: `dv/dt = (R·i − v)/τ`.
//!
//! Terminal voltage `V = Eq(q) − R0·i − Kp·Q/(Q − q)·i* − Σ vₖ`.
//!
//! Each state is advanced exactly over a step with the current held (zero-order hold):
//! `x ← x∞ + (x − x∞)·exp(−dt/τ)`. Any step length is stable, and a constant current gives
//! the same state whether it is flown in one step or in a thousand.

use super::model::Coefficients;
use crate::error::BatteryError;
use crate::math::Scalar;

/// RC branches a cell may have.
pub const RC_BRANCHES: usize = 2;

/// A cell's dynamic parameters; all zero is the static model.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dynamics<S> {
    /// Polarization resistance `Kp` at full charge, Ω (scaled by `Q/(Q − q)`), on the
    /// filtered current.
    #[serde(default)]
    pub polarization_ohm: S,
    /// Time constant of the current filter `i*`, s (0: `i*` follows the current).
    #[serde(default)]
    pub polarization_tau_s: S,
    /// The RC branches' resistances, Ω (0: no branch).
    #[serde(default)]
    pub rc_ohm: [S; RC_BRANCHES],
    /// The RC branches' time constants, s.
    #[serde(default)]
    pub rc_tau_s: [S; RC_BRANCHES],
    /// The cell's heat capacity, J/K, and its thermal resistance to the ambient air, K/W:
    /// with both above 0 the cell's temperature is a state, heated by its losses; else the
    /// cell is at the ambient temperature.
    #[serde(default)]
    pub heat_capacity_j_per_k: S,
    #[serde(default)]
    /// Thermal resistance to the air, K/W (0: isothermal).
    pub thermal_resistance_k_per_w: S,
}

/// What the dynamics carry from step to step: the filtered current (A) and each RC
/// branch's voltage (V). The default is a cell at rest.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct DynamicState<S> {
    /// The current through the filter, A.
    pub filtered_current_a: S,
    /// Each RC branch's voltage, V.
    pub rc_v: [S; RC_BRANCHES],
    /// The equivalent circuit's hysteresis voltage, V (0 for a Tremblay cell).
    pub hysteresis_v: S,
    /// The cell's temperature, K, when [`Dynamics::is_thermal`]; 0 until the first
    /// [`Dynamics::heat`] takes the ambient's.
    pub temperature_k: S,
}

impl<S: Scalar> DynamicState<S> {
    /// A cell at rest: no filtered current, no branch voltage.
    pub const fn rest() -> Self {
        Self {
            filtered_current_a: S::ZERO,
            rc_v: [S::ZERO; RC_BRANCHES],
            hysteresis_v: S::ZERO,
            temperature_k: S::ZERO,
        }
    }
}

/// Longest time constant accepted, s: a day.
pub const MAX_TAU_S: f64 = 86_400.0;
/// Largest dynamic resistance accepted, Ω.
pub const MAX_DYNAMIC_OHM: f64 = 10.0;
/// Largest heat capacity accepted, J/K (a 2 kg cell's), and thermal resistance, K/W.
pub const MAX_HEAT_CAPACITY_J_PER_K: f64 = 2e3;
/// Largest thermal resistance accepted, K/W.
pub const MAX_THERMAL_RESISTANCE_K_PER_W: f64 = 1e3;

/// `exp(−dt/τ)`, 0 for `τ = 0` (the state follows at once).
fn decay<S: Scalar>(dt_s: S, tau_s: S) -> S {
    if tau_s > S::ZERO {
        (-dt_s / tau_s).exp()
    } else {
        S::ZERO
    }
}

impl<S: Scalar> Dynamics<S> {
    /// Whether every term is off: the static model.
    pub fn is_static(&self) -> bool {
        self.polarization_ohm == S::ZERO
            && self.rc_ohm.iter().all(|&r| r == S::ZERO)
            && !self.is_thermal()
    }

    /// Whether the cell's temperature is a state (heat capacity and thermal resistance
    /// both given).
    pub fn is_thermal(&self) -> bool {
        self.heat_capacity_j_per_k > S::ZERO && self.thermal_resistance_k_per_w > S::ZERO
    }

    /// The cell's temperature (K) the equations use: the state's when thermal (once set),
    /// else the ambient.
    pub fn cell_temperature_k(&self, state: &DynamicState<S>, ambient_k: S) -> S {
        if self.is_thermal() && state.temperature_k > S::ZERO {
            state.temperature_k
        } else {
            ambient_k
        }
    }

    /// Advances the cell's temperature by `dt_s` with `heat_w` (W) of losses held over the
    /// step, towards `ambient_k + heat·Rth` with the time constant `Rth·C`, exactly. A
    /// first call starts from the ambient.
    pub fn heat(&self, state: &mut DynamicState<S>, ambient_k: S, heat_w: S, dt_s: S) {
        if !self.is_thermal() {
            return;
        }
        if state.temperature_k <= S::ZERO {
            state.temperature_k = ambient_k;
        }
        let target = ambient_k + heat_w * self.thermal_resistance_k_per_w;
        let a = decay(
            dt_s,
            self.thermal_resistance_k_per_w * self.heat_capacity_j_per_k,
        );
        state.temperature_k = target + (state.temperature_k - target) * a;
    }

    /// Every field finite, ≥ 0, resistances ≤ [`MAX_DYNAMIC_OHM`] and time constants ≤
    /// [`MAX_TAU_S`]; a heat capacity ≤ [`MAX_HEAT_CAPACITY_J_PER_K`] and a thermal
    /// resistance ≤ [`MAX_THERMAL_RESISTANCE_K_PER_W`].
    pub fn validate(&self) -> Result<(), BatteryError> {
        let [r1, r2] = self.rc_ohm;
        let [t1, t2] = self.rc_tau_s;
        let (ohm, tau) = (MAX_DYNAMIC_OHM, MAX_TAU_S);
        // One loop over a table, not a check written out per field: flash on a
        // microcontroller.
        for (field, v, max) in [
            ("polarization_ohm", self.polarization_ohm, ohm),
            ("polarization_tau_s", self.polarization_tau_s, tau),
            (
                "heat_capacity_j_per_k",
                self.heat_capacity_j_per_k,
                MAX_HEAT_CAPACITY_J_PER_K,
            ),
            (
                "thermal_resistance_k_per_w",
                self.thermal_resistance_k_per_w,
                MAX_THERMAL_RESISTANCE_K_PER_W,
            ),
            ("rc_ohm", r1, ohm),
            ("rc_tau_s", t1, tau),
            ("rc_ohm", r2, ohm),
            ("rc_tau_s", t2, tau),
        ] {
            if !(v.is_finite() && v >= S::ZERO && v <= S::of(max)) {
                return Err(BatteryError::InvalidParameter {
                    field,
                    value: crate::Real::of(v.to_f64()),
                    min: 0.0,
                    max: crate::Real::of(max),
                });
            }
        }
        Ok(())
    }

    /// Advances `state` by `dt_s` (s, ≥ 0) at the cell current `current_a` (A, discharge
    /// positive, charge negative), held over the step.
    pub fn step(&self, state: &mut DynamicState<S>, current_a: S, dt_s: S) {
        let a = decay(dt_s, self.polarization_tau_s);
        state.filtered_current_a = current_a + (state.filtered_current_a - current_a) * a;
        for ((v, &r), &tau) in state.rc_v.iter_mut().zip(&self.rc_ohm).zip(&self.rc_tau_s) {
            let target = r * current_a;
            *v = target + (*v - target) * decay(dt_s, tau);
        }
    }

    /// One step of the cell, `dt_s` (s) long at the cell current `current_a` (A) held:
    /// its temperature first, heated by `heat_w` (W, the losses at the step's start), then
    /// the branches, whose resistances follow (59)'s Arrhenius factor at that temperature
    /// (stepping with the current scaled by it scales every overpotential alike). Returns
    /// the cell's temperature, K. The one step a mission and a log's replay both take.
    pub fn advance(
        &self,
        c: &Coefficients<S>,
        state: &mut DynamicState<S>,
        current_a: S,
        ambient_k: S,
        heat_w: S,
        dt_s: S,
    ) -> S {
        self.heat(state, ambient_k, heat_w, dt_s);
        let t = self.cell_temperature_k(state, ambient_k);
        let warm = if c.r0 > S::ZERO {
            c.resistance_ohm(t) / c.r0
        } else {
            S::ONE
        };
        self.step(state, current_a * warm, dt_s);
        t
    }

    /// The cell's heat, W: the irreversible part, the current through everything between
    /// the open-circuit voltage and the terminals, `i·(R(T)·i + overpotential)` (never below
    /// 0: a charging pulse does not cool the cell), and the reversible (entropic) part
    /// `−i·T·δ` of E0's temperature slope δ, which may cool it. At capacity used `q_ah` of
    /// `max_capacity_ah`.
    pub fn heat_w(
        &self,
        c: &Coefficients<S>,
        state: &DynamicState<S>,
        current_a: S,
        temperature_k: S,
        q_ah: S,
        max_capacity_ah: S,
    ) -> S {
        let drop = c.resistance_ohm(temperature_k) * current_a
            + self.overpotential_v(state, q_ah, max_capacity_ah);
        (current_a * drop).max(S::ZERO) - current_a * temperature_k * c.e0_t
    }

    /// The voltage the dynamics take off the static terminal voltage, V, at capacity used
    /// `q_ah` of a maximum `max_capacity_ah` (A·h; the caller keeps `q < Q`).
    pub fn overpotential_v(&self, state: &DynamicState<S>, q_ah: S, max_capacity_ah: S) -> S {
        let mut v = S::ZERO;
        if self.polarization_ohm != S::ZERO {
            v = self.polarization_ohm * max_capacity_ah / (max_capacity_ah - q_ah)
                * state.filtered_current_a;
        }
        for &rc in &state.rc_v {
            v = v + rc;
        }
        v
    }
}

impl Dynamics<crate::Real> {
    /// Reads one from a bundle payload in the order declared above (postcard's layout of
    /// the serde derive: the arrays without a length); validated by the pack it joins.
    pub(crate) fn read(
        r: &mut crate::table::read::Reader<'_>,
    ) -> Result<Self, crate::error::BundleError> {
        Ok(Self {
            polarization_ohm: r.real()?,
            polarization_tau_s: r.real()?,
            rc_ohm: [r.real()?, r.real()?],
            rc_tau_s: [r.real()?, r.real()?],
            heat_capacity_j_per_k: r.real()?,
            thermal_resistance_k_per_w: r.real()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell() -> Dynamics<f64> {
        Dynamics {
            polarization_ohm: 0.01,
            polarization_tau_s: 30.0,
            rc_ohm: [0.02, 0.005],
            rc_tau_s: [10.0, 300.0],
            heat_capacity_j_per_k: 45.0,
            thermal_resistance_k_per_w: 10.0,
        }
    }

    #[test]
    fn the_cell_warms_towards_ambient_plus_its_losses() {
        // 1 W into 45 J/K behind 10 K/W: 10 K above the ambient in the end, with the
        // 450 s time constant; exactly 1 − 1/e of the way after 450 s in one step.
        let d = cell();
        let mut s = DynamicState::rest();
        assert_eq!(d.cell_temperature_k(&s, 263.15), 263.15);
        d.heat(&mut s, 263.15, 1.0, 450.0);
        let want = 263.15 + 10.0 * (1.0 - Scalar::exp(-1.0f64));
        assert!((s.temperature_k - want).abs() < 1e-9, "{}", s.temperature_k);
        for _ in 0..100 {
            d.heat(&mut s, 263.15, 1.0, 450.0);
        }
        assert!((d.cell_temperature_k(&s, 263.15) - 273.15).abs() < 1e-6);
        // Not thermal: the ambient, whatever the state says.
        let still = Dynamics {
            heat_capacity_j_per_k: 0.0,
            ..cell()
        };
        assert_eq!(still.cell_temperature_k(&s, 263.15), 263.15);
    }

    #[test]
    fn the_heat_is_the_losses_and_the_entropic_term() {
        // 2 A through 50 mΩ and a 20 mV overpotential: 2·(0.1 + 0.02) = 0.24 W; with
        // δ = −0.4 mV/K another −2·300·δ = 0.24 W at 300 K; on charge the losses count, the
        // entropic term changes sign.
        let c = Coefficients {
            e0: 3.7,
            k0: 0.02,
            a: 0.4,
            b: 3.0,
            c: 0.0,
            r0: 0.05,
            q0: 2.6,
            p: 1.0,
            h: 1.0,
            t0: 300.0,
            alpha: 0.0,
            beta: 0.0,
            gamma: 0.0,
            e0_t: 0.0,
        };
        let d = Dynamics::<f64>::default();
        let s = DynamicState {
            rc_v: [0.02, 0.0],
            ..DynamicState::rest()
        };
        assert!((d.heat_w(&c, &s, 2.0, 300.0, 1.0, 2.6) - 0.24).abs() < 1e-12);
        let c = Coefficients { e0_t: -4e-4, ..c };
        assert!((d.heat_w(&c, &s, 2.0, 300.0, 1.0, 2.6) - 0.48).abs() < 1e-12);
        let rest = DynamicState::rest();
        assert!((d.heat_w(&c, &rest, -2.0, 300.0, 1.0, 2.6) - (0.2 - 0.24)).abs() < 1e-12);
    }

    #[test]
    fn a_current_step_relaxes_as_the_exponential() {
        // After one time constant a step has come 1 − 1/e of the way: exactly, in one
        // step of τ. Euler's step of τ would have arrived (error 0.37 of the step).
        let d = cell();
        let mut s = DynamicState::default();
        d.step(&mut s, 2.0, 30.0);
        let want = 2.0 * (1.0 - Scalar::exp(-1.0f64));
        assert!(
            (s.filtered_current_a - want).abs() < 1e-12,
            "{}",
            s.filtered_current_a
        );
        // The 10 s branch after 30 s: 1 − e⁻³ of R·i.
        let want_rc = 0.02 * 2.0 * (1.0 - Scalar::exp(-3.0f64));
        assert!(s.rc_v.first().is_some_and(|v| (v - want_rc).abs() < 1e-12));
    }

    #[test]
    fn the_step_length_does_not_change_the_result() {
        let d = cell();
        let (mut one, mut many) = (DynamicState::default(), DynamicState::default());
        d.step(&mut one, 3.0, 100.0);
        for _ in 0..1000 {
            d.step(&mut many, 3.0, 0.1);
        }
        assert!((one.filtered_current_a - many.filtered_current_a).abs() < 1e-10);
        for (a, b) in one.rc_v.iter().zip(&many.rc_v) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn recovery_after_the_load_stops() {
        // A 60 s pulse then rest: the overpotential falls back towards zero, never past it.
        let d = cell();
        let mut s = DynamicState::default();
        d.step(&mut s, 5.0, 60.0);
        let loaded = d.overpotential_v(&s, 1.0, 3.0);
        assert!(loaded > 0.0);
        let mut last = loaded;
        for _ in 0..20 {
            d.step(&mut s, 0.0, 60.0);
            let v = d.overpotential_v(&s, 1.0, 3.0);
            assert!(v < last && v >= 0.0, "{v} after {last}");
            last = v;
        }
        assert!(last < 0.01 * loaded);
    }

    #[test]
    fn static_unless_given_and_bad_values_named() {
        assert!(Dynamics::<f64>::default().is_static());
        assert!(!cell().is_static());
        let bad = Dynamics {
            rc_tau_s: [1e6, 0.0],
            ..cell()
        };
        assert!(matches!(
            bad.validate(),
            Err(BatteryError::InvalidParameter {
                field: "rc_tau_s",
                ..
            })
        ));
        let bad = Dynamics {
            polarization_ohm: -0.1,
            ..cell()
        };
        assert!(matches!(
            bad.validate(),
            Err(BatteryError::InvalidParameter {
                field: "polarization_ohm",
                ..
            })
        ));
        assert!(cell().validate().is_ok());
    }

    proptest::proptest! {
        #[test]
        fn the_filtered_current_stays_between_where_it_was_and_the_current(
            start in -10.0f64..10.0, current in -10.0f64..10.0, dt in 0.0f64..1e4, tau in 0.0f64..1e4,
        ) {
            let d = Dynamics { polarization_tau_s: tau, ..Dynamics::default() };
            let mut s = DynamicState { filtered_current_a: start, ..DynamicState::rest() };
            d.step(&mut s, current, dt);
            let (lo, hi) = if start < current { (start, current) } else { (current, start) };
            proptest::prop_assert!(s.filtered_current_a >= lo - 1e-12 && s.filtered_current_a <= hi + 1e-12);
        }
    }
}
