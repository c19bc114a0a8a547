//! The parametric propeller (thesis A.3): diameter, pitch, blades, hub radius, style,
//! blade section, solidity scale and material. Per style, the blade's chord and angle
//! along r/R come from regressions fitted at run time on the UIUC geometries shipped in
//! `tables/propellers/`; the mass from a regression on APC's stated masses.
//!
//! Forms (least squares, per style):
//! - `ln(c/R) = Σₖ aₖ·xᵏ (k ≤ 4) + p·ln(D / 10 in)` — the `p` term only when the style
//!   has props of two or more diameters;
//! - `β = atan(P/(π·D·x)) + Σₖ bₖ·xᵏ (k ≤ 4)`: the helix of the nominal pitch plus the
//!   style's departure from it (the hub's lower angles, the tip's washout).

use anyhow::{Result, anyhow, bail};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::f64::consts::PI;
use tailless_design::blade::geometry::Geometry;
use tailless_design::blade::section::SectionModel;

const INCH: f64 = 0.0254;
const DEGREE: usize = 4;

/// The UIUC geometries the regressions are fitted on: (style, diameter in, pitch in, text).
const UIUC_GEOMETRIES: [(&str, f64, f64, &str); 3] = [
    (
        "apce",
        11.0,
        7.0,
        include_str!("../../../tables/propellers/apce_11x7_geom.txt"),
    ),
    (
        "apce",
        9.0,
        6.0,
        include_str!("../../../tables/propellers/apce_9x6_geom.txt"),
    ),
    (
        "apcsf",
        10.0,
        4.7,
        include_str!("../../../tables/propellers/apcsf_10x4.7_geom.txt"),
    ),
];

/// APC's stated masses (PE0 `TOTAL WEIGHT (Kg)`), all of specific gravity 1.70:
/// (style, diameter in, mass kg).
const APC_MASSES: [(&str, f64, f64); 3] = [
    ("apce", 11.0, 0.023957),
    ("apce", 9.0, 0.018397),
    ("apcsf", 10.0, 0.010675),
];
const APC_DENSITY_KG_M3: f64 = 1700.0;

/// Blade materials and their densities, kg/m³.
pub const MATERIALS: [(&str, f64); 4] = [
    // APC's glass-filled composite: the specific gravity its PE0 files state.
    ("plastic", 1700.0),
    ("nylon", 1140.0),
    ("carbon", 1550.0),
    ("wood", 650.0),
];

/// Blade stations (r/R, c/R, β°).
pub type Stations = Vec<(f64, f64, f64)>;

/// A measured blade: name, diameter (in), pitch (in), stations.
type MeasuredProp = (String, f64, f64, Stations);

/// One style's fitted blade shape.
#[derive(Debug, Clone, Serialize)]
pub struct StyleFit {
    pub style: String,
    pub propellers: Vec<String>,
    pub points: usize,
    /// `[a0 … a4, p]` of `ln(c/R)` (p = 0 when not fitted).
    pub chord_coefficients: Vec<f64>,
    /// `[b0 … b4]` of the β departure, degrees.
    pub beta_coefficients_deg: Vec<f64>,
    /// R² of c/R and of β (degrees) on the fitted stations.
    pub chord_r2: f64,
    pub beta_r2: f64,
    /// Diameters (in) and pitch/diameter ratios the fit has seen.
    pub diameter_range_in: (f64, f64),
    pub pitch_ratio_range: (f64, f64),
}

/// A mass law `m = ρ·exp(c0)·D^c1` (D in inches, ρ the material density).
#[derive(Debug, Clone, Serialize)]
pub struct MassFit {
    pub style: String,
    /// ln of the volume (m³) at D = 1 in, and the diameter exponent.
    pub ln_volume_m3: f64,
    pub exponent: f64,
    /// Whether the exponent was fitted on this style's data or borrowed from the pooled fit.
    pub exponent_fitted: bool,
    pub diameter_range_in: (f64, f64),
    pub points: usize,
}

fn r2(y: &[f64], pred: &[f64]) -> f64 {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let ss_tot: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    let ss_res: f64 = y.iter().zip(pred).map(|(v, p)| (v - p).powi(2)).sum();
    1.0 - ss_res / ss_tot
}

fn least_squares(rows: &[Vec<f64>], y: &[f64]) -> Result<Vec<f64>> {
    let a = DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j]);
    let b = DVector::from_column_slice(y);
    let x = tailless_lsq::linear(&a, &b).map_err(|e| anyhow!("regression: {e}"))?;
    Ok(x.iter().copied().collect())
}

fn helix_deg(pitch_ratio: f64, x: f64) -> f64 {
    (pitch_ratio / (PI * x)).atan().to_degrees()
}

fn powers(x: f64) -> impl Iterator<Item = f64> {
    (0..=DEGREE).map(move |k| x.powi(k as i32))
}

impl StyleFit {
    /// Fits one style on (name, diameter in, pitch in, stations (x, c/R, β°)).
    fn fit(style: &str, props: &[MeasuredProp]) -> Result<Self> {
        let diameters: Vec<f64> = props.iter().map(|p| p.1).collect();
        let dmin = diameters.iter().copied().fold(f64::INFINITY, f64::min);
        let dmax = diameters.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let with_d = dmax > dmin * 1.01;
        let (mut rows_c, mut y_c, mut rows_b, mut y_b) = (vec![], vec![], vec![], vec![]);
        for (_, d, p, stations) in props {
            for &(x, c, b) in stations {
                let mut row: Vec<f64> = powers(x).collect();
                if with_d {
                    row.push((d / 10.0).ln());
                }
                rows_c.push(row);
                y_c.push(c.ln());
                rows_b.push(powers(x).collect());
                y_b.push(b - helix_deg(p / d, x));
            }
        }
        if rows_c.len() <= DEGREE + 2 {
            bail!("style {style}: too few stations to fit");
        }
        let mut a = least_squares(&rows_c, &y_c)?;
        if !with_d {
            a.push(0.0);
        }
        let b = least_squares(&rows_b, &y_b)?;
        let mut fit = StyleFit {
            style: style.to_string(),
            propellers: props.iter().map(|p| p.0.clone()).collect(),
            points: y_c.len(),
            chord_coefficients: a,
            beta_coefficients_deg: b,
            chord_r2: 0.0,
            beta_r2: 0.0,
            diameter_range_in: (dmin, dmax),
            pitch_ratio_range: props.iter().fold((f64::INFINITY, 0.0), |r, p| {
                (r.0.min(p.2 / p.1), r.1.max(p.2 / p.1))
            }),
        };
        let (mut c_meas, mut c_pred, mut b_meas, mut b_pred) = (vec![], vec![], vec![], vec![]);
        for (_, d, p, stations) in props {
            for &(x, c, b) in stations {
                let (cp, bp) = fit.at(x, *d, *p);
                c_meas.push(c);
                c_pred.push(cp);
                b_meas.push(b);
                b_pred.push(bp);
            }
        }
        fit.chord_r2 = r2(&c_meas, &c_pred);
        fit.beta_r2 = r2(&b_meas, &b_pred);
        Ok(fit)
    }

    /// (c/R, β°) at r/R for a propeller of diameter and pitch (inches).
    pub fn at(&self, x: f64, diameter_in: f64, pitch_in: f64) -> (f64, f64) {
        let a = &self.chord_coefficients;
        let ln_c: f64 = powers(x).zip(a).map(|(v, k)| v * k).sum::<f64>()
            + a.get(DEGREE + 1).copied().unwrap_or(0.0) * (diameter_in / 10.0).ln();
        let dev: f64 = powers(x)
            .zip(&self.beta_coefficients_deg)
            .map(|(v, k)| v * k)
            .sum();
        (ln_c.exp(), helix_deg(pitch_in / diameter_in, x) + dev)
    }
}

/// Every style's fit, and the mass laws.
#[derive(Debug, Clone, Serialize)]
pub struct Regressions {
    pub styles: Vec<StyleFit>,
    pub masses: Vec<MassFit>,
    pub materials: Vec<(&'static str, f64)>,
    pub source: &'static str,
}

fn station_rows(text: &str) -> Vec<(f64, f64, f64)> {
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .filter_map(|w| w.parse().ok())
                .collect();
            (v.len() == 3).then(|| (v[0], v[1], v[2]))
        })
        .collect()
}

/// The measured blades a style was fitted on: (name, stations (r/R, c/R, β°)).
pub fn measured_of_style(style: &str) -> Vec<(String, Stations)> {
    UIUC_GEOMETRIES
        .iter()
        .filter(|g| g.0 == style)
        .map(|&(s, d, p, text)| (format!("{s}_{d}x{p} (UIUC)"), station_rows(text)))
        .collect()
}

impl Regressions {
    /// Fits on the shipped UIUC geometries, leaving out the propellers named in `exclude`
    /// (for held-out checks).
    pub fn fit_excluding(exclude: &[&str]) -> Result<Self> {
        let mut styles: Vec<StyleFit> = vec![];
        let mut names: Vec<&str> = UIUC_GEOMETRIES.iter().map(|g| g.0).collect();
        names.dedup();
        for style in names {
            let props: Vec<_> = UIUC_GEOMETRIES
                .iter()
                .filter(|g| g.0 == style)
                .map(|&(s, d, p, text)| (format!("{s}_{d}x{p}"), d, p, station_rows(text)))
                .filter(|p| !exclude.contains(&p.0.as_str()))
                .collect();
            if !props.is_empty() {
                styles.push(StyleFit::fit(style, &props)?);
            }
        }
        Ok(Regressions {
            styles,
            masses: mass_fits(),
            materials: MATERIALS.to_vec(),
            source: "UIUC Propeller Database Vol. 1 geometries (apce_11x7, apce_9x6, apcsf_10x4.7); masses from APC's PE0 files",
        })
    }

    pub fn fit() -> Result<Self> {
        Self::fit_excluding(&[])
    }

    pub fn style(&self, style: &str) -> Result<&StyleFit> {
        self.styles
            .iter()
            .find(|s| s.style == style)
            .ok_or_else(|| {
                let known: Vec<&str> = self.styles.iter().map(|s| s.style.as_str()).collect();
                anyhow!("style '{style}' has no geometry data; known styles: {known:?}")
            })
    }
}

fn mass_fits() -> Vec<MassFit> {
    // Volumes (m³) from APC's masses at its stated density.
    let vol = |m: f64| (m / APC_DENSITY_KG_M3).ln();
    let mut out: Vec<MassFit> = vec![];
    let mut styles: Vec<&str> = APC_MASSES.iter().map(|m| m.0).collect();
    styles.dedup();
    for style in &styles {
        let pts: Vec<(f64, f64)> = APC_MASSES
            .iter()
            .filter(|m| m.0 == *style)
            .map(|m| (m.1.ln(), vol(m.2)))
            .collect();
        let range = pts.iter().fold((f64::INFINITY, 0.0f64), |r, p| {
            (r.0.min(p.0.exp()), r.1.max(p.0.exp()))
        });
        if let Some((e, ln_volume_m3, _)) = tailless_lsq::line(&pts, 0.0) {
            out.push(MassFit {
                style: style.to_string(),
                ln_volume_m3,
                exponent: e,
                exponent_fitted: true,
                diameter_range_in: range,
                points: pts.len(),
            });
        }
    }
    let pooled = out.first().map_or(3.0, |m| m.exponent);
    for style in &styles {
        if out.iter().any(|m| m.style == *style) {
            continue;
        }
        let pts: Vec<(f64, f64)> = APC_MASSES
            .iter()
            .filter(|m| m.0 == *style)
            .map(|m| (m.1.ln(), vol(m.2)))
            .collect();
        let c0 = pts.iter().map(|p| p.1 - pooled * p.0).sum::<f64>() / pts.len() as f64;
        out.push(MassFit {
            style: style.to_string(),
            ln_volume_m3: c0,
            exponent: pooled,
            exponent_fitted: false,
            diameter_range_in: (pts[0].0.exp(), pts[0].0.exp()),
            points: pts.len(),
        });
    }
    out
}

/// A parametric propeller's inputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parametric {
    pub diameter_m: f64,
    pub pitch_m: f64,
    pub blades: u32,
    pub hub_radius_m: f64,
    pub style: String,
    /// Chord multiplier on the style's chord distribution.
    pub solidity_scale: f64,
    pub material: String,
}

impl Parametric {
    /// What the map's header and the CLI's `propeller` field call it.
    pub fn describe(&self) -> String {
        format!(
            "parametric {:.3} × {:.3} in, {} blades, style {}",
            self.diameter_m / INCH,
            self.pitch_m / INCH,
            self.blades,
            self.style
        )
    }

    /// The blade the regressions give, 18 stations from the hub to the tip as UIUC measures
    /// them, and any warnings (inputs outside what the fits have seen).
    pub fn geometry(&self, fits: &Regressions) -> Result<(Geometry, Vec<String>)> {
        let d_in = self.diameter_m / INCH;
        let p_in = self.pitch_m / INCH;
        if !(1.0..=40.0).contains(&d_in) {
            bail!("diameter {d_in:.2} in outside 1..40 in");
        }
        if !(0.1..=2.0).contains(&(p_in / d_in)) {
            bail!(
                "pitch/diameter {:.3} outside 0.1..2 (pitch {p_in:.2} in, diameter {d_in:.2} in)",
                p_in / d_in
            );
        }
        if !(self.solidity_scale > 0.2 && self.solidity_scale < 5.0) {
            bail!("solidity_scale {} outside (0.2, 5)", self.solidity_scale);
        }
        let fit = fits.style(&self.style)?;
        let mut warnings = vec![];
        let (dlo, dhi) = fit.diameter_range_in;
        if d_in < 0.8 * dlo || d_in > 1.25 * dhi {
            warnings.push(format!(
                "style {}: diameter {d_in:.1} in is outside the fitted {dlo:.1}–{dhi:.1} in (±25 %)",
                self.style
            ));
        }
        let (plo, phi) = fit.pitch_ratio_range;
        if p_in / d_in < plo - 0.15 || p_in / d_in > phi + 0.15 {
            warnings.push(format!(
                "style {}: pitch/diameter {:.2} is outside the fitted {plo:.2}–{phi:.2} (±0.15)",
                self.style,
                p_in / d_in
            ));
        }
        let radius = 0.5 * self.diameter_m;
        let x0 = (self.hub_radius_m / radius).clamp(0.05, 0.5);
        let stations = (0..18)
            .map(|k| {
                let x = x0 + (1.0 - x0) * k as f64 / 17.0;
                let (c, b) = fit.at(x, d_in, p_in);
                (x, c * self.solidity_scale, b.to_radians())
            })
            .collect();
        let g = Geometry {
            name: format!("{}_{:.3}x{:.3}", self.style, d_in, p_in)
                .replace(".000", "")
                .to_string(),
            radius_m: radius,
            hub_radius_m: self.hub_radius_m,
            blades: self.blades,
            stations,
            mass_kg: Some(self.mass_kg(fits)?),
            thickness: vec![],
        }
        .validated()?;
        Ok((g, warnings))
    }

    /// Mass (kg): the style's blade volume law at this diameter, times the material's
    /// density, times blades/2 and the solidity scale (the laws are of 2-blade props).
    pub fn mass_kg(&self, fits: &Regressions) -> Result<f64> {
        let m = fits
            .masses
            .iter()
            .find(|m| m.style == self.style)
            .ok_or_else(|| anyhow!("style '{}' has no mass data", self.style))?;
        let rho = MATERIALS
            .iter()
            .find(|(n, _)| *n == self.material)
            .map(|(_, r)| *r)
            .ok_or_else(|| {
                anyhow!(
                    "material '{}': use one of {:?}",
                    self.material,
                    MATERIALS.map(|m| m.0)
                )
            })?;
        let v = (m.ln_volume_m3 + m.exponent * (self.diameter_m / INCH).ln()).exp();
        Ok(rho * v * f64::from(self.blades) / 2.0 * self.solidity_scale)
    }
}

/// The section model a style's blades are best described by: Clark Y (Table 15) for
/// APC's electric props; for the thin, strongly cambered Slow Flyer blade, Clark Y's
/// constants with CL0 0.70 (zero-lift angle −6.5°, the camber of a 6 % arc): chosen from
/// CL0 ∈ {0.45, 0.55, 0.6, 0.65, 0.7, 0.75} on one UIUC run (apcsf_10x4.7_kt0837_5018)
/// and checked on the other seven.
pub fn section_for_style(style: &str) -> SectionModel {
    match style {
        "apcsf" => SectionModel {
            cl0: 0.70,
            ..SectionModel::default()
        },
        _ => SectionModel::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regressions_fit_every_style_well() {
        let r = Regressions::fit().unwrap();
        assert_eq!(r.styles.len(), 2);
        for s in &r.styles {
            assert!(s.chord_r2 > 0.95, "{}: chord R² {}", s.style, s.chord_r2);
            // apce: 0.947, the two props' hubs (r/R < 0.3) differing by up to 10°.
            assert!(s.beta_r2 > 0.93, "{}: beta R² {}", s.style, s.beta_r2);
        }
        let apce = r.style("apce").unwrap();
        assert_eq!(apce.points, 36);
        assert!(r.style("mas").is_err());
    }

    #[test]
    fn held_out_apce_11x7_from_the_9x6_alone() {
        // Fitted on the 9×6 only, the 11×7's β from 30 % radius out (where the thrust is
        // made) within 1.5° rms; inboard the two hubs differ by up to 10°.
        let r = Regressions::fit_excluding(&["apce_11x7"]).unwrap();
        let fit = r.style("apce").unwrap();
        let measured = station_rows(UIUC_GEOMETRIES[0].3);
        let rms = (measured
            .iter()
            .filter(|s| s.0 >= 0.3)
            .map(|&(x, _, b)| (fit.at(x, 11.0, 7.0).1 - b).powi(2))
            .sum::<f64>()
            / measured.iter().filter(|s| s.0 >= 0.3).count() as f64)
            .sqrt();
        assert!(rms < 1.5, "{rms}");
    }

    #[test]
    fn mass_reproduces_apc_and_scales_with_material() {
        let r = Regressions::fit().unwrap();
        let p = |d: f64, style: &str, material: &str| Parametric {
            diameter_m: d * INCH,
            pitch_m: 0.6 * d * INCH,
            blades: 2,
            hub_radius_m: 0.6 * INCH,
            style: style.into(),
            solidity_scale: 1.0,
            material: material.into(),
        };
        let m11 = p(11.0, "apce", "plastic").mass_kg(&r).unwrap();
        assert!((m11 - 0.023957).abs() < 1e-6, "{m11}");
        let sf = p(10.0, "apcsf", "plastic").mass_kg(&r).unwrap();
        assert!((sf - 0.010675).abs() < 1e-6, "{sf}");
        let wood = p(11.0, "apce", "wood").mass_kg(&r).unwrap();
        assert!((wood / m11 - 650.0 / 1700.0).abs() < 1e-9);
        assert!(p(12.0, "apce", "plastic").mass_kg(&r).unwrap() > m11);
        assert!(p(11.0, "apce", "unobtainium").mass_kg(&r).is_err());
    }

    #[test]
    fn parametric_geometry_has_the_nominal_pitch_near_three_quarters() {
        let r = Regressions::fit().unwrap();
        let prop = Parametric {
            diameter_m: 12.0 * INCH,
            pitch_m: 8.0 * INCH,
            blades: 2,
            hub_radius_m: 0.9 * INCH,
            style: "apce".into(),
            solidity_scale: 1.0,
            material: "plastic".into(),
        };
        let (g, warnings) = prop.geometry(&r).unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        let p = g.pitch_m(0.75) / INCH;
        assert!((p - 8.0).abs() < 1.0, "{p}");
    }
}
