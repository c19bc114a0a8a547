//! Where a study puts its cases in the unit cube: a full factorial, a Latin hypercube or
//! a Sobol sequence, each deterministic (seeded where random), so every shard of a study
//! computes the same list and takes its own share of it.

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};

/// How the cases are placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Every combination of each variable's levels, evenly spaced over its range.
    Factorial,
    /// `n` cases, each variable's `n` strata used once (McKay et al.), seeded.
    Lhs,
    /// The first `n` points of Sobol's sequence (Joe & Kuo's direction numbers), not
    /// scrambled; balanced when `n` is a power of two.
    Sobol,
}

/// SplitMix64: a small deterministic generator, one stream per case.
pub(crate) struct Mix(pub(crate) u64);

impl Mix {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A Latin hypercube of `n` points in `dims` dimensions, in [0, 1): each dimension's `n`
/// strata used once, in an order shuffled per dimension.
pub fn latin_hypercube(n: usize, dims: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Mix(seed);
    let mut cols: Vec<Vec<f64>> = Vec::with_capacity(dims);
    for _ in 0..dims {
        let mut order: Vec<usize> = (0..n).collect();
        for k in (1..n).rev() {
            let j = (rng.next() % (k as u64 + 1)) as usize;
            order.swap(k, j);
        }
        cols.push(
            order
                .iter()
                .map(|s| (*s as f64 + rng.unit()) / n as f64)
                .collect(),
        );
    }
    (0..n)
        .map(|i| cols.iter().map(|c| c[i]).collect())
        .collect()
}

/// Joe & Kuo (2008, `new-joe-kuo-6.21201`), dimensions 2 to 16: degree s, coefficients
/// a, initial direction numbers m.
const JOE_KUO: [(u32, u32, &[u32]); 15] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
];

/// Bits of a Sobol coordinate: up to 2³² points.
const SOBOL_BITS: usize = 32;

/// Direction numbers v[k] (scaled to 32 bits) of dimension `d` (0-based).
fn directions(d: usize) -> [u32; SOBOL_BITS] {
    let mut v = [0u32; SOBOL_BITS];
    if d == 0 {
        for (k, x) in v.iter_mut().enumerate() {
            *x = 1 << (31 - k);
        }
        return v;
    }
    let (s, a, m) = JOE_KUO[d - 1];
    let s = s as usize;
    for k in 0..s.min(SOBOL_BITS) {
        v[k] = m[k] << (31 - k);
    }
    for k in s..SOBOL_BITS {
        let mut x = v[k - s] ^ (v[k - s] >> s);
        for j in 1..s {
            if (a >> (s - 1 - j)) & 1 == 1 {
                x ^= v[k - j];
            }
        }
        v[k] = x;
    }
    v
}

/// The first `n` points of the Sobol sequence in `dims` ≤ 16 dimensions, in Gray-code
/// order (the order scipy's unscrambled `qmc.Sobol` gives), the origin first.
pub fn sobol(n: usize, dims: usize) -> Result<Vec<Vec<f64>>> {
    if dims > JOE_KUO.len() + 1 {
        bail!("Sobol sampling: {dims} variables, at most 16");
    }
    if n as u64 > 1u64 << SOBOL_BITS {
        bail!("Sobol sampling: {n} cases, at most 2^32");
    }
    let v: Vec<[u32; SOBOL_BITS]> = (0..dims).map(directions).collect();
    let mut x = vec![0u32; dims];
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        if i > 0 {
            // Gray code: point i differs from point i−1 by the direction of the lowest
            // zero bit of i−1.
            let c = (i - 1).trailing_ones() as usize;
            for (xd, vd) in x.iter_mut().zip(&v) {
                *xd ^= vd[c];
            }
        }
        out.push(x.iter().map(|&u| f64::from(u) / 4_294_967_296.0).collect());
    }
    Ok(out)
}

/// Every combination of the levels (a variable with one level sits mid-range), the last
/// variable changing fastest.
pub fn factorial(levels: &[usize]) -> Result<Vec<Vec<f64>>> {
    let total = levels
        .iter()
        .try_fold(1usize, |acc, &l| acc.checked_mul(l))
        .filter(|&t| t <= 10_000_000)
        .ok_or_else(|| anyhow::anyhow!("full factorial of {levels:?}: over 10 000 000 cases"))?;
    if levels.contains(&0) {
        bail!("full factorial: a variable with 0 levels");
    }
    let at = |k: usize, l: usize| {
        if l == 1 {
            0.5
        } else {
            k as f64 / (l - 1) as f64
        }
    };
    Ok((0..total)
        .map(|mut i| {
            let mut p = vec![0.0; levels.len()];
            for (d, &l) in levels.iter().enumerate().rev() {
                p[d] = at(i % l, l);
                i /= l;
            }
            p
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// scipy 1.x, `qmc.Sobol(d=5, scramble=False).random(8)`: the first eight points.
    #[test]
    fn sobol_matches_scipys_unscrambled_points() {
        let p = sobol(8, 5).unwrap();
        let want = [
            [0.0, 0.0, 0.0, 0.0, 0.0],
            [0.5, 0.5, 0.5, 0.5, 0.5],
            [0.75, 0.25, 0.25, 0.25, 0.75],
            [0.25, 0.75, 0.75, 0.75, 0.25],
            [0.375, 0.375, 0.625, 0.875, 0.375],
            [0.875, 0.875, 0.125, 0.375, 0.875],
            [0.625, 0.125, 0.875, 0.625, 0.625],
            [0.125, 0.625, 0.375, 0.125, 0.125],
        ];
        for (got, w) in p.iter().zip(want) {
            assert_eq!(got.as_slice(), w.as_slice());
        }
    }

    /// Past the initial direction numbers (point 1000 uses bits up to the tenth, made by
    /// the recursion) in all 16 dimensions: scipy's `qmc.Sobol(d=16, scramble=False)`.
    #[test]
    fn sobol_point_1000_in_16_dimensions_matches_scipy() {
        let p = sobol(1001, 16).unwrap();
        let want = [
            0.2197265625,
            0.0966796875,
            0.5185546875,
            0.6767578125,
            0.2802734375,
            0.9072265625,
            0.0458984375,
            0.8994140625,
            0.5009765625,
            0.0693359375,
            0.0849609375,
            0.2548828125,
            0.1611328125,
            0.3837890625,
            0.1435546875,
            0.3701171875,
        ];
        assert_eq!(p[1000].as_slice(), want.as_slice());
    }

    /// The 2^m-point property: each of the 16 equal intervals of every coordinate holds
    /// exactly one of the first 16 points, in all 16 dimensions.
    #[test]
    fn sixteen_sobol_points_fill_every_sixteenth_of_every_axis() {
        let p = sobol(16, 16).unwrap();
        for d in 0..16 {
            let mut seen = [false; 16];
            for x in &p {
                seen[(x[d] * 16.0) as usize] = true;
            }
            assert!(seen.iter().all(|s| *s), "dimension {d}");
        }
        assert!(sobol(4, 17).is_err());
    }

    #[test]
    fn a_factorial_takes_every_combination_last_variable_fastest() {
        let p = factorial(&[2, 3]).unwrap();
        assert_eq!(
            p,
            vec![
                vec![0.0, 0.0],
                vec![0.0, 0.5],
                vec![0.0, 1.0],
                vec![1.0, 0.0],
                vec![1.0, 0.5],
                vec![1.0, 1.0],
            ]
        );
        assert_eq!(factorial(&[1]).unwrap(), vec![vec![0.5]]);
        assert!(factorial(&[0, 2]).is_err());
        assert!(factorial(&[10_000, 10_000]).is_err());
    }
}
