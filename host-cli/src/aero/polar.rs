//! Airfoil polars from Xfoil: the `PACC` file, and the fits of MODELS §8 — clmax, a
//! linear lift fit over α ∈ [−2°, 8°], a quadratic drag polar, and the points of best
//! cl/cd and cl^1.5/cd.

use anyhow::{Result, anyhow, bail};
use serde::{Deserialize, Serialize};

/// One Xfoil polar: α (deg), cl, cd, cm rows at one Reynolds and Mach number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Polar {
    pub name: String,
    pub reynolds: f64,
    pub mach: f64,
    pub rows: Vec<(f64, f64, f64, f64)>,
}

/// Xfoil's `PACC` output. Its `Re = 0.200 e 6` puts a space inside the number.
pub fn parse_pacc(text: &str, source: &str) -> Result<Polar> {
    let mut name = String::new();
    let (mut re, mut mach): (Option<f64>, Option<f64>) = (None, None);
    let mut rows = vec![];
    let mut in_table = false;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if let Some(n) = t.strip_prefix("Calculated polar for:") {
            name = n.trim().to_string();
        } else if t.starts_with("Mach =") && t.contains("Re =") {
            let first = |key: &str| -> Option<&str> {
                t[t.find(key)? + key.len()..].split_whitespace().next()
            };
            mach = first("Mach =").and_then(|m| m.parse().ok());
            // Everything between "Re =" and "Ncrit", spaces dropped: "0.200e6".
            re = t.find("Re =").and_then(|i| {
                let rest = &t[i + 4..];
                let end = rest.find("Ncrit").unwrap_or(rest.len());
                rest[..end]
                    .split_whitespace()
                    .collect::<String>()
                    .parse::<f64>()
                    .ok()
            });
        } else if t.starts_with("------") {
            in_table = true;
        } else if in_table && !t.is_empty() {
            let v: Vec<f64> = t
                .split_whitespace()
                .map(|w| w.parse::<f64>().ok().filter(|x| x.is_finite()))
                .collect::<Option<_>>()
                .ok_or_else(|| anyhow!("{source}:{}: not a polar row: '{t}'", i + 1))?;
            if v.len() < 5 {
                bail!(
                    "{source}:{}: a polar row has alpha CL CD CDp CM …, got {} numbers",
                    i + 1,
                    v.len()
                );
            }
            rows.push((v[0], v[1], v[2], v[4]));
        }
    }
    let reynolds = re.ok_or_else(|| anyhow!("{source}: no 'Re =' in the header"))?;
    if !(reynolds > 0.0 && reynolds < 1e9) {
        bail!("{source}: Reynolds number {reynolds} outside (0, 1e9)");
    }
    if rows.len() < 4 {
        bail!(
            "{source}: {} polar rows; the fit needs 4 or more",
            rows.len()
        );
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(Polar {
        name,
        reynolds,
        mach: mach.unwrap_or(0.0),
        rows,
    })
}

/// A polar row: α (deg), cl, cd, cm.
pub type Row = (f64, f64, f64, f64);

/// The fits of MODELS §8 on one polar.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fits {
    pub reynolds: f64,
    pub cl_max: f64,
    pub alpha_cl_max_deg: f64,
    /// `cl = lift_slope_per_deg·α + cl_at_zero_alpha` over α ∈ [−2°, 8°].
    pub lift_slope_per_deg: f64,
    pub cl_at_zero_alpha: f64,
    /// `cd = cd0 + k1·cl + k2·cl²` over the same points.
    pub cd0: f64,
    pub k1: f64,
    pub k2: f64,
    /// (α°, cl, cd, cl/cd) of the best glide ratio.
    pub best_cl_cd: (f64, f64, f64, f64),
    /// (α°, cl, cd, cl^1.5/cd) of the best endurance parameter.
    pub best_cl15_cd: (f64, f64, f64, f64),
}

impl Polar {
    /// The fits of §8; needs 4 or more points within α −2°…8°.
    pub fn fits(&self) -> Result<Fits> {
        let pts: Vec<_> = self
            .rows
            .iter()
            .filter(|r| (-2.0..=8.0).contains(&r.0))
            .collect();
        if pts.len() < 4 {
            bail!(
                "polar at Re {:.0}: {} points within α −2°…8°; the fits need 4",
                self.reynolds,
                pts.len()
            );
        }
        let lift: Vec<(f64, f64)> = pts.iter().map(|r| (r.0, r.1)).collect();
        let (slope, cl_at_zero_alpha, _) = crate::fit::line(&lift, 0.0)
            .ok_or_else(|| anyhow!("polar at Re {:.0}: no α spread to fit", self.reynolds))?;
        let drag: Vec<(f64, f64)> = pts.iter().map(|r| (r.1, r.2)).collect();
        let c = crate::fit::quadratic(&drag)
            .ok_or_else(|| anyhow!("polar at Re {:.0}: drag fit is singular", self.reynolds))?;
        let max_by = |f: &dyn Fn(&Row) -> f64| {
            self.rows
                .iter()
                .filter(|r| r.2 > 0.0 && r.1 > 0.0)
                .map(|r| (r.0, r.1, r.2, f(r)))
                .fold((f64::NAN, f64::NAN, f64::NAN, f64::NEG_INFINITY), |b, x| {
                    if x.3 > b.3 { x } else { b }
                })
        };
        let top = self
            .rows
            .iter()
            .fold((f64::NAN, f64::NEG_INFINITY), |b, r| {
                if r.1 > b.1 { (r.0, r.1) } else { b }
            });
        Ok(Fits {
            reynolds: self.reynolds,
            cl_max: top.1,
            alpha_cl_max_deg: top.0,
            lift_slope_per_deg: slope,
            cl_at_zero_alpha,
            cd0: c[0],
            k1: c[1],
            k2: c[2],
            best_cl_cd: max_by(&|r| r.1 / r.2),
            best_cl15_cd: max_by(&|r| r.1.powf(1.5) / r.2),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLARKY: &str = include_str!("../../tests/fixtures/xfoil/clarky_re200k.pol");

    #[test]
    fn reads_the_xfoil_fixture() {
        let p = parse_pacc(CLARKY, "clarky_re200k.pol").unwrap();
        assert_eq!(p.name, "CLARK Y AIRFOIL");
        assert_eq!(p.reynolds, 200_000.0);
        assert_eq!(p.mach, 0.0);
        // −4 … 14 in 0.5° steps is 37 rows; Xfoil did not converge at −3°, so 36.
        assert_eq!(p.rows.len(), 36);
        assert_eq!(p.rows[0], (-4.0, -0.0521, 0.01837, -0.0908));
    }

    #[test]
    fn fits_of_the_clark_y_fixture() {
        let f = parse_pacc(CLARKY, "x").unwrap().fits().unwrap();
        // Rows by hand: clmax 1.3968 at 12.5°; cl 0.1742 at −2° to 1.1919 at 8°.
        assert_eq!((f.cl_max, f.alpha_cl_max_deg), (1.3968, 12.5));
        assert!((f.lift_slope_per_deg - 0.1018).abs() < 0.003, "{f:?}");
        assert!(f.k2 > 0.0 && f.cd0 > 0.005 && f.cd0 < 0.02, "{f:?}");
        // Best cl/cd among the rows: 1.1919/0.01727 = 69.0 at 8°? The table decides:
        let best = parse_pacc(CLARKY, "x")
            .unwrap()
            .rows
            .iter()
            .map(|r| r.1 / r.2)
            .fold(0.0, f64::max);
        assert_eq!(f.best_cl_cd.3, best);
        assert!(
            f.best_cl15_cd.1 > f.best_cl_cd.1 - 1e-12,
            "endurance at higher cl"
        );
    }

    #[test]
    fn bad_polars_are_named() {
        assert!(
            parse_pacc("nothing here", "x.pol")
                .unwrap_err()
                .to_string()
                .contains("Re =")
        );
        let cut: String = CLARKY.lines().take(14).collect::<Vec<_>>().join("\n");
        let e = parse_pacc(&cut, "x.pol").unwrap_err().to_string();
        assert!(e.contains("polar rows"), "{e}");
    }
}
