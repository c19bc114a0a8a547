//! Xfoil's polar (`PACC`) file: α, cl, cd, cm rows at one Reynolds and Mach number.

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

#[cfg(test)]
mod tests {
    use super::*;

    const CLARKY: &str = include_str!("../../../host-cli/tests/fixtures/xfoil/clarky_re200k.pol");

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
