//! The wing's profile drag strip by strip: each AVL strip's section cd read off the Xfoil
//! polars of its own airfoil at its own cl and Reynolds number, `CDp = Σ cd·c·w / (S/2)`
//! over the starboard strips.
//!
//! A polar is read on its attached branch (α up to its clmax, each point whose cl rises
//! above the last): cd against cl, linear between converged points. Between polars, `log cd` is linear in `log Re` (a laminar
//! section's cd goes as a power of Re, so three polars a factor 1.5 apart interpolate to
//! well under a per cent where a linear reading errs by several). Outside the polars' cl
//! or Re range the nearest edge is read and the strip counted as clamped.

use anyhow::{Result, bail};
use serde::Serialize;
use tailless_formats::polar::Polar;

/// One airfoil's polars, each cut to its attached branch: (Re, [(cl, cd)] rising in cl).
#[derive(Debug, Clone, PartialEq)]
pub struct SectionDrag {
    polars: Vec<(f64, Vec<(f64, f64)>)>,
}

/// A section cd and whether it was read at an edge of the polars.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionCd {
    pub cd: f64,
    pub clamped: bool,
}

impl SectionDrag {
    /// From the polars of one airfoil (any order); those with fewer than three attached
    /// points are left out.
    pub fn new(polars: &[Polar]) -> Result<Self> {
        let mut out: Vec<(f64, Vec<(f64, f64)>)> = polars
            .iter()
            .filter_map(|p| {
                let mut rows = p.rows.clone();
                rows.sort_by(|a, b| a.0.total_cmp(&b.0));
                let top = rows
                    .iter()
                    .enumerate()
                    .max_by(|a, b| a.1.1.total_cmp(&b.1.1))
                    .map(|(k, _)| k)?;
                // Up to the top in α, each point kept where its cl rises above the last
                // kept: the attached branch, less the wiggles Xfoil leaves near clmax and
                // a deflected flap's.
                let mut branch: Vec<(f64, f64)> = vec![];
                for r in rows.iter().take(top + 1) {
                    if branch.last().is_none_or(|b| r.1 > b.0) {
                        branch.push((r.1, r.2));
                    }
                }
                (branch.len() >= 3 && p.reynolds > 0.0).then_some((p.reynolds, branch))
            })
            .collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out.dedup_by(|a, b| a.0 == b.0);
        if out.is_empty() {
            bail!("no polar with three or more attached points to read section drag from");
        }
        Ok(Self { polars: out })
    }

    /// The attached branch's top cl, linear in `log Re` between polars (the ends held).
    pub fn clmax(&self, re: f64) -> f64 {
        let top = |k: usize| self.polars[k].1.last().map_or(0.0, |p| p.0);
        let n = self.polars.len();
        if n == 1 || re <= self.polars[0].0 {
            return top(0);
        }
        if re >= self.polars[n - 1].0 {
            return top(n - 1);
        }
        let k = self.polars.partition_point(|p| p.0 <= re).clamp(1, n - 1);
        let (a, b) = (self.polars[k - 1].0, self.polars[k].0);
        let t = (re.ln() - a.ln()) / (b.ln() - a.ln());
        top(k - 1) + t * (top(k) - top(k - 1))
    }

    /// Section cd at `cl` and Reynolds number `re`.
    pub fn cd(&self, cl: f64, re: f64) -> SectionCd {
        let on = |branch: &[(f64, f64)]| -> SectionCd {
            let (first, last) = (branch[0], branch[branch.len() - 1]);
            if cl <= first.0 {
                return SectionCd {
                    cd: first.1,
                    clamped: cl < first.0,
                };
            }
            if cl >= last.0 {
                return SectionCd {
                    cd: last.1,
                    clamped: cl > last.0,
                };
            }
            let k = branch
                .partition_point(|p| p.0 <= cl)
                .clamp(1, branch.len() - 1);
            let (a, b) = (branch[k - 1], branch[k]);
            let t = (cl - a.0) / (b.0 - a.0);
            SectionCd {
                cd: a.1 + t * (b.1 - a.1),
                clamped: false,
            }
        };
        let n = self.polars.len();
        let (lo, hi) = (&self.polars[0], &self.polars[n - 1]);
        if n == 1 || re <= lo.0 {
            let c = on(&lo.1);
            return SectionCd {
                clamped: c.clamped || re < lo.0,
                ..c
            };
        }
        if re >= hi.0 {
            let c = on(&hi.1);
            return SectionCd {
                clamped: c.clamped || re > hi.0,
                ..c
            };
        }
        let k = self.polars.partition_point(|p| p.0 <= re).clamp(1, n - 1);
        let (a, b) = (&self.polars[k - 1], &self.polars[k]);
        let (ca, cb) = (on(&a.1), on(&b.1));
        let t = (re.ln() - a.0.ln()) / (b.0.ln() - a.0.ln());
        SectionCd {
            cd: (ca.cd.ln() + t * (cb.cd.ln() - ca.cd.ln())).exp(),
            clamped: ca.clamped || cb.clamped,
        }
    }
}

/// One strip's share.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StripDrag {
    pub y_m: f64,
    pub chord_m: f64,
    pub width_m: f64,
    pub cl: f64,
    pub reynolds: f64,
    pub cd: f64,
    /// Its share of the wing's CD (on the reference area).
    pub cd_share: f64,
    pub clamped: bool,
}

/// The wing's profile drag at one flight condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileDrag {
    pub cd: f64,
    pub strips: Vec<StripDrag>,
    /// Strips read at an edge of the polars (cl beyond the attached branch, Re beyond the
    /// polars run).
    pub clamped: usize,
}

/// Profile drag of the strips `(y m, chord m, cl, width m)` of the starboard wing, each
/// strip's section cd from `cd_of(y, cl, Re)` (None: no polars there), at
/// `reynolds_per_m` (V/ν, 1/m), on the full reference area `area_m2`.
pub fn profile_drag(
    strips: &[(f64, f64, f64, f64)],
    cd_of: impl Fn(f64, f64, f64) -> Option<SectionCd>,
    reynolds_per_m: f64,
    area_m2: f64,
) -> Result<ProfileDrag> {
    if !(area_m2 > 0.0 && reynolds_per_m > 0.0) {
        bail!(
            "profile drag needs a positive area ({area_m2} m²) and Re per metre ({reynolds_per_m})"
        );
    }
    let mut out = ProfileDrag {
        cd: 0.0,
        strips: vec![],
        clamped: 0,
    };
    for &(y, chord, cl, width) in strips {
        let re = reynolds_per_m * chord;
        let Some(c) = cd_of(y, cl, re) else {
            bail!("no section polars for the strip at y {y} m");
        };
        let share = c.cd * chord * width / (0.5 * area_m2);
        out.cd += share;
        out.clamped += usize::from(c.clamped);
        out.strips.push(StripDrag {
            y_m: y,
            chord_m: chord,
            width_m: width,
            cl,
            reynolds: re,
            cd: c.cd,
            cd_share: share,
            clamped: c.clamped,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// cd = cd0(Re)·(1 + cl²) on α = cl/0.1 (deg), cd0 = 0.5/√Re (laminar-like), and a
    /// stalled point after the top.
    fn polar(re: f64) -> Polar {
        let cd0 = 0.5 / re.sqrt();
        let mut rows: Vec<(f64, f64, f64, f64)> = (0..=12)
            .map(|k| {
                let cl = -0.2 + 0.1 * k as f64;
                (cl / 0.1, cl, cd0 * (1.0 + cl * cl), 0.0)
            })
            .collect();
        rows.push((12.5, 0.9, 0.05, 0.0));
        // A wiggle below the top (as Xfoil leaves near clmax): skipped, not a stop.
        rows.push((9.5, 0.89, 0.5, 0.0));
        Polar {
            name: "t".into(),
            reynolds: re,
            mach: 0.0,
            rows,
        }
    }

    #[test]
    fn reads_the_attached_branch_and_power_law_reynolds_exactly() {
        let s = SectionDrag::new(&[polar(4e5), polar(2e5)]).unwrap();
        // On a polar, between its points (linear in cl: 1 + cl² chord error 0.0025).
        let at = s.cd(0.45, 2e5);
        let exact = 0.5 / 2e5f64.sqrt() * (1.0 + 0.45 * 0.45);
        assert!(
            (at.cd / exact - 1.0).abs() < 0.0025 / 1.2 + 1e-12,
            "{at:?} {exact}"
        );
        assert!(!at.clamped);
        // Between polars a power law in Re is exact in log–log: at a grid cl, to rounding.
        let mid = s.cd(0.4, 2.8e5);
        let exact = 0.5 / 2.8e5f64.sqrt() * 1.16;
        assert!((mid.cd / exact - 1.0).abs() < 1e-12, "{mid:?} {exact}");
        // A linear reading in Re would be off by over 1 %.
        let linear =
            0.5 * 1.16 * (1.0 / 2e5f64.sqrt() + 0.4 * (1.0 / 4e5f64.sqrt() - 1.0 / 2e5f64.sqrt()));
        assert!((linear / exact - 1.0).abs() > 0.01);
        // Past the top (cl 1.0) the stalled point is not read: clamped at the top.
        let high = s.cd(1.1, 3e5);
        assert!(high.clamped && high.cd < 0.05);
        assert!(s.cd(0.4, 1e5).clamped && s.cd(0.4, 1e6).clamped);
        // The attached top: cl 1.0 on both polars.
        assert!((s.clmax(3e5) - 1.0).abs() < 1e-12);
    }

    /// Three strips worked by hand on the polar above, S 0.3 m² (half 0.15), V/ν 1e6/m:
    /// root c 0.4 w 0.1 cl 0.4 → Re 4e5, cd 0.5/632.456·1.16 = 0.000917; share
    /// 0.000917·0.04/0.15 = 0.0002446; mid c 0.3 w 0.2 cl 0.5, Re 3e5 between the
    /// polars (log–log exact) cd 0.5/547.723·1.25 = 0.0011411, share 0.0004564; tip c 0.2
    /// w 0.2 cl 0.3, Re 2e5, cd 0.5/447.214·1.09 = 0.0012187, share 0.0003250. CDp
    /// 0.0010260.
    #[test]
    fn integrates_three_strips_as_by_hand() {
        let s = SectionDrag::new(&[polar(2e5), polar(4e5)]).unwrap();
        let strips = [
            (0.05, 0.4, 0.4, 0.1),
            (0.2, 0.3, 0.5, 0.2),
            (0.4, 0.2, 0.3, 0.2),
        ];
        let p = profile_drag(&strips, |_, cl, re| Some(s.cd(cl, re)), 1e6, 0.3).unwrap();
        let by_hand = [0.000_244_6, 0.000_456_4, 0.000_325_0];
        for (st, h) in p.strips.iter().zip(by_hand) {
            assert!((st.cd_share - h).abs() < 2e-7, "{st:?} vs {h}");
        }
        assert!((p.cd - 0.001_026_0).abs() < 3e-7, "{}", p.cd);
        assert_eq!(p.clamped, 0);
        assert!(profile_drag(&strips, |_, _, _| None, 1e6, 0.3).is_err());
    }
}
