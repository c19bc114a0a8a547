//! The battery fit's and check's hot path: a drive cycle replayed through the dynamic
//! model, and the dynamic fit itself.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use tailless_analyses::battery::fit::{self, DynamicsFit, FitOptions};
use tailless_core::battery::Cell;
use tailless_formats::discharge::Discharge;

fn log(name: &str) -> Discharge {
    Discharge::read(&Path::new("tests/fixtures/battery").join(name)).unwrap()
}

fn bench(c: &mut Criterion) {
    let files = [
        log("pan18650pf_25C_1C_derived.csv"),
        log("pan18650pf_25C_HPPC_derived.csv"),
    ];
    let opts = FitOptions {
        nominal_capacity_ah: Some(2.9),
        dynamics: DynamicsFit::Rc,
        ..FitOptions::default()
    };
    let report = fit::fit(&files, &opts).unwrap();
    let cell = Cell::new(report.params).unwrap();
    let dy = report.dynamics.unwrap();
    let hwfet = log("pan18650pf_25C_HWFETa_derived.csv");
    c.bench_function("replay HWFET through the dynamic model (7604 s)", |b| {
        b.iter(|| fit::predict_dynamic(&cell, &dy, black_box(&hwfet)))
    });
    let mut g = c.benchmark_group("battery fit");
    g.sample_size(10);
    g.bench_function("fit 1C + HPPC with one RC branch", |b| {
        b.iter(|| fit::fit(black_box(&files), &opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
