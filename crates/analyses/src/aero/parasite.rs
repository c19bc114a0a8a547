//! Parasite drag (MODELS §8, (34)): skin friction over the wetted area with a laminar
//! and a turbulent part, times a form factor, evaluated across the flight envelope's
//! Reynolds numbers and fitted as `CD0 = a·Re^b` (Re on the MAC), with the fit's error.
//!
//! Friction: `Cf = f·1.328/√Re + (1 − f)·0.455/(log₁₀ Re)^2.58` (Blasius laminar, the
//! Prandtl–Schlichting turbulent flat plate), `f` the laminar fraction of the chord.
//! Form factor: Hoerner's `1 + 2·(t/c) + 60·(t/c)⁴` with the area-weighted maximum
//! thickness of the sections. `CD0 = Cf·FF·Swet/S + Σ bodies' (D/q)/S + extra`: the
//! bodies ([`super::body`]) each at its own Reynolds number (the MAC's scaled by its
//! length), `extra` what is not modelled (motor, gaps, antennas).

use super::body::BodyDrag;
use anyhow::{Result, bail};
use serde::Serialize;
use tailless_design::definition::Body;
use tailless_design::geometry::wing::Wing;

/// The buildup's inputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Buildup {
    pub wetted_area_m2: f64,
    pub reference_area_m2: f64,
    pub thickness_ratio: f64,
    pub laminar_fraction: f64,
    /// Added to the wing's CD0 (what is not wing), referred to the reference area.
    pub extra_cd0: f64,
    /// The mean aerodynamic chord the Reynolds numbers are on, m.
    pub mac_m: f64,
    pub bodies: Vec<BodyDrag>,
}

/// The fitted law and how well it fits the buildup.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cd0Fit {
    pub a: f64,
    pub b: f64,
    /// (Re, buildup CD0, fitted CD0).
    pub points: Vec<(f64, f64, f64)>,
    pub max_rel_error: f64,
    pub rms_rel_error: f64,
}

impl Buildup {
    pub fn of_wing(wing: &Wing, laminar_fraction: f64, extra_cd0: f64) -> Result<Self> {
        if !(0.0..=1.0).contains(&laminar_fraction) {
            bail!("laminar_fraction {laminar_fraction} outside [0, 1]");
        }
        if !(0.0..0.5).contains(&extra_cd0) {
            bail!("extra_cd0 {extra_cd0} outside [0, 0.5)");
        }
        let p = wing.planform();
        // Area-weighted maximum thickness: each section's root and tip airfoils, weighted
        // by the section's area.
        let (mut tw, mut w) = (0.0, 0.0);
        for s in &wing.sections {
            let area = 0.5 * (s.root_chord_m + s.tip_chord_m) * (s.tip_le[1] - s.root_le[1]);
            let t = 0.5
                * (s.root_airfoil.section_properties().0 + s.tip_airfoil.section_properties().0);
            tw += t * area;
            w += area;
        }
        Ok(Buildup {
            wetted_area_m2: p.wetted_area_m2,
            reference_area_m2: p.area_m2,
            thickness_ratio: tw / w,
            laminar_fraction,
            extra_cd0,
            mac_m: p.mac_m,
            bodies: vec![],
        })
    }

    /// The buildup with these bodies' drag added.
    pub fn with_bodies(mut self, bodies: &[Body]) -> Self {
        self.bodies = bodies.iter().map(BodyDrag::of).collect();
        self
    }

    /// The wing's own CD0 at a Reynolds number on the MAC.
    pub fn wing_cd0(&self, re: f64) -> f64 {
        self.friction(re) * self.form_factor() * self.wetted_area_m2 / self.reference_area_m2
    }

    /// Each body's share of CD0 (on the reference area) at a Reynolds number on the MAC.
    pub fn body_cd0(&self, re: f64) -> impl Iterator<Item = (&str, f64)> {
        self.bodies.iter().map(move |b| {
            let re_body = re * b.length_m / self.mac_m;
            (
                b.name.as_str(),
                b.drag_area_m2(re_body) / self.reference_area_m2,
            )
        })
    }

    pub fn form_factor(&self) -> f64 {
        let t = self.thickness_ratio;
        1.0 + 2.0 * t + 60.0 * t.powi(4)
    }

    pub fn friction(&self, re: f64) -> f64 {
        let f = self.laminar_fraction;
        f * 1.328 / re.sqrt() + (1.0 - f) * 0.455 / re.log10().powf(2.58)
    }

    /// CD0 at a Reynolds number on the MAC.
    pub fn cd0(&self, re: f64) -> f64 {
        self.wing_cd0(re) + self.body_cd0(re).map(|b| b.1).sum::<f64>() + self.extra_cd0
    }

    /// A case's total CD from its induced drag at a MAC Reynolds number: with this CD0,
    /// or, given the wing's profile drag strip by strip, with that in place of the
    /// buildup's wing share.
    pub fn total_cd(&self, cdi: f64, re: f64, wing_profile_cd: Option<f64>) -> f64 {
        match wing_profile_cd {
            None => cdi + self.cd0(re),
            Some(wing) => cdi + self.cd0(re) - self.wing_cd0(re) + wing,
        }
    }

    /// `CD0 = a·Re^b` by least squares in log space over `reynolds` (≥ 5 values).
    pub fn fit(&self, reynolds: &[f64]) -> Result<Cd0Fit> {
        if reynolds.len() < 5 {
            bail!(
                "the CD0 fit needs 5 or more Reynolds numbers, got {}",
                reynolds.len()
            );
        }
        if reynolds.iter().any(|&r| !(r > 1e3 && r < 1e9)) {
            bail!("Reynolds numbers must be within (1e3, 1e9)");
        }
        let logs: Vec<(f64, f64)> = reynolds
            .iter()
            .map(|&r| (r.ln(), self.cd0(r).ln()))
            .collect();
        let (b, ln_a, _) = tailless_lsq::line(&logs, 0.0)
            .ok_or_else(|| anyhow::anyhow!("the CD0 fit needs distinct Reynolds numbers"))?;
        let a = ln_a.exp();
        let n = reynolds.len() as f64;
        let points: Vec<(f64, f64, f64)> = reynolds
            .iter()
            .map(|&r| (r, self.cd0(r), a * r.powf(b)))
            .collect();
        let rel: Vec<f64> = points.iter().map(|p| (p.2 / p.1 - 1.0).abs()).collect();
        Ok(Cd0Fit {
            a,
            b,
            max_rel_error: rel.iter().copied().fold(0.0, f64::max),
            rms_rel_error: (rel.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
            points,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn itu_like() -> Buildup {
        // The ITU wing's numbers as worked by hand in tables/itu-tailless/README.md:
        // Swet/S 2.058, t/c 0.1447, half laminar, 0.005 for pod and motor.
        Buildup {
            wetted_area_m2: 2.058,
            reference_area_m2: 1.0,
            thickness_ratio: 0.1447,
            laminar_fraction: 0.5,
            extra_cd0: 0.005,
            mac_m: 0.308,
            bodies: vec![],
        }
    }

    #[test]
    fn matches_the_hand_worked_itu_numbers() {
        let b = itu_like();
        // README: Cf 0.00367 at Re 4.18e5, form factor 1.316, wing CD0 0.00994, total 0.0149.
        assert!(
            (b.friction(4.18e5) - 0.00367).abs() < 2e-5,
            "{}",
            b.friction(4.18e5)
        );
        assert!((b.form_factor() - 1.316).abs() < 1e-3);
        assert!((b.cd0(4.18e5) - 0.0149).abs() < 1e-4, "{}", b.cd0(4.18e5));
    }

    /// A 0.45 m pod of 0.10 m diameter on the ITU wing (S 0.7605 m², MAC 0.308 m), worked
    /// by hand: at Re 4.18e5 on the MAC the pod's is 6.1071e5; Cf 0.455/5.785838^2.58 =
    /// 0.0049103; λ 4.5, FF 0.9 + 5/9.5459 + 0.01125 = 1.43503; the spheroid's area
    /// (a 0.225, b 0.05, e 0.974996, asin e 1.346703) 0.113342 m²; ΔCD0 =
    /// 0.0049103·1.43503·0.113342/0.7605 = 0.0010502.
    #[test]
    fn a_pod_adds_its_drag_at_its_own_reynolds_number() {
        let wing = Buildup {
            reference_area_m2: 0.7605,
            wetted_area_m2: 2.058 * 0.7605,
            ..itu_like()
        };
        let pod = Body {
            name: "pod".into(),
            description: String::new(),
            kind: tailless_design::definition::BodyKind::Pod,
            length_m: 0.45,
            width_m: 0.1,
            height_m: 0.1,
            nose_m: [0.0; 3],
            wetted_area_m2: None,
            interference: 1.0,
            laminar_fraction: 0.0,
            mass_kg: None,
        };
        let with = wing.clone().with_bodies(std::slice::from_ref(&pod));
        let added = with.cd0(4.18e5) - wing.cd0(4.18e5);
        assert!((added - 0.001_050_2).abs() < 1e-7, "{added}");
        let shares: Vec<(&str, f64)> = with.body_cd0(4.18e5).collect();
        assert_eq!(shares.len(), 1);
        assert!((shares[0].1 - added).abs() < 1e-15);
    }

    #[test]
    fn power_law_fit_is_close_and_falls_with_reynolds() {
        let b = itu_like();
        let re: Vec<f64> = (0..8).map(|k| 2e5 * 1.25f64.powi(k)).collect();
        let f = b.fit(&re).unwrap();
        assert!(f.b < 0.0 && f.b > -0.5, "{f:?}");
        assert!(f.max_rel_error < 0.02, "{f:?}");
        assert!(b.fit(&re[..4]).is_err());
    }

    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            /// Over small-UAV wings: CD0 falls with Reynolds number and grows with wetted
            /// area and thickness; the power law fits the buildup within 5 % across a
            /// decade of Reynolds number.
            #[test]
            fn cd0_is_monotone_and_its_power_law_fits(
                swet in 2.01f64..2.3,
                t in 0.06f64..0.2,
                f in 0.0f64..1.0,
                extra in 0.0f64..0.02,
                re in 5e4f64..2e6,
            ) {
                let b = Buildup { wetted_area_m2: swet, reference_area_m2: 1.0, thickness_ratio: t, laminar_fraction: f, extra_cd0: extra, mac_m: 0.3, bodies: vec![] };
                prop_assert!(b.cd0(re * 1.1) < b.cd0(re));
                let wetter = Buildup { wetted_area_m2: swet * 1.05, ..b.clone() };
                let thicker = Buildup { thickness_ratio: t * 1.05, ..b.clone() };
                prop_assert!(wetter.cd0(re) > b.cd0(re) && thicker.cd0(re) > b.cd0(re));
                let res: Vec<f64> = (0..7).map(|k| 1e5 * 10f64.powf(k as f64 / 6.0)).collect();
                let fit = b.fit(&res).unwrap();
                prop_assert!(fit.max_rel_error < 0.05, "{:?}", fit);
            }
        }
    }
}
