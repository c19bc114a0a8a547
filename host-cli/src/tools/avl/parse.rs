//! AVL's text output, as the executable writes it (`FT`, `ST`, the eigenvalue listing):
//! `key = value` pairs in fixed-format Fortran, where a value may touch its label
//! (`CDind = 0.0028320`), keys carry primes (`Cl'tot`) and exponents are `E` (or `D`).

use anyhow::{Result, anyhow};
use std::collections::BTreeMap;

/// Every `key = number` pair of a listing, in order; the first of a repeated key wins.
pub fn pairs(text: &str) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    for line in text.lines() {
        let mut rest = line;
        while let Some(eq) = rest.find('=') {
            let key = rest[..eq]
                .split_whitespace()
                .last()
                .unwrap_or("")
                .trim_start_matches('|')
                .to_string();
            let after = rest[eq + 1..].trim_start();
            let num: String = after
                .chars()
                .take_while(|c| {
                    c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'E' | 'e' | 'D' | 'd')
                })
                .collect();
            if let Ok(v) = num.replace(['D', 'd'], "E").parse::<f64>()
                && !key.is_empty()
            {
                out.entry(key).or_insert(v);
            }
            rest = &after[num.len().min(after.len())..];
        }
    }
    out
}

/// The `FT` listing's totals: Alpha, CLtot, CDind, CDff, Cmtot, e and every control's
/// deflection (lines `name = value` with no other pair on them).
#[derive(Debug, Clone, PartialEq)]
pub struct TotalForces {
    pub alpha_deg: f64,
    pub cl: f64,
    pub cdi: f64,
    pub cdff: f64,
    pub cm: f64,
    pub e: f64,
    pub controls: BTreeMap<String, f64>,
}

pub fn total_forces(text: &str) -> Result<TotalForces> {
    let p = pairs(text);
    let get = |k: &str| {
        p.get(k)
            .copied()
            .ok_or_else(|| anyhow!("AVL FT output: no '{k} =' value"))
    };
    let mut controls = BTreeMap::new();
    for line in text.lines() {
        let t = line.trim();
        let Some((name, v)) = t.split_once('=').filter(|_| t.matches('=').count() == 1) else {
            continue;
        };
        let name = name.trim();
        let is_control_name = name.chars().next().is_some_and(|c| c.is_ascii_lowercase())
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if let (true, Ok(v)) = (is_control_name, v.trim().parse::<f64>()) {
            controls.entry(name.to_string()).or_insert(v);
        }
    }
    Ok(TotalForces {
        alpha_deg: get("Alpha")?,
        cl: get("CLtot")?,
        cdi: get("CDind")?,
        cdff: get("CDff")?,
        cm: get("Cmtot")?,
        e: get("e")?,
        controls,
    })
}

/// The `ST` listing: every derivative by AVL's name (CLa, Cma, Clb, …, CLd01, …) and the
/// neutral point `Xnp` (m).
pub fn stability(text: &str) -> Result<(BTreeMap<String, f64>, f64)> {
    let p = pairs(text);
    let xnp = p
        .get("Xnp")
        .copied()
        .ok_or_else(|| anyhow!("AVL ST output: no 'Xnp =' (neutral point)"))?;
    Ok((p, xnp))
}

/// The eigenvalue listing of `MODE`/`W`: (real, imaginary) per mode, 1/s.
pub fn eigenvalues(text: &str) -> Result<Vec<(f64, f64)>> {
    let mut out = vec![];
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let v: Vec<f64> = t
            .split_whitespace()
            .map(|w| w.replace(['D', 'd'], "E").parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| anyhow!("AVL eigenvalues:{}: not numbers: '{t}'", i + 1))?;
        match v.as_slice() {
            [_case, re, im] => out.push((*re, *im)),
            _ => {
                return Err(anyhow!(
                    "AVL eigenvalues:{}: expected case, real, imaginary",
                    i + 1
                ));
            }
        }
    }
    Ok(out)
}

/// The `FS` listing's strips of the first surface: (Yle m, chord m, cl).
pub fn strips(text: &str) -> Result<Vec<(f64, f64, f64)>> {
    let mut out = vec![];
    let mut in_table = false;
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with("j ") && t.contains("Yle") && t.contains("cl ") {
            if !out.is_empty() {
                break; // the next surface (the YDUPLICATE image)
            }
            in_table = true;
            continue;
        }
        if !in_table {
            continue;
        }
        let v: Option<Vec<f64>> = t.split_whitespace().map(|w| w.parse().ok()).collect();
        match v {
            Some(v) if v.len() >= 10 => out.push((v[2], v[4], v[9])),
            _ if !out.is_empty() => in_table = false,
            _ => {}
        }
    }
    if out.is_empty() {
        return Err(anyhow!("AVL FS output: no strip table"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FT: &str = include_str!("../../../tests/fixtures/avl/trim_V25_ft.txt");
    const ST: &str = include_str!("../../../tests/fixtures/avl/trim_V25_st.txt");
    const EIG: &str = include_str!("../../../tests/fixtures/avl/trim_V25_eig.txt");
    const FS: &str = include_str!("../../../tests/fixtures/avl/trim_V25_fs.txt");

    #[test]
    fn strips_of_the_first_surface() {
        let s = strips(FS).unwrap();
        assert_eq!(s.len(), 26);
        assert_eq!(s[0], (0.0012, 0.4098, 0.2211));
        assert!(s.iter().all(|t| t.0 > 0.0), "the starboard wing only");
    }

    #[test]
    fn total_forces_of_the_fixture() {
        let f = total_forces(FT).unwrap();
        assert_eq!(f.alpha_deg, 3.31020);
        assert_eq!(f.cl, 0.26269);
        assert_eq!(f.cdi, 0.0028320);
        assert_eq!(f.cdff, 0.0025592);
        assert_eq!(f.cm, -0.0);
        assert_eq!(f.e, 0.9666);
        assert_eq!(f.controls.get("elevon"), Some(&2.72668));
        assert_eq!(f.controls.get("aileron"), Some(&0.0));
        assert_eq!(f.controls.len(), 2);
    }

    #[test]
    fn primes_and_touching_values() {
        let p =
            pairs("  Cl'tot =  -0.00010   CDind = 0.0028320\n x' mom.  Cl'|    Cla =  -0.000005");
        assert_eq!(p["Cl'tot"], -0.0001);
        assert_eq!(p["CDind"], 0.002832);
        assert_eq!(p["Cla"], -0.000005);
    }

    #[test]
    fn stability_derivatives_and_neutral_point() {
        let (d, xnp) = stability(ST).unwrap();
        assert_eq!(xnp, 0.227136);
        assert_eq!(d["CLa"], 4.804987);
        assert_eq!(d["Cma"], -0.476567);
        assert_eq!(d["Cmq"], -1.617911);
        assert_eq!(d["Cmd01"], -0.010755);
        assert_eq!(d["CDffd01"], 0.000554);
    }

    #[test]
    fn eigenvalues_of_the_fixture() {
        let e = eigenvalues(EIG).unwrap();
        assert_eq!(e.len(), 8);
        assert_eq!(e[0], (-13.221828, 0.0));
        assert_eq!(e[3], (-0.92071667e-2, 1.5073797));
        assert!(eigenvalues("1 2").is_err());
    }
}
