#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use super::*;

const Z: [f64; ECM_SOC_POINTS] = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1];

/// A cell of two temperatures, 273 and 298 K, with flat tables: OCV 3.0 V at empty to
/// 4.2 V full, linear; R0 40 mΩ cold and 20 mΩ warm; one branch off.
fn cell() -> EcmParams<f64> {
    let flat = |v: f64| [[v; ECM_SOC_POINTS]; ECM_TEMPERATURES];
    let mut ocv = flat(0.0);
    for row in &mut ocv {
        for (v, z) in row.iter_mut().zip(Z) {
            *v = 3.0 + 1.2 * z;
        }
    }
    let mut r0 = flat(0.02);
    r0[0] = [0.04; ECM_SOC_POINTS];
    EcmParams {
        cutoff_v: 3.3,
        soc: Z,
        soc_points: 11,
        temperature_k: [273.0, 298.0, 0.0, 0.0],
        temperature_points: 2,
        ocv_v: ocv,
        r0_ohm: r0,
        r1_ohm: flat(0.0),
        tau1_s: flat(0.0),
        r2_ohm: flat(0.0),
        tau2_s: flat(0.0),
        capacity_ah: [2.0; ECM_TEMPERATURES],
        activation_k: 3000.0,
        r0_current_a: 0.0,
        hysteresis_v: 0.0,
        hysteresis_per_ah: 0.0,
        heat_capacity_j_per_k: 0.0,
        thermal_resistance_k_per_w: 0.0,
    }
}

#[test]
fn resistance_follows_arrhenius_between_temperatures_and_beyond_the_coldest() {
    let c = cell();
    // 285 K: the weight in 1/T, (1/273 − 1/285)/(1/273 − 1/298) = 0.50189; R = 40 mΩ·½^w.
    let w = (1.0 / 273.0 - 1.0 / 285.0) / (1.0 / 273.0 - 1.0 / 298.0);
    assert!((w - 0.501_89).abs() < 1e-5, "{w}");
    let p = c.at(1.0, 285.0);
    assert!(
        (p.r0_ohm - 0.04 * Scalar::powf(0.5f64, w)).abs() < 1e-12,
        "{}",
        p.r0_ohm
    );
    assert!(p.held.is_none());
    // A plain linear blend in T would give 30.4 mΩ; the Arrhenius one 28.25 mΩ.
    assert!((p.r0_ohm - 0.028_25).abs() < 1e-5, "{}", p.r0_ohm);
    // 263 K, ten below the table: carried on with E/R = 3000 K, flagged.
    let p = c.at(1.0, 263.0);
    let want = 0.04 * Scalar::exp(3000.0f64 * (1.0 / 263.0 - 1.0 / 273.0));
    assert!((p.r0_ohm - want).abs() < 1e-12 && (want - 0.0608).abs() < 1e-3);
    assert!(p.held.contains(Held::COLD));
    // Above the warmest: on along the law too, flagged; past empty the OCV is held at 3.0 V.
    let p = c.at(2.4, 320.0);
    let want = 0.02 * Scalar::exp(3000.0f64 * (1.0 / 320.0 - 1.0 / 298.0));
    assert!((p.r0_ohm - want).abs() < 1e-12);
    assert!(p.held.contains(Held::HOT) && p.held.contains(Held::SOC_LOW));
    assert!((p.ocv_v - 3.0).abs() < 1e-12);
}

#[test]
fn a_table_of_one_temperature_carries_its_resistance_along_the_law_off_it() {
    let mut c = cell();
    c.temperature_points = 1;
    let p = c.at(1.0, 263.0);
    let want = 0.04 * Scalar::exp(3000.0f64 * (1.0 / 263.0 - 1.0 / 273.0));
    assert!((p.r0_ohm - want).abs() < 1e-12 && p.held.contains(Held::COLD));
    let p = c.at(1.0, 283.0);
    assert!(p.r0_ohm < 0.04 && p.held.contains(Held::HOT));
    assert!(c.at(1.0, 273.0).held.is_none());
}

#[test]
fn charge_and_energy_to_cutoff_hand_worked() {
    // V = 4.16 − 0.6·q at 2 A (OCV 3 + 1.2·(1 − q/2), 40 mV across R0): the cutoff 3.3 V
    // at q = 43/30 A·h; energy ∫V dq = 4.16·q − 0.3·q² = 5.3991 W·h; 2580 s.
    let c = cell();
    let r = c.to_cutoff(&EcmState::rested(0.0), 2.0, 298.0).unwrap();
    let q = 43.0 / 30.0;
    assert!(r.reached_cutoff);
    assert!((r.charge_ah - q).abs() < 1e-6, "{}", r.charge_ah);
    assert!((r.energy_wh - (4.16 * q - 0.3 * q * q)).abs() < 1e-6);
    assert!((r.time_s - 2580.0).abs() < 1e-3);
    // From half full: the same end, 13/30 A·h after q = 1.
    let r = c.to_cutoff(&EcmState::rested(1.0), 2.0, 298.0).unwrap();
    assert!((r.charge_ah - 13.0 / 30.0).abs() < 1e-6);
    // Cold (273 K, 40 mΩ): 80 mV across R0, the cutoff at q = 1.3667 A·h.
    let r = c.to_cutoff(&EcmState::rested(0.0), 2.0, 273.0).unwrap();
    assert!((r.charge_ah - 41.0 / 30.0).abs() < 1e-6);
}

#[test]
fn cutoff_with_a_branch_matches_its_analytic_voltage() {
    // One branch of 50 mΩ, 100 s: V(t) = 4.16 − t/3000 − 0.1·(1 − e^(−t/100)) at 2 A.
    let mut c = cell();
    c.r1_ohm = [[0.05; ECM_SOC_POINTS]; ECM_TEMPERATURES];
    c.tau1_s = [[100.0; ECM_SOC_POINTS]; ECM_TEMPERATURES];
    let v = |t: f64| 4.16 - t / 3000.0 - 0.1 * (1.0 - Scalar::exp(-t / 100.0));
    let (mut lo, mut hi) = (0.0, 4000.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if v(mid) > 3.3 { lo = mid } else { hi = mid }
    }
    let r = c.to_cutoff(&EcmState::rested(0.0), 2.0, 298.0).unwrap();
    assert!((r.time_s - lo).abs() < 1e-3, "{} against {lo}", r.time_s);
    // The branch costs 0.1 V·(1/0.6 V/A·h) = 1/6 A·h less than without it, to 0.1 %.
    assert!((r.charge_ah - (43.0 / 30.0 - 1.0 / 6.0)).abs() < 2e-3);
}

#[test]
fn a_branch_step_is_exact_whatever_its_length() {
    // 30 s at 2 A on the 100 s branch: 0.1·(1 − e^−0.3) V in one step or thirty. Euler's
    // single step would give 0.1·0.3 = 30 mV against 25.9 mV.
    let mut c = cell();
    c.r1_ohm = [[0.05; ECM_SOC_POINTS]; ECM_TEMPERATURES];
    c.tau1_s = [[100.0; ECM_SOC_POINTS]; ECM_TEMPERATURES];
    let (mut one, mut many) = (EcmState::rested(0.0), EcmState::rested(0.0));
    c.step(&mut one, 2.0, 298.0, 30.0);
    for _ in 0..30 {
        c.step(&mut many, 2.0, 298.0, 1.0);
    }
    let want = 0.1 * (1.0 - Scalar::exp(-0.3f64));
    assert!((one.rc_v[0] - want).abs() < 1e-12);
    assert!((many.rc_v[0] - want).abs() < 1e-12);
    assert!((one.charge_used_ah - 30.0 * 2.0 / 3600.0).abs() < 1e-15);
}

#[test]
fn one_minute_steps_stay_within_a_millivolt_of_one_second_steps() {
    // A profile of one-minute blocks (a drive cycle's load as a mission would hold it) on
    // a cell whose branch grows fourfold towards empty: 60 one-second steps against one.
    let mut c = cell();
    c.r1_ohm = [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES];
    for row in &mut c.r1_ohm {
        for (r, z) in row.iter_mut().zip(Z) {
            *r = 0.08 - 0.06 * z.min(1.0);
        }
    }
    c.tau1_s = [[40.0; ECM_SOC_POINTS]; ECM_TEMPERATURES];
    let loads = [3.0, 0.5, 6.0, 1.0, 4.0, 0.0, 2.5];
    let (mut fine, mut coarse) = (EcmState::rested(0.0), EcmState::rested(0.0));
    let mut worst: f64 = 0.0;
    for k in 0..40 {
        let i = loads[k % loads.len()];
        for _ in 0..60 {
            c.step(&mut fine, i, 298.0, 1.0);
        }
        c.step(&mut coarse, i, 298.0, 60.0);
        let (a, _) = c.terminal_v(&fine, i, 298.0);
        let (b, _) = c.terminal_v(&coarse, i, 298.0);
        worst = worst.max((a - b).abs());
    }
    assert!(worst < 1e-3, "{worst} V");
    // The resistance held at its starting value over each step would be off by more.
    let held = |v0: f64, r: f64, dt: f64, i: f64| r * i + (v0 - r * i) * Scalar::exp(-dt / 40.0f64);
    let (mut v, mut q, mut worst_held): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut exact = EcmState::rested(0.0);
    for k in 0..40 {
        let i = loads[k % loads.len()];
        let r = 0.08 - 0.06 * (1.0 - q / 2.0);
        v = held(v, r, 60.0, i);
        q += i * 60.0 / 3600.0;
        for _ in 0..60 {
            c.step(&mut exact, i, 298.0, 1.0);
        }
        worst_held = worst_held.max((v - exact.rc_v[0]).abs());
    }
    assert!(worst_held > 2.0 * worst, "{worst_held} against {worst}");
}

#[test]
fn butler_volmer_series_term() {
    let mut c = cell();
    c.r0_current_a = 5.0;
    // Small current: R0·i; at i = I*: R0·I*·asinh 1 = 0.02·5·0.88137.
    assert!((c.series_v(0.02, 0.01) - 0.0002).abs() < 1e-9);
    assert!((c.series_v(0.02, 5.0) - 0.1 * 0.881_373_587).abs() < 1e-9);
    assert!((c.series_v(0.02, -5.0) + 0.1 * 0.881_373_587).abs() < 1e-9);
}

#[test]
fn hysteresis_follows_the_current_sign() {
    let mut c = cell();
    c.hysteresis_v = 0.02;
    c.hysteresis_per_ah = 20.0;
    let mut s = EcmState::rested(0.5);
    // 0.1 A·h of discharge: 1 − e^−2 of the way to +20 mV.
    c.step(&mut s, 1.0, 298.0, 360.0);
    assert!((s.hysteresis_v - 0.02 * (1.0 - Scalar::exp(-2.0f64))).abs() < 1e-12);
    c.step(&mut s, 0.0, 298.0, 3600.0);
    assert!((s.hysteresis_v - 0.02 * (1.0 - Scalar::exp(-2.0f64))).abs() < 1e-12);
    for _ in 0..10 {
        c.step(&mut s, -1.0, 298.0, 360.0);
    }
    assert!((s.hysteresis_v + 0.02).abs() < 1e-6);
}

#[test]
fn bad_tables_are_named() {
    let mut c: EcmParams<Real> = to_real(&cell());
    assert!(c.validate().is_ok());
    c.ocv_v[1][4] = c.ocv_v[1][3];
    assert_eq!(
        c.validate(),
        Err(BatteryError::OcvNotIncreasing {
            soc_index: 4,
            temperature_index: 1
        })
    );
    let mut c = to_real(&cell());
    c.r0_ohm[0][2] = Real::NAN;
    assert!(matches!(
        c.validate(),
        Err(BatteryError::InvalidParameter {
            field: "r0_ohm",
            ..
        })
    ));
    let mut c = to_real(&cell());
    c.temperature_k[1] = 260.0;
    assert!(matches!(
        c.validate(),
        Err(BatteryError::InvalidParameter {
            field: "temperature_k",
            ..
        })
    ));
}

fn to_real(c: &EcmParams<f64>) -> EcmParams<Real> {
    c.map(|v| v as Real)
}

proptest::proptest! {
    #[test]
    fn more_current_lower_voltage_and_less_charge_to_cutoff(
        q in 0.0f64..1.6, i in 0.2f64..8.0, di in 0.01f64..4.0, t in 250.0f64..320.0,
    ) {
        let c = cell();
        let s = EcmState::rested(q);
        let (v1, _) = c.terminal_v(&s, i, t);
        let (v2, _) = c.terminal_v(&s, i + di, t);
        proptest::prop_assert!(v2 < v1);
        let a = c.to_cutoff(&s, i, t).unwrap();
        let b = c.to_cutoff(&s, i + di, t).unwrap();
        proptest::prop_assert!(b.charge_ah <= a.charge_ah + 1e-9);
        proptest::prop_assert!(a.charge_ah.is_finite() && a.energy_wh >= 0.0);
    }
}

#[test]
fn the_example_cell_is_valid_and_answers() {
    let c = example();
    assert!(c.validate().is_ok());
    let r = c.to_cutoff(&EcmState::rested(0.0), 2.0, 290.0).unwrap();
    assert!(
        r.reached_cutoff && r.charge_ah > 2.0 && r.charge_ah < 2.9,
        "{r:?}"
    );
}

#[test]
fn a_cold_cell_reads_its_ocv_on_the_charge_and_its_resistance_on_what_it_can_reach() {
    // 2.0 A·h warm, 1.6 A·h reachable at 273 K; R0 at 273 K rising towards empty,
    // 40 mΩ·(1 + 10·(0.2 − a)) below a = 0.2.
    let mut c = cell();
    c.capacity_ah = [1.6, 2.0, 0.0, 0.0];
    for (r, z) in c.r0_ohm[0].iter_mut().zip(Z) {
        *r = 0.04 * (1.0 + 10.0 * (0.2 - z).max(0.0));
    }
    // 1.44 A·h used at 273 K: z = 1 − 1.44/2.0 = 0.28, the OCV 3.0 + 1.2·0.28 = 3.336 V;
    // a = 1 − 1.44/1.6 = 0.1, R0 = 40 mΩ·2 = 80 mΩ.
    let p = c.at(1.44, 273.0);
    assert!((p.ocv_v - 3.336).abs() < 1e-12, "{}", p.ocv_v);
    assert!((p.r0_ohm - 0.08).abs() < 1e-12, "{}", p.r0_ohm);
    assert!(p.held.is_none());
    // Past the reachable capacity the resistance is held at its empty end, flagged, while
    // the OCV still reads the charge: 1.7 A·h, z = 0.15, 3.18 V; R0 = 40 mΩ·3.
    let p = c.at(1.7, 273.0);
    assert!((p.ocv_v - 3.18).abs() < 1e-12 && (p.r0_ohm - 0.12).abs() < 1e-12);
    assert!(p.held.contains(Held::SOC_LOW));
    // Warm, the two fractions are one: 1.44 A·h is z = a = 0.28.
    let p = c.at(1.44, 298.0);
    assert!((p.ocv_v - 3.336).abs() < 1e-12 && (p.r0_ohm - 0.02).abs() < 1e-12);
    // The cutoff (3.3 V) at 1 A: warm where 3.0 + 1.2·z − 0.02 = 3.3, z = 0.2667, 1.4667 A·h;
    // cold where the rising resistance meets the OCV, before the OCV alone would allow.
    let warm = c.to_cutoff(&EcmState::rested(0.0), 1.0, 298.0).unwrap();
    assert!(
        (warm.charge_ah - 1.466_667).abs() < 1e-4,
        "{}",
        warm.charge_ah
    );
    let cold = c.to_cutoff(&EcmState::rested(0.0), 1.0, 273.0).unwrap();
    // 3.0 + 1.2·(1 − q/2) − 0.04·(1 + 10·(0.2 − (1 − q/1.6))) = 3.3 → q = 1.18/0.85 =
    // 1.3882 A·h (a = 0.132, on the rise); a flat 40 mΩ would give 1.4333 A·h.
    let q = 1.18 / 0.85;
    assert!((cold.charge_ah - q).abs() < 1e-3, "{} {q}", cold.charge_ah);
}
