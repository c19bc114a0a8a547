//! The flight-log readers on real logs (host-cli/tests/fixtures/logs/, provenance in its
//! README): each figure below is from the logs' provenance table, read there by pyulog and
//! ArduPilot's own tools, not by these readers.

use std::path::Path;
use tailless_formats::flightlog::{Autopilot, FlightLog, dataflash, ulog};

const DIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../host-cli/tests/fixtures/logs/"
);

fn bytes(name: &str) -> Vec<u8> {
    std::fs::read(Path::new(DIR).join(name)).expect("fixture")
}

fn range(x: &[f64]) -> (f64, f64) {
    x.iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

#[test]
fn px4_multicopter_battery_status() {
    let log = FlightLog::parse(&bytes("px4_multicopter_esc_status.ulg")).unwrap();
    assert_eq!(log.autopilot, Autopilot::Px4);
    assert_eq!(log.len(), 73);
    assert_eq!(log.cell_count, Some(6));
    let (v0, v1) = range(&log.voltage_v);
    assert!(
        (v0 - 21.75).abs() < 0.01 && (v1 - 22.58).abs() < 0.01,
        "{v0}..{v1}"
    );
    let (i0, i1) = range(&log.current_a);
    assert!(
        (i0 - 26.6).abs() < 0.1 && (i1 - 73.9).abs() < 0.1,
        "{i0}..{i1}"
    );
    // 44 s piece at ~1.9 Hz; the barometer's altitude rides along, no airspeed.
    let span = log.time_s[72] - log.time_s[0];
    assert!((37.0..44.5).contains(&span), "{span}");
    assert!(log.altitude_m.iter().skip(2).all(|a| a.is_finite()));
    assert!(log.airspeed_m_s.iter().all(|a| a.is_nan()));
}

#[test]
fn px4_vtol_first_pack_only() {
    let log = FlightLog::parse(&bytes("px4_vtol_ground_sample.ulg")).unwrap();
    // battery_status[0] is the 6S pack; [1] (12S, ~49.7 V) must not be mixed in.
    let (v0, v1) = range(&log.voltage_v);
    assert!(v0 > 23.33 && v1 < 23.47, "{v0}..{v1}");
    let (i0, i1) = range(&log.current_a);
    assert!(i0 >= 0.0 && i1 <= 1.01, "{i0}..{i1}");
    let span = log.time_s[log.len() - 1] - log.time_s[0];
    assert!((5.0..7.0).contains(&span), "{span}");
    // The airspeed sensor's offset at rest: −3.6…−1.1 m/s.
    let (a0, a1) = range(&log.airspeed_m_s);
    assert!(a0 >= -3.7 && a1 <= -1.0, "{a0}..{a1}");
}

#[test]
fn ulog_fields_with_nesting_and_types() {
    let log = ulog::read(&bytes("px4_multicopter_esc_status.ulg"), &[]).unwrap();
    // esc_status nests esc_report[8]: flattened as esc[k].field.
    let esc = log.topics.get("esc_status").expect("esc_status");
    assert!(
        esc.fields.iter().any(|f| f.starts_with("esc[0].")),
        "{:?}",
        &esc.fields[..8]
    );
    let bat = log.topics.get("battery_status").unwrap();
    let mah = bat.column("discharged_mah").unwrap();
    let (m0, m1) = range(&mah);
    assert!(
        (m0 - 49_921.0).abs() < 2.0 && (m1 - 50_537.0).abs() < 2.0,
        "{m0}..{m1}"
    );
    assert_eq!(log.skipped, 0);
}

#[test]
fn dataflash_cut_mid_message() {
    let b = bytes("ardupilot_copter_first_1MiB.bin");
    let log = FlightLog::parse(&b).unwrap();
    assert_eq!(log.autopilot, Autopilot::ArduPilot);
    assert_eq!(log.len(), 271);
    let (v0, v1) = range(&log.voltage_v);
    assert!(v0 >= 23.48 && v1 <= 24.97 + 1e-3, "{v0}..{v1}");
    let (i0, i1) = range(&log.current_a);
    assert!(i0 >= 0.135 && i1 <= 27.6 + 1e-2, "{i0}..{i1}");
    // 10 Hz from the first BAT; Temp 0 is "no sensor", not 0 °C.
    assert!((log.time_s[270] - 27.0).abs() < 0.2, "{}", log.time_s[270]);
    assert!(log.temperature_c.iter().all(|t| t.is_nan()));
    assert!(log.altitude_m.iter().skip(5).all(|a| a.is_finite()));
    let raw = dataflash::read(&b, &["BAT"]).unwrap();
    let bat = &raw.messages["BAT"];
    for c in ["TimeUS", "Volt", "Curr", "CurrTot", "Temp"] {
        assert!(bat.fields.iter().any(|x| x == c), "{c} in {:?}", bat.fields);
    }
    // CurrTot (mAh) grows with the integral of Curr: the two columns agree to 2 %.
    let t = bat.column("TimeUS").unwrap();
    let i = bat.column("Curr").unwrap();
    let tot = bat.column("CurrTot").unwrap();
    let n = t.len() - 1;
    let integral: f64 = (1..=n)
        .map(|k| 0.5 * (i[k] + i[k - 1]) * (t[k] - t[k - 1]) * 1e-6 / 3.6)
        .sum();
    let logged = tot[n] - tot[0];
    assert!(
        (integral - logged).abs() < 0.02 * logged,
        "{integral} vs {logged}"
    );
}

#[test]
fn every_prefix_and_corruption_is_survived() {
    for name in [
        "px4_multicopter_esc_status.ulg",
        "ardupilot_copter_first_1MiB.bin",
    ] {
        let b = bytes(name);
        let full = FlightLog::parse(&b).map(|l| l.len()).unwrap();
        let mut prev = 0;
        for cut in (0..b.len()).step_by(b.len() / 97) {
            let n = FlightLog::parse(&b[..cut]).map_or(0, |l| l.len());
            assert!(n >= prev && n <= full, "{name} cut at {cut}: {n}");
            prev = n;
        }
        let mut bad = b.clone();
        for k in (17..bad.len()).step_by(997) {
            bad[k] ^= 0x5A;
        }
        let _ = FlightLog::parse(&bad);
    }
    assert!(FlightLog::parse(b"not a log").is_err());
}
