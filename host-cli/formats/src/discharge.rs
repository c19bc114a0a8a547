//! Measured discharge logs: CSV with the header `time_s,current_a,voltage_v,temperature_c`
//! (any column order, extra columns ignored), `#` comment lines, one cell, discharge
//! current positive. Each file is taken to start from a full cell.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum DischargeError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}:{line}: {msg}")]
    Bad {
        path: String,
        line: usize,
        msg: String,
    },
}

/// One measured discharge, with the capacity used integrated from the current.
#[derive(Debug, Clone)]
pub struct Discharge {
    pub path: PathBuf,
    pub time_s: Vec<f64>,
    pub current_a: Vec<f64>,
    pub voltage_v: Vec<f64>,
    pub temperature_k: Vec<f64>,
    /// Capacity used at each sample, A·h (trapezoidal integral of the current).
    pub capacity_ah: Vec<f64>,
}

const COLUMNS: [&str; 4] = ["time_s", "current_a", "voltage_v", "temperature_c"];

impl Discharge {
    pub fn read(path: &Path) -> Result<Self, DischargeError> {
        let text = std::fs::read_to_string(path).map_err(|source| DischargeError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<Self, DischargeError> {
        let name = path.display().to_string();
        let bad = |line: usize, msg: String| DischargeError::Bad {
            path: name.clone(),
            line,
            msg,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (hline, header) = lines
            .next()
            .ok_or_else(|| bad(1, "no header line".into()))?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let mut idx = [0usize; 4];
        for (k, col) in COLUMNS.iter().enumerate() {
            idx[k] = names.iter().position(|n| n == col).ok_or_else(|| {
                bad(
                    hline,
                    format!(
                        "missing column '{col}' (the header needs {})",
                        COLUMNS.join(",")
                    ),
                )
            })?;
        }
        let mut d = Discharge {
            path: path.to_path_buf(),
            time_s: vec![],
            current_a: vec![],
            voltage_v: vec![],
            temperature_k: vec![],
            capacity_ah: vec![],
        };
        for (line, row) in lines {
            let fields: Vec<&str> = row.split(',').map(str::trim).collect();
            let mut v = [0.0f64; 4];
            for (k, &i) in idx.iter().enumerate() {
                let raw = fields.get(i).ok_or_else(|| {
                    bad(
                        line,
                        format!(
                            "{} fields, column '{}' is number {}",
                            fields.len(),
                            COLUMNS[k],
                            i + 1
                        ),
                    )
                })?;
                v[k] = raw
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        bad(line, format!("{} = '{raw}' is not a number", COLUMNS[k]))
                    })?;
            }
            let [t, i, u, temp_c] = v;
            if let Some(&prev) = d.time_s.last()
                && t <= prev
            {
                return Err(bad(
                    line,
                    format!("time_s = {t} does not increase (previous {prev})"),
                ));
            }
            if i < 0.0 {
                return Err(bad(
                    line,
                    format!("current_a = {i} is negative: logs hold discharges, current positive"),
                ));
            }
            if !(0.0..=10.0).contains(&u) {
                return Err(bad(
                    line,
                    format!("voltage_v = {u} is outside a cell's range [0, 10] V"),
                ));
            }
            if !(-60.0..=100.0).contains(&temp_c) {
                return Err(bad(
                    line,
                    format!("temperature_c = {temp_c} is outside [-60, 100] °C"),
                ));
            }
            let q = match (d.time_s.last(), d.current_a.last(), d.capacity_ah.last()) {
                (Some(&t0), Some(&i0), Some(&q0)) => q0 + 0.5 * (i0 + i) * (t - t0) / 3600.0,
                _ => 0.0,
            };
            d.time_s.push(t);
            d.current_a.push(i);
            d.voltage_v.push(u);
            d.temperature_k.push(temp_c + 273.15);
            d.capacity_ah.push(q);
        }
        if d.time_s.len() < 2 {
            return Err(bad(hline, "fewer than 2 data rows".into()));
        }
        Ok(d)
    }

    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Never true for a parsed log, which has at least two rows.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Mean of the discharge current, A.
    pub fn mean_current_a(&self) -> f64 {
        self.current_a.iter().sum::<f64>() / self.len() as f64
    }

    pub fn total_capacity_ah(&self) -> f64 {
        self.capacity_ah.last().copied().unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Discharge, DischargeError> {
        Discharge::parse(text, Path::new("log.csv"))
    }

    #[test]
    fn integrates_capacity_and_reads_any_column_order() {
        let d = parse("# cell\nvoltage_v,time_s,temperature_c,current_a,extra\n4.1,0,25,3.6,x\n4.0,1800,25,3.6,y\n3.9,3600,25,0,z\n").unwrap();
        assert_eq!(d.len(), 3);
        assert!((d.capacity_ah[1] - 1.8).abs() < 1e-12);
        assert!((d.capacity_ah[2] - 2.7).abs() < 1e-12);
        assert!((d.temperature_k[0] - 298.15).abs() < 1e-12);
    }

    #[test]
    fn errors_name_file_and_line() {
        let e = parse("time_s,current_a,voltage_v\n0,1,4\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("log.csv:1:") && e.contains("temperature_c"),
            "{e}"
        );
        let e = parse("# c\ntime_s,current_a,voltage_v,temperature_c\n0,1,4,25\n1,1,four,25\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("log.csv:4:") && e.contains("voltage_v = 'four'"),
            "{e}"
        );
        let e = parse("time_s,current_a,voltage_v,temperature_c\n0,1,4,25\n0,1,4,25\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("log.csv:3:") && e.contains("does not increase"),
            "{e}"
        );
        let e = parse("time_s,current_a,voltage_v,temperature_c\n0,1,4,25\n1,-1,4,25\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("negative"), "{e}");
        let e = parse("time_s,current_a,voltage_v,temperature_c\n0,1\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("log.csv:2:"), "{e}");
    }
}
