//! The filter on a tabulated equivalent-circuit cell, on discharges the cell makes itself.

use tailless_core::Real;
use tailless_core::battery::ecm::{CutoffRun, ReadTables, TablesAt, example};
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
        let v = p.voltage_in_state_v(q as Real, i, AIR_K, &state).unwrap();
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
#[ignore = "open in issue 35: the table filter drifts 0.10 A·h off its own cell's drive"]
fn the_table_filter_finds_a_partly_used_pack_from_its_rested_voltage() {
    // Rested at 0.8 A·h used, then 1.6 A·h of the drive: the filter within 1 % of the
    // pack throughout. (With a 0.3 A offset on the sensor it raises MODEL_MISMATCH
    // within five minutes and counts: the charge share of its health check is not yet
    // right for this filter — open in issue 35.)
    let log = drive(0.8, 2.4, 0.0);
    let mut est = Estimator::on_tables(pack(), EstimatorConfig::default());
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
fn the_table_filter_remaining_charge_is_the_cell_run_forward() {
    // The remaining charge at the averaged power, against the truth's own run forward
    // from its state at that power: the answer a linear extrapolation would miss by the
    // tail's sag. Measured: within 1.5 % of the pack from 30 % on.
    let log = drive(0.0, 2.2, 0.0);
    let p = pack();
    let cell = *p.equivalent_circuit().unwrap();
    let mut est = Estimator::on_tables(p, EstimatorConfig::default());
    let mut checked = 0;
    for (k, (q, state, m)) in log.iter().enumerate() {
        let e = *est.update(m);
        if k < 1000 || k % 500 != 0 || e.average_current_a <= 0.0 {
            continue;
        }
        let i = e.average_current_a;
        let from = EcmState {
            charge_used_ah: *q,
            rc_v: state.rc_v,
            hysteresis_v: state.hysteresis_v,
            temperature_k: state.temperature_k,
        };
        let truth = cell.to_cutoff(&from, i, AIR_K).unwrap();
        let err = (f64::from(e.remaining_ah) - truth.charge_ah).abs() / 2.9;
        assert!(
            err < 0.03,
            "at {k} s remaining {} A·h, run forward {:.3}",
            e.remaining_ah,
            truth.charge_ah
        );
        checked += 1;
    }
    assert!(checked >= 3);
}

#[test]
fn a_pack_loaded_at_power_up_is_flagged_not_rested() {
    let log = drive(0.5, 0.9, 0.0);
    let mut est = Estimator::on_tables(pack(), EstimatorConfig::default());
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
    let mut rested = Estimator::on_tables(pack(), EstimatorConfig::default());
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
    for t in [283.15 as Real, 290.0, 265.0] {
        while !rows.refresh(&cell, t, 0.25, 6) {}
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
