//! One record per case, as JSON lines: appended and flushed as each case completes, so a
//! killed study loses at most the line it was writing (cut off when the study resumes);
//! `pandas.read_json(path, lines=True)` or `polars.read_ndjson` opens it as it is. JSON
//! lines rather than Parquet because Parquet cannot be appended to a row at a time: a
//! columnar file is written whole at the end, and a study killed before then would have
//! nothing. `records.csv` (one row per case, in case order) is written beside it.

use super::study::Study;
use anyhow::{Context, Result, anyhow, bail};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// files, propeller, xfoil, avl, no trim, packing, tables, mission.
    pub stage: String,
    pub reason: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The study's id (a hash of its file and the baseline's).
    pub study: String,
    pub case: usize,
    /// Cases in the whole study (every shard's).
    pub cases: usize,
    /// The variables' values, in their units, by name.
    pub inputs: BTreeMap<String, f64>,
    /// Every response computed, SI, by name (partial where a late stage failed).
    pub responses: BTreeMap<String, f64>,
    pub failure: Option<Failure>,
    /// Wall time by stage, s (not part of a case's result: two runs differ here).
    pub seconds: BTreeMap<String, f64>,
}

impl Record {
    pub fn new(study: &Study, case: usize, values: &[f64]) -> Self {
        Self {
            study: study.id.clone(),
            case,
            cases: 0,
            inputs: study
                .variables
                .iter()
                .zip(values)
                .map(|(v, x)| (v.name.clone(), *x))
                .collect(),
            responses: BTreeMap::new(),
            failure: None,
            seconds: BTreeMap::new(),
        }
    }

    /// The record without its timings: what two runs of the same case must agree on.
    pub fn result(&self) -> Record {
        Record {
            seconds: BTreeMap::new(),
            ..self.clone()
        }
    }
}

/// The records file of a run: `records.jsonl`, or `records-K-of-N.jsonl` for a shard.
pub fn file_name(shard: Option<(usize, usize)>) -> String {
    match shard {
        Some((k, n)) => format!("records-{k}-of-{n}.jsonl"),
        None => "records.jsonl".into(),
    }
}

/// Every complete record of a file, and the length of its complete part (a line cut off
/// by a kill is dropped).
pub fn read(path: &Path) -> Result<(Vec<Record>, u64)> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((vec![], 0)),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let text = std::str::from_utf8(&bytes[..complete])
        .with_context(|| format!("{}: not UTF-8", path.display()))?;
    let mut out = vec![];
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let r: Record = serde_json::from_str(line)
            .with_context(|| format!("{} line {}: not a record", path.display(), n + 1))?;
        out.push(r);
    }
    Ok((out, complete as u64))
}

/// The records file, open for appending after its last complete line.
#[derive(Debug)]
pub struct Appender {
    file: std::fs::File,
}

impl Appender {
    pub fn open(path: &Path, complete: u64) -> Result<Self> {
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        // A line cut off by a kill goes; the case it began is run again.
        file.set_len(complete)?;
        let mut a = Self { file };
        std::io::Seek::seek(&mut a.file, std::io::SeekFrom::End(0))?;
        Ok(a)
    }

    /// One record, on its own line, on disk before the next case is counted done.
    pub fn append(&mut self, r: &Record) -> Result<()> {
        let mut line = serde_json::to_string(r)?;
        line.push('\n');
        self.file.write_all(line.as_bytes())?;
        self.file.sync_data()?;
        Ok(())
    }
}

/// The record files named (files, or directories holding `records*.jsonl`).
pub fn files_of(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = vec![];
    for p in paths {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.file_name().is_some_and(|n| {
                        let n = n.to_string_lossy();
                        n.starts_with("records") && n.ends_with(".jsonl")
                    })
                })
                .collect();
            if found.is_empty() {
                bail!("{}: no records*.jsonl in it", p.display());
            }
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// Records of one study, each case once, in case order; the same case twice must agree
/// (but for its timings).
pub fn join(all: Vec<(PathBuf, Vec<Record>)>) -> Result<Vec<Record>> {
    let mut by_case: BTreeMap<usize, (PathBuf, Record)> = BTreeMap::new();
    let mut study: Option<(String, PathBuf)> = None;
    for (path, records) in all {
        for r in records {
            match &study {
                None => study = Some((r.study.clone(), path.clone())),
                Some((id, first)) if *id != r.study => bail!(
                    "{} holds study {} but {} holds study {id}: records of different studies",
                    path.display(),
                    r.study,
                    first.display()
                ),
                _ => {}
            }
            if let Some((p0, r0)) = by_case.get(&r.case) {
                if r0.result() != r.result() {
                    bail!(
                        "case {} differs between {} and {}",
                        r.case,
                        p0.display(),
                        path.display()
                    );
                }
                continue;
            }
            by_case.insert(r.case, (path.clone(), r));
        }
    }
    Ok(by_case.into_values().map(|(_, r)| r).collect())
}

/// Case numbers of a study of `total` cases that `records` lack.
pub fn missing(records: &[Record], total: usize) -> Vec<usize> {
    let have: std::collections::BTreeSet<usize> = records.iter().map(|r| r.case).collect();
    (0..total).filter(|c| !have.contains(c)).collect()
}

/// One row per case: case, the inputs, every response any case has, the failure. No
/// timings, so two runs of the same study give the same file.
pub fn csv(records: &[Record]) -> String {
    let inputs: std::collections::BTreeSet<&str> = records
        .iter()
        .flat_map(|r| r.inputs.keys().map(String::as_str))
        .collect();
    let responses: std::collections::BTreeSet<&str> = records
        .iter()
        .flat_map(|r| r.responses.keys().map(String::as_str))
        .collect();
    let mut s = String::from("case");
    for n in inputs.iter().chain(&responses) {
        let _ = write!(s, ",{}", quote(n));
    }
    s.push_str(",failure_stage,failure\n");
    for r in records {
        let _ = write!(s, "{}", r.case);
        for n in &inputs {
            let _ = write!(
                s,
                ",{}",
                r.inputs.get(*n).map_or(String::new(), |v| v.to_string())
            );
        }
        for n in &responses {
            let _ = write!(
                s,
                ",{}",
                r.responses.get(*n).map_or(String::new(), |v| v.to_string())
            );
        }
        match &r.failure {
            Some(f) => {
                let _ = writeln!(s, ",{},{}", quote(&f.stage), quote(&f.reason));
            }
            None => s.push_str(",,\n"),
        }
    }
    s
}

fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace('\n', " "))
    } else {
        s.to_string()
    }
}

/// The records of every file named, joined.
pub fn load_all(paths: &[PathBuf]) -> Result<Vec<Record>> {
    let files = files_of(paths)?;
    let mut all = vec![];
    for f in files {
        let (r, _) = read(&f)?;
        all.push((f, r));
    }
    join(all).map_err(|e| anyhow!("{e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(case: usize, endurance: f64, secs: f64) -> Record {
        Record {
            study: "s".into(),
            case,
            cases: 3,
            inputs: BTreeMap::from([("ar".into(), 8.0 + case as f64)]),
            responses: BTreeMap::from([("endurance_s".into(), endurance)]),
            failure: None,
            seconds: BTreeMap::from([("avl".into(), secs)]),
        }
    }

    /// A kill mid-line leaves a partial record: reading drops it, and appending after the
    /// complete part leaves a file of whole records.
    #[test]
    fn a_line_cut_off_is_dropped_and_overwritten() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("records.jsonl");
        let mut a = Appender::open(&path, 0).unwrap();
        a.append(&rec(0, 100.0, 1.0)).unwrap();
        drop(a);
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(b"{\"study\":\"s\",\"case\":1,\"ca").unwrap();
        drop(f);
        let (got, complete) = read(&path).unwrap();
        assert_eq!(got, vec![rec(0, 100.0, 1.0)]);
        let mut a = Appender::open(&path, complete).unwrap();
        a.append(&rec(1, 200.0, 1.0)).unwrap();
        let (got, _) = read(&path).unwrap();
        assert_eq!(got, vec![rec(0, 100.0, 1.0), rec(1, 200.0, 1.0)]);
    }

    #[test]
    fn joining_keeps_each_case_once_and_refuses_disagreement() {
        let a = (PathBuf::from("a"), vec![rec(2, 3.0, 1.0), rec(0, 1.0, 1.0)]);
        let b = (PathBuf::from("b"), vec![rec(1, 2.0, 1.0), rec(2, 3.0, 9.0)]);
        let j = join(vec![a.clone(), b]).unwrap();
        assert_eq!(j.iter().map(|r| r.case).collect::<Vec<_>>(), vec![0, 1, 2]);
        assert_eq!(missing(&j, 4), vec![3]);
        let c = (PathBuf::from("c"), vec![rec(2, 4.0, 1.0)]);
        assert!(join(vec![a.clone(), c]).is_err());
        let mut other = rec(5, 1.0, 1.0);
        other.study = "t".into();
        assert!(join(vec![a, (PathBuf::from("d"), vec![other])]).is_err());
    }

    #[test]
    fn the_csv_has_no_timings_and_quotes_reasons() {
        let mut r = rec(0, 1.5, 1.0);
        r.failure = Some(Failure {
            stage: "mission".into(),
            reason: "launch: sink, \"too slow\"".into(),
        });
        assert_eq!(
            csv(&[r, rec(1, 2.0, 3.0)]),
            "case,ar,endurance_s,failure_stage,failure\n0,8,1.5,mission,\"launch: sink, \"\"too slow\"\"\"\n1,9,2,,\n"
        );
    }
}
