//! The bundle envelope: everything the core consumes travels in one.
//!
//! Layout (all integers little-endian):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic `TLLS` |
//! | 4 | 2 | format version ([`FORMAT_VERSION`]) |
//! | 6 | 2 | payload kind ([`BundleKind::KIND`]) |
//! | 8 | 4 | payload length `n` in bytes |
//! | 12 | n | postcard payload |
//! | 12 + n | 4 | CRC-32 of bytes `0 .. 12 + n` |
//!
//! Decoding borrows from the input and never allocates. Checks run in an order that
//! makes each failure distinct: size, magic, version, length, checksum, kind, payload.

use super::crc::crc32;
use crate::error::BundleError;
use serde::{Deserialize, Serialize};

/// The envelope's first four bytes.
pub const MAGIC: [u8; 4] = *b"TLLS";
/// Bumped whenever any payload type's encoding or meaning changes. 4: a vehicle may end
/// with its cells' tabulated equivalent circuit. 5: that circuit reads its OCV on the
/// charge over the rated capacity and its resistances on the capacity accessible at the
/// temperature (format 4 read both on the latter); the encoding is 4's.
pub const FORMAT_VERSION: u16 = 5;
/// The oldest version still read: 3's payloads are 4's less that trailing circuit, so a
/// format-3 vehicle loads as the Tremblay cell it was; a format-4 circuit with one
/// capacity at every temperature reads alike in 4 and 5, and one whose capacity varies is
/// refused. (Format 2's trimmed CD had no Reynolds-number axis, format 1 no cell
/// dynamics: read as 3 they would be misaligned.)
pub const OLDEST_FORMAT_VERSION: u16 = 3;
/// Bytes of the header: magic, version, kind (with its scalar-width flag), payload length.
pub const HEADER_LEN: usize = 12;
/// Bytes of the trailing CRC-32.
pub const CRC_LEN: usize = 4;

/// Set in the kind field when the payload's scalars are `f64` (the `f64` feature): an
/// f32 core and an f64 core lay payloads out differently, so each refuses the other's.
pub const F64_KIND_FLAG: u16 = 0x8000;

/// This core's scalar-width flag.
const WIDTH_FLAG: u16 = if cfg!(feature = "f64") {
    F64_KIND_FLAG
} else {
    0
};

/// Scalar width in bits for a width flag.
const fn bits(flag: u16) -> u8 {
    if flag == 0 { 32 } else { 64 }
}

/// A type that can travel as a bundle payload, with its kind tag.
pub trait BundleKind {
    /// The kind tag the envelope carries.
    const KIND: u16;
}

/// Encodes `value` into `buf`; returns the number of bytes written.
pub fn encode<T: Serialize + BundleKind>(value: &T, buf: &mut [u8]) -> Result<usize, BundleError> {
    let (header, rest) = buf
        .split_at_mut_checked(HEADER_LEN)
        .ok_or(BundleError::BufferTooSmall)?;
    let payload_room = rest.len().saturating_sub(CRC_LEN);
    let payload = rest
        .get_mut(..payload_room)
        .ok_or(BundleError::BufferTooSmall)?;
    let n = postcard::to_slice(value, payload)
        .map_err(|_| BundleError::BufferTooSmall)?
        .len();
    let len = u32::try_from(n).map_err(|_| BundleError::BufferTooSmall)?;
    let mut h = [0u8; HEADER_LEN];
    h[..4].copy_from_slice(&MAGIC);
    h[4..6].copy_from_slice(&FORMAT_VERSION.to_le_bytes());
    h[6..8].copy_from_slice(&(T::KIND | WIDTH_FLAG).to_le_bytes());
    h[8..12].copy_from_slice(&len.to_le_bytes());
    header.copy_from_slice(&h);
    let total = HEADER_LEN + n;
    let crc = crc32(buf.get(..total).ok_or(BundleError::BufferTooSmall)?);
    buf.get_mut(total..total + CRC_LEN)
        .ok_or(BundleError::BufferTooSmall)?
        .copy_from_slice(&crc.to_le_bytes());
    Ok(total + CRC_LEN)
}

/// The envelope's header fields, read without trusting them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    /// Format version.
    pub version: u16,
    /// Payload kind.
    pub kind: u16,
    /// Payload bytes.
    pub payload_len: usize,
}

/// Checks the envelope and returns its header and payload bytes.
pub fn open(bytes: &[u8]) -> Result<(Header, &[u8]), BundleError> {
    let min = HEADER_LEN + CRC_LEN;
    let truncated = |needed| BundleError::Truncated {
        needed,
        available: bytes.len(),
    };
    if bytes.get(..4).is_some_and(|m| m != MAGIC) {
        return Err(BundleError::BadMagic);
    }
    let header = bytes.get(..HEADER_LEN).ok_or(truncated(min))?;
    let word = |at: usize| -> [u8; 2] {
        [
            header.get(at).copied().unwrap_or(0),
            header.get(at + 1).copied().unwrap_or(0),
        ]
    };
    let version = u16::from_le_bytes(word(4));
    if !(OLDEST_FORMAT_VERSION..=FORMAT_VERSION).contains(&version) {
        return Err(BundleError::UnsupportedVersion {
            found: version,
            oldest: OLDEST_FORMAT_VERSION,
            newest: FORMAT_VERSION,
        });
    }
    let kind = u16::from_le_bytes(word(6));
    let (lo, hi) = (word(8), word(10));
    let payload_len = u32::from_le_bytes([lo[0], lo[1], hi[0], hi[1]]) as usize;
    let total = payload_len.checked_add(min).ok_or(truncated(usize::MAX))?;
    if bytes.len() < total {
        return Err(truncated(total));
    }
    if bytes.len() > total {
        return Err(BundleError::TrailingBytes {
            extra: bytes.len() - total,
        });
    }
    let body_len = HEADER_LEN + payload_len;
    let (body, crc_bytes) = bytes.split_at_checked(body_len).ok_or(truncated(total))?;
    let stored = match crc_bytes {
        [a, b, c, d] => u32::from_le_bytes([*a, *b, *c, *d]),
        _ => return Err(truncated(total)),
    };
    let computed = crc32(body);
    if stored != computed {
        return Err(BundleError::ChecksumMismatch { stored, computed });
    }
    let payload = body.get(HEADER_LEN..).ok_or(truncated(total))?;
    Ok((
        Header {
            version,
            kind,
            payload_len,
        },
        payload,
    ))
}

/// Checks the envelope, the scalar width and the kind; returns the payload bytes.
pub fn payload_of(bytes: &[u8], expected_kind: u16) -> Result<&[u8], BundleError> {
    Ok(versioned_payload_of(bytes, expected_kind)?.1)
}

/// [`payload_of`] with the bundle's format version, for a payload whose layout grew.
pub fn versioned_payload_of(bytes: &[u8], expected_kind: u16) -> Result<(u16, &[u8]), BundleError> {
    let (header, payload) = open(bytes)?;
    let width = header.kind & F64_KIND_FLAG;
    if width != WIDTH_FLAG {
        return Err(BundleError::ScalarWidth {
            found_bits: bits(width),
            expected_bits: bits(WIDTH_FLAG),
        });
    }
    let kind = header.kind & !F64_KIND_FLAG;
    if kind != expected_kind {
        return Err(BundleError::WrongKind {
            found: kind,
            expected: expected_kind,
        });
    }
    Ok((header.version, payload))
}

/// Checks the envelope and decodes its payload as `T`, by value through serde: for
/// small payloads (a cell's parameters). A vehicle, which is mostly tables, is read in
/// place by [`crate::vehicle::VehicleStore::load`].
pub fn decode<'a, T: Deserialize<'a> + BundleKind>(bytes: &'a [u8]) -> Result<T, BundleError> {
    let payload = payload_of(bytes, T::KIND)?;
    match postcard::take_from_bytes::<T>(payload) {
        Ok((value, [])) => Ok(value),
        _ => Err(BundleError::Payload),
    }
}
