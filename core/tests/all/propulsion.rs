use super::assert_rel;
use proptest::prelude::*;
use tailless_core::battery::DynamicState;
use tailless_core::battery::{Cell, CellParams, Pack, presets};
use tailless_core::propulsion::{
    Conditions, Drive, Esc, EscEfficiency, Gearbox, Motor, Powertrain, PropellerMap, Wire,
    esc_resistance_from_rating_ohm,
};
use tailless_core::{PropulsionError, Real};

/// A map with constant CT = 0.1, CP = 0.04: thrust and power follow n², n³ exactly.
fn constant_map(d: Real) -> PropellerMap {
    let j = [0.0, 0.5, 1.0];
    let rpm = [1000.0, 5000.0, 20_000.0];
    PropellerMap::new(d, &j, &rpm, &[0.1; 9], &[0.04; 9]).unwrap()
}

/// A 12 in propeller-like map: CT = 0.11 − 0.12·J, CP = 0.045 − 0.02·J², J 0…0.8,
/// 2000…9000 RPM.
fn realistic_map() -> PropellerMap {
    let j: Vec<Real> = (0..=16).map(|k| k as Real * 0.05).collect();
    let rpm: Vec<Real> = (2..=9).map(|k| k as Real * 1000.0).collect();
    let mut ct = vec![];
    let mut cp = vec![];
    for &jj in &j {
        for _ in &rpm {
            ct.push(0.11 - 0.12 * jj);
            cp.push(0.045 - 0.02 * jj * jj);
        }
    }
    PropellerMap::new(0.3048, &j, &rpm, &ct, &cp).unwrap()
}

/// A cell whose voltage is E0 − R·I exactly (no polarization, exponential or slope).
fn linear_cell(e0: Real, r: Real) -> Cell {
    Cell::new(CellParams {
        r0_ohm: Some(r),
        ..CellParams::basic(e0, 2.5, 100.0, 0.0, 0.0, 0.0, 10.0)
    })
    .unwrap()
}

fn hand_worked() -> Powertrain {
    let pack = Pack::new(linear_cell(4.0, 0.01), 3, 1).unwrap();
    let drive = Drive {
        wire: Wire::copper(0.5, 0.001).unwrap(),
        esc: Esc {
            efficiency: EscEfficiency::Constant(0.9),
            resistance_ohm: 0.01,
            max_current_a: 30.0,
        }
        .validated()
        .unwrap(),
        motor: Motor::first_order(1000.0, 0.05, 1.0, 20.0).unwrap(),
        gearbox: Gearbox::DIRECT,
        propeller: constant_map(0.25),
    };
    Powertrain::new(pack, drive, 1, 0.0).unwrap()
}

const AT_0C: Conditions = Conditions {
    airspeed_m_s: 0.0,
    density_kg_m3: 1.2,
    capacity_used_ah: 0.0,
    temperature_k: 273.15,
    cell_state: DynamicState::rest(),
};

#[test]
fn hand_worked_static_circuit() {
    // 10 N static, CT 0.1, CP 0.04, D 0.25 m, ρ 1.2:
    //   n = √(T/(CT·ρ·D⁴)) = 146.059 rev/s (8763.56 RPM); P = CP·ρ·n³·D⁵ = 146.059 W;
    //   Q = P/(2πn) = 1/(2π) = 0.159155 N·m.
    // Motor 1000 RPM/V (104.72 rad/s/V), Rm 0.05 Ω, I0 1 A:
    //   Im = Kv·Q + I0 = 1000/60 + 1 = 17.6667 A; Vm = Ω/Kv + Im·Rm = 8.76356 + 0.88333 = 9.64689 V;
    //   Pel = Vm·Im = 170.428 W.
    // Wire 0.5 m of 1 mm copper at 0 °C: Rw = 4·15.4e-9·0.5/(π·1e-6) = 0.0098039 Ω.
    // Pack 3S of E0 = 4 V, R = 0.01 Ω: Vpack = 12 − 0.03·x; ESC η 0.9, 0.01 Ω:
    //   0.9·x·(12 − (0.03 + 0.0098039 + 0.01)·x) = Pel → x = 16.9766 A,
    //   Vpack = 11.49070 V, VESC = 11.15450 V, δ = Vm/VESC = 0.864843.
    let s = hand_worked().solve_thrust(10.0, &AT_0C).unwrap();
    assert_rel(s.prop_rpm, 8763.561, 2e-5);
    assert_rel(s.prop_torque_nm, 0.159_154_9, 2e-5);
    assert_rel(s.motor_current_a, 17.666_667, 2e-5);
    assert_rel(s.motor_voltage_v, 9.646_894, 2e-5);
    assert_rel(s.esc_current_a, 16.976_552, 2e-5);
    assert_rel(s.pack_voltage_v, 11.490_703, 2e-5);
    assert_rel(s.esc_voltage_v, 11.154_501, 2e-5);
    assert_rel(s.throttle, 0.864_843_2, 2e-5);
    assert_rel(s.thrust_n, 10.0, 1e-5);
    // The losses account for all the power: pack power = shaft power + losses.
    let losses = s.wire_loss_w + s.esc_loss_w + s.motor_loss_w + s.gearbox_loss_w;
    assert_rel(
        s.electrical_power_w,
        f64::from(s.shaft_power_w + losses),
        1e-4,
    );
    // 17.7 A through a 20 A motor, a 30 A ESC and 25 A wire: nothing exceeded.
    assert!(!s.exceeded.any(), "{:?}", s.exceeded);
}

/// `p` with its pack and drive changed by `f`, checked again.
fn changed(p: &Powertrain, f: impl FnOnce(&mut Pack, &mut Drive)) -> Powertrain {
    let (mut pack, mut drive) = (*p.pack(), p.drive().clone());
    f(&mut pack, &mut drive);
    Powertrain::new(pack, drive, p.drives(), p.secondary_current_a()).unwrap()
}

#[test]
fn ratings_are_flagged() {
    let p = changed(&hand_worked(), |_, d| {
        d.motor.max_current_a = 10.0;
        d.esc.max_current_a = 10.0;
    });
    let s = p.solve_thrust(10.0, &AT_0C).unwrap();
    assert!(s.exceeded.motor_current && s.exceeded.esc_current && !s.exceeded.cell_c_rate);
    // 1 mm wire: ampacity 1367.7·0.03937² + 590.74·0.03937 = 25.4 A.
    assert_rel(p.drive().wire.ampacity_a, 25.377, 1e-3);
}

#[test]
fn components_hand_worked() {
    // (21): 0.1589·60^−0.905 = 0.1589·exp(−0.905·4.09434) = 0.0039075 Ω.
    assert_rel(esc_resistance_from_rating_ohm(60.0), 0.003_907_5, 1e-4);
    let w = Wire::copper(1.0, 0.002).unwrap();
    // (24): 8960·1·π·0.002²/4 = 0.028149 kg; (23) at 25 °C: ×(1 + 0.00451·25).
    assert_rel(w.mass_kg(), 0.028_149, 1e-4);
    assert_rel(
        w.resistance_ohm(0.0, 298.15),
        4.0 * 15.4e-9 / (core::f64::consts::PI * 4e-6) * 1.112_75,
        1e-5,
    );
    // (25) both ways.
    let d = Wire::diameter_from_ampacity_m(50.0);
    assert_rel(Wire::ampacity_from_diameter_a(d), 50.0, 1e-5);
    let g = Gearbox::new(3.0, 0.95).unwrap();
    let (wm, qm) = g.motor_side(100.0, 2.85);
    assert_rel(wm, 300.0, 1e-7);
    assert_rel(qm, 1.0, 1e-6);
    let (wp, qp) = g.prop_side(wm, qm);
    assert_rel(wp, 100.0, 1e-7);
    assert_rel(qp, 2.85, 1e-6);
    // Motor efficiency equals (17) for the first-order model.
    let m = Motor::first_order(465.0, 0.04, 1.2, 52.0).unwrap();
    let s = m.operate(600.0, 0.5).unwrap();
    let kv = 465.0 * core::f64::consts::PI / 30.0;
    let im = kv * 0.5 + 1.2;
    let eta17 = (1.0 - 1.2 / im) / (1.0 + im * 0.04 * kv / 600.0);
    assert_rel(s.efficiency, eta17, 1e-5);
    assert_rel(m.kv_rpm_per_v(), 465.0, 1e-6);
}

#[test]
fn throttle_dependent_esc_efficiency() {
    let esc = Esc {
        efficiency: EscEfficiency::Throttle {
            a1_per_v: 0.0,
            a0: 0.2,
            b_per_a: -0.001,
            c1_per_v: 0.0,
            c0: 0.78,
        },
        resistance_ohm: 0.0,
        max_current_a: 50.0,
    };
    // 0.5·0.2 − 0.001·10 + 0.78 = 0.87.
    assert_rel(esc.efficiency_at(0.5, 12.0, 10.0).unwrap(), 0.87, 1e-6);
    assert!(matches!(
        esc.efficiency_at(1.0, 12.0, -300.0),
        Err(PropulsionError::EscEfficiencyOutOfRange { .. })
    ));
    let p = changed(&hand_worked(), |_, d| d.esc = esc);
    let s = p.solve_thrust(10.0, &AT_0C).unwrap();
    // The ESC efficiency is consistent with the throttle it produced.
    assert_rel(
        s.esc_efficiency,
        f64::from(0.2 * s.throttle - 0.001 * s.esc_current_a + 0.78),
        1e-5,
    );
}

#[test]
fn throttle_prescribed_and_static_full_throttle() {
    let p = hand_worked();
    let s = p.solve_throttle(0.864_843_2, &AT_0C).unwrap();
    assert_rel(s.thrust_n, 10.0, 1e-3);
    let full = p.static_full_throttle(&AT_0C).unwrap();
    assert_rel(full.throttle, 1.0, 1e-4);
    assert!(full.thrust_n > 10.0);
    assert!(matches!(
        p.solve_throttle(1.2, &AT_0C),
        Err(PropulsionError::ThrottleOutOfRange { .. })
    ));
}

#[test]
fn infeasible_points_are_distinct_errors() {
    let p = hand_worked();
    // More thrust than the map's 20 000 RPM gives: 0.1·1.2·333.3²·0.25⁴ = 52 N.
    assert!(matches!(
        p.solve_thrust(60.0, &AT_0C),
        Err(PropulsionError::ThrustOffMap { .. })
    ));
    // The motor would need more than the pack's voltage.
    assert!(matches!(
        p.solve_thrust(40.0, &AT_0C),
        Err(PropulsionError::ThrottleAboveOne { .. })
            | Err(PropulsionError::PowerUnavailable { .. })
    ));
    // A weak pack (1 Ω per cell) cannot deliver 170 W at any current: max 12²/(4·3.03) = 11.9 W.
    let weak = changed(&hand_worked(), |pack, _| {
        *pack = Pack::new(linear_cell(4.0, 1.0), 3, 1).unwrap()
    });
    assert!(matches!(
        weak.solve_thrust(10.0, &AT_0C),
        Err(PropulsionError::PowerUnavailable { .. })
    ));
    // A nearly flat pack sags below cutoff (2.5 V per cell): 3S of 2.9 V with 0.05 Ω.
    let flat = changed(&hand_worked(), |pack, _| {
        *pack = Pack::new(linear_cell(3.6, 0.05), 3, 1).unwrap()
    });
    assert!(matches!(
        flat.solve_thrust(8.0, &AT_0C),
        Err(PropulsionError::BelowCutoff { .. }) | Err(PropulsionError::ThrottleAboveOne { .. })
    ));
    // Airspeed beyond the map: J = V/(nD) > 1 at every RPM needs V > 1·333.3·0.25 = 83 m/s.
    let fast = Conditions {
        airspeed_m_s: 100.0,
        ..AT_0C
    };
    assert!(matches!(
        p.solve_thrust(5.0, &fast),
        Err(PropulsionError::OffMap {
            axis: "airspeed_m_s",
            ..
        })
    ));
    assert!(matches!(
        p.drive().propeller.point(0.0, 30_000.0, 1.2),
        Err(PropulsionError::OffMap { axis: "rpm", .. })
    ));
}

pub fn itu_like() -> Powertrain {
    // 5S4P of the generic Li-ion scaled to 8 A·h, 16C, with temperature terms.
    let cell = Cell::new(CellParams {
        capacity_ah: 8.0,
        b_per_ah: 3.5294 / 8.0,
        r0_ohm: Some(0.09 / 8.0),
        c_rating_per_h: 16.0,
        alpha_k: 3000.0,
        beta_k: 3000.0,
        ..presets::generic_li_ion()
    })
    .unwrap();
    let drive = Drive {
        wire: Wire::copper(0.6, 0.002).unwrap(),
        esc: Esc {
            efficiency: EscEfficiency::Constant(0.95),
            resistance_ohm: esc_resistance_from_rating_ohm(60.0),
            max_current_a: 60.0,
        },
        motor: Motor::first_order(465.0, 0.04, 1.2, 52.0).unwrap(),
        gearbox: Gearbox::DIRECT,
        propeller: realistic_map(),
    };
    Powertrain::new(Pack::new(cell, 5, 4).unwrap(), drive, 1, 0.5).unwrap()
}

fn cond(v: f64, q: f64, t: f64) -> Conditions {
    Conditions {
        airspeed_m_s: v as Real,
        density_kg_m3: 1.19,
        capacity_used_ah: q as Real,
        temperature_k: t as Real,
        cell_state: DynamicState::rest(),
    }
}

proptest! {
    /// Over the whole map, the thrust solve either converges to a state that satisfies
    /// the circuit equations or reports an infeasibility — never a solver failure.
    #[test]
    fn thrust_solve_converges_over_the_whole_map(v in 0.0f64..40.0, frac in 0.0f64..1.0, q in 0.0f64..28.0, t in 253.0f64..318.0) {
        let p = itu_like();
        let c = cond(v, q, t);
        let map = &p.drive().propeller;
        let Ok(lo) = map.lowest_rpm_at(c.airspeed_m_s) else { return Ok(()) };
        let t_lo = map.point(c.airspeed_m_s, lo, c.density_kg_m3).unwrap().thrust_n.max(0.0);
        let t_hi = map.point(c.airspeed_m_s, 9000.0, c.density_kg_m3).unwrap().thrust_n;
        let thrust = t_lo + (frac as Real) * (t_hi - t_lo);
        match p.solve_thrust(thrust, &c) {
            Ok(s) => {
                let pel = s.motor_voltage_v * s.motor_current_a;
                let delivered = s.esc_voltage_v * s.esc_current_a * s.esc_efficiency;
                prop_assert!((delivered - pel).abs() <= 1e-3 * pel.max(1.0), "{delivered} vs {pel}");
                prop_assert!((s.thrust_n - thrust).abs() <= 1e-3 * thrust.max(1.0));
                prop_assert!(s.throttle <= 1.0001);
            }
            Err(PropulsionError::ThrottleAboveOne { .. } | PropulsionError::PowerUnavailable { .. } | PropulsionError::BelowCutoff { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected {e}"),
        }
    }

    /// More thrust draws more current.
    #[test]
    fn more_thrust_more_current(v in 0.0f64..25.0, a in 1.0f64..15.0, da in 0.2f64..5.0) {
        let p = itu_like();
        let c = cond(v, 5.0, 298.15);
        if let (Ok(s1), Ok(s2)) = (p.solve_thrust(a as Real, &c), p.solve_thrust((a + da) as Real, &c)) {
            prop_assert!(s2.pack_current_a > s1.pack_current_a);
        }
    }

    /// A colder or emptier pack needs more current for the same thrust.
    #[test]
    fn colder_or_emptier_pack_draws_more(v in 0.0f64..25.0, thrust in 2.0f64..15.0, q in 0.0f64..20.0, dq in 1.0f64..8.0, dt in 5.0f64..40.0) {
        let p = itu_like();
        let base = p.solve_thrust(thrust as Real, &cond(v, q, 298.15));
        let emptier = p.solve_thrust(thrust as Real, &cond(v, q + dq, 298.15));
        let colder = p.solve_thrust(thrust as Real, &cond(v, q, 298.15 - dt));
        if let (Ok(b), Ok(e)) = (base, emptier) {
            prop_assert!(e.pack_current_a > b.pack_current_a);
        }
        if let (Ok(b), Ok(c)) = (base, colder) {
            prop_assert!(c.pack_current_a > b.pack_current_a);
        }
    }

    /// The throttle solve lands on the throttle asked for.
    #[test]
    fn throttle_solve_hits_its_target(v in 0.0f64..25.0, throttle in 0.3f64..1.0) {
        let p = itu_like();
        match p.solve_throttle(throttle as Real, &cond(v, 2.0, 298.15)) {
            Ok(s) => prop_assert!((f64::from(s.throttle) - throttle).abs() < 2e-3, "{} vs {throttle}", s.throttle),
            Err(PropulsionError::ThrottleOffMap { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected {e}"),
        }
    }
}

#[test]
fn the_convergence_property_is_not_vacuous() {
    // The property test above accepts infeasibility errors; most of a sensible drive's
    // map must be feasible, or it would prove nothing.
    let p = itu_like();
    let (mut ok, mut total) = (0, 0);
    for v in (0..=30).step_by(3) {
        let c = cond(v as f64, 5.0, 298.15);
        for k in 0..=10 {
            let thrust = 0.5 + k as Real * 2.0;
            total += 1;
            if p.solve_thrust(thrust, &c).is_ok() {
                ok += 1;
            }
        }
    }
    assert!(ok * 10 >= total * 6, "{ok} of {total} feasible");
}

#[test]
fn a_powertrain_checks_parts_its_maker_did_not() {
    // Plain data with a negative winding resistance and an ESC rated at 0 A, never
    // validated by whoever built them: the powertrain refuses them by name.
    let p = hand_worked();
    let mut drive = p.drive().clone();
    drive.motor.resistance_ohm = -0.05;
    let e = Powertrain::new(*p.pack(), drive, 1, 0.0).unwrap_err();
    assert!(e.to_string().contains("resistance"), "{e}");
    let mut drive = p.drive().clone();
    drive.esc.max_current_a = 0.0;
    let e = Powertrain::new(*p.pack(), drive, 1, 0.0).unwrap_err();
    assert!(e.to_string().contains("max_current_a"), "{e}");
}
