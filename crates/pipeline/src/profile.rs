//! The viscous drag along the span (issue 16): every trimmed case's strips read against
//! the Xfoil polars of their own section (its root airfoil, as the stall method takes
//! it) at their own cl and Reynolds number, beside the flat-plate buildup's wing CD0, at
//! the reference altitude's air. The pod and other terms are the buildup's either way.

use crate::flaps::ControlPolars;
use crate::polars::SectionPolars;
use anyhow::Result;
use serde::Serialize;
use tailless_analyses::aero::parasite::Buildup;
use tailless_analyses::aero::polar_fit::{QuadraticFit, fit_quadratic_polar};
use tailless_analyses::aero::profile::{ProfileDrag, SectionCd, SectionDrag, profile_drag};
use tailless_analyses::aero::tables::{AirAt, Stall, TrimPoint};
use tailless_design::definition::Aircraft;
use tailless_drivers::avl::deck::selig;

/// One trimmed CL both ways.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileRow {
    pub cl: f64,
    pub speed_m_s: f64,
    pub reynolds_mac: f64,
    /// The strips' profile drag (on the reference area), the elevon's strips on their
    /// section as deflected at this trim.
    pub strips_cd: f64,
    /// The same with every strip on its plain section.
    pub strips_undeflected_cd: f64,
    /// `strips_cd` at each of the trimmed CD table's MAC Reynolds numbers
    /// ([`ProfileTable::reynolds_columns`]), whatever the speed.
    pub strips_cd_by_reynolds: Vec<f64>,
    /// The buildup's wing CD0 at the MAC's Reynolds number.
    pub buildup_wing_cd: f64,
    /// Strips read at an edge of the polars.
    pub clamped: usize,
}

/// The table, and the loiter point's drag broken down.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileTable {
    pub altitude_m: f64,
    /// The MAC Reynolds numbers of each row's `strips_cd_by_reynolds`.
    pub reynolds_columns: Vec<f64>,
    pub rows: Vec<ProfileRow>,
    /// Whether the controls' sections were run deflected (`--viscous strips`); without,
    /// every strip reads its plain section and `strips_cd` is `strips_undeflected_cd`.
    pub deflected_polars: bool,
    /// Sea-level stall strip by strip, with the controls deflected as trimmed and plain.
    pub stall: Vec<StripStall>,
    /// Stall strip by strip at every altitude of the CLmax table, the controls'
    /// sections as deflected at each trim (when they were run): the bundle's CLmax
    /// table with `--viscous strips`.
    pub stall_by_altitude: Vec<Stall>,
    /// The core's stick-fixed polar fitted to the stick-fixed sweep's drag strip by
    /// strip (plain sections), from CL 0 to the plain strips' sea-level stall, each CL at
    /// the Reynolds numbers of level flight at the CLmax table's altitudes: the bundle's
    /// with `--viscous strips`.
    pub stick_fixed: Option<QuadraticFit>,
    pub loiter: LoiterBreakdown,
}

/// CD at the loiter point (the trimmed case the stability derivatives are taken at, CL
/// 0.4: the ITU mission's 65 ft/s), by part.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoiterBreakdown {
    pub cl: f64,
    pub speed_m_s: f64,
    /// Induced drag of the trimmed wing (AVL's, elevon deflected as trimmed).
    pub induced_cd: f64,
    pub elevon_deg: f64,
    pub bodies_cd: Vec<(String, f64)>,
    pub other_cd: f64,
    pub buildup_wing_cd: f64,
    pub strips: ProfileDrag,
    pub total_buildup_cd: f64,
    pub total_strips_cd: f64,
}

/// The wing's sections as the strips read them: each section's plain polars, and each
/// trailing-edge control's deflected ones (with its plain section's at 0°).
#[derive(Debug)]
pub struct Sections {
    plain: Vec<SectionDrag>,
    ends: Vec<f64>,
    controls: Vec<Deflectable>,
}

#[derive(Debug)]
struct Deflectable {
    y_m: (f64, f64),
    /// Moves with the trimmed elevon (an aileron or flap is at 0° in trim).
    elevon: bool,
    by_deflection: Vec<(f64, SectionDrag)>,
}

/// The two bracketing entries of a list rising in deflection, and the weight of the
/// second; clamped (weight 0 or 1, flagged) outside it.
fn bracket<T>(list: &[(f64, T)], d: f64) -> Option<(&T, &T, f64, bool)> {
    let n = list.len();
    let (first, last) = (list.first()?, list.last()?);
    if n == 1 || d <= first.0 {
        return Some((&first.1, &first.1, 0.0, d < first.0));
    }
    if d >= last.0 {
        return Some((&last.1, &last.1, 0.0, d > last.0));
    }
    let k = list.partition_point(|x| x.0 <= d).clamp(1, n - 1);
    let (a, b) = (list.get(k - 1)?, list.get(k)?);
    Some((&a.1, &b.1, (d - a.0) / (b.0 - a.0), false))
}

impl Sections {
    pub fn new(ac: &Aircraft, polars: &SectionPolars, controls: &[ControlPolars]) -> Result<Self> {
        let mut plain = vec![];
        let mut ends = vec![];
        for s in &ac.wing.sections {
            let text = selig(&s.root_airfoil);
            let foil = polars.foils.iter().position(|f| f.1 == text).unwrap_or(0);
            let mine: Vec<_> = polars
                .polars
                .iter()
                .filter(|p| p.0 == foil)
                .map(|p| p.1.clone())
                .collect();
            plain.push(SectionDrag::new(&mine)?);
            ends.push(s.tip_le[1]);
        }
        let mut out = Sections {
            plain,
            ends,
            controls: vec![],
        };
        for c in controls {
            let mid = 0.5 * (c.y_m.0 + c.y_m.1);
            let base = out.plain.get(out.section_of(mid)).cloned();
            let mut by: Vec<(f64, SectionDrag)> = c
                .deflected
                .iter()
                .filter_map(|(d, p)| SectionDrag::new(p).ok().map(|s| (*d, s)))
                .collect();
            by.extend(base.map(|b| (0.0, b)));
            by.sort_by(|a, b| a.0.total_cmp(&b.0));
            out.controls.push(Deflectable {
                y_m: c.y_m,
                elevon: c.name == "elevon",
                by_deflection: by,
            });
        }
        Ok(out)
    }

    fn section_of(&self, y: f64) -> usize {
        self.ends
            .iter()
            .position(|&e| y <= e)
            .unwrap_or(self.ends.len().saturating_sub(1))
    }

    fn control_at(&self, y: f64) -> Option<&Deflectable> {
        self.controls.iter().find(|c| y >= c.y_m.0 && y <= c.y_m.1)
    }

    /// The two sections a strip reads between and the weight of the second (its
    /// control's bracketing deflections at `elevon_deg` when it is an elevon, else its
    /// plain section twice), and whether the deflection was clamped; `deflected` false
    /// reads every strip on its plain section.
    fn sections_at(
        &self,
        y: f64,
        elevon_deg: f64,
        deflected: bool,
    ) -> Option<(&SectionDrag, &SectionDrag, f64, bool)> {
        match self.control_at(y).filter(|_| deflected) {
            Some(c) => bracket(&c.by_deflection, if c.elevon { elevon_deg } else { 0.0 }),
            None => self
                .plain
                .get(self.section_of(y))
                .map(|s| (s, s, 0.0, false)),
        }
    }

    /// The section cd at a strip, read as [`Self::sections_at`] gives it.
    pub fn cd(
        &self,
        y: f64,
        cl: f64,
        re: f64,
        elevon_deg: f64,
        deflected: bool,
    ) -> Option<SectionCd> {
        let (a, b, t, clamped) = self.sections_at(y, elevon_deg, deflected)?;
        let (ca, cb) = (a.cd(cl, re), b.cd(cl, re));
        Some(SectionCd {
            cd: ca.cd + t * (cb.cd - ca.cd),
            clamped: clamped || ca.clamped || cb.clamped,
        })
    }

    /// The section's clmax at a strip, read as [`Self::sections_at`] gives it.
    pub fn clmax(&self, y: f64, re: f64, elevon_deg: f64, deflected: bool) -> Option<f64> {
        let (a, b, t, _) = self.sections_at(y, elevon_deg, deflected)?;
        Some(a.clmax(re) + t * (b.clmax(re) - a.clmax(re)))
    }
}

/// Stall read strip by strip: the trimmed CL where a strip's cl first reaches its
/// section's clmax, at sea level or the air given.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StripStall {
    /// The controls' sections as deflected at each trim (true) or all plain (false).
    pub deflected: bool,
    pub cl_max: f64,
    pub stall_speed_m_s: f64,
    /// Where the first strip reaches its clmax, m.
    pub limiting_y_m: f64,
    /// (y m, strip cl, section clmax) along the span at the stall.
    pub span: Vec<(f64, f64, f64)>,
}

/// `margin(t)` = the largest (cl − clmax) over the strips of trimmed point `t`.
pub fn strip_stall(
    sections: &Sections,
    trimmed: &[TrimPoint],
    speed: impl Fn(f64) -> f64,
    nu: f64,
    deflected: bool,
) -> Option<StripStall> {
    // Each trim with its strips' (y m, cl, clmax).
    type Span = Vec<(f64, f64, f64)>;
    let rows: Vec<(&TrimPoint, Span)> = trimmed
        .iter()
        .filter(|t| t.cl > 0.0 && !t.strips.is_empty())
        .map(|t| {
            let v = speed(t.cl);
            let span = t
                .strips
                .iter()
                .map(|&(y, c, cl, _)| {
                    let m = sections
                        .clmax(y, v * c / nu, t.elevon_deg, deflected)
                        .unwrap_or(f64::INFINITY);
                    (y, cl, m)
                })
                .collect();
            (t, span)
        })
        .collect();
    let margin = |span: &[(f64, f64, f64)]| {
        span.iter()
            .map(|s| s.1 - s.2)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let w = rows
        .windows(2)
        .find(|w| margin(&w[0].1) < 0.0 && margin(&w[1].1) >= 0.0)?;
    let (m0, m1) = (margin(&w[0].1), margin(&w[1].1));
    let f = -m0 / (m1 - m0);
    let cl = w[0].0.cl + f * (w[1].0.cl - w[0].0.cl);
    let span: Vec<(f64, f64, f64)> = w[0]
        .1
        .iter()
        .zip(&w[1].1)
        .map(|(a, b)| (a.0, a.1 + f * (b.1 - a.1), a.2 + f * (b.2 - a.2)))
        .collect();
    let limiting_y_m = span
        .iter()
        .max_by(|a, b| (a.1 - a.2).total_cmp(&(b.1 - b.2)))
        .map_or(0.0, |s| s.0);
    Some(StripStall {
        deflected,
        cl_max: cl,
        stall_speed_m_s: speed(cl),
        limiting_y_m,
        span,
    })
}

#[allow(clippy::too_many_arguments)]
pub fn table(
    ac: &Aircraft,
    polars: &SectionPolars,
    controls: &[ControlPolars],
    trimmed: &[TrimPoint],
    stick: &[TrimPoint],
    loiter: &TrimPoint,
    parasite: &Buildup,
    weight_n: f64,
    area_m2: f64,
    mac_m: f64,
    air: AirAt,
    reynolds_columns: &[f64],
) -> Result<Option<ProfileTable>> {
    if trimmed.iter().all(|t| t.strips.is_empty()) {
        return Ok(None);
    }
    let sections = Sections::new(ac, polars, controls)?;
    let speed = |cl: f64| air.level_speed(weight_n, area_m2, cl);
    // `re_mac` fixes every strip's Reynolds number (in proportion to its chord).
    let drag = |t: &TrimPoint, re_mac: f64, deflected: bool| {
        profile_drag(
            &t.strips,
            |y, cl, re| sections.cd(y, cl, re, t.elevon_deg, deflected),
            re_mac / mac_m,
            area_m2,
        )
    };
    let mut rows = vec![];
    for t in trimmed
        .iter()
        .filter(|t| t.cl > 0.0 && !t.strips.is_empty())
    {
        let v = speed(t.cl);
        let re_mac = v * mac_m / air.nu;
        let p = drag(t, re_mac, true)?;
        let plain = if controls.is_empty() {
            p.cd
        } else {
            drag(t, re_mac, false)?.cd
        };
        let by_reynolds = reynolds_columns
            .iter()
            .map(|&re| Ok(drag(t, re, true)?.cd))
            .collect::<Result<_>>()?;
        rows.push(ProfileRow {
            cl: t.cl,
            speed_m_s: v,
            reynolds_mac: re_mac,
            strips_cd: p.cd,
            strips_undeflected_cd: plain,
            strips_cd_by_reynolds: by_reynolds,
            buildup_wing_cd: parasite.wing_cd0(re_mac),
            clamped: p.clamped,
        });
    }
    let t = loiter;
    if t.cl.is_nan() || t.cl <= 0.0 || t.strips.is_empty() {
        return Ok(None);
    }
    let v = speed(t.cl);
    let re_mac = v * mac_m / air.nu;
    let bodies_cd: Vec<(String, f64)> = parasite
        .body_cd0(re_mac)
        .map(|(n, c)| (n.to_string(), c))
        .collect();
    let bodies: f64 = bodies_cd.iter().fold(0.0, |a, b| a + b.1);
    let rest = t.cdi + bodies + parasite.extra_cd0;
    let buildup_wing_cd = parasite.wing_cd0(re_mac);
    let strips = drag(t, re_mac, true)?;
    let sea = crate::air_at(0.0)?;
    let sea_speed = |cl: f64| sea.level_speed(weight_n, area_m2, cl);
    // The CLmax table's altitudes' air, for its stall and for the stick-fixed fit.
    let table_air: Vec<AirAt> = crate::stall_airs()?;
    let mut stall_by_altitude = vec![];
    for air in &table_air {
        let at = |cl: f64| air.level_speed(weight_n, area_m2, cl);
        if let Some(st) = strip_stall(&sections, trimmed, at, air.nu, !controls.is_empty()) {
            stall_by_altitude.push(Stall {
                altitude_m: air.altitude_m,
                temperature_offset_k: air.temperature_offset_k,
                kinematic_viscosity_m2_s: air.nu,
                cl_max: st.cl_max,
                stall_speed_m_s: st.stall_speed_m_s,
                reynolds: st.stall_speed_m_s * mac_m / air.nu,
                method: "strips",
            });
        }
    }
    let stall: Vec<StripStall> = [true, false]
        .into_iter()
        .filter(|&d| !d || !controls.is_empty())
        .filter_map(|d| strip_stall(&sections, trimmed, sea_speed, sea.nu, d))
        .collect();
    let cl_cap = stall
        .iter()
        .find(|s| !s.deflected)
        .map_or(f64::INFINITY, |s| s.cl_max);
    let mut stick_drag = vec![];
    for t in stick
        .iter()
        .filter(|t| t.cl > 0.0 && t.cl <= cl_cap && !t.strips.is_empty())
    {
        // The Reynolds numbers this CL is flown at, level, over the CLmax table's
        // altitudes: a separable parabola cannot follow a laminar section's drag over
        // the whole (CL, Re) rectangle, and need not (CL 1.2 is never flown at Re 1e6).
        for air in &table_air {
            let re = air.level_reynolds(weight_n, area_m2, mac_m, t.cl);
            let wing = drag(t, re, false)?.cd;
            stick_drag.push((t.cl, re, parasite.total_cd(t.cdi, re, Some(wing))));
        }
    }
    Ok(Some(ProfileTable {
        stall_by_altitude,
        stick_fixed: fit_quadratic_polar(&stick_drag),
        altitude_m: air.altitude_m,
        reynolds_columns: reynolds_columns.to_vec(),
        rows,
        deflected_polars: !controls.is_empty(),
        stall,
        loiter: LoiterBreakdown {
            cl: t.cl,
            speed_m_s: v,
            induced_cd: t.cdi,
            elevon_deg: t.elevon_deg,
            bodies_cd,
            other_cd: parasite.extra_cd0,
            buildup_wing_cd,
            total_buildup_cd: rest + buildup_wing_cd,
            total_strips_cd: rest + strips.cd,
            strips,
        },
    }))
}
