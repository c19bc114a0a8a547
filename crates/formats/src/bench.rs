//! Thrust-stand logs: the Tyto Robotics / RCbenchmark CSV export (every value quoted,
//! headers `Name (unit)`: `Throttle (µs)`, `Rotation speed (rpm)`, `Thrust (kgf)`,
//! `Torque (N⋅m)`, `Voltage (V)`, `Current (A)`, …) and a plain CSV whose headers name the
//! quantity and its unit the project's way (`throttle_us`, `rpm`, `thrust_n`,
//! `torque_nm`, `voltage_v`, `current_a`, optional `time_s` and `airspeed_m_s` for a
//! wind-tunnel run). Units are read from each header, never assumed; an unknown one is an
//! error naming the column.
//!
//! What a stand's export carries besides the steps, and what becomes of it (each counted
//! in [`BenchLog::counts`]):
//! - idle rows (the motor not turning: 0 rpm, the load cells' offsets) are dropped;
//! - small negative readings on a running row (a load cell's zero offset, −0.0003 kgf) are
//!   read as zero; a column negative on most running rows is an error (a reversed cell);
//! - the same throttle step recorded more than once is averaged into one row;
//! - rows come out sorted by throttle (two of the Tyto files sweep downwards).

use crate::lines::LineError;
use crate::units;
use std::path::{Path, PathBuf};

/// How the throttle column is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrottleUnit {
    /// The ESC's command pulse, µs (1000 idle … 2000 full on a default ESC).
    Microseconds,
    /// A fraction of full throttle, 0..1 (a `%` column divided by 100).
    Fraction,
}

/// One throttle step, SI.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BenchRow {
    pub time_s: Option<f64>,
    /// In the log's [`ThrottleUnit`].
    pub throttle: f64,
    pub rpm: f64,
    pub thrust_n: f64,
    pub torque_nm: Option<f64>,
    /// The ESC's input (bus) voltage, V.
    pub voltage_v: f64,
    /// The ESC's input current, A.
    pub current_a: f64,
    pub airspeed_m_s: Option<f64>,
}

/// What reading the log did besides the steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct BenchCounts {
    pub data_rows: usize,
    pub idle_rows: usize,
    /// Negative readings of thrust, torque or current on running rows, read as 0.
    pub negative_zeroed: usize,
    /// Rows averaged into another of the same throttle.
    pub repeated_merged: usize,
    /// Whether the log ran its sweep from high throttle to low.
    pub descending: bool,
}

/// One bench run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BenchLog {
    pub path: PathBuf,
    /// "tyto" (headers `Name (unit)`) or "plain" (`name_unit`).
    pub format: &'static str,
    pub throttle_unit: ThrottleUnit,
    pub rows: Vec<BenchRow>,
    pub counts: BenchCounts,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Time,
    Throttle,
    Rpm,
    Thrust,
    Torque,
    Voltage,
    Current,
    Airspeed,
}

/// A recognised column: what it holds and the factor to SI (the throttle's unit aside).
#[derive(Debug, Clone, Copy)]
struct Column {
    quantity: Quantity,
    index: usize,
    factor: f64,
}

/// One CSV line's fields, double quotes honoured, trimmed.
fn fields(line: &str) -> Vec<String> {
    crate::regress::split_csv_line(line)
        .iter()
        .map(|f| f.trim().to_string())
        .collect()
}

/// (name, unit) of a header: `Thrust (kgf)` or `thrust_kgf`; the name lower-case.
fn name_and_unit(header: &str) -> (String, String, bool) {
    let h = header.trim();
    if let (Some(open), true) = (h.rfind('('), h.ends_with(')')) {
        let name = h[..open].trim().to_lowercase();
        let unit = h[open + 1..h.len() - 1].trim().to_string();
        return (name, unit, true);
    }
    let lower = h.to_lowercase();
    for name in [
        "airspeed", "throttle", "thrust", "torque", "voltage", "current", "time",
    ] {
        if let Some(rest) = lower.strip_prefix(name) {
            return (
                name.to_string(),
                rest.trim_start_matches('_').to_string(),
                false,
            );
        }
    }
    if lower == "rpm" {
        return ("rpm".into(), "rpm".into(), false);
    }
    (lower, String::new(), false)
}

/// The factor that takes `unit` to SI for a quantity, by the project's unit parsers
/// (so a bench file knows every unit the command line does), plus the plain CSV's
/// run-together spellings (`nm`, `m_s`).
fn factor(q: Quantity, unit: &str) -> Result<f64, String> {
    let u = unit.trim();
    let one = |f: fn(&str) -> Result<f64, String>, u: &str| f(&format!("1 {u}"));
    match q {
        Quantity::Time => match u {
            "s" | "" => Ok(1.0),
            "ms" => Ok(1e-3),
            "min" => Ok(60.0),
            _ => Err(format!("unknown unit '{u}'; use one of: s, ms, min")),
        },
        Quantity::Throttle => match u {
            "µs" | "μs" | "us" => Ok(1.0),
            "%" | "pct" => Ok(0.01),
            "" | "fraction" => Ok(1.0),
            _ => Err(format!("unknown unit '{u}'; use one of: µs, us, %, pct")),
        },
        Quantity::Rpm => match u {
            "rpm" | "" => Ok(1.0),
            "rad/s" | "rad_s" => Ok(30.0 / std::f64::consts::PI),
            "hz" | "Hz" | "rps" => Ok(60.0),
            _ => Err(format!("unknown unit '{u}'; use one of: rpm, rad/s, Hz")),
        },
        Quantity::Thrust => one(units::force_n, if u == "n" { "N" } else { u }),
        Quantity::Torque => units::torque_nm(&format!("1 {u}")),
        Quantity::Voltage => match u {
            "V" | "v" => Ok(1.0),
            "mV" | "mv" => Ok(1e-3),
            _ => Err(format!("unknown unit '{u}'; use one of: V, mV")),
        },
        Quantity::Current => match u {
            "A" | "a" => Ok(1.0),
            "mA" | "ma" => Ok(1e-3),
            _ => Err(format!("unknown unit '{u}'; use one of: A, mA")),
        },
        Quantity::Airspeed => one(
            units::speed_m_s,
            match u {
                "m_s" => "m/s",
                "ft_s" => "ft/s",
                "km_h" => "km/h",
                other => other,
            },
        ),
    }
}

fn quantity_of(name: &str) -> Option<Quantity> {
    Some(match name {
        "time" => Quantity::Time,
        "throttle" => Quantity::Throttle,
        "rotation speed" | "rpm" | "motor speed" => Quantity::Rpm,
        "thrust" => Quantity::Thrust,
        "torque" => Quantity::Torque,
        "voltage" => Quantity::Voltage,
        "current" => Quantity::Current,
        "airspeed" | "air speed" => Quantity::Airspeed,
        _ => return None,
    })
}

impl BenchLog {
    pub fn load(path: &Path) -> Result<Self, LineError> {
        let text = crate::lines::read(path)?;
        Self::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<Self, LineError> {
        let bad = |line: usize, msg: String| LineError::Bad {
            path: path.display().to_string(),
            line,
            msg,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (header_line, header) = lines.next().ok_or_else(|| bad(1, "no header row".into()))?;
        let mut columns: Vec<Column> = vec![];
        let mut tyto = false;
        let mut throttle_unit = ThrottleUnit::Microseconds;
        for (index, h) in fields(header).iter().enumerate() {
            let (name, unit, parenthesised) = name_and_unit(h);
            let Some(quantity) = quantity_of(&name) else {
                continue;
            };
            if columns.iter().any(|c| c.quantity == quantity) {
                continue; // e.g. a second "Voltage" of another sensor: the first is the bus
            }
            tyto |= parenthesised;
            let factor = factor(quantity, &unit)
                .map_err(|e| bad(header_line + 1, format!("column '{h}': {e}")))?;
            if quantity == Quantity::Throttle
                && matches!(unit.as_str(), "%" | "pct" | "" | "fraction")
            {
                throttle_unit = ThrottleUnit::Fraction;
            }
            columns.push(Column {
                quantity,
                index,
                factor,
            });
        }
        let find = |q: Quantity| columns.iter().find(|c| c.quantity == q).copied();
        let need = |q: Quantity, what: &str| {
            find(q).ok_or_else(|| {
                bad(
                    header_line + 1,
                    format!("no {what} column (headers: {})", header.trim()),
                )
            })
        };
        let throttle = need(Quantity::Throttle, "throttle (µs or %)")?;
        let rpm = need(Quantity::Rpm, "rotation speed (rpm)")?;
        let thrust = need(Quantity::Thrust, "thrust")?;
        let voltage = need(Quantity::Voltage, "voltage")?;
        let current = need(Quantity::Current, "current")?;
        let (torque, time, airspeed) = (
            find(Quantity::Torque),
            find(Quantity::Time),
            find(Quantity::Airspeed),
        );
        let mut counts = BenchCounts::default();
        let mut rows: Vec<(usize, BenchRow)> = vec![];
        for (n, line) in lines {
            let f = fields(line);
            let value = |c: Column| -> Result<f64, LineError> {
                let raw = f.get(c.index).map(String::as_str).unwrap_or("");
                let v: f64 = raw.parse().map_err(|_| {
                    bad(
                        n + 1,
                        format!("column {} holds '{raw}', not a number", c.index + 1),
                    )
                })?;
                if !v.is_finite() {
                    return Err(bad(n + 1, format!("column {} is not finite", c.index + 1)));
                }
                Ok(v * c.factor)
            };
            let optional = |c: Option<Column>| c.map(value).transpose();
            counts.data_rows += 1;
            let row = BenchRow {
                time_s: optional(time)?,
                throttle: value(throttle)?,
                rpm: value(rpm)?,
                thrust_n: value(thrust)?,
                torque_nm: optional(torque)?,
                voltage_v: value(voltage)?,
                current_a: value(current)?,
                airspeed_m_s: optional(airspeed)?,
            };
            if row.rpm <= 0.0 {
                counts.idle_rows += 1;
                continue;
            }
            if row.voltage_v <= 0.0 {
                return Err(bad(
                    n + 1,
                    format!(
                        "bus voltage {} V on a running row: must be > 0",
                        row.voltage_v
                    ),
                ));
            }
            rows.push((n + 1, row));
        }
        if rows.is_empty() {
            return Err(bad(
                header_line + 1,
                format!("no running rows (rpm > 0) among {}", counts.data_rows),
            ));
        }
        // A column negative on most running rows is mounted or wired backwards; a few
        // small negatives are a sensor's zero offset.
        let columns_checked: [(&str, Reading); 3] = [
            ("thrust", |r| Some(&mut r.thrust_n)),
            ("torque", |r| r.torque_nm.as_mut()),
            ("current", |r| Some(&mut r.current_a)),
        ];
        for (name, get) in columns_checked {
            let negative = rows
                .iter_mut()
                .filter_map(|(_, r)| get(r).map(|v| *v < 0.0))
                .filter(|&neg| neg)
                .count();
            if 2 * negative > rows.len() {
                return Err(bad(
                    header_line + 1,
                    format!(
                        "{name} is negative on {negative} of {} running rows: is the sensor reversed?",
                        rows.len()
                    ),
                ));
            }
            for (_, r) in &mut rows {
                if let Some(v) = get(r).filter(|v| **v < 0.0) {
                    *v = 0.0;
                    counts.negative_zeroed += 1;
                }
            }
        }
        counts.descending = rows
            .first()
            .zip(rows.last())
            .is_some_and(|(a, b)| a.1.throttle > b.1.throttle);
        rows.sort_by(|a, b| a.1.throttle.total_cmp(&b.1.throttle).then(a.0.cmp(&b.0)));
        let mut merged: Vec<(BenchRow, usize)> = vec![];
        for (_, r) in rows {
            match merged.last_mut() {
                Some((m, k)) if m.throttle == r.throttle => {
                    *m = mean(m, *k, &r);
                    *k += 1;
                    counts.repeated_merged += 1;
                }
                _ => merged.push((r, 1)),
            }
        }
        Ok(BenchLog {
            path: path.to_path_buf(),
            format: if tyto { "tyto" } else { "plain" },
            throttle_unit,
            rows: merged.into_iter().map(|m| m.0).collect(),
            counts,
        })
    }
}

/// One reading of a row, where the log has it.
type Reading = fn(&mut BenchRow) -> Option<&mut f64>;

/// The running mean of `k` rows `m` and one more `r`.
fn mean(m: &BenchRow, k: usize, r: &BenchRow) -> BenchRow {
    let w = 1.0 / (k as f64 + 1.0);
    let avg = |a: f64, b: f64| a + (b - a) * w;
    let opt = |a: Option<f64>, b: Option<f64>| a.zip(b).map(|(a, b)| avg(a, b));
    BenchRow {
        time_s: opt(m.time_s, r.time_s),
        throttle: m.throttle,
        rpm: avg(m.rpm, r.rpm),
        thrust_n: avg(m.thrust_n, r.thrust_n),
        torque_nm: opt(m.torque_nm, r.torque_nm),
        voltage_v: avg(m.voltage_v, r.voltage_v),
        current_a: avg(m.current_a, r.current_a),
        airspeed_m_s: opt(m.airspeed_m_s, r.airspeed_m_s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "\"Time (s)\",\"Throttle (µs)\",\"Rotation speed (rpm)\",\"Thrust (kgf)\",\"Torque (N⋅m)\",\"Voltage (V)\",\"Current (A)\",\"Electrical power (W)\"";

    #[test]
    fn a_tyto_export_in_si_with_idle_rows_and_offsets_counted() {
        let text = format!(
            "{HEADER}\n\"0.3\",\"1000\",\"0\",\"0.0004\",\"-0.00006\",\"24.44\",\"-0.0002\",\"0.005\"\n\
             \"9.1\",\"1500\",\"4000\",\"1.0\",\"0.2\",\"24.0\",\"5.0\",\"120\"\n\
             \"4.1\",\"1150\",\"1064\",\"-0.0001\",\"0.014\",\"24.4\",\"0.19\",\"4.6\""
        );
        let b = BenchLog::parse(&text, Path::new("t.csv")).unwrap();
        assert_eq!(b.format, "tyto");
        assert_eq!(b.throttle_unit, ThrottleUnit::Microseconds);
        assert_eq!(b.rows.len(), 2);
        assert_eq!(b.counts.idle_rows, 1);
        assert_eq!(b.counts.negative_zeroed, 1);
        assert!(b.counts.descending);
        let (lo, hi) = (&b.rows[0], &b.rows[1]);
        assert_eq!((lo.throttle, lo.thrust_n), (1150.0, 0.0));
        assert!((hi.thrust_n - 9.806_65).abs() < 1e-12);
        assert_eq!(
            (hi.torque_nm, hi.voltage_v, hi.current_a),
            (Some(0.2), 24.0, 5.0)
        );
    }

    #[test]
    fn a_plain_csv_with_its_own_units_and_a_repeated_step() {
        let text = "time_s,throttle_pct,rpm,thrust_g,torque_nm,voltage_v,current_ma,airspeed_kt\n\
                    0,50,3000,500,0.1,12.0,4000,10\n\
                    5,50,3100,520,0.11,11.9,4200,10\n\
                    10,80,5000,1200,0.3,11.5,12000,10\n";
        let b = BenchLog::parse(text, Path::new("p.csv")).unwrap();
        assert_eq!(
            (b.format, b.throttle_unit),
            ("plain", ThrottleUnit::Fraction)
        );
        assert_eq!((b.rows.len(), b.counts.repeated_merged), (2, 1));
        let r = &b.rows[0];
        assert!((r.throttle - 0.5).abs() < 1e-12 && (r.rpm - 3050.0).abs() < 1e-9);
        assert!((r.thrust_n - 0.510 * 9.806_65).abs() < 1e-9, "{r:?}");
        assert!((r.current_a - 4.1).abs() < 1e-12);
        assert!((r.airspeed_m_s.unwrap() - 10.0 * 1852.0 / 3600.0).abs() < 1e-9);
    }

    /// The six Tyto exports of the 16×5.4 propeller: each file's idle row dropped, the
    /// two downward sweeps sorted, and the maximum-thrust point as the data's provenance
    /// lists it.
    #[test]
    fn the_six_tyto_runs() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../host-cli/tests/fixtures/bench/tyto_16x5.4");
        // (motor, running rows, descending, max thrust kgf, its rpm, torque N·m, current A)
        let expected = [
            ("NeuMotor_3819", 20, false, 3.947, 7589.0, 0.773, 33.5),
            (
                "T-Motor_Antigravity_5008-170",
                20,
                true,
                0.974,
                3908.0,
                0.191,
                3.79,
            ),
            ("T-Motor_MN501S-240", 20, true, 2.057, 5606.0, 0.405, 11.1),
            ("T-motor_4014_330_kv", 18, false, 2.564, 6337.0, 0.499, 17.5),
            ("T-motor_U5_KV400", 16, false, 2.979, 6787.0, 0.578, 24.3),
            ("T-motor_U7_490kv", 13, false, 4.404, 7904.0, 0.848, 38.1),
        ];
        for (motor, n, descending, kgf, rpm, torque, amps) in expected {
            let b = BenchLog::load(&dir.join(format!("T-motor_16x54_static_{motor}.csv"))).unwrap();
            assert_eq!(b.format, "tyto");
            assert_eq!((b.rows.len(), b.counts.idle_rows), (n, 1), "{motor}");
            assert_eq!(b.counts.descending, descending, "{motor}");
            assert!(b.rows.windows(2).all(|w| w[0].throttle < w[1].throttle));
            let top = b
                .rows
                .iter()
                .max_by(|a, b| a.thrust_n.total_cmp(&b.thrust_n))
                .unwrap();
            assert!(
                (top.thrust_n / 9.806_65 - kgf).abs() < 0.0005,
                "{motor} {top:?}"
            );
            assert!((top.rpm - rpm).abs() < 0.5, "{motor}");
            assert!((top.torque_nm.unwrap() - torque).abs() < 0.0005, "{motor}");
            assert!((top.current_a - amps).abs() < 0.05, "{motor}");
        }
    }

    #[test]
    fn bad_input_names_the_column_and_the_line() {
        let e = |t: &str| {
            BenchLog::parse(t, Path::new("x.csv"))
                .unwrap_err()
                .to_string()
        };
        let m = e("throttle_us,rpm,thrust_lbs,voltage_v,current_a\n1500,3000,1,12,3\n");
        assert!(m.contains("thrust_lbs") && m.contains("lbf"), "{m}");
        let m = e("throttle_us,rpm,voltage_v,current_a\n1500,3000,12,3\n");
        assert!(m.contains("no thrust column"), "{m}");
        let m = e("throttle_us,rpm,thrust_n,voltage_v,current_a\n1500,3000,x,12,3\n");
        assert!(m.contains("x.csv:2") && m.contains("'x'"), "{m}");
        let m = e(
            "throttle_us,rpm,thrust_n,voltage_v,current_a\n1500,3000,-5,12,3\n1600,3500,-6,12,4\n",
        );
        assert!(m.contains("thrust is negative on 2 of 2"), "{m}");
        let m = e("throttle_us,rpm,thrust_n,voltage_v,current_a\n1000,0,0,12,0\n");
        assert!(m.contains("no running rows"), "{m}");
    }
}
