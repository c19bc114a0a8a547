//! The equivalent-circuit cell on an emulated Cortex-M4F: the instructions one step of
//! the cell takes (its temperature, both branches and the charge over a second, then its
//! terminal voltage, as a drive-cycle replay does a sample), and one answer of the charge
//! and energy to cutoff from full at 2 A (what the estimator will ask), on the core's
//! example cell (three temperatures, two branches, thermal).
//!
//! Instructions: as bin/estimate counts them, SysTick under QEMU's `-icount`, calibrated
//! on 1000 `nop`s; the charge to cutoff outlasts SysTick's 24 bits, so its wraps are
//! counted by the SysTick exception.
#![no_std]
#![no_main]

use core::fmt::Write as _;
use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::hio;
// The panic handler comes with the C ABI crate.
use tailless_capi as _;
use tailless_core::Real;
use tailless_core::battery::EcmState;
use tailless_core::battery::ecm::example;

static WRAPS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// Ticks since start, the wraps counted: SysTick runs down from 2²⁴ − 1.
fn now() -> u64 {
    loop {
        let w = WRAPS.load(Ordering::Relaxed);
        let t = SYST::get_current();
        if WRAPS.load(Ordering::Relaxed) == w {
            return u64::from(w) * 0x0100_0000 + u64::from(0x00FF_FFFF - t);
        }
    }
}

#[inline(never)]
fn thousand_nops() {
    // SAFETY: nops: no memory, registers or flags touched.
    unsafe { core::arch::asm!(".rept 1000", "nop", ".endr", options(nomem, nostack)) };
}

fn run() -> Result<bool, core::fmt::Error> {
    let mut out = hio::hstdout().map_err(|_| core::fmt::Error)?;
    let Some(mut p) = cortex_m::Peripherals::take() else {
        return Ok(false);
    };
    p.SYST.set_clock_source(SystClkSource::Core);
    p.SYST.set_reload(0x00FF_FFFF);
    p.SYST.clear_current();
    p.SYST.enable_interrupt();
    p.SYST.enable_counter();
    let cell = example();
    if cell.validate().is_err() {
        return Ok(false);
    }
    let empty = {
        let a = now();
        now() - a
    };
    let t0 = now();
    thousand_nops();
    let per_instruction = (now() - t0).saturating_sub(empty) as f32 / 1000.0;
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
    writeln!(
        out,
        "# ecm on qemu mps2-an386: one step and voltage {step:.0} instructions (voltage {v:.4} V); \
         charge to cutoff from full at 2 A {cutoff:.0} instructions ({:.4} A·h, {:.3} W·h); \
         {per_instruction:.2} ticks an instruction",
        r.charge_ah, r.energy_wh
    )?;
    Ok(per_instruction > 1.0)
}

#[entry]
fn main() -> ! {
    tailless_firmware::exit(run() == Ok(true))
}
