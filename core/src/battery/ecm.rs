//! The tabulated equivalent-circuit cell (MODELS §2's battery-management circuit, in the
//! form battery engineers fit to lab tests): open-circuit voltage, series resistance and
//! up to two RC branches, each a table over state of charge and temperature.
//!
//! `V = OCV(z, T) − η0(i) − v1 − v2 − h`, with `z = 1 − q/Q` the state of charge on the
//! rated capacity `Q` (the warmest temperature's), `η0 = R0(a, T)·i` (or, with `r0_current_a = I*` > 0, the Butler–Volmer-like
//! `R0·I*·asinh(i/I*)`: a resistance that falls at high current as charge transfer's does),
//! `vₖ` the RC branches (`dvₖ/dt = (Rₖ(a, T)·i − vₖ)/τₖ`, stepped exactly with the current
//! held) and `h` an optional one-state hysteresis.
//!
//! Two fractions of the charge: the OCV is read at `z`, the charge on the rated capacity,
//! because the open-circuit voltage is the electrodes' thermodynamics and follows the
//! lithium moved whatever the temperature; the resistances and time constants at
//! `a = 1 − q/Q(T)`, the charge on the capacity accessible at `T`, because what raises
//! them near empty is an electrode running out of reachable lithium, and a cold cell runs
//! out sooner (slower diffusion): its resistance knee moves to less charge while its OCV
//! does not. With one capacity at every temperature the two are one.
//!
//! How the tables are read:
//! - along the state of charge, linearly between points;
//! - along the temperature, linearly in `1/T` — and the resistances and time constants in
//!   `ln`, so between two points a resistance follows the Arrhenius law `R ∝ exp(E/T)`
//!   through both, which is what a thermally activated resistance does;
//! - outside the table the values are held at the edge, except the resistances outside
//!   its temperatures, which go on along the Arrhenius law with the table's own
//!   `activation_k` (a held resistance would make a colder cell look far too good, a
//!   warmer one too poor). Either way the answer carries a [`Held`] flag; nothing is
//!   extrapolated silently.

use crate::Real;
use crate::error::BatteryError;
use crate::math::Scalar;
use serde::{Deserialize, Serialize};

mod at_temperature;
mod cutoff;

pub use at_temperature::{LnTables, TablesAt};
pub use cutoff::CutoffRun;

/// State-of-charge points a table may have.
pub const ECM_SOC_POINTS: usize = 12;
/// Temperatures a table may have.
pub const ECM_TEMPERATURES: usize = 4;

/// One table over (temperature, state of charge): `values[t][z]`.
pub type EcmTable<S> = [[S; ECM_SOC_POINTS]; ECM_TEMPERATURES];

/// Everything that defines an equivalent-circuit cell, as a cell file's `[ecm]` holds it.
/// Only the first `soc_points` state-of-charge points and `temperature_points`
/// temperatures of each table are used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EcmParams<S> {
    /// Cutoff voltage, V.
    pub cutoff_v: S,
    /// State-of-charge points, fraction 0–1, strictly increasing.
    pub soc: [S; ECM_SOC_POINTS],
    /// How many of `soc` are used.
    pub soc_points: u8,
    /// Temperatures, K, strictly increasing.
    pub temperature_k: [S; ECM_TEMPERATURES],
    /// How many of `temperature_k` are used.
    pub temperature_points: u8,
    /// Open-circuit voltage, V; increasing with the state of charge at each temperature.
    pub ocv_v: EcmTable<S>,
    /// Series resistance `R0`, Ω.
    pub r0_ohm: EcmTable<S>,
    /// The RC branches' resistances, Ω (all 0: no branch), and time constants, s.
    pub r1_ohm: EcmTable<S>,
    /// The first branch's time constant, s.
    pub tau1_s: EcmTable<S>,
    /// The second branch's resistance, Ω.
    pub r2_ohm: EcmTable<S>,
    /// The second branch's time constant, s.
    pub tau2_s: EcmTable<S>,
    /// Charge from full to `z = 0` at each temperature, A·h.
    pub capacity_ah: [S; ECM_TEMPERATURES],
    /// `E/R` of the resistances' Arrhenius law outside the table's temperatures, K.
    pub activation_k: S,
    /// Butler–Volmer current scale `I*`, A (0: `R0` is linear in the current).
    pub r0_current_a: S,
    /// Hysteresis: its full amplitude, V (0: none), and how fast it follows the current's
    /// sign, per A·h passed.
    pub hysteresis_v: S,
    /// How fast the hysteresis follows the current's sign, per A·h passed.
    pub hysteresis_per_ah: S,
    /// The cell's heat capacity, J/K, and thermal resistance to the air, K/W: with both
    /// above 0 the cell's temperature is a state heated by its losses.
    pub heat_capacity_j_per_k: S,
    /// Thermal resistance to the air, K/W.
    pub thermal_resistance_k_per_w: S,
}

/// Which edges of the tables a value was held at (or, for a resistance below the
/// coldest temperature, carried along the Arrhenius law from).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Held(pub u8);

impl Held {
    /// Inside the tables.
    pub const NONE: Self = Self(0);
    /// The state of charge is below the table's lowest point (the cell is past empty).
    pub const SOC_LOW: Self = Self(1);
    /// Above the table's highest point.
    pub const SOC_HIGH: Self = Self(2);
    /// The temperature is below the coldest of the table.
    pub const COLD: Self = Self(4);
    /// Above the warmest.
    pub const HOT: Self = Self(8);

    /// Whether every edge of `o` is among these (false for `NONE`).
    pub fn contains(self, o: Self) -> bool {
        self.0 & o.0 == o.0 && o.0 != 0
    }

    /// Whether the value was read inside the tables.
    pub fn is_none(self) -> bool {
        self.0 == 0
    }

    /// These edges and `o`'s.
    #[must_use]
    pub fn with(self, o: Self) -> Self {
        Self(self.0 | o.0)
    }
}

/// What the cell carries from step to step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EcmState<S> {
    /// Charge used from full, A·h (f64 whatever `Real` is: a running sum).
    pub charge_used_ah: f64,
    /// The RC branches' voltages, V.
    pub rc_v: [S; 2],
    /// Hysteresis voltage, V (taken off the terminal voltage).
    pub hysteresis_v: S,
    /// Cell temperature, K, for a thermal cell; 0 until the first step takes the ambient's.
    pub temperature_k: S,
}

impl<S: Scalar> EcmState<S> {
    /// A rested cell with `charge_used_ah` (A·h) taken from full.
    pub fn rested(charge_used_ah: f64) -> Self {
        Self {
            charge_used_ah,
            rc_v: [S::ZERO; 2],
            hysteresis_v: S::ZERO,
            temperature_k: S::ZERO,
        }
    }
}

/// Where a point falls in one axis: the lower index, the weight of the upper point and
/// whether it was held below or above the axis.
#[derive(Debug, Clone, Copy)]
struct Span<S> {
    i: usize,
    w: S,
    below: S,
    low: bool,
    high: bool,
}

fn span<S: Scalar>(axis: &[S], x: S) -> Span<S> {
    let n = axis.len();
    let first = axis.first().copied().unwrap_or(S::ZERO);
    let last = axis.last().copied().unwrap_or(S::ZERO);
    if n < 2 || x.partial_cmp(&first) != Some(core::cmp::Ordering::Greater) {
        // A one-point axis (a table of one temperature) holds everywhere off its point.
        return Span {
            i: 0,
            w: S::ZERO,
            below: first - x,
            low: n >= 1 && x < first,
            high: n == 1 && x > first,
        };
    }
    if x.partial_cmp(&last) != Some(core::cmp::Ordering::Less) {
        return Span {
            i: n - 2,
            w: S::ONE,
            below: S::ZERO,
            low: false,
            high: x > last,
        };
    }
    let mut i = 0;
    // Bounded by the axis length; tables have at most a dozen points.
    while i + 2 < n && axis.get(i + 1).is_some_and(|&a| x >= a) {
        i += 1;
    }
    let a = axis.get(i).copied().unwrap_or(first);
    let b = axis.get(i + 1).copied().unwrap_or(last);
    Span {
        i,
        w: (x - a) / (b - a),
        below: S::ZERO,
        low: false,
        high: false,
    }
}

/// How a table's values are blended along the temperature.
#[derive(Clone, Copy, PartialEq)]
enum Blend {
    Linear,
    /// In `ln`: resistances and time constants.
    Log,
}

/// The tables at one (state of charge, temperature), weights found once and reused for
/// every table.
#[derive(Debug, Clone, Copy)]
pub struct Lookup<S> {
    /// Along the charge on the accessible capacity (resistances, time constants) and on
    /// the rated one (the OCV).
    z: Span<S>,
    z_ocv: Span<S>,
    t: Span<S>,
    /// `1/T − 1/T_edge` outside the table's temperatures, 1/K: the Arrhenius run-on.
    cold_run: S,
    /// Which edges the reading was held at.
    pub held: Held,
}

/// The cell's parameters at one state, as the step and the voltage use them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EcmAt<S> {
    /// Open-circuit voltage, V.
    pub ocv_v: S,
    /// Series resistance, Ω.
    pub r0_ohm: S,
    /// The RC branches' resistances, Ω.
    pub r_ohm: [S; 2],
    /// The RC branches' time constants, s.
    pub tau_s: [S; 2],
    /// Which edges of the tables the values were held at.
    pub held: Held,
}

/// Where a cell's parameters are read at a charge (A·h used) and temperature (K): the
/// tables themselves ([`EcmParams::at`]), or a copy of them at one temperature that an
/// estimator reads cheaply ([`TablesAt`]).
pub trait ReadTables<S> {
    /// The parameters at `charge_used_ah` (A·h) and `temperature_k` (K).
    fn read(&self, cell: &EcmParams<S>, charge_used_ah: f64, temperature_k: S) -> EcmAt<S>;
    /// The capacity accessible at the temperature, A·h.
    fn capacity_ah(&self, cell: &EcmParams<S>, temperature_k: S) -> S;
    /// The rated capacity, A·h: the OCV's.
    fn rated_ah(&self, cell: &EcmParams<S>) -> S;
}

impl<S: Scalar> ReadTables<S> for EcmParams<S> {
    fn read(&self, _: &EcmParams<S>, charge_used_ah: f64, temperature_k: S) -> EcmAt<S> {
        self.at(charge_used_ah, temperature_k)
    }

    fn capacity_ah(&self, _: &EcmParams<S>, temperature_k: S) -> S {
        self.capacity_at_ah(temperature_k)
    }

    fn rated_ah(&self, _: &EcmParams<S>) -> S {
        self.rated_capacity_ah()
    }
}

/// Two table values blended at weight `w` along the temperature: at a table temperature
/// (or held at an edge) the value itself, without a logarithm's round trip (and two
/// transcendentals fewer on the common path).
fn blend_pair<S: Scalar>(lo: S, hi: S, w: S, how: Blend) -> S {
    if w == S::ZERO {
        return lo;
    }
    if w == S::ONE {
        return hi;
    }
    match how {
        Blend::Linear => lo + (hi - lo) * w,
        Blend::Log => {
            let (a, b) = (lo.max(S::of(1e-12)).ln(), hi.max(S::of(1e-12)).ln());
            (a + (b - a) * w).exp()
        }
    }
}

fn on_row<S: Scalar>(row: &[S; ECM_SOC_POINTS], z: &Span<S>) -> S {
    let a = row.get(z.i).copied().unwrap_or(S::ZERO);
    let b = row.get(z.i + 1).copied().unwrap_or(a);
    a + (b - a) * z.w
}

impl<S: Scalar> EcmParams<S> {
    fn soc_axis(&self) -> &[S] {
        self.soc
            .get(..usize::from(self.soc_points))
            .unwrap_or(&self.soc)
    }

    fn temperature_axis(&self) -> &[S] {
        self.temperature_k
            .get(..usize::from(self.temperature_points))
            .unwrap_or(&self.temperature_k)
    }

    /// The coldest and the warmest of the tables' temperatures, K.
    pub fn temperature_range_k(&self) -> (S, S) {
        let ts = self.temperature_axis();
        let first = ts.first().copied().unwrap_or(S::ZERO);
        (first, ts.last().copied().unwrap_or(first))
    }

    /// Where a temperature (K) falls on the table's temperatures, weighted in `1/T`.
    fn temperature_span(&self, temperature_k: S) -> Span<S> {
        let ts = self.temperature_axis();
        // In 1/T, so the axis is reversed: the coldest point has the largest 1/T. Spans
        // are found on T and the weight recomputed in 1/T.
        let mut t = span(ts, temperature_k);
        if t.w > S::ZERO && t.w < S::ONE {
            let a = ts.get(t.i).copied().unwrap_or(temperature_k);
            let b = ts.get(t.i + 1).copied().unwrap_or(temperature_k);
            t.w = (S::ONE / a - S::ONE / temperature_k) / (S::ONE / a - S::ONE / b);
        }
        t
    }

    /// The accessible capacity at a temperature span, A·h.
    fn capacity_on(&self, t: &Span<S>) -> S {
        let a = self.capacity_ah.get(t.i).copied().unwrap_or(S::ONE);
        let b = self.capacity_ah.get(t.i + 1).copied().unwrap_or(a);
        a + (b - a) * t.w
    }

    /// The weights of `charge_used_ah` (A·h) on the rated capacity (the OCV's) and on the
    /// one accessible at the temperature (K; the resistances'), and of the temperature:
    /// its span found once, for the capacity and the tables.
    fn lookup(&self, charge_used_ah: f64, temperature_k: S) -> Lookup<S> {
        let ts = self.temperature_axis();
        let t = self.temperature_span(temperature_k);
        let accessible = self.capacity_on(&t).to_f64();
        let z = span(self.soc_axis(), S::of(1.0 - charge_used_ah / accessible));
        let z_ocv = span(self.soc_axis(), self.ocv_soc(charge_used_ah));
        let coldest = ts.first().copied().unwrap_or(temperature_k);
        let warmest = ts.last().copied().unwrap_or(temperature_k);
        let cold_run = self.cold_run(&t, temperature_k);
        let mut held = Held::NONE;
        for (flag, on) in [
            (Held::SOC_LOW, z.low || z_ocv.low),
            (Held::SOC_HIGH, z.high || z_ocv.high),
            // Within half a kelvin of the edge is the edge's own temperature (a table's
            // 25.2 °C read at 25 °C): computed on the law, not flagged.
            (Held::COLD, t.low && temperature_k < coldest - S::of(0.5)),
            (Held::HOT, t.high && temperature_k > warmest + S::of(0.5)),
        ] {
            if on {
                held = held.with(flag);
            }
        }
        let _ = z.below;
        Lookup {
            z,
            z_ocv,
            t,
            cold_run,
            held,
        }
    }

    fn blend(&self, table: &EcmTable<S>, l: &Lookup<S>, how: Blend) -> S {
        let z = match how {
            Blend::Linear => &l.z_ocv,
            Blend::Log => &l.z,
        };
        let lo = table.get(l.t.i).map_or(S::ZERO, |r| on_row(r, z));
        let hi = table.get(l.t.i + 1).map_or(lo, |r| on_row(r, z));
        blend_pair(lo, hi, l.t.w, how)
    }

    /// `1/T − 1/T_edge` outside the table's temperatures (1/K; 0 within): how far a
    /// resistance runs on along the Arrhenius law.
    fn cold_run(&self, t: &Span<S>, temperature_k: S) -> S {
        let ts = self.temperature_axis();
        let coldest = ts.first().copied().unwrap_or(temperature_k);
        let warmest = ts.last().copied().unwrap_or(temperature_k);
        if t.low {
            S::ONE / temperature_k - S::ONE / coldest
        } else if t.high {
            S::ONE / temperature_k - S::ONE / warmest
        } else {
            S::ZERO
        }
    }

    /// The Arrhenius factor of a cold run (1 within the table).
    fn cold_factor(&self, cold_run: S) -> S {
        if cold_run != S::ZERO {
            (self.activation_k * cold_run).exp()
        } else {
            S::ONE
        }
    }

    /// The cell's tables with `charge_used_ah` (A·h) taken from full at a temperature (K).
    pub fn at(&self, charge_used_ah: f64, temperature_k: S) -> EcmAt<S> {
        let l = self.lookup(charge_used_ah, temperature_k);
        let cold = self.cold_factor(l.cold_run);
        let r = |t: &EcmTable<S>| self.blend(t, &l, Blend::Log) * cold;
        let tau = |t: &EcmTable<S>| self.blend(t, &l, Blend::Log);
        EcmAt {
            ocv_v: self.blend(&self.ocv_v, &l, Blend::Linear),
            r0_ohm: r(&self.r0_ohm),
            r_ohm: [r(&self.r1_ohm), r(&self.r2_ohm)],
            tau_s: [tau(&self.tau1_s), tau(&self.tau2_s)],
            held: l.held,
        }
    }

    /// The capacity accessible at a temperature (K), A·h: the charge from full to the
    /// resistance tables' state of charge 0; linear in `1/T` between the table's
    /// temperatures, held outside them.
    pub fn capacity_at_ah(&self, temperature_k: S) -> S {
        self.capacity_on(&self.temperature_span(temperature_k))
    }

    /// The capacity at the warmest temperature of the table, A·h: what a state of charge
    /// is a fraction of on the cell's label, and the OCV table's.
    pub fn rated_capacity_ah(&self) -> S {
        let n = usize::from(self.temperature_points).clamp(1, ECM_TEMPERATURES);
        self.capacity_ah.get(n - 1).copied().unwrap_or(S::ONE)
    }

    /// The series overpotential `η0` (V) at a current (A, discharge positive).
    pub fn series_v(&self, r0_ohm: S, current_a: S) -> S {
        let s = self.r0_current_a;
        if s > S::ZERO {
            let x = current_a.abs() / s;
            let asinh = (x + (x * x + S::ONE).sqrt()).ln();
            let v = r0_ohm * s * asinh;
            if current_a < S::ZERO { S::ZERO - v } else { v }
        } else {
            r0_ohm * current_a
        }
    }

    /// Whether every temperature of the table has the same capacity (then the OCV's and
    /// the resistances' states of charge are one).
    pub fn one_capacity(&self) -> bool {
        let n = usize::from(self.temperature_points).clamp(1, ECM_TEMPERATURES);
        let q = self.capacity_ah.get(..n).unwrap_or(&self.capacity_ah);
        q.iter().all(|&c| Some(&c) == q.first())
    }

    /// Whether the cell's temperature is a state.
    pub fn is_thermal(&self) -> bool {
        self.heat_capacity_j_per_k > S::ZERO && self.thermal_resistance_k_per_w > S::ZERO
    }
}

/// `exp(−dt/τ)`; 0 for `τ = 0` (the branch follows at once).
fn decay<S: Scalar>(dt_s: S, tau_s: S) -> S {
    if tau_s > S::ZERO {
        (S::ZERO - dt_s / tau_s).exp()
    } else {
        S::ZERO
    }
}

/// One RC branch over a step at current `i` held, its resistance going linearly from
/// `ra` to `rb` (as a table read along a steady discharge does), exactly:
/// `v = rb·i + (v0 − ra·i)·e^(−x) − (rb − ra)·i·(1 − e^(−x))/x`, `x = dt/τ`. With `ra = rb`
/// it is the constant branch's `R·i + (v0 − R·i)·e^(−x)`.
fn branch_step<S: Scalar>(v0: S, ra: S, rb: S, tau_s: S, i: S, dt_s: S) -> S {
    if tau_s.partial_cmp(&S::ZERO) != Some(core::cmp::Ordering::Greater) {
        return rb * i;
    }
    let x = dt_s / tau_s;
    let e = (S::ZERO - x).exp();
    // (1 − e^−x)/x loses its digits to cancellation for tiny x; its series is exact there.
    let lag = if x < S::of(1e-3) {
        S::ONE - x * S::of(0.5)
    } else {
        (S::ONE - e) / x
    };
    rb * i + (v0 - ra * i) * e - (rb - ra) * i * lag
}

impl<S: Scalar> EcmParams<S> {
    /// The temperature (K) the tables are read at: the cell's own when thermal (once a
    /// step has set it), else the ambient.
    pub fn cell_temperature_k(&self, state: &EcmState<S>, ambient_k: S) -> S {
        if self.is_thermal() && state.temperature_k > S::ZERO {
            state.temperature_k
        } else {
            ambient_k
        }
    }

    /// State of charge on the capacity accessible at a temperature (K) (fraction; below 0
    /// past empty) after `charge_used_ah` (A·h): where the resistance tables are read.
    pub fn soc(&self, charge_used_ah: f64, temperature_k: S) -> S {
        let q = self.capacity_at_ah(temperature_k).to_f64();
        S::of(1.0 - charge_used_ah / q)
    }

    /// State of charge on the rated capacity (fraction) after `charge_used_ah` (A·h):
    /// where the OCV table is read.
    pub fn ocv_soc(&self, charge_used_ah: f64) -> S {
        let q = self.rated_capacity_ah().to_f64();
        S::of(1.0 - charge_used_ah / q)
    }

    /// Terminal voltage (V) of the cell in `state` at the current `current_a` (A,
    /// discharge positive) and ambient `ambient_k` (K), and which edges it was held at.
    pub fn terminal_v(&self, state: &EcmState<S>, current_a: S, ambient_k: S) -> (S, Held) {
        self.terminal_v_on(self, state, current_a, ambient_k)
    }

    /// [`Self::terminal_v`] with the tables read through `tables`.
    pub fn terminal_v_on(
        &self,
        tables: &impl ReadTables<S>,
        state: &EcmState<S>,
        current_a: S,
        ambient_k: S,
    ) -> (S, Held) {
        let (v, _, held) =
            self.terminal_pair_on(tables, state, current_a, (current_a, S::ZERO), ambient_k);
        (v, held)
    }

    /// Terminal voltages (V) at `current_a` and under a brief peak `(peak_a, fast_share)`
    /// (A; 0–1) from one read of the tables: the series drop at the peak, and the fast
    /// branch risen by `fast_share` of the way to its settled voltage at the peak (the
    /// share a burst of its length charges), the slow one as it is.
    pub fn terminal_pair_on(
        &self,
        tables: &impl ReadTables<S>,
        state: &EcmState<S>,
        current_a: S,
        (peak_a, fast_share): (S, S),
        ambient_k: S,
    ) -> (S, S, Held) {
        let t = self.cell_temperature_k(state, ambient_k);
        let p = tables.read(self, state.charge_used_ah, t);
        let [v1, v2] = state.rc_v;
        let v = p.ocv_v - self.series_v(p.r0_ohm, current_a) - v1 - v2 - state.hysteresis_v;
        let w = if peak_a == current_a {
            v
        } else {
            let [r1, _] = p.r_ohm;
            let fast = v1 + (r1 * peak_a - v1).max(S::ZERO) * fast_share;
            p.ocv_v - self.series_v(p.r0_ohm, peak_a) - fast - v2 - state.hysteresis_v
        };
        (v, w, p.held)
    }

    /// Terminal voltage (V) with `charge_used_ah` (A·h) taken, its branches settled at a
    /// steady `current_a` (A, discharge positive; each at `R_k·I`) at the cell temperature
    /// `temperature_k` (K), no hysteresis: the table cell's static curve, what a
    /// constant-current discharge reads once its slowest branch has charged.
    pub fn settled_v(&self, charge_used_ah: f64, current_a: S, temperature_k: S) -> (S, Held) {
        let p = self.at(charge_used_ah, temperature_k);
        let [r1, r2] = p.r_ohm;
        let v = p.ocv_v - self.series_v(p.r0_ohm, current_a) - (r1 + r2) * current_a;
        (v, p.held)
    }

    /// Heat the cell makes, W: the current through everything between the open-circuit
    /// voltage and the terminals (never below 0: a charging pulse does not cool it).
    pub fn heat_w(&self, state: &EcmState<S>, current_a: S, ambient_k: S) -> S {
        self.heat_w_on(self, state, current_a, ambient_k)
    }

    fn heat_w_on(
        &self,
        tables: &impl ReadTables<S>,
        state: &EcmState<S>,
        current_a: S,
        ambient_k: S,
    ) -> S {
        let t = self.cell_temperature_k(state, ambient_k);
        let p = tables.read(self, state.charge_used_ah, t);
        let [v1, v2] = state.rc_v;
        let drop = self.series_v(p.r0_ohm, current_a) + v1 + v2;
        (current_a * drop).max(S::ZERO)
    }

    /// Advances `state` by `dt_s` (s, ≥ 0) at `current_a` (A, discharge positive) held
    /// over the step, at the ambient `ambient_k` (K). The temperature first (heated by
    /// the step's starting losses), then each branch exactly, `v ← R·i + (v − R·i)·e^(−dt/τ)`,
    /// its resistance taken as linear from the step's starting charge to its
    /// final one, exactly (`branch_step`; a step of a minute then moves a branch within
    /// a fraction of a millivolt of sixty one-second steps), then the hysteresis and the
    /// charge.
    pub fn step(&self, state: &mut EcmState<S>, current_a: S, ambient_k: S, dt_s: S) {
        self.step_on(self, state, current_a, ambient_k, dt_s);
    }

    /// [`Self::step`] with the tables read through `tables`; the parameters at the step's
    /// start (what a filter's Jacobian of the step takes).
    pub fn step_on(
        &self,
        tables: &impl ReadTables<S>,
        state: &mut EcmState<S>,
        current_a: S,
        ambient_k: S,
        dt_s: S,
    ) -> EcmAt<S> {
        if self.is_thermal() {
            if state.temperature_k <= S::ZERO {
                state.temperature_k = ambient_k;
            }
            let heat = self.heat_w_on(tables, state, current_a, ambient_k);
            let target = ambient_k + heat * self.thermal_resistance_k_per_w;
            let a = decay(
                dt_s,
                self.thermal_resistance_k_per_w * self.heat_capacity_j_per_k,
            );
            state.temperature_k = target + (state.temperature_k - target) * a;
        }
        let t = self.cell_temperature_k(state, ambient_k);
        let dq_ah = current_a.to_f64() * dt_s.to_f64() / 3600.0;
        let start = tables.read(self, state.charge_used_ah, t);
        let end = tables.read(self, state.charge_used_ah + dq_ah, t);
        for (k, v) in state.rc_v.iter_mut().enumerate() {
            let ra = start.r_ohm.get(k).copied().unwrap_or(S::ZERO);
            let rb = end.r_ohm.get(k).copied().unwrap_or(S::ZERO);
            let ta = start.tau_s.get(k).copied().unwrap_or(S::ZERO);
            let tb = end.tau_s.get(k).copied().unwrap_or(S::ZERO);
            *v = branch_step(*v, ra, rb, S::of(0.5) * (ta + tb), current_a, dt_s);
        }
        if self.hysteresis_v > S::ZERO {
            // Plett's one-state hysteresis: towards +M on discharge (the voltage below
            // the mean OCV), −M on charge, at a rate per charge passed.
            let target = if current_a > S::ZERO {
                self.hysteresis_v
            } else if current_a < S::ZERO {
                S::ZERO - self.hysteresis_v
            } else {
                state.hysteresis_v
            };
            let a = (S::ZERO - self.hysteresis_per_ah * S::of(dq_ah.abs())).exp();
            state.hysteresis_v = target + (state.hysteresis_v - target) * a;
        }
        state.charge_used_ah += dq_ah;
        start
    }
}

/// Steps across the full charge a cutoff search takes at most: 0.5 % of the charge each.
pub const CUTOFF_STEPS: u32 = 200;
/// Bisections of the last step: the crossing to 2⁻²⁴ of a step.
const CUTOFF_BISECTIONS: u32 = 24;

/// What a cell still delivers before its cutoff, from a state at a constant load.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ToCutoff {
    /// Charge, A·h.
    pub charge_ah: f64,
    /// Energy, W·h.
    pub energy_wh: f64,
    /// Time, s.
    pub time_s: f64,
    /// Whether the terminal voltage reached the cutoff; false when the tables' empty end
    /// (`z` below the lowest state of charge plus a further 10 %) came first.
    pub reached_cutoff: bool,
    /// Every edge the tables were held at on the way.
    pub held: Held,
}

impl<S: Scalar> EcmParams<S> {
    /// Charge, energy and time to the cutoff from `from` at a constant `current_a` (A, > 0)
    /// and ambient `ambient_k` (K), the RC branches, hysteresis and temperature evolving
    /// as a mission's steps would. Steps of 0.5 % of the charge, each exact for the
    /// branches; the step that crosses the cutoff is bisected. Bounded:
    /// `1.1·`[`CUTOFF_STEPS`] steps and 24 bisections ([`CutoffRun`] run to its end).
    pub fn to_cutoff(
        &self,
        from: &EcmState<S>,
        current_a: S,
        ambient_k: S,
    ) -> Result<ToCutoff, BatteryError> {
        let mut run = CutoffRun::start(self, self, from, current_a, ambient_k)?;
        Ok(run.advance(self, self, u32::MAX).unwrap_or(run.answer))
    }
}

impl<S: Copy> EcmParams<S> {
    /// The same cell with every number passed through `f` (the host fits in `f64`, the
    /// core flies [`Real`]).
    pub fn map<T: Copy>(&self, f: impl Fn(S) -> T) -> EcmParams<T> {
        let t = |t: &EcmTable<S>| t.map(|row| row.map(&f));
        EcmParams {
            cutoff_v: f(self.cutoff_v),
            soc: self.soc.map(&f),
            soc_points: self.soc_points,
            temperature_k: self.temperature_k.map(&f),
            temperature_points: self.temperature_points,
            ocv_v: t(&self.ocv_v),
            r0_ohm: t(&self.r0_ohm),
            r1_ohm: t(&self.r1_ohm),
            tau1_s: t(&self.tau1_s),
            r2_ohm: t(&self.r2_ohm),
            tau2_s: t(&self.tau2_s),
            capacity_ah: self.capacity_ah.map(&f),
            activation_k: f(self.activation_k),
            r0_current_a: f(self.r0_current_a),
            hysteresis_v: f(self.hysteresis_v),
            hysteresis_per_ah: f(self.hysteresis_per_ah),
            heat_capacity_j_per_k: f(self.heat_capacity_j_per_k),
            thermal_resistance_k_per_w: f(self.thermal_resistance_k_per_w),
        }
    }
}

/// An 18650-like cell as `battery fit --model ecm` writes one (12 charge points, three
/// temperatures, two branches, a Butler–Volmer R0, thermal): what the benchmarks and the
/// firmware's instruction count measure, the same cell on every target.
pub fn example() -> EcmParams<Real> {
    const Z: [Real; ECM_SOC_POINTS] = [
        0.0, 0.03, 0.06, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.65, 0.8, 1.0,
    ];
    let table = |f: &dyn Fn(Real, Real) -> Real| {
        let mut t = [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES];
        for (k, row) in t.iter_mut().take(3).enumerate() {
            // Colder rows three, two and one times the warmest's resistance.
            let cold = (3 - k) as Real;
            for (v, &z) in row.iter_mut().zip(&Z) {
                *v = f(z, cold);
            }
        }
        t
    };
    EcmParams {
        cutoff_v: 2.5,
        soc: Z,
        soc_points: ECM_SOC_POINTS as u8,
        temperature_k: [263.15, 283.15, 298.15, 0.0],
        temperature_points: 3,
        ocv_v: table(&|z, _| 2.5 + 0.7 * z + 0.9 * (1.0 - Scalar::exp(-z / 0.08))),
        r0_ohm: table(&|z, c| (0.03 + 0.03 * (1.0 - z)) * c),
        r1_ohm: table(&|z, c| (0.01 + 0.02 * (1.0 - z)) * c),
        tau1_s: table(&|_, _| 20.0),
        r2_ohm: table(&|_, c| 0.015 * c),
        tau2_s: table(&|_, _| 400.0),
        capacity_ah: [2.9; ECM_TEMPERATURES],
        activation_k: 3000.0,
        r0_current_a: 20.0,
        hysteresis_v: 0.0,
        hysteresis_per_ah: 0.0,
        heat_capacity_j_per_k: 45.0,
        thermal_resistance_k_per_w: 12.0,
    }
}

/// Range checks of an [`EcmParams`] before the cell is used.
impl EcmParams<Real> {
    /// Every table and scalar checked: sizes, finiteness, ranges, OCV rising with
    /// the charge.
    pub fn validate(&self) -> Result<(), BatteryError> {
        let nz = usize::from(self.soc_points);
        let nt = usize::from(self.temperature_points);
        if !(2..=ECM_SOC_POINTS).contains(&nz) {
            return Err(invalid(
                "soc_points",
                Real::from(self.soc_points),
                2.0,
                12.0,
            ));
        }
        if !(1..=ECM_TEMPERATURES).contains(&nt) {
            return Err(invalid(
                "temperature_points",
                Real::from(self.temperature_points),
                1.0,
                4.0,
            ));
        }
        check_axis("soc", self.soc_axis(), 0.0, 1.0)?;
        check_axis("temperature_k", self.temperature_axis(), 200.0, 400.0)?;
        check_range("cutoff_v", self.cutoff_v, 0.5, 5.0)?;
        check_range("activation_k", self.activation_k, 0.0, 2e4)?;
        check_range("r0_current_a", self.r0_current_a, 0.0, 1e4)?;
        check_range("hysteresis_v", self.hysteresis_v, 0.0, 0.5)?;
        check_range("hysteresis_per_ah", self.hysteresis_per_ah, 0.0, 1e4)?;
        check_range(
            "heat_capacity_j_per_k",
            self.heat_capacity_j_per_k,
            0.0,
            2e3,
        )?;
        check_range(
            "thermal_resistance_k_per_w",
            self.thermal_resistance_k_per_w,
            0.0,
            1e3,
        )?;
        for t in 0..nt {
            check_range(
                "capacity_ah",
                self.capacity_ah.get(t).copied().unwrap_or(Real::NAN),
                1e-4,
                1000.0,
            )?;
            for (field, table, min, max) in [
                ("ocv_v", &self.ocv_v, 0.5, 5.0),
                ("r0_ohm", &self.r0_ohm, 1e-6, 10.0),
                ("r1_ohm", &self.r1_ohm, 0.0, 10.0),
                ("tau1_s", &self.tau1_s, 0.0, 86_400.0),
                ("r2_ohm", &self.r2_ohm, 0.0, 10.0),
                ("tau2_s", &self.tau2_s, 0.0, 86_400.0),
            ] {
                let row = table.get(t).map_or(&[][..], |r| r.get(..nz).unwrap_or(r));
                for &v in row {
                    check_range(field, v, min, max)?;
                }
            }
            // An OCV that falls as the cell charges has no inverse: the estimator and
            // the cutoff search would find two answers.
            let row = self
                .ocv_v
                .get(t)
                .map_or(&[][..], |r| r.get(..nz).unwrap_or(r));
            for (k, w) in row.windows(2).enumerate() {
                if let [a, b] = *w
                    && b <= a
                {
                    return Err(BatteryError::OcvNotIncreasing {
                        soc_index: k + 1,
                        temperature_index: t,
                    });
                }
            }
        }
        Ok(())
    }
}

impl EcmParams<Real> {
    /// Storage to read into; not a cell.
    pub(crate) const ZERO: Self = Self {
        cutoff_v: 0.0,
        soc: [0.0; ECM_SOC_POINTS],
        soc_points: 0,
        temperature_k: [0.0; ECM_TEMPERATURES],
        temperature_points: 0,
        ocv_v: [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES],
        r0_ohm: [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES],
        r1_ohm: [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES],
        tau1_s: [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES],
        r2_ohm: [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES],
        tau2_s: [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES],
        capacity_ah: [0.0; ECM_TEMPERATURES],
        activation_k: 0.0,
        r0_current_a: 0.0,
        hysteresis_v: 0.0,
        hysteresis_per_ah: 0.0,
        heat_capacity_j_per_k: 0.0,
        thermal_resistance_k_per_w: 0.0,
    };

    /// Reads one from a bundle payload into this storage, in the order declared above
    /// (postcard's layout of the serde derive: arrays without a length, `u8` as a byte),
    /// then validates it.
    pub(crate) fn read_into(
        &mut self,
        r: &mut crate::table::read::Reader<'_>,
    ) -> Result<(), crate::error::LoadError> {
        self.cutoff_v = r.real()?;
        for v in &mut self.soc {
            *v = r.real()?;
        }
        self.soc_points = r.u8()?;
        for v in &mut self.temperature_k {
            *v = r.real()?;
        }
        self.temperature_points = r.u8()?;
        for table in [
            &mut self.ocv_v,
            &mut self.r0_ohm,
            &mut self.r1_ohm,
            &mut self.tau1_s,
            &mut self.r2_ohm,
            &mut self.tau2_s,
        ] {
            for v in table.iter_mut().flatten() {
                *v = r.real()?;
            }
        }
        for v in &mut self.capacity_ah {
            *v = r.real()?;
        }
        for v in [
            &mut self.activation_k,
            &mut self.r0_current_a,
            &mut self.hysteresis_v,
            &mut self.hysteresis_per_ah,
            &mut self.heat_capacity_j_per_k,
            &mut self.thermal_resistance_k_per_w,
        ] {
            *v = r.real()?;
        }
        Ok(self.validate()?)
    }
}

fn invalid(field: &'static str, value: Real, min: Real, max: Real) -> BatteryError {
    BatteryError::InvalidParameter {
        field,
        value,
        min,
        max,
    }
}

fn check_range(field: &'static str, v: Real, min: Real, max: Real) -> Result<(), BatteryError> {
    if v.is_finite() && v >= min && v <= max {
        Ok(())
    } else {
        Err(invalid(field, v, min, max))
    }
}

fn check_axis(
    field: &'static str,
    axis: &[Real],
    min: Real,
    max: Real,
) -> Result<(), BatteryError> {
    let mut last = Real::NEG_INFINITY;
    for &v in axis {
        check_range(field, v, min, max)?;
        if v <= last {
            return Err(invalid(field, v, last, max));
        }
        last = v;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
