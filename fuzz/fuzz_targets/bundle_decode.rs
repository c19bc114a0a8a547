//! Bundle decoding must reject bad input with an error and never panic. Half the inputs
//! are taken as whole bundles (exercising the envelope checks); the other half are
//! wrapped in a valid envelope first, so the fuzzer reaches the payload decoders behind
//! the checksum.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tailless_core::battery::{Cell, CellParams};
use tailless_core::mission::MissionSpec;
use tailless_core::table::bundle::{self, BundleKind, FORMAT_VERSION, MAGIC, decode, encode};
use tailless_core::table::read::Reader;
use tailless_core::table::{Grid2, crc32};
use tailless_core::vehicle::{Vehicle, VehicleSpec, VehicleStore};

/// A table read on its own, behind no envelope: the reader's first line of defence.
const MAP_KIND: u16 = 0xF0;

fn wrap(kind: u16, payload: &[u8]) -> Vec<u8> {
    let mut v = Vec::with_capacity(payload.len() + 16);
    v.extend_from_slice(&MAGIC);
    v.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    v.extend_from_slice(&kind.to_le_bytes());
    v.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    v.extend_from_slice(payload);
    let crc = crc32(&v);
    v.extend_from_slice(&crc.to_le_bytes());
    v
}

fn exercise(bytes: &[u8]) {
    let _ = bundle::open(bytes);
    if let Ok(params) = decode::<CellParams>(bytes) {
        // Decoding checks the envelope and encoding; construction checks the ranges.
        if let Ok(cell) = Cell::new(params) {
            let _ = cell.voltage_v(0.0, 1.0, 298.15);
            let _ = cell.capacity_used_from_voltage(3.7, 1.0, 298.15);
        }
        let mut a = [0u8; 1024];
        let n = encode(&params, &mut a).expect("a decoded cell re-encodes");
        let again: CellParams = decode(&a[..n]).expect("a re-encoded cell decodes");
        let mut b = [0u8; 1024];
        let m = encode(&again, &mut b).expect("re-encodes");
        assert_eq!(&a[..n], &b[..m]);
    }
    if let Ok(spec) = decode::<MissionSpec>(bytes) {
        // A mission bundle (the page's second module hands the first one these): the
        // core's checks on it, and what passes re-encodes to the same bytes.
        if let Ok(m) = spec.build() {
            let mut a = [0u8; 4096];
            let n = encode(&MissionSpec::of(&m), &mut a).expect("a built mission re-encodes");
            let again = decode::<MissionSpec>(&a[..n]).expect("a re-encoded mission decodes");
            assert!(again.build().is_ok_and(|b| b == m));
        }
    }
    let mut store = VehicleStore::new();
    match store.load(bytes) {
        // What loads passed every constructor's checks: rebuilding it must agree.
        Ok(v) => assert!(Vehicle::new(v.parts()).is_ok()),
        Err(_) => assert!(store.vehicle().is_none()),
    }
    if let Ok(payload) = bundle::payload_of(bytes, MAP_KIND) {
        let mut map =
            Grid2::<16, 16>::try_new(&[0.0, 1.0], &[0.0, 1.0], &[0.0; 4]).expect("a 2 × 2 grid");
        let mut r = Reader::new(payload);
        if map.read_into(&mut r, "map").is_ok() {
            let (x, y) = (map.x_axis().min(), map.y_axis().max());
            let _ = map.interpolate(x, y);
            let _ = map.inverse_y(x, 0.0);
        }
    }
}

fuzz_target!(|data: &[u8]| {
    match data.split_first() {
        Some((&tag, rest)) if tag & 1 == 1 => {
            let kind = match (tag >> 1) % 4 {
                0 => CellParams::KIND,
                1 => MAP_KIND,
                2 => MissionSpec::KIND,
                _ => VehicleSpec::KIND,
            };
            exercise(&wrap(kind, rest));
        }
        _ => exercise(data),
    }
});
