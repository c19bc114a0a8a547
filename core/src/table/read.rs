//! Reads a bundle payload in postcard's wire format straight into storage the caller
//! owns. Serde's derives build every value on the stack and move it into place, which
//! for an 11 KB vehicle of tables is several copies deep; here a table's points are
//! pushed into the place they live. Each small part (a cell's parameters, a motor) is
//! read by a `read` beside its type, field by field in the order the type declares them.
//!
//! The format is postcard's (v1): floats as little-endian bytes, lengths, enum tags and
//! integers wider than a byte as LEB128 varints, `Option` as a 0/1 byte, structs as their
//! fields in order. What the host encodes with serde, this reads back; a round-trip test
//! for every payload keeps the two in step.

use crate::Real;
use crate::error::{BundleError, LoadError, TableError};
use heapless::Vec;

/// The payload does not decode: too short, a bad tag, a varint too long. Zero-sized, so
/// every read returns its value in registers, where a `BundleError` would be copied
/// through memory at each of the decoder's two hundred reads. Becomes
/// [`BundleError::Payload`] at the first `?` into a bundle or load error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Malformed;

impl From<Malformed> for BundleError {
    #[cold]
    fn from(_: Malformed) -> Self {
        BundleError::Payload
    }
}

impl From<Malformed> for LoadError {
    #[cold]
    fn from(_: Malformed) -> Self {
        LoadError::Bundle(BundleError::Payload)
    }
}

/// A cursor over a payload.
#[derive(Debug)]
pub struct Reader<'a> {
    rest: &'a [u8],
}

/// Bytes a varint of a `u32` takes at most.
const MAX_VARINT_LEN: usize = 5;

impl<'a> Reader<'a> {
    /// A reader at the start of `payload`.
    pub fn new(payload: &'a [u8]) -> Self {
        Self { rest: payload }
    }

    fn byte(&mut self) -> Result<u8, Malformed> {
        let (&b, rest) = self.rest.split_first().ok_or(Malformed)?;
        self.rest = rest;
        Ok(b)
    }

    /// One scalar of this core's width.
    pub fn real(&mut self) -> Result<Real, Malformed> {
        const N: usize = core::mem::size_of::<Real>();
        let (head, rest) = self.rest.split_first_chunk::<N>().ok_or(Malformed)?;
        self.rest = rest;
        Ok(Real::from_le_bytes(*head))
    }

    /// A varint that fits a `u32`: sequence lengths and enum tags.
    pub fn varint(&mut self) -> Result<u32, Malformed> {
        let mut value: u32 = 0;
        for i in 0..MAX_VARINT_LEN {
            let b = self.byte()?;
            let bits = u32::from(b & 0x7f);
            let shift = 7 * i as u32;
            // The fifth byte may carry only the top four bits.
            if i == MAX_VARINT_LEN - 1 && bits > 0x0f {
                return Err(Malformed);
            }
            value |= bits << shift;
            if b & 0x80 == 0 {
                return Ok(value);
            }
        }
        Err(Malformed)
    }

    /// A sequence length.
    pub fn seq_len(&mut self) -> Result<usize, Malformed> {
        usize::try_from(self.varint()?).map_err(|_| Malformed)
    }

    /// An `Option`'s tag: whether a value follows.
    pub fn some(&mut self) -> Result<bool, Malformed> {
        match self.byte()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(Malformed),
        }
    }

    /// An `Option` of a scalar.
    pub fn opt_real(&mut self) -> Result<Option<Real>, Malformed> {
        Ok(if self.some()? {
            Some(self.real()?)
        } else {
            None
        })
    }

    /// A `u8`: one byte as it is.
    pub fn u8(&mut self) -> Result<u8, Malformed> {
        self.byte()
    }

    /// A `u16`, as a varint.
    pub fn u16(&mut self) -> Result<u16, Malformed> {
        u16::try_from(self.varint()?).map_err(|_| Malformed)
    }

    /// A UTF-8 string of at most `N` bytes.
    pub fn string<const N: usize>(&mut self) -> Result<heapless::String<N>, Malformed> {
        let n = self.seq_len()?;
        let (head, rest) = self.rest.split_at_checked(n).ok_or(Malformed)?;
        self.rest = rest;
        let text = core::str::from_utf8(head).map_err(|_| Malformed)?;
        heapless::String::try_from(text).map_err(|_| Malformed)
    }

    /// A sequence of scalars into `out`, replacing what it held; `table` names the
    /// table it belongs to, for the error when it does not fit.
    pub fn reals_into<const N: usize>(
        &mut self,
        out: &mut Vec<Real, N>,
        table: &'static str,
    ) -> Result<(), LoadError> {
        out.clear();
        let len = self.seq_len()?;
        let full = LoadError::Table {
            table,
            error: TableError::CapacityExceeded { len, capacity: N },
        };
        if len > N {
            return Err(full);
        }
        for _ in 0..len {
            out.push(self.real()?).map_err(|_| full)?;
        }
        Ok(())
    }

    /// Succeeds when every byte was read.
    pub fn finish(self) -> Result<(), Malformed> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(Malformed)
        }
    }
}
