//! Cells built into the core, for targets that load no files.

use super::cell::CellParams;

/// Tremblay & Dessaint's Li-ion cell (3.6 V nominal, 1 A·h), the parameters of the
/// generic battery model they validated against discharge curves: O. Tremblay,
/// L.-A. Dessaint, A.-I. Dekkiche, "A Generic Battery Model for the Dynamic Simulation
/// of Hybrid Electric Vehicles", IEEE VPPC 2007, Table I (Li-ion): E0 = 3.7348 V,
/// R = 0.09 Ω, K = 0.00876 V, A = 0.468 V, B = 3.5294 (A·h)⁻¹, Q = 1 A·h.
/// Cutoff 2.75 V and C rating 2 are typical of such a cell, not from the paper; no
/// Peukert or temperature terms (the paper has none).
pub const fn generic_li_ion() -> CellParams {
    CellParams {
        r0_ohm: Some(0.09),
        nominal_v: Some(3.6),
        specific_energy_wh_per_kg: Some(150.0),
        ..CellParams::basic(3.7348, 2.75, 1.0, 0.00876, 0.468, 3.5294, 2.0)
    }
}
