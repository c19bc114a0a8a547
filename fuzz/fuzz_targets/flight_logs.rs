//! PX4 ULog and ArduPilot DataFlash logs, then the estimator replay's conversion of what
//! they hold: any bytes give a log or an error, never a panic or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tailless_formats::discharge::Discharge;
use tailless_formats::flightlog::{FlightLog, dataflash, ulog};

fuzz_target!(|data: &[u8]| {
    let _ = ulog::read(data, &[]);
    let _ = dataflash::read(data, &[]);
    if let Ok(log) = FlightLog::parse(data) {
        let csv = log.to_discharge_csv(6, 1, 25.0);
        let _ = Discharge::parse(&csv, std::path::Path::new("log.ulg"));
    }
});
