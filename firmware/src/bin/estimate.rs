//! The on-board estimator as an autopilot runs it, on an emulated Cortex-M4F: the ITU
//! bundle from flash, the estimator made and fed through the C ABI (the calls a C
//! autopilot makes), 300 samples of a real ArduPilot log (firmware/data/, the first 30 s
//! of a 6S quadcopter flight) replayed, each estimate printed as the host replays print
//! it (CI diffs them bit for bit), and the instructions each update takes.
//!
//! Instructions: counted on SysTick under QEMU's `-icount` ([`tailless_firmware::clock`]).
#![no_std]
#![no_main]

use core::fmt::Write as _;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::hio;
use tailless_capi::{
    TAILLESS_ESTIMATOR_SIZE, TAILLESS_VEHICLE_SIZE, TaillessEstimate, TaillessEstimator,
    TaillessMeasurement, TaillessStatus, TaillessVehicle, replay_line,
};
use tailless_core::estimator::Estimate;
use tailless_firmware::clock::{self, now};

const SAMPLES: &str = include_str!("../../data/ardupilot_copter_bat.csv");
/// The log's samples replayed: a few hundred, as a demo's output should be read.
const REPLAYED: usize = 300;

// The caller-owned state, static as on an autopilot: the vehicle's tables are needed only
// while the estimator is made; the estimator is what stays.
static mut VEHICLE: TaillessVehicle = TaillessVehicle {
    opaque: [0; TAILLESS_VEHICLE_SIZE],
};
static mut ESTIMATOR: TaillessEstimator = TaillessEstimator {
    opaque: [0; TAILLESS_ESTIMATOR_SIZE],
};

fn run() -> Result<bool, core::fmt::Error> {
    let mut out = hio::hstdout().map_err(|_| core::fmt::Error)?;
    let Some(mut p) = cortex_m::Peripherals::take() else {
        return Ok(false);
    };
    clock::start(&mut p.SYST);

    let (vehicle, estimator) = (&raw mut VEHICLE, &raw mut ESTIMATOR);
    let bundle = tailless_tests::ITU_BUNDLE;
    // The two start-up calls, each's stack measured by painting (the state is static).
    let (mut status, mut init_status) = (TaillessStatus::Ok, TaillessStatus::Ok);
    // SAFETY: the statics are this program's only use of them, of the header's sizes.
    let load_stack = tailless_firmware::measure(|| {
        status =
            unsafe { tailless_capi::tailless_vehicle_load(vehicle, bundle.as_ptr(), bundle.len()) };
    });
    // SAFETY: as above; the vehicle was loaded (or the status says why not).
    let init_stack = tailless_firmware::measure(|| {
        init_status = unsafe { tailless_capi::tailless_estimator_init(estimator, vehicle, 6, 1) };
    });
    if status == TaillessStatus::Ok {
        status = init_status;
    }
    writeln!(
        out,
        "# thumbv7em-none-eabihf on qemu mps2-an386: the ITU bundle ({} B), its cell as 6S1P, \
         {REPLAYED} samples of an ArduPilot log through the C ABI; status {}",
        bundle.len(),
        status as i32
    )?;
    if status != TaillessStatus::Ok {
        return Ok(false);
    }
    writeln!(
        out,
        "# stack: tailless_vehicle_load {load_stack} B, tailless_estimator_init {init_stack} B"
    )?;
    let per_instruction = clock::ticks_per_instruction();
    let empty = clock::empty_ticks();

    let mut total: u64 = 0;
    let (mut most, mut n) = (0u64, 0u32);
    let mut e = TaillessEstimate {
        time_s: 0.0,
        charge_used_ah: 0.0,
        charge_used_sigma_ah: 0.0,
        state_of_charge: 0.0,
        state_of_charge_sigma: 0.0,
        resistance_scale: 0.0,
        capacity_scale: 0.0,
        remaining_ah: 0.0,
        remaining_s: 0.0,
        remaining_sigma_s: 0.0,
        remaining_wh: 0.0,
        loiter_speed_m_s: 0.0,
        loiter_power_w: 0.0,
        loiter_remaining_s: 0.0,
        loiter_remaining_sigma_s: 0.0,
        cruise_speed_m_s: 0.0,
        cruise_power_w: 0.0,
        cruise_remaining_s: 0.0,
        cruise_remaining_sigma_s: 0.0,
        power_scale: 0.0,
        range_m: 0.0,
        range_sigma_m: 0.0,
        return_margin_wh: 0.0,
        return_margin_sigma_wh: 0.0,
        average_current_a: 0.0,
        current_offset_a: 0.0,
        current_offset_sigma_a: 0.0,
        innovation_ratio: 0.0,
        flags: 0,
    };
    for (k, m) in tailless_capi::samples(SAMPLES).take(REPLAYED).enumerate() {
        let c = TaillessMeasurement::new(
            m.time_s,
            m.pack_voltage_v,
            m.pack_current_a,
            m.temperature_k,
        );
        let t = now();
        // SAFETY: the estimator was made above; `c` and `e` live for the call.
        let s = unsafe { tailless_capi::tailless_estimator_update(estimator, &c, &mut e) };
        let spent = (now() - t).saturating_sub(empty);
        if s != TaillessStatus::Ok {
            return Ok(false);
        }
        // The first sample starts the filter from the voltage: not an update's cost.
        if k > 0 {
            total += spent;
            most = most.max(spent);
            n += 1;
        }
        writeln!(out, "{}", replay_line(k, &core_estimate(&e)))?;
    }
    let mean = total as f32 / n.max(1) as f32 / per_instruction;
    writeln!(
        out,
        "# instructions per update: mean {:.0}, most {:.0}, over {n} updates \
         (SysTick under -icount: {per_instruction:.2} ticks an instruction, from 1000 nops)",
        mean,
        most as f32 / per_instruction
    )?;
    Ok(per_instruction > 1.0)
}

/// The C estimate back in the core's type, for the shared line format.
fn core_estimate(e: &TaillessEstimate) -> Estimate {
    Estimate {
        time_s: e.time_s,
        charge_used_ah: e.charge_used_ah,
        charge_used_sigma_ah: e.charge_used_sigma_ah,
        state_of_charge: e.state_of_charge,
        state_of_charge_sigma: e.state_of_charge_sigma,
        resistance_scale: e.resistance_scale,
        capacity_scale: e.capacity_scale,
        remaining_ah: e.remaining_ah,
        remaining_s: e.remaining_s,
        remaining_sigma_s: e.remaining_sigma_s,
        remaining_wh: e.remaining_wh,
        loiter_speed_m_s: e.loiter_speed_m_s,
        loiter_power_w: e.loiter_power_w,
        loiter_remaining_s: e.loiter_remaining_s,
        loiter_remaining_sigma_s: e.loiter_remaining_sigma_s,
        cruise_speed_m_s: e.cruise_speed_m_s,
        cruise_power_w: e.cruise_power_w,
        cruise_remaining_s: e.cruise_remaining_s,
        cruise_remaining_sigma_s: e.cruise_remaining_sigma_s,
        power_scale: e.power_scale,
        range_m: e.range_m,
        range_sigma_m: e.range_sigma_m,
        return_margin_wh: e.return_margin_wh,
        return_margin_sigma_wh: e.return_margin_sigma_wh,
        average_current_a: e.average_current_a,
        current_offset_a: e.current_offset_a,
        current_offset_sigma_a: e.current_offset_sigma_a,
        innovation_ratio: e.innovation_ratio,
        flags: e.flags,
    }
}

#[exception]
fn SysTick() {
    clock::on_wrap();
}

#[entry]
fn main() -> ! {
    tailless_firmware::exit(run() == Ok(true))
}

// The panic handler is the C ABI staticlib's (tailless-capi's `panic-handler` feature),
// as an autopilot linking the staticlib gets it; the core has no reachable panic.
