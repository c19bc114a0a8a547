//! PX4's ULog: a self-describing binary log (docs.px4.io, "ULog File Format"). A 16-byte
//! header (`ULog\x01\x12\x35`, version, start time µs), then messages of
//! `u16 size, u8 type, payload`: formats (`F`, `name:type field;…`), subscriptions (`A`,
//! multi id, message id, name) and data (`D`, message id then the fields packed as the
//! format lists them). Only what a battery replay needs is decoded: any topic's numeric
//! fields by name, nested types flattened as `outer.inner`, arrays as `name[k]`.
//!
//! Every read is bounds-checked: a truncated or corrupt file ends the data it holds, it
//! never panics (fuzzed: `fuzz/fuzz_targets/host_parsers.rs`).

use super::{LogError, Records};
use std::collections::HashMap;

const MAGIC: &[u8; 7] = b"ULog\x01\x12\x35";
/// Nesting deeper than this is a corrupt (or hostile) format, not a real topic.
const MAX_DEPTH: usize = 8;

/// A field's place in its topic's data: byte offset and scalar type.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
    Bool,
    Char,
}

impl Kind {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "int8_t" => Self::I8,
            "uint8_t" => Self::U8,
            "int16_t" => Self::I16,
            "uint16_t" => Self::U16,
            "int32_t" => Self::I32,
            "uint32_t" => Self::U32,
            "int64_t" => Self::I64,
            "uint64_t" => Self::U64,
            "float" => Self::F32,
            "double" => Self::F64,
            "bool" => Self::Bool,
            "char" => Self::Char,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 | Self::Bool | Self::Char => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::I64 | Self::U64 | Self::F64 => 8,
        }
    }

    fn read(self, b: &[u8]) -> Option<f64> {
        let get = |n: usize| b.get(..n);
        Some(match self {
            Self::I8 => f64::from(i8::from_le_bytes(get(1)?.try_into().ok()?)),
            Self::U8 | Self::Bool | Self::Char => f64::from(*b.first()?),
            Self::I16 => f64::from(i16::from_le_bytes(get(2)?.try_into().ok()?)),
            Self::U16 => f64::from(u16::from_le_bytes(get(2)?.try_into().ok()?)),
            Self::I32 => f64::from(i32::from_le_bytes(get(4)?.try_into().ok()?)),
            Self::U32 => f64::from(u32::from_le_bytes(get(4)?.try_into().ok()?)),
            // Timestamps in µs stay exact in f64 for 285 years.
            Self::I64 => i64::from_le_bytes(get(8)?.try_into().ok()?) as f64,
            Self::U64 => u64::from_le_bytes(get(8)?.try_into().ok()?) as f64,
            Self::F32 => f64::from(f32::from_le_bytes(get(4)?.try_into().ok()?)),
            Self::F64 => f64::from_le_bytes(get(8)?.try_into().ok()?),
        })
    }
}

/// One topic's decoded samples.
pub type Topic = Records;

/// A ULog's topics by name, instance 0 of each (the first subscription to it).
#[derive(Debug, Clone, Default)]
pub struct ULog {
    pub start_us: u64,
    pub topics: HashMap<String, Topic>,
    /// Data messages that could not be decoded (cut short, unknown id).
    pub skipped: usize,
}

type Layout = Vec<(String, usize, Kind)>;

/// The formats' flat layouts: field name, byte offset, kind; and the total size.
fn layout(
    formats: &HashMap<String, Vec<(String, String)>>,
    name: &str,
    depth: usize,
) -> Option<(Layout, usize)> {
    if depth > MAX_DEPTH {
        return None;
    }
    let fields = formats.get(name)?;
    let mut out = vec![];
    let mut offset = 0usize;
    for (ty, field) in fields {
        let (base, count) = match ty.split_once('[') {
            Some((b, rest)) => (b, rest.trim_end_matches(']').parse::<usize>().ok()?),
            None => (ty.as_str(), 1),
        };
        if count > 4096 {
            return None;
        }
        for k in 0..count {
            let label = if count > 1 || ty.contains('[') {
                format!("{field}[{k}]")
            } else {
                field.clone()
            };
            if let Some(kind) = Kind::parse(base) {
                if !field.starts_with("_padding") {
                    out.push((label, offset, kind));
                }
                offset += kind.size();
            } else {
                let (inner, size) = layout(formats, base, depth + 1)?;
                out.extend(
                    inner
                        .into_iter()
                        .map(|(n, o, kd)| (format!("{label}.{n}"), offset + o, kd)),
                );
                offset += size;
            }
        }
    }
    Some((out, offset))
}

/// Reads the topics named in `wanted` (all when empty).
pub fn read(bytes: &[u8], wanted: &[&str]) -> Result<ULog, LogError> {
    if bytes.get(..7) != Some(MAGIC.as_slice()) {
        return Err(LogError::Format(
            "not a ULog: the file does not start with ULog's magic bytes".into(),
        ));
    }
    let start_us = bytes
        .get(8..16)
        .and_then(|b| b.try_into().ok())
        .map_or(0, u64::from_le_bytes);
    let mut formats: HashMap<String, Vec<(String, String)>> = HashMap::new();
    // Subscription id → (topic name, its layout), built when the subscription arrives.
    let mut subs: HashMap<u16, (String, Layout)> = HashMap::new();
    let mut log = ULog {
        start_us,
        ..ULog::default()
    };
    let mut at = 16usize;
    while let Some(head) = bytes.get(at..at + 3) {
        let size = usize::from(u16::from_le_bytes([head[0], head[1]]));
        let kind = head[2];
        let Some(body) = bytes.get(at + 3..at + 3 + size) else {
            break; // cut short: the file ends mid-message
        };
        at += 3 + size;
        match kind {
            b'F' => {
                let text = String::from_utf8_lossy(body);
                if let Some((name, fields)) = text.split_once(':') {
                    let list = fields
                        .split(';')
                        .filter_map(|f| f.trim().split_once(' '))
                        .map(|(t, n)| (t.to_string(), n.to_string()))
                        .collect();
                    formats.insert(name.to_string(), list);
                }
            }
            b'A' => {
                let (Some(&multi), Some(id)) = (body.first(), body.get(1..3)) else {
                    continue;
                };
                let id = u16::from_le_bytes([id[0], id[1]]);
                let name = String::from_utf8_lossy(body.get(3..).unwrap_or_default()).to_string();
                let take = multi == 0 && (wanted.is_empty() || wanted.contains(&name.as_str()));
                if !take || log.topics.contains_key(&name) {
                    continue;
                }
                if let Some((lay, _)) = layout(&formats, &name, 0) {
                    log.topics.insert(
                        name.clone(),
                        Topic {
                            fields: lay.iter().map(|(n, _, _)| n.clone()).collect(),
                            rows: vec![],
                        },
                    );
                    subs.insert(id, (name, lay));
                }
            }
            b'D' => {
                let Some(id) = body.get(0..2) else { continue };
                let Some((name, lay)) = subs.get(&u16::from_le_bytes([id[0], id[1]])) else {
                    continue;
                };
                let data = body.get(2..).unwrap_or_default();
                let row: Option<Vec<f64>> = lay
                    .iter()
                    .map(|(_, o, k)| data.get(*o..).and_then(|b| k.read(b)))
                    .collect();
                match (row, log.topics.get_mut(name)) {
                    (Some(row), Some(topic)) => topic.rows.push(row),
                    _ => log.skipped += 1,
                }
            }
            _ => {}
        }
    }
    Ok(log)
}
