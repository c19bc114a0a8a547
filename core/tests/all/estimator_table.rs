//! The filter on a tabulated equivalent-circuit cell, on discharges the cell makes itself.

use tailless_core::Real;
use tailless_core::battery::ecm::{CutoffRun, LnTables, ReadTables, TablesAt, example};
use tailless_core::battery::{Cell, DynamicState, EcmState, Pack, presets};
use tailless_core::estimator::{Estimator, EstimatorConfig, Measurement, flag};

const AIR_K: Real = 290.0;

/// 4S1P of the core's example table cell (2.9 A·h, three temperatures, two branches,
/// thermal).
fn pack() -> Pack {
    let mut p = Pack::new(Cell::new(presets::generic_li_ion()).unwrap(), 4, 1).unwrap();
    p.set_equivalent_circuit(Some(&example())).unwrap();
    p
}

/// A drive made by the cell itself every second from `start_ah` used (rested): 6 A for
/// a minute in every five, 2 A otherwise, a 10 A burst every 50 s, until `to_ah`; each
/// sample's truth (cell charge used, A·h; the cells' state) beside the sensors', the
/// current `offset_a` high.
fn drive(start_ah: f64, to_ah: f64, offset_a: Real) -> Vec<(f64, DynamicState<Real>, Measurement)> {
    let p = pack();
    let mut state = DynamicState::rest();
    let (mut q, mut i_prev) = (start_ah, 0.0 as Real);
    let mut out = vec![];
    for k in 0..100_000u32 {
        let i: Real = match k {
            0 => 0.0,
            _ if k % 50 < 5 => 10.0,
            _ if (k / 60) % 5 == 0 => 6.0,
            _ => 2.0,
        };
        if k > 0 {
            let mean = 0.5 * (i + i_prev);
            p.advance(&mut state, q as Real, mean, AIR_K, 1.0);
            q += f64::from(mean) / 3600.0;
        }
        i_prev = i;
        let Ok(v) = p.voltage_in_state_v(q as Real, i, AIR_K, &state) else {
            break;
        };
        if v <= 4.0 * p.cutoff_v() {
            break;
        }
        out.push((
            q,
            state,
            Measurement::new(f64::from(k), v, i + offset_a, AIR_K),
        ));
        if q >= to_ah {
            break;
        }
    }
    out
}

#[test]
fn the_table_filter_finds_a_partly_used_pack_from_its_rested_voltage() {
    // Rested at 0.8 A·h used, then 1.6 A·h of the drive: the filter within 1 % of the
    // pack throughout after its first ten minutes.
    let log = drive(0.8, 2.4, 0.0);
    let mut est = Estimator::new(pack(), EstimatorConfig::default());
    let mut worst = 0.0f64;
    for (k, (q, _, m)) in log.iter().enumerate() {
        let e = *est.update(m);
        assert!(e.charge_used_ah.is_finite() && e.remaining_ah.is_finite());
        if k > 600 {
            worst = worst.max((e.charge_used_ah - q).abs());
        }
    }
    assert!(
        worst < 0.029,
        "charge used off by {worst:.4} A·h after the first 10 min"
    );
    assert_eq!(est.estimate().flags & flag::MODEL_MISMATCH, 0);
}

#[test]
fn the_table_filter_remaining_charge_is_the_drive_to_its_cutoff() {
    // The drive run on to the cutoff (its 10 A bursts reach it first): the remaining
    // charge against what the drive still took, from 30 % of it on. The forward run
    // checks the cutoff in a burst (the recent peak current, its fast branch charged for
    // the bursts' length); at the mean power alone it was 3.6 % of the pack late, with
    // the fast branch settled in every burst 6.2 % early. Measured: 2.5 % at worst.
    let log = drive(0.0, 10.0, 0.0);
    let total = log.last().unwrap().0;
    assert!(
        total > 2.0 && total < 2.9,
        "the drive took {total:.3} A·h to cutoff"
    );
    let mut est = Estimator::new(pack(), EstimatorConfig::default());
    let mut worst = 0.0f64;
    for (q, _, m) in &log {
        let e = *est.update(m);
        if *q > 0.3 * total && *q < 0.9 * total {
            worst = worst.max((f64::from(e.remaining_ah) - (total - q)).abs() / 2.9);
        }
    }
    assert!(
        worst < 0.03,
        "remaining charge off by {:.1} % of the pack",
        100.0 * worst
    );
}

#[test]
fn a_pack_loaded_at_power_up_is_flagged_not_rested() {
    let log = drive(0.5, 0.9, 0.0);
    let mut est = Estimator::new(pack(), EstimatorConfig::default());
    // The first sample under load (the drive's second), then on.
    let flags: Vec<u16> = log
        .iter()
        .skip(1)
        .map(|(_, _, m)| est.update(m).flags)
        .collect();
    assert_ne!(flags[0] & flag::NOT_RESTED, 0);
    assert_eq!(
        flags.last().unwrap() & flag::NOT_RESTED,
        0,
        "cleared once a tenth is counted"
    );
    let mut rested = Estimator::new(pack(), EstimatorConfig::default());
    assert_eq!(rested.update(&log[0].2).flags & flag::NOT_RESTED, 0);
}

#[test]
fn a_cutoff_run_a_step_at_a_time_is_the_run_at_once_to_the_bit() {
    let cell = example();
    let from = EcmState::rested(0.4);
    let whole = cell.to_cutoff(&from, 3.0, 275.0).unwrap();
    let mut run = CutoffRun::start(&cell, &cell, &from, 3.0, 275.0).unwrap();
    let mut calls = 0;
    let parts = loop {
        calls += 1;
        if let Some(a) = run.advance(&cell, &cell, 1) {
            break a;
        }
        assert!(calls < 1000);
    };
    assert_eq!(parts, whole);
    assert!(calls > 100, "{calls} calls: one step or bisection each");
}

#[test]
fn the_rows_read_at_a_temperature_are_the_tables_there() {
    let cell = example();
    let mut rows = TablesAt::default();
    let ln = LnTables::of(&cell);
    for t in [283.15 as Real, 290.0, 265.0] {
        while !rows.refresh(&cell, &ln, t, 0.25, 6).0 {}
        for q in [0.1, 1.0, 2.0, 2.7] {
            let a = cell.at(q, t);
            let b = rows.read(&cell, q, t);
            // At a table temperature the rows are the tables; between two, the blend in
            // ln is of the rows' ends rather than of the point (within 0.5 %).
            let tol = if t == 283.15 { 1e-6 } else { 5e-3 };
            for (x, y) in [
                (a.ocv_v, b.ocv_v),
                (a.r0_ohm, b.r0_ohm),
                (a.r_ohm[0], b.r_ohm[0]),
                (a.tau_s[1], b.tau_s[1]),
            ] {
                assert!(
                    (x - y).abs() <= tol * x.abs(),
                    "{t} K, {q} A·h: {x} against {y}"
                );
            }
        }
    }
}

#[test]
fn a_constant_current_is_timed_by_its_charge_and_a_varying_load_by_its_energy() {
    // A cycler's 3 A: the time left is the charge over the current (at the averaged
    // power it would be the energy over a power the falling voltage no longer draws,
    // 8–11 % short on the shipped cells' constant-current logs). The same mean with
    // ±0.3 A of sensor noise: the energy over the power.
    for noisy in [false, true] {
        let p = pack();
        let mut est = Estimator::new(p, EstimatorConfig::default());
        let mut state = DynamicState::rest();
        let mut q = 0.0f64;
        let mut e = *est.estimate();
        for k in 0..1800u32 {
            let i: Real = if k == 0 { 0.0 } else { 3.0 };
            if k > 0 {
                p.advance(&mut state, q as Real, i, AIR_K, 1.0);
                q += f64::from(i) / 3600.0;
            }
            let v = p.voltage_in_state_v(q as Real, i, AIR_K, &state).unwrap();
            let noise = if noisy && k > 0 {
                0.3 * if k % 2 == 0 { 1.0 } else { -1.0 }
            } else {
                0.0
            };
            e = *est.update(&Measurement::new(f64::from(k), v, i + noise, AIR_K));
        }
        let by_charge = e.remaining_ah * 3600.0 / e.average_current_a;
        let by_energy = e.remaining_wh * 3600.0 / (e.average_current_a * 4.0 * 3.6);
        let (want, other) = if noisy {
            (by_energy, by_charge)
        } else {
            (by_charge, by_energy)
        };
        assert!(
            (e.remaining_s - want).abs() < 0.05 * want
                && (e.remaining_s - other).abs() > 0.02 * want,
            "noisy {noisy}: {} s against {want} s (the other model {other} s)",
            e.remaining_s
        );
    }
}
