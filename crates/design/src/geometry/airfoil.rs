//! Airfoil coordinates: Selig (trailing edge → upper → leading edge → lower → trailing
//! edge) and Lednicer (point counts, then upper and lower from the leading edge) .dat
//! files, as upper and lower surfaces from the leading edge, chord 1.

use anyhow::{Result, anyhow, bail};
use std::path::Path;

#[derive(Debug, Clone, PartialEq)]
pub struct Airfoil {
    pub name: String,
    /// Upper surface, x increasing from the leading edge, chord 1.
    pub upper: Vec<(f64, f64)>,
    /// Lower surface, x increasing from the leading edge, chord 1.
    pub lower: Vec<(f64, f64)>,
}

fn pairs(path: &Path, lines: &[(usize, &str)]) -> Result<Vec<(f64, f64)>> {
    lines
        .iter()
        .map(|&(n, l)| {
            let v: Vec<f64> = l
                .split_whitespace()
                .filter_map(|w| w.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .collect();
            match v.as_slice() {
                [x, y] => Ok((*x, *y)),
                _ => Err(anyhow!(
                    "{}:{n}: expected 'x y', got '{}'",
                    path.display(),
                    l.trim()
                )),
            }
        })
        .collect()
}

/// Linear interpolation on a polyline sorted by x, clamped to its ends.
pub fn interp(pts: &[(f64, f64)], x: f64) -> f64 {
    let x = x.clamp(pts[0].0, pts[pts.len() - 1].0);
    let i = pts.partition_point(|p| p.0 <= x).clamp(1, pts.len() - 1);
    let (a, b) = (pts[i - 1], pts[i]);
    if b.0 > a.0 {
        a.1 + (x - a.0) / (b.0 - a.0) * (b.1 - a.1)
    } else {
        a.1
    }
}

/// Sorted by x, duplicates dropped: the form the interpolation needs.
fn surface(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    pts.dedup_by(|b, a| (b.0 - a.0).abs() < 1e-12);
    pts
}

impl Airfoil {
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l))
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, name) = lines
            .next()
            .ok_or_else(|| anyhow!("{}: empty airfoil file", path.display()))?;
        let rest: Vec<(usize, &str)> = lines.collect();
        let pts = pairs(path, &rest)?;
        let (upper, lower) = match pts.first() {
            // Lednicer: the first pair counts the upper and lower points.
            Some(&(nu, nl)) if nu > 1.5 && nl > 1.5 && nu.fract() == 0.0 && nl.fract() == 0.0 => {
                let (nu, nl) = (nu as usize, nl as usize);
                if pts.len() != 1 + nu + nl {
                    bail!(
                        "{}: Lednicer header promises {nu} + {nl} points, the file has {}",
                        path.display(),
                        pts.len() - 1
                    );
                }
                (pts[1..=nu].to_vec(), pts[1 + nu..].to_vec())
            }
            _ => {
                if pts.len() < 5 {
                    bail!(
                        "{}: {} points are too few for an airfoil",
                        path.display(),
                        pts.len()
                    );
                }
                let le = pts
                    .iter()
                    .enumerate()
                    .min_by(|a, b| a.1.0.total_cmp(&b.1.0))
                    .map_or(0, |(i, _)| i);
                (pts[..=le].to_vec(), pts[le..].to_vec())
            }
        };
        let af = Airfoil {
            name: name.trim().to_string(),
            upper: surface(upper),
            lower: surface(lower),
        };
        for (s, pts) in [("upper", &af.upper), ("lower", &af.lower)] {
            if pts.len() < 2 || pts.iter().any(|p| p.0 < -0.01 || p.0 > 1.01) {
                bail!(
                    "{}: the {s} surface is not a chord-1 contour (x outside [0, 1] or too few points)",
                    path.display()
                );
            }
        }
        if af.thickness_at(0.3) <= 0.0 {
            bail!(
                "{}: upper and lower surfaces cross (no thickness at 30 % chord)",
                path.display()
            );
        }
        Ok(af)
    }

    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow!("cannot read airfoil file {}: {e}", path.display()))?;
        Self::parse(&text, path)
    }

    pub fn upper_at(&self, x: f64) -> f64 {
        interp(&self.upper, x)
    }

    pub fn lower_at(&self, x: f64) -> f64 {
        interp(&self.lower, x)
    }

    pub fn thickness_at(&self, x: f64) -> f64 {
        self.upper_at(x) - self.lower_at(x)
    }

    /// The same camber line with the thickness scaled by `k`.
    pub fn thickness_scaled(&self, k: f64) -> Airfoil {
        let scale = |pts: &[(f64, f64)]| {
            pts.iter()
                .map(|&(x, y)| {
                    let camber = 0.5 * (self.upper_at(x) + self.lower_at(x));
                    (x, camber + k * (y - camber))
                })
                .collect()
        };
        Airfoil {
            name: self.name.clone(),
            upper: scale(&self.upper),
            lower: scale(&self.lower),
        }
    }

    /// Largest camber over chord: the mean line's highest point.
    pub fn max_camber(&self) -> f64 {
        Self::stations(200)
            .map(|x| 0.5 * (self.upper_at(x) + self.lower_at(x)))
            .fold(0.0, f64::max)
    }

    /// The same shapes of mean line and thickness scaled to a largest thickness and
    /// camber (over chord), as Xfoil's `GDES` `TSET` does; a camber of 0 gives the
    /// symmetric section of the thickness.
    pub fn reproportioned(&self, thickness: f64, camber: f64) -> Airfoil {
        let (t0, _, _) = self.section_properties();
        let c0 = self.max_camber();
        let kt = thickness / t0;
        let kc = if c0 > 0.0 { camber / c0 } else { 0.0 };
        let scale = |pts: &[(f64, f64)]| {
            pts.iter()
                .map(|&(x, y)| {
                    let mean = 0.5 * (self.upper_at(x) + self.lower_at(x));
                    (x, kc * mean + kt * (y - mean))
                })
                .collect()
        };
        Airfoil {
            name: format!("{} t{:.3} f{:.3}", self.name, thickness, camber),
            upper: scale(&self.upper),
            lower: scale(&self.lower),
        }
    }

    /// Stations for integrals: cosine-spaced, dense at the leading edge.
    fn stations(n: usize) -> impl Iterator<Item = f64> {
        (0..=n).map(move |k| 0.5 * (1.0 - (std::f64::consts::PI * k as f64 / n as f64).cos()))
    }

    /// `(max thickness, cross-section area, perimeter)` per chord (area per chord²).
    pub fn section_properties(&self) -> (f64, f64, f64) {
        let xs: Vec<f64> = Self::stations(200).collect();
        let mut area = 0.0;
        let mut perimeter = 0.0;
        let mut tmax: f64 = 0.0;
        for w in xs.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (ta, tb) = (self.thickness_at(a), self.thickness_at(b));
            area += 0.5 * (ta + tb) * (b - a);
            tmax = tmax.max(tb);
            let du = self.upper_at(b) - self.upper_at(a);
            let dl = self.lower_at(b) - self.lower_at(a);
            perimeter += ((b - a).powi(2) + du * du).sqrt() + ((b - a).powi(2) + dl * dl).sqrt();
        }
        (tmax, area, perimeter)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SELIG: &str = "diamond\n1 0\n0.5 0.1\n0 0\n0.5 -0.1\n1 0\n";

    #[test]
    fn reproportioned_clark_y_has_the_thickness_and_camber_asked() {
        let text = include_str!("../../../../tables/propellers/clarky.dat");
        let a = Airfoil::parse(text, Path::new("clarky.dat")).unwrap();
        let (t, _, _) = a.section_properties();
        // Clark Y: 11.7 % thick, 3.4–3.6 % camber (its flat lower surface from 30 %).
        assert!((t - 0.117).abs() < 0.002, "{t}");
        assert!(
            (0.033..0.037).contains(&a.max_camber()),
            "{}",
            a.max_camber()
        );
        let e = a.reproportioned(0.0425, 0.053);
        let (te, _, _) = e.section_properties();
        assert!((te - 0.0425).abs() < 1e-4, "{te}");
        assert!((e.max_camber() - 0.053).abs() < 1e-4, "{}", e.max_camber());
    }

    #[test]
    fn a_diamond_in_both_formats() {
        let a = Airfoil::parse(SELIG, Path::new("d.dat")).unwrap();
        assert!((a.thickness_at(0.5) - 0.2).abs() < 1e-12);
        let (t, area, per) = a.section_properties();
        // Rhombus of diagonals 1 and 0.2: area 0.1, perimeter 4·√(0.25 + 0.01).
        assert!(
            (t - 0.2).abs() < 1e-3 && (area - 0.1).abs() < 1e-4,
            "{t} {area}"
        );
        assert!((per - 4.0 * 0.26f64.sqrt()).abs() < 1e-6, "{per}");
        let led = Airfoil::parse(
            "diamond\n3. 3.\n\n0 0\n0.5 0.1\n1 0\n\n0 0\n0.5 -0.1\n1 0\n",
            Path::new("l.dat"),
        )
        .unwrap();
        assert_eq!(led.upper, a.upper);
        assert_eq!(led.lower, a.lower);
        let thin = a.thickness_scaled(0.5);
        assert!((thin.thickness_at(0.5) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn bad_files_name_file_and_line() {
        let e = Airfoil::parse("x\n1 0\n0.5 zero\n", Path::new("bad.dat"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.dat:3"), "{e}");
        let e = Airfoil::parse("x\n3 3\n0 0\n", Path::new("l.dat"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("Lednicer"), "{e}");
    }
}
