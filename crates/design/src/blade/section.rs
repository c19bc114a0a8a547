//! The blade section model of MODELS §3 (52)(53), XROTOR's: a linear lift curve with
//! Prandtl–Glauert compressibility, smooth saturation at CLmax/CLmin, and a quadratic
//! drag polar scaled by a Reynolds-number power law.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Section aerodynamic parameters (XROTOR's aero-section block).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionModel {
    /// cl at α = 0.
    pub cl0: f64,
    /// Lift-curve slope, 1/rad.
    pub cl_alpha_per_rad: f64,
    pub cl_max: f64,
    pub cl_min: f64,
    /// Lift-curve slope past stall, 1/rad.
    pub cl_alpha_stall_per_rad: f64,
    /// cl increment from the onset of stall to full stall (the smoothing width).
    pub dcl_stall: f64,
    pub cd_min: f64,
    /// d(cd)/d(cl²) of the quadratic polar.
    pub cd2: f64,
    /// cl at minimum cd.
    pub cl_cd_min: f64,
    /// Reynolds number the drag parameters belong to.
    pub re_ref: f64,
    /// cd ∝ (Re/REref)^REexp.
    pub re_exp: f64,
    /// Pitching moment (deck only; the solver does not use it).
    pub cm: f64,
    /// Drag-divergence Mach number.
    pub mach_crit: f64,
}

impl Default for SectionModel {
    /// Clark Y estimates of the thesis (Table 15).
    fn default() -> Self {
        Self {
            cl0: 0.2907,
            cl_alpha_per_rad: 0.1073 * 180.0 / PI,
            cl_max: 1.4,
            cl_min: -0.4,
            cl_alpha_stall_per_rad: 0.1,
            dcl_stall: 0.1,
            cd_min: 0.0101,
            cd2: 0.03164,
            cl_cd_min: 0.5398,
            re_ref: 3e5,
            re_exp: -0.34287,
            cm: -0.06,
            mach_crit: 0.8,
        }
    }
}

/// Section coefficients at one condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    pub cl: f64,
    pub cd: f64,
    /// cl is past its linear range by more than half the stall width.
    pub stalled: bool,
}

/// A section's lift at one angle and Mach number, and what its drag needs of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lift {
    pub cl: f64,
    /// cl lost to stall (positive past CLmax, negative past CLmin).
    pub cut: f64,
    /// Prandtl–Glauert's √(1 − M²).
    pub beta_pg: f64,
    /// cl is past its linear range by more than half the stall width.
    pub stalled: bool,
}

/// ln(1 + eˣ) without overflow.
fn softplus(x: f64) -> f64 {
    if x > 30.0 { x } else { x.exp().ln_1p() }
}

impl SectionModel {
    /// Zero-lift angle, rad.
    pub fn alpha_zero_lift_rad(&self) -> f64 {
        -self.cl0 / self.cl_alpha_per_rad
    }

    /// cl and cd at angle of attack `alpha_rad`, Reynolds number and Mach number.
    pub fn at(&self, alpha_rad: f64, reynolds: f64, mach: f64) -> Coefficients {
        let lift = self.lift(alpha_rad, mach);
        Coefficients {
            cl: lift.cl,
            cd: self.drag(&lift, reynolds, mach),
            stalled: lift.stalled,
        }
    }

    /// cl alone (it does not depend on the Reynolds number), for the circulation balance,
    /// which needs no drag until it is found.
    pub fn lift(&self, alpha_rad: f64, mach: f64) -> Lift {
        let beta_pg = (1.0 - mach.clamp(0.0, 0.95).powi(2)).sqrt();
        let cl_linear = (self.cl0 + self.cl_alpha_per_rad * alpha_rad) / beta_pg;
        // Past CLmax (CLmin) the slope falls from cl_alpha to cl_alpha_stall over a cl
        // width dcl_stall: a softplus is the smooth max(0, ·) that keeps the circulation
        // residual continuous, so its root can be bracketed.
        let w = self.dcl_stall.max(1e-3);
        let over = w * softplus((cl_linear - self.cl_max) / w);
        let under = w * softplus((self.cl_min - cl_linear) / w);
        let keep = self.cl_alpha_stall_per_rad / self.cl_alpha_per_rad;
        let cut = (1.0 - keep) * (over - under);
        Lift {
            cl: cl_linear - cut,
            cut,
            beta_pg,
            stalled: over > 0.5 * w || under > 0.5 * w,
        }
    }

    /// cd for the lift found at the same angle and Mach number.
    pub fn drag(&self, lift: &Lift, reynolds: f64, mach: f64) -> f64 {
        let re_factor = (reynolds.max(1e3) / self.re_ref).powf(self.re_exp);
        let mut cd = (self.cd_min + self.cd2 * (lift.cl - self.cl_cd_min).powi(2)) * re_factor;
        // Separated flow (XROTOR's post-stall term): 2·Δα², with Δα (rad) the angle of
        // attack the lost lift would have needed on the linear slope.
        cd += 2.0 * (lift.cut / (lift.beta_pg * self.cl_alpha_per_rad)).powi(2);
        if mach > self.mach_crit {
            cd += 10.0 * (mach - self.mach_crit).powi(3);
        }
        cd
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_range_follows_the_table_15_clark_y() {
        let s = SectionModel::default();
        // α = 4°: cl = 0.2907 + 0.1073·4 = 0.7199, well inside the linear range.
        let c = s.at(4f64.to_radians(), 3e5, 0.0);
        assert!((c.cl - 0.7199).abs() < 1e-3, "{}", c.cl);
        // At Re = REref, cd = CD0 + CD2·(cl − CLCD0)² = 0.0101 + 0.03164·0.1801².
        assert!(
            (c.cd - (0.0101 + 0.03164 * 0.1801f64.powi(2))).abs() < 1e-4,
            "{}",
            c.cd
        );
        assert!(!c.stalled);
        // Reynolds scaling: at Re 1e5 the drag is (1/3)^−0.34287 = 1.457 times larger.
        let low = s.at(4f64.to_radians(), 1e5, 0.0);
        assert!((low.cd / c.cd - 3f64.powf(0.34287)).abs() < 0.01);
        // Prandtl–Glauert at M 0.6: cl / 0.8.
        let m = s.at(4f64.to_radians(), 3e5, 0.6);
        assert!((m.cl - 0.7199 / 0.8).abs() < 2e-3, "{}", m.cl);
    }

    #[test]
    fn stall_caps_lift_and_adds_drag() {
        let s = SectionModel::default();
        let a = s.at(20f64.to_radians(), 3e5, 0.0);
        let b = s.at(30f64.to_radians(), 3e5, 0.0);
        assert!(a.stalled && b.stalled);
        assert!(a.cl < 1.5 && b.cl < 1.55, "{} {}", a.cl, b.cl);
        // 20°: Δα ≈ 0.17 rad past the linear range, so about 2·0.17² = 0.06 of stall drag.
        assert!(b.cd > a.cd && a.cd > 0.05, "{} {}", a.cd, b.cd);
        let neg = s.at(-15f64.to_radians(), 3e5, 0.0);
        assert!(neg.stalled && neg.cl > -0.55, "{}", neg.cl);
    }
}
