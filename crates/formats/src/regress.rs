//! Reduced-order component models: power laws fitted in log space on the component
//! data shipped in `tables/components/`, each with its source, valid input ranges and
//! R² on training rows and on held-out rows (every fourth row, not fitted).

use anyhow::{Result, anyhow};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

const MOTORS_CSV: &str = include_str!("../../../tables/components/motors_kv_r_mass.csv");
const U7_CSV: &str = include_str!("../../../tables/components/tmotor_u7_params.csv");

/// `y = exp(c0) · x1^c1 · x2^c2 …`, fitted by least squares on `ln y`.
#[derive(Debug, Clone, Serialize)]
pub struct PowerLaw {
    pub name: &'static str,
    pub output: &'static str,
    pub inputs: Vec<&'static str>,
    pub source: &'static str,
    /// `[c0, c1, …]`: `ln y = c0 + Σ ci·ln xi`.
    pub coefficients: Vec<f64>,
    /// Per input, the (min, max) of the fitted data: outside it the model extrapolates.
    pub ranges: Vec<(f64, f64)>,
    pub train_points: usize,
    pub test_points: usize,
    /// R² of `ln y` on the fitted rows and on the held-out rows (None when too few).
    pub r2_train: f64,
    pub r2_test: Option<f64>,
}

fn r2(y: &[f64], pred: &[f64]) -> f64 {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let ss_tot: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    let ss_res: f64 = y.iter().zip(pred).map(|(v, p)| (v - p).powi(2)).sum();
    1.0 - ss_res / ss_tot
}

impl PowerLaw {
    /// Fits on rows `(x…, y)`, holding out every fourth row when `hold_out`.
    fn fit(
        name: &'static str,
        output: &'static str,
        inputs: Vec<&'static str>,
        source: &'static str,
        rows: &[(Vec<f64>, f64)],
        hold_out: bool,
    ) -> Result<Self> {
        let (test, train): (Vec<_>, Vec<_>) = rows
            .iter()
            .enumerate()
            .partition(|(i, _)| hold_out && i % 4 == 3);
        let train: Vec<&(Vec<f64>, f64)> = train.into_iter().map(|(_, r)| r).collect();
        let test: Vec<&(Vec<f64>, f64)> = test.into_iter().map(|(_, r)| r).collect();
        let k = inputs.len() + 1;
        if train.len() < k {
            return Err(anyhow!(
                "{name}: {} rows cannot fit {k} coefficients",
                train.len()
            ));
        }
        let design = |set: &[&(Vec<f64>, f64)]| {
            DMatrix::from_fn(set.len(), k, |i, j| {
                if j == 0 { 1.0 } else { set[i].0[j - 1].ln() }
            })
        };
        let a = design(&train);
        let y = DVector::from_iterator(train.len(), train.iter().map(|r| r.1.ln()));
        let coef = tailless_lsq::linear(&a, &y).map_err(|e| anyhow!("{name}: {e}"))?;
        let pred = &a * &coef;
        let r2_train = r2(y.as_slice(), pred.as_slice());
        let r2_test = (test.len() >= 3).then(|| {
            let at = design(&test);
            let yt: Vec<f64> = test.iter().map(|r| r.1.ln()).collect();
            r2(&yt, (&at * &coef).as_slice())
        });
        let ranges = (0..inputs.len())
            .map(|j| {
                rows.iter()
                    .map(|r| r.0[j])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    })
            })
            .collect();
        Ok(Self {
            name,
            output,
            inputs,
            source,
            coefficients: coef.iter().copied().collect(),
            ranges,
            train_points: train.len(),
            test_points: test.len(),
            r2_train,
            r2_test,
        })
    }

    /// The model's value, and a warning per input outside the fitted range.
    pub fn predict(&self, x: &[f64]) -> (f64, Vec<String>) {
        let mut ln = self.coefficients[0];
        let mut warnings = vec![];
        for (j, (&v, &(lo, hi))) in x.iter().zip(&self.ranges).enumerate() {
            ln += self.coefficients[j + 1] * v.ln();
            if v < lo || v > hi {
                warnings.push(format!(
                    "{}: {} = {v} is outside the fitted range [{lo}, {hi}]: extrapolated",
                    self.name, self.inputs[j]
                ));
            }
        }
        (ln.exp(), warnings)
    }
}

fn csv_rows(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let rows = lines.map(split_csv_line).collect();
    (header, rows)
}

/// Splits one CSV line, honouring double quotes (motor names contain commas).
pub(crate) fn split_csv_line(line: &str) -> Vec<String> {
    let mut out = vec![];
    let mut cur = String::new();
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Winding resistance (Ω) from Kv (RPM/V) and mass (kg): `R ∝ Kv^b·m^c`. At one frame
/// size R goes as 1/Kv² (turns²), and bigger motors have lower R.
pub fn motor_resistance() -> Result<PowerLaw> {
    let (h, rows) = csv_rows(MOTORS_CSV);
    let col = |n: &str| {
        h.iter()
            .position(|c| c == n)
            .ok_or_else(|| anyhow!("motors csv: no column {n}"))
    };
    let (kv, r, m1, m2) = (
        col("kv_rpm_per_V")?,
        col("internal_resistance_mohm")?,
        col("weight_incl_cable_g")?,
        col("weight_excl_cable_g")?,
    );
    let num = |row: &[String], i: usize| {
        row.get(i)
            .and_then(|s| s.trim().parse::<f64>().ok())
            .filter(|v| *v > 0.0)
    };
    let data: Vec<(Vec<f64>, f64)> = rows
        .iter()
        .filter_map(|row| {
            let mass_g = num(row, m1).or_else(|| num(row, m2))?;
            Some((vec![num(row, kv)?, mass_g / 1000.0], num(row, r)? / 1000.0))
        })
        .collect();
    PowerLaw::fit(
        "motor resistance",
        "resistance_ohm",
        vec!["kv_rpm_per_v", "mass_kg"],
        "tables/components/motors_kv_r_mass.csv (marc-frank/motor-database: T-Motor and FPV motors)",
        &data,
        true,
    )
}

/// No-load current (A) from Kv (RPM/V): three T-Motor U7 windings only, so no
/// held-out check; a rough guide for motors of that class.
pub fn motor_no_load_current() -> Result<PowerLaw> {
    let (_, rows) = csv_rows(U7_CSV);
    let data: Vec<(Vec<f64>, f64)> = rows
        .iter()
        .filter_map(|r| Some((vec![r.get(1)?.parse().ok()?], r.get(2)?.parse().ok()?)))
        .collect();
    PowerLaw::fit(
        "motor no-load current",
        "no_load_current_a",
        vec!["kv_rpm_per_v"],
        "tables/components/tmotor_u7_params.csv (T-Motor U7 KV280/420/490 spec sheets)",
        &data,
        false,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resistance_fit_is_physical_and_generalises() {
        let f = motor_resistance().unwrap();
        assert_eq!(f.train_points + f.test_points, 48);
        // R falls with Kv (about 1/Kv across frame sizes; 1/Kv² within one) and with mass.
        assert!(
            f.coefficients[1] < -0.8 && f.coefficients[1] > -2.5,
            "{:?}",
            f.coefficients
        );
        assert!(f.coefficients[2] < 0.0);
        // Measured: 0.784 on 36 rows, 0.845 on the 12 held out.
        assert!(f.r2_train > 0.75, "{}", f.r2_train);
        assert!(f.r2_test.unwrap() > 0.6, "{:?}", f.r2_test);
        let (_, w) = f.predict(&[465.0, 0.3]);
        assert!(w.is_empty());
        let (_, w) = f.predict(&[50_000.0, 0.3]);
        assert_eq!(w.len(), 1);
    }

    #[test]
    fn quoted_names_keep_their_commas() {
        assert_eq!(split_csv_line(r#"a,"b, c",3"#), vec!["a", "b, c", "3"]);
    }
}
