//! The 2D packer (MODELS §7): cell cross-sections in columns across one airfoil cut,
//! sides parallel or perpendicular to the chord, columns filled from the aft bound
//! forward, each column's cells stacked up from the lower contour.
//!
//! The thesis tried every orientation sequence by recursion (exponential). A column's
//! cell count depends only on where it stands, and where it stands depends only on how
//! many columns of each width precede it, so the best sequence is a dynamic program over
//! (columns of width w, columns of width h): O((L/w)·(L/h)) states, exact.

/// An airfoil cut: upper and lower surfaces as polylines, x increasing, in metres.
#[derive(Debug, Clone)]
pub struct Contour {
    pub upper: Vec<(f64, f64)>,
    pub lower: Vec<(f64, f64)>,
}

use crate::geometry::airfoil::interp;

/// The extreme of a polyline over [a, b]: its ends and every vertex between them (exact
/// for a piecewise-linear contour, convex or not).
fn extreme(pts: &[(f64, f64)], a: f64, b: f64, lowest: bool) -> f64 {
    let inner = pts.iter().filter(|p| p.0 > a && p.0 < b).map(|p| p.1);
    let ends = [interp(pts, a), interp(pts, b)];
    let all = ends.into_iter().chain(inner);
    if lowest {
        all.fold(f64::INFINITY, f64::min)
    } else {
        all.fold(f64::NEG_INFINITY, f64::max)
    }
}

impl Contour {
    /// Lowest upper surface and highest lower surface over [a, b].
    pub fn gap(&self, a: f64, b: f64) -> (f64, f64) {
        (
            extreme(&self.lower, a, b, false),
            extreme(&self.upper, a, b, true),
        )
    }
}

/// A packed cell's cross-section: chordwise [x0, x1], vertical [z0, z1], m.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Rect {
    pub x0: f64,
    pub x1: f64,
    pub z0: f64,
    pub z1: f64,
}

impl Contour {
    /// The chordwise range where both surfaces are defined.
    pub fn range(&self) -> (f64, f64) {
        let lo = self.upper[0].0.max(self.lower[0].0);
        let hi = self.upper[self.upper.len() - 1]
            .0
            .min(self.lower[self.lower.len() - 1].0);
        (lo, hi)
    }
}

/// Cells in one column of width `dh` and cell height `dv` standing on [x − dh, x]; none
/// where the column leaves the contour's chordwise range (nothing is there to hold them).
fn column(c: &Contour, x: f64, dh: f64, dv: f64) -> (usize, f64) {
    let (lo, hi) = c.range();
    if x - dh < lo - 1e-12 || x > hi + 1e-12 {
        return (0, 0.0);
    }
    let (bot, top) = c.gap(x - dh, x);
    let n = if top > bot {
        ((top - bot) / dv + 1e-9).floor() as usize
    } else {
        0
    };
    (n, bot)
}

/// The densest packing of `w × h` cross-sections between `x_fore` and `x_aft`.
pub fn pack(c: &Contour, x_fore: f64, x_aft: f64, w: f64, h: f64) -> Vec<Rect> {
    let len = x_aft - x_fore;
    if !(len > 0.0 && w > 0.0 && h > 0.0) {
        return vec![];
    }
    let na = (len / w + 1e-9).floor() as usize;
    let nb = (len / h + 1e-9).floor() as usize;
    let pos = |a: usize, b: usize| x_aft - (a as f64 * w + b as f64 * h);
    // best[a][b]: most cells with a columns of width w and b of width h, from x_aft forward.
    let mut best = vec![vec![None::<(usize, u8)>; nb + 1]; na + 1];
    best[0][0] = Some((0, 0));
    let mut top: (usize, usize, usize) = (0, 0, 0);
    for a in 0..=na {
        for b in 0..=nb {
            if pos(a, b) < x_fore - 1e-12 {
                continue;
            }
            let mut cand: Option<(usize, u8)> = best[a][b];
            if a > 0
                && let Some((n0, _)) = best[a - 1][b]
            {
                let n = n0 + column(c, pos(a - 1, b), w, h).0;
                if cand.is_none_or(|(m, _)| n > m) {
                    cand = Some((n, 1));
                }
            }
            if b > 0
                && let Some((n0, _)) = best[a][b - 1]
            {
                let n = n0 + column(c, pos(a, b - 1), h, w).0;
                if cand.is_none_or(|(m, _)| n > m) {
                    cand = Some((n, 2));
                }
            }
            best[a][b] = cand;
            if let Some((n, _)) = cand
                && n > top.0
            {
                top = (n, a, b);
            }
        }
    }
    // Walk the choices back to the aft bound.
    let (mut a, mut b) = (top.1, top.2);
    let mut cells = vec![];
    while a + b > 0 {
        let Some((_, from)) = best[a][b] else { break };
        let (x, dh, dv) = match from {
            1 => {
                a -= 1;
                (pos(a, b), w, h)
            }
            _ => {
                b -= 1;
                (pos(a, b), h, w)
            }
        };
        let (n, bot) = column(c, x, dh, dv);
        for k in 0..n {
            let z0 = bot + k as f64 * dv;
            cells.push(Rect {
                x0: x - dh,
                x1: x,
                z0,
                z1: z0 + dv,
            });
        }
    }
    cells
}

/// Every cell inside the contour and no two overlapping (touching allowed): the checker
/// the tests run on every packing. Returns the first violation.
pub fn check(c: &Contour, cells: &[Rect], tol: f64) -> Result<(), String> {
    let (lo, hi) = c.range();
    for (i, r) in cells.iter().enumerate() {
        if r.x0 < lo - tol || r.x1 > hi + tol {
            return Err(format!(
                "cell {i} {r:?} extends beyond the contour's chord range [{lo}, {hi}]"
            ));
        }
        let (bot, top) = c.gap(r.x0, r.x1);
        if r.z0 < bot - tol || r.z1 > top + tol {
            return Err(format!("cell {i} {r:?} leaves the contour ({bot}..{top})"));
        }
        for (j, s) in cells.iter().enumerate().skip(i + 1) {
            let overlap = |a0: f64, a1: f64, b0: f64, b1: f64| a0 < b1 - tol && b0 < a1 - tol;
            if overlap(r.x0, r.x1, s.x0, s.x1) && overlap(r.z0, r.z1, s.z0, s.z1) {
                return Err(format!("cells {i} and {j} overlap"));
            }
        }
    }
    Ok(())
}

/// The thesis's recursion over every orientation sequence: exponential, kept for tests.
pub fn pack_brute_force(c: &Contour, x_fore: f64, x_aft: f64, w: f64, h: f64) -> usize {
    fn go(c: &Contour, x_fore: f64, x: f64, w: f64, h: f64) -> usize {
        let mut best = 0;
        for (dh, dv) in [(w, h), (h, w)] {
            if x - dh >= x_fore - 1e-12 {
                best = best.max(column(c, x, dh, dv).0 + go(c, x_fore, x - dh, w, h));
            }
        }
        best
    }
    go(c, x_fore, x_aft, w, h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn boxed(len: f64, height: f64) -> Contour {
        Contour {
            upper: vec![(0.0, height), (len, height)],
            lower: vec![(0.0, 0.0), (len, 0.0)],
        }
    }

    #[test]
    fn hand_counted_boxes() {
        // 0.3 × 0.05 with 2 cm squares: 15 columns of 2.
        let c = boxed(0.3, 0.05);
        let p = pack(&c, 0.0, 0.3, 0.02, 0.02);
        assert_eq!(p.len(), 30);
        check(&c, &p, 1e-9).unwrap();
        // 0.3 × 0.06 with 3 × 2 cm: 10 columns of 3 or 15 of 2, 30 either way (the area bound).
        assert_eq!(pack(&boxed(0.3, 0.06), 0.0, 0.3, 0.03, 0.02).len(), 30);
        // 0.10 × 0.05 with 4 × 3 cm: upright (4 wide) fits 2 columns of 1; on edge (3 wide)
        // fits 3 columns of 1: 3.
        assert_eq!(pack(&boxed(0.10, 0.05), 0.0, 0.10, 0.04, 0.03).len(), 3);
        // A region shorter than either side holds nothing.
        assert!(pack(&boxed(0.1, 0.05), 0.0, 0.01, 0.04, 0.03).is_empty());
        // A region reaching ahead of the contour packs only where the contour is.
        let p = pack(&boxed(0.1, 0.05), -0.05, 0.1, 0.02, 0.02);
        check(&boxed(0.1, 0.05), &p, 1e-9).unwrap();
        assert_eq!(p.len(), 10);
    }

    #[test]
    fn mixing_orientations_beats_either_alone() {
        // 0.09 × 0.06 with 2 × 5 cm cells: upright columns (2 cm wide) hold 1 cell, flat
        // ones (5 cm wide) hold 3. Four upright: 4; one flat + two upright: 3 + 2 = 5.
        let c = boxed(0.09, 0.06);
        let dp = pack(&c, 0.0, 0.09, 0.02, 0.05);
        check(&c, &dp, 1e-9).unwrap();
        assert_eq!(dp.len(), 5);
        assert_eq!(pack_brute_force(&c, 0.0, 0.09, 0.02, 0.05), 5);
        // A wedge: the exact packer agrees with the exhaustive one.
        let c = Contour {
            upper: vec![(0.0, 0.02), (0.2, 0.08)],
            lower: vec![(0.0, 0.0), (0.2, 0.0)],
        };
        let dp = pack(&c, 0.0, 0.2, 0.02, 0.05);
        check(&c, &dp, 1e-9).unwrap();
        assert_eq!(dp.len(), pack_brute_force(&c, 0.0, 0.2, 0.02, 0.05));
    }

    proptest! {
        /// The dynamic program never packs fewer than the thesis's brute force, and every
        /// packing passes the checker.
        #[test]
        fn exact_packer_matches_brute_force(
            heights in proptest::collection::vec(0.01f64..0.09, 2..7),
            // Cells of 2.5 cm and up keep the exhaustive search to at most 2^10 sequences.
            w in 0.025f64..0.06,
            h in 0.025f64..0.06,
            fore in 0.0f64..0.05,
        ) {
            let n = heights.len();
            let len = 0.25;
            let xs: Vec<f64> = (0..n).map(|k| len * k as f64 / (n - 1) as f64).collect();
            let upper: Vec<(f64, f64)> = xs.iter().zip(&heights).map(|(&x, &y)| (x, y / 2.0)).collect();
            let lower: Vec<(f64, f64)> = xs.iter().zip(&heights).map(|(&x, &y)| (x, -y / 3.0)).collect();
            let c = Contour { upper, lower };
            let dp = pack(&c, fore, len, w, h);
            check(&c, &dp, 1e-9).map_err(TestCaseError::fail)?;
            prop_assert!(dp.len() >= pack_brute_force(&c, fore, len, w, h));
        }
    }
}
