//! The 3D packer (MODELS §7): a region of one section cut into slabs one cell length
//! thick along the region's aft bound; each slab's two faces cut the mold lines into
//! airfoil-like contours, and the cells of a slab must fit inside both — which is what
//! makes twist within a slab and taper > 1 come out right instead of being assumed away.
//! Cells whose corners would leave the region's spanwise bounds are dropped.

use super::section::{Contour, pack};
use crate::geometry::wing::{Section, Wing};
// The packing inputs are the aircraft definition's; here under their old path.
use crate::definition::{CellShape, Region};
use anyhow::{Result, bail};

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PackedCell {
    pub region: String,
    pub center_m: [f64; 3],
    /// Extents along the cell's own axes: along the slab, across it in the cut, vertical.
    pub dims_m: [f64; 3],
    /// The cell's axes in the body frame (unit vectors): along the slab, in the cut, up.
    pub axes: [[f64; 3]; 3],
}

/// The in-cut direction for a slab direction `n` (x–y): perpendicular to it, pointing aft.
fn cut_direction(n: [f64; 2]) -> [f64; 2] {
    let t = [n[1], -n[0]];
    if t[0] < 0.0 { [-t[0], -t[1]] } else { t }
}

fn dot2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// A point of the section's mold surface: chord fraction `f`, span fraction `eta`,
/// upper or lower, with the airfoils blended, twisted about the pivot and shrunk about
/// mid-chord by `shrink` (skin thickness).
fn surface(s: &Section, f: f64, eta: f64, upper: bool, shrink: f64) -> [f64; 3] {
    let le = s.le_at(eta);
    let c = s.chord_at(eta);
    let fs = 0.5 + shrink * (f - 0.5);
    let y_of = |a: &crate::geometry::airfoil::Airfoil| {
        if upper {
            a.upper_at(fs)
        } else {
            a.lower_at(fs)
        }
    };
    let yc = shrink * ((1.0 - eta) * y_of(&s.root_airfoil) + eta * y_of(&s.tip_airfoil));
    let twist = s.root_twist_rad + (s.tip_twist_rad - s.root_twist_rad) * eta;
    let dx = (fs - s.twist_pivot) * c;
    [
        le[0] + s.twist_pivot * c + dx * twist.cos() + yc * c * twist.sin(),
        le[1],
        le[2] - dx * twist.sin() + yc * c * twist.cos(),
    ]
}

/// The cut of the section by the vertical plane through `p` (x–y) with normal `n`:
/// (u, z) contours with u along `t`, from mold lines at chord fractions `fs`.
fn cut(
    s: &Section,
    p: [f64; 2],
    n: [f64; 2],
    t: [f64; 2],
    fs: &[f64],
    shrink: f64,
) -> Option<Contour> {
    let mut upper = vec![];
    let mut lower = vec![];
    for &f in fs {
        for (is_upper, out) in [(true, &mut upper), (false, &mut lower)] {
            let a = surface(s, f, 0.0, is_upper, shrink);
            let b = surface(s, f, 1.0, is_upper, shrink);
            // The root section continues into its mirror image across the centre line: an
            // oblique cut near the root crosses the other half's mold lines there.
            let sides: &[f64] = if s.root_le[1].abs() < 1e-12 {
                &[1.0, -1.0]
            } else {
                &[1.0]
            };
            for &side in sides {
                let (a2, b2) = ([a[0], side * a[1]], [b[0], side * b[1]]);
                let d = [b2[0] - a2[0], b2[1] - a2[1]];
                let denom = dot2(d, n);
                if denom.abs() < 1e-12 {
                    continue;
                }
                // Mold lines are straight: solve for where this one crosses the plane.
                let eta = dot2([p[0] - a2[0], p[1] - a2[1]], n) / denom;
                if !(0.0..=1.0).contains(&eta) || (side < 0.0 && eta == 0.0) {
                    continue;
                }
                let m = surface(s, f, eta, is_upper, shrink);
                out.push((dot2([m[0] - p[0], side * m[1] - p[1]], t), m[2]));
                break;
            }
        }
    }
    upper.sort_by(|a, b| a.0.total_cmp(&b.0));
    lower.sort_by(|a, b| a.0.total_cmp(&b.0));
    (upper.len() >= 2 && lower.len() >= 2).then_some(Contour { upper, lower })
}

/// The part of two contours both contain: the lower of the uppers, the higher of the lowers.
fn intersect(a: &Contour, b: &Contour) -> Contour {
    let mut us: Vec<f64> = a
        .upper
        .iter()
        .chain(&a.lower)
        .chain(&b.upper)
        .chain(&b.lower)
        .map(|p| p.0)
        .collect();
    us.sort_by(f64::total_cmp);
    us.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
    let lo = a.upper[0]
        .0
        .max(a.lower[0].0)
        .max(b.upper[0].0)
        .max(b.lower[0].0);
    let hi = a.upper[a.upper.len() - 1]
        .0
        .min(a.lower[a.lower.len() - 1].0)
        .min(b.upper[b.upper.len() - 1].0)
        .min(b.lower[b.lower.len() - 1].0);
    let us: Vec<f64> = us.into_iter().filter(|&u| u >= lo && u <= hi).collect();
    let (mut upper, mut lower) = (vec![], vec![]);
    for u in us {
        let (al, au) = a.gap(u, u);
        let (bl, bu) = b.gap(u, u);
        upper.push((u, au.min(bu)));
        lower.push((u, al.max(bl)));
    }
    Contour { upper, lower }
}

/// One slab of a region: where its inboard face stands, the contour both faces share
/// (u along the cut, z up), the region's bounds in u, and the 2D packing of the cut.
#[derive(Debug, Clone)]
pub struct Slab {
    pub p0: [f64; 2],
    pub contour: Contour,
    pub u_fore: f64,
    pub u_aft: f64,
    pub rects: Vec<super::section::Rect>,
}

/// A region's frame: the slab direction `n` (along the aft bound, inboard), the cut
/// direction `t` (aft), the region's corners (fore/aft, inboard/outboard) in x–y.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    pub n: [f64; 2],
    pub t: [f64; 2],
    pub corners: [[f64; 2]; 4],
    pub y_range: (f64, f64),
}

/// Packs one region of `wing` (starboard side) with `cell`, chords shrunk by `shrink`.
pub fn pack_region(
    wing: &Wing,
    r: &Region,
    cell: &CellShape,
    shrink: f64,
) -> Result<Vec<PackedCell>> {
    let (f, slabs) = region_slabs(wing, r, cell, shrink)?;
    let (n, t, l) = (f.n, f.t, cell.length_m);
    let (y_lo, y_hi) = f.y_range;
    let mut cells = vec![];
    for sl in slabs {
        let p0 = sl.p0;
        for rect in sl.rects {
            let u = 0.5 * (rect.x0 + rect.x1);
            let z = 0.5 * (rect.z0 + rect.z1);
            let center = [
                p0[0] + u * t[0] - 0.5 * l * n[0],
                p0[1] + u * t[1] - 0.5 * l * n[1],
                z,
            ];
            let du = rect.x1 - rect.x0;
            let dims = [l, du, rect.z1 - rect.z0];
            // Drop cells whose footprint leaves the region's spanwise bounds.
            let ys = [-0.5, 0.5]
                .into_iter()
                .flat_map(|a| [-0.5, 0.5].map(move |b| center[1] + a * l * n[1] + b * du * t[1]));
            if ys.into_iter().any(|y| y < y_lo - 1e-9 || y > y_hi + 1e-9) {
                continue;
            }
            cells.push(PackedCell {
                region: r.name.clone(),
                center_m: center,
                dims_m: dims,
                axes: [[n[0], n[1], 0.0], [t[0], t[1], 0.0], [0.0, 0.0, 1.0]],
            });
        }
    }
    Ok(cells)
}

/// The slabs of a region, each with its cut and 2D packing (for the packer and plots).
pub fn region_slabs(
    wing: &Wing,
    r: &Region,
    cell: &CellShape,
    shrink: f64,
) -> Result<(Frame, Vec<Slab>)> {
    let Some(s) = wing.sections.get(r.section) else {
        bail!(
            "packing region '{}': section {} does not exist (the wing has {})",
            r.name,
            r.section,
            wing.sections.len()
        );
    };
    for (name, v) in [
        ("fore_inboard", r.fore_inboard),
        ("fore_outboard", r.fore_outboard),
        ("aft_inboard", r.aft_inboard),
        ("aft_outboard", r.aft_outboard),
        ("span_start", r.span_start),
        ("span_end", r.span_end),
    ] {
        if !(0.0..=1.0).contains(&v) {
            bail!(
                "packing region '{}': {name} = {v} must be a fraction in [0, 1]",
                r.name
            );
        }
    }
    if r.fore_inboard >= r.aft_inboard
        || r.fore_outboard >= r.aft_outboard
        || r.span_start >= r.span_end
    {
        bail!(
            "packing region '{}': the fore bound must lie ahead of the aft bound and span_start below span_end",
            r.name
        );
    }
    let at = |eta: f64, frac: f64| {
        let le = s.le_at(eta);
        [le[0] + frac * s.chord_at(eta), le[1]]
    };
    let (ai, ao) = (
        at(r.span_start, r.aft_inboard),
        at(r.span_end, r.aft_outboard),
    );
    let (fi, fo) = (
        at(r.span_start, r.fore_inboard),
        at(r.span_end, r.fore_outboard),
    );
    let len = ((ai[0] - ao[0]).powi(2) + (ai[1] - ao[1]).powi(2)).sqrt();
    let n = [(ai[0] - ao[0]) / len, (ai[1] - ao[1]) / len];
    let t = cut_direction(n);
    let fs: Vec<f64> = (0..=60)
        .map(|k| 0.5 * (1.0 - (std::f64::consts::PI * k as f64 / 60.0).cos()))
        .collect();
    let (y_lo, y_hi) = (s.le_at(r.span_start)[1], s.le_at(r.span_end)[1]);
    let bound = |p: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        // Where the bound line a→b crosses the plane through p, in u.
        let d = [b[0] - a[0], b[1] - a[1]];
        let tau = dot2([p[0] - a[0], p[1] - a[1]], n) / dot2(d, n);
        let q = [a[0] + tau * d[0], a[1] + tau * d[1]];
        dot2([q[0] - p[0], q[1] - p[1]], t)
    };
    let frame = Frame {
        n,
        t,
        corners: [fi, fo, ao, ai],
        y_range: (y_lo, y_hi),
    };
    let l = cell.length_m;
    let mut slabs = vec![];
    let mut k = 0;
    while (k as f64 + 1.0) * l <= len + 1e-12 && k < 10_000 {
        // The slab between the faces at k·l and (k + 1)·l from the inboard aft corner.
        let p0 = [ai[0] - k as f64 * l * n[0], ai[1] - k as f64 * l * n[1]];
        let p1 = [p0[0] - l * n[0], p0[1] - l * n[1]];
        k += 1;
        let (Some(c0), Some(c1)) = (cut(s, p0, n, t, &fs, shrink), cut(s, p1, n, t, &fs, shrink))
        else {
            continue;
        };
        let contour = intersect(&c0, &c1);
        if contour.upper.len() < 2 {
            continue;
        }
        let u_fore = bound(p0, fi, fo).max(bound(p1, fi, fo));
        let u_aft = bound(p0, ai, ao).min(bound(p1, ai, ao));
        let rects = pack(&contour, u_fore, u_aft, cell.width_m, cell.height_m);
        slabs.push(Slab {
            p0,
            contour,
            u_fore,
            u_aft,
            rects,
        });
    }
    Ok((frame, slabs))
}

/// The corners of a packed cell, body frame.
pub fn corners(c: &PackedCell) -> Vec<[f64; 3]> {
    let mut out = vec![];
    for a in [-0.5, 0.5] {
        for b in [-0.5, 0.5] {
            for d in [-0.5, 0.5] {
                let o = [a * c.dims_m[0], b * c.dims_m[1], d * c.dims_m[2]];
                out.push([0, 1, 2].map(|i| {
                    c.center_m[i] + o[0] * c.axes[0][i] + o[1] * c.axes[1][i] + o[2] * c.axes[2][i]
                }));
            }
        }
    }
    out
}

/// Whether a body-frame point lies inside the (shrunk) wing: the vertical cut through
/// it, normal to `n`, must have it between the lower and upper surfaces.
pub fn inside(wing: &Wing, point: [f64; 3], n: [f64; 2], shrink: f64, tol: f64) -> bool {
    let t = cut_direction(n);
    let fs: Vec<f64> = (0..=200)
        .map(|k| 0.5 * (1.0 - (std::f64::consts::PI * k as f64 / 200.0).cos()))
        .collect();
    let y = point[1].abs();
    wing.sections
        .iter()
        .filter(|s| s.root_le[1] - tol <= y && y <= s.tip_le[1] + tol)
        .any(|s| {
            let p = [point[0], y];
            cut(s, p, n, t, &fs, shrink).is_some_and(|c| {
                let u0 = c.upper[0].0.max(c.lower[0].0);
                let u1 = c.upper[c.upper.len() - 1]
                    .0
                    .min(c.lower[c.lower.len() - 1].0);
                if !(u0 - tol..=u1 + tol).contains(&0.0) {
                    return false;
                }
                let (lo, hi) = c.gap(0.0, 0.0);
                point[2] >= lo - tol && point[2] <= hi + tol
            })
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::definition::Aircraft;

    fn itu() -> Wing {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tables/itu-tailless/aircraft.toml");
        Aircraft::load(&path).unwrap().wing
    }

    #[test]
    fn every_cell_lies_inside_the_wing_and_none_overlap() {
        let wing = itu();
        let region = Region {
            name: "inner".into(),
            section: 0,
            fore_inboard: 0.1,
            fore_outboard: 0.1,
            aft_inboard: 0.7,
            aft_outboard: 0.7,
            span_start: 0.0,
            span_end: 0.5,
        };
        let cell = CellShape {
            length_m: 0.065,
            width_m: 0.03,
            height_m: 0.018,
            mass_kg: 0.048,
        };
        let cells = pack_region(&wing, &region, &cell, 0.95).unwrap();
        assert!(cells.len() >= 4, "{} cells", cells.len());
        for (i, c) in cells.iter().enumerate() {
            let n = [c.axes[0][0], c.axes[0][1]];
            for p in corners(c) {
                // 0.1 mm: the checker's contour is resolved at other chord stations.
                assert!(
                    inside(&wing, p, n, 0.95, 1e-4),
                    "cell {i} corner {p:?} outside the wing"
                );
            }
        }
        // Same region, same axes: overlap is a test in the cells' own coordinates.
        for (i, a) in cells.iter().enumerate() {
            for b in &cells[i + 1..] {
                let d: Vec<f64> = (0..3)
                    .map(|k| {
                        (0..3)
                            .map(|j| (b.center_m[j] - a.center_m[j]) * a.axes[k][j])
                            .sum::<f64>()
                            .abs()
                    })
                    .collect();
                let apart = (0..3).any(|k| d[k] >= 0.5 * (a.dims_m[k] + b.dims_m[k]) - 1e-9);
                assert!(apart, "cells overlap: {a:?} {b:?}");
            }
        }
    }

    #[test]
    fn the_itu_packing_passes_the_checker() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tables/itu-tailless/aircraft.toml");
        let ac = Aircraft::load(&path).unwrap();
        let p = ac.packing.clone().unwrap();
        let cells = crate::packing::pack_aircraft(&ac, &p).unwrap();
        assert_eq!(cells.len(), 20);
        for c in &cells {
            let n = [c.axes[0][0], c.axes[0][1]];
            for q in corners(c) {
                assert!(
                    inside(&ac.wing, q, n, p.shrink, 1e-4),
                    "corner {q:?} outside"
                );
            }
        }
    }

    #[test]
    fn reverse_taper_and_twist_within_a_slab_stay_inside() {
        // A section that grows outboard (taper 1.6) with 6° of twist: the cells of each
        // slab must fit the smaller of its two faces, which the checker verifies.
        let af = crate::geometry::airfoil::Airfoil::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../tables/itu-tailless/mh78.dat"),
        )
        .unwrap();
        let wing = Wing::build(vec![crate::geometry::wing::SectionDef {
            root_chord_m: Some(0.25),
            span_m: 0.8,
            taper: 1.6,
            sweep_rad: (-5f64).to_radians(),
            dihedral_rad: 3f64.to_radians(),
            twist_rad: 6f64.to_radians(),
            twist_pivot: 0.25,
            root_airfoil: af.clone(),
            tip_airfoil: af,
            controls: vec![],
        }])
        .unwrap();
        let region = Region {
            name: "r".into(),
            section: 0,
            fore_inboard: 0.05,
            fore_outboard: 0.05,
            aft_inboard: 0.8,
            aft_outboard: 0.8,
            span_start: 0.0,
            span_end: 1.0,
        };
        let cell = CellShape {
            length_m: 0.06,
            width_m: 0.025,
            height_m: 0.012,
            mass_kg: 0.03,
        };
        let cells = pack_region(&wing, &region, &cell, 1.0).unwrap();
        assert!(cells.len() >= 10, "{}", cells.len());
        for c in &cells {
            let n = [c.axes[0][0], c.axes[0][1]];
            for q in corners(c) {
                assert!(inside(&wing, q, n, 1.0, 1e-4), "corner {q:?} outside");
            }
        }
    }

    #[test]
    fn too_few_cells_is_an_error() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tables/itu-tailless/aircraft.toml");
        let ac = Aircraft::load(&path).unwrap();
        let mut p = ac.packing.clone().unwrap();
        p.regions[0].min_cells = 500;
        let e = crate::packing::pack_aircraft(&ac, &p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("fewer than its min_cells = 500"), "{e}");
        // The series multiple cuts the aftmost cells: 20 → 15 when max is 16 (8 per side).
        p.regions[0].min_cells = 0;
        p.regions[0].max_cells = Some(16);
        let cells = crate::packing::pack_aircraft(&ac, &p).unwrap();
        assert_eq!(cells.len() % 5, 0);
        assert!(cells.len() <= 16);
    }

    #[test]
    fn bad_regions_are_rejected() {
        let wing = itu();
        let mut r = Region {
            name: "r".into(),
            section: 3,
            fore_inboard: 0.1,
            fore_outboard: 0.1,
            aft_inboard: 0.7,
            aft_outboard: 0.7,
            span_start: 0.0,
            span_end: 0.5,
        };
        let cell = CellShape {
            length_m: 0.065,
            width_m: 0.03,
            height_m: 0.018,
            mass_kg: 0.048,
        };
        assert!(
            pack_region(&wing, &r, &cell, 1.0)
                .unwrap_err()
                .to_string()
                .contains("section 3")
        );
        r.section = 0;
        r.aft_inboard = 0.05;
        assert!(
            pack_region(&wing, &r, &cell, 1.0)
                .unwrap_err()
                .to_string()
                .contains("ahead of the aft bound")
        );
    }
}
