//! The Rust side of the C replay (`c/replay.c`): the same samples through the core's
//! estimator, the same lines out.
//!
//!     cargo run -p tailless-capi --example replay -- BUNDLE SAMPLES.csv SERIES PARALLEL
use std::process::ExitCode;
use tailless_capi::{estimator_for, replay_line};
use tailless_core::vehicle::VehicleStore;

fn main() -> ExitCode {
    let a: Vec<String> = std::env::args().collect();
    let [_, bundle, samples, series, parallel] = a.as_slice() else {
        eprintln!("usage: replay BUNDLE SAMPLES.csv SERIES PARALLEL");
        return ExitCode::from(2);
    };
    let (Ok(bytes), Ok(text), Ok(series), Ok(parallel)) = (
        std::fs::read(bundle),
        std::fs::read_to_string(samples),
        series.parse(),
        parallel.parse(),
    ) else {
        eprintln!("cannot read {bundle} or {samples}, or SERIES/PARALLEL are not counts");
        return ExitCode::FAILURE;
    };
    let mut store = Box::new(VehicleStore::new());
    if let Err(e) = store.load(&bytes) {
        eprintln!("{bundle}: {e}");
        return ExitCode::FAILURE;
    }
    let Ok(mut est) = estimator_for(&store, series, parallel) else {
        eprintln!("pack {series}S{parallel}P: out of range");
        return ExitCode::FAILURE;
    };
    for (k, m) in tailless_capi::samples(&text).enumerate() {
        println!("{}", replay_line(k, est.update(&m)));
    }
    ExitCode::SUCCESS
}
