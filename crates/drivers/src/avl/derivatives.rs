//! One set of derivative names for both backends: AVL's own `ST` names (CLa, Clb, Cnr, …,
//! per radian; rates nondimensional, p' q' r' in stability axes) and, for controls, AVL's
//! `CLd01` with the control's name in place of its number (`CLd_elevon`, per degree).
//! What only one backend reports is left out, so the two give the same keys.

use std::collections::BTreeMap;

const FORCES: [&str; 5] = ["CL", "CY", "Cl", "Cm", "Cn"];
const STATES: [&str; 5] = ["a", "b", "p", "q", "r"];
const CONTROL_FORCES: [&str; 6] = ["CL", "CY", "Cl", "Cm", "Cn", "CDff"];

/// The executable's `ST` pairs: its names kept, `d01`… renamed by `controls` (deck order).
pub fn from_listing(pairs: &BTreeMap<String, f64>, controls: &[String]) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    for f in FORCES {
        for s in STATES {
            let k = format!("{f}{s}");
            if let Some(&v) = pairs.get(&k) {
                out.insert(k, v);
            }
        }
    }
    for (i, name) in controls.iter().enumerate() {
        for f in CONTROL_FORCES {
            if let Some(&v) = pairs.get(&format!("{f}d{:02}", i + 1)) {
                out.insert(format!("{f}d_{name}"), v);
            }
        }
    }
    out
}

/// optvl's `dCL/dalpha`, `dCl'/dr'`, `dCD/delevon`… in the same names. Its moments are
/// taken in stability axes (the primed ones), as AVL's `ST` gives them.
pub fn from_optvl(raw: &BTreeMap<String, f64>, controls: &[String]) -> BTreeMap<String, f64> {
    let force = |f: &str| match f {
        "Cl" | "Cn" => format!("{f}'"),
        _ => f.to_string(),
    };
    let state = |s: &str| match s {
        "a" => "alpha".to_string(),
        "b" => "beta".to_string(),
        r => format!("{r}'"),
    };
    let mut out = BTreeMap::new();
    for f in FORCES {
        for s in STATES {
            if let Some(&v) = raw.get(&format!("d{}/d{}", force(f), state(s))) {
                out.insert(format!("{f}{s}"), v);
            }
        }
    }
    for name in controls {
        for f in CONTROL_FORCES {
            // optvl's control drag derivative is the Trefftz plane's, as AVL's CDffd.
            let theirs = if f == "CDff" {
                "CD".to_string()
            } else {
                force(f)
            };
            if let Some(&v) = raw.get(&format!("d{theirs}/d{name}")) {
                out.insert(format!("{f}d_{name}"), v);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_backends_name_alike() {
        let controls = vec!["elevon".to_string(), "aileron".to_string()];
        let listing: BTreeMap<String, f64> = [
            ("CLa", 4.8),
            ("Clb", -0.0326),
            ("Cnr", -0.0007),
            ("CLd01", 0.024),
            ("Cld02", -0.0067),
            ("CDffd01", 0.00055),
            ("ed01", -0.03),
            ("Xnp", 0.227),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        let optvl: BTreeMap<String, f64> = [
            ("dCL/dalpha", 4.8),
            ("dCl'/dbeta", -0.0326),
            ("dCl/dbeta", 9.0),
            ("dCn'/dr'", -0.0007),
            ("dCL/delevon", 0.024),
            ("dCl'/daileron", -0.0067),
            ("dCD/delevon", 0.00055),
            ("dCX/delevon", 1.0),
            ("static margin", 0.1),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        let a = from_listing(&listing, &controls);
        let b = from_optvl(&optvl, &controls);
        assert_eq!(a, b);
        assert_eq!(
            a.keys().collect::<Vec<_>>(),
            [
                "CDffd_elevon",
                "CLa",
                "CLd_elevon",
                "Clb",
                "Cld_aileron",
                "Cnr"
            ]
        );
    }
}
