//! The second module's hot path, natively: a 20 × 15 propeller map from D × P on one
//! thread, and the ITU drive rebuilt on it (handed back as a bundle).
#[cfg(not(target_arch = "wasm32"))]
mod native {
    use criterion::Criterion;
    use std::hint::black_box;
    use tailless_wasm_tools::workshop::{PropellerGeometry, Workshop};

    pub fn bench(c: &mut Criterion) {
        let bundle = include_bytes!("../../../tables/itu-tailless/bundle.bin");
        let Ok(mut w) = Workshop::new(bundle, "itu-tailless") else {
            return;
        };
        let spec = PropellerGeometry {
            diameter_m: 0.3048,
            pitch_m: 0.2032,
            blades: 2,
            style: "apce".into(),
            rpm: "2000..11500:500".into(),
            advance_ratio: "0..0.84:0.06".into(),
            altitude_m: 0.0,
            temperature_offset_k: 0.0,
            rpm_min: None,
            rpm_max: None,
        };
        let mut g = c.benchmark_group("browser");
        g.sample_size(10);
        g.bench_function("propeller map 20x15 from D x P", |b| {
            b.iter(|| w.set_propeller(black_box(&spec)))
        });
        g.finish();
    }
}

#[cfg(not(target_arch = "wasm32"))]
criterion::criterion_group!(benches, native::bench);
#[cfg(not(target_arch = "wasm32"))]
criterion::criterion_main!(benches);

#[cfg(target_arch = "wasm32")]
fn main() {}
