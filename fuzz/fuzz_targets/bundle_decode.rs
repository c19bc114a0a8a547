//! Bundle decoding must reject bad input with an error and never panic. Half the inputs
//! are taken as whole bundles (exercising the envelope checks); the other half are
//! wrapped in a valid envelope first, so the fuzzer reaches the payload decoders behind
//! the checksum.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tailless_core::battery::{Cell, CellParams};
use tailless_core::table::bundle::{self, BundleKind, FORMAT_VERSION, MAGIC, decode, encode};
use tailless_core::table::{Grid2, crc32};
use tailless_core::vehicle::VehicleSpec;

#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Map(Grid2<16, 16>);
impl BundleKind for Map {
    const KIND: u16 = 0xF0;
}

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
    if let Ok(spec) = decode::<VehicleSpec>(bytes) {
        // Decoding checks the encoding; building re-validates every part.
        let _ = spec.build();
    }
    if let Ok(map) = decode::<Map>(bytes) {
        let (x, y) = (map.0.x_axis().min(), map.0.y_axis().max());
        let _ = map.0.interpolate(x, y);
        let _ = map.0.inverse_y(x, 0.0);
    }
}

fuzz_target!(|data: &[u8]| {
    match data.split_first() {
        Some((&tag, rest)) if tag & 1 == 1 => {
            let kind = match (tag >> 1) % 3 {
                0 => CellParams::KIND,
                1 => Map::KIND,
                _ => VehicleSpec::KIND,
            };
            exercise(&wrap(kind, rest));
        }
        _ => exercise(data),
    }
});
