//! On-board charge estimate: what an autopilot asks of the pack every sample.
//!
//! An extended Kalman filter on four states — the pack's charge used (A·h), the current
//! sensor's offset (A), a scale on the cells' resistance and a scale on their capacity —
//! fusing the two things an autopilot measures. Counting the current alone drifts with a sensor's offset and does
//! not know where it started; the voltage alone sags under load and with the cells'
//! polarization. The cell model knows both: it predicts the voltage from the charge, the
//! current, the temperature and the cells' dynamic state, so the difference between that
//! and the measured voltage corrects the count. The resistance and capacity scales let an
//! aged or cold pack pull the model towards itself.
//!
//! Why these choices: the offset is a state because a biased sensor is not noise — its
//! error in the count grows with time, not with its square root, and a filter that models
//! it as noise trusts the count too much; four states, so the matrices are 4×4 and
//! written out (no linear algebra crate, little flash on a microcontroller); a scalar
//! measurement, so the
//! update needs no inverse; Joseph's form of the covariance update, which stays symmetric
//! and positive in `f32`. The cells' dynamic state (RC branches, filtered current,
//! temperature) is stepped exactly with the measured current beside the filter, not
//! estimated: it is a deterministic function of the current.
//!
//! Every input is checked: a non-finite sample, time that runs backwards or jumps, a
//! voltage the filter finds implausible (an innovation beyond its gate) and charging
//! current are flagged in [`Estimate::flags`], and the estimate stays finite.

pub mod baseline;
pub mod flight;
mod table;

use crate::Real;
use crate::battery::{DynamicState, OperatingPoint, Pack};
use crate::math::{Scalar, r, wide};
use crate::solve::{find_root, find_root_from};
use flight::FlightPower;
use table::TableFilter;

/// What the autopilot measures at one instant. The last four are optional: NaN where
/// the autopilot has no such sensor (see [`Measurement::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct Measurement {
    /// Time, s (any origin; must increase).
    pub time_s: f64,
    /// Pack terminal voltage, V.
    pub pack_voltage_v: Real,
    /// Pack current, A, discharge positive.
    pub pack_current_a: Real,
    /// The air's temperature around the pack, K.
    pub temperature_k: Real,
    /// The cells' own temperature where a sensor is on them, K (NaN: the cell model's
    /// thermal state is used instead).
    pub cell_temperature_k: Real,
    /// True airspeed, m/s (NaN: none).
    pub airspeed_m_s: Real,
    /// Altitude above mean sea level, m (NaN: none).
    pub altitude_m: Real,
    /// Throttle, 0–1 (NaN: none).
    pub throttle: Real,
    /// The wind against the way home, m/s (NaN: still air), for the range and the return.
    pub headwind_m_s: Real,
    /// The distance home, m (NaN: taken as 0), for the energy margin after the return.
    pub home_distance_m: Real,
}

impl Measurement {
    /// A sample of the three required quantities and the air's temperature, the optional
    /// ones not measured (NaN).
    pub const fn new(
        time_s: f64,
        pack_voltage_v: Real,
        pack_current_a: Real,
        temperature_k: Real,
    ) -> Self {
        Self {
            time_s,
            pack_voltage_v,
            pack_current_a,
            temperature_k,
            cell_temperature_k: Real::NAN,
            airspeed_m_s: Real::NAN,
            altitude_m: Real::NAN,
            throttle: Real::NAN,
            headwind_m_s: Real::NAN,
            home_distance_m: Real::NAN,
        }
    }
}

/// How much the filter trusts what it is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorConfig {
    /// 1σ of the cell voltage the model cannot explain (sensor and model), V: the
    /// Panasonic drive cycles' model error is 30–40 mV RMS and slow, so 40 mV (20 mV
    /// pulled the charge 0.2 A·h off on the HWFET, chasing the model's error).
    pub voltage_sigma_v: Real,
    /// 1σ of the current sensor's noise, pack A, and of its offset at the start (A; 0:
    /// the sensor has no offset, which is then not a state: a lab cycler's current).
    pub current_sigma_a: Real,
    /// 1σ of the current sensor's offset at the start, A.
    pub current_offset_sigma_a: Real,
    /// 1σ of the resistance and capacity scales at the start.
    pub resistance_scale_sigma: Real,
    /// 1σ of the capacity scale at the start.
    pub capacity_scale_sigma: Real,
    /// How far the scales may wander per √s (random walk).
    pub scale_walk_per_sqrt_s: Real,
    /// A voltage whose innovation exceeds this many σ is rejected as a spike.
    pub gate_sigmas: Real,
    /// A step longer than this (s) is a jump in time: counted, but flagged.
    pub max_step_s: Real,
    /// Time constant of the averaged current the remaining time is divided by, s: five
    /// minutes, long enough to see through a drive cycle's or a flight's phases (30 s put
    /// the Panasonic HWFET's remaining time 16 % off on average, 300 s 8 %).
    pub current_average_tau_s: Real,
    /// The remaining charge and times are to this multiple of the cells' cutoff voltage
    /// (1: the cutoff itself; 1.05: a landing reserve, as the thesis's missions keep).
    pub cutoff_multiple: Real,
    /// The window (time constant, s) the voltage's normalised innovation (`y²/S`) is
    /// averaged over, and the average above which the model and the pack disagree
    /// ([`flag::MODEL_MISMATCH`]): a filter whose model fits reads about 1.
    pub health_window_s: Real,
    /// The average above which the model and the pack disagree.
    pub health_limit: Real,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            voltage_sigma_v: 0.04,
            current_sigma_a: 0.2,
            current_offset_sigma_a: 0.5,
            resistance_scale_sigma: 0.3,
            capacity_scale_sigma: 0.05,
            scale_walk_per_sqrt_s: 1e-3,
            gate_sigmas: 5.0,
            max_step_s: 10.0,
            current_average_tau_s: 300.0,
            cutoff_multiple: 1.0,
            health_window_s: 300.0,
            health_limit: HEALTH_LIMIT,
        }
    }
}

/// [`Estimate::flags`]: what the last sample was or did.
pub mod flag {
    /// A field was NaN or infinite: the sample was ignored.
    pub const NON_FINITE_INPUT: u16 = 1;
    /// Time did not advance: the sample was ignored (the clock taken from it).
    pub const TIME_NOT_ADVANCING: u16 = 1 << 1;
    /// A step longer than the configured maximum: counted with the mean current, flagged.
    pub const TIME_JUMP: u16 = 1 << 2;
    /// The voltage was beyond the gate: counted, the voltage not used.
    pub const VOLTAGE_REJECTED: u16 = 1 << 3;
    /// Charging current (regeneration, a charger): counted, the voltage not used.
    pub const CHARGING: u16 = 1 << 4;
    /// The model could not be evaluated here (the pack past its curve's end).
    pub const OUTSIDE_MODEL: u16 = 1 << 5;
    /// Samples were missed: this step is over 2.5 × the usual (counted with the mean).
    pub const SAMPLE_DROPPED: u16 = 1 << 6;
    /// The current reads the same to the bit while the voltage jumps up and down as when a
    /// load is taken off and put on: a stuck sensor (the voltage then carries the estimate).
    pub const CURRENT_STUCK: u16 = 1 << 7;
    /// The current sensor's offset, as learned, is beyond 2σ of nothing and 2 % of 1C.
    pub const CURRENT_OFFSET: u16 = 1 << 8;
    /// The model and the pack disagree: the voltage's innovation beyond its stated
    /// uncertainty over the health window ([`super::Estimate::innovation_ratio`] above the
    /// limit), the filter's charge running off the sensor's count (by more than a third
    /// of it over a tenth of the capacity), or (a table cell's) its capacity scale learned
    /// up and then down (or down and up) by a tenth each: the cell file and the pack differ (another cell,
    /// a damaged or much aged one). The estimate counts the current alone, at the last
    /// good capacity and offset, until they agree again (both below half; never after the
    /// capacity's back and forth).
    pub const MODEL_MISMATCH: u16 = 1 << 9;
    /// A learned resistance or capacity scale is pinned at its bound: the model cannot
    /// reach the pack within what the filter allows.
    pub const SCALE_AT_BOUND: u16 = 1 << 10;
    /// The pack was under load at power-up (above a twentieth of 1C): its charge was taken
    /// from a loaded voltage, less sure than a rested one's. Raised until a tenth of the
    /// capacity has been counted and the voltage has corrected it.
    pub const NOT_RESTED: u16 = 1 << 11;
    /// The cells are more than [`super::BEYOND_TABLES_K`] outside their tables'
    /// temperatures: the resistances are carried along the Arrhenius law, not measured
    /// there (a cell fitted at 25 °C flown at 0 °C), and the estimate is that much less sure.
    pub const BEYOND_TABLES: u16 = 1 << 12;
}

/// What the estimator knows after a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate {
    /// Time of the sample, s.
    pub time_s: f64,
    /// Pack charge used, A·h, and its 1σ.
    pub charge_used_ah: f64,
    /// 1σ of the charge used, A·h.
    pub charge_used_sigma_ah: Real,
    /// `1 − used/(rated × capacity scale)`, in [0, 1], and its 1σ.
    pub state_of_charge: Real,
    /// 1σ of the state of charge.
    pub state_of_charge_sigma: Real,
    /// The cells' resistance and capacity as learned, as multiples of the model's.
    pub resistance_scale: Real,
    /// The cells' capacity as learned, a multiple of the model's.
    pub capacity_scale: Real,
    /// Pack charge left before the cells reach cutoff at the present (averaged) current,
    /// A·h: less under load and in the cold than the state of charge says.
    pub remaining_ah: Real,
    /// Time until cutoff, s (infinite at no current), and its 1σ from the charge's: the
    /// energy left over the averaged power, or, where the current holds constant (a lab
    /// cycler's), the charge over the current.
    pub remaining_s: Real,
    /// 1σ of the time until cutoff, s.
    pub remaining_sigma_s: Real,
    /// Energy left before cutoff at the present averaged power, W·h (the model's voltage
    /// from here to the cutoff; at no load, the charge left at the present voltage).
    pub remaining_wh: Real,
    /// Where the estimator has the vehicle's needs ([`Estimator::set_flight_power`]; else
    /// all 0): the loiter (minimum-power) and best-range airspeeds at the present
    /// altitude, m/s, the pack power each takes, W, and the time to cutoff at each, s, 1σ.
    pub loiter_speed_m_s: Real,
    /// Pack power at the loiter speed, W.
    pub loiter_power_w: Real,
    /// Time to cutoff at the loiter speed, s.
    pub loiter_remaining_s: Real,
    /// Its 1σ, s.
    pub loiter_remaining_sigma_s: Real,
    /// Best-range airspeed at the present altitude, m/s.
    pub cruise_speed_m_s: Real,
    /// Pack power at the best-range speed, W.
    pub cruise_power_w: Real,
    /// Time to cutoff at the best-range speed, s.
    pub cruise_remaining_s: Real,
    /// Its 1σ, s.
    pub cruise_remaining_sigma_s: Real,
    /// The tables' power as this flight has corrected it (1: as tabulated).
    pub power_scale: Real,
    /// Distance to cutoff at the best-range speed into the headwind, m, and its 1σ.
    pub range_m: Real,
    /// 1σ of the distance to cutoff, m.
    pub range_sigma_m: Real,
    /// Energy left at cutoff after flying the distance home at the best-range speed into
    /// the headwind, W·h (negative: it does not reach; −∞: the wind is faster), 1σ.
    pub return_margin_wh: Real,
    /// 1σ of the return margin, W·h.
    pub return_margin_sigma_wh: Real,
    /// The averaged pack current, A (less the learned offset).
    pub average_current_a: Real,
    /// The current sensor's offset as learned, A (the sensor reads this much high), 1σ.
    pub current_offset_a: Real,
    /// 1σ of the learned offset, A.
    pub current_offset_sigma_a: Real,
    /// The voltage's normalised innovation squared (`y²/S`), averaged over the health
    /// window: about 1 when the model fits the pack; above the limit,
    /// [`flag::MODEL_MISMATCH`].
    pub innovation_ratio: Real,
    /// [`flag`] bits of the last sample.
    pub flags: u16,
}

/// The filter's state: fixed size, caller-owned, about 0.4 KB with its pack.
#[derive(Debug, Clone)]
pub struct Estimator {
    pack: Pack,
    cfg: EstimatorConfig,
    /// Charge used (pack A·h, a running sum in f64), the current offset (A), resistance
    /// scale − 1, capacity scale − 1; their covariance.
    q_ah: f64,
    offset_a: Real,
    rho: Real,
    kappa: Real,
    p: [[Real; N]; N],
    cell: DynamicState<Real>,
    last: Option<(f64, Real)>,
    /// The usual step between samples (averaged), s; the last voltage (cell, V); how many
    /// voltage jumps came with a current unchanged to the bit in the present run of it
    /// (bit 0: one up, bit 1: one down).
    usual_step_s: Real,
    last_cell_v: Real,
    stuck_jumps: u16,
    average_current_a: Real,
    /// The averaged pack power, W: a flight (and a drive cycle) draws a power, so its
    /// current rises as the voltage falls; the time left is the energy over it.
    average_power_w: Real,
    /// The last cutoff charges (cell A·h) at the present, loiter and cruise powers: where
    /// the next root search starts.
    cut_hint: [Real; 3],
    /// The averages are exponential, started from nothing: this is their weight so far
    /// (1 − e^(−t/τ)), which they are divided by, so that before τ has passed they are
    /// the mean of what was seen rather than pulled towards the first sample.
    average_weight: Real,
    /// The averages as accumulated (before the division by their weight).
    sum_current_a: Real,
    sum_power_w: Real,
    /// The current's step between samples, A, averaged as the current is (as accumulated):
    /// a cycler's constant current barely moves, a flight's or a drive cycle's does.
    sum_jitter_a: Real,
    /// The vehicle's needs by altitude, and the last altitude measured (m).
    power: Option<FlightPower>,
    /// The tables' power × this is what the pack delivers ([`Self::learn_power_scale`]).
    power_scale: Real,
    altitude_m: Real,
    /// The loiter and the cruise answers are refreshed on alternate samples (each costs
    /// about as much as the rest of an update); the other is the last sample's.
    flight: FlightEstimate,
    cruise_turn: bool,
    health: Health,
    /// The filter on the cells' tabulated equivalent circuit, when they have one (the
    /// states above are then its charge, offset and scales; `p` and `cell` unused).
    table: Option<TableFilter>,
    /// The first sample was under load ([`flag::NOT_RESTED`]).
    loaded_start: bool,
    estimate: Estimate,
}

/// The model's agreement with the pack: the normalised innovation averaged (weighted as
/// the current's average is), and the scales as they were while it was good.
#[derive(Debug, Clone, Copy, Default)]
struct Health {
    sum: Real,
    weight: Real,
    /// The charge the filter moved off the sensor's count (the voltage's corrections and
    /// the learned offset's share), and the sensor's count, pack A·h, each forgotten over
    /// [`HEALTH_CHARGE_WINDOW`] of the pack's capacity counted.
    corrected_ah: Real,
    counted_ah: Real,
    /// The sensor's count since the start, pack A·h: the share is read only after the
    /// first window, while the voltage corrects the start's guess of the charge.
    settled_ah: Real,
    mismatch: bool,
    /// The learned capacity scale's range so far, and the most it has risen from its
    /// lowest and fallen from its highest ([`CAPACITY_REVERSAL`]).
    kappa_range: Option<(Real, Real)>,
    kappa_rise: Real,
    kappa_fall: Real,
    good_rho: Real,
    good_kappa: Real,
    good_offset_a: Real,
}

impl Health {
    /// One step's charge as the filter counted it (less the learned offset) and as the
    /// sensor did, pack A·h, into the share's sums (forgotten over `window_ah`).
    fn count(&mut self, filtered_ah: Real, sensor_ah: Real, window_ah: Real) {
        // The window runs on the charge drawn; a regenerating step moves the count back
        // as the sensor says, and only its offset's share is the filter's.
        let drawn = sensor_ah.max(0.0);
        // Saturating: only whether the first window has passed matters.
        self.settled_ah = (self.settled_ah + drawn).min(2.0 * window_ah);
        if self.settled_ah > window_ah {
            let forget = Scalar::exp(-drawn / window_ah.max(1e-9));
            self.corrected_ah = forget * self.corrected_ah + (filtered_ah - sensor_ah);
            self.counted_ah = forget * self.counted_ah + drawn;
        }
    }

    /// The windowed normalised innovation (0 before any).
    fn ratio(&self) -> Real {
        if self.weight > 0.0 {
            self.sum / self.weight
        } else {
            0.0
        }
    }
}

/// The scales' bounds (as scale − 1): a resistance from a tenth to six times the model's,
/// a capacity within ±50 %.
const RHO_RANGE: (Real, Real) = (-0.9, 5.0);
/// The offset and the scales are learned only below this fraction of the model's
/// capacity at the present current.
const LEARN_BELOW: Real = 0.85;
/// The time constant the tables' power scale is learned with, s.
const POWER_SCALE_TAU_S: Real = 600.0;
/// The bracket tried around the last cutoff charge, a fraction of the curve's length.
const HINT_BRACKET: Real = 0.01;
/// Iterations of a cutoff root search (bisection's worst case over the curve at 1e-6).
const ROOT_ITERATIONS: u32 = 80;
/// A cell-voltage step between two samples that a fixed current does not make, V.
const STUCK_JUMP_V: Real = 0.025;
/// Intervals of the energy-to-cutoff integral (even, for Simpson's rule).
const SIMPSON_INTERVALS: usize = 8;
/// States: charge, offset, resistance scale, capacity scale.
const N: usize = 4;
/// The default health limit: the normalised innovation averaged over the window. A
/// filter that fits reads about 1; the shipped cells on their own logs read at most 5.2
/// (the efset cell at −20 °C, whose Tremblay model misses by 45 mV RMS there), the
/// Panasonic cells under 2; another cell's file reaches 25–50.
pub const HEALTH_LIMIT: Real = 6.0;
/// One sample's normalised innovation counts at most this much in the average: a spike
/// the gate rejects is not a disagreement of the model.
const HEALTH_SAMPLE_MAX: Real = 50.0;
/// The voltage's share of the charge, over the window: the charge it moved the count by
/// over the charge counted, beyond which the model and the pack disagree. A filter whose
/// model fits moves the count a few per cent (a sensor's offset before it is learned, 10 %
/// of a 1.6 A mean for a 0.15 A offset); another cell's file as much as the count itself.
const HEALTH_CHARGE_SHARE: Real = 0.35;
/// The current's mean step between samples, as a fraction of the current, below which the
/// load is a constant current.
const STEADY_CURRENT: Real = 0.01;
/// How far outside its tables' temperatures (K) a table cell is flown before
/// [`flag::BEYOND_TABLES`]: a few kelvin of the Arrhenius law's carry-on are as good as
/// the tables.
pub const BEYOND_TABLES_K: Real = 5.0;
/// A capacity scale that has both risen and fallen by this much within one discharge (the
/// table filter's): a pack's capacity does not move back and forth in a flight, a model
/// that needs it to is another cell's (an aged pack's scale moves one way, and settles).
const CAPACITY_REVERSAL: Real = 0.1;
/// The share is read over this fraction of the pack's capacity counted (and only once
/// half of it has been, after the first such fraction: the start's settling).
const HEALTH_CHARGE_WINDOW: Real = 0.1;
const KAPPA_RANGE: (Real, Real) = (-0.5, 0.5);

impl Estimator {
    /// An estimator for `pack`, started on the first sample it is given: its charge from
    /// that voltage (best at rest), its scales at 1. Its model is the cells' own: their
    /// tabulated equivalent circuit when they have one (six states, the tables read at
    /// the cells' temperature, the remaining charge from the cell run forward: the `table` module),
    /// else the Tremblay cell with its dynamics stepped beside four states.
    pub fn new(pack: Pack, cfg: EstimatorConfig) -> Self {
        let table = pack.equivalent_circuit().map(TableFilter::new);
        Self {
            pack,
            cfg,
            q_ah: 0.0,
            offset_a: 0.0,
            rho: 0.0,
            kappa: 0.0,
            p: [[0.0; N]; N],
            cell: DynamicState::rest(),
            last: None,
            usual_step_s: 0.0,
            last_cell_v: 0.0,
            stuck_jumps: 0,
            average_current_a: 0.0,
            average_power_w: 0.0,
            cut_hint: [0.0; 3],
            average_weight: 0.0,
            sum_current_a: 0.0,
            sum_power_w: 0.0,
            sum_jitter_a: 0.0,
            power: None,
            power_scale: 1.0,
            altitude_m: 0.0,
            flight: FlightEstimate::default(),
            cruise_turn: false,
            health: Health::default(),
            table,
            loaded_start: false,
            estimate: Estimate::default(),
        }
    }

    /// Gives the estimator what the vehicle needs to fly ([`FlightPower::of`] its
    /// tables), for the loiter and cruise times, the range and the return margin.
    pub fn set_flight_power(&mut self, power: FlightPower) {
        self.power = Some(power);
    }

    /// The last estimate.
    pub fn estimate(&self) -> &Estimate {
        &self.estimate
    }

    /// Takes one sample; returns what is known after it.
    pub fn update(&mut self, m: &Measurement) -> &Estimate {
        let finite = m.time_s.is_finite()
            && m.pack_voltage_v.is_finite()
            && m.pack_current_a.is_finite()
            && m.temperature_k.is_finite()
            && m.temperature_k > 0.0;
        if !finite {
            self.estimate.flags = flag::NON_FINITE_INPUT;
            return &self.estimate;
        }
        let Some((t0, i0)) = self.last else {
            self.start(m);
            return &self.estimate;
        };
        let dt = m.time_s - t0;
        if dt <= 0.0 {
            self.last = Some((m.time_s, m.pack_current_a));
            self.estimate.flags = flag::TIME_NOT_ADVANCING;
            return &self.estimate;
        }
        let mut flags = 0;
        if dt > wide(self.cfg.max_step_s) {
            flags |= flag::TIME_JUMP;
        } else if self.usual_step_s > 0.0 && r(dt) > 2.5 * self.usual_step_s {
            flags |= flag::SAMPLE_DROPPED;
        }
        // The usual step follows the log's rate (a few samples after it changes, e.g. a
        // launch's short steps giving way to a loiter's), so a new rate is not a dropout.
        if self.usual_step_s > 0.0 && dt <= wide(self.cfg.max_step_s) {
            self.usual_step_s += 0.1 * (r(dt) - self.usual_step_s);
        } else if self.usual_step_s <= 0.0 {
            self.usual_step_s = r(dt);
        }
        flags |= self.stuck(m, i0);
        flags |= self.predict(m, i0, r(dt));
        flags |= self.read_tables(m);
        if m.pack_current_a < 0.0 {
            flags |= flag::CHARGING;
        } else if self.table.is_some() {
            flags |= self.correct_table(m, r(dt));
        } else {
            flags |= self.correct(m, r(dt));
        }
        self.last = Some((m.time_s, m.pack_current_a));
        self.run_forward(m);
        self.publish(m, flags, false);
        &self.estimate
    }

    /// A stuck current sensor: its reading the same to the bit across steps in which the
    /// cell voltage jumped both up and down by more than a fixed current lets it (25 mV):
    /// a load taken off and put on that the sensor did not see. One way only is normal —
    /// the fall near empty at a constant current, the rise of the relaxation at rest.
    fn stuck(&mut self, m: &Measurement, i0: Real) -> u16 {
        let v = m.pack_voltage_v / Real::from(self.pack.series());
        let step = v - self.last_cell_v;
        self.last_cell_v = v;
        if m.pack_current_a.to_bits() != i0.to_bits() {
            self.stuck_jumps = 0;
            return 0;
        }
        if step > STUCK_JUMP_V {
            self.stuck_jumps |= 1;
        } else if step < -STUCK_JUMP_V {
            self.stuck_jumps |= 2;
        }
        if self.stuck_jumps == 3 {
            flag::CURRENT_STUCK
        } else {
            0
        }
    }

    /// The first sample: the charge from the voltage, its 1σ from the voltage's through the
    /// curve's slope there.
    fn start(&mut self, m: &Measurement) {
        let i = m.pack_current_a.max(0.0);
        self.loaded_start = i > 0.05 * self.pack.rated_capacity_ah();
        if self.table.is_some() {
            let shape = self.shape();
            let cell_k = self.cell_temperature_k(m);
            let mut flags = 0;
            if let (Some(cell), Some(t)) = (self.pack.equivalent_circuit(), &mut self.table) {
                let (q, f) = t.start(cell, &shape, m.pack_voltage_v, m.pack_current_a, cell_k);
                self.q_ah = q;
                flags = f;
            }
            self.average_current_a = i;
            self.average_power_w = i * m.pack_voltage_v;
            self.last_cell_v = m.pack_voltage_v / Real::from(self.pack.series());
            self.last = Some((m.time_s, m.pack_current_a));
            self.publish(m, flags, true);
            return;
        }
        // On the Tremblay cell's own curve, the cell this filter runs on (its pack carries
        // no tables: `new` strips them), without the pack's table-cell path in its code.
        let (q, flags) =
            match self
                .pack
                .capacity_used_from_curve(m.pack_voltage_v, i, m.temperature_k)
            {
                Ok(e) => (e.capacity_used_ah, 0),
                Err(_) => (0.0, flag::OUTSIDE_MODEL),
            };
        self.q_ah = wide(q);
        let slope = self.slope_v_per_ah(q, i, m.temperature_k).abs().max(1e-3);
        let sq = self.cfg.voltage_sigma_v / slope;
        let c = &self.cfg;
        let diag = [
            sq,
            c.current_offset_sigma_a,
            c.resistance_scale_sigma,
            c.capacity_scale_sigma,
        ];
        self.p = [[0.0; N]; N];
        for (k, s) in diag.iter().enumerate() {
            if let Some(v) = self.p.get_mut(k).and_then(|row| row.get_mut(k)) {
                *v = s * s;
            }
        }
        self.average_current_a = i;
        self.average_power_w = i * m.pack_voltage_v;
        self.last_cell_v = m.pack_voltage_v / Real::from(self.pack.series());
        self.last = Some((m.time_s, m.pack_current_a));
        self.publish(m, flags, true);
    }

    /// Counting: the charge by the mean of the two currents less the offset, then the
    /// model's own prediction (the table cell's, or the Tremblay cell's), and the
    /// averages.
    fn predict(&mut self, m: &Measurement, i0: Real, dt: Real) -> u16 {
        let sensor_mean = 0.5 * (i0 + m.pack_current_a);
        let mean = sensor_mean - self.offset_a;
        let q_before = self.q_ah;
        self.q_ah = (self.q_ah + wide(mean * dt) / 3600.0).max(0.0);
        let window_ah = self.health_window_ah();
        self.health.count(
            r(self.q_ah - q_before),
            sensor_mean * dt / 3600.0,
            window_ah,
        );
        if self.table.is_some() {
            let np = Real::from(self.pack.parallel());
            let sample = table::Sample {
                pack_v: m.pack_voltage_v,
                cell_a: mean / np,
                step_a: (m.pack_current_a - i0) / np,
                cell_k: self.cell_temperature_k(m),
                ambient_k: m.temperature_k,
                mean_a: self.average_current_a / np,
            };
            let shape = self.shape();
            let (q_ah, offset_a, rho, kappa) = (self.q_ah, self.offset_a, self.rho, self.kappa);
            if let (Some(cell), Some(t)) = (self.pack.equivalent_circuit(), &mut self.table) {
                let (mut q_ah, mut offset_a, mut rho, mut kappa) = (q_ah, offset_a, rho, kappa);
                let x = table::States {
                    q_ah: &mut q_ah,
                    offset_a: &mut offset_a,
                    rho: &mut rho,
                    kappa: &mut kappa,
                };
                t.predict(cell, &x, &shape, q_before, &sample, dt);
            }
        } else {
            self.predict_tremblay(q_before, mean, m.temperature_k, dt);
        }
        let a = 1.0 - Scalar::exp(-dt / self.cfg.current_average_tau_s.max(1e-3));
        let i = self.current_a(m);
        self.sum_current_a += a * (i - self.sum_current_a);
        self.sum_power_w += a * (i * m.pack_voltage_v - self.sum_power_w);
        self.average_weight += a * (1.0 - self.average_weight);
        if self.average_weight > 0.0 {
            self.average_current_a = self.sum_current_a / self.average_weight;
            self.average_power_w = self.sum_power_w / self.average_weight;
        }
        self.sum_jitter_a += a * (Scalar::abs(m.pack_current_a - i0) - self.sum_jitter_a);
        0
    }

    /// Whether the load is a constant current (a lab cycler's: its steps between samples
    /// under [`STEADY_CURRENT`] of it on average), so that the time left is the charge
    /// over the current rather than the energy over the power (a flight's, whose current
    /// rises as the voltage falls; its sensor's noise alone moves it more).
    fn current_steady(&self) -> bool {
        self.average_weight > 0.0
            && self.average_current_a > 1e-3
            && self.sum_jitter_a / self.average_weight < STEADY_CURRENT * self.average_current_a
    }

    /// The Tremblay cell's prediction: its dynamics stepped beside the filter, the
    /// covariance carried through `F` (the charge's dependence on the offset, `−dt`) and
    /// grown by the noise and the scales' walk.
    fn predict_tremblay(&mut self, q_before: f64, mean: Real, ambient_k: Real, dt: Real) {
        self.pack
            .advance(&mut self.cell, r(q_before), mean, ambient_k, dt);
        // P ← F·P·Fᵀ, F = I but F[0][1] = −dt/3600: row and column 0 take −dt/3600 of 1's.
        let f = -dt / 3600.0;
        let p = self.p;
        let at = |i: usize, j: usize| p.get(i).and_then(|r| r.get(j)).copied().unwrap_or(0.0);
        for (i, row) in self.p.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                let mut x = at(i, j);
                if i == 0 {
                    x += f * at(1, j);
                }
                if j == 0 {
                    x += f * at(i, 1);
                }
                if i == 0 && j == 0 {
                    x += f * f * at(1, 1);
                }
                *v = x;
            }
        }
        // A stuck sensor's count is no better than a guess of a 1C current: the voltage
        // then carries the charge.
        let sigma_i = if self.stuck_jumps == 3 {
            self.pack.rated_capacity_ah()
        } else {
            self.cfg.current_sigma_a
        };
        let sq = sigma_i * dt / 3600.0;
        let walk = self.cfg.scale_walk_per_sqrt_s;
        // A sensor without an offset (its σ 0) has none to wander.
        let offset_walk = if self.cfg.current_offset_sigma_a > 0.0 {
            walk * walk * dt
        } else {
            0.0
        };
        for k in 0..N {
            let grow = match k {
                0 => sq * sq,
                1 => offset_walk,
                _ => walk * walk * dt,
            };
            if let Some(v) = self.p.get_mut(k).and_then(|row| row.get_mut(k)) {
                *v += grow;
            }
        }
    }

    /// The cells' temperature, K: measured where the autopilot has a sensor on them (and
    /// it reads a temperature a cell can have), else the thermal model's.
    fn cell_temperature_k(&self, m: &Measurement) -> Real {
        if m.cell_temperature_k > 200.0 && m.cell_temperature_k < 400.0 {
            m.cell_temperature_k
        } else if let (Some(cell), Some(t)) = (self.pack.equivalent_circuit(), &self.table) {
            t.cell_temperature_k(cell, m.temperature_k)
        } else {
            self.pack
                .dynamics()
                .cell_temperature_k(&self.cell, m.temperature_k)
        }
    }

    /// The measured pack current less the learned offset, A, as the model takes it (≥ 0).
    fn current_a(&self, m: &Measurement) -> Real {
        (m.pack_current_a - self.offset_a).max(0.0)
    }

    /// The model's operating point at the sample's current and the cells' temperature:
    /// evaluated once per correction, shared by the voltage and its derivatives.
    fn operating_point(&self, m: &Measurement) -> Option<OperatingPoint<Real>> {
        let i = self.current_a(m) / Real::from(self.pack.parallel());
        self.pack
            .cell()
            .coefficients()
            .at(i, self.cell_temperature_k(m))
            .ok()
    }

    /// The model's cell voltage for the states at the operating point, V, or None past its
    /// curve.
    fn model_v(
        &self,
        op: &OperatingPoint<Real>,
        q_pack: Real,
        rho: Real,
        kappa: Real,
        m: &Measurement,
    ) -> Option<Real> {
        let np = Real::from(self.pack.parallel());
        let i = self.current_a(m) / np;
        let t = self.cell_temperature_k(m);
        let c = self.pack.cell().coefficients();
        let q = q_pack / np / (1.0 + kappa);
        let v = op.voltage_v(q).ok()?;
        Some(
            v - self
                .pack
                .dynamics()
                .overpotential_v(&self.cell, q, op.max_capacity_ah)
                - rho * c.resistance_ohm(t) * i,
        )
    }

    /// The charge the health's share is read over, pack A·h.
    fn health_window_ah(&self) -> Real {
        HEALTH_CHARGE_WINDOW
            * self.pack.cell().rated_capacity_ah()
            * Real::from(self.pack.parallel())
    }

    /// A sample past the model, into the health average as the largest disagreement.
    fn outside(&mut self, dt: Real) -> u16 {
        if self.watch(HEALTH_SAMPLE_MAX, 0.0, dt) {
            flag::MODEL_MISMATCH
        } else {
            0
        }
    }

    /// Takes one normalised innovation into the health average, and the charge the filter
    /// moved off the sensor's count into the voltage's share; true while the model and
    /// the pack disagree: the windowed innovation above the limit, the share above
    /// [`HEALTH_CHARGE_SHARE`], or the capacity scale back and forth
    /// ([`CAPACITY_REVERSAL`]; for the rest of the discharge). Entering that, the scales and the offset go back to their
    /// last good values: what the filter learned while the model drifted off the pack is
    /// not the pack.
    /// `correction_ah` is what this sample's voltage moves (or, while they disagree, would
    /// move) the count by, pack A·h.
    fn watch(&mut self, nis: Real, correction_ah: Real, dt: Real) -> bool {
        let a = 1.0 - Scalar::exp(-dt / self.cfg.health_window_s.max(1e-3));
        let window_ah = self.health_window_ah();
        let h = &mut self.health;
        if h.settled_ah > window_ah {
            h.corrected_ah += correction_ah;
        }
        h.sum += a * (nis.min(HEALTH_SAMPLE_MAX) - h.sum);
        h.weight += a * (1.0 - h.weight);
        let ratio = h.ratio();
        let (lo, hi) = h.kappa_range.unwrap_or((self.kappa, self.kappa));
        let (lo, hi) = (lo.min(self.kappa), hi.max(self.kappa));
        h.kappa_range = Some((lo, hi));
        h.kappa_rise = h.kappa_rise.max(self.kappa - lo);
        h.kappa_fall = h.kappa_fall.max(hi - self.kappa);
        // The table filter's alone: it learns the capacity only once a tenth of it is
        // counted, where the Tremblay filter's scale moves with its model's misfit along a
        // drive cycle from the start (on the Panasonic cycles, back and forth by 0.15).
        let reversed = self.table.is_some()
            && h.kappa_rise > CAPACITY_REVERSAL
            && h.kappa_fall > CAPACITY_REVERSAL;
        let share_off = h.counted_ah > 0.5 * window_ah
            && Scalar::abs(h.corrected_ah) > HEALTH_CHARGE_SHARE * h.counted_ah;
        let share_back = Scalar::abs(h.corrected_ah) < 0.5 * HEALTH_CHARGE_SHARE * h.counted_ah;
        // A minute's worth of the window seen first: the first samples alone say little.
        let seen = h.weight > 1.0 - Scalar::exp(-60.0 / self.cfg.health_window_s.max(1e-3));
        let agree = ratio < 0.5 * self.cfg.health_limit && share_back && !reversed;
        if !h.mismatch && ((seen && ratio > self.cfg.health_limit) || share_off || reversed) {
            h.mismatch = true;
            self.rho = h.good_rho;
            self.kappa = h.good_kappa;
            self.offset_a = h.good_offset_a;
        } else if h.mismatch && agree {
            h.mismatch = false;
        }
        if !h.mismatch && agree {
            h.good_rho = self.rho;
            h.good_kappa = self.kappa;
            h.good_offset_a = self.offset_a;
        }
        h.mismatch
    }

    /// The pack and the settings as the table filter takes them.
    fn shape(&self) -> table::Shape {
        // A stuck sensor's count is no better than a guess of a 1C current (as the
        // Tremblay filter's).
        let current_sigma_a = if self.stuck_jumps == 3 {
            self.pack.rated_capacity_ah()
        } else {
            self.cfg.current_sigma_a
        };
        table::Shape {
            series: Real::from(self.pack.series()),
            parallel: Real::from(self.pack.parallel()),
            voltage_sigma_v: self.cfg.voltage_sigma_v,
            current_sigma_a,
            offset_sigma_a: self.cfg.current_offset_sigma_a,
            resistance_sigma: self.cfg.resistance_scale_sigma,
            capacity_sigma: self.cfg.capacity_scale_sigma,
            walk_per_sqrt_s: self.cfg.scale_walk_per_sqrt_s,
        }
    }

    /// The table filter's states, copied out (written back by [`Self::set_states`]).
    fn states(&self) -> (f64, Real, Real, Real) {
        (self.q_ah, self.offset_a, self.rho, self.kappa)
    }

    fn set_states(&mut self, (q_ah, offset_a, rho, kappa): (f64, Real, Real, Real)) {
        (self.q_ah, self.offset_a, self.rho, self.kappa) = (q_ah, offset_a, rho, kappa);
    }

    /// The table filter's rows read towards the cells' temperature, and its charge from
    /// the power-up sample once they are.
    fn read_tables(&mut self, m: &Measurement) -> u16 {
        let (shape, cell_k) = (self.shape(), self.cell_temperature_k(m));
        let (mut q_ah, mut offset_a, mut rho, mut kappa) = self.states();
        let (Some(cell), Some(t)) = (self.pack.equivalent_circuit(), &mut self.table) else {
            return 0;
        };
        let mut x = table::States {
            q_ah: &mut q_ah,
            offset_a: &mut offset_a,
            rho: &mut rho,
            kappa: &mut kappa,
        };
        let flags = t.read_tables(cell, &mut x, &shape, cell_k);
        self.set_states((q_ah, offset_a, rho, kappa));
        flags
    }

    /// The table filter's voltage correction, gated and watched as the Tremblay
    /// filter's ([`Self::correct`]).
    fn correct_table(&mut self, m: &Measurement, dt: Real) -> u16 {
        let shape = self.shape();
        let now = table::Sample {
            pack_v: m.pack_voltage_v,
            cell_a: self.current_a(m) / shape.parallel,
            step_a: 0.0,
            cell_k: self.cell_temperature_k(m),
            ambient_k: m.temperature_k,
            mean_a: self.average_current_a / shape.parallel,
        };
        let (mut q_ah, mut offset_a, mut rho, mut kappa) = self.states();
        let innovation = {
            let (Some(cell), Some(t)) = (self.pack.equivalent_circuit(), &self.table) else {
                return 0;
            };
            if !t.is_ready() {
                return 0;
            }
            let x = table::States {
                q_ah: &mut q_ah,
                offset_a: &mut offset_a,
                rho: &mut rho,
                kappa: &mut kappa,
            };
            t.innovation(cell, &x, &shape, &now)
        };
        let Some(inn) = innovation else {
            return flag::OUTSIDE_MODEL | self.outside(dt);
        };
        let (y, var, ph) = inn;
        if var.is_nan() || var <= 0.0 {
            return flag::VOLTAGE_REJECTED;
        }
        let ph0 = ph.get(0).copied().unwrap_or(0.0);
        if self.watch(y * y / var, ph0 / var * y, dt) {
            return flag::MODEL_MISMATCH;
        }
        if y * y > self.cfg.gate_sigmas * self.cfg.gate_sigmas * var {
            return flag::VOLTAGE_REJECTED;
        }
        let (mut q_ah, mut offset_a, mut rho, mut kappa) = self.states();
        if let (Some(cell), Some(t)) = (self.pack.equivalent_circuit(), &mut self.table) {
            let mut x = table::States {
                q_ah: &mut q_ah,
                offset_a: &mut offset_a,
                rho: &mut rho,
                kappa: &mut kappa,
            };
            t.update(
                cell,
                &mut x,
                &shape,
                inn,
                LEARN_BELOW,
                RHO_RANGE,
                KAPPA_RANGE,
            );
        }
        self.set_states((q_ah, offset_a, rho, kappa));
        0
    }

    /// The table filter's forward runs, a few steps this sample.
    fn run_forward(&mut self, m: &Measurement) {
        let shape = self.shape();
        let q_ah = self.q_ah;
        if let (Some(cell), Some(t)) = (self.pack.equivalent_circuit(), &mut self.table) {
            t.run_forward(cell, &shape, m.temperature_k, q_ah);
        }
    }

    /// The charge's and the offset's 1σ (pack A·h, A).
    fn sigmas(&self) -> (Real, Real) {
        if let Some(t) = &self.table {
            return t.sigmas();
        }
        let d = |k: usize| {
            let v = self.p.get(k).and_then(|r| r.get(k)).copied().unwrap_or(0.0);
            Scalar::sqrt(v.max(0.0))
        };
        (d(0), d(1))
    }

    /// The static curve's slope at a pack charge and current, V per pack A·h (for the
    /// first sample's uncertainty).
    fn slope_v_per_ah(&self, q_pack: Real, i: Real, t: Real) -> Real {
        let h = 0.01 * self.pack.rated_capacity_ah();
        let v = |q: Real| self.pack.voltage_v(q.max(0.0), i, t).unwrap_or(0.0);
        (v(q_pack + h) - v(q_pack - h)) / (2.0 * h)
    }

    /// The voltage's correction: one scalar EKF update, gated; none while the model and
    /// the pack disagree ([`Self::watch`]).
    fn correct(&mut self, m: &Measurement, dt: Real) -> u16 {
        let ns = Real::from(self.pack.series());
        let z = m.pack_voltage_v / ns;
        let (q, rho, kappa) = (r(self.q_ah), self.rho, self.kappa);
        // A loaded pack the model cannot place (past its curve's end while the pack still
        // delivers) disagrees with it as much as a sample can.
        let Some(op) = self.operating_point(m) else {
            return flag::OUTSIDE_MODEL | self.outside(dt);
        };
        let Some(h0) = self.model_v(&op, q, rho, kappa, m) else {
            return flag::OUTSIDE_MODEL | self.outside(dt);
        };
        // Derivatives by central differences on the charge and the capacity scale; the
        // resistance scale enters linearly.
        let dq = 1e-3 * self.pack.rated_capacity_ah();
        let dk: Real = 1e-3;
        let diff = |a: Option<Real>, b: Option<Real>, step: Real| match (a, b) {
            (Some(a), Some(b)) => (a - b) / (2.0 * step),
            _ => 0.0,
        };
        let hq = diff(
            self.model_v(&op, q + dq, rho, kappa, m),
            self.model_v(&op, (q - dq).max(0.0), rho, kappa, m),
            dq,
        );
        let hk = diff(
            self.model_v(&op, q, rho, kappa + dk, m),
            self.model_v(&op, q, rho, kappa - dk, m),
            dk,
        );
        let np = Real::from(self.pack.parallel());
        let t = self.cell_temperature_k(m);
        let i = self.current_a(m) / np;
        let c = self.pack.cell().coefficients();
        let hr = -c.resistance_ohm(t) * i;
        // The offset is seen only through the charge it miscounts (P's coupling from the
        // prediction), not through its share of the drop R·i: that share is a few mV, the
        // size of the model's own error under a drive cycle's load, and taking it made the
        // filter learn a 0.2 A "offset" on a lab tester's current (HWFET, 25 °C) that was
        // the model's resistance error, and a capacity scale of 0.84 to go with it.
        let hb = 0.0;
        let hv = [hq, hb, hr, hk];
        // P·Hᵀ and S = H·P·Hᵀ + σ².
        let mut ph = [0.0; N];
        for (out, row) in ph.iter_mut().zip(&self.p) {
            *out = row.iter().zip(&hv).map(|(p, h)| p * h).sum();
        }
        let s = hv.iter().zip(&ph).map(|(h, p)| h * p).sum::<Real>()
            + self.cfg.voltage_sigma_v * self.cfg.voltage_sigma_v;
        let y = z - h0;
        if s.is_nan() || s <= 0.0 {
            return flag::VOLTAGE_REJECTED;
        }
        if self.watch(y * y / s, ph[0] / s * y, dt) {
            return flag::MODEL_MISMATCH;
        }
        if y * y > self.cfg.gate_sigmas * self.cfg.gate_sigmas * s {
            return flag::VOLTAGE_REJECTED;
        }
        // Near empty the model is at its worst (the resistance there doubles in a way the
        // cell model does not follow): the charge is corrected, the offset and the scales
        // are left as learned. Joseph's form keeps P right for any gain.
        let learn = if q / np / (1.0 + kappa) < LEARN_BELOW * op.max_capacity_ah {
            1.0
        } else {
            0.0
        };
        let k = [
            ph[0] / s,
            learn * ph[1] / s,
            learn * ph[2] / s,
            learn * ph[3] / s,
        ];
        self.q_ah = (self.q_ah + wide(k[0] * y)).max(0.0);
        self.offset_a += k[1] * y;
        self.rho = (self.rho + k[2] * y).clamp(RHO_RANGE.0, RHO_RANGE.1);
        self.kappa = (self.kappa + k[3] * y).clamp(KAPPA_RANGE.0, KAPPA_RANGE.1);
        // Joseph: P ← (I − K·H)·P·(I − K·H)ᵀ + K·σ²·Kᵀ.
        let mut a = [[0.0; N]; N];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                let eye = if i == j { 1.0 } else { 0.0 };
                *v = eye - k.get(i).copied().unwrap_or(0.0) * hv.get(j).copied().unwrap_or(0.0);
            }
        }
        let ap = mul(&a, &self.p);
        let mut next = [[0.0; N]; N];
        let r2 = self.cfg.voltage_sigma_v * self.cfg.voltage_sigma_v;
        for (i, row) in next.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                let apat: Real = ap
                    .get(i)
                    .map(|api| {
                        api.iter()
                            .zip(a.get(j).into_iter().flatten())
                            .map(|(x, y)| x * y)
                            .sum()
                    })
                    .unwrap_or(0.0);
                *v =
                    apat + k.get(i).copied().unwrap_or(0.0) * r2 * k.get(j).copied().unwrap_or(0.0);
            }
        }
        self.p = next;
        0
    }

    /// The estimate from the states: the state of charge against the learned capacity, and
    /// the charge and time to cutoff at the averaged current.
    fn publish(&mut self, m: &Measurement, flags: u16, first: bool) {
        let scale = 1.0 + self.kappa;
        let rated = self.pack.rated_capacity_ah() * scale;
        let (sq, offset_sigma) = self.sigmas();
        let (i, p) = (self.average_current_a, self.average_power_w);
        let t = self.cell_temperature_k(m);
        // The averaged voltage (the averages' ratio), for the current a power draws here.
        let v = if i > 1e-3 && p > 0.0 {
            p / i
        } else {
            m.pack_voltage_v
        };
        let at_power = if i > 1e-3 && p > 1e-3 {
            self.left_at_power(0, p, v, t)
        } else {
            None
        };
        let (remaining, remaining_s, remaining_sigma_s, remaining_wh) = match at_power {
            Some((q, e)) if self.current_steady() => (q, q * 3600.0 / i, sq * 3600.0 / i, e),
            Some((q, e)) => {
                let per_ah = if q > 0.0 { e / q } else { 0.0 };
                (q, e * 3600.0 / p, sq * per_ah * 3600.0 / p, e)
            }
            None => {
                let to_cutoff = self.capacity_to_end_ah(i, t).map_or(0.0, |q| q * scale);
                let left = (to_cutoff - r(self.q_ah)).max(0.0);
                let at = |x: Real| {
                    if i > 1e-3 {
                        x * 3600.0 / i
                    } else {
                        Real::INFINITY
                    }
                };
                (left, at(left), at(sq), left * v)
            }
        };
        // Level this step: the altitude (where measured) moved less than 0.5 m/s.
        let dt = m.time_s - self.estimate.time_s;
        let level = !first
            && dt > 0.0
            && m.altitude_m.is_finite()
            && Scalar::abs(m.altitude_m - self.altitude_m) < 0.5 * r(dt);
        if m.altitude_m.is_finite() {
            self.altitude_m = m.altitude_m;
        }
        if level {
            self.learn_power_scale(m, r(dt));
        }
        self.refresh_flight(m, v, t, sq, first);
        let one_c = self.pack.rated_capacity_ah();
        let mut flags = if Scalar::abs(self.offset_a) > 2.0 * offset_sigma
            && Scalar::abs(self.offset_a) > 0.02 * one_c
        {
            flags | flag::CURRENT_OFFSET
        } else {
            flags
        };
        if self.health.mismatch {
            flags |= flag::MODEL_MISMATCH;
        }
        if self.loaded_start && self.health.settled_ah <= self.health_window_ah() {
            flags |= flag::NOT_RESTED;
        }
        if let Some(cell) = self.pack.equivalent_circuit() {
            let (cold, warm) = cell.temperature_range_k();
            if t < cold - BEYOND_TABLES_K || t > warm + BEYOND_TABLES_K {
                flags |= flag::BEYOND_TABLES;
            }
        }
        let pinned = |x: Real, (lo, hi): (Real, Real)| x <= lo + 1e-3 || x >= hi - 1e-3;
        if pinned(self.rho, RHO_RANGE) || pinned(self.kappa, KAPPA_RANGE) {
            flags |= flag::SCALE_AT_BOUND;
        }
        let innovation_ratio = self.health.ratio();
        let flight = self.flight;
        self.estimate = Estimate {
            time_s: m.time_s,
            charge_used_ah: self.q_ah,
            charge_used_sigma_ah: sq,
            state_of_charge: (1.0 - r(self.q_ah) / rated).clamp(0.0, 1.0),
            state_of_charge_sigma: sq / rated,
            resistance_scale: 1.0 + self.rho,
            capacity_scale: scale,
            remaining_ah: remaining,
            remaining_s,
            remaining_sigma_s,
            remaining_wh,
            loiter_speed_m_s: flight.loiter_speed_m_s,
            loiter_power_w: flight.loiter_power_w,
            loiter_remaining_s: flight.loiter_remaining_s,
            loiter_remaining_sigma_s: flight.loiter_remaining_sigma_s,
            cruise_speed_m_s: flight.cruise_speed_m_s,
            cruise_power_w: flight.cruise_power_w,
            cruise_remaining_s: flight.cruise_remaining_s,
            cruise_remaining_sigma_s: flight.cruise_remaining_sigma_s,
            power_scale: self.power_scale,
            range_m: flight.range_m,
            range_sigma_m: flight.range_sigma_m,
            return_margin_wh: flight.return_margin_wh,
            return_margin_sigma_wh: flight.return_margin_sigma_wh,
            average_current_a: i,
            current_offset_a: self.offset_a,
            current_offset_sigma_a: offset_sigma,
            innovation_ratio,
            flags,
        };
    }
}

/// The flight-dependent part of an [`Estimate`].
#[derive(Debug, Clone, Copy, Default)]
struct FlightEstimate {
    loiter_speed_m_s: Real,
    loiter_power_w: Real,
    loiter_remaining_s: Real,
    loiter_remaining_sigma_s: Real,
    cruise_speed_m_s: Real,
    cruise_power_w: Real,
    cruise_remaining_s: Real,
    cruise_remaining_sigma_s: Real,
    range_m: Real,
    range_sigma_m: Real,
    return_margin_wh: Real,
    return_margin_sigma_wh: Real,
}

impl Estimator {
    /// Pack charge (A·h) and energy (W·h) left before cutoff at a constant pack power
    /// (W), from the present charge: the current the power draws at the present voltage;
    /// the energy by Simpson's rule over the model's voltage from here to the cutoff
    /// (eight intervals: three points were 3 % short on the curve's exponential zone and
    /// knee; a trapezoid more).
    fn left_at_power(
        &mut self,
        which: usize,
        power_w: Real,
        pack_v: Real,
        t: Real,
    ) -> Option<(Real, Real)> {
        if let Some(table) = &mut self.table {
            return table.left(which, power_w, pack_v, self.q_ah);
        }
        let (ns, np) = (
            Real::from(self.pack.series()),
            Real::from(self.pack.parallel()),
        );
        let c = *self.pack.cell();
        let floor = ns * c.cutoff_v();
        let i = power_w / pack_v.max(floor) / np;
        let scale = 1.0 + self.kappa;
        let op = c.coefficients().at(i, t).ok()?;
        let end_v = self.cfg.cutoff_multiple * c.cutoff_v();
        let hint = self.cut_hint.get(which).copied().unwrap_or(0.0);
        let cut_cell = end_charge(&op, end_v, hint)?;
        if let Some(h) = self.cut_hint.get_mut(which) {
            *h = cut_cell;
        }
        let cut = cut_cell * np * scale;
        let q = r(self.q_ah);
        if cut <= q {
            return Some((0.0, 0.0));
        }
        let drop = self.rho * c.coefficients().resistance_ohm(t) * i;
        let v = |q_pack: Real| op.voltage_v(q_pack / np / scale).ok().map(|v| v - drop);
        // Composite Simpson over eight intervals, the last point the end voltage itself.
        let h = (cut - q) / SIMPSON_INTERVALS as Real;
        let mut sum = v(q)? + (end_v - drop);
        for k in 1..SIMPSON_INTERVALS {
            let w = if k % 2 == 1 { 4.0 } else { 2.0 };
            sum += w * v(q + k as Real * h)?;
        }
        let mean_cell_v = sum / (3.0 * SIMPSON_INTERVALS as Real);
        Some((cut - q, (cut - q) * ns * mean_cell_v))
    }

    /// Pack charge (A·h, the model's capacity) delivered at a constant pack current (A)
    /// and cell temperature (K) to the end voltage: the cutoff × the configured multiple.
    fn capacity_to_end_ah(&self, pack_current_a: Real, t: Real) -> Option<Real> {
        let np = Real::from(self.pack.parallel());
        // The table cell's answers come from its forward runs; until the first, and at
        // rest, the capacity it can reach at the cells' temperature.
        if let Some(cell) = self.pack.equivalent_circuit() {
            return Some(cell.capacity_at_ah(t) * np);
        }
        let c = self.pack.cell();
        c.capacity_to_voltage_ah(
            self.cfg.cutoff_multiple * c.cutoff_v(),
            pack_current_a / np,
            t,
        )
        .ok()
        .map(|q| q * np)
    }

    /// The tables' power as the flight corrects it: while flying level within 1 m/s of the
    /// loiter speed, the pack power measured over the table's, averaged over ten minutes
    /// (the tables know the airframe from AVL and Xfoil, the pack knows what it delivers).
    fn learn_power_scale(&mut self, m: &Measurement, dt: Real) {
        let Some(power) = &self.power else {
            return;
        };
        let needs = power.at(density_altitude_m(self.altitude_m, m.temperature_k));
        let i = self.current_a(m);
        // NaN (no airspeed sensor) fails the comparison: nothing learned.
        let at_loiter_speed = Scalar::abs(m.airspeed_m_s - needs.loiter_speed_m_s) < 1.0;
        if !at_loiter_speed || i <= 0.0 || needs.loiter_power_w <= 0.0 {
            return;
        }
        let ratio = (i * m.pack_voltage_v / needs.loiter_power_w).clamp(0.5, 2.0);
        let a = 1.0 - Scalar::exp(-dt / POWER_SCALE_TAU_S);
        self.power_scale += a * (ratio - self.power_scale);
    }

    /// The loiter half (`cruise` false) or the cruise half of the flight answers, or both.
    fn refresh_flight(
        &mut self,
        m: &Measurement,
        pack_v: Real,
        t: Real,
        sigma_q: Real,
        both: bool,
    ) {
        let (loiter, cruise) = if both {
            (true, true)
        } else {
            self.cruise_turn = !self.cruise_turn;
            (!self.cruise_turn, self.cruise_turn)
        };
        let Some(power) = &self.power else {
            return;
        };
        let mut needs = power.at(density_altitude_m(self.altitude_m, m.temperature_k));
        needs.loiter_power_w *= self.power_scale;
        needs.cruise_power_w *= self.power_scale;
        let mut out = self.flight;
        out.loiter_speed_m_s = needs.loiter_speed_m_s;
        out.loiter_power_w = needs.loiter_power_w;
        out.cruise_speed_m_s = needs.cruise_speed_m_s;
        out.cruise_power_w = needs.cruise_power_w;
        // W·h per pack A·h near here: how the charge's 1σ becomes the energy's.
        let per_ah = |(q, e): (Real, Real)| if q > 0.0 { e / q } else { 0.0 };
        if loiter && let Some(l) = self.left_at_power(1, needs.loiter_power_w, pack_v, t) {
            out.loiter_remaining_s = l.1 * 3600.0 / needs.loiter_power_w.max(1e-3);
            out.loiter_remaining_sigma_s =
                sigma_q * per_ah(l) * 3600.0 / needs.loiter_power_w.max(1e-3);
        }
        if cruise && let Some(c) = self.left_at_power(2, needs.cruise_power_w, pack_v, t) {
            let pc = needs.cruise_power_w.max(1e-3);
            let t_cruise = c.1 * 3600.0 / pc;
            let wind = if m.headwind_m_s.is_finite() {
                m.headwind_m_s
            } else {
                0.0
            };
            let ground = needs.cruise_speed_m_s - wind;
            let home = if m.home_distance_m.is_finite() {
                m.home_distance_m.max(0.0)
            } else {
                0.0
            };
            out.cruise_remaining_s = t_cruise;
            out.cruise_remaining_sigma_s = sigma_q * per_ah(c) * 3600.0 / pc;
            out.range_m = (t_cruise * ground).max(0.0);
            out.range_sigma_m = sigma_q * per_ah(c) * 3600.0 / pc * ground.max(0.0);
            out.return_margin_wh = if ground > 0.1 {
                c.1 - pc * home / ground / 3600.0
            } else if home > 0.0 {
                Real::NEG_INFINITY
            } else {
                c.1
            };
            out.return_margin_sigma_wh = sigma_q * per_ah(c);
        }
        self.flight = out;
    }
}

/// The cell charge (A·h) at which the operating point's voltage falls to `end_v`: the
/// bracket around the last answer first (`hint`, 0 for none), which holds it after a
/// sample's small change and takes a few iterations, else the whole curve.
fn end_charge(op: &OperatingPoint<Real>, end_v: Real, hint: Real) -> Option<Real> {
    let f = |q: Real| -> Result<Real, crate::error::BatteryError> { Ok(op.voltage_v(q)? - end_v) };
    let end = op.usable_end_ah();
    let tol = end * 1e-6;
    if hint > 0.0 {
        let w = HINT_BRACKET * end;
        let (a, b) = ((hint - w).max(0.0), (hint + w).min(end));
        if let (Ok(fa), Ok(fb)) = (f(a), f(b))
            && fa > 0.0
            && fb <= 0.0
        {
            return find_root_from(f, (a, fa), (b, fb), tol, ROOT_ITERATIONS).ok();
        }
    }
    if f(0.0).ok()? <= 0.0 {
        return Some(0.0);
    }
    if f(end).ok()? > 0.0 {
        return Some(end);
    }
    find_root(f, 0.0, end, tol, ROOT_ITERATIONS).ok()
}

/// The altitude of the standard atmosphere whose density is the air's here (m): the
/// table's power for a warmer or colder day than standard. The pressure from the standard
/// atmosphere at the altitude flown, the temperature measured; the troposphere's inverse
/// `h = T₀/L · (1 − (ρ/ρ₀)^(1/4.2559))`. The altitude itself where either is unusable.
fn density_altitude_m(altitude_m: Real, air_k: Real) -> Real {
    let Ok(isa) = crate::atmosphere::air(altitude_m, 0.0) else {
        return altitude_m;
    };
    if !(air_k > 150.0 && air_k < 350.0) {
        return altitude_m;
    }
    let rho = isa.pressure_pa / (287.052_87 * air_k);
    44_330.8 * (1.0 - Scalar::powf(rho / 1.225, 0.234_97))
}

fn mul(a: &[[Real; N]; N], b: &[[Real; N]; N]) -> [[Real; N]; N] {
    let mut out = [[0.0; N]; N];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..N)
                .map(|k| {
                    let x = a.get(i).and_then(|r| r.get(k)).copied().unwrap_or(0.0);
                    let y = b.get(k).and_then(|r| r.get(j)).copied().unwrap_or(0.0);
                    x * y
                })
                .sum();
        }
    }
    out
}
