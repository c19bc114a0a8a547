//! The wing (MODELS §5): trapezoidal sections from the root outward, mirrored about the
//! body's x–z plane. Body frame: origin at the root leading edge, x aft, y to starboard,
//! z up. Every integral over a section is exact: the integrands are at most cubic in the
//! spanwise coordinate, and Simpson's rule integrates cubics exactly.

use super::airfoil::Airfoil;
use anyhow::{Result, bail};

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlKind {
    Elevon,
    Aileron,
    Flap,
    Slat,
}

/// A control surface on part of a section: chord ratios at its inboard and outboard ends.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Control {
    pub kind: ControlKind,
    /// Span fractions of the section, 0 = section root.
    pub span_start: f64,
    pub span_end: f64,
    pub root_chord_ratio: f64,
    pub tip_chord_ratio: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Leading edge at the section root and tip, body frame, m.
    pub root_le: [f64; 3],
    pub tip_le: [f64; 3],
    pub root_chord_m: f64,
    pub tip_chord_m: f64,
    /// Incidence at root and tip (rad), rotating about `twist_pivot` of the chord.
    pub root_twist_rad: f64,
    pub tip_twist_rad: f64,
    pub twist_pivot: f64,
    pub root_airfoil: Airfoil,
    pub tip_airfoil: Airfoil,
    pub controls: Vec<Control>,
}

/// One section as written in the aircraft file (SI).
#[derive(Debug, Clone)]
pub struct SectionDef {
    /// Only the first section's; later ones continue the previous tip chord.
    pub root_chord_m: Option<f64>,
    /// Spanwise (y) extent of the section, m.
    pub span_m: f64,
    pub taper: f64,
    /// Leading-edge sweep, rad.
    pub sweep_rad: f64,
    pub dihedral_rad: f64,
    /// Incidence change from section root to tip, rad (negative: washout).
    pub twist_rad: f64,
    pub twist_pivot: f64,
    pub root_airfoil: Airfoil,
    pub tip_airfoil: Airfoil,
    pub controls: Vec<Control>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Wing {
    pub sections: Vec<Section>,
}

/// What the geometry command reports.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Planform {
    pub area_m2: f64,
    pub span_m: f64,
    pub aspect_ratio: f64,
    pub mac_m: f64,
    pub mac_le_x_m: f64,
    pub mac_y_m: f64,
    pub centroid_x_m: f64,
    pub c_point_x_m: f64,
    pub wetted_area_m2: f64,
    pub volume_m3: f64,
}

/// Simpson's rule on [0, 1] of a function of the section fraction, times `len`.
fn simpson(len: f64, f: impl Fn(f64) -> f64) -> f64 {
    len * (f(0.0) + 4.0 * f(0.5) + f(1.0)) / 6.0
}

impl Section {
    fn span(&self) -> f64 {
        self.tip_le[1] - self.root_le[1]
    }

    pub fn chord_at(&self, eta: f64) -> f64 {
        self.root_chord_m + (self.tip_chord_m - self.root_chord_m) * eta
    }

    pub fn le_at(&self, eta: f64) -> [f64; 3] {
        [0, 1, 2].map(|k| self.root_le[k] + (self.tip_le[k] - self.root_le[k]) * eta)
    }

    /// Surface length per unit of y: dihedral tilts the section out of the x–y plane.
    fn slope_factor(&self) -> f64 {
        let dz = self.tip_le[2] - self.root_le[2];
        (1.0 + (dz / self.span()).powi(2)).sqrt()
    }
}

impl Wing {
    pub fn build(defs: Vec<SectionDef>) -> Result<Self> {
        if defs.is_empty() {
            bail!("wing: needs at least one [[wing.section]]");
        }
        let mut sections = vec![];
        let mut le = [0.0; 3];
        let mut chord = None;
        let mut twist = 0.0;
        for (k, d) in defs.into_iter().enumerate() {
            let at = format!("wing.section[{k}]");
            let root_chord = match (k, d.root_chord_m, chord) {
                (0, Some(c), _) => c,
                (0, None, _) => bail!("{at}.root_chord: the first section needs a root chord"),
                (_, Some(_), _) => bail!(
                    "{at}.root_chord: only the first section has one; later sections continue the previous tip chord"
                ),
                (_, None, Some(c)) => c,
                (_, None, None) => bail!("{at}: no previous tip chord"),
            };
            if !(root_chord > 0.0 && root_chord.is_finite()) {
                bail!("{at}.root_chord = {root_chord} m: must be positive");
            }
            if !(d.span_m > 0.0 && d.span_m.is_finite()) {
                bail!(
                    "{at}.span = {} m: a section needs a positive span",
                    d.span_m
                );
            }
            if !(d.taper > 0.0 && d.taper.is_finite()) {
                bail!(
                    "{at}.taper = {}: must be positive (tip chord / root chord)",
                    d.taper
                );
            }
            for (name, a, lim) in [
                ("sweep", d.sweep_rad, 80.0f64),
                ("dihedral", d.dihedral_rad, 60.0),
                ("twist", d.twist_rad, 30.0),
            ] {
                if a.is_nan() || a.abs() >= lim.to_radians() {
                    bail!(
                        "{at}.{name} = {:.3} deg: allowed within ±{lim} deg",
                        a.to_degrees()
                    );
                }
            }
            if !(0.0..=1.0).contains(&d.twist_pivot) {
                bail!(
                    "{at}.twist_pivot = {}: a chord fraction in [0, 1]",
                    d.twist_pivot
                );
            }
            for (j, c) in d.controls.iter().enumerate() {
                if !(0.0 <= c.span_start && c.span_start < c.span_end && c.span_end <= 1.0) {
                    bail!(
                        "{at}.control[{j}]: span_start {} and span_end {} must satisfy 0 ≤ start < end ≤ 1",
                        c.span_start,
                        c.span_end
                    );
                }
                for r in [c.root_chord_ratio, c.tip_chord_ratio] {
                    if !(r > 0.0 && r < 1.0) {
                        bail!("{at}.control[{j}]: chord ratio {r} must be in (0, 1)");
                    }
                }
            }
            let tip = [
                le[0] + d.span_m * d.sweep_rad.tan(),
                le[1] + d.span_m,
                le[2] + d.span_m * d.dihedral_rad.tan(),
            ];
            let tip_chord = root_chord * d.taper;
            sections.push(Section {
                root_le: le,
                tip_le: tip,
                root_chord_m: root_chord,
                tip_chord_m: tip_chord,
                root_twist_rad: twist,
                tip_twist_rad: twist + d.twist_rad,
                twist_pivot: d.twist_pivot,
                root_airfoil: d.root_airfoil,
                tip_airfoil: d.tip_airfoil,
                controls: d.controls,
            });
            le = tip;
            chord = Some(tip_chord);
            twist += d.twist_rad;
        }
        Ok(Self { sections })
    }

    pub fn area_m2(&self) -> f64 {
        2.0 * self
            .sections
            .iter()
            .map(|s| s.span() * (s.root_chord_m + s.tip_chord_m) / 2.0)
            .sum::<f64>()
    }

    pub fn span_m(&self) -> f64 {
        2.0 * self.sections.last().map_or(0.0, |s| s.tip_le[1])
    }

    /// `2 ∫ f(section, η) dy` over the semispan.
    fn integral(&self, f: impl Fn(&Section, f64) -> f64) -> f64 {
        2.0 * self
            .sections
            .iter()
            .map(|s| simpson(s.span(), |e| f(s, e)))
            .sum::<f64>()
    }

    pub fn planform(&self) -> Planform {
        let area = self.area_m2();
        let span = self.span_m();
        let mac = self.integral(|s, e| s.chord_at(e).powi(2)) / area;
        let mac_le_x = self.integral(|s, e| s.chord_at(e) * s.le_at(e)[0]) / area;
        let mac_y = self.integral(|s, e| s.chord_at(e) * s.le_at(e)[1]) / area;
        let centroid_x =
            self.integral(|s, e| s.chord_at(e) * (s.le_at(e)[0] + s.chord_at(e) / 2.0)) / area;
        let c_point_x =
            self.integral(|s, e| s.chord_at(e) * (s.le_at(e)[0] + s.chord_at(e) / 4.0)) / area;
        let props: Vec<[(f64, f64, f64); 2]> = self
            .sections
            .iter()
            .map(|s| {
                [
                    s.root_airfoil.section_properties(),
                    s.tip_airfoil.section_properties(),
                ]
            })
            .collect();
        let blend = |p: &[(f64, f64, f64); 2], e: f64, pick: fn(&(f64, f64, f64)) -> f64| {
            pick(&p[0]) * (1.0 - e) + pick(&p[1]) * e
        };
        let wetted = 2.0
            * self
                .sections
                .iter()
                .zip(&props)
                .map(|(s, p)| {
                    s.slope_factor() * simpson(s.span(), |e| s.chord_at(e) * blend(p, e, |q| q.2))
                })
                .sum::<f64>();
        let volume = 2.0
            * self
                .sections
                .iter()
                .zip(&props)
                .map(|(s, p)| simpson(s.span(), |e| s.chord_at(e).powi(2) * blend(p, e, |q| q.1)))
                .sum::<f64>();
        Planform {
            area_m2: area,
            span_m: span,
            aspect_ratio: span * span / area,
            mac_m: mac,
            mac_le_x_m: mac_le_x,
            mac_y_m: mac_y,
            centroid_x_m: centroid_x,
            c_point_x_m: c_point_x,
            wetted_area_m2: wetted,
            volume_m3: volume,
        }
    }

    /// Chords and spans by one factor: area by its square, aspect ratio kept.
    pub fn scaled(&self, k: f64) -> Wing {
        let mut w = self.clone();
        for s in &mut w.sections {
            s.root_le = s.root_le.map(|v| v * k);
            s.tip_le = s.tip_le.map(|v| v * k);
            s.root_chord_m *= k;
            s.tip_chord_m *= k;
        }
        w
    }

    /// Spans by a factor, chords kept: area and aspect ratio both scale with it. The
    /// leading edges' x and z offsets grow with y, so sweep and dihedral are kept.
    pub fn stretched(&self, k: f64) -> Wing {
        let mut w = self.clone();
        for s in &mut w.sections {
            s.root_le = s.root_le.map(|v| v * k);
            s.tip_le = s.tip_le.map(|v| v * k);
        }
        w
    }

    /// Scaled and stretched to an area (m²) and aspect ratio.
    pub fn to_targets(&self, area_m2: Option<f64>, aspect_ratio: Option<f64>) -> Wing {
        let mut w = self.clone();
        if let Some(ar) = aspect_ratio {
            let p = w.planform();
            w = w.stretched(ar / p.aspect_ratio);
        }
        if let Some(s) = area_m2 {
            w = w.scaled((s / w.area_m2()).sqrt());
        }
        w
    }

    /// The four corners of each section's chord lines (root LE, root TE, tip TE, tip LE),
    /// twisted about their pivot, starboard side, body frame.
    pub fn section_vertices(&self) -> Vec<[[f64; 3]; 4]> {
        let chord_end = |le: [f64; 3], c: f64, twist: f64, pivot: f64| {
            // Positive incidence raises the leading edge: rotate about the pivot in x–z.
            let p = [le[0] + pivot * c, le[1], le[2]];
            let rot = |x: f64| {
                [
                    p[0] + (x - pivot) * c * twist.cos(),
                    p[1],
                    p[2] - (x - pivot) * c * twist.sin(),
                ]
            };
            (rot(0.0), rot(1.0))
        };
        self.sections
            .iter()
            .map(|s| {
                let (rl, rt) =
                    chord_end(s.root_le, s.root_chord_m, s.root_twist_rad, s.twist_pivot);
                let (tl, tt) = chord_end(s.tip_le, s.tip_chord_m, s.tip_twist_rad, s.twist_pivot);
                [rl, rt, tt, tl]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plate() -> Airfoil {
        Airfoil::parse(
            "plate\n1 0.005\n0.5 0.005\n0 0\n0.5 -0.005\n1 -0.005\n",
            std::path::Path::new("p.dat"),
        )
        .unwrap()
    }

    fn section(root: Option<f64>, span: f64, taper: f64, sweep_deg: f64) -> SectionDef {
        SectionDef {
            root_chord_m: root,
            span_m: span,
            taper,
            sweep_rad: sweep_deg.to_radians(),
            dihedral_rad: 0.0,
            twist_rad: 0.0,
            twist_pivot: 0.25,
            root_airfoil: plate(),
            tip_airfoil: plate(),
            controls: vec![],
        }
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-9 * b.abs().max(1.0), "{a} vs {b}");
    }

    #[test]
    fn rectangular_wing() {
        let p = Wing::build(vec![section(Some(1.0), 2.0, 1.0, 0.0)])
            .unwrap()
            .planform();
        close(p.area_m2, 4.0);
        close(p.aspect_ratio, 4.0);
        close(p.mac_m, 1.0);
        close(p.mac_le_x_m, 0.0);
        close(p.centroid_x_m, 0.5);
        close(p.c_point_x_m, 0.25);
    }

    #[test]
    fn tapered_swept_wing() {
        // cr 2, ct 1, semispan 3, Λ_LE 30°: S = 9; MAC = (2/3)·cr·(1+λ+λ²)/(1+λ) = 1.5556;
        // y_MAC = (b/6)·(1+2λ)/(1+λ) = 1.3333; x_LE,MAC = y_MAC·tan 30° = 0.76980;
        // C-point = x_LE,MAC + MAC/4; centroid = x_LE,MAC + MAC/2.
        let p = Wing::build(vec![section(Some(2.0), 3.0, 0.5, 30.0)])
            .unwrap()
            .planform();
        let mac = 2.0 / 3.0 * 2.0 * 1.75 / 1.5;
        let y = 6.0 / 6.0 * 2.0 / 1.5;
        let x = y * 30f64.to_radians().tan();
        close(p.area_m2, 9.0);
        close(p.mac_m, mac);
        close(p.mac_y_m, y);
        close(p.mac_le_x_m, x);
        close(p.c_point_x_m, x + mac / 4.0);
        close(p.centroid_x_m, x + mac / 2.0);
        // Two sections with continuous chord describe the same trapezoid.
        let split = Wing::build(vec![
            section(Some(2.0), 1.2, 1.6 / 2.0, 30.0),
            section(None, 1.8, 1.0 / 1.6, 30.0),
        ])
        .unwrap()
        .planform();
        close(split.mac_m, mac);
        close(split.c_point_x_m, x + mac / 4.0);
    }

    #[test]
    fn scale_and_stretch_hit_targets() {
        let w = Wing::build(vec![section(Some(2.0), 3.0, 0.5, 30.0)]).unwrap();
        let t = w.to_targets(Some(0.7605), Some(8.89)).planform();
        close(t.area_m2, 0.7605);
        close(t.aspect_ratio, 8.89);
    }

    #[test]
    fn bad_sections_name_the_field() {
        let e = Wing::build(vec![section(Some(-1.0), 1.0, 0.5, 0.0)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("wing.section[0].root_chord"), "{e}");
        let e = Wing::build(vec![section(Some(1.0), 0.0, 0.5, 0.0)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("span"), "{e}");
        let e = Wing::build(vec![section(Some(1.0), 1.0, 0.0, 0.0)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("taper"), "{e}");
        let e = Wing::build(vec![
            section(Some(1.0), 1.0, 0.5, 0.0),
            section(Some(1.0), 1.0, 0.5, 0.0),
        ])
        .unwrap_err()
        .to_string();
        assert!(e.contains("wing.section[1].root_chord"), "{e}");
    }
}
