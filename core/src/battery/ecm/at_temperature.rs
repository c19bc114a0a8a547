//! The tables read at one temperature, for an estimator: each of its samples reads the
//! cell several times (its step, its voltage), and a read of the tables themselves blends
//! five of them in `ln` between two temperatures — about 2 500 instructions on a
//! Cortex-M4F. Read here, a sample's reads are interpolations along the charge alone;
//! the rows are refreshed, a few entries a sample, when the cells' temperature moves.

use super::{
    Blend, ECM_SOC_POINTS, EcmAt, EcmParams, EcmTable, Held, ReadTables, blend_pair, on_row, span,
};
use crate::math::Scalar;

/// The tables: OCV, R0, R1, τ1, R2, τ2.
const TABLES: usize = 6;

/// The logarithms of the five tables read in `ln` (R0, R1, τ1, R2, τ2), taken once: a
/// row's entry is then one exponential, not two logarithms and one.
#[derive(Debug, Clone, Copy)]
pub struct LnTables<S> {
    ln: [EcmTable<S>; TABLES - 1],
}

impl<S: Scalar> LnTables<S> {
    /// The logarithms of `cell`'s tables.
    pub fn of(cell: &EcmParams<S>) -> Self {
        // As `blend_pair` takes them, so that an entry is the tables' to the bit.
        let ln = |t: &EcmTable<S>| t.map(|row| row.map(|v| v.max(S::of(1e-12)).ln()));
        Self {
            ln: [
                ln(&cell.r0_ohm),
                ln(&cell.r1_ohm),
                ln(&cell.tau1_s),
                ln(&cell.r2_ohm),
                ln(&cell.tau2_s),
            ],
        }
    }
}

/// The cell's tables at the temperatures they were last read at, with multiples on its
/// resistances and capacities (what an estimator learns of an aged or cold pack).
#[derive(Debug, Clone, Copy)]
pub struct TablesAt<S> {
    rows: [[S; ECM_SOC_POINTS]; TABLES],
    /// The temperature each row was read at, K (0: not yet).
    read_k: [S; TABLES],
    /// The row a refresh is writing, its next entry (0: none under way) and temperature.
    writing: (usize, usize),
    writing_k: S,
    /// The capacity accessible at the temperature of the last refresh, A·h (unscaled).
    accessible_ah: S,
    /// Multiples of the tables' resistances (R0, R1, R2) and of their capacities.
    pub resistance_scale: S,
    /// Multiple of the tables' capacities.
    pub capacity_scale: S,
}

impl<S: Scalar> Default for TablesAt<S> {
    fn default() -> Self {
        Self {
            rows: [[S::ZERO; ECM_SOC_POINTS]; TABLES],
            read_k: [S::ZERO; TABLES],
            writing: (0, 0),
            writing_k: S::ZERO,
            accessible_ah: S::ONE,
            resistance_scale: S::ONE,
            capacity_scale: S::ONE,
        }
    }
}

impl<S: Scalar> TablesAt<S> {
    /// Whether every row has been read (at some temperature).
    pub fn is_read(&self) -> bool {
        self.read_k.iter().all(|&t| t > S::ZERO)
    }

    /// Rereads the row furthest from `temperature_k` (K) when it is more than
    /// `tolerance_k` off, at most `entries` of its blended-in-`ln` entries this call (the
    /// OCV's, linear, a whole row at once): bounded work a sample, a row's refresh spread
    /// over a few. True when every row is within the tolerance; and the entries read in
    /// `ln` this call.
    pub fn refresh(
        &mut self,
        cell: &EcmParams<S>,
        ln: &LnTables<S>,
        temperature_k: S,
        tolerance_k: S,
        entries: usize,
    ) -> (bool, usize) {
        self.accessible_ah = cell.capacity_at_ah(temperature_k);
        let n = usize::from(cell.soc_points).min(ECM_SOC_POINTS);
        let mut budget = entries;
        // Each pass starts or finishes a row; six rows bound it.
        for _ in 0..2 * TABLES {
            if self.writing.1 == 0 {
                let off = |t: S| {
                    if t > S::ZERO {
                        (t - temperature_k).abs()
                    } else {
                        S::of(f64::INFINITY)
                    }
                };
                let mut worst = (0, S::ZERO);
                for (k, &t) in self.read_k.iter().enumerate() {
                    if off(t) > worst.1 {
                        worst = (k, off(t));
                    }
                }
                if worst.1 <= tolerance_k {
                    return (true, entries - budget);
                }
                self.writing = (worst.0, 0);
                self.writing_k = temperature_k;
            }
            let (k, from) = self.writing;
            let linear = k == 0;
            if !linear && budget == 0 {
                return (false, entries);
            }
            let to = if linear { n } else { (from + budget).min(n) };
            let t = cell.temperature_span(self.writing_k);
            let cold = cell.cold_factor(cell.cold_run(&t, self.writing_k));
            let (table, factor): (&EcmTable<S>, S) = match k {
                0 => (&cell.ocv_v, S::ONE),
                1 => (&cell.r0_ohm, cold),
                2 => (&cell.r1_ohm, cold),
                3 => (&cell.tau1_s, S::ONE),
                4 => (&cell.r2_ohm, cold),
                _ => (&cell.tau2_s, S::ONE),
            };
            let logs = k.checked_sub(1).and_then(|m| ln.ln.get(m));
            fn row_of<S>(t: &EcmTable<S>, i: usize) -> Option<&[S; ECM_SOC_POINTS]> {
                t.get(i).or(t.get(i.saturating_sub(1)))
            }
            let (lo, hi) = (table.get(t.i), row_of(table, t.i + 1));
            let (lo_ln, hi_ln) = (
                logs.and_then(|l| l.get(t.i)),
                logs.and_then(|l| row_of(l, t.i + 1)),
            );
            let entry = |r: Option<&[S; ECM_SOC_POINTS]>, j: usize| {
                r.and_then(|r| r.get(j)).copied().unwrap_or(S::ZERO)
            };
            if let Some(row) = self.rows.get_mut(k) {
                for j in from..to {
                    let (a, b) = (entry(lo, j), entry(hi.or(lo), j));
                    // As `blend_pair` blends, the logarithms taken beforehand.
                    let v = if linear || t.w == S::ZERO || t.w == S::ONE {
                        blend_pair(a, b, t.w, Blend::Linear)
                    } else {
                        let (la, lb) = (entry(lo_ln, j), entry(hi_ln.or(lo_ln), j));
                        (la + (lb - la) * t.w).exp()
                    };
                    if let Some(x) = row.get_mut(j) {
                        *x = v * factor;
                    }
                }
            }
            if !linear {
                budget -= to - from;
            }
            if to >= n {
                if let Some(r) = self.read_k.get_mut(k) {
                    *r = self.writing_k;
                }
                self.writing = (0, 0);
            } else {
                self.writing.1 = to;
            }
        }
        (false, entries - budget)
    }

    /// The OCV's slope along the state of charge on the rated capacity at `charge_used_ah`
    /// (A·h), V per unit of state of charge: the segment's.
    pub fn ocv_slope_v(&self, cell: &EcmParams<S>, charge_used_ah: f64) -> S {
        let rated = (cell.rated_capacity_ah() * self.capacity_scale).to_f64();
        let axis = cell.soc_axis();
        let z = span(axis, S::of(1.0 - charge_used_ah / rated));
        let Some(row) = self.rows.first() else {
            return S::ZERO;
        };
        let (a, b) = (
            row.get(z.i).copied().unwrap_or(S::ZERO),
            row.get(z.i + 1).copied().unwrap_or(S::ZERO),
        );
        let (za, zb) = (
            axis.get(z.i).copied().unwrap_or(S::ZERO),
            axis.get(z.i + 1).copied().unwrap_or(S::ONE),
        );
        if zb > za {
            (b - a) / (zb - za)
        } else {
            S::ZERO
        }
    }
}

impl<S: Scalar> ReadTables<S> for TablesAt<S> {
    /// The rows at the charge, at the temperature they were read at.
    fn read(&self, cell: &EcmParams<S>, charge_used_ah: f64, temperature_k: S) -> EcmAt<S> {
        let cap = self.capacity_ah(cell, temperature_k).to_f64();
        let rated = (cell.rated_capacity_ah() * self.capacity_scale).to_f64();
        let axis = cell.soc_axis();
        let z = span(axis, S::of(1.0 - charge_used_ah / cap));
        let zo = span(axis, S::of(1.0 - charge_used_ah / rated));
        let row =
            |k: usize, at: &super::Span<S>| self.rows.get(k).map_or(S::ZERO, |r| on_row(r, at));
        let rs = self.resistance_scale;
        let mut held = Held::NONE;
        if z.low || zo.low {
            held = held.with(Held::SOC_LOW);
        }
        if z.high || zo.high {
            held = held.with(Held::SOC_HIGH);
        }
        EcmAt {
            ocv_v: row(0, &zo),
            r0_ohm: row(1, &z) * rs,
            r_ohm: [row(2, &z) * rs, row(4, &z) * rs],
            tau_s: [row(3, &z), row(5, &z)],
            held,
        }
    }

    /// The capacity at the rows' temperature (the last refresh's), whatever `temperature_k`.
    fn capacity_ah(&self, _: &EcmParams<S>, _: S) -> S {
        self.accessible_ah * self.capacity_scale
    }

    fn rated_ah(&self, cell: &EcmParams<S>) -> S {
        cell.rated_capacity_ah() * self.capacity_scale
    }
}
