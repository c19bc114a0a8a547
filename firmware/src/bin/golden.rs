//! The golden vectors on an emulated Cortex-M4F: every case printed over semihosting in
//! the format of `tests/golden/core-f32.txt`, after `#` lines that state the FPU's modes.
//! CI diffs the output against the file; the exit code says whether it ran through.
#![no_std]
#![no_main]

use core::fmt::Write as _;
use cortex_m_rt::entry;
use cortex_m_semihosting::hio;

/// FPSCR bits the core's bit-identity rests on: flush-to-zero (FZ, bit 24) and default
/// NaN (DN, bit 25) off, round to nearest (RMode, bits 22–23, = 0) — IEEE 754 as x86_64's
/// SSE and wasm32 compute by default.
const FZ: u32 = 1 << 24;
const DN: u32 = 1 << 25;
const RMODE: u32 = 0b11 << 22;

fn run() -> Result<(), core::fmt::Error> {
    let mut out = hio::hstdout().map_err(|_| core::fmt::Error)?;
    let fpscr = cortex_m::register::fpscr::read().bits();
    writeln!(
        out,
        "# thumbv7em-none-eabihf on qemu mps2-an386; FPSCR {fpscr:08x}: FZ {}, DN {}, RMode {}",
        u32::from(fpscr & FZ != 0),
        u32::from(fpscr & DN != 0),
        (fpscr & RMODE) >> 22
    )?;
    if fpscr & (FZ | DN | RMODE) != 0 {
        writeln!(out, "# FPU not in IEEE mode")?;
        return Err(core::fmt::Error);
    }
    tailless_tests::render(&mut out)
}

#[entry]
fn main() -> ! {
    tailless_firmware::exit(run().is_ok())
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    tailless_firmware::exit(false)
}
