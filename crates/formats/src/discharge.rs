//! Measured discharge logs: CSV with the header `time_s,current_a,voltage_v,temperature_c`
//! (any column order, extra columns ignored), `#` comment lines, discharge current
//! positive and charge (a drive cycle's regenerative pulses) negative. Each file is taken
//! to start from a full cell.
//!
//! Two comment lines say what the columns alone cannot:
//! - `# pack = 4S2P`: the log is a pack's (a flight log): voltages are divided by the
//!   series count and currents by the parallel count, so the rest reads one cell;
//! - `# capacity_after_gaps_ah = 0.145, 0.290, …`: where the log skips a stretch (a jump
//!   in time over a minute and twenty samples' spacing — an HPPC file leaves out the
//!   discharges between its pulse sets), the charge used when it resumes. Without it the
//!   charge across a gap is unknown: the reader counts none and says so in `gaps`.
//! - `# chamber_c = 25`: the temperature around the cell (a climate chamber's), °C; the
//!   `temperature_c` column is then the cell's own, measured on it, which a thermal cell
//!   model predicts from its losses and this ambient.

use crate::comments::directives;
use crate::lines::LineError;
use std::path::{Path, PathBuf};

/// One measured discharge, with the capacity used integrated from the current.
#[derive(Debug, Clone)]
pub struct Discharge {
    pub path: PathBuf,
    pub time_s: Vec<f64>,
    pub current_a: Vec<f64>,
    pub voltage_v: Vec<f64>,
    pub temperature_k: Vec<f64>,
    /// Capacity used at each sample, A·h (trapezoidal integral of the current, restarted
    /// at each gap from the file's `capacity_after_gaps_ah`, else carried over).
    pub capacity_ah: Vec<f64>,
    /// The cells of a pack log, (series, parallel); (1, 1) for a cell's.
    pub pack: (u16, u16),
    /// Where the log skips a stretch: the index of the first sample after each gap.
    pub gaps: Vec<usize>,
    /// Whether the charge after each gap was given (`capacity_after_gaps_ah`).
    pub gap_charge_given: bool,
    /// The ambient (a chamber's) temperature, K, when the log says it (`chamber_c`): the
    /// `temperature_k` column is then the cell's measured temperature.
    pub chamber_k: Option<f64>,
}

/// A jump in time this long (s), and this many times the log's typical spacing, is a gap.
const GAP_MIN_S: f64 = 60.0;
const GAP_SPACINGS: f64 = 20.0;

/// `4S2P` as (4, 2).
fn parse_pack(s: &str) -> Option<(u16, u16)> {
    let u = s.trim().to_ascii_uppercase();
    let (series, parallel) = u.strip_suffix('P')?.split_once('S')?;
    let (series, parallel) = (series.trim().parse().ok()?, parallel.trim().parse().ok()?);
    (series >= 1 && parallel >= 1).then_some((series, parallel))
}

const COLUMNS: [&str; 4] = ["time_s", "current_a", "voltage_v", "temperature_c"];

impl Discharge {
    /// No samples yet, of a `pack` (series, parallel): to fill a row at a time.
    pub fn empty(path: &Path, pack: (u16, u16)) -> Self {
        Discharge {
            path: path.to_path_buf(),
            time_s: vec![],
            current_a: vec![],
            voltage_v: vec![],
            temperature_k: vec![],
            capacity_ah: vec![],
            pack,
            gaps: vec![],
            gap_charge_given: false,
            chamber_k: None,
        }
    }

    pub fn read(path: &Path) -> Result<Self, LineError> {
        let text = crate::lines::read(path)?;
        Self::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<Self, LineError> {
        let name = path.display().to_string();
        let bad = |line: usize, msg: String| LineError::Bad {
            path: name.clone(),
            line,
            msg,
        };
        if let Some((line, key, near)) =
            crate::comments::misspelt(text, &["pack", "capacity_after_gaps_ah", "chamber_c"])
        {
            return Err(bad(
                line,
                format!("unknown directive `# {key} = …` (did you mean `# {near} = …`?)"),
            ));
        }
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
        let pack = match directives(text, "pack").next() {
            Some((line, v)) => parse_pack(v).ok_or_else(|| {
                bad(
                    line,
                    format!("pack = {v}: write it as series S parallel P, e.g. 4S2P"),
                )
            })?,
            None => (1, 1),
        };
        let gap_charges: Option<Vec<f64>> = match directives(text, "capacity_after_gaps_ah").next()
        {
            Some((line, v)) => Some(
                v.split(',')
                    .map(|x| {
                        x.trim()
                            .parse::<f64>()
                            .ok()
                            .filter(|q| q.is_finite() && *q >= 0.0)
                    })
                    .collect::<Option<Vec<f64>>>()
                    .ok_or_else(|| {
                        bad(
                            line,
                            format!("capacity_after_gaps_ah = {v}: a list of charges ≥ 0, A·h"),
                        )
                    })?,
            ),
            None => None,
        };
        let chamber_k = match directives(text, "chamber_c").next() {
            Some((line, v)) => Some(
                v.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|t| (-80.0..=100.0).contains(t))
                    .map(|t| t + 273.15)
                    .ok_or_else(|| {
                        bad(
                            line,
                            format!("chamber_c = {v}: a temperature in [-80, 100] °C"),
                        )
                    })?,
            ),
            None => None,
        };
        let (series, parallel) = (f64::from(pack.0), f64::from(pack.1));
        let mut rows: Vec<(usize, [f64; 4])> = vec![];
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
            if let Some(&(_, [prev, ..])) = rows.last()
                && t <= prev
            {
                return Err(bad(
                    line,
                    format!("time_s = {t} does not increase (previous {prev})"),
                ));
            }
            let (i, u) = (i / parallel, u / series);
            if !(0.0..=10.0).contains(&u) {
                let hint = if pack == (1, 1) {
                    ": a pack's log? say its cells in a '# pack = 4S1P' line"
                } else {
                    ""
                };
                return Err(bad(
                    line,
                    format!(
                        "voltage_v = {} per cell is outside a cell's range [0, 10] V{hint}",
                        u
                    ),
                ));
            }
            if !(-60.0..=100.0).contains(&temp_c) {
                return Err(bad(
                    line,
                    format!("temperature_c = {temp_c} is outside [-60, 100] °C"),
                ));
            }
            rows.push((line, [t, i, u, temp_c]));
        }
        if rows.len() < 2 {
            return Err(bad(hline, "fewer than 2 data rows".into()));
        }
        // The log's typical spacing: the median step.
        let mut steps: Vec<f64> = rows.windows(2).map(|w| w[1].1[0] - w[0].1[0]).collect();
        steps.sort_by(f64::total_cmp);
        let typical = steps.get(steps.len() / 2).copied().unwrap_or(1.0);
        let mut d = Discharge::empty(path, pack);
        d.gap_charge_given = gap_charges.is_some();
        d.chamber_k = chamber_k;
        for &(line, [t, i, u, temp_c]) in &rows {
            let q = match (d.time_s.last(), d.current_a.last(), d.capacity_ah.last()) {
                (Some(&t0), Some(&i0), Some(&q0)) => {
                    let dt = t - t0;
                    if dt > GAP_MIN_S && dt > GAP_SPACINGS * typical {
                        let k = d.gaps.len();
                        d.gaps.push(d.time_s.len());
                        match &gap_charges {
                            Some(given) => *given.get(k).ok_or_else(|| {
                                bad(
                                    line,
                                    format!(
                                        "gap {} (time_s {t0} to {t}), but capacity_after_gaps_ah lists {}",
                                        k + 1,
                                        given.len()
                                    ),
                                )
                            })?,
                            None => q0,
                        }
                    } else {
                        q0 + 0.5 * (i0 + i) * dt / 3600.0
                    }
                }
                _ => 0.0,
            };
            d.time_s.push(t);
            d.current_a.push(i);
            d.voltage_v.push(u);
            d.temperature_k.push(temp_c + 273.15);
            d.capacity_ah.push(q);
        }
        if let Some(given) = &gap_charges
            && given.len() != d.gaps.len()
        {
            return Err(bad(
                hline,
                format!(
                    "capacity_after_gaps_ah lists {} charges, the log has {} gaps",
                    given.len(),
                    d.gaps.len()
                ),
            ));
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

    fn parse(text: &str) -> Result<Discharge, LineError> {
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
        let e = parse("time_s,current_a,voltage_v,temperature_c\n0,1,4,25\n1,1,16.8,25\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("16.8") && e.contains("# pack = 4S1P"), "{e}");
        let e =
            parse("# pack = 4x\ntime_s,current_a,voltage_v,temperature_c\n0,1,4,25\n1,1,4,25\n")
                .unwrap_err()
                .to_string();
        assert!(e.starts_with("log.csv:1:") && e.contains("4S2P"), "{e}");
        let e = parse("time_s,current_a,voltage_v,temperature_c\n0,1\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("log.csv:2:"), "{e}");
    }

    #[test]
    fn charge_counts_back_and_a_pack_log_reads_per_cell() {
        // 1 A for an hour, then 1 A of charge for half an hour: 0.5 A·h used.
        let d = parse("# pack = 4S2P\ntime_s,current_a,voltage_v,temperature_c\n0,2,16.4,25\n3600,2,15.2,25\n3601,-2,15.6,25\n5401,-2,16.0,25\n").unwrap();
        assert_eq!(d.pack, (4, 2));
        assert!((d.voltage_v[1] - 3.8).abs() < 1e-12);
        assert!((d.current_a[2] + 1.0).abs() < 1e-12);
        assert!(
            (d.capacity_ah[3] - 0.5).abs() < 1e-3,
            "{}",
            d.capacity_ah[3]
        );
    }

    #[test]
    fn a_gap_carries_no_charge_unless_the_file_gives_it() {
        let text = |given: &str| {
            let mut t = format!("{given}time_s,current_a,voltage_v,temperature_c\n");
            for k in 0..30 {
                t += &format!("{k},1,4,25\n");
            }
            for k in 0..30 {
                t += &format!("{},1,3.9,25\n", 4000 + k);
            }
            t
        };
        let d = parse(&text("")).unwrap();
        assert_eq!(d.gaps, vec![30]);
        assert!(!d.gap_charge_given);
        // Across the gap: nothing counted (29 s of 1 A before it).
        assert!((d.capacity_ah[30] - 29.0 / 3600.0).abs() < 1e-12);
        let d = parse(&text("# capacity_after_gaps_ah = 1.25\n")).unwrap();
        assert!(d.gap_charge_given);
        assert!((d.capacity_ah[30] - 1.25).abs() < 1e-12);
        assert!((d.capacity_ah[59] - (1.25 + 29.0 / 3600.0)).abs() < 1e-12);
        let e = parse(&text("# capacity_after_gaps_ah = 1.25, 2\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("lists 2 charges") && e.contains("1 gaps"), "{e}");
    }

    #[test]
    fn a_chamber_line_gives_the_ambient_and_a_bad_one_is_named() {
        let log = |head: &str| {
            format!(
                "{head}time_s,current_a,voltage_v,temperature_c
0,1,4,26
1,1,4,26
"
            )
        };
        assert_eq!(parse(&log("")).unwrap().chamber_k, None);
        let d = parse(&log("# chamber_c = -10
"))
        .unwrap();
        assert!((d.chamber_k.unwrap() - 263.15).abs() < 1e-9);
        // The column stays the cell's own.
        assert!((d.temperature_k[0] - 299.15).abs() < 1e-9);
        let e = parse(&log("# chamber_c = warm
"))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("chamber_c = warm") && e.contains("[-80, 100]"),
            "{e}"
        );
    }
}

#[cfg(test)]
mod data {
    use super::*;

    const DIR: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../host-cli/tests/fixtures/battery/"
    );

    #[test]
    fn the_panasonic_hppc_resumes_its_count_after_each_gap() {
        let d = Discharge::read(&Path::new(DIR).join("pan18650pf_25C_HPPC_derived.csv")).unwrap();
        assert_eq!(d.gaps.len(), 13);
        assert!(d.gap_charge_given);
        // The raw file's own charge counter ends at 2.773 A·h; counted from the pulses
        // alone (no gap charge) the rows give 1.369 A·h.
        let end = d.total_capacity_ah();
        assert!((end - 2.773).abs() < 0.05, "{end}");
    }

    #[test]
    fn the_panasonic_hwfet_keeps_its_regenerative_pulses() {
        let d = Discharge::read(&Path::new(DIR).join("pan18650pf_25C_HWFETa_derived.csv")).unwrap();
        let charging = d.current_a.iter().filter(|&&i| i < -0.1).count();
        assert!(charging > 100, "{charging}");
        assert!(d.gaps.is_empty());
        // Charge returned by regeneration makes the count fall somewhere.
        assert!(d.capacity_ah.windows(2).any(|w| w[1] < w[0]));
    }
}
