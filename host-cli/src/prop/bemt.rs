//! A blade-element/vortex solver of QPROP's formulation (Drela): at each radial station
//! the local circulation is solved from one angle ψ that parametrises the induced
//! velocities on the velocity-triangle circle, with Prandtl's tip loss in Goldstein's
//! form, and the section's cl and cd from the model of MODELS §3 (52)(53).
//!
//! First cut (issue 6 is open): Clark-Y section constants, no Xfoil polars yet.

use std::f64::consts::PI;

/// Blade section aerodynamics (52)(53): Clark Y estimates of Table 15 by default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionModel {
    pub cl0: f64,
    /// Lift slope, 1/rad.
    pub cl_alpha: f64,
    pub cl_max: f64,
    pub cl_min: f64,
    pub cd0: f64,
    pub cd2: f64,
    pub cl_cd0: f64,
    pub re_ref: f64,
    pub re_exp: f64,
    /// Drag growth past stall, per unit of cl beyond the limit.
    pub cd_stall: f64,
}

impl Default for SectionModel {
    fn default() -> Self {
        Self {
            cl0: 0.2907,
            cl_alpha: 0.1073 * 180.0 / PI,
            cl_max: 1.4,
            cl_min: -0.4,
            cd0: 0.0101,
            cd2: 0.03164,
            cl_cd0: 0.5398,
            re_ref: 3e5,
            re_exp: -0.34287,
            cd_stall: 0.5,
        }
    }
}

impl SectionModel {
    /// (cl, cd) at an angle of attack (rad), Reynolds and Mach number.
    pub fn coefficients(&self, alpha: f64, re: f64, mach: f64) -> (f64, f64) {
        let pg = (1.0 - mach.min(0.9).powi(2)).sqrt();
        let lin = (self.cl0 + self.cl_alpha * alpha) / pg;
        let cl = lin.clamp(self.cl_min, self.cl_max);
        let over = (lin - cl).abs();
        let cd = (self.cd0 + self.cd2 * (cl - self.cl_cd0).powi(2))
            * (re.max(1e3) / self.re_ref).powf(self.re_exp)
            + self.cd_stall * over.min(1.0);
        (cl, cd)
    }
}

/// A blade: stations from hub to tip (r/R, c/R, β in rad), tip radius, blade count.
#[derive(Debug, Clone, PartialEq)]
pub struct Blade {
    pub stations: Vec<(f64, f64, f64)>,
    pub radius_m: f64,
    pub blades: u32,
    pub section: SectionModel,
}

/// Thrust (N), torque (N·m), power (W) and the coefficients at one operating point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Performance {
    pub thrust_n: f64,
    pub torque_nm: f64,
    pub power_w: f64,
    pub ct: f64,
    pub cp: f64,
    pub j: f64,
    pub efficiency: f64,
}

/// Air properties the solver needs.
#[derive(Debug, Clone, Copy)]
pub struct Air {
    pub density_kg_m3: f64,
    pub viscosity_pa_s: f64,
    pub speed_of_sound_m_s: f64,
}

/// The circulation residual at one station as a function of ψ, and the loads it implies.
struct Station {
    r: f64,
    c: f64,
    beta: f64,
    ua: f64,
    ut: f64,
}

/// One evaluation at a station: the circulation residual, total velocity (m/s), inflow
/// angle (rad) and the section coefficients.
#[derive(Debug, Clone, Copy)]
struct Eval {
    g: f64,
    w: f64,
    phi: f64,
    cl: f64,
    cd: f64,
}

impl Blade {
    fn residual(&self, s: &Station, psi: f64, air: &Air) -> Eval {
        let u = (s.ua * s.ua + s.ut * s.ut).sqrt();
        let wa = 0.5 * s.ua + 0.5 * u * psi.sin();
        let wt = 0.5 * s.ut + 0.5 * u * psi.cos();
        let vt = s.ut - wt;
        let w = (wa * wa + wt * wt).sqrt();
        let phi = wa.atan2(wt);
        let alpha = s.beta - phi;
        let re = air.density_kg_m3 * w * s.c / air.viscosity_pa_s;
        let (cl, cd) = self
            .section
            .coefficients(alpha, re, w / air.speed_of_sound_m_s);
        let b = f64::from(self.blades);
        let rr = self.radius_m;
        let lambda = (s.r / rr) * wa / wt.max(1e-9);
        let f = (0.5 * b * (1.0 - s.r / rr) / lambda.max(1e-9)).max(0.0);
        let tip = (2.0 / PI) * (-f).exp().min(1.0).acos();
        let gamma_vortex = vt
            * (4.0 * PI * s.r / b)
            * tip
            * (1.0 + (4.0 * lambda * rr / (PI * b * s.r)).powi(2)).sqrt();
        let gamma_blade = 0.5 * w * s.c * cl;
        Eval {
            g: gamma_vortex - gamma_blade,
            w,
            phi,
            cl,
            cd,
        }
    }

    /// Performance at an airspeed (m/s) and speed (RPM).
    pub fn point(&self, airspeed_m_s: f64, rpm: f64, air: &Air) -> Performance {
        let omega = rpm * PI / 30.0;
        let (mut thrust, mut torque) = (0.0, 0.0);
        let b = f64::from(self.blades);
        for w in self.stations.windows(2) {
            let (r0, r1) = (w[0].0 * self.radius_m, w[1].0 * self.radius_m);
            let r = 0.5 * (r0 + r1);
            let c = 0.5 * (w[0].1 + w[1].1) * self.radius_m;
            let beta = 0.5 * (w[0].2 + w[1].2);
            let s = Station {
                r,
                c,
                beta,
                ua: airspeed_m_s,
                ut: omega * r,
            };
            // ψ on the velocity circle: bracket the root of the circulation balance by a
            // scan from the no-induction end, then bisect (bounded, robust at V = 0).
            let g = |psi: f64| self.residual(&s, psi, air).g;
            let psi0 = s.ua.atan2(s.ut);
            let n = 64;
            let mut lo = psi0;
            let mut glo = g(lo);
            let mut root = None;
            for k in 1..=n {
                let hi = psi0 + (PI / 2.0 - psi0 + 0.3) * k as f64 / n as f64;
                let ghi = g(hi);
                if glo.signum() != ghi.signum() {
                    let (mut a, mut fa, mut bb) = (lo, glo, hi);
                    for _ in 0..60 {
                        let m = 0.5 * (a + bb);
                        let fm = g(m);
                        if fm.signum() == fa.signum() {
                            a = m;
                            fa = fm
                        } else {
                            bb = m
                        }
                    }
                    root = Some(0.5 * (a + bb));
                    break;
                }
                lo = hi;
                glo = ghi;
            }
            let psi = root.unwrap_or(psi0);
            let Eval {
                w: wtot,
                phi,
                cl,
                cd,
                ..
            } = self.residual(&s, psi, air);
            let q = 0.5 * air.density_kg_m3 * wtot * wtot * c * (r1 - r0) * b;
            thrust += q * (cl * phi.cos() - cd * phi.sin());
            torque += q * (cl * phi.sin() + cd * phi.cos()) * r;
        }
        let n = rpm / 60.0;
        let d = 2.0 * self.radius_m;
        let rho = air.density_kg_m3;
        let power = torque * omega;
        let ct = thrust / (rho * n * n * d.powi(4));
        let cp = power / (rho * n.powi(3) * d.powi(5));
        let j = airspeed_m_s / (n * d);
        Performance {
            thrust_n: thrust,
            torque_nm: torque,
            power_w: power,
            ct,
            cp,
            j,
            efficiency: if cp > 0.0 { j * ct / cp } else { 0.0 },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// UIUC's APC Thin Electric 11×7 (Brandt & Selig): geometry and the 4997 RPM runs.
    fn apce_11x7() -> Blade {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/propellers/apce_11x7_geom.txt"
        ))
        .unwrap();
        let stations = text
            .lines()
            .skip(1)
            .filter_map(|l| {
                let v: Vec<f64> = l
                    .split_whitespace()
                    .filter_map(|w| w.parse().ok())
                    .collect();
                (v.len() == 3).then(|| (v[0], v[1], v[2].to_radians()))
            })
            .collect();
        Blade {
            stations,
            radius_m: 5.5 * 0.0254,
            blades: 2,
            section: SectionModel::default(),
        }
    }

    const AIR: Air = Air {
        density_kg_m3: 1.225,
        viscosity_pa_s: 1.789e-5,
        speed_of_sound_m_s: 340.3,
    };

    #[test]
    fn against_uiuc_measurements_at_5000_rpm() {
        let blade = apce_11x7();
        let mut errs_ct = vec![];
        let mut errs_cp = vec![];
        for file in ["apce_11x7_kt0538_4997.txt", "apce_11x7_kt0539_4997.txt"] {
            let text = std::fs::read_to_string(format!(
                "{}/tests/fixtures/propellers/{file}",
                env!("CARGO_MANIFEST_DIR")
            ))
            .unwrap();
            for l in text.lines().skip(1) {
                let v: Vec<f64> = l
                    .split_whitespace()
                    .filter_map(|w| w.parse().ok())
                    .collect();
                let (j, ct, cp) = (v[0], v[1], v[2]);
                if ct < 0.03 {
                    continue; // near windmilling a relative error means nothing
                }
                let n = 4997.0 / 60.0;
                let p = blade.point(j * n * 2.0 * blade.radius_m, 4997.0, &AIR);
                errs_ct.push(((p.ct - ct) / ct).abs());
                errs_cp.push(((p.cp - cp) / cp).abs());
            }
        }
        let mean = |e: &[f64]| e.iter().sum::<f64>() / e.len() as f64;
        eprintln!(
            "apce 11x7 at 4997 RPM: CT mean error {:.3}, CP mean error {:.3}",
            mean(&errs_ct),
            mean(&errs_cp)
        );
        // Measured: 5.4 % and 4.6 % (the goal is 10 % mean).
        assert!(mean(&errs_ct) < 0.08 && mean(&errs_cp) < 0.08);
    }

    #[test]
    fn static_thrust_grows_with_speed_squared() {
        let blade = apce_11x7();
        let a = blade.point(0.0, 4000.0, &AIR);
        let b = blade.point(0.0, 6000.0, &AIR);
        assert!(a.thrust_n > 0.0 && b.thrust_n > a.thrust_n);
        // CT is nearly constant at static conditions: thrust ∝ n² within Reynolds effects.
        assert!(
            ((b.thrust_n / a.thrust_n) / 2.25 - 1.0).abs() < 0.1,
            "{} {}",
            a.thrust_n,
            b.thrust_n
        );
    }
}
