use super::cell::{Cell, SocEstimate};
use crate::Real;
use crate::error::BatteryError;

/// `series × parallel` identical cells (27)(28): the pack voltage is `ns·V`, the pack
/// current `np·I`, the pack capacity `np·q`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pack {
    cell: Cell,
    series: u16,
    parallel: u16,
}

impl Pack {
    /// Storage to overwrite; not a pack.
    pub(crate) const EMPTY: Self = Self {
        cell: Cell::EMPTY,
        series: 0,
        parallel: 0,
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
        })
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

    /// Pack terminal voltage (V) at pack capacity used (A·h), pack current (A), temperature (K).
    pub fn voltage_v(
        &self,
        q_pack_ah: Real,
        pack_current_a: Real,
        temperature_k: Real,
    ) -> Result<Real, BatteryError> {
        let np = Real::from(self.parallel);
        Ok(Real::from(self.series)
            * self
                .cell
                .voltage_v(q_pack_ah / np, pack_current_a / np, temperature_k)?)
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

    /// Pack capacity used (A·h) from a measured pack voltage (V) and current (A).
    pub fn capacity_used_from_voltage(
        &self,
        pack_voltage_v: Real,
        pack_current_a: Real,
        temperature_k: Real,
    ) -> Result<SocEstimate, BatteryError> {
        let ns = Real::from(self.series);
        let mut est = self.cell.capacity_used_from_voltage(
            pack_voltage_v / ns,
            self.cell_current_a(pack_current_a),
            temperature_k,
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
