//! The equivalent-circuit cell on an emulated Cortex-M4F: the instructions one step of
//! the cell takes (its temperature, both branches and the charge over a second, then its
//! terminal voltage, as a drive-cycle replay does a sample), and one answer of the charge
//! and energy to cutoff from full at 2 A (what the estimator will ask), on the core's
//! example cell (three temperatures, two branches, thermal).
//!
//! Instructions: counted as bin/estimate counts them ([`tailless_firmware::clock`]).
#![no_std]
#![no_main]

use core::fmt::Write as _;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::hio;
// The panic handler comes with the C ABI crate.
use tailless_capi as _;
use tailless_core::Real;
use tailless_core::battery::EcmState;
use tailless_core::battery::ecm::example;
use tailless_core::estimator::{Estimator, EstimatorConfig};
use tailless_firmware::clock::{self, now};

fn run() -> Result<bool, core::fmt::Error> {
    let mut out = hio::hstdout().map_err(|_| core::fmt::Error)?;
    let Some(mut p) = cortex_m::Peripherals::take() else {
        return Ok(false);
    };
    clock::start(&mut p.SYST);
    let cell = example();
    if cell.validate().is_err() {
        return Ok(false);
    }
    let per_instruction = clock::ticks_per_instruction();
    const STEPS: u32 = 100;
    let mut state = EcmState::<Real>::rested(1.0);
    let mut v = 0.0;
    let t0 = now();
    for _ in 0..STEPS {
        cell.step(&mut state, 3.0, 290.0, 1.0);
        state.charge_used_ah = 1.0;
        v = cell.terminal_v(&state, 3.0, 290.0).0;
    }
    let step = (now() - t0) as f32 / STEPS as f32 / per_instruction;
    let t0 = now();
    let Ok(r) = cell.to_cutoff(&EcmState::rested(0.0), 2.0, 290.0) else {
        return Ok(false);
    };
    let cutoff = (now() - t0) as f32 / per_instruction;
    let (mean, most, worst_at) = filter_cost(per_instruction);
    writeln!(
        out,
        "# ecm estimator on qemu mps2-an386: update mean {mean:.0}, most {most:.0} instructions (sample {worst_at}) \
         (the table-cell filter, 4S1P of the example cell, 300 samples of a load made by the cell itself)"
    )?;
    writeln!(
        out,
        "# ecm on qemu mps2-an386: one step and voltage {step:.0} instructions (voltage {v:.4} V); \
         charge to cutoff from full at 2 A {cutoff:.0} instructions ({:.4} A·h, {:.3} W·h); \
         {per_instruction:.2} ticks an instruction",
        r.charge_ah, r.energy_wh
    )?;
    Ok(per_instruction > 1.0)
}

/// The table-cell filter's instructions per update (mean, most, and the sample of the
/// most) over 300 seconds of the drive the cell itself makes ([`tailless_tests::table_drive`]).
fn filter_cost(per_instruction: f32) -> (f32, f32, u32) {
    let Some(pack) = tailless_tests::table_pack() else {
        return (f32::NAN, f32::NAN, 0);
    };
    let mut est = Estimator::new(pack, EstimatorConfig::default());
    let (mut sum, mut most, mut worst_at) = (0.0f32, 0.0f32, 0);
    tailless_tests::table_drive(&pack, 0.0, 300, 0.0, |k, m| {
        let t0 = now();
        let _ = est.update(m);
        let n = (now() - t0) as f32 / per_instruction;
        sum += n;
        if n > most {
            most = n;
            worst_at = k;
        }
    });
    (sum / 300.0, most, worst_at)
}

#[exception]
fn SysTick() {
    clock::on_wrap();
}

#[entry]
fn main() -> ! {
    tailless_firmware::exit(run() == Ok(true))
}
