//! The filter on a tabulated equivalent-circuit cell: six states — the pack's charge used
//! (A·h), the current sensor's offset (A), the resistance and capacity scales (− 1) and
//! the two RC branches' voltages (cell, V) — with the tables read at the cells'
//! temperature ([`TablesAt`]) so that a sample's reads cost interpolations along the
//! charge alone. The branches are states, not stepped beside the filter as the Tremblay
//! cell's are: a pack powered up under load, or a model whose branches are a little off,
//! has them corrected by the voltage like the charge.
//!
//! What is left to the cutoff under a stated load is the cell run forward from the
//! filter's state ([`CutoffRun`], the missions' own charge-to-cutoff), a few steps a
//! sample; between two runs' answers the charge counted since the last one's start is
//! taken off it.

use super::flag;
use crate::Real;
use crate::battery::Held;
use crate::battery::ecm::{CutoffRun, EcmParams, EcmState, LnTables, ReadTables, TablesAt};
use crate::math::{Scalar, r, wide};
use crate::solve::find_root;
use nalgebra::{SMatrix, SVector};

/// States: charge, offset, resistance scale, capacity scale, branch 1, branch 2.
const M: usize = 6;
type Matrix = SMatrix<Real, M, M>;
type Vector = SVector<Real, M>;

/// A row is reread when the cells' temperature is this far from where it was read, K.
const TOLERANCE_K: Real = 0.25;
/// Entries of the tables reread a sample at most (one exponential each): the five rows
/// read in `ln` in two samples, so that a log sampled every ten seconds while its cells
/// warm by a kelvin a sample is read at their temperature.
const REFRESH_ENTRIES: usize = 30;
/// A forward run's steps across the full charge (2 % each: exact for the branches, the
/// voltage's curvature between two is what the coarser steps miss) and its bisections of
/// the last (to 1/1024 of a step).
const FORWARD_STEPS: u32 = 25;
const FORWARD_BISECTIONS: u32 = 8;
/// Steps or bisections of the forward run a sample.
const FORWARD_WORK: u32 = 1;
/// The loads run forward: the present (averaged) power, the loiter's and the cruise's.
pub(super) const LOADS: usize = 3;
/// 1σ the branches' voltages wander by between samples, V, beyond the current's noise:
/// what the tables' branches do not capture.
const BRANCH_SIGMA_V: Real = 1e-3;
/// The resistance scale is learned only within a minute of a load step of at least this
/// fraction of 1C (a constant current says nothing of it the charge does not).
const EXCITING_STEP_C: Real = 0.1;
const EXCITATION_TAU_S: Real = 60.0;
/// The time constant the recent peak current decays with, s: a drive cycle's or a
/// flight's peaks over the last five minutes.
const PEAK_TAU_S: Real = 300.0;
/// The capacity scale is learned only once this fraction of the capacity has been
/// counted: it shows as the counted charge against the voltage's, nothing sooner.
const CAPACITY_SEEN: Real = 0.1;

/// One load's last forward run: the pack charge used it started from (A·h), and the pack
/// charge (A·h) and energy (W·h) it found to the cutoff.
#[derive(Debug, Clone, Copy, Default)]
struct Answer {
    from_ah: f64,
    charge_ah: Real,
    energy_wh: Real,
}

/// One load: the power the next run draws (W; 0: none asked) at the pack voltage it
/// was asked at (V), and the last answer.
#[derive(Debug, Clone, Copy, Default)]
struct Load {
    power_w: Real,
    pack_v: Real,
    answer: Option<Answer>,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct TableFilter {
    ln: LnTables<Real>,
    pub(super) tables: TablesAt<Real>,
    /// The filter's cell: its branch voltages are states 4 and 5; its charge (cell A·h)
    /// follows the estimator's; hysteresis and temperature stepped with the current.
    pub(super) state: EcmState<Real>,
    p: Matrix,
    /// The power-up sample (pack V, pack A) until the tables are read and the charge is
    /// taken from it, and the charge first taken from the OCV alone (pack A·h).
    first: Option<(Real, Real, f64)>,
    /// The largest current step (cell A) in the last minute or so, decaying.
    excitation_a: Real,
    /// The largest cell current (A) of the last few minutes, decaying: where a varying
    /// load's cutoff will come (in a peak, not at the mean).
    peak_a: Real,
    /// How long the present burst of current above the mean has lasted, s, and the
    /// longest of the last few minutes' (decaying): how far a peak charges the fast branch.
    burst_s: Real,
    burst_max_s: Real,
    /// Pack charge counted since the start, A·h (saturating at the capacity's share).
    counted_ah: Real,
    run: Option<(usize, f64, CutoffRun<Real>)>,
    /// This sample read table entries: the forward run waits (its budget is theirs).
    reading: bool,
    loads: [Load; LOADS],
    turn: usize,
}

/// What the estimator's shared part hands the table filter each sample.
pub(super) struct Sample {
    pub pack_v: Real,
    /// Cell current less the learned offset (A), the sensor's cell current's step since
    /// the last sample (A), and the cells' and the air's temperatures (K).
    pub cell_a: Real,
    pub step_a: Real,
    pub cell_k: Real,
    pub ambient_k: Real,
    /// The averaged cell current, A.
    pub mean_a: Real,
}

/// The filter's states outside it (the estimator keeps them for both cells).
pub(super) struct States<'a> {
    pub q_ah: &'a mut f64,
    pub offset_a: &'a mut Real,
    pub rho: &'a mut Real,
    pub kappa: &'a mut Real,
}

/// The pack's shape and the filter's settings as the table filter uses them.
#[derive(Clone, Copy)]
pub(super) struct Shape {
    pub series: Real,
    pub parallel: Real,
    pub voltage_sigma_v: Real,
    pub current_sigma_a: Real,
    pub offset_sigma_a: Real,
    pub resistance_sigma: Real,
    pub capacity_sigma: Real,
    pub walk_per_sqrt_s: Real,
}

impl TableFilter {
    pub(super) fn new(cell: &EcmParams<Real>) -> Self {
        Self {
            ln: LnTables::of(cell),
            tables: TablesAt::default(),
            state: EcmState::rested(0.0),
            p: Matrix::zeros(),
            first: None,
            excitation_a: 0.0,
            peak_a: 0.0,
            burst_s: 0.0,
            burst_max_s: 0.0,
            counted_ah: 0.0,
            run: None,
            reading: false,
            loads: [Load::default(); LOADS],
            turn: 0,
        }
    }

    /// Whether the tables are read and the charge taken: until then the estimator counts.
    pub(super) fn is_ready(&self) -> bool {
        self.first.is_none() && self.tables.is_read()
    }

    /// The power-up sample: the charge from its voltage on the OCV alone for now (pack
    /// A·h), the sample kept until every table is read at the cells' temperature.
    pub(super) fn start(
        &mut self,
        cell: &EcmParams<Real>,
        s: &Shape,
        pack_v: Real,
        pack_a: Real,
        cell_k: Real,
    ) -> (f64, u16) {
        // The OCV's row, whole, and the first of the others.
        self.tables
            .refresh(cell, &self.ln, cell_k, TOLERANCE_K, REFRESH_ENTRIES);
        let (q, flags) = self.charge_from(cell, s, (pack_v, pack_a), cell_k);
        let q_pack = wide(q * s.parallel);
        // Under load at power-up, the branches as the static curve has them (settled).
        let at = cell.at(wide(q), cell_k);
        let i_cell = pack_a.max(0.0) / s.parallel;
        let [r1, r2] = at.r_ohm;
        self.state = EcmState::rested(wide(q));
        self.state.rc_v = [r1 * i_cell, r2 * i_cell];
        self.first = Some((pack_v, pack_a, q_pack));
        (q_pack, flags)
    }

    /// The cell charge used (A·h) whose static voltage (the branches settled) at the
    /// current is the sample's, on the rows as read (the resistances 0 until they are).
    fn charge_from(
        &self,
        cell: &EcmParams<Real>,
        s: &Shape,
        (v, i): (Real, Real),
        cell_k: Real,
    ) -> (Real, u16) {
        let (z, i_cell) = (v / s.series, i.max(0.0) / s.parallel);
        let t = &self.tables;
        let settled = |q: Real| -> Result<Real, crate::error::SolveError> {
            let a = t.read(cell, wide(q), cell_k);
            let [r1, r2] = a.r_ohm;
            Ok(a.ocv_v - cell.series_v(a.r0_ohm, i_cell) - (r1 + r2) * i_cell - z)
        };
        let cap = t.capacity_ah(cell, cell_k);
        match find_root(settled, 0.0, cap, cap * 1e-5, 40) {
            Ok(q) => (q, 0),
            Err(_) => {
                let full = settled(0.0).unwrap_or(0.0) < 0.0;
                (if full { 0.0 } else { cap }, flag::OUTSIDE_MODEL)
            }
        }
    }

    /// The charge's and the offset's 1σ (pack A·h, A).
    pub(super) fn sigmas(&self) -> (Real, Real) {
        let d = |k: usize| Scalar::sqrt(self.p.get((k, k)).copied().unwrap_or(0.0).max(0.0));
        (d(0), d(1))
    }

    /// The cells' temperature as the filter's cell has it (K): its thermal state's, else
    /// the air's.
    pub(super) fn cell_temperature_k(&self, cell: &EcmParams<Real>, ambient_k: Real) -> Real {
        cell.cell_temperature_k(&self.state, ambient_k)
    }

    /// Reads the tables towards the cells' temperature; once they are, takes the charge
    /// from the power-up sample (the pack charge counted since added to it) and starts
    /// the covariance. OUTSIDE_MODEL when the voltage is off the tables' curve.
    pub(super) fn read_tables(
        &mut self,
        cell: &EcmParams<Real>,
        x: &mut States<'_>,
        s: &Shape,
        cell_k: Real,
    ) -> u16 {
        let (all, read) = self
            .tables
            .refresh(cell, &self.ln, cell_k, TOLERANCE_K, REFRESH_ENTRIES);
        self.reading = read > 0;
        let Some((v, i, provisional)) = self.first else {
            return 0;
        };
        if !(all && self.tables.is_read()) {
            return 0;
        }
        self.first = None;
        let (q0, flags) = self.charge_from(cell, s, (v, i), cell_k);
        let i_cell = i.max(0.0) / s.parallel;
        *x.q_ah = (*x.q_ah - provisional + wide(q0 * s.parallel)).max(0.0);
        let t = &self.tables;
        let cap = t.capacity_ah(cell, cell_k);
        let at = t.read(cell, wide(q0), cell_k);
        self.state.charge_used_ah = *x.q_ah / wide(s.parallel);
        let slope = (t.ocv_slope_v(cell, wide(q0)) / (cap * s.parallel))
            .abs()
            .max(1e-3);
        let branch = |k: usize| (0.5 * at.r_ohm.get(k).copied().unwrap_or(0.0) * i_cell).max(2e-3);
        let diag = Vector::from([
            s.voltage_sigma_v / slope,
            s.offset_sigma_a,
            s.resistance_sigma,
            s.capacity_sigma,
            branch(0),
            branch(1),
        ]);
        self.p = Matrix::from_diagonal(&diag.component_mul(&diag));
        flags
    }

    /// The prediction: the filter's cell stepped exactly with the mean current (its
    /// branches, hysteresis and temperature), the covariance carried through the step's
    /// Jacobian and grown by the current's noise and the scales' walk.
    pub(super) fn predict(
        &mut self,
        cell: &EcmParams<Real>,
        x: &States<'_>,
        s: &Shape,
        q_before_ah: f64,
        mean: &Sample,
        dt: Real,
    ) {
        let np = s.parallel;
        self.counted_ah =
            (self.counted_ah + mean.cell_a * np * dt / 3600.0).min(cell.rated_capacity_ah() * np);
        let fade = Scalar::exp(-dt / EXCITATION_TAU_S);
        self.excitation_a = (self.excitation_a * fade).max(Scalar::abs(mean.step_a));
        let fade_peak = Scalar::exp(-dt / PEAK_TAU_S);
        let now_a = mean.cell_a + 0.5 * mean.step_a;
        self.peak_a = (self.peak_a * fade_peak).max(now_a);
        // A burst: the current nearer its recent peak than its mean, the peak clear of it.
        let bursting = self.peak_a > 1.1 * mean.mean_a && now_a > 0.5 * (self.peak_a + mean.mean_a);
        self.burst_max_s *= fade_peak;
        if bursting {
            self.burst_s += dt;
        } else {
            self.burst_max_s = self.burst_max_s.max(self.burst_s);
            self.burst_s = 0.0;
        }
        if !self.is_ready() {
            // The one sample while the rows are read: the branches as they were.
            self.state.charge_used_ah = *x.q_ah / wide(np);
            return;
        }
        self.tables.resistance_scale = 1.0 + *x.rho;
        self.tables.capacity_scale = 1.0 + *x.kappa;
        self.state.charge_used_ah = q_before_ah / wide(np);
        let at = cell.step_on(
            &self.tables,
            &mut self.state,
            mean.cell_a,
            mean.ambient_k,
            dt,
        );
        self.state.charge_used_ah = *x.q_ah / wide(np);
        // F is the identity but for three rows: the charge's on the offset (−dt), each
        // branch's on itself (its decay) and on the resistance scale. F·P·Fᵀ as those
        // rows' and then those columns' combinations: 72 products, not a dense 432.
        let mut rows = [(0, 0, 1, 1.0, -dt / 3600.0); 3];
        let mut noise = [0.0; 2];
        for (b, (row, n)) in rows.iter_mut().skip(1).zip(&mut noise).enumerate() {
            let tau = at.tau_s.get(b).copied().unwrap_or(0.0);
            let rk = at.r_ohm.get(b).copied().unwrap_or(0.0);
            let e = if tau > 0.0 {
                Scalar::exp(-dt / tau)
            } else {
                0.0
            };
            *row = (
                4 + b,
                4 + b,
                2,
                e,
                (1.0 - e) * rk * mean.cell_a / (1.0 + *x.rho),
            );
            let from_current = (1.0 - e) * rk * s.current_sigma_a / np;
            *n = from_current * from_current + BRANCH_SIGMA_V * BRANCH_SIGMA_V * (1.0 - e);
        }
        // Column-major storage: a column is M consecutive entries. Rows 1 and 2 and
        // columns 1 and 2 are never written, so the combinations' order is free.
        let data = self.p.as_mut_slice();
        for col in data.chunks_exact_mut(M) {
            for &(k, _, j, a, c) in &rows {
                let y = col.get(j).copied().unwrap_or(0.0);
                if let Some(x) = col.get_mut(k) {
                    *x = a * *x + c * y;
                }
            }
        }
        let column = |data: &[Real], j: usize| {
            let mut out = [0.0; M];
            if let Some(c) = data.chunks_exact(M).nth(j) {
                out.iter_mut().zip(c).for_each(|(o, &v)| *o = v);
            }
            out
        };
        let (c1, c2) = (column(data, 1), column(data, 2));
        for &(k, _, j, a, c) in &rows {
            let src = if j == 1 { &c1 } else { &c2 };
            if let Some(dst) = data.chunks_exact_mut(M).nth(k) {
                dst.iter_mut()
                    .zip(src)
                    .for_each(|(x, &y)| *x = a * *x + c * y);
            }
        }
        let sq = s.current_sigma_a * dt / 3600.0;
        let walk = s.walk_per_sqrt_s * s.walk_per_sqrt_s * dt;
        let offset_walk = if s.offset_sigma_a > 0.0 { walk } else { 0.0 };
        let [n1, n2] = noise;
        let grow = [sq * sq, offset_walk, walk, walk, n1, n2];
        for (d, g) in data.iter_mut().step_by(M + 1).zip(grow) {
            *d += g;
        }
    }

    /// The voltage's innovation (V), its variance (V²) and `P·Hᵀ`, for the gate and the
    /// health; None past the tables.
    pub(super) fn innovation(
        &self,
        cell: &EcmParams<Real>,
        x: &States<'_>,
        s: &Shape,
        now: &Sample,
    ) -> Option<(Real, Real, Vector)> {
        let np = s.parallel;
        let q_cell = *x.q_ah / wide(np);
        let at = self.tables.read(cell, q_cell, now.cell_k);
        if at.held.contains(Held::SOC_LOW) && now.cell_a > 0.0 {
            return None;
        }
        let [v1, v2] = self.state.rc_v;
        let series = cell.series_v(at.r0_ohm, now.cell_a);
        let h0 = at.ocv_v - series - v1 - v2 - self.state.hysteresis_v;
        let rated = cell.rated_capacity_ah() * self.tables.capacity_scale;
        let slope = self.tables.ocv_slope_v(cell, q_cell);
        // The OCV read at z = 1 − q/(Q·(1+κ)): its slope through z to the charge and the
        // capacity scale; the resistances' scale multiplies the series drop (the branches'
        // share of it is in their states' coupling).
        let h = Vector::from([
            -slope / rated / np,
            0.0,
            -series / (1.0 + *x.rho),
            slope * r(q_cell) / (rated * self.tables.capacity_scale),
            -1.0,
            -1.0,
        ]);
        let ph = self.p * h;
        let var = h.dot(&ph) + s.voltage_sigma_v * s.voltage_sigma_v;
        Some((now.pack_v / s.series - h0, var, ph))
    }

    /// The update with the innovation: gains gated by what the data excite (the scales
    /// and offset away from empty; the resistance after a load step; the capacity once a
    /// tenth of it is counted); Joseph's form for any gain, in O(n²).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn update(
        &mut self,
        cell: &EcmParams<Real>,
        x: &mut States<'_>,
        s: &Shape,
        (y, var, ph): (Real, Real, Vector),
        learn_below: Real,
        rho_range: (Real, Real),
        kappa_range: (Real, Real),
    ) {
        let np = s.parallel;
        let rated = cell.rated_capacity_ah() * self.tables.capacity_scale;
        let away_from_empty = r(*x.q_ah) / np / rated < learn_below;
        let one_c = cell.rated_capacity_ah();
        let gate = [
            1.0,
            if away_from_empty { 1.0 } else { 0.0 },
            if away_from_empty && self.excitation_a > EXCITING_STEP_C * one_c {
                1.0
            } else {
                0.0
            },
            if away_from_empty && self.counted_ah > CAPACITY_SEEN * one_c * np {
                1.0
            } else {
                0.0
            },
            1.0,
            1.0,
        ];
        let k = ph.component_mul(&Vector::from(gate)) / var;
        let dx = k * y;
        let at = |v: &Vector, i: usize| v.get(i).copied().unwrap_or(0.0);
        *x.q_ah = (*x.q_ah + wide(at(&dx, 0))).max(0.0);
        *x.offset_a += at(&dx, 1);
        *x.rho = (*x.rho + at(&dx, 2)).clamp(rho_range.0, rho_range.1);
        *x.kappa = (*x.kappa + at(&dx, 3)).clamp(kappa_range.0, kappa_range.1);
        let [v1, v2] = self.state.rc_v;
        self.state.rc_v = [v1 + at(&dx, 4), v2 + at(&dx, 5)];
        self.state.charge_used_ah = *x.q_ah / wide(np);
        // Joseph's (I − K·H)·P·(I − K·H)ᵀ + K·σ²·Kᵀ, expanded with P·Hᵀ = ph and
        // H·P·Hᵀ + σ² = var: P − K·phᵀ − ph·Kᵀ + var·K·Kᵀ, symmetric by construction,
        // its lower triangle computed and mirrored.
        let (k, ph): ([Real; M], [Real; M]) = (k.into(), ph.into());
        let data = self.p.as_mut_slice();
        for (j, col) in data.chunks_exact_mut(M).enumerate() {
            let (kj, pj) = (
                k.get(j).copied().unwrap_or(0.0),
                ph.get(j).copied().unwrap_or(0.0),
            );
            for ((x, &ki), &pi) in col.iter_mut().zip(&k).zip(&ph) {
                *x += var * ki * kj - ki * pj - pi * kj;
            }
        }
    }

    /// What is left for load `which` at `power_w` (pack W; asked for the next run): the
    /// last answer less the charge counted since its start, pack A·h and W·h.
    pub(super) fn left(
        &mut self,
        which: usize,
        power_w: Real,
        pack_v: Real,
        q_ah: f64,
    ) -> Option<(Real, Real)> {
        let load = self.loads.get_mut(which)?;
        load.power_w = power_w;
        load.pack_v = pack_v;
        let a = load.answer?;
        let left = (a.charge_ah - r(q_ah - a.from_ah)).max(0.0);
        let energy = if a.charge_ah > 0.0 {
            a.energy_wh * left / a.charge_ah
        } else {
            0.0
        };
        Some((left, energy))
    }

    /// The forward runs' work for this sample: the run under way a few steps further, or
    /// the next asked-for load's started from the filter's state.
    pub(super) fn run_forward(
        &mut self,
        cell: &EcmParams<Real>,
        s: &Shape,
        ambient_k: Real,
        q_ah: f64,
    ) {
        if !self.is_ready() || self.reading {
            return;
        }
        if self.run.is_none() {
            for _ in 0..LOADS {
                let which = self.turn;
                self.turn = (self.turn + 1) % LOADS;
                let Some(load) = self.loads.get(which).copied() else {
                    continue;
                };
                if load.power_w <= 0.0 {
                    continue;
                }
                let floor = s.series * cell.cutoff_v;
                let i = load.power_w / load.pack_v.max(floor) / s.parallel;
                let fine = (FORWARD_STEPS, FORWARD_BISECTIONS);
                let run =
                    CutoffRun::start_with(cell, &self.tables, &self.state, (i, ambient_k), fine);
                // The present load's cutoff comes in its peaks; a loiter's or a cruise's
                // power is steady.
                let peak = if which == 0 { self.peak_a } else { i };
                // The fast branch charges for as long as the bursts last.
                let burst = self.burst_max_s.max(self.burst_s);
                let tau1 = self
                    .tables
                    .read(cell, self.state.charge_used_ah, ambient_k)
                    .tau_s
                    .first()
                    .copied()
                    .unwrap_or(0.0);
                let share = if tau1 > 0.0 {
                    1.0 - Scalar::exp(-burst / tau1)
                } else {
                    1.0
                };
                if let Ok(run) = run.map(|r| r.with_peak(cell, &self.tables, (peak, share))) {
                    // Its start (a read of the voltage) is this sample's work.
                    self.run = Some((which, q_ah, run));
                    return;
                }
            }
        }
        let Some((which, from_ah, run)) = &mut self.run else {
            return;
        };
        if let Some(done) = run.advance(cell, &self.tables, FORWARD_WORK) {
            let (ns, np) = (s.series, s.parallel);
            if let Some(load) = self.loads.get_mut(*which) {
                load.answer = Some(Answer {
                    from_ah: *from_ah,
                    charge_ah: r(done.charge_ah) * np,
                    energy_wh: r(done.energy_wh) * np * ns,
                });
            }
            self.run = None;
        }
    }
}
