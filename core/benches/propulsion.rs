//! The propulsion circuit solves a mission step calls: thrust-prescribed (cruise,
//! loiter) and throttle-prescribed (climb, acceleration).
#![allow(clippy::unwrap_used, clippy::expect_used)]
// Compiled with Real = f32 and with Real = f64: each cast is needed in one of the two.
#![allow(clippy::unnecessary_cast)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tailless_core::Real;
use tailless_core::battery::{Cell, CellParams, Pack, presets};
use tailless_core::propulsion::{
    Conditions, Drive, Esc, EscEfficiency, Gearbox, Motor, Powertrain, PropellerMap, Wire,
    esc_resistance_from_rating_ohm,
};

/// The ITU-like drive: 5S4P 8 A·h, 465 Kv, a 12 in map of 17 J × 8 RPM.
fn powertrain() -> Powertrain {
    let j: Vec<Real> = (0..=16).map(|k| k as Real * 0.05).collect();
    let rpm: Vec<Real> = (2..=9).map(|k| k as Real * 1000.0).collect();
    let (mut ct, mut cp) = (vec![], vec![]);
    for &jj in &j {
        for _ in &rpm {
            ct.push(0.11 - 0.12 * jj);
            cp.push(0.045 - 0.02 * jj * jj);
        }
    }
    let map = PropellerMap::new(0.3048, &j, &rpm, &ct, &cp).unwrap();
    let cell = Cell::new(CellParams {
        capacity_ah: 8.0,
        b_per_ah: 3.5294 / 8.0,
        r0_ohm: None,
        c_rating_per_h: 16.0,
        ..presets::generic_li_ion()
    })
    .unwrap();
    let drive = Drive {
        wire: Wire::copper(0.6, 0.00205).unwrap(),
        esc: Esc {
            efficiency: EscEfficiency::Constant(0.95),
            resistance_ohm: esc_resistance_from_rating_ohm(60.0),
            max_current_a: 60.0,
        },
        motor: Motor::first_order(465.0, 0.025, 1.0, 52.0).unwrap(),
        gearbox: Gearbox::DIRECT,
        propeller: map,
    };
    Powertrain::new(Pack::new(cell, 5, 4).unwrap(), drive, 1, 0.5).unwrap()
}

fn solves(c: &mut Criterion) {
    let p = powertrain();
    let cond = Conditions {
        airspeed_m_s: 19.8,
        density_kg_m3: 1.19,
        capacity_used_ah: 10.0,
        temperature_k: 286.0,
    };
    c.bench_function("propulsion thrust-prescribed solve", |b| {
        b.iter(|| p.solve_thrust(black_box(6.5), black_box(&cond)).unwrap())
    });
    c.bench_function("propulsion throttle-prescribed solve", |b| {
        b.iter(|| p.solve_throttle(black_box(0.8), black_box(&cond)).unwrap())
    });
    c.bench_function("propeller speed for thrust", |b| {
        b.iter(|| {
            p.drive
                .propeller
                .speed_for_thrust(black_box(19.8), black_box(6.5), 1.19)
                .unwrap()
        })
    });
}

criterion_group!(benches, solves);
criterion_main!(benches);
