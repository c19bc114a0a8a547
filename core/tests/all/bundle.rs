use proptest::prelude::*;
use tailless_core::BundleError;
use tailless_core::battery::{CellParams, presets};
use tailless_core::table::bundle::{self, FORMAT_VERSION, HEADER_LEN, decode, encode};
use tailless_core::table::crc32;

fn cell_bundle() -> Vec<u8> {
    let mut buf = [0u8; 512];
    let n = encode(&presets::generic_li_ion(), &mut buf).unwrap();
    buf[..n].to_vec()
}

#[test]
fn round_trip() {
    let bytes = cell_bundle();
    assert_eq!(&bytes[..4], b"TLLS");
    assert_eq!(u16::from_le_bytes([bytes[4], bytes[5]]), FORMAT_VERSION);
    let back: CellParams = decode(&bytes).unwrap();
    assert_eq!(back, presets::generic_li_ion());
}

#[test]
fn header_layout_is_fixed() {
    // Snapshot of the envelope layout: magic, version 5, kind 1, payload length, CRC.
    let bytes = cell_bundle();
    let n = bytes.len() - HEADER_LEN - 4;
    // Kind 1, with the high bit set when the scalars are f64.
    let kind_hi = if cfg!(feature = "f64") { 0x80 } else { 0 };
    assert_eq!(&bytes[..8], &[b'T', b'L', b'L', b'S', 5, 0, 1, kind_hi]);
    assert_eq!(
        u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize,
        n
    );
    let crc = u32::from_le_bytes(bytes[bytes.len() - 4..].try_into().unwrap());
    assert_eq!(crc, crc32(&bytes[..bytes.len() - 4]));
}

#[test]
fn distinct_errors_for_each_failure() {
    let good = cell_bundle();
    let mut bad_magic = good.clone();
    bad_magic[0] = b'X';
    assert_eq!(decode::<CellParams>(&bad_magic), Err(BundleError::BadMagic));

    let mut newer = good.clone();
    newer[4] = 6;
    assert_eq!(
        decode::<CellParams>(&newer),
        Err(BundleError::UnsupportedVersion {
            found: 6,
            oldest: 3,
            newest: 5
        })
    );
    // Format 2 vehicles' trimmed CD had no Reynolds-number axis (format 1 no cell
    // dynamics): read as 3 they would be misaligned.
    let mut older = good.clone();
    older[4] = 2;
    assert_eq!(
        decode::<CellParams>(&older),
        Err(BundleError::UnsupportedVersion {
            found: 2,
            oldest: 3,
            newest: 5
        })
    );

    let truncated = &good[..good.len() - 1];
    assert!(matches!(
        decode::<CellParams>(truncated),
        Err(BundleError::Truncated { .. })
    ));
    assert!(matches!(
        decode::<CellParams>(&good[..5]),
        Err(BundleError::Truncated { .. })
    ));
    assert!(matches!(
        decode::<CellParams>(&[]),
        Err(BundleError::Truncated { .. })
    ));

    let mut long = good.clone();
    long.push(0);
    assert_eq!(
        decode::<CellParams>(&long),
        Err(BundleError::TrailingBytes { extra: 1 })
    );

    let mut flipped = good.clone();
    flipped[HEADER_LEN + 3] ^= 0x10;
    assert!(matches!(
        decode::<CellParams>(&flipped),
        Err(BundleError::ChecksumMismatch { .. })
    ));

    // A grid decoded from a cell bundle: the kind tag catches it before postcard would.
    assert_eq!(
        decode::<Tagged>(&good),
        Err(BundleError::WrongKind {
            found: 1,
            expected: 77
        })
    );

    let mut buf = [0u8; 8];
    assert_eq!(
        encode(&presets::generic_li_ion(), &mut buf),
        Err(BundleError::BufferTooSmall)
    );
}

#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Tagged(u8);
impl bundle::BundleKind for Tagged {
    const KIND: u16 = 77;
}

#[test]
fn a_checksummed_payload_that_is_not_its_kind_is_rejected() {
    // Valid envelope, valid CRC, kind 1, but the payload is one byte: not a CellParams.
    let mut buf = [0u8; 64];
    let n = encode(&TaggedAsCell(3), &mut buf).unwrap();
    assert_eq!(decode::<CellParams>(&buf[..n]), Err(BundleError::Payload));
}

#[derive(serde::Serialize)]
struct TaggedAsCell(u8);
impl bundle::BundleKind for TaggedAsCell {
    const KIND: u16 = 1;
}

proptest! {
    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let _ = decode::<CellParams>(&bytes);
    }

    #[test]
    fn any_single_corruption_is_caught(pos in 0usize..10_000, bit in 0u8..8) {
        let mut bytes = cell_bundle();
        let pos = pos % bytes.len();
        bytes[pos] ^= 1 << bit;
        prop_assert!(decode::<CellParams>(&bytes).is_err());
    }
}

#[test]
fn a_bundle_of_the_other_scalar_width_is_refused_by_name() {
    // The same bundle with the width bit flipped (and its CRC made good again): what a
    // core built with the other scalar width would have written.
    let mut bytes = cell_bundle();
    bytes[7] ^= 0x80;
    let n = bytes.len() - 4;
    let crc = crc32(&bytes[..n]);
    bytes[n..].copy_from_slice(&crc.to_le_bytes());
    let (ours, theirs) = if cfg!(feature = "f64") {
        (64, 32)
    } else {
        (32, 64)
    };
    assert_eq!(
        decode::<CellParams>(&bytes),
        Err(BundleError::ScalarWidth {
            found_bits: theirs,
            expected_bits: ours
        })
    );
}
