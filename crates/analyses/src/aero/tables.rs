//! The aerodynamic tables of one aircraft, from the real programs: Xfoil clmax of the
//! section airfoils, the parasite buildup, AVL stick-fixed and trimmed sweeps, and stall
//! (MODELS §8): the CL at which the largest strip cl of the trimmed wing reaches the
//! sections' clmax at that flight's Reynolds number, at several altitudes, tabulated
//! against kinematic viscosity.
//!
//! AVL is incompressible and linear: a trimmed solution's strip cl and elevon depend on
//! CL alone, not on the speed. So one trimmed sweep over CL serves every altitude, and
//! stall is found on it without further AVL runs.

use super::parasite::{Buildup, Cd0Fit};
use super::polar::Fits;
use anyhow::{Result, bail};
use serde::Serialize;
use tailless_drivers::avl::Solution;

pub const G: f64 = 9.80665;

/// Section clmax against Reynolds number (the minimum over the root airfoils).
#[derive(Debug, Clone, Serialize)]
pub struct ClmaxCurve {
    /// (Re, clmax), Re increasing.
    pub points: Vec<(f64, f64)>,
    /// Reynolds numbers at which Xfoil gave no usable polar (clmax 1.0 there, per MODELS).
    pub failed: Vec<f64>,
}

impl ClmaxCurve {
    pub fn from_fits(per_re: &[(f64, Vec<Option<Fits>>)]) -> Self {
        let mut points = vec![];
        let mut failed = vec![];
        for (re, fits) in per_re {
            let v: Vec<f64> = fits.iter().flatten().map(|f| f.cl_max).collect();
            if v.len() == fits.len() && !v.is_empty() {
                points.push((*re, v.iter().copied().fold(f64::INFINITY, f64::min)));
            } else {
                failed.push(*re);
                points.push((*re, 1.0));
            }
        }
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        ClmaxCurve { points, failed }
    }

    /// clmax at a Reynolds number, linear in ln Re, held at the ends.
    pub fn at(&self, re: f64) -> f64 {
        let p = &self.points;
        match p.iter().position(|q| q.0 >= re) {
            None => p.last().map_or(1.0, |q| q.1),
            Some(0) => p[0].1,
            Some(i) => {
                let (a, b) = (p[i - 1], p[i]);
                let t = (re.ln() - a.0.ln()) / (b.0.ln() - a.0.ln());
                a.1 + t * (b.1 - a.1)
            }
        }
    }
}

/// A trimmed level-flight point: CL, α (deg), elevon (deg), CDi, Cm, largest strip cl.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrimPoint {
    pub cl: f64,
    pub alpha_deg: f64,
    pub elevon_deg: f64,
    pub cdi: f64,
    pub cm: f64,
    pub max_strip_cl: f64,
    /// (y of the leading edge m, chord m, cl, width m) of every starboard strip: stall at
    /// each strip's own Reynolds number, profile drag strip by strip.
    #[serde(skip)]
    pub strips: Vec<(f64, f64, f64, f64)>,
}

/// The aircraft as stall sees it: weight (N), reference area (m²), MAC (m), and where
/// the strips' clmax is read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StallWing {
    pub weight_n: f64,
    pub area_m2: f64,
    pub mac_m: f64,
    pub reynolds: StallReynolds,
}

/// Which Reynolds number a strip's clmax is read at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StallReynolds {
    /// The flight's Reynolds number on the MAC, for every strip (MODELS §8).
    Mac,
    /// Each strip's own chord: tip strips, at lower Reynolds number, stall first.
    Strip,
}

impl TrimPoint {
    pub fn of(s: &Solution) -> Self {
        TrimPoint {
            cl: s.cl,
            alpha_deg: s.alpha_deg,
            elevon_deg: s.controls.get("elevon").copied().unwrap_or(0.0),
            cdi: s.cdi,
            cm: s.cm,
            max_strip_cl: s
                .strips
                .iter()
                .map(|t| t.2)
                .fold(f64::NEG_INFINITY, f64::max),
            strips: s.strips.clone(),
        }
    }
}

/// Stall at one altitude (and temperature offset from the standard day).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stall {
    pub altitude_m: f64,
    /// K from the standard atmosphere's temperature at that altitude.
    pub temperature_offset_k: f64,
    pub kinematic_viscosity_m2_s: f64,
    pub cl_max: f64,
    pub stall_speed_m_s: f64,
    pub reynolds: f64,
    /// "trimmed" (the strip-cl crossing against the MAC's clmax), "stick-fixed" (the
    /// fallback (39)) or "strips" (each strip against its own section's clmax at its own
    /// Reynolds number, the elevon's as deflected: `--viscous strips`).
    pub method: &'static str,
}

/// Air at one altitude: density (kg/m³) and kinematic viscosity (m²/s).
#[derive(Debug, Clone, Copy)]
pub struct AirAt {
    pub altitude_m: f64,
    /// K from the standard atmosphere's temperature.
    pub temperature_offset_k: f64,
    pub density: f64,
    pub nu: f64,
}

impl AirAt {
    /// Level-flight airspeed (m/s) of a wing of `area_m2` carrying `weight_n` at `cl`:
    /// `√(2W/(ρ·S·CL))`.
    pub fn level_speed(&self, weight_n: f64, area_m2: f64, cl: f64) -> f64 {
        (2.0 * weight_n / (self.density * area_m2 * cl)).sqrt()
    }

    /// The Reynolds number on a chord of `mac_m` in that level flight.
    pub fn level_reynolds(&self, weight_n: f64, area_m2: f64, mac_m: f64, cl: f64) -> f64 {
        self.level_speed(weight_n, area_m2, cl) * mac_m / self.nu
    }
}

/// The CL where `max_strip_cl(CL) − clmax(Re(CL))` changes sign, linearly between the
/// two sweep points that bracket it.
pub fn stall_on(
    sweep: &[TrimPoint],
    clmax: &ClmaxCurve,
    wing: &StallWing,
    air: AirAt,
    method: &'static str,
) -> Option<Stall> {
    let StallWing {
        weight_n,
        area_m2: area,
        mac_m: mac,
        reynolds,
    } = *wing;
    let speed = |cl: f64| air.level_speed(weight_n, area, cl);
    let margin = |p: &TrimPoint| match reynolds {
        StallReynolds::Strip if !p.strips.is_empty() => p
            .strips
            .iter()
            .map(|&(_, c, cl, _)| cl - clmax.at(speed(p.cl) * c / air.nu))
            .fold(f64::NEG_INFINITY, f64::max),
        _ => p.max_strip_cl - clmax.at(speed(p.cl) * mac / air.nu),
    };
    let w = sweep
        .windows(2)
        .find(|w| margin(&w[0]) < 0.0 && margin(&w[1]) >= 0.0)?;
    let (m0, m1) = (margin(&w[0]), margin(&w[1]));
    let t = -m0 / (m1 - m0);
    let cl = w[0].cl + t * (w[1].cl - w[0].cl);
    let v = speed(cl);
    Some(Stall {
        altitude_m: air.altitude_m,
        temperature_offset_k: air.temperature_offset_k,
        kinematic_viscosity_m2_s: air.nu,
        cl_max: cl,
        stall_speed_m_s: v,
        reynolds: v * mac / air.nu,
        method,
    })
}

/// `CDi = c0 + k1·CL + k2·CL²` over a stick-fixed sweep: the vehicle's induced polar.
pub fn induced_polar(points: &[(f64, f64)]) -> Result<(f64, f64, f64)> {
    if points.len() < 3 {
        bail!("the induced polar needs 3 or more solved AVL cases");
    }
    let c = tailless_lsq::quadratic(points)
        .ok_or_else(|| anyhow::anyhow!("the induced-polar fit is singular"))?;
    Ok((c[0], c[1], c[2]))
}

/// Everything the tables hold, for the readable twin and the plots.
#[derive(Debug, Clone, Serialize)]
pub struct AeroTables {
    pub clmax: ClmaxCurve,
    pub parasite: Buildup,
    pub cd0_fit: Cd0Fit,
    /// (c0, k1, k2) of the stick-fixed induced polar.
    pub induced: (f64, f64, f64),
    pub trimmed: Vec<TrimPoint>,
    /// Altitude (m) the trimmed table's total CD is evaluated at (its CD0's Reynolds number).
    pub trimmed_reference_altitude_m: f64,
    pub trimmed_cd: Vec<f64>,
    /// The MAC Reynolds numbers of the core's trimmed CD table's columns.
    pub trimmed_reynolds_columns: Vec<f64>,
    /// The core's table: one row per trimmed CL, one CD per column.
    pub trimmed_cd_by_reynolds: Vec<Vec<f64>>,
    pub stall: Vec<Stall>,
    pub skipped_cases: Vec<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clmax_curve_interpolates_in_log_re_and_takes_the_minimum() {
        let fit = |c: f64| Fits {
            reynolds: 0.0,
            cl_max: c,
            alpha_cl_max_deg: 12.0,
            lift_slope_per_deg: 0.1,
            cl_at_zero_alpha: 0.3,
            cd0: 0.01,
            k1: 0.0,
            k2: 0.01,
            best_cl_cd: (0.0, 0.0, 0.0, 0.0),
            best_cl15_cd: (0.0, 0.0, 0.0, 0.0),
        };
        let c = ClmaxCurve::from_fits(&[
            (1e5, vec![Some(fit(1.2)), Some(fit(1.0))]),
            (4e5, vec![Some(fit(1.4)), Some(fit(1.3))]),
            (1e6, vec![None, Some(fit(1.5))]),
        ]);
        assert_eq!(c.failed, vec![1e6]);
        assert_eq!(c.at(1e5), 1.0);
        assert!((c.at(2e5) - 1.15).abs() < 1e-12, "{}", c.at(2e5));
        assert_eq!(c.at(5e4), 1.0);
    }

    #[test]
    fn stall_where_the_strips_reach_clmax() {
        // Strip cl 1.1 × CL; clmax 1.1 everywhere: stall at CL 1.0.
        let sweep: Vec<TrimPoint> = (1..=12)
            .map(|k| {
                let cl = 0.1 * k as f64;
                TrimPoint {
                    cl,
                    alpha_deg: 0.0,
                    elevon_deg: 0.0,
                    cdi: 0.0,
                    cm: 0.0,
                    max_strip_cl: 1.1 * cl,
                    strips: vec![],
                }
            })
            .collect();
        let clmax = ClmaxCurve {
            points: vec![(1e5, 1.1), (1e6, 1.1)],
            failed: vec![],
        };
        let air = AirAt {
            altitude_m: 0.0,
            temperature_offset_k: 0.0,
            density: 1.225,
            nu: 1.46e-5,
        };
        let wing = StallWing {
            weight_n: 7.573 * G,
            area_m2: 0.7605,
            mac_m: 0.308,
            reynolds: StallReynolds::Mac,
        };
        let s = stall_on(&sweep, &clmax, &wing, air, "trimmed").unwrap();
        assert!((s.cl_max - 1.0).abs() < 1e-9);
        // V = √(2W/(ρ S CL)) = √(2·74.27/(1.225·0.7605·1.0)) = 12.63 m/s.
        assert!(
            (s.stall_speed_m_s - 12.63).abs() < 0.01,
            "{}",
            s.stall_speed_m_s
        );
    }

    #[test]
    fn per_strip_reynolds_lets_a_small_tip_strip_stall_first() {
        // A root strip (0.4 m, cl = CL) and a tip strip (0.1 m, cl = 0.95·CL); clmax rises
        // steeply with Re. On the MAC (0.3 m) the root strip decides; on their own chords
        // the tip, at a quarter of the root's Reynolds number, reaches its clmax first.
        let sweep: Vec<TrimPoint> = (1..=40)
            .map(|k| {
                let cl = 0.04 * k as f64;
                TrimPoint {
                    cl,
                    alpha_deg: 0.0,
                    elevon_deg: 0.0,
                    cdi: 0.0,
                    cm: 0.0,
                    max_strip_cl: cl,
                    strips: vec![(0.1, 0.4, cl, 0.2), (1.2, 0.1, 0.95 * cl, 0.2)],
                }
            })
            .collect();
        let clmax = ClmaxCurve {
            points: vec![(5e4, 0.6), (5e5, 1.5)],
            failed: vec![],
        };
        let air = AirAt {
            altitude_m: 0.0,
            temperature_offset_k: 0.0,
            density: 1.225,
            nu: 1.46e-5,
        };
        let at = |reynolds| {
            let wing = StallWing {
                weight_n: 74.27,
                area_m2: 0.7605,
                mac_m: 0.3,
                reynolds,
            };
            stall_on(&sweep, &clmax, &wing, air, "trimmed").unwrap()
        };
        let (mac, strip) = (at(StallReynolds::Mac), at(StallReynolds::Strip));
        assert!(strip.cl_max < mac.cl_max - 0.05, "{strip:?} vs {mac:?}");
        assert!(strip.stall_speed_m_s > mac.stall_speed_m_s);
    }

    #[test]
    fn induced_polar_recovers_a_parabola() {
        let pts: Vec<(f64, f64)> = (0..8)
            .map(|k| {
                let cl = 0.1 * k as f64;
                (cl, 0.0001 + 0.002 * cl + 0.04 * cl * cl)
            })
            .collect();
        let (c0, k1, k2) = induced_polar(&pts).unwrap();
        assert!(
            (c0 - 0.0001).abs() < 1e-9 && (k1 - 0.002).abs() < 1e-9 && (k2 - 0.04).abs() < 1e-9
        );
    }

    mod properties {
        use super::*;
        use proptest::prelude::*;

        fn sweep(ratio: f64) -> Vec<TrimPoint> {
            (1..=30)
                .map(|k| {
                    let cl = 0.05 * k as f64;
                    TrimPoint {
                        cl,
                        alpha_deg: 0.0,
                        elevon_deg: 0.0,
                        cdi: 0.0,
                        cm: 0.0,
                        max_strip_cl: ratio * cl,
                        strips: vec![],
                    }
                })
                .collect()
        }

        proptest! {
            /// Stall on a sweep: heavier means faster, a better section means a higher
            /// CLmax, and the stall CL is where the strips meet the section's clmax.
            #[test]
            fn stall_moves_the_right_way(
                mass in 1.0f64..25.0,
                ratio in 1.0f64..1.3,
                c1 in 0.8f64..1.2,
                c2 in 1.2f64..1.5,
                h in 0.0f64..4000.0,
            ) {
                let clmax = ClmaxCurve { points: vec![(1e5, c1), (1e6, c2)], failed: vec![] };
                let air = AirAt { altitude_m: h, temperature_offset_k: 0.0, density: 1.225 * (-h / 8500.0).exp(), nu: 1.46e-5 * (h / 7000.0).exp() };
                let (s, mac) = (0.76, 0.31);
                let st = |m: f64, c: &ClmaxCurve| {
                    let wing = StallWing { weight_n: m * G, area_m2: s, mac_m: mac, reynolds: StallReynolds::Mac };
                    stall_on(&sweep(ratio), c, &wing, air, "trimmed")
                };
                // The strips run from below clmax (CL 0.05) to above it (1.5): a crossing
                // always exists, so every case is tested.
                let a = st(mass, &clmax);
                prop_assert!(a.is_some());
                let Some(a) = a else { return Ok(()) };
                prop_assert!((ratio * a.cl_max - clmax.at(a.reynolds)).abs() < 0.02);
                let heavier = st(mass * 1.3, &clmax);
                prop_assert!(heavier.is_some_and(|b| b.stall_speed_m_s > a.stall_speed_m_s));
                let better = ClmaxCurve { points: vec![(1e5, c1 + 0.05), (1e6, c2 + 0.05)], failed: vec![] };
                prop_assert!(st(mass, &better).is_some_and(|b| b.cl_max > a.cl_max));
            }
        }
    }
}
