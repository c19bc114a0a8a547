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
        e0_v: 3.7348,
        cutoff_v: 2.75,
        capacity_ah: 1.0,
        k0_v: 0.00876,
        a_v: 0.468,
        b_per_ah: 3.5294,
        c_v_per_ah: 0.0,
        r0_ohm: Some(0.09),
        c_rating_per_h: 2.0,
        nominal_capacity_ah: None,
        peukert_p: 1.0,
        rated_time_h: 1.0,
        reference_temperature_k: 298.15,
        alpha_k: 0.0,
        beta_k: 0.0,
        gamma_ah_per_k: 0.0,
        nominal_v: Some(3.6),
        mass_kg: None,
        specific_energy_wh_per_kg: Some(150.0),
        capacity_loss_per_cycle: 0.0,
        cycles: 0.0,
    }
}
