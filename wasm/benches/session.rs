//! The first module's hot paths, natively (the Rust side of what the page calls; the
//! page's own figures, in Chromium, come from wasm/tests/e2e): a propulsion point as the
//! page receives it (JSON) and the ITU mission with its series (the propeller map is the
//! second module's: wasm/tools/benches).
#[cfg(not(target_arch = "wasm32"))]
mod native {
    use criterion::Criterion;
    use std::hint::black_box;
    use tailless_wasm::session::{ITU_BUNDLE, ITU_MISSION_BUNDLE, Session, Where};

    pub fn bench(c: &mut Criterion) {
        let Ok(s) = Session::new(ITU_BUNDLE, "itu-tailless") else {
            return;
        };
        let w = Where {
            altitude_m: 304.8,
            temperature_offset_k: 0.0,
            capacity_used_ah: 2.0,
        };
        c.bench_function("browser point at thrust (JSON)", |b| {
            b.iter(|| s.propulsion(black_box(&w), 19.812, Some(6.5), None))
        });
        c.bench_function("browser ITU mission with series (JSON)", |b| {
            b.iter(|| s.mission(black_box(ITU_MISSION_BUNDLE)))
        });
    }
}

#[cfg(not(target_arch = "wasm32"))]
criterion::criterion_group!(benches, native::bench);
#[cfg(not(target_arch = "wasm32"))]
criterion::criterion_main!(benches);

#[cfg(target_arch = "wasm32")]
fn main() {}
