//! AVL's eigenvalues named by mode, in one order whatever the backend: the longitudinal
//! modes (short period, phugoid), then the lateral ones (roll, spiral, Dutch roll). A mode
//! is longitudinal when its eigenvector lives in u, w, q, θ, x, z and lateral when in
//! v, p, r, φ, y, ψ — in trimmed wings-level flight the two sets do not mix.

use serde::{Deserialize, Serialize};

/// One mode: a real root, or a complex pair given by its member with positive imaginary
/// part. Rates in 1/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    pub name: String,
    pub real_per_s: f64,
    pub imag_per_s: f64,
    /// ζ = −Re/|λ| (1 for a stable real root, negative when unstable).
    pub damping_ratio: f64,
    /// Time to half amplitude (stable) or to double (unstable), s.
    pub time_to_half_or_double_s: f64,
    /// Period of an oscillatory mode, s (None for a real root).
    pub period_s: Option<f64>,
}

/// An eigenvalue with the share of its eigenvector's magnitude in the longitudinal
/// states (None when the backend gave no eigenvector).
pub type Eigen = (f64, f64, Option<f64>);

const REAL: f64 = 1e-9;

fn mode(name: &str, re: f64, im: f64) -> Mode {
    let mag = re.hypot(im);
    Mode {
        name: name.to_string(),
        real_per_s: re,
        imag_per_s: im,
        damping_ratio: if mag > 0.0 { -re / mag } else { 0.0 },
        time_to_half_or_double_s: if re != 0.0 {
            std::f64::consts::LN_2 / re.abs()
        } else {
            f64::INFINITY
        },
        period_s: (im > REAL).then(|| 2.0 * std::f64::consts::PI / im),
    }
}

/// (real, imaginary) parts, 1/s.
type Root = (f64, f64);

/// Pairs (by their positive member) and real roots of a group, each sorted by |λ|,
/// largest first.
fn split(group: &[Root]) -> (Vec<Root>, Vec<Root>) {
    let by_size = |v: &mut Vec<(f64, f64)>| {
        v.sort_by(|a, b| b.0.hypot(b.1).total_cmp(&a.0.hypot(a.1)));
    };
    let mut pairs: Vec<(f64, f64)> = group.iter().copied().filter(|e| e.1 > REAL).collect();
    let mut reals: Vec<(f64, f64)> = group
        .iter()
        .copied()
        .filter(|e| e.1.abs() <= REAL)
        .collect();
    by_size(&mut pairs);
    by_size(&mut reals);
    (pairs, reals)
}

fn longitudinal(group: &[(f64, f64)]) -> Vec<Mode> {
    let (pairs, reals) = split(group);
    let mut out = vec![];
    let big_real = reals.first().map_or(0.0, |r| r.0.abs());
    for (k, &(re, im)) in pairs.iter().enumerate() {
        let name = match (k, pairs.len()) {
            (0, 1) if re.hypot(im) < big_real => "phugoid",
            (0, _) => "short_period",
            (1, _) => "phugoid",
            _ => "longitudinal_oscillation",
        };
        out.push(mode(name, re, im));
    }
    // Real roots where an oscillation split: the short period's when no pair is faster.
    let sp_real = pairs.is_empty() || out.iter().all(|m| m.name != "short_period");
    for (k, &(re, _)) in reals.iter().enumerate() {
        let name = if sp_real && k < 2 {
            "short_period_real"
        } else {
            "phugoid_real"
        };
        out.push(mode(name, re, 0.0));
    }
    out
}

fn lateral(group: &[(f64, f64)]) -> Vec<Mode> {
    let (pairs, reals) = split(group);
    let mut out = vec![];
    for (k, &(re, _)) in reals.iter().enumerate() {
        let name = match (k, reals.len()) {
            (0, _) => "roll",
            (k, n) if k + 1 == n => "spiral",
            _ => "dutch_roll_real",
        };
        out.push(mode(name, re, 0.0));
    }
    for (k, &(re, im)) in pairs.iter().enumerate() {
        let name = match (k, reals.len()) {
            (0, _) => "dutch_roll",
            // Roll and spiral coalesced into the "lateral phugoid".
            _ => "roll_spiral",
        };
        out.push(mode(name, re, im));
    }
    out
}

/// The modes in one order: short period, phugoid, then roll, spiral, Dutch roll. Without
/// eigenvectors every mode is "unclassified", largest |λ| first.
pub fn classify(eigs: &[Eigen]) -> Vec<Mode> {
    if eigs.iter().any(|e| e.2.is_none()) {
        let plain: Vec<(f64, f64)> = eigs.iter().map(|e| (e.0, e.1)).collect();
        let (pairs, reals) = split(&plain);
        return pairs
            .into_iter()
            .chain(reals)
            .map(|(re, im)| mode("unclassified", re, im))
            .collect();
    }
    let group = |long: bool| -> Vec<(f64, f64)> {
        eigs.iter()
            .filter(|e| e.2.is_some_and(|f| f > 0.5) == long)
            .map(|e| (e.0, e.1))
            .collect()
    };
    let mut out = longitudinal(&group(true));
    let mut lat = lateral(&group(false));
    let rank = |n: &str| {
        [
            "short_period",
            "short_period_real",
            "phugoid",
            "phugoid_real",
            "longitudinal_oscillation",
            "roll",
            "spiral",
            "dutch_roll",
            "dutch_roll_real",
            "roll_spiral",
        ]
        .iter()
        .position(|m| *m == n)
        .unwrap_or(99)
    };
    out.append(&mut lat);
    out.sort_by_key(|m| rank(&m.name));
    out
}

/// [`classify`] of eigenvalues given with their eigenvectors' magnitudes (AVL's state
/// order, see [`longitudinal_share`]), or without them.
pub fn named(eigs: impl Iterator<Item = (f64, f64, Option<[f64; 12]>)>) -> Vec<Mode> {
    let eigs: Vec<Eigen> = eigs
        .map(|(re, im, mags)| (re, im, mags.map(|m| longitudinal_share(&m))))
        .collect();
    classify(&eigs)
}

/// Every eigenvalue in the modes' order (a pair as +i, then −i).
pub fn eigenvalues(modes: &[Mode]) -> Vec<(f64, f64)> {
    modes
        .iter()
        .flat_map(|m| {
            let pair = m.imag_per_s > REAL;
            [(m.real_per_s, m.imag_per_s)]
                .into_iter()
                .chain(pair.then_some((m.real_per_s, -m.imag_per_s)))
        })
        .collect()
}

/// The longitudinal share of an eigenvector's magnitudes, in AVL's state order
/// u w q θ | v p r φ | x y z ψ.
pub fn longitudinal_share(magnitudes: &[f64; 12]) -> f64 {
    const LONG: [usize; 6] = [0, 1, 2, 3, 8, 10];
    let total: f64 = magnitudes.iter().sum();
    let long: f64 = LONG.iter().map(|&i| magnitudes[i]).sum();
    if total > 0.0 { long / total } else { 0.5 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// AVL 3.40's eigenvalues of the fixture deck at 25 m/s (in AVL's own order), with
    /// the longitudinal share of each vector from optvl's eigenvectors of the same case.
    const FIXTURE: [Eigen; 8] = [
        (-13.221828, 0.0, Some(0.0)),
        (-6.9581933, 17.479210, Some(1.0)),
        (-6.9581933, -17.479210, Some(1.0)),
        (-0.92071667e-2, 1.5073797, Some(0.0)),
        (-0.92071667e-2, -1.5073797, Some(0.0)),
        (-0.24160481e-3, 0.0, Some(0.0)),
        (-0.12182781e-1, 0.52959025, Some(1.0)),
        (-0.12182781e-1, -0.52959025, Some(1.0)),
    ];

    #[test]
    fn the_fixture_modes_by_name_in_order() {
        let m = classify(&FIXTURE);
        let names: Vec<&str> = m.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(
            names,
            ["short_period", "phugoid", "roll", "spiral", "dutch_roll"]
        );
        assert_eq!(m[4].imag_per_s, 1.5073797);
        assert!(
            (m[0].damping_ratio - 0.3698).abs() < 1e-4,
            "{}",
            m[0].damping_ratio
        );
        assert!((m[2].time_to_half_or_double_s - 0.05242).abs() < 1e-4);
        let e = eigenvalues(&m);
        assert_eq!(e.len(), 8);
        assert_eq!(e[0], (-6.9581933, 17.479210));
        assert_eq!(e[1], (-6.9581933, -17.479210));
        assert_eq!(e[4], (-13.221828, 0.0));
    }

    #[test]
    fn any_order_in_gives_the_same_order_out() {
        let mut shuffled = FIXTURE;
        shuffled.reverse();
        shuffled.swap(1, 5);
        assert_eq!(classify(&shuffled), classify(&FIXTURE));
    }

    #[test]
    fn magnitude_alone_cannot_tell_the_dutch_roll_from_the_phugoid() {
        // A slow Dutch roll below the phugoid's frequency: only the vectors say which.
        let eigs = [
            (-5.0, 10.0, Some(1.0)),
            (-5.0, -10.0, Some(1.0)),
            (-0.02, 0.9, Some(1.0)),
            (-0.02, -0.9, Some(1.0)),
            (-0.05, 0.4, Some(0.1)),
            (-0.05, -0.4, Some(0.1)),
            (-9.0, 0.0, Some(0.0)),
            (0.01, 0.0, Some(0.0)),
        ];
        let m = classify(&eigs);
        let dr = m.iter().find(|m| m.name == "dutch_roll").unwrap();
        assert_eq!(dr.imag_per_s, 0.4);
        let spiral = m.iter().find(|m| m.name == "spiral").unwrap();
        assert!(spiral.damping_ratio < 0.0, "an unstable spiral");
        assert_eq!(classify(&[(-1.0, 0.0, None)])[0].name, "unclassified");
    }

    #[test]
    fn longitudinal_share_of_avl_state_order() {
        let roll = [
            0.0, 0.0, 0.0, 0.0, 0.137, 0.994, 0.107, 0.075, 0.0, 0.003, 0.0, 0.008,
        ];
        assert!(longitudinal_share(&roll) < 1e-12);
        let phugoid = [
            6.264, 0.269, 0.18, 0.339, 0.0, 0.0, 0.0, 0.0, 11.858, 0.0, 15.978, 0.0,
        ];
        assert!(longitudinal_share(&phugoid) > 0.999);
    }
}
