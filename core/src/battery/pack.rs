use super::cell::{Cell, SocEstimate};
use super::dynamics::{DynamicState, Dynamics};
use super::model::AtState;
use crate::Real;
use crate::error::BatteryError;

/// `series × parallel` identical cells (27)(28): the pack voltage is `ns·V`, the pack
/// current `np·I`, the pack capacity `np·q`. The cells' polarization dynamics and
/// temperature ([`Dynamics`]) are the static model's unless [`Pack::with_dynamics`]
/// gives them; their state ([`DynamicState`], one cell's, all cells alike) is the caller's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pack {
    cell: Cell,
    series: u16,
    parallel: u16,
    dynamics: Dynamics<Real>,
}

impl Pack {
    /// Storage to overwrite; not a pack.
    pub(crate) const EMPTY: Self = Self {
        cell: Cell::EMPTY,
        series: 0,
        parallel: 0,
        dynamics: Dynamics {
            polarization_ohm: 0.0,
            polarization_tau_s: 0.0,
            rc_ohm: [0.0; super::dynamics::RC_BRANCHES],
            rc_tau_s: [0.0; super::dynamics::RC_BRANCHES],
            heat_capacity_j_per_k: 0.0,
            thermal_resistance_k_per_w: 0.0,
        },
    };

    pub fn new(cell: Cell, series: u16, parallel: u16) -> Result<Self, BatteryError> {
        for (field, n) in [("series", series), ("parallel", parallel)] {
            if n == 0 {
                return Err(BatteryError::InvalidParameter {
                    field,
                    value: 0.0,
                    min: 1.0,
                    max: 65535.0,
                });
            }
        }
        Ok(Self {
            cell,
            series,
            parallel,
            dynamics: Dynamics::default(),
        })
    }

    /// The same pack with its cells' dynamics (validated).
    pub fn with_dynamics(self, dynamics: Dynamics<Real>) -> Result<Self, BatteryError> {
        dynamics.validate()?;
        Ok(Self { dynamics, ..self })
    }

    /// The cells' dynamics (all zero: the static model).
    pub fn dynamics(&self) -> &Dynamics<Real> {
        &self.dynamics
    }

    pub fn cell(&self) -> &Cell {
        &self.cell
    }

    pub fn series(&self) -> u16 {
        self.series
    }

    pub fn parallel(&self) -> u16 {
        self.parallel
    }

    /// Per-cell current (A) for a pack current (A).
    pub fn cell_current_a(&self, pack_current_a: Real) -> Real {
        pack_current_a / Real::from(self.parallel)
    }

    /// Pack terminal voltage (V) at pack capacity used (A·h), pack current (A), temperature
    /// (K), the cells at rest (static model).
    pub fn voltage_v(
        &self,
        q_pack_ah: Real,
        pack_current_a: Real,
        temperature_k: Real,
    ) -> Result<Real, BatteryError> {
        self.terminal_v(
            q_pack_ah,
            pack_current_a,
            temperature_k,
            &Dynamics::default(),
            &DynamicState::rest(),
        )
    }

    /// Pack terminal voltage (V) as [`Pack::voltage_v`], with the cells in the dynamic
    /// state `cell` at the ambient temperature `ambient_k` (K): the cells' own temperature
    /// when they have one, less the overpotential the state holds.
    pub fn voltage_in_state_v(
        &self,
        q_pack_ah: Real,
        pack_current_a: Real,
        ambient_k: Real,
        cell: &DynamicState<Real>,
    ) -> Result<Real, BatteryError> {
        self.terminal_v(q_pack_ah, pack_current_a, ambient_k, &self.dynamics, cell)
    }

    // One body for both: the static model's overpotential is exactly 0, so its voltage is
    // the static equations' to the last bit, and the code is there once (flash).
    fn terminal_v(
        &self,
        q_pack_ah: Real,
        pack_current_a: Real,
        ambient_k: Real,
        d: &Dynamics<Real>,
        cell: &DynamicState<Real>,
    ) -> Result<Real, BatteryError> {
        self.at_state_with(q_pack_ah, ambient_k, d, cell)
            .voltage_v(pack_current_a)
    }

    /// The pack at capacity used `q_pack_ah` (A·h), ambient `ambient_k` (K) and dynamic
    /// state `cell`, for a search over the current: [`PackAt::voltage_v`] is
    /// [`Pack::voltage_in_state_v`] to the bit, without the temperature's and the
    /// charge's exponentials at every current tried.
    pub fn at_state<'a>(
        &'a self,
        q_pack_ah: Real,
        ambient_k: Real,
        cell: &'a DynamicState<Real>,
    ) -> PackAt<'a> {
        self.at_state_with(q_pack_ah, ambient_k, &self.dynamics, cell)
    }

    fn at_state_with<'a>(
        &'a self,
        q_pack_ah: Real,
        ambient_k: Real,
        d: &'a Dynamics<Real>,
        cell: &'a DynamicState<Real>,
    ) -> PackAt<'a> {
        let np = Real::from(self.parallel);
        let q = q_pack_ah / np;
        let t = d.cell_temperature_k(cell, ambient_k);
        PackAt {
            pack: self,
            dynamics: d,
            cell,
            q_ah: q,
            at: self.cell.coefficients().at_state(q, t),
        }
    }

    /// Advances the cells' dynamic state `cell` over `dt_s` (s) flown at the mean pack
    /// current `pack_current_a` (A), from pack capacity used `q_pack_ah` (A·h) at the
    /// step's start, at the ambient `ambient_k` (K). Nothing to do for static cells.
    pub fn advance(
        &self,
        cell: &mut DynamicState<Real>,
        q_pack_ah: Real,
        pack_current_a: Real,
        ambient_k: Real,
        dt_s: Real,
    ) {
        let d = &self.dynamics;
        if d.is_static() {
            return;
        }
        let np = Real::from(self.parallel);
        let i = pack_current_a / np;
        let c = self.cell.coefficients();
        let mut heat = 0.0;
        if d.is_thermal() {
            let t = d.cell_temperature_k(cell, ambient_k);
            let qmax = c.max_capacity_ah(i.max(0.0), t);
            heat = d.heat_w(c, cell, i, t, (q_pack_ah / np).min(qmax), qmax);
        }
        d.advance(c, cell, i, ambient_k, heat, dt_s);
    }

    /// Pack capacity (A·h) to the cells' cutoff at a constant pack current (A).
    pub fn capacity_to_cutoff_ah(
        &self,
        pack_current_a: Real,
        temperature_k: Real,
    ) -> Result<Real, BatteryError> {
        Ok(Real::from(self.parallel)
            * self
                .cell
                .capacity_to_cutoff_ah(self.cell_current_a(pack_current_a), temperature_k)?)
    }

    /// Pack capacity used (A·h) from a measured pack voltage (V) and current (A), the
    /// cells at rest (static model).
    pub fn capacity_used_from_voltage(
        &self,
        pack_voltage_v: Real,
        pack_current_a: Real,
        temperature_k: Real,
    ) -> Result<SocEstimate, BatteryError> {
        self.estimate(
            pack_voltage_v,
            pack_current_a,
            temperature_k,
            &Dynamics::default(),
            &DynamicState::rest(),
        )
    }

    /// Pack capacity used (A·h) from a measured pack voltage (V) and current (A) with
    /// the cells in the dynamic state `cell` (stepped by [`Pack::advance`] with the
    /// measured current): the sag after a climb and the recovery after it are the
    /// overpotential's, not charge used. At the ambient `ambient_k` (K).
    pub fn capacity_used_from_voltage_in_state(
        &self,
        pack_voltage_v: Real,
        pack_current_a: Real,
        ambient_k: Real,
        cell: &DynamicState<Real>,
    ) -> Result<SocEstimate, BatteryError> {
        let t = self.dynamics.cell_temperature_k(cell, ambient_k);
        self.estimate(pack_voltage_v, pack_current_a, t, &self.dynamics, cell)
    }

    fn estimate(
        &self,
        pack_voltage_v: Real,
        pack_current_a: Real,
        temperature_k: Real,
        dynamics: &Dynamics<Real>,
        cell: &DynamicState<Real>,
    ) -> Result<SocEstimate, BatteryError> {
        let ns = Real::from(self.series);
        let mut est = self.cell.capacity_used_from_voltage_in_state(
            pack_voltage_v / ns,
            self.cell_current_a(pack_current_a),
            temperature_k,
            dynamics,
            cell,
        )?;
        est.capacity_used_ah *= Real::from(self.parallel);
        Ok(est)
    }

    /// Pack mass of the cells alone, kg, when the cell mass is known.
    pub fn mass_kg(&self) -> Option<Real> {
        self.cell
            .mass_kg()
            .map(|m| m * Real::from(self.series) * Real::from(self.parallel))
    }
}

/// See [`Pack::at_state`].
#[derive(Debug, Clone, Copy)]
pub struct PackAt<'a> {
    pack: &'a Pack,
    dynamics: &'a Dynamics<Real>,
    cell: &'a DynamicState<Real>,
    /// Capacity used per cell, A·h.
    q_ah: Real,
    at: AtState<'a, Real>,
}

impl PackAt<'_> {
    /// Pack terminal voltage (V) at a pack current (A).
    pub fn voltage_v(&self, pack_current_a: Real) -> Result<Real, BatteryError> {
        let p = self.pack;
        let np = Real::from(p.parallel);
        let (v, qmax) = self.at.voltage_v(pack_current_a / np)?;
        let v = v - self.dynamics.overpotential_v(self.cell, self.q_ah, qmax);
        Ok(Real::from(p.series) * v)
    }
}
