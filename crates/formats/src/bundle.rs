//! A bundle's bytes on the host, where the core writes into a slice it is given: the
//! vehicle bundles `tailless tables` and `tailless bundle` write, and the page's second
//! module hands its first.

use serde::Serialize;
use tailless_core::BundleError;
use tailless_core::table::bundle::{BundleKind, encode};

/// The largest bundle written, bytes: a vehicle with the biggest propeller map is tens of KiB.
const MOST_BYTES: usize = 1 << 20;

/// `value` as a bundle (envelope, payload, CRC), in a buffer that grows from 16 KiB up to
/// [`MOST_BYTES`], so a small bundle does not zero a mebibyte first.
pub fn to_vec<T: Serialize + BundleKind>(value: &T) -> Result<Vec<u8>, BundleError> {
    let mut size = 16 * 1024;
    loop {
        let mut buf = vec![0u8; size];
        match encode(value, &mut buf) {
            Ok(n) => {
                buf.truncate(n);
                return Ok(buf);
            }
            Err(BundleError::BufferTooSmall) if size < MOST_BYTES => size *= 2,
            Err(e) => return Err(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use tailless_core::table::bundle::{decode, encode};
    use tailless_core::vehicle::{VehicleSpec, VehicleStore};

    #[test]
    fn the_itu_vehicle_is_the_bytes_the_core_writes_into_a_big_buffer() {
        let bundle = include_bytes!("../../../tables/itu-tailless/bundle.bin");
        let mut store = Box::<VehicleStore>::default();
        // The committed bundle is the f32 core's; the f64 core refuses it by name.
        let Ok(v) = store.load(bundle) else {
            assert!(core::mem::size_of::<tailless_core::Real>() == 8);
            return;
        };
        let spec = VehicleSpec::of(v);
        let got = super::to_vec(&spec).unwrap();
        let mut big = vec![0u8; 1 << 20];
        let n = encode(&spec, &mut big).unwrap();
        assert_eq!(got, &big[..n]);
        assert!(decode::<tailless_core::battery::CellParams>(&got).is_err());
    }
}
