//! ArduPilot's DataFlash (`.bin`) log: messages of `0xA3 0x95, u8 type, payload`, each
//! type described by an `FMT` message (type 128: type, length, name[4], format[16],
//! columns[64]). The format letters are ArduPilot's (`AP_Logger/LogStructure.h`):
//! `b B h H i I q Q f d` numbers, `c C e E` the same ×100, `L` degrees ×1e7, `M` a flight
//! mode, `n N Z` strings, `a` int16[32]. Values come out scaled to their unit (`c` in
//! hundredths becomes the value).
//!
//! A byte that does not start a known message is skipped one at a time, so a corrupt
//! stretch costs its messages, not the file; nothing panics (fuzzed).

use super::{LogError, Records};
use std::collections::HashMap;

const HEAD: [u8; 2] = [0xA3, 0x95];
const FMT_TYPE: u8 = 128;
/// An FMT message's length with its header: 3 + 1 + 1 + 4 + 16 + 64.
const FMT_LEN: usize = 89;

/// One message type's decoded rows.
pub type Message = Records;

#[derive(Debug, Clone, Default)]
pub struct DataFlash {
    pub messages: HashMap<String, Message>,
    /// Bytes skipped while looking for a message start.
    pub skipped_bytes: usize,
}

#[derive(Debug, Clone)]
struct Format {
    name: String,
    length: usize,
    letters: Vec<u8>,
    columns: Vec<String>,
}

fn text(b: &[u8]) -> String {
    let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
    String::from_utf8_lossy(b.get(..end).unwrap_or_default())
        .trim()
        .to_string()
}

/// A letter's size in bytes and its value (None for strings and arrays: not numbers).
fn field(letter: u8, b: &[u8]) -> Option<(usize, Option<f64>)> {
    let n = |k: usize| b.get(..k);
    let v = match letter {
        b'b' => (1, n(1).map(|x| f64::from(x[0] as i8))),
        b'B' | b'M' => (1, n(1).map(|x| f64::from(x[0]))),
        b'h' => (2, n(2).map(|x| f64::from(i16::from_le_bytes([x[0], x[1]])))),
        b'H' => (2, n(2).map(|x| f64::from(u16::from_le_bytes([x[0], x[1]])))),
        b'c' => (
            2,
            n(2).map(|x| f64::from(i16::from_le_bytes([x[0], x[1]])) / 100.0),
        ),
        b'C' => (
            2,
            n(2).map(|x| f64::from(u16::from_le_bytes([x[0], x[1]])) / 100.0),
        ),
        b'i' | b'e' | b'L' => {
            let scale = match letter {
                b'e' => 100.0,
                b'L' => 1e7,
                _ => 1.0,
            };
            (
                4,
                n(4).and_then(|x| x.try_into().ok())
                    .map(|x| f64::from(i32::from_le_bytes(x)) / scale),
            )
        }
        b'I' | b'E' => {
            let scale = if letter == b'E' { 100.0 } else { 1.0 };
            (
                4,
                n(4).and_then(|x| x.try_into().ok())
                    .map(|x| f64::from(u32::from_le_bytes(x)) / scale),
            )
        }
        b'f' => (
            4,
            n(4).and_then(|x| x.try_into().ok())
                .map(|x| f64::from(f32::from_le_bytes(x))),
        ),
        b'd' => (
            8,
            n(8).and_then(|x| x.try_into().ok()).map(f64::from_le_bytes),
        ),
        b'q' => (
            8,
            n(8).and_then(|x| x.try_into().ok())
                .map(|x| i64::from_le_bytes(x) as f64),
        ),
        b'Q' => (
            8,
            n(8).and_then(|x| x.try_into().ok())
                .map(|x| u64::from_le_bytes(x) as f64),
        ),
        b'n' => (4, None),
        b'N' => (16, None),
        b'Z' => (64, None),
        b'a' => (64, None),
        _ => return None,
    };
    Some(v)
}

/// Reads the messages named in `wanted` (all when empty).
pub fn read(bytes: &[u8], wanted: &[&str]) -> Result<DataFlash, LogError> {
    if bytes.get(..2) != Some(HEAD.as_slice()) {
        return Err(LogError::Format(
            "not an ArduPilot DataFlash log: the file does not start with 0xA3 0x95".into(),
        ));
    }
    let mut formats: HashMap<u8, Format> = HashMap::new();
    let mut log = DataFlash::default();
    let mut at = 0usize;
    while at + 3 <= bytes.len() {
        if bytes.get(at..at + 2) != Some(HEAD.as_slice()) {
            at += 1;
            log.skipped_bytes += 1;
            continue;
        }
        let kind = bytes.get(at + 2).copied().unwrap_or(0);
        if kind == FMT_TYPE {
            let Some(m) = bytes.get(at..at + FMT_LEN) else {
                break;
            };
            let f = Format {
                name: text(&m[5..9]),
                length: usize::from(m[4]),
                letters: m[9..25].iter().copied().take_while(|&c| c != 0).collect(),
                columns: text(&m[25..89]).split(',').map(str::to_string).collect(),
            };
            formats.insert(m[3], f);
            at += FMT_LEN;
            continue;
        }
        let Some(f) = formats.get(&kind) else {
            at += 1;
            log.skipped_bytes += 1;
            continue;
        };
        let Some(body) = bytes.get(at + 3..at + f.length.max(3)) else {
            break;
        };
        at += f.length.max(3);
        if !(wanted.is_empty() || wanted.contains(&f.name.as_str())) {
            continue;
        }
        let mut row = Vec::with_capacity(f.letters.len());
        let mut offset = 0usize;
        let mut ok = true;
        for &letter in &f.letters {
            match body.get(offset..).and_then(|b| field(letter, b)) {
                Some((size, value)) => {
                    row.push(value.unwrap_or(f64::NAN));
                    offset += size;
                }
                None => {
                    ok = false;
                    break;
                }
            }
        }
        if !ok {
            continue;
        }
        let msg = log
            .messages
            .entry(f.name.clone())
            .or_insert_with(|| Message {
                fields: f.columns.clone(),
                rows: vec![],
            });
        msg.rows.push(row);
    }
    Ok(log)
}
