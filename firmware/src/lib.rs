//! What the firmware binaries share: leaving QEMU with an exit code over semihosting.
#![no_std]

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
