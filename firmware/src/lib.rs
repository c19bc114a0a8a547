//! What the firmware binaries share: leaving QEMU with an exit code over semihosting,
//! measuring a call's stack by painting, and counting instructions on SysTick.
#![no_std]

pub mod clock;

use cortex_m_semihosting::debug;

/// Ends the emulation: success or failure, as the semihosting exit code.
pub fn exit(ok: bool) -> ! {
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

const PATTERN: u32 = 0x5afe_c0de;
/// How far below the caller's frame the stack is painted, bytes.
const PAINT: usize = 256 * 1024;

/// Bytes of stack `f` used below the caller's stack pointer: the stack below is filled
/// with a pattern, `f` called, the deepest word it overwrote found.
#[inline(never)]
pub fn measure(f: impl FnOnce()) -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    // Painting happens below what this frame uses of its own.
    let top = sp - 64;
    let bottom = top - PAINT;
    for a in (bottom..top).step_by(4) {
        // SAFETY: [bottom, top) is free stack below this frame, inside the 4 MiB RAM.
        unsafe { (a as *mut u32).write_volatile(PATTERN) };
    }
    f();
    let lowest = (bottom..top)
        .step_by(4)
        // SAFETY: as above; reading back what was painted.
        .find(|&a| unsafe { (a as *const u32).read_volatile() } != PATTERN)
        .unwrap_or(top);
    sp - lowest
}
