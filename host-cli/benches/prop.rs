//! The propeller solver: one (V, RPM) point of the parametric 12×8, and a full 20 × 15
//! map (20 speeds × 15 airspeeds) in parallel and on one thread, with one section along
//! the blade and with the Clark Y family. The thesis's XROTOR
//! wrapper spawned a process per point.
#![allow(clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tailless_analyses::propeller::map::{self, Solver};
use tailless_design::blade::Air;
use tailless_rotor::bemt::Rotor;
use tailless_rotor::parametric::{Parametric, Regressions, section_for_style};

fn rotor() -> Rotor {
    let prop = Parametric {
        diameter_m: 12.0 * 0.0254,
        pitch_m: 8.0 * 0.0254,
        blades: 2,
        hub_radius_m: 0.9 * 0.0254,
        style: "apce".into(),
        solidity_scale: 1.0,
        material: "plastic".into(),
    };
    let (g, _) = prop.geometry(&Regressions::fit().unwrap()).unwrap();
    Rotor::new(g, section_for_style("apce"))
}

/// The same blade with the Clark Y family along it (the solver's default).
fn rotor_family() -> Rotor {
    let r = rotor();
    tailless_rotor::sections::rotor_for_style(r.geometry, "apce")
        .unwrap()
        .0
}

fn bench(c: &mut Criterion) {
    let r = rotor();
    let air = Air::SEA_LEVEL;
    c.bench_function("prop point 12x8 15 m/s 6000 rpm", |b| {
        b.iter(|| black_box(r.point(black_box(15.0), black_box(6000.0), &air)))
    });
    c.bench_function("prop point 12x8 static 6000 rpm", |b| {
        b.iter(|| black_box(r.point(black_box(0.0), black_box(6000.0), &air)))
    });
    let rpms: Vec<f64> = (0..20).map(|k| 2000.0 + 500.0 * k as f64).collect();
    let speeds: Vec<f64> = (0..15).map(|k| 2.0 * k as f64).collect();
    let grid = tailless_rotor::map::grid(&rpms, Some(&speeds), None, 0.3048);
    c.bench_function("prop map 20x15 parallel", |b| {
        b.iter(|| map::compute(&r, &air, &Solver::Native, black_box(&grid), false).unwrap())
    });
    c.bench_function("prop map 20x15 one thread", |b| {
        b.iter(|| {
            grid.iter()
                .map(|&(v, rpm)| r.point(v, rpm, &air).thrust_n)
                .sum::<f64>()
        })
    });
    let f = rotor_family();
    c.bench_function(
        "prop point 12x8 15 m/s 6000 rpm, family along the blade",
        |b| b.iter(|| black_box(f.point(black_box(15.0), black_box(6000.0), &air))),
    );
    c.bench_function("prop map 20x15 one thread, family along the blade", |b| {
        b.iter(|| {
            grid.iter()
                .map(|&(v, rpm)| f.point(v, rpm, &air).thrust_n)
                .sum::<f64>()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
