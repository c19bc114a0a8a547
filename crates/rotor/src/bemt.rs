//! A blade-element/vortex solver of QPROP's formulation (Drela, "QPROP Formulation",
//! 2006): at each radial element the circulation is solved from one angle ψ that
//! parametrises the induced velocities on the velocity-triangle circle, with Prandtl's
//! tip loss in Goldstein's helical form, and the section's cl and cd from
//! [`SectionModel`] (MODELS §3 (52)(53)) with Reynolds and Mach corrections and stall.
//!
//! ψ is bracketed by a scan and then bisected: the residual is continuous in ψ but not
//! monotone past stall, where Newton's method (QPROP's) can wander; a bounded scan plus
//! bisection always ends, at V = 0 and when the blade windmills alike.

use std::f64::consts::PI;
use std::sync::Arc;
use tailless_design::blade::family::{Family, Reading};
use tailless_design::blade::geometry::Geometry;
use tailless_design::blade::section::{Lift, SectionModel};
use tailless_design::blade::{Air, Performance};

/// The root of `g` in a sign-changing bracket: regula falsi with Illinois' halving of the
/// stale end, so it keeps the bracket (robust) yet converges superlinearly (fast).
fn illinois(
    g: &impl Fn(f64) -> f64,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
) -> f64 {
    let mut side = 0i8;
    for _ in 0..80 {
        let c = if fb != fa {
            b - fb * (b - a) / (fb - fa)
        } else {
            0.5 * (a + b)
        };
        let c = if c > a.min(b) && c < a.max(b) {
            c
        } else {
            0.5 * (a + b)
        };
        let fc = g(c);
        if fc == 0.0 || (b - a).abs() < 1e-12 {
            return c;
        }
        if (fc > 0.0) == (fb > 0.0) {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
        if (b - a).abs() < 1e-11 {
            break;
        }
    }
    0.5 * (a + b)
}

/// Number of blade elements: XROTOR's default re-spline count.
pub const ELEMENTS: usize = 30;

/// A geometry and its section model, ready to solve.
#[derive(Debug, Clone, PartialEq)]
pub struct Rotor {
    pub geometry: Geometry,
    /// The one section of every element (XROTOR's single aero section), unless
    /// `sections` reads a family along the blade.
    pub section: SectionModel,
    pub sections: Option<BladeSections>,
    /// Element edges r/R, cosine-spaced so they crowd at the hub and tip.
    edges: Vec<f64>,
}

/// Sections along the blade from a family: per element, its thickness and where it
/// reads the family.
#[derive(Debug, Clone, PartialEq)]
pub struct BladeSections {
    pub family: Arc<Family>,
    /// Per element (hub to tip): r/R, t/c, camber/chord.
    pub stations: Vec<(f64, f64, f64)>,
    pub readings: Vec<Reading>,
}

/// One element's inputs: radius (m), chord (m), blade angle (rad), and the axial and
/// tangential velocities the blade sees before induction (m/s), and their resultant `u`
/// (m/s), the velocity-triangle circle's diameter at every ψ.
struct Element {
    r: f64,
    c: f64,
    beta: f64,
    ua: f64,
    ut: f64,
    u: f64,
    /// Its index, for the family reading.
    k: usize,
    /// The share of its stall lift rotation gives back ([`stall_delay`]).
    delay: f64,
}

impl Element {
    fn new(r: f64, c: f64, beta: f64, ua: f64, ut: f64, k: usize) -> Self {
        Element {
            r,
            c,
            beta,
            ua,
            ut,
            u: ua.hypot(ut),
            k,
            delay: stall_delay(c / r, ua / ut.max(1e-9)),
        }
    }
}

/// Du and Selig's share of the 2-D stall's lost lift a rotating section keeps (Z. Du and
/// M. S. Selig, "A 3-D stall-delay model for horizontal axis wind turbine performance
/// prediction", AIAA-98-0021, 1998, their f_cl with a = b = d = 1), at chord over radius
/// `c_over_r` and local speed ratio V/(Ωr) (their R/(Λr), Λ = ΩR/V): it vanishes where
/// the blade turns fast against its inflow (a propeller near static) and grows inboard
/// as the inflow steepens. Snel's 3(c/r)², tried first, gave back so much lift at the
/// hub that static thrust came out 5–9 % high on both APC electric propellers (this
/// share: 4.1 and 6.5 % mean error, 2.3 % low and 0.3 % high on average).
pub fn stall_delay(c_over_r: f64, inflow_ratio: f64) -> f64 {
    if c_over_r.is_nan() || c_over_r <= 0.0 {
        return 0.0;
    }
    let p = c_over_r.powf(inflow_ratio.max(0.0));
    let f = (1.6 * c_over_r / 0.1267 * (1.0 - p) / (1.0 + p) - 1.0) / (2.0 * PI);
    f.clamp(0.0, 1.0)
}

/// The circulation residual at one ψ and the flow that gives it: all the ψ search needs
/// (one section's drag, with its Reynolds number, is left until ψ is found; a family's
/// polars give it with the lift).
#[derive(Debug, Clone, Copy)]
struct Inflow {
    residual: f64,
    /// Resultant velocity at the blade, m/s.
    w: f64,
    /// Inflow angle, rad.
    phi: f64,
    cl: f64,
    stalled: bool,
    drag: Drag,
}

#[derive(Debug, Clone, Copy)]
enum Drag {
    /// The one section's, from its lift.
    Model(Lift),
    Known(f64),
}

impl Rotor {
    pub fn new(geometry: Geometry, section: SectionModel) -> Self {
        let x0 = geometry
            .stations
            .first()
            .map_or(0.15, |s| s.0)
            .max(geometry.hub_radius_m / geometry.radius_m);
        let x1 = geometry.stations.last().map_or(1.0, |s| s.0);
        let edges = (0..=ELEMENTS)
            .map(|k| {
                let t = 0.5 * (1.0 - (PI * k as f64 / ELEMENTS as f64).cos());
                x0 + (x1 - x0) * t
            })
            .collect();
        Rotor {
            geometry,
            section,
            sections: None,
            edges,
        }
    }

    /// The blade with sections along it from `family`: each element of thickness
    /// `thickness(r/R)` and camber `camber` reads the family at the Reynolds number it
    /// meets, and keeps Du and Selig's share of its stall lift. `section` stays for the XROTOR
    /// deck (one aero section) and for what the family does not describe.
    pub fn with_family(
        geometry: Geometry,
        section: SectionModel,
        family: Arc<Family>,
        thickness: impl Fn(f64) -> f64,
        camber: f64,
    ) -> Self {
        let mut rotor = Rotor::new(geometry, section);
        let mids: Vec<f64> = rotor
            .edges
            .windows(2)
            .map(|w| 0.5 * (w[0] + w[1]))
            .collect();
        let stations: Vec<(f64, f64, f64)> =
            mids.iter().map(|&x| (x, thickness(x), camber)).collect();
        let readings = stations
            .iter()
            .map(|&(_, t, c)| family.reading(t, c))
            .collect();
        rotor.sections = Some(BladeSections {
            family,
            stations,
            readings,
        });
        rotor
    }

    /// An element's cl (and, from a family, cd) at angle of attack `alpha` (rad) and
    /// resultant speed `w` (m/s).
    fn section_at(&self, e: &Element, alpha: f64, w: f64, air: &Air) -> (f64, bool, Drag) {
        let mach = w / air.speed_of_sound_m_s;
        if let Some(s) = &self.sections
            && let Some(r) = s.readings.get(e.k)
        {
            let re = air.density_kg_m3 * w * e.c / air.viscosity_pa_s;
            let c = s.family.coefficients(r, re, alpha, mach, e.delay);
            return (c.cl, c.stalled, Drag::Known(c.cd));
        }
        let lift = self.section.lift(alpha, mach);
        (lift.cl, lift.stalled, Drag::Model(lift))
    }

    fn inflow(&self, e: &Element, psi: f64, air: &Air) -> Inflow {
        let g = &self.geometry;
        let wa = 0.5 * e.ua + 0.5 * e.u * psi.sin();
        let wt = 0.5 * e.ut + 0.5 * e.u * psi.cos();
        let vt = e.ut - wt;
        let w = wa.hypot(wt);
        let phi = wa.atan2(wt);
        let (cl, stalled, drag) = self.section_at(e, e.beta - phi, w, air);
        let b = f64::from(g.blades);
        let radius = g.radius_m;
        let xi = e.r / radius;
        // The wake's helix advance ratio; the tip-loss exponent grows without bound as the
        // helix flattens, which is the limit F → 1 the guard keeps finite.
        let lambda_w = (xi * wa / wt.max(1e-9)).max(1e-6);
        let f = (0.5 * b * (1.0 - xi) / lambda_w).clamp(0.0, 50.0);
        let tip = (2.0 / PI) * (-f).exp().clamp(0.0, 1.0).acos();
        let gamma_wake = vt
            * (4.0 * PI * e.r / b)
            * tip
            * (1.0 + (4.0 * lambda_w * radius / (PI * b * e.r)).powi(2)).sqrt();
        Inflow {
            residual: gamma_wake - 0.5 * w * e.c * cl,
            w,
            phi,
            cl,
            stalled,
            drag,
        }
    }

    /// The section's drag at the flow found.
    fn cd(&self, e: &Element, flow: &Inflow, air: &Air) -> f64 {
        match flow.drag {
            Drag::Known(cd) => cd,
            Drag::Model(lift) => {
                let re = air.density_kg_m3 * flow.w * e.c / air.viscosity_pa_s;
                self.section
                    .drag(&lift, re, flow.w / air.speed_of_sound_m_s)
            }
        }
    }

    /// The ψ that balances an element's circulation, or None (bounded work either way).
    fn solve_psi(&self, e: &Element, air: &Air) -> Option<f64> {
        let g = |psi: f64| self.inflow(e, psi, air).residual;
        // ψ0: no induction. Thrusting elements (residual < 0 there) balance at a larger ψ,
        // windmilling ones at a smaller; scan that way, then bisect the bracket.
        let psi0 = e.ua.atan2(e.ut);
        let g0 = g(psi0);
        if g0 == 0.0 {
            return Some(psi0);
        }
        let end = if g0 < 0.0 {
            PI / 2.0 + 0.4
        } else {
            psi0 - PI / 2.0
        };
        const SCAN: usize = 24;
        let (mut lo, mut glo) = (psi0, g0);
        for k in 1..=SCAN {
            let hi = psi0 + (end - psi0) * k as f64 / SCAN as f64;
            let ghi = g(hi);
            if ghi.is_finite() && (ghi > 0.0) != (glo > 0.0) {
                return Some(illinois(&g, (lo, glo), (hi, ghi)));
            }
            lo = hi;
            glo = ghi;
        }
        None
    }

    /// Performance at an airspeed (m/s) and rotational speed (RPM > 0).
    pub fn point(&self, airspeed_m_s: f64, rpm: f64, air: &Air) -> Performance {
        let g = &self.geometry;
        let omega = rpm * PI / 30.0;
        let b = f64::from(g.blades);
        let (mut thrust, mut torque) = (0.0, 0.0);
        let (mut stalled, mut unsolved) = (0, 0);
        for (k, w) in self.edges.windows(2).enumerate() {
            let xm = 0.5 * (w[0] + w[1]);
            let (c, beta) = g.at(xm);
            let r = xm * g.radius_m;
            let dr = (w[1] - w[0]) * g.radius_m;
            let e = Element::new(r, c * g.radius_m, beta, airspeed_m_s, omega * r, k);
            let Some(psi) = self.solve_psi(&e, air) else {
                unsolved += 1;
                continue;
            };
            let s = self.inflow(&e, psi, air);
            let (cl, cd) = (s.cl, self.cd(&e, &s, air));
            stalled += usize::from(s.stalled);
            let q = 0.5 * air.density_kg_m3 * s.w * s.w * e.c * dr * b;
            thrust += q * (cl * s.phi.cos() - cd * s.phi.sin());
            torque += q * (cl * s.phi.sin() + cd * s.phi.cos()) * r;
        }
        let n = rpm / 60.0;
        let d = g.diameter_m();
        let rho = air.density_kg_m3;
        let power = torque * omega;
        let ct = thrust / (rho * n * n * d.powi(4));
        let cp = power / (rho * n.powi(3) * d.powi(5));
        let j = airspeed_m_s / (n * d);
        Performance {
            airspeed_m_s,
            rpm,
            thrust_n: thrust,
            torque_nm: torque,
            power_w: power,
            efficiency: if cp > 0.0 && ct > 0.0 {
                j * ct / cp
            } else {
                0.0
            },
            ct,
            cp,
            j,
            stalled_elements: stalled,
            unsolved_elements: unsolved,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tailless_design::blade::geometry::parse_uiuc_geometry;

    fn apce_11x7() -> Rotor {
        let g = parse_uiuc_geometry(
            include_str!("../../../tables/propellers/apce_11x7_geom.txt"),
            "apce_11x7_geom.txt",
            11.0 * 0.0254,
        )
        .unwrap();
        Rotor::new(g, SectionModel::default())
    }

    #[test]
    fn du_selig_stall_delay_by_hand() {
        // c/r 0.73, V/(Ωr) 0.8: p = 0.73^0.8 = 0.77742, (1 − p)/(1 + p) = 0.12522,
        // 1.6·0.73/0.1267·0.12522 = 1.15439, (1.15439 − 1)/2π = 0.024572.
        let f = stall_delay(0.73, 0.8);
        assert!((f - 0.024572).abs() < 1e-6, "{f}");
        // A blade turning against still air keeps none; a slender one none either.
        assert_eq!(stall_delay(0.73, 0.0), 0.0);
        assert_eq!(stall_delay(0.05, 0.8), 0.0);
        // A steep inflow near a wide root: more.
        // 0.9^3 = 0.729: (1.6·0.9/0.1267·0.2707/1.729 − 1)/2π = 0.12436.
        assert!((stall_delay(0.9, 3.0) - 0.12436).abs() < 1e-5);
    }

    #[test]
    fn static_thrust_grows_with_speed_squared() {
        let rotor = apce_11x7();
        let a = rotor.point(0.0, 4000.0, &Air::SEA_LEVEL);
        let b = rotor.point(0.0, 6000.0, &Air::SEA_LEVEL);
        assert!(a.thrust_n > 0.0 && b.thrust_n > a.thrust_n);
        assert_eq!(a.unsolved_elements + b.unsolved_elements, 0);
        // CT is nearly constant at static conditions: thrust ∝ n² within Reynolds effects.
        let ratio = (b.thrust_n / a.thrust_n) / 2.25;
        assert!((ratio - 1.0).abs() < 0.1, "{ratio}");
    }

    #[test]
    fn windmilling_gives_negative_thrust_and_every_element_solves() {
        let rotor = apce_11x7();
        // J = 1.0 is past this 11×7's zero-thrust advance ratio (≈ 0.75 measured).
        let n = 5000.0 / 60.0;
        let p = rotor.point(1.0 * n * 11.0 * 0.0254, 5000.0, &Air::SEA_LEVEL);
        assert!(p.thrust_n < 0.0, "{p:?}");
        assert_eq!(p.unsolved_elements, 0);
        assert_eq!(p.efficiency, 0.0);
    }

    #[test]
    fn thrust_falls_with_airspeed_at_fixed_rpm() {
        let rotor = apce_11x7();
        let mut last = f64::INFINITY;
        for v in [0.0, 4.0, 8.0, 12.0, 16.0, 20.0] {
            let t = rotor.point(v, 6000.0, &Air::SEA_LEVEL).thrust_n;
            assert!(t < last, "thrust {t} N at {v} m/s");
            last = t;
        }
    }

    mod properties {
        use super::*;
        use crate::parametric::{Parametric, Regressions};
        use proptest::prelude::*;

        fn rotor(d_in: f64, pd: f64, blades: u32, style: &str) -> Rotor {
            let prop = Parametric {
                diameter_m: d_in * 0.0254,
                pitch_m: pd * d_in * 0.0254,
                blades,
                hub_radius_m: 0.075 * d_in * 0.0254,
                style: style.into(),
                solidity_scale: 1.0,
                material: "plastic".into(),
            };
            let fits = Regressions::fit().unwrap();
            // The default: the family along an `apce` blade, one section on an `apcsf`.
            crate::sections::rotor_for_style(prop.geometry(&fits).unwrap().0, style)
                .unwrap()
                .0
        }

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(48))]

            /// Over the parametric family (6–20 in, P/D 0.4–1.0, 2–4 blades) and the
            /// propeller's thrusting range (J up to 0.8·P/D; these blades stop thrusting near
            /// 1.2·P/D): every element
            /// solves, the loads are finite, power is absorbed, thrust grows with speed and
            /// (unless the blade is mostly stalled) falls with airspeed.
            #[test]
            fn loads_are_solved_finite_and_monotone(
                d in 6.0f64..20.0,
                pd in 0.4f64..1.0,
                blades in 2u32..=4,
                sf in proptest::bool::ANY,
                rpm in 2000.0f64..10000.0,
                jf in 0.0f64..0.8,
            ) {
                let style = if sf { "apcsf" } else { "apce" };
                let r = rotor(d, pd, blades, style);
                let n = rpm / 60.0;
                let v = jf * pd * n * d * 0.0254;
                let p = r.point(v, rpm, &Air::SEA_LEVEL);
                prop_assert_eq!(p.unsolved_elements, 0);
                prop_assert!(p.thrust_n.is_finite() && p.power_w.is_finite());
                prop_assert!(p.power_w > 0.0, "{:?}", p);
                // A mostly stalled blade can gain thrust as inflow unstalls it (high pitch
                // near static); elsewhere more airspeed means less thrust.
                let faster_air = r.point(v + 1.0, rpm, &Air::SEA_LEVEL);
                if p.stalled_elements < ELEMENTS / 2 {
                    prop_assert!(faster_air.thrust_n < p.thrust_n, "{:?} vs {:?}", faster_air, p);
                }
                let faster_prop = r.point(v, rpm * 1.1, &Air::SEA_LEVEL);
                prop_assert!(faster_prop.thrust_n > p.thrust_n, "{:?} vs {:?}", faster_prop, p);
                prop_assert!(p.efficiency >= 0.0 && p.efficiency < 1.0);
            }
        }
    }

    const XROTOR_DECK: &str =
        include_str!("../../../host-cli/tests/fixtures/xrotor/itu_prop_12x8.xrotor");

    #[test]
    fn native_solver_agrees_with_xrotor_at_the_fixture_point() {
        // Same deck, same air: XROTOR 7.55 printed Ct 0.07311, Cp 0.04319 at 10 m/s, 5000 RPM.
        let (g, s, air) = tailless_drivers::xrotor::parse_deck(XROTOR_DECK, "x").unwrap();
        let p = Rotor::new(g, s).point(10.0, 5000.0, &air);
        let (et, ep) = (p.ct / 0.07311 - 1.0, p.cp / 0.04319 - 1.0);
        assert!(
            et.abs() < 0.05 && ep.abs() < 0.05,
            "CT {et:+.3} CP {ep:+.3}"
        );
    }
}
