//! The full ITU tailless mission from the shipped files (`tables/itu-tailless/`): hand
//! launch, climb to 1000 ft, loiter at 65 ft/s until 1.05 × cutoff. The thesis's Python
//! framework took 47 s for one such mission.
#![allow(clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use tailless_core::mission::{NullRecorder, run};
use tailless_formats::{missionfile, vehicle::VehicleFile};

fn mission_itu(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/itu-tailless");
    let v = VehicleFile::load(&dir.join("vehicle.toml")).unwrap();
    let m = missionfile::load(&dir.join("mission.toml")).unwrap();
    c.bench_function("mission_itu", |b| {
        b.iter(|| run(black_box(&v.vehicle), black_box(&m), &mut NullRecorder).unwrap())
    });
}

criterion_group!(benches, mission_itu);
criterion_main!(benches);
