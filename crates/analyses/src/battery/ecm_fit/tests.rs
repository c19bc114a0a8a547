//! The fit recovers a cell it is given the logs of: logs made by the core's own cell
//! (known tables), fitted, and the fitted cell asked what the true one answers.

use super::*;
use std::path::PathBuf;
use tailless_core::battery::EcmState;

fn truth() -> EcmParams<f64> {
    let mut ocv = [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES];
    let mut r0 = ocv;
    let mut r1 = ocv;
    for (j, &z) in SOC_NODES.iter().enumerate() {
        // A Li-ion-like OCV: steep near empty, a plateau, rising to 4.18 V full.
        ocv[0][j] = 3.0 + 0.75 * z + 0.45 * (1.0 - (-z / 0.08).exp()) - 0.02 * (1.0 - z);
        // Resistance doubling towards empty.
        r0[0][j] = 0.03 + 0.03 * (-z / 0.1).exp();
        r1[0][j] = 0.012 + 0.02 * (-z / 0.1).exp();
    }
    let tau = |v: f64| {
        let mut t = [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES];
        t[0] = [v; ECM_SOC_POINTS];
        t
    };
    let mut r2 = [[0.0; ECM_SOC_POINTS]; ECM_TEMPERATURES];
    r2[0] = [0.01; ECM_SOC_POINTS];
    EcmParams {
        cutoff_v: 3.0,
        soc: SOC_NODES,
        soc_points: 12,
        temperature_k: [298.15, 0.0, 0.0, 0.0],
        temperature_points: 1,
        ocv_v: ocv,
        r0_ohm: r0,
        r1_ohm: r1,
        tau1_s: tau(20.0),
        r2_ohm: r2,
        tau2_s: tau(400.0),
        capacity_ah: [2.5; ECM_TEMPERATURES],
        activation_k: 3000.0,
        r0_current_a: 0.0,
        hysteresis_v: 0.0,
        hysteresis_per_ah: 0.0,
        heat_capacity_j_per_k: 0.0,
        thermal_resistance_k_per_w: 0.0,
    }
}

/// A log of the true cell under `load(t)` (A), one row per `dt` s, to its cutoff.
fn log(name: &str, load: impl Fn(f64) -> f64, dt: f64) -> Discharge {
    let p = truth();
    let mut d = Discharge::empty(&PathBuf::from(name), (1, 1));
    let mut s = EcmState::<f64>::rested(0.0);
    let mut t = 0.0;
    let (mut q, mut last_i) = (0.0, 0.0);
    for k in 0..100_000 {
        let i: f64 = if k == 0 { 0.0 } else { load(t) };
        if k > 0 {
            p.step(&mut s, i, 298.15, dt);
            q += 0.5 * (i + last_i) * dt / 3600.0;
            q = s.charge_used_ah.min(q.max(s.charge_used_ah));
        }
        let (v, _) = p.terminal_v(&s, i, 298.15);
        // A measured temperature that moves a little: the log's own, row by row.
        let temp = 298.15 + 0.6 * (k as f64 / 2000.0).min(1.0);
        d.time_s.push(t);
        d.current_a.push(i);
        d.voltage_v.push(v);
        d.temperature_k.push(temp);
        d.capacity_ah.push(s.charge_used_ah);
        last_i = i;
        t += dt;
        if i > 0.0 && v <= 3.0 {
            break;
        }
    }
    let _ = q;
    d
}

#[test]
fn a_fit_recovers_the_cell_its_logs_came_from() {
    let slow = log("slow", |_| 0.125, 60.0);
    let pulses = log(
        "pulses",
        |t| {
            if t % 600.0 < 10.0 {
                6.0
            } else if t % 600.0 < 300.0 {
                1.25
            } else {
                0.0
            }
        },
        1.0,
    );
    let one_c = log("1C", |_| 2.5, 10.0);
    let files = [slow, pulses, one_c];
    let r = fit(
        &files,
        &EcmFitOptions {
            nominal_capacity_ah: Some(2.5),
            cutoff_v: Some(3.0),
            branches: 2,
            max_iterations: 0,
        },
    )
    .unwrap();
    for s in &r.files {
        assert!(s.rms_mv < 6.0, "{}: {} mV rms", s.path, s.rms_mv);
    }
    // What the true cell delivers at 1.5C from full, and the fitted one: within 1.5 %.
    let want = truth()
        .to_cutoff(&EcmState::rested(0.0), 3.75, 298.15)
        .unwrap()
        .charge_ah;
    let got = r
        .params
        .to_cutoff(&EcmState::rested(0.0), 3.75, 298.15)
        .unwrap()
        .charge_ah;
    assert!((got - want).abs() < 0.015 * 2.5, "{got} against {want} A·h");
    // A drive-cycle-like load it never saw.
    let cycle = log(
        "cycle",
        |t| 1.5 + 1.4 * (t / 37.0).sin() + if t % 97.0 < 5.0 { 4.0 } else { 0.0 },
        1.0,
    );
    let s = replay::score(&r.params, &cycle, None, 2.5);
    assert!(s.rms_mv < 10.0, "cycle: {} mV rms", s.rms_mv);
}

#[test]
fn a_gapped_pulse_log_is_resynchronised_from_its_rested_voltage() {
    // The true cell's pulse log with the stretches between its pulse sets cut out: the
    // charge after each gap found again from the rested voltage through the OCV.
    let full = log(
        "gapped",
        |t| {
            let phase = t % 3600.0;
            if (5.0..15.0).contains(&phase) {
                5.0
            } else if (1800.0..3000.0).contains(&phase) {
                0.6
            } else {
                0.0
            }
        },
        1.0,
    );
    let mut d = Discharge::empty(&PathBuf::from("gapped"), (1, 1));
    let mut truth_after = vec![];
    for k in 0..full.len() {
        let phase = full.time_s[k] % 3600.0;
        if phase >= 1800.0 {
            continue;
        }
        if phase == 0.0 && k > 0 {
            d.gaps.push(d.time_s.len());
            truth_after.push(full.capacity_ah[k]);
        }
        d.time_s.push(full.time_s[k]);
        d.current_a.push(full.current_a[k]);
        d.voltage_v.push(full.voltage_v[k]);
        d.temperature_k.push(full.temperature_k[k]);
        d.capacity_ah.push(full.capacity_ah[k]);
    }
    let got = resync(&truth(), &d).unwrap();
    assert_eq!(got.len(), truth_after.len());
    for (g, t) in got.iter().zip(&truth_after) {
        // The 10 min rest before each set leaves the slow branch a few mV: 25 mA·h.
        assert!((g - t).abs() < 0.025, "{g} against {t}");
    }
}
