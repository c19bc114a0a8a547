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

/// One eigenmode as `MODE` → `N` prints it on stdout: eigenvalue (1/s) and the magnitude
/// of each eigenvector component, in AVL's state order u w q θ v p r φ x y z ψ.
pub type ModeVector = (f64, f64, [f64; 12]);

/// Every mode listing on stdout (one per `N`), each mode with its eigenvector: the
/// `mode k:  re  im` line and the four lines `u : re im  v : re im  x : re im` … under it.
pub fn mode_vectors(stdout: &str) -> Vec<Vec<ModeVector>> {
    const ORDER: [&str; 12] = [
        "u", "w", "q", "the", "v", "p", "r", "phi", "x", "y", "z", "psi",
    ];
    let mut listings: Vec<Vec<ModeVector>> = vec![];
    let mut lines = stdout.lines();
    while let Some(line) = lines.next() {
        let t = line.trim();
        let Some(rest) = t.strip_prefix("mode ") else {
            continue;
        };
        let Some((k, vals)) = rest.split_once(':') else {
            continue;
        };
        let nums: Vec<f64> = vals
            .split_whitespace()
            .filter_map(|w| w.parse().ok())
            .collect();
        let (Ok(k), [re, im]) = (k.trim().parse::<usize>(), nums.as_slice()) else {
            continue;
        };
        let mut mags = [f64::NAN; 12];
        for row in lines.by_ref().take(4) {
            let spaced = row.replace(':', " : ");
            let toks: Vec<&str> = spaced.split_whitespace().collect();
            for w in toks.windows(4) {
                if w[1] != ":" {
                    continue;
                }
                if let (Some(i), Ok(a), Ok(b)) = (
                    ORDER.iter().position(|n| *n == w[0]),
                    w[2].parse::<f64>(),
                    w[3].parse::<f64>(),
                ) {
                    mags[i] = a.hypot(b);
                }
            }
        }
        if mags.iter().any(|m| m.is_nan()) {
            continue;
        }
        if k == 1 || listings.is_empty() {
            listings.push(vec![]);
        }
        if let Some(l) = listings.last_mut() {
            l.push((*re, *im, mags));
        }
    }
    listings
}

/// The velocity (m/s) and density (kg/m³) each `C1` setup ended with, one per visit to
/// the C1 menu, as its last parameter table printed them (4 significant figures).
pub fn c1_setups(stdout: &str) -> Vec<(f64, f64)> {
    let value =
        |t: &str| -> Option<f64> { t.split_once('=')?.1.split_whitespace().next()?.parse().ok() };
    let mut out = vec![];
    let (mut inside, mut v, mut rho) = (false, f64::NAN, f64::NAN);
    for line in stdout.lines() {
        let t = line.trim();
        if t.contains("Setup of trimmed run case") {
            inside = true;
        } else if inside && t.starts_with('V') && t.contains("velocity") {
            v = value(t).unwrap_or(f64::NAN);
        } else if inside && t.starts_with('D') && t.contains("dens") {
            rho = value(t).unwrap_or(f64::NAN);
        } else if inside && t.contains("Operation of run case") {
            out.push((v, rho));
            (inside, v, rho) = (false, f64::NAN, f64::NAN);
        }
    }
    out
}

/// The version in AVL's banner (`Athena Vortex Lattice  Program  Version  3.40`).
pub fn version(stdout: &str) -> Option<String> {
    let line = stdout.lines().find(|l| l.contains("Vortex Lattice"))?;
    let (_, v) = line.split_once("Version")?;
    v.split_whitespace().next().map(str::to_string)
}

/// The trailing-leg force setting after the last `T` of OPER's options (`Forces on
/// trailing legs will [not] be included`), if one was printed.
pub fn trailing_legs(stdout: &str) -> Option<bool> {
    stdout
        .lines()
        .rfind(|l| l.contains("Forces on trailing legs"))
        .map(|l| !l.contains("not"))
}

/// The `FS` listing's strips of the first surface: (Yle m, chord m, cl, width m), the
/// width as the listing's area over its chord (both to four decimals: the root's tiny
/// strip to a few per cent, the others to a fraction of one).
pub fn strips(text: &str) -> Result<Vec<(f64, f64, f64, f64)>> {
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
            Some(v) if v.len() >= 10 && v[4] > 0.0 => out.push((v[2], v[4], v[9], v[5] / v[4])),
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

    const FT: &str = include_str!("../../../../host-cli/tests/fixtures/avl/trim_V25_ft.txt");
    const ST: &str = include_str!("../../../../host-cli/tests/fixtures/avl/trim_V25_st.txt");
    const EIG: &str = include_str!("../../../../host-cli/tests/fixtures/avl/trim_V25_eig.txt");
    const FS: &str = include_str!("../../../../host-cli/tests/fixtures/avl/trim_V25_fs.txt");

    #[test]
    fn strips_of_the_first_surface() {
        let s = strips(FS).unwrap();
        assert_eq!(s.len(), 26);
        assert_eq!((s[0].0, s[0].1, s[0].2), (0.0012, 0.4098, 0.2211));
        // Area 0.0020 over chord 0.4098; the strips' areas add up to the surface's
        // 0.380263 m² (to the listing's rounding).
        assert!((s[0].3 - 0.0020 / 0.4098).abs() < 1e-12);
        let area: f64 = s.iter().map(|t| t.1 * t.3).sum();
        assert!((area - 0.380_263).abs() < 2e-3, "{area}");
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

    /// Stock AVL 3.40's stdout for the ITU batch with plotting off (the trimmed stability
    /// case at 19.81 m/s, MODE → N), and its aborted twin without a display.
    const HEADLESS: &str =
        include_str!("../../../../host-cli/tests/fixtures/avl-sessions/plop-headless_stdout.txt");
    const ABORTED_TAIL: &str =
        include_str!("../../../../host-cli/tests/fixtures/avl-sessions/no-display_stdout_tail.txt");

    #[test]
    fn mode_vectors_of_the_real_session() {
        let l = mode_vectors(HEADLESS);
        assert_eq!(l.len(), 1);
        let m = &l[0];
        assert_eq!(m.len(), 8);
        assert_eq!((m[0].0, m[0].1), (-10.9010, 0.0));
        // Roll: all lateral (v 0.1911, p −0.9851 …), no longitudinal component.
        assert_eq!(m[0].2[5], 0.9851);
        assert_eq!(m[0].2[0], 0.0);
        assert_eq!((m[3].0, m[3].1), (-0.168079e-1, 1.89863));
        // Phugoid: u = 4.7601 − 6.8439i.
        assert!((m[6].2[0] - 4.7601f64.hypot(6.8439)).abs() < 1e-12);
        assert_eq!(m[6].2[11], 0.6014e-6f64.hypot(0.5713e-6));
    }

    #[test]
    fn c1_setup_of_the_real_session() {
        assert_eq!(c1_setups(HEADLESS), [(19.81, 1.19)]);
        assert_eq!(version(HEADLESS).as_deref(), Some("3.40"));
        assert_eq!(trailing_legs(HEADLESS), None);
        assert!(ABORTED_TAIL.contains("Cannot open display"));
        assert_eq!(
            trailing_legs("x\n Forces on trailing legs will not be included\n"),
            Some(false)
        );
        assert_eq!(
            trailing_legs(" Forces on trailing legs will be included"),
            Some(true)
        );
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
