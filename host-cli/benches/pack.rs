//! Packing three regions of the ITU wing (inner, middle, outer; mirrored) with the
//! shipped cell. The thesis's brute-force module took 1.05 s for such a case.
#![allow(clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use tailless_design::definition::Region;
use tailless_design::definition::{Aircraft, PackRegion};
use tailless_design::packing::pack_aircraft;

fn pack_three_regions(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/itu-tailless/aircraft.toml");
    let ac = Aircraft::load(&path).unwrap();
    let mut p = ac.packing.clone().unwrap();
    let region = |name: &str, a: f64, b: f64| PackRegion {
        region: Region {
            name: name.into(),
            section: 0,
            fore_inboard: 0.05,
            fore_outboard: 0.05,
            aft_inboard: 0.6,
            aft_outboard: 0.6,
            span_start: a,
            span_end: b,
        },
        mirror: true,
        min_cells: 0,
        max_cells: None,
    };
    p.regions = vec![
        region("inner", 0.0, 0.3),
        region("middle", 0.3, 0.6),
        region("outer", 0.6, 0.9),
    ];
    p.series_multiple = 1;
    c.bench_function("pack three ITU regions", |b| {
        b.iter(|| pack_aircraft(black_box(&ac), black_box(&p)).unwrap())
    });
    eprintln!(
        "three regions: {} cells",
        pack_aircraft(&ac, &p).unwrap().len()
    );
}

criterion_group!(benches, pack_three_regions);
criterion_main!(benches);
