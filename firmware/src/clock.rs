//! Instructions counted on SysTick: QEMU runs with `-icount shift=10` (the runner in
//! .cargo/config.toml), so its virtual clock advances 2¹⁰ ns per instruction executed, and
//! SysTick counts that clock. The ticks per instruction are calibrated on a block of 1000
//! `nop`s; SysTick's wraps (24 bits) are counted by its exception, so a long call is timed
//! as well as a short one: a binary that times declares the handler,
//! `#[exception] fn SysTick() { clock::on_wrap() }` (here it would be linked into every
//! binary, the flash measurements' too).

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;

static WRAPS: AtomicU32 = AtomicU32::new(0);

/// SysTick's exception: one more wrap.
pub fn on_wrap() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// Starts SysTick on the core clock, from its full 24-bit reload, its wraps counted.
pub fn start(syst: &mut SYST) {
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();
}

/// Ticks since [`start`], the wraps counted: SysTick runs down from 2²⁴ − 1.
pub fn now() -> u64 {
    loop {
        let w = WRAPS.load(Ordering::Relaxed);
        let t = SYST::get_current();
        if WRAPS.load(Ordering::Relaxed) == w {
            return u64::from(w) * 0x0100_0000 + u64::from(0x00FF_FFFF - t);
        }
    }
}

/// The ticks of an empty measurement (`now() - now()`), to take off each one.
pub fn empty_ticks() -> u64 {
    let a = now();
    now() - a
}

/// SysTick ticks per instruction: 1000 `nop`s timed, less an empty measurement.
pub fn ticks_per_instruction() -> f32 {
    let empty = empty_ticks();
    let t0 = now();
    thousand_nops();
    (now() - t0).saturating_sub(empty) as f32 / 1000.0
}

#[inline(never)]
fn thousand_nops() {
    // SAFETY: nops: no memory, registers or flags touched.
    unsafe { core::arch::asm!(".rept 1000", "nop", ".endr", options(nomem, nostack)) };
}
