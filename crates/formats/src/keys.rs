//! Keys in hand-written TOML files: a key a reader does not know is refused, never
//! skipped, because a misspelt `throtle = 0.3` silently flown on the default is worse than
//! an error. The refusal names the file, the line, the table and the nearest known key.
//!
//! Two kinds of reader share this: those that deserialize through serde with
//! `deny_unknown_fields` (drive, motor, cell, vehicle and study files), whose toml error is
//! rewritten by [`toml_error`], and those that walk a [`toml::Table`] field by field
//! (mission and aircraft files), which call [`only`] on every table they read and
//! [`locate`] once on the whole file's error to add the line.

use anyhow::anyhow;
use std::fmt;
use toml::de::{DeTable, DeValue};
use toml::{Table, Value};

/// A key that a table does not take.
#[derive(Debug, Clone)]
pub struct UnknownKey {
    /// Where, as the reader names it (file and table).
    pub at: String,
    pub key: String,
    /// The keys the table takes.
    pub known: Vec<String>,
    /// The table's address inside the parsed document, for [`locate`] to find its line.
    table: usize,
    /// The line (1-based), once [`locate`] has found it.
    pub line: Option<usize>,
}

impl fmt::Display for UnknownKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.at)?;
        if let Some(line) = self.line {
            write!(f, ", line {line}")?;
        }
        let known: Vec<&str> = self.known.iter().map(String::as_str).collect();
        write!(f, ": {}", refusal("unknown key", &self.key, &known))
    }
}

impl std::error::Error for UnknownKey {}

/// Refuses any key of `t` not in `known`; `at` names the file and the table.
pub fn only(t: &Table, at: &str, known: &[&str]) -> anyhow::Result<()> {
    match t.keys().find(|k| !known.contains(&k.as_str())) {
        None => Ok(()),
        Some(k) => Err(UnknownKey {
            at: at.to_string(),
            key: k.clone(),
            known: known.iter().map(|s| s.to_string()).collect(),
            table: std::ptr::from_ref(t) as usize,
            line: None,
        }
        .into()),
    }
}

/// Adds the line to an [`UnknownKey`] raised while reading `root` (parsed from `text`);
/// any other error passes through as it is.
pub fn locate(e: anyhow::Error, root: &Table, text: &str) -> anyhow::Error {
    let Some(u) = e.downcast_ref::<UnknownKey>() else {
        return e;
    };
    let mut path = vec![];
    if !path_to(root, u.table, &mut path) {
        return e;
    }
    let Ok(doc) = DeTable::parse(text) else {
        return e;
    };
    let mut table = doc.get_ref();
    for step in &path {
        let value = |k: &str| {
            table
                .iter()
                .find(|(key, _)| key.get_ref().as_ref() == k)
                .map(|(_, v)| v.get_ref())
        };
        let next = match step {
            Step::Key(k) => value(k),
            Step::Item(k, i) => match value(k) {
                Some(DeValue::Array(items)) => items.get(*i).map(|v| v.get_ref()),
                _ => None,
            },
        };
        match next {
            Some(DeValue::Table(t)) => table = t,
            _ => return e,
        }
    }
    let span = table
        .iter()
        .find(|(key, _)| key.get_ref().as_ref() == u.key.as_str())
        .map(|(key, _)| key.span());
    match span {
        Some(s) => UnknownKey {
            line: Some(line_of(text, s.start)),
            ..u.clone()
        }
        .into(),
        None => e,
    }
}

/// One step down a document: into a table by its key, or into an array of tables' item.
enum Step {
    Key(String),
    Item(String, usize),
}

/// The steps from `t` down to the table at `addr`.
fn path_to(t: &Table, addr: usize, path: &mut Vec<Step>) -> bool {
    if std::ptr::from_ref(t) as usize == addr {
        return true;
    }
    for (k, v) in t {
        match v {
            Value::Table(sub) => {
                path.push(Step::Key(k.clone()));
                if path_to(sub, addr, path) {
                    return true;
                }
                path.pop();
            }
            Value::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    if let Value::Table(sub) = item {
                        path.push(Step::Item(k.clone(), i));
                        if path_to(sub, addr, path) {
                            return true;
                        }
                        path.pop();
                    }
                }
            }
            _ => {}
        }
    }
    false
}

/// 1-based line of a byte offset.
pub fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()
        .iter()
        .take(offset)
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// A toml or serde error from reading a `kind` file (as "drive file path"), rewritten to
/// name the line, the table and, for an unknown key, the nearest known one.
pub fn toml_error(what: &str, text: &str, e: &toml::de::Error) -> anyhow::Error {
    let msg = e.message().trim();
    let (line, table) = match e.span() {
        Some(s) => (Some(line_of(text, s.start)), table_of_span(text, s.start)),
        None => (None, None),
    };
    let mut out = what.to_string();
    if let Some(l) = line {
        out.push_str(&format!(", line {l}"));
    }
    if let Some(t) = table.filter(|t| !t.is_empty()) {
        out.push_str(&format!(" [{t}]"));
    }
    out.push_str(": ");
    for (prefix, noun) in [
        ("unknown field `", "unknown key"),
        ("unknown variant `", "unknown value"),
    ] {
        if let Some(rest) = msg.strip_prefix(prefix)
            && let Some((name, expected)) = rest.split_once('`')
        {
            out.push_str(&refusal(noun, name, &backticked(expected)));
            return anyhow!(out);
        }
    }
    out.push_str(msg);
    anyhow!(out)
}

/// "unknown key `throtle` (did you mean `throttle`?); known keys: …", for a key or (with
/// `noun` "unknown value") a value not among `known`.
fn refusal(noun: &str, name: &str, known: &[&str]) -> String {
    let mut out = format!("{noun} `{name}`");
    if let Some(near) = closest(name, known) {
        out.push_str(&format!(" (did you mean `{near}`?)"));
    }
    if known.is_empty() {
        out.push_str("; this table takes no keys");
    } else {
        let what = if noun == "unknown key" {
            "known keys"
        } else {
            "use one of"
        };
        out.push_str(&format!("; {what}: {}", known.join(", ")));
    }
    out
}

fn backticked(s: &str) -> Vec<&str> {
    s.split('`').skip(1).step_by(2).collect()
}

/// The dotted name of the table holding the key or value at byte `offset`.
fn table_of_span(text: &str, offset: usize) -> Option<String> {
    let doc = DeTable::parse(text).ok()?;
    let mut name = vec![];
    if holder(doc.get_ref(), offset, &mut name) {
        Some(name.join("."))
    } else {
        None
    }
}

fn holder(t: &DeTable<'_>, offset: usize, name: &mut Vec<String>) -> bool {
    for (k, v) in t.iter() {
        let inside =
            |s: std::ops::Range<usize>| s.start <= offset && offset < s.end.max(s.start + 1);
        let key = k.get_ref().to_string();
        match v.get_ref() {
            DeValue::Table(sub) => {
                name.push(key);
                if holder(sub, offset, name) {
                    return true;
                }
                name.pop();
            }
            DeValue::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    if let DeValue::Table(sub) = item.get_ref() {
                        name.push(format!("{key}[{i}]"));
                        if holder(sub, offset, name) {
                            return true;
                        }
                        name.pop();
                    }
                }
                if inside(k.span()) || inside(v.span()) {
                    return true;
                }
            }
            _ => {
                if inside(k.span()) || inside(v.span()) {
                    return true;
                }
            }
        }
    }
    false
}

/// The known name nearest to `name` by edit distance (a swap of two neighbours counts
/// one), if near enough to be a slip: within 1 for short names, a third of the length for
/// long ones; ties go to the first listed.
pub fn closest<'a>(name: &str, known: &[&'a str]) -> Option<&'a str> {
    // A word for the same thing is a nearer slip than a word one letter away (`weight`
    // is `mass`, not `height`).
    for (said, meant) in SYNONYMS {
        let candidate = name.replace(said, meant);
        if candidate != name
            && let Some(k) = known.iter().find(|k| **k == candidate)
        {
            return Some(k);
        }
    }
    let limit = (name.chars().count() / 3).clamp(1, 3);
    known
        .iter()
        .map(|k| (edit_distance(&name.to_lowercase(), &k.to_lowercase()), *k))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

/// Words people use for the quantity a key names.
const SYNONYMS: [(&str, &str); 6] = [
    ("weight", "mass"),
    ("velocity", "speed"),
    ("airspeed", "speed"),
    ("temp", "temperature"),
    ("alt", "altitude"),
    ("dist", "distance"),
];

/// Optimal-string-alignment distance: insertions, deletions, substitutions and swaps of
/// adjacent characters.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    for i in 0..=a.len() {
        d[i * w] = i;
    }
    for (j, cell) in d.iter_mut().enumerate().take(w) {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[(i - 1) * w + j] + 1)
                .min(d[i * w + j - 1] + 1)
                .min(d[(i - 1) * w + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[(i - 2) * w + j - 2] + 1);
            }
            d[i * w + j] = v;
        }
    }
    d[a.len() * w + b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slips_find_their_key() {
        let known = [
            "to_altitude",
            "speed",
            "throttle",
            "cutoff_multiple",
            "headwind",
        ];
        assert_eq!(closest("throtle", &known), Some("throttle"));
        assert_eq!(closest("cutof_multiple", &known), Some("cutoff_multiple"));
        assert_eq!(closest("headwnd", &known), Some("headwind"));
        assert_eq!(closest("speeed", &known), Some("speed"));
        assert_eq!(closest("sped", &known), Some("speed"));
        assert_eq!(closest("thorttle", &known), Some("throttle"));
        assert_eq!(closest("altitude", &known), None);
        assert_eq!(closest("mass", &known), None);
        assert_eq!(closest("weight", &["height", "mass"]), Some("mass"));
        assert_eq!(
            closest("weight_kg", &["height", "mass_kg"]),
            Some("mass_kg")
        );
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("ab", "ba"), 1);
    }

    #[test]
    fn an_unknown_key_in_an_array_of_tables_is_found_on_its_line() {
        let text = "[settings]\nheadwind = 0\n\n[[segment]]\nkind = \"a\"\n\n[[segment]]\nkind = \"b\"\nthrotle = 0.3\n";
        let root: Table = toml::from_str(text).unwrap();
        let seg = root["segment"].as_array().unwrap()[1].as_table().unwrap();
        let e = only(seg, "m.toml segment 1 (b)", &["kind", "throttle"]).unwrap_err();
        let e = locate(e, &root, text);
        assert_eq!(
            e.to_string(),
            "m.toml segment 1 (b), line 9: unknown key `throtle` (did you mean `throttle`?); known keys: kind, throttle"
        );
    }

    #[test]
    fn serde_refusals_name_line_table_and_nearest_key() {
        #[derive(Debug, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct Motor {
            kv_rpm_per_v: f64,
            resistance_ohm: f64,
        }
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct File {
            motor: Motor,
        }
        let text = "[motor]\nkv_rpm_per_v = 900\nresistence_ohm = 0.1\n";
        let e = toml::from_str::<File>(text).unwrap_err();
        assert_eq!(
            toml_error("drive file d.toml", text, &e).to_string(),
            "drive file d.toml, line 3 [motor]: unknown key `resistence_ohm` (did you mean `resistance_ohm`?); known keys: kv_rpm_per_v, resistance_ohm"
        );
    }
}
