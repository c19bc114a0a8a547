//! Stack used by each public entry point of the core on a Cortex-M4F, measured by
//! painting: fill the stack below the caller's frame with a pattern, call the entry point,
//! find the deepest word it overwrote. Prints `# stack NAME BYTES BUDGET` lines and exits
//! with failure when an enforced budget is exceeded.
#![no_std]
#![no_main]

use core::fmt::Write as _;
use core::hint::black_box;
use cortex_m_rt::entry;
use cortex_m_semihosting::hio;
use tailless_core::battery::DynamicState;
use tailless_core::estimator::flight::FlightPower;
use tailless_core::estimator::{Estimator, EstimatorConfig, Measurement};
use tailless_core::mission::{Mission, MissionRun, NullRecorder};
use tailless_core::propulsion::Conditions;
use tailless_core::vehicle::{Vehicle, VehicleSpec, VehicleStore};

use tailless_firmware::measure;

/// (entry point, the budget it must meet in bytes, the ceiling CI enforces): every
/// entry point now meets its budget, so the two are the same.
const BUDGETS: [(&str, usize, usize); 8] = [
    ("bundle_decode", 4096, 4096),
    ("circuit_solve", 2048, 2048),
    ("mission_step", 4096, 4096),
    ("mission_run", 4096, 4096),
    // The estimator's state and one update's stack within 8 KiB of RAM (issue 15).
    ("estimator_update", 4096, 4096),
    // The same vehicle on cells flying their tabulated equivalent circuit.
    ("bundle_decode_table_cell", 4096, 4096),
    ("mission_run_table_cell", 4096, 4096),
    // Its estimator, filtering on the tables: the worst of a minute's updates (the rows
    // read, the forward run started and stepped).
    ("estimator_update_table_cell", 4096, 4096),
];

/// The stack of one whole mission's run on `vehicle`.
fn mission_run_used(vehicle: &Vehicle, mission: &Mission) -> usize {
    measure(|| {
        black_box(tailless_core::mission::run(
            vehicle,
            mission,
            &mut NullRecorder,
        ))
        .ok();
    })
}

fn run() -> Result<bool, core::fmt::Error> {
    let mut out = hio::hstdout().map_err(|_| core::fmt::Error)?;
    let bytes = tailless_tests::ITU_BUNDLE;
    // The store lives in this frame, above the measured stack, as a static would.
    let mut store = VehicleStore::new();
    let decode_used = measure(|| {
        black_box(store.load(black_box(bytes)).is_ok());
    });
    let Some(vehicle) = store.vehicle() else {
        writeln!(out, "# the ITU bundle does not load")?;
        return Ok(false);
    };
    let cond = Conditions {
        airspeed_m_s: 19.812,
        density_kg_m3: 1.19,
        capacity_used_ah: 2.0,
        temperature_k: 288.15,
        cell_state: DynamicState::rest(),
    };
    let circuit_used = measure(|| {
        black_box(vehicle.powertrain().solve_thrust(black_box(4.0), &cond)).ok();
    });
    let Some(mission) = tailless_tests::itu_mission() else {
        return Ok(false);
    };
    let mut flight = MissionRun::new(vehicle, &mission);
    // The deepest single step of the whole mission, one `advance(1)` at a time.
    let mut step_used = 0;
    for _ in 0..100_000 {
        let mut done = false;
        step_used = step_used.max(measure(|| {
            done = !matches!(
                flight.advance(&mut NullRecorder, 1),
                Ok(tailless_core::mission::Progress::Running)
            );
        }));
        if done {
            break;
        }
    }
    let run_used = mission_run_used(vehicle, &mission);
    // The ITU pack's estimator, caller-owned in this frame; one sample taken, then one
    // measured (its first update is the start from the voltage, the cheaper path).
    let mut est = Estimator::new(*vehicle.powertrain().pack(), EstimatorConfig::default());
    // With the vehicle's needs, as the C ABI makes it: the loiter and cruise answers too.
    if let Ok(p) = FlightPower::of(vehicle, vehicle.mass_kg()) {
        est.set_flight_power(p);
    }
    let sample = |t: f64| Measurement::new(t, 20.4, 12.0, 286.0);
    est.update(&sample(0.0));
    let estimator_used = measure(|| {
        black_box(est.update(black_box(&sample(1.0))));
    });
    // The table cell's vehicle into the same storage.
    let table_decode_used = measure(|| {
        black_box(
            store
                .load(black_box(tailless_tests::ITU_MOLICEL_BUNDLE))
                .is_ok(),
        );
    });
    let Some(vehicle) = store.vehicle() else {
        writeln!(out, "# the ITU Molicel bundle does not load")?;
        return Ok(false);
    };
    let table_run_used = mission_run_used(vehicle, &mission);
    let mut est = Estimator::new(*vehicle.powertrain().pack(), EstimatorConfig::default());
    if let Ok(p) = FlightPower::of(vehicle, vehicle.mass_kg()) {
        est.set_flight_power(p);
    }
    est.update(&sample(0.0));
    let mut table_estimator_used = 0;
    for k in 1..60 {
        table_estimator_used = table_estimator_used.max(measure(|| {
            black_box(est.update(black_box(&sample(f64::from(k)))));
        }));
    }
    let mut ok = true;
    for ((name, budget, ceiling), used) in BUDGETS.iter().zip([
        decode_used,
        circuit_used,
        step_used,
        run_used,
        estimator_used,
        table_decode_used,
        table_run_used,
        table_estimator_used,
    ]) {
        let verdict = if used > *ceiling {
            "FAIL: above the ceiling"
        } else if used > *budget {
            "over budget, under the ceiling"
        } else {
            "within budget"
        };
        writeln!(
            out,
            "# stack {name} {used} bytes: budget {budget}, ceiling {ceiling}: {verdict}"
        )?;
        ok &= used <= *ceiling;
    }
    // The public state types a caller holds, on this target.
    use core::mem::size_of;
    use tailless_core::{aero, battery, mission, propulsion, vehicle};
    for (name, bytes) in [
        ("VehicleStore", size_of::<VehicleStore>()),
        // The ITU map is 32 advance ratios × 21 speeds: a store of just that size.
        (
            "VehicleStoreOf<32, 21>",
            size_of::<vehicle::VehicleStoreOf<32, 21>>(),
        ),
        ("Vehicle", size_of::<vehicle::Vehicle>()),
        ("VehicleSpec", size_of::<VehicleSpec>()),
        ("Powertrain", size_of::<propulsion::Powertrain>()),
        ("PropellerMap", size_of::<propulsion::PropellerMap>()),
        ("Aerodynamics", size_of::<aero::Aerodynamics>()),
        ("Pack", size_of::<battery::Pack>()),
        ("Cell", size_of::<battery::Cell>()),
        ("Mission", size_of::<mission::Mission>()),
        ("MissionRun", size_of::<MissionRun>()),
        ("Summary", size_of::<mission::Summary>()),
        ("CircuitState", size_of::<propulsion::CircuitState>()),
        ("Estimator", size_of::<Estimator>()),
        // Every `?` copies its error through memory: their sizes weigh in the flash.
        ("FlightError", size_of::<tailless_core::FlightError>()),
        (
            "PropulsionError",
            size_of::<tailless_core::PropulsionError>(),
        ),
        ("BatteryError", size_of::<tailless_core::BatteryError>()),
        ("LoadError", size_of::<tailless_core::LoadError>()),
        ("TableError", size_of::<tailless_core::TableError>()),
    ] {
        writeln!(out, "# size {name} {bytes} B")?;
    }
    Ok(ok)
}

#[entry]
fn main() -> ! {
    tailless_firmware::exit(run() == Ok(true))
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    tailless_firmware::exit(false)
}
