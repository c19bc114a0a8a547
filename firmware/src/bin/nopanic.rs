//! Proof at link time that the core cannot panic on the paths firmware uses: bundle
//! loading, a circuit solve in each direction and a whole mission. The panic handler
//! calls a function that exists nowhere, so if any panic stays reachable after
//! optimisation the link fails. No formatting here (core::fmt has panics of its own).
//!
//! `--features deliberate-panic` adds one reachable panic, to show the check bites.
#![no_std]
#![no_main]

use core::hint::black_box;
use cortex_m_rt::entry;
use tailless_core::battery::DynamicState;
use tailless_core::mission::{NullRecorder, run};
use tailless_core::propulsion::Conditions;
use tailless_core::vehicle::VehicleStore;

fn fly() -> bool {
    let mut store = VehicleStore::new();
    // Through black_box: the bytes are the ITU bundle's, but the code measured must be the
    // decoder of any bundle, not one the optimiser folded around these bytes (a bundle one
    // byte longer moved .text by 2.8 KB when it could see them).
    let Ok(v) = store.load(black_box(tailless_tests::ITU_BUNDLE)) else {
        return false;
    };
    let c = Conditions {
        airspeed_m_s: black_box(19.812),
        density_kg_m3: 1.19,
        capacity_used_ah: black_box(2.0),
        temperature_k: 288.15,
        cell_state: DynamicState::rest(),
    };
    let thrust = v.powertrain().solve_thrust(black_box(4.0), &c);
    let throttle = v.powertrain().solve_throttle(black_box(0.7), &c);
    let Some(m) = tailless_tests::itu_mission() else {
        return false;
    };
    let summary = run(v, &m, &mut NullRecorder);
    #[cfg(feature = "deliberate-panic")]
    {
        let table = [1u8, 2, 3];
        black_box(table[black_box(7usize)]);
    }
    thrust.is_ok() && throttle.is_ok() && summary.is_ok_and(|s| s.total_time_s > 16_000.0)
}

#[entry]
fn main() -> ! {
    tailless_firmware::exit(fly())
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    unsafe extern "C" {
        /// Defined nowhere: referencing it makes any reachable panic a link error.
        fn tailless_core_has_a_reachable_panic() -> !;
    }
    // SAFETY: never called — the link fails first if this is reachable.
    unsafe { tailless_core_has_a_reachable_panic() }
}
