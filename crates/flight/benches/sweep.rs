//! The circuit over many points in one call, the Rust side of the Python package's
//! `Vehicle.circuit_sweep` (python/bench/overhead.py times the same sweep from Python):
//! 10 000 airspeeds at a throttle on the ITU drive, and one point alone.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tailless_core::Real;
use tailless_core::atmosphere;
use tailless_core::math::Scalar;
use tailless_core::vehicle::VehicleStore;
use tailless_flight::sweep::{Held, Shared, circuit};

fn bench(c: &mut Criterion) {
    let mut store = Box::<VehicleStore>::default();
    let Ok(v) = store.load(tailless_tests::ITU_BUNDLE) else {
        return;
    };
    let Ok(air) = atmosphere::air(Real::of(304.8), 0.0) else {
        return;
    };
    let at = Shared {
        density_kg_m3: air.density_kg_m3,
        temperature_k: air.temperature_k,
        capacity_used_ah: 2.0,
    };
    // The Python benchmark's points: numpy.linspace(12, 28, 10_000) at a throttle of 0.8.
    let n = 10_000;
    let speeds: Vec<f64> = (0..n)
        .map(|k| 12.0 + 16.0 * k as f64 / (n - 1) as f64)
        .collect();
    let throttles = vec![0.8; n];
    c.bench_function("circuit sweep, 10 000 points at a throttle", |b| {
        b.iter(|| {
            circuit(
                v,
                black_box(&speeds),
                black_box(&throttles),
                Held::Throttle,
                at,
            )
        })
    });
    c.bench_function("circuit sweep, 1 point at a throttle", |b| {
        b.iter(|| {
            circuit(
                v,
                black_box(&speeds[..1]),
                black_box(&[0.8]),
                Held::Throttle,
                at,
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
