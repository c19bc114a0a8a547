//! Hot paths of the battery and atmosphere models: what a mission step or an
//! autopilot's endurance estimate calls every cycle.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// Compiled with Real = f32 and with Real = f64: each cast is needed in one of the two.
#![allow(
    clippy::unnecessary_cast,
    clippy::useless_conversion,
    clippy::disallowed_methods
)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tailless_core::Real;
use tailless_core::atmosphere::air;
use tailless_core::battery::{Cell, CellParams, DynamicState, Dynamics, EcmState, presets};
use tailless_core::table::Grid2;

fn lipo() -> Cell {
    // The shipped lipo-enertech-2280 fit (tables/cells/), Peukert on.
    Cell::new(CellParams {
        e0_v: 3.774_12,
        cutoff_v: 3.0,
        capacity_ah: 2.369_143,
        k0_v: 0.020_150_444,
        a_v: 0.478_408_93,
        b_per_ah: 1.420_696_4,
        c_v_per_ah: 0.034_697_767,
        r0_ohm: Some(0.058_251_54),
        c_rating_per_h: 2.0,
        peukert_p: 1.018_732_9,
        ..presets::generic_li_ion()
    })
    .unwrap()
}

fn battery(c: &mut Criterion) {
    let cell = lipo();
    let t = 298.15 as Real;
    c.bench_function("cell voltage", |b| {
        b.iter(|| {
            cell.voltage_v(black_box(1.2), black_box(2.28), black_box(t))
                .unwrap()
        })
    });
    let v = cell.voltage_v(1.2, 2.28, t).unwrap();
    c.bench_function("cell inverse (capacity used from voltage)", |b| {
        b.iter(|| {
            cell.capacity_used_from_voltage(black_box(v), black_box(2.28), black_box(t))
                .unwrap()
        })
    });
    // One step of the dynamic model: the cell's temperature, both dynamic forms advanced
    // over a second, then the terminal voltage with their overpotential at the cell's
    // temperature (what a drive-cycle replay does a sample).
    let dynamics = Dynamics {
        polarization_ohm: 0.01,
        polarization_tau_s: 30.0,
        rc_ohm: [0.027, 0.0],
        rc_tau_s: [50.0, 0.0],
        heat_capacity_j_per_k: 45.0,
        thermal_resistance_k_per_w: 15.0,
    };
    let coeffs = *cell.coefficients();
    let mut state = DynamicState::rest();
    c.bench_function(
        "cell dynamic step (thermal, filter, RC, then voltage)",
        |b| {
            b.iter(|| {
                let i = black_box(2.28 as Real);
                let q = black_box(1.2 as Real);
                let tc =
                    dynamics.advance(&coeffs, &mut state, i, t, black_box(0.3), black_box(1.0));
                let qmax = coeffs.max_capacity_ah(i, tc);
                black_box(dynamics.heat_w(&coeffs, &state, i, tc, q, qmax));
                coeffs.equilibrium_v(q, qmax, tc)
                    - coeffs.resistance_ohm(tc) * i
                    - dynamics.overpotential_v(&state, q, qmax)
            })
        },
    );
    // What an autopilot does a sample: the pack's state stepped by the measured current,
    // then the charge used from the measured voltage in that state.
    let pack = tailless_core::battery::Pack::new(cell, 4, 2)
        .unwrap()
        .with_dynamics(dynamics)
        .unwrap();
    let mut st = DynamicState::rest();
    pack.advance(&mut st, 2.4, 4.56, t, 60.0);
    let vp = pack.voltage_in_state_v(2.4, 4.56, t, &st).unwrap();
    c.bench_function("pack inverse in the cells' dynamic state", |b| {
        b.iter(|| {
            let mut s = st;
            pack.advance(&mut s, black_box(2.4), black_box(4.56), t, black_box(1.0));
            pack.capacity_used_from_voltage_in_state(black_box(vp), black_box(4.56), t, &s)
                .unwrap()
        })
    });
    // The on-board estimator's sample: count, step the cells, one EKF update, the
    // remaining charge to cutoff at the averaged current.
    let mut est = tailless_core::estimator::Estimator::new(pack, Default::default());
    let sample = |t: f64| tailless_core::estimator::Measurement::new(t, vp, 4.56, 298.15);
    est.update(&sample(0.0));
    // From the same primed state each time: a flight's sample, not one past empty.
    c.bench_function("estimator update", |b| {
        b.iter_batched(
            || est.clone(),
            |mut e| *e.update(black_box(&sample(1.0))),
            criterion::BatchSize::SmallInput,
        )
    });
    c.bench_function("cell capacity to cutoff", |b| {
        b.iter(|| {
            cell.capacity_to_cutoff_ah(black_box(2.28), black_box(t))
                .unwrap()
        })
    });
}

fn atmosphere_and_tables(c: &mut Criterion) {
    c.bench_function("atmosphere", |b| {
        b.iter(|| air(black_box(1234.5), black_box(10.0)).unwrap())
    });
    let xs: Vec<Real> = (0..20).map(|i| i as Real * 1.5).collect();
    let ys: Vec<Real> = (0..15).map(|j| 2000.0 + j as Real * 500.0).collect();
    let z: Vec<Real> = xs
        .iter()
        .flat_map(|&x| ys.iter().map(move |&y| y * y * 1e-6 - x * 0.1))
        .collect();
    let g = Grid2::<32, 32>::try_new(&xs, &ys, &z).unwrap();
    c.bench_function("grid2 20x15 bilinear", |b| {
        b.iter(|| g.interpolate(black_box(13.3), black_box(5100.0)).unwrap())
    });
    c.bench_function("grid2 20x15 inverse_y", |b| {
        b.iter(|| g.inverse_y(black_box(13.3), black_box(20.0)).unwrap())
    });
}

fn ecm(c: &mut Criterion) {
    let cell = tailless_core::battery::ecm::example();
    cell.validate().unwrap();
    let mut state = EcmState::<Real>::rested(1.0);
    // One sample of a drive cycle: the cell stepped over a second (temperature, both
    // branches, charge), then its terminal voltage, between table temperatures.
    c.bench_function("ecm cell step and voltage", |b| {
        b.iter(|| {
            cell.step(&mut state, black_box(3.0), black_box(290.0), black_box(1.0));
            state.charge_used_ah = 1.0;
            cell.terminal_v(&state, black_box(3.0), black_box(290.0))
        })
    });
    c.bench_function("ecm charge and energy to cutoff (from full, 2 A)", |b| {
        b.iter(|| {
            cell.to_cutoff(&EcmState::rested(0.0), black_box(2.0), black_box(290.0))
                .unwrap()
        })
    });
    // The table cell's filter: one sample of a drive (its prediction, its correction, one
    // step of its forward run), from a state a minute into the drive.
    let mut pack = tailless_core::battery::Pack::new(
        tailless_core::battery::Cell::new(tailless_core::battery::presets::generic_li_ion())
            .unwrap(),
        4,
        1,
    )
    .unwrap();
    pack.set_equivalent_circuit(Some(&cell)).unwrap();
    let mut est = tailless_core::estimator::Estimator::new(pack, Default::default());
    let sample = |t: f64, i: Real| {
        let v = 4.0 * (3.55 - 0.09 * i);
        tailless_core::estimator::Measurement::new(t, v, i, 290.0)
    };
    for k in 0..60 {
        est.update(&sample(f64::from(k), if k == 0 { 0.0 } else { 3.0 }));
    }
    c.bench_function("estimator update on the table cell", |b| {
        b.iter_batched(
            || est.clone(),
            |mut e| *e.update(black_box(&sample(60.0, 3.0))),
            criterion::BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, battery, ecm, atmosphere_and_tables);
criterion_main!(benches);
