use super::assert_rel;
use proptest::prelude::*;
use tailless_core::battery::{
    Cell, CellParams, DatasheetCurve, DynamicState, EcmState, Pack, Saturation, ecm, presets,
};
use tailless_core::{BatteryError, Real};

const T25: Real = 298.15;

fn generic() -> Cell {
    Cell::new(presets::generic_li_ion()).unwrap()
}

#[test]
fn hand_worked_voltages_of_the_generic_cell() {
    let c = generic();
    // q = 0, I = 1 A: E0 − K + A − R·I = 3.7348 − 0.00876 + 0.468 − 0.09.
    assert_rel(c.voltage_v(0.0, 1.0, T25).unwrap(), 4.10404, 1e-6);
    // q = 0.5 A·h, I = 0.5 A: 3.7348 − 0.00876·1/0.5 + 0.468·e^(−1.7647) − 0.045.
    assert_rel(c.voltage_v(0.5, 0.5, T25).unwrap(), 3.752_419_5, 1e-6);
}

#[test]
fn peukert_law_and_its_low_current_floor() {
    let cell = Cell::new(CellParams {
        capacity_ah: 2.0,
        peukert_p: 1.1,
        ..presets::generic_li_ion()
    })
    .unwrap();
    // Qp = Q0^p/(I·H)^(p−1): 2^1.1/4^0.1 at 2C, 2·2^0.1 at 0.5C, and 0.05C's value below it.
    assert_rel(cell.max_capacity_ah(4.0, T25).unwrap(), 1.866_066, 2e-6);
    assert_rel(cell.max_capacity_ah(1.0, T25).unwrap(), 2.143_547, 2e-6);
    assert_rel(cell.max_capacity_ah(0.01, T25).unwrap(), 2.698_566, 2e-6);
    assert_eq!(
        cell.max_capacity_ah(0.0, T25).unwrap(),
        cell.max_capacity_ah(0.1, T25).unwrap()
    );
}

#[test]
fn temperature_terms() {
    let p = CellParams {
        alpha_k: 3000.0,
        beta_k: 2000.0,
        gamma_ah_per_k: 0.01,
        ..presets::generic_li_ion()
    };
    let c = Cell::new(p).unwrap();
    // At 0 °C: K ×2.5116, R ×exp(2000·(1/273.15 − 1/298.15)), Q = 1 − 0.01·25 = 0.75 A·h.
    assert_rel(c.max_capacity_ah(1.0, 273.15).unwrap(), 0.75, 1e-5);
    assert_rel(c.voltage_v(0.3, 1.0, 273.15).unwrap(), 3.694_168_5, 2e-6);
    // At the reference temperature the terms vanish.
    assert_eq!(
        c.voltage_v(0.3, 1.0, T25).unwrap(),
        generic().voltage_v(0.3, 1.0, T25).unwrap()
    );
}

#[test]
fn e0_follows_its_temperature_coefficient() {
    // δ = −0.4 mV/K: at 0 °C, 25 K below the reference, E0 and every voltage 10 mV higher
    // (nothing else in the generic cell changes with temperature).
    let c = Cell::new(CellParams {
        e0_v_per_k: -4e-4,
        ..presets::generic_li_ion()
    })
    .unwrap();
    let g = generic();
    for q in [0.0, 0.3, 0.6] {
        let dv = c.voltage_v(q, 1.0, 273.15).unwrap() - g.voltage_v(q, 1.0, 273.15).unwrap();
        assert!((dv - 0.01).abs() < 2e-6, "{dv} V at {q} A·h");
    }
    assert_eq!(
        c.voltage_v(0.3, 1.0, T25).unwrap(),
        g.voltage_v(0.3, 1.0, T25).unwrap()
    );
    let bad = CellParams {
        e0_v_per_k: 0.02,
        ..presets::generic_li_ion()
    };
    assert!(matches!(
        Cell::new(bad),
        Err(tailless_core::BatteryError::InvalidParameter {
            field: "e0_v_per_k",
            ..
        })
    ));
}

#[test]
fn resistance_and_mass_estimates() {
    let c = Cell::new(CellParams {
        r0_ohm: None,
        ..presets::generic_li_ion()
    })
    .unwrap();
    // (60): (E0 − Vco)/(Q0·Crate) = (3.7348 − 2.75)/(1·2).
    assert_rel(c.r0_ohm(), 0.4924, 1e-6);
    // (29): 1 A·h · 3.6 V / 150 W·h/kg.
    assert_rel(c.mass_kg().unwrap(), 0.024, 1e-6);
}

#[test]
fn ageing_derates_capacity_and_c_rating() {
    let p = CellParams {
        capacity_loss_per_cycle: 0.001,
        cycles: 100.0,
        ..presets::generic_li_ion()
    };
    let c = Cell::new(p).unwrap();
    assert_rel(c.rated_capacity_ah(), 0.9, 1e-6);
    assert_rel(c.max_current_a(), 0.9 * 0.9 * 2.0, 1e-6);
    assert_rel(c.r0_ohm(), 0.09 / 0.81, 1e-6);
    let worn = CellParams {
        capacity_loss_per_cycle: 0.01,
        cycles: 100.0,
        ..presets::generic_li_ion()
    };
    assert_eq!(Cell::new(worn), Err(BatteryError::WornOut));
}

#[test]
fn datasheet_extraction_reproduces_its_points() {
    let d = DatasheetCurve {
        full_v: 4.15,
        exp_end_ah: 0.2,
        exp_end_v: 3.95,
        nominal_end_ah: 2.0,
        nominal_end_v: 3.55,
        capacity_ah: 2.3,
        resistance_ohm: 0.03,
        current_a: 2.3,
        cutoff_v: 3.0,
        c_rating_per_h: 5.0,
    };
    let c = Cell::new(d.to_params().unwrap()).unwrap();
    assert_rel(c.voltage_v(0.0, 2.3, T25).unwrap(), 4.15, 1e-6);
    assert_rel(c.voltage_v(2.0, 2.3, T25).unwrap(), 3.55, 2e-6);
    // The exponential zone ends within A·e^(−3) of the datasheet point.
    let v_exp = c.voltage_v(0.2, 2.3, T25).unwrap();
    assert!((v_exp - 3.95).abs() < 0.2 * 0.06, "{v_exp}");
    let bad = DatasheetCurve {
        exp_end_ah: 2.1,
        ..d
    };
    assert!(matches!(
        bad.to_params(),
        Err(BatteryError::InvalidParameter {
            field: "exp_end_ah",
            ..
        })
    ));
}

#[test]
fn cutoff_capacity_and_energy() {
    let c = generic();
    let q = c.capacity_to_cutoff_ah(1.0, T25).unwrap();
    assert!(q > 0.9 && q < 1.0, "{q}");
    assert!((c.voltage_v(q, 1.0, T25).unwrap() - 2.75).abs() < 1e-3);
    // Energy against a fine trapezoid in f64.
    let n = 20_000;
    let mut e = 0.0f64;
    for k in 0..n {
        let (a, b) = (
            q as f64 * k as f64 / n as f64,
            q as f64 * (k + 1) as f64 / n as f64,
        );
        let va = c.voltage_v(a as Real, 1.0, T25).unwrap() as f64;
        let vb = c.voltage_v(b as Real, 1.0, T25).unwrap() as f64;
        e += 0.5 * (va + vb) * (b - a);
    }
    assert_rel(c.energy_to_cutoff_wh(1.0, T25).unwrap(), e, 2e-4);
    // A current so high the full cell is under cutoff.
    assert!(matches!(
        c.capacity_to_cutoff_ah(20.0, T25),
        Err(BatteryError::BelowCutoffWhenFull { .. })
    ));
}

#[test]
fn singular_and_invalid_inputs_are_errors() {
    let c = generic();
    assert!(matches!(
        c.voltage_v(1.0, 1.0, T25),
        Err(BatteryError::Exhausted { .. })
    ));
    assert!(matches!(
        c.voltage_v(2.0, 1.0, T25),
        Err(BatteryError::Exhausted { .. })
    ));
    assert!(matches!(
        c.voltage_v(Real::NAN, 1.0, T25),
        Err(BatteryError::NonFiniteInput {
            field: "capacity_used_ah"
        })
    ));
    assert!(matches!(
        c.voltage_v(0.1, Real::INFINITY, T25),
        Err(BatteryError::NonFiniteInput { field: "current_a" })
    ));
    assert!(matches!(
        c.voltage_v(0.1, -1.0, T25),
        Err(BatteryError::NegativeCurrent { .. })
    ));
    assert!(matches!(
        c.voltage_v(-0.1, 1.0, T25),
        Err(BatteryError::NegativeCapacityUsed { .. })
    ));
    assert!(matches!(
        c.voltage_v(0.1, 1.0, 0.0),
        Err(BatteryError::InvalidParameter {
            field: "temperature_k",
            ..
        })
    ));
    // Zero current is a rest voltage, finite.
    assert!(c.voltage_v(0.5, 0.0, T25).unwrap().is_finite());
    // A capacity that temperature drives to zero.
    let cold = Cell::new(CellParams {
        gamma_ah_per_k: 0.05,
        ..presets::generic_li_ion()
    })
    .unwrap();
    assert!(matches!(
        cold.voltage_v(0.0, 1.0, 273.15),
        Err(BatteryError::NoCapacity { .. })
    ));
    let bad = CellParams {
        cutoff_v: 5.0,
        ..presets::generic_li_ion()
    };
    assert!(matches!(
        Cell::new(bad),
        Err(BatteryError::InvalidParameter {
            field: "cutoff_v",
            ..
        })
    ));
    let bad = CellParams {
        k0_v: -0.1,
        ..presets::generic_li_ion()
    };
    assert!(matches!(
        Cell::new(bad),
        Err(BatteryError::InvalidParameter { field: "k0_v", .. })
    ));
}

#[test]
fn inverse_saturates_at_both_ends() {
    let c = generic();
    let full = c.capacity_used_from_voltage(4.3, 1.0, T25).unwrap();
    assert_eq!(
        (full.capacity_used_ah, full.state_of_charge, full.saturation),
        (0.0, 1.0, Saturation::Full)
    );
    let empty = c.capacity_used_from_voltage(-100.0, 1.0, T25).unwrap();
    assert_eq!(empty.saturation, Saturation::Empty);
    assert!(c.capacity_used_from_voltage(Real::NAN, 1.0, T25).is_err());
}

#[test]
fn pack_scales_voltage_current_and_capacity() {
    let cell = generic();
    let pack = Pack::new(cell, 5, 4).unwrap();
    assert_eq!(
        pack.voltage_v(2.0, 4.0, T25).unwrap(),
        5.0 * cell.voltage_v(0.5, 1.0, T25).unwrap()
    );
    assert_eq!(
        pack.capacity_to_cutoff_ah(4.0, T25).unwrap(),
        4.0 * cell.capacity_to_cutoff_ah(1.0, T25).unwrap()
    );
    let est = pack
        .capacity_used_from_voltage(5.0 * 3.7, 4.0, T25)
        .unwrap();
    let cell_est = cell.capacity_used_from_voltage(3.7, 1.0, T25).unwrap();
    assert_eq!(est.capacity_used_ah, 4.0 * cell_est.capacity_used_ah);
    assert!(Pack::new(cell, 0, 1).is_err());
}

fn arb_cell() -> impl Strategy<Value = Cell> {
    (
        0.5f64..10.0,
        1.0f64..1.15,
        0.0f64..0.05,
        0.001f64..0.1,
        0.0f64..0.02,
    )
        .prop_map(|(q, p, k, r, c)| {
            Cell::new(CellParams {
                capacity_ah: q as Real,
                peukert_p: p as Real,
                k0_v: k as Real,
                r0_ohm: Some(r as Real),
                c_v_per_ah: c as Real,
                b_per_ah: (3.5 / q) as Real,
                ..presets::generic_li_ion()
            })
            .unwrap()
        })
}

proptest! {
    /// Voltage falls as charge is used and as current rises: the inverse's bracketing
    /// relies on the first.
    #[test]
    fn voltage_monotone_in_charge_and_current(cell in arb_cell(), f1 in 0.0f64..0.9, df in 0.001f64..0.09, c1 in 0.1f64..2.0, dc in 0.01f64..1.0) {
        let q0 = cell.rated_capacity_ah() as f64;
        let i = c1 * q0;
        let qmax = cell.max_capacity_ah(((c1 + dc) * q0) as Real, T25).unwrap() as f64;
        let (qa, qb) = (f1 * qmax * 0.95, (f1 + df) * qmax * 0.95);
        let va = cell.voltage_v(qa as Real, i as Real, T25).unwrap();
        let vb = cell.voltage_v(qb as Real, i as Real, T25).unwrap();
        prop_assert!(vb <= va, "{vb} > {va}");
        let vhi = cell.voltage_v(qa as Real, ((c1 + dc) * q0) as Real, T25).unwrap();
        prop_assert!(vhi < va);
    }

    /// The inverse returns the capacity the voltage came from.
    #[test]
    fn inverse_round_trips(cell in arb_cell(), frac in 0.0f64..1.0, c in 0.1f64..3.0) {
        let i = (c * cell.rated_capacity_ah() as f64) as Real;
        let Ok(q_cut) = cell.capacity_to_cutoff_ah(i, T25) else { return Ok(()) };
        let q = (frac as Real) * q_cut;
        let v = cell.voltage_v(q, i, T25).unwrap();
        let est = cell.capacity_used_from_voltage(v, i, T25).unwrap();
        // Where the curve is flat, nearby q give the same f32 voltage: compare voltages too.
        let v_back = cell.voltage_v(est.capacity_used_ah, i, T25).unwrap();
        prop_assert!((v_back - v).abs() <= 2e-5 * v.abs().max(1.0) || (est.capacity_used_ah - q).abs() <= 1e-4 * q_cut, "{} vs {q}", est.capacity_used_ah);
    }

    /// The pack held at one battery state (the circuit's search over the current) gives
    /// the cell equations' voltage to the bit, and the same error where they refuse:
    /// with the temperature terms on, off the reference temperature, into exhaustion.
    #[test]
    fn pack_at_state_is_the_cell_equations_to_the_bit(
        cell in arb_cell(), frac in 0.0f64..1.1, c in 0.0f64..3.0, t in 243.15f64..318.15,
        arrhenius in any::<bool>(), series in 1u16..8, parallel in 1u16..4,
    ) {
        let p = CellParams {
            alpha_k: if arrhenius { 3000.0 } else { 0.0 },
            beta_k: if arrhenius { 2000.0 } else { 0.0 },
            gamma_ah_per_k: if arrhenius { 0.004 } else { 0.0 },
            e0_v_per_k: if arrhenius { 1e-3 } else { 0.0 },
            ..*cell.params()
        };
        let cell = Cell::new(p).unwrap();
        let pack = Pack::new(cell, series, parallel).unwrap();
        let (np, ns) = (Real::from(parallel), Real::from(series));
        let t = t as Real;
        let q_pack = (frac as Real) * cell.rated_capacity_ah() * np;
        let rest = DynamicState::rest();
        let at = pack.at_state(q_pack, t, &rest);
        for i_cell in [0.0, c as Real, 2.0 * c as Real] {
            let i_pack = i_cell * np;
            let got = at.voltage_v(i_pack);
            let want = cell.voltage_v(q_pack / np, i_pack / np, t).map(|v| ns * v);
            match (got, want) {
                (Ok(a), Ok(b)) => prop_assert_eq!(a.to_bits(), b.to_bits(), "{} vs {}", a, b),
                (a, b) => prop_assert_eq!(a, b),
            }
        }
    }

    /// More current, less capacity to cutoff (Peukert ≥ 1 and R > 0).
    #[test]
    fn capacity_to_cutoff_falls_with_current(cell in arb_cell(), c in 0.1f64..2.0, dc in 0.05f64..1.0) {
        let q0 = cell.rated_capacity_ah() as f64;
        let lo = cell.capacity_to_cutoff_ah((c * q0) as Real, T25);
        let hi = cell.capacity_to_cutoff_ah(((c + dc) * q0) as Real, T25);
        if let (Ok(lo), Ok(hi)) = (lo, hi) {
            prop_assert!(hi <= lo, "{hi} > {lo}");
        }
    }
}

/// A 3S2P pack of the core's example equivalent-circuit cell.
fn table_pack() -> Pack {
    let mut p = Pack::new(generic(), 3, 2).unwrap();
    p.set_equivalent_circuit(Some(&ecm::example())).unwrap();
    p
}

#[test]
fn a_pack_on_the_equivalent_circuit_answers_with_its_cells_tables() {
    // Every pack answer is the cell's own, scaled by 3 in series and 2 in parallel: the
    // voltage at a state, a step, the cutoff and the voltage's inverse.
    let e = ecm::example();
    let p = table_pack();
    assert_eq!(p.cutoff_v(), 2.5);
    assert_eq!(p.rated_capacity_ah(), 2.0 * e.rated_capacity_ah());
    assert!(!p.is_static());
    let mut pack_state = DynamicState::rest();
    let mut cell = EcmState::rested(0.4);
    for (i, dt) in [(4.0, 30.0), (9.0, 5.0), (0.0, 120.0), (6.0, 60.0)] {
        // The pack's charge is 2 × the cell's; its current 2 × the cell's.
        let q_pack = (2.0 * cell.charge_used_ah) as Real;
        p.advance(&mut pack_state, q_pack, 2.0 * i, 283.15, dt);
        e.step(&mut cell, i, 283.15, dt);
        assert_eq!(pack_state.rc_v, cell.rc_v);
        assert_eq!(pack_state.temperature_k, cell.temperature_k);
        let q_pack = (2.0 * cell.charge_used_ah) as Real;
        let v = p
            .voltage_in_state_v(q_pack, 2.0 * i, 283.15, &pack_state)
            .unwrap();
        let (vc, _) = e.terminal_v(&cell, i, 283.15);
        assert_rel(v, 3.0 * f64::from(vc), 1e-6);
        // The search's form is the same voltage to the bit.
        let at = p.at_state(q_pack, 283.15, &pack_state);
        assert_eq!(at.voltage_v(2.0 * i).unwrap(), v);
    }
    // The cell's temperature is its own once it heats, above a 10 °C ambient.
    assert!(p.cell_temperature_k(&pack_state, 283.15) > 283.2);
    // Charge and energy to cutoff: the cell's × 2 and × 6.
    let q_pack = (2.0 * cell.charge_used_ah) as Real;
    let pack_cut = p.to_cutoff(q_pack, &pack_state, 8.0, 283.15).unwrap();
    let cell_cut = e.to_cutoff(&cell, 4.0, 283.15).unwrap();
    assert_rel(pack_cut.charge_ah, 2.0 * cell_cut.charge_ah, 1e-6);
    assert_rel(pack_cut.energy_wh, 6.0 * cell_cut.energy_wh, 1e-6);
    assert!(pack_cut.reached_cutoff);
    // From rest and full: the pack's capacity to cutoff.
    let full = e.to_cutoff(&EcmState::rested(0.0), 4.0, 283.15).unwrap();
    assert_rel(
        p.capacity_to_cutoff_ah(8.0, 283.15).unwrap(),
        2.0 * full.charge_ah,
        1e-6,
    );
    // The inverse finds the charge that gave a voltage, in the same state.
    let v = p.voltage_in_state_v(3.1, 5.0, 283.15, &pack_state).unwrap();
    let back = p
        .capacity_used_from_voltage_in_state(v, 5.0, 283.15, &pack_state)
        .unwrap();
    assert!((back.capacity_used_ah - 3.1).abs() < 1e-4, "{back:?}");
    assert_eq!(back.saturation, Saturation::None);
    let high = p
        .capacity_used_from_voltage_in_state(20.0, 5.0, 283.15, &pack_state)
        .unwrap();
    assert_eq!(high.saturation, Saturation::Full);
}

#[test]
fn the_table_packs_static_inverse_reads_a_long_constant_discharge() {
    // Forty minutes at 1 A from 0.3 A·h (six of the slow branch's time constants), the branches charging as the cell steps: by then
    // the terminal voltage is the settled one (each branch at R_k·I) but for the drift of
    // the tables along the charge, and the static inverse of the pack's voltage reads the
    // charge actually used. With the branches left at rest it would read them as charge
    // (0.4 A·h here).
    let e = ecm::example();
    let p = table_pack();
    let mut cell = EcmState::rested(0.3);
    for _ in 0..2400 {
        e.step(&mut cell, 1.0, 283.15, 1.0);
    }
    let t = e.cell_temperature_k(&cell, 283.15);
    let (settled, _) = e.settled_v(cell.charge_used_ah, 1.0, t);
    let (v, _) = e.terminal_v(&cell, 1.0, 283.15);
    assert!((settled - v).abs() < 5e-4, "{settled} vs {v}");
    let back = p.capacity_used_from_voltage(3.0 * v, 2.0, t).unwrap();
    let used = 2.0 * cell.charge_used_ah;
    assert!(
        (f64::from(back.capacity_used_ah) - used).abs() < 1e-3,
        "{back:?} vs {used}"
    );
    let at_rest = p
        .capacity_used_from_voltage_in_state(3.0 * v, 2.0, 283.15, &DynamicState::rest())
        .unwrap();
    assert!(
        f64::from(at_rest.capacity_used_ah) - used > 0.2,
        "{at_rest:?}"
    );
}

#[test]
fn a_tremblay_pack_answers_charge_and_energy_to_cutoff_from_where_it_is() {
    // From full, the cell's own capacity and energy to cutoff (× 2, × 6); from 1 A·h
    // used, 1 A·h less charge and less energy than that.
    let p = Pack::new(generic(), 3, 2).unwrap();
    let c = generic();
    let full = p.to_cutoff(0.0, &DynamicState::rest(), 2.0, T25).unwrap();
    let q = c.capacity_to_cutoff_ah(1.0, T25).unwrap();
    assert_rel(full.charge_ah, 2.0 * f64::from(q), 1e-5);
    assert_rel(
        full.energy_wh,
        6.0 * f64::from(c.energy_to_cutoff_wh(1.0, T25).unwrap()),
        1e-4,
    );
    assert_rel(full.time_s, f64::from(q) * 3600.0, 1e-5);
    let part = p.to_cutoff(1.0, &DynamicState::rest(), 2.0, T25).unwrap();
    assert_rel(part.charge_ah, full.charge_ah - 1.0, 1e-5);
    assert!(part.energy_wh < full.energy_wh - 3.0 * 3.0);
    assert!(matches!(
        p.to_cutoff(0.0, &DynamicState::rest(), 0.0, T25),
        Err(BatteryError::InvalidParameter {
            field: "current_a",
            ..
        })
    ));
}
