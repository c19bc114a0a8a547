//! The estimator alone, as an autopilot links it: the C ABI's three calls (load the
//! vehicle bundle, make the estimator, update it) on inputs the compiler cannot see
//! through, and nothing else — no printing, no parsing. Its code size, less the bundle it
//! carries, is the estimator's flash (CI: code_size.py, a ceiling of 59 KiB against a goal of 40 KiB).
#![no_std]
#![no_main]

use core::hint::black_box;
use cortex_m_rt::entry;
use tailless_capi::{
    TAILLESS_ESTIMATOR_SIZE, TAILLESS_VEHICLE_SIZE, TaillessEstimate, TaillessEstimator,
    TaillessMeasurement, TaillessStatus, TaillessVehicle,
};

static mut VEHICLE: TaillessVehicle = TaillessVehicle {
    opaque: [0; TAILLESS_VEHICLE_SIZE],
};
static mut ESTIMATOR: TaillessEstimator = TaillessEstimator {
    opaque: [0; TAILLESS_ESTIMATOR_SIZE],
};

#[entry]
fn main() -> ! {
    let bundle = black_box(tailless_tests::ITU_BUNDLE);
    let (v, e) = (&raw mut VEHICLE, &raw mut ESTIMATOR);
    let m = black_box(TaillessMeasurement::new(1.0, 20.4, 12.0, 286.0));
    let mut out = core::mem::MaybeUninit::<TaillessEstimate>::uninit();
    // SAFETY: the statics are used here only, of the header's sizes.
    let ok = unsafe {
        tailless_capi::tailless_vehicle_load(v, bundle.as_ptr(), bundle.len()) == TaillessStatus::Ok
            && tailless_capi::tailless_estimator_init(e, v, 0, 0) == TaillessStatus::Ok
            && tailless_capi::tailless_estimator_update(e, &m, out.as_mut_ptr())
                == TaillessStatus::Ok
    };
    tailless_firmware::exit(ok)
}
