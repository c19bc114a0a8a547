//! A body's parasite drag by the component buildup of Raymer (Aircraft Design, §12.5):
//! `D/q = Cf·FF·Q·Swet`, the friction at the body's own Reynolds number (on its length),
//! laminar (Blasius `1.328/√Re`) over its laminar fraction and turbulent
//! (`0.455/(log₁₀ Re)^2.58`) over the rest; the form factor by fineness ratio
//! `λ = l/d` (d the diameter of the round section of the same area, `√(w·h)` for an
//! elliptic one): `0.9 + 5/λ^1.5 + λ/400` for a pod or fuselage, `1 + 0.35/λ` for a nacelle.
//!
//! Wetted area, where not given: the prolate spheroid of the body's length and equivalent
//! diameter — a streamlined pod's shape; a body with a long cylindrical middle has more,
//! and should give its `wetted_area`. (Torenbeek's fuselage formula
//! `π·d·l·(1 − 2/λ)^(2/3)·(1 + 1/λ²)` was tried: it falls below the spheroid for λ < 8 and
//! to zero at λ = 2, which a pod of fineness 3–6 is not.) An elliptic section scales it by
//! its perimeter over the equivalent circle's.

use serde::Serialize;
use tailless_design::definition::{Body, BodyKind};

/// A body as the buildup sees it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BodyDrag {
    pub name: String,
    pub length_m: f64,
    /// The diameter of the round section of the same area, m.
    pub equivalent_diameter_m: f64,
    pub fineness_ratio: f64,
    pub wetted_area_m2: f64,
    /// True where the wetted area was estimated from the shape, false where given.
    pub wetted_area_estimated: bool,
    pub form_factor: f64,
    pub interference: f64,
    pub laminar_fraction: f64,
}

impl BodyDrag {
    pub fn of(b: &Body) -> Self {
        let d = (b.width_m * b.height_m).sqrt();
        let lambda = b.length_m / d;
        let form_factor = match b.kind {
            BodyKind::Pod => 0.9 + 5.0 / lambda.powf(1.5) + lambda / 400.0,
            BodyKind::Nacelle => 1.0 + 0.35 / lambda,
        };
        let (wetted_area_m2, wetted_area_estimated) = match b.wetted_area_m2 {
            Some(s) => (s, false),
            None => (
                round_wetted_area_m2(b.length_m, d) * ellipse_perimeter_m(b.width_m, b.height_m)
                    / (std::f64::consts::PI * d),
                true,
            ),
        };
        BodyDrag {
            name: b.name.clone(),
            length_m: b.length_m,
            equivalent_diameter_m: d,
            fineness_ratio: lambda,
            wetted_area_m2,
            wetted_area_estimated,
            form_factor,
            interference: b.interference,
            laminar_fraction: b.laminar_fraction,
        }
    }

    /// Mean skin-friction coefficient at the Reynolds number on the body's length.
    pub fn friction(&self, re_length: f64) -> f64 {
        let f = self.laminar_fraction;
        f * 1.328 / re_length.sqrt() + (1.0 - f) * 0.455 / re_length.log10().powf(2.58)
    }

    /// Drag area `D/q`, m², at the Reynolds number on the body's length.
    pub fn drag_area_m2(&self, re_length: f64) -> f64 {
        self.friction(re_length) * self.form_factor * self.interference * self.wetted_area_m2
    }
}

/// Wetted area of a round body of length `l` and diameter `d`, m² (see the module's note).
pub fn round_wetted_area_m2(l: f64, d: f64) -> f64 {
    spheroid_area_m2(0.5 * l, 0.5 * d)
}

/// Surface of the spheroid with semi-axis `a` along its axis and `b` across, m².
pub fn spheroid_area_m2(a: f64, b: f64) -> f64 {
    use std::f64::consts::PI;
    if (a - b).abs() < 1e-12 * a.max(b) {
        return 4.0 * PI * a * a;
    }
    if a > b {
        let e = (1.0 - b * b / (a * a)).sqrt();
        2.0 * PI * b * b * (1.0 + a / (b * e) * e.asin())
    } else {
        let e = (1.0 - a * a / (b * b)).sqrt();
        2.0 * PI * b * b * (1.0 + (1.0 - e * e) / e * e.atanh())
    }
}

/// Perimeter of the ellipse of full width `w` and height `h`, m (Ramanujan's second
/// approximation: exact for a circle, within 4e-5 relative at 10:1).
pub fn ellipse_perimeter_m(w: f64, h: f64) -> f64 {
    let (a, b) = (0.5 * w, 0.5 * h);
    let k = ((a - b) / (a + b)).powi(2);
    std::f64::consts::PI * (a + b) * (1.0 + 3.0 * k / (10.0 + (4.0 - 3.0 * k).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pod(l: f64, w: f64, h: f64) -> Body {
        Body {
            name: "pod".into(),
            description: String::new(),
            kind: BodyKind::Pod,
            length_m: l,
            width_m: w,
            height_m: h,
            nose_m: [0.0; 3],
            wetted_area_m2: None,
            interference: 1.0,
            laminar_fraction: 0.0,
            mass_kg: None,
        }
    }

    /// The worked example of Raymer's buildup in Martins/Bhandari's open aircraft-design
    /// book (ComputationalDesignLab/aircraft-design, "Parasitic (zero-lift) drag"): a
    /// 31.6 ft fuselage at 102.89 m/s and 8000 ft (ρ 0.962870 kg/m³, μ 1.73188e-5 Pa·s),
    /// 10 % laminar: Cf 0.002103; fineness 5.5: FF 1.301388.
    #[test]
    fn matches_the_worked_fuselage_example() {
        let re = 0.962870 * 102.89 * (31.6 * 0.3048) / 0.0000173188;
        let mut b = pod(31.6 * 0.3048, 31.6 * 0.3048 / 5.5, 31.6 * 0.3048 / 5.5);
        b.laminar_fraction = 0.1;
        let d = BodyDrag::of(&b);
        assert!(
            (d.friction(re) - 0.002103).abs() < 5e-7,
            "{}",
            d.friction(re)
        );
        assert!((d.form_factor - 1.301388).abs() < 5e-7, "{}", d.form_factor);
        assert!((d.fineness_ratio - 5.5).abs() < 1e-12);
    }

    /// Hand-worked: a nacelle of fineness 2.5 has FF 1 + 0.35/2.5 = 1.14; a 1 m × 0.2 m
    /// body (λ 5): e = √0.96 = 0.979796, asin e = 1.369438, the spheroid
    /// 2π·0.01·(1 + 0.5/(0.1·0.979796)·1.369438) = 0.501925 m².
    #[test]
    fn nacelle_form_factor_and_spheroid_area_by_hand() {
        let mut n = pod(0.25, 0.1, 0.1);
        n.kind = BodyKind::Nacelle;
        assert!((BodyDrag::of(&n).form_factor - 1.14).abs() < 1e-12);
        let a = round_wetted_area_m2(1.0, 0.2);
        assert!((a - 0.501_925).abs() < 1e-6, "{a}");
    }

    #[test]
    fn spheroid_reduces_to_the_sphere_and_the_cylinder_limit() {
        use std::f64::consts::PI;
        assert!((spheroid_area_m2(1.0, 1.0) - 4.0 * PI).abs() < 1e-12);
        // Nearly a sphere from either side.
        assert!((spheroid_area_m2(1.0 + 1e-6, 1.0) / (4.0 * PI) - 1.0).abs() < 1e-5);
        assert!((spheroid_area_m2(1.0, 1.0 + 1e-6) / (4.0 * PI) - 1.0).abs() < 1e-5);
        // A long prolate spheroid tends to π²·a·b (its area over the cylinder's π/4·…).
        let (a, b) = (100.0, 1.0);
        assert!((spheroid_area_m2(a, b) / (PI * PI * a * b) - 1.0).abs() < 0.02);
        // Ramanujan: a circle's perimeter exactly; the 2:1 ellipse 9.688448 (a = 2, b = 1).
        assert!((ellipse_perimeter_m(2.0, 2.0) - 2.0 * PI).abs() < 1e-12);
        assert!((ellipse_perimeter_m(4.0, 2.0) - 9.688_448).abs() < 1e-5);
    }

    #[test]
    fn given_wetted_area_is_used_and_an_elliptic_section_has_more() {
        let mut b = pod(0.5, 0.12, 0.12);
        let round = BodyDrag::of(&b);
        assert!(round.wetted_area_estimated);
        let flat = BodyDrag::of(&pod(0.5, 0.18, 0.08)); // the same section area
        assert!((flat.equivalent_diameter_m - 0.12).abs() < 1e-12);
        assert!(flat.wetted_area_m2 > round.wetted_area_m2);
        b.wetted_area_m2 = Some(0.2);
        let given = BodyDrag::of(&b);
        assert!(!given.wetted_area_estimated && given.wetted_area_m2 == 0.2);
    }

    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            /// Drag area falls with Reynolds number and, past fineness 4, grows with length
            /// at a fixed diameter (more surface outweighs the lower Cf and FF; a stubbier
            /// body's FF falls faster than its area grows); the spheroid's area
            /// lies between the sphere's share and the circumscribed cylinder's.
            #[test]
            fn drag_area_is_monotone(l in 0.2f64..2.0, d in 0.03f64..0.3, re in 1e5f64..1e7) {
                prop_assume!(l / d > 1.5);
                let b = BodyDrag::of(&pod(l, d, d));
                prop_assert!(b.drag_area_m2(re * 1.1) < b.drag_area_m2(re));
                if l / d > 4.0 {
                    let longer = BodyDrag::of(&pod(l * 1.1, d, d));
                    prop_assert!(longer.drag_area_m2(re * 1.1) > b.drag_area_m2(re));
                }
                let a = round_wetted_area_m2(l, d);
                let cylinder = std::f64::consts::PI * d * l;
                prop_assert!(a < cylinder && a > 0.75 * cylinder, "{} {}", a, cylinder);
            }
        }
    }
}
