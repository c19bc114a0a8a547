//! The estimator as an autopilot calls it, on the host: one `tailless_estimator_update`
//! through the C ABI with the ITU vehicle's needs (loiter and cruise answers, alternating),
//! from the same primed state each time; and making the estimator (the vehicle's needs
//! computed from its tables).
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tailless_capi::*;
use tailless_core::vehicle::VehicleStore;

const ITU: &[u8] = include_bytes!("../../../tables/itu-tailless/bundle.bin");

fn update(c: &mut Criterion) {
    let mut store = Box::new(VehicleStore::new());
    store.load(ITU).expect("the ITU bundle");
    let mut est = estimator_for(&store, 0, 0).expect("the ITU pack");
    let sample = |t: f64| measurement(&TaillessMeasurement::new(t, 20.4, 12.0, 286.0));
    est.update(&sample(0.0));
    est.update(&sample(1.0));
    c.bench_function("estimator update with the vehicle's needs", |b| {
        b.iter_batched(
            || est.clone(),
            |mut e| *e.update(black_box(&sample(2.0))),
            BatchSize::SmallInput,
        )
    });
    c.bench_function("estimator made from a loaded vehicle", |b| {
        b.iter(|| estimator_for(black_box(&store), 0, 0).is_ok())
    });
}

criterion_group!(benches, update);
criterion_main!(benches);
