//! A blade-section family: one airfoil re-proportioned to several thicknesses (and
//! cambers), each run through Xfoil at a ladder of Reynolds numbers. A blade station
//! reads the two sheets of its camber that bracket its thickness, and in each the two
//! polars that bracket the Reynolds number it meets, so its cl and cd are those of its
//! own section at its own Reynolds number rather than one polar's scaled by a power law.
//!
//! Within the α Xfoil converged, cl and cd are the polar's own points (at low Reynolds
//! numbers the lift curve is not straight: a laminar bubble bends it near α = 0, where a
//! propeller's outer blade works at high advance ratio). Beyond them, the section model
//! of MODELS §3 (52)(53) fitted to the polar carries on from the end point: its stall
//! branch above, its straight line below. Mach is the model's Prandtl–Glauert factor and
//! drag rise (the polars are incompressible).
//!
//! Rotation delays stall near the hub: past the polar's largest cl, a share `delay` of
//! the lift lost since then is given back, cl₃D = cl₂D + f·(cl_linear − cl₂D), the form of
//! Snel, Houwink and Bosschers (ECN-C--93-052, 1994) and of Du and Selig (AIAA-98-0021,
//! 1998), whose f the solver uses (`tailless_rotor::bemt::stall_delay`).
//!
//! The committed family (`tables/propellers/clarky-family.csv`) is what the CLI and the
//! browser both read, so their maps stay the same to the byte; `tailless prop sections`
//! makes it (or another airfoil's) from Xfoil.

use super::section::{Coefficients, SectionModel};
use anyhow::{Result, anyhow, bail};
use serde::Serialize;

/// One polar of the family.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilyPolar {
    /// Largest thickness over chord of the re-proportioned section.
    pub thickness: f64,
    /// Largest camber over chord.
    pub camber: f64,
    pub reynolds: f64,
    /// The model fitted to the polar; its `re_ref` is `reynolds`.
    pub section: SectionModel,
    /// The converged points: (α rad, cl, cd), α increasing.
    pub points: Vec<(f64, f64, f64)>,
    /// α of the points' largest cl, rad: where stall, and its delay, begin.
    pub alpha_cl_max_rad: f64,
    /// ln of the Reynolds number, for the interpolation every blade element asks for.
    pub ln_reynolds: f64,
    /// Lift lost against the model's straight line at the largest cl: what the stall
    /// delay gives back is counted from here, so every stalled element needs it.
    #[serde(skip)]
    pub lost_at_cl_max: f64,
}

/// The family: its airfoil's name and every polar, grouped into sheets of one
/// (thickness, camber), each sheet's polars in ascending Reynolds number.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Family {
    pub airfoil: String,
    pub polars: Vec<FamilyPolar>,
}

/// The CSV's first table: the sheet, the Reynolds number, the fitted model.
pub const COLUMNS: &str = "thickness,camber,reynolds,cl0,cl_alpha_per_rad,cl_max,cl_min,cl_alpha_stall_per_rad,dcl_stall,cd_min,cd2,cl_cd_min,re_exp,cm,mach_crit";

/// The CSV's second table: each polar's points.
pub const POINT_COLUMNS: &str = "thickness,camber,reynolds,alpha_deg,cl,cd";

/// Where one station reads the family: up to two sheets (first index of each in
/// `polars`, polar count, weight).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reading {
    pub sheets: [(usize, usize, f64); 2],
}

impl FamilyPolar {
    pub fn new(
        thickness: f64,
        camber: f64,
        reynolds: f64,
        section: SectionModel,
        points: Vec<(f64, f64, f64)>,
    ) -> Self {
        let mut p = FamilyPolar {
            thickness,
            camber,
            reynolds,
            section,
            points,
            alpha_cl_max_rad: 0.0,
            ln_reynolds: 0.0,
            lost_at_cl_max: 0.0,
        };
        p.settle();
        p
    }

    fn settle(&mut self) {
        self.ln_reynolds = self.reynolds.ln();
        let m = &self.section;
        self.alpha_cl_max_rad = self
            .points
            .iter()
            .fold(None, |best: Option<(f64, f64)>, &(a, cl, _)| match best {
                Some((_, c)) if c >= cl => best,
                _ => Some((a, cl)),
            })
            // No points: the model's straight line ends at CLmax.
            .map_or((m.cl_max - m.cl0) / m.cl_alpha_per_rad, |b| b.0);
        let peak = self.two_d(self.alpha_cl_max_rad).0;
        self.lost_at_cl_max = self.lost(self.alpha_cl_max_rad, peak);
    }

    /// Lift lost at α (rad) against the model's straight line.
    fn lost(&self, alpha_rad: f64, cl: f64) -> f64 {
        let m = &self.section;
        m.cl0 + m.cl_alpha_per_rad * alpha_rad - cl
    }

    /// The fitted model's incompressible cl and cd at α (rad) and this polar's Reynolds
    /// number.
    fn model(&self, alpha_rad: f64) -> (f64, f64) {
        let m = &self.section;
        let l = m.lift(alpha_rad, 0.0);
        (l.cl, m.drag(&l, m.re_ref, 0.0))
    }

    /// Incompressible cl and cd at α (rad), within the points or carried on from the end
    /// point beyond them, and whether past the largest cl; with `delay` of the lift lost
    /// since the largest cl given back.
    pub fn at(&self, alpha_rad: f64, delay: f64) -> (f64, f64, bool) {
        let (cl, cd) = self.two_d(alpha_rad);
        let stalled = alpha_rad > self.alpha_cl_max_rad;
        let cl = if stalled && delay > 0.0 {
            // Lost against the straight line, less what was lost at the peak: continuous
            // at the peak.
            let given = (self.lost(alpha_rad, cl) - self.lost_at_cl_max).max(0.0);
            cl + delay.min(1.0) * given
        } else {
            cl
        };
        (cl, cd.max(1e-4), stalled)
    }

    fn two_d(&self, alpha_rad: f64) -> (f64, f64) {
        let pts = &self.points;
        let from = |end: (f64, f64, f64)| {
            let (cl, cd) = self.model(alpha_rad);
            let (cl_e, cd_e) = self.model(end.0);
            (cl + end.1 - cl_e, cd + end.2 - cd_e)
        };
        match (pts.first(), pts.last()) {
            (Some(&first), Some(&last)) if pts.len() >= 2 => {
                if alpha_rad <= first.0 {
                    from(first)
                } else if alpha_rad >= last.0 {
                    from(last)
                } else {
                    let k = pts
                        .partition_point(|p| p.0 <= alpha_rad)
                        .clamp(1, pts.len() - 1);
                    let (a, b) = (pts[k - 1], pts[k]);
                    let t = (alpha_rad - a.0) / (b.0 - a.0);
                    (a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2))
                }
            }
            _ => self.model(alpha_rad),
        }
    }
}

fn numbers(t: &str, want: usize, name: &str, line: usize) -> Result<Vec<f64>> {
    t.split(',')
        .map(|w| w.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<Vec<f64>>>()
        .filter(|v| v.len() == want)
        .ok_or_else(|| anyhow!("{name}:{line}: expected {want} numbers"))
}

impl Family {
    /// The family's CSV: `# airfoil = …`, the models ([`COLUMNS`], a row a polar), then
    /// the points ([`POINT_COLUMNS`], a row a point).
    pub fn parse_csv(text: &str, name: &str) -> Result<Family> {
        let mut airfoil = None;
        let mut polars: Vec<FamilyPolar> = vec![];
        // 0: before the models' header, 1: models, 2: points.
        let mut table = 0;
        for (i, line) in text.lines().enumerate() {
            let (t, n) = (line.trim(), i + 1);
            if t.is_empty() {
                continue;
            }
            if let Some(rest) = t.strip_prefix('#') {
                if let Some(a) = rest.trim().strip_prefix("airfoil =") {
                    airfoil = Some(a.trim().to_string());
                }
                continue;
            }
            if table == 0 {
                if t != COLUMNS {
                    bail!("{name}:{n}: expected the header '{COLUMNS}'");
                }
                table = 1;
                continue;
            }
            if t == POINT_COLUMNS {
                table = 2;
                continue;
            }
            if table == 2 {
                let v = numbers(t, 6, name, n)?;
                let p = polars
                    .iter_mut()
                    .find(|p| (p.thickness, p.camber, p.reynolds) == (v[0], v[1], v[2]))
                    .ok_or_else(|| {
                        anyhow!(
                            "{name}:{n}: a point of no polar (t/c {}, camber {}, Re {})",
                            v[0],
                            v[1],
                            v[2]
                        )
                    })?;
                let alpha = v[3].to_radians();
                if p.points.last().is_some_and(|q| alpha <= q.0) {
                    bail!("{name}:{n}: α {}° does not increase within its polar", v[3]);
                }
                if !(v[4].abs() < 5.0 && v[5] > 0.0 && v[5] < 2.0) {
                    bail!(
                        "{name}:{n}: cl {} or cd {} outside |cl| < 5, 0 < cd < 2",
                        v[4],
                        v[5]
                    );
                }
                p.points.push((alpha, v[4], v[5]));
                continue;
            }
            let v = numbers(t, 15, name, n)?;
            let p = FamilyPolar {
                thickness: v[0],
                camber: v[1],
                reynolds: v[2],
                section: SectionModel {
                    cl0: v[3],
                    cl_alpha_per_rad: v[4],
                    cl_max: v[5],
                    cl_min: v[6],
                    cl_alpha_stall_per_rad: v[7],
                    dcl_stall: v[8],
                    cd_min: v[9],
                    cd2: v[10],
                    cl_cd_min: v[11],
                    re_ref: v[2],
                    re_exp: v[12],
                    cm: v[13],
                    mach_crit: v[14],
                },
                points: vec![],
                alpha_cl_max_rad: 0.0,
                ln_reynolds: 0.0,
                lost_at_cl_max: 0.0,
            };
            let ok = (0.01..0.4).contains(&p.thickness)
                && (0.0..0.15).contains(&p.camber)
                && (1e3..1e8).contains(&p.reynolds)
                && p.section.cl_alpha_per_rad > 0.0
                && p.section.cl_max > p.section.cl_min
                && p.section.cd_min > 0.0;
            if !ok {
                bail!(
                    "{name}:{n}: thickness in [0.01, 0.4), camber in [0, 0.15), Reynolds number in [1e3, 1e8), cl_alpha > 0, cl_max > cl_min and cd_min > 0 needed"
                );
            }
            if let Some(last) = polars.last()
                && sheet_of(last) == sheet_of(&p)
                && p.reynolds <= last.reynolds
            {
                bail!(
                    "{name}:{n}: Reynolds number {} does not increase within its sheet",
                    p.reynolds
                );
            }
            polars.push(p);
        }
        if polars.is_empty() {
            bail!("{name}: no polars");
        }
        for p in &mut polars {
            p.settle();
        }
        Ok(Family {
            airfoil: airfoil.unwrap_or_else(|| name.to_string()),
            polars,
        })
    }

    pub fn to_csv(&self) -> String {
        let mut s = format!("# airfoil = {}\n{COLUMNS}\n", self.airfoil);
        for p in &self.polars {
            let m = &p.section;
            s.push_str(&format!(
                "{},{},{},{:.5},{:.5},{:.4},{:.4},{},{},{:.6},{:.6},{:.4},{:.4},{},{}\n",
                p.thickness,
                p.camber,
                p.reynolds,
                m.cl0,
                m.cl_alpha_per_rad,
                m.cl_max,
                m.cl_min,
                m.cl_alpha_stall_per_rad,
                m.dcl_stall,
                m.cd_min,
                m.cd2,
                m.cl_cd_min,
                m.re_exp,
                m.cm,
                m.mach_crit
            ));
        }
        if self.polars.iter().any(|p| !p.points.is_empty()) {
            s.push_str(POINT_COLUMNS);
            s.push('\n');
            for p in &self.polars {
                for &(a, cl, cd) in &p.points {
                    s.push_str(&format!(
                        "{},{},{},{},{:.4},{:.5}\n",
                        p.thickness,
                        p.camber,
                        p.reynolds,
                        (a.to_degrees() * 1e4).round() / 1e4,
                        cl,
                        cd
                    ));
                }
            }
        }
        s
    }

    /// The sheets: (first index, count, thickness, camber).
    pub fn sheets(&self) -> Vec<(usize, usize, f64, f64)> {
        let mut out: Vec<(usize, usize, f64, f64)> = vec![];
        for (i, p) in self.polars.iter().enumerate() {
            match out.last_mut() {
                Some(s) if (s.2, s.3) == sheet_of(p) => s.1 += 1,
                _ => out.push((i, 1, p.thickness, p.camber)),
            }
        }
        out
    }

    /// Where a station of this thickness reads the sheets of the camber nearest `camber`:
    /// the two bracketing its thickness, linearly; the nearest one beyond their range.
    pub fn reading(&self, thickness: f64, camber: f64) -> Reading {
        let sheets = self.sheets();
        let nearest_camber = sheets
            .iter()
            .map(|s| s.3)
            .min_by(|a, b| (a - camber).abs().total_cmp(&(b - camber).abs()))
            .unwrap_or(camber);
        let mut of: Vec<(usize, usize, f64, f64)> = sheets
            .into_iter()
            .filter(|s| s.3 == nearest_camber)
            .collect();
        of.sort_by(|a, b| a.2.total_cmp(&b.2));
        let one = |s: &(usize, usize, f64, f64)| Reading {
            sheets: [(s.0, s.1, 1.0), (s.0, s.1, 0.0)],
        };
        let (Some(first), Some(last)) = (of.first(), of.last()) else {
            return Reading {
                sheets: [(0, 0, 1.0), (0, 0, 0.0)],
            };
        };
        if thickness <= first.2 {
            return one(first);
        }
        if thickness >= last.2 {
            return one(last);
        }
        let k = of
            .partition_point(|s| s.2 <= thickness)
            .clamp(1, of.len() - 1);
        let (a, b) = (of[k - 1], of[k]);
        let t = (thickness - a.2) / (b.2 - a.2);
        Reading {
            sheets: [(a.0, a.1, 1.0 - t), (b.0, b.1, t)],
        }
    }

    /// cl and cd at α (rad), Reynolds and Mach number, for a station reading `reading`
    /// with stall delay `delay`: each sheet's two polars bracketing the Reynolds number
    /// (linearly in ln Re; beyond the sheet its end polar, the drag on its power law),
    /// blended by the sheets' weights, then Prandtl–Glauert on cl and the drag rise
    /// past Mcrit.
    pub fn coefficients(
        &self,
        reading: &Reading,
        reynolds: f64,
        alpha_rad: f64,
        mach: f64,
        delay: f64,
    ) -> Coefficients {
        let (mut cl, mut cd, mut stalled, mut mach_crit) = (0.0, 0.0, 0.0, 0.0);
        let ln_re = reynolds.max(1e3).ln();
        for &(start, count, w) in &reading.sheets {
            if w == 0.0 || count == 0 {
                continue;
            }
            let Some(sheet) = self.polars.get(start..start + count) else {
                continue;
            };
            let (Some(first), Some(last)) = (sheet.first(), sheet.last()) else {
                continue;
            };
            let mut add = |p: &FamilyPolar, share: f64, cd_scale: f64| {
                let (l, d, s) = p.at(alpha_rad, delay);
                cl += w * share * l;
                cd += w * share * d * cd_scale;
                stalled += w * share * f64::from(u8::from(s));
                mach_crit += w * share * p.section.mach_crit;
            };
            let beyond = |p: &FamilyPolar| ((ln_re - p.ln_reynolds) * p.section.re_exp).exp();
            if reynolds <= first.reynolds {
                add(first, 1.0, beyond(first));
            } else if reynolds >= last.reynolds {
                add(last, 1.0, beyond(last));
            } else {
                let k = sheet
                    .partition_point(|p| p.reynolds <= reynolds)
                    .clamp(1, sheet.len() - 1);
                let (a, b) = (&sheet[k - 1], &sheet[k]);
                let t = (ln_re - a.ln_reynolds) / (b.ln_reynolds - a.ln_reynolds);
                add(a, 1.0 - t, 1.0);
                add(b, t, 1.0);
            }
        }
        let beta_pg = (1.0 - mach.clamp(0.0, 0.95).powi(2)).sqrt();
        if mach > mach_crit {
            cd += 10.0 * (mach - mach_crit).powi(3);
        }
        Coefficients {
            cl: cl / beta_pg,
            cd,
            stalled: stalled > 0.5,
        }
    }
}

fn sheet_of(p: &FamilyPolar) -> (f64, f64) {
    (p.thickness, p.camber)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A polar of straight-line lift with points at −2°, 0°, 4°, 8° (cl 0.2 + 0.1/°
    /// except 0.05 below the line at 0°: a laminar bubble's dip), stalling at 8°.
    fn polar(thickness: f64, reynolds: f64, cd: f64) -> FamilyPolar {
        let section = SectionModel {
            cl0: 0.2,
            cl_alpha_per_rad: 0.1f64.to_degrees(),
            cl_max: 1.0,
            cd_min: cd,
            re_ref: reynolds,
            ..SectionModel::default()
        };
        let pts = [(-2.0, 0.0), (0.0, 0.15), (4.0, 0.6), (8.0, 1.0)]
            .map(|(a, cl)| (f64::to_radians(a), cl, cd));
        FamilyPolar::new(thickness, 0.035, reynolds, section, pts.to_vec())
    }

    fn family() -> Family {
        Family {
            airfoil: "test".into(),
            polars: vec![
                polar(0.10, 5e4, 0.030),
                polar(0.10, 2e5, 0.010),
                polar(0.20, 5e4, 0.040),
                polar(0.20, 2e5, 0.014),
            ],
        }
    }

    #[test]
    fn reads_the_points_between_sheets_and_reynolds_numbers() {
        let f = family();
        let r = f.reading(0.125, 0.035);
        let [(a, na, wa), (b, nb, wb)] = r.sheets;
        assert_eq!((a, na, b, nb), (0, 2, 2, 2));
        assert!((wa - 0.75).abs() < 1e-12 && (wb - 0.25).abs() < 1e-12);
        // Re 1e5 is halfway in ln Re between 5e4 and 2e5; t/c 0.125 a quarter of the way.
        let c = f.coefficients(&r, 1e5, 2f64.to_radians(), 0.0, 0.0);
        let thin = 0.5 * (0.030 + 0.010);
        let thick = 0.5 * (0.040 + 0.014);
        assert!(
            (c.cd - (0.75 * thin + 0.25 * thick)).abs() < 1e-12,
            "{}",
            c.cd
        );
        // Between the points at 0° and 4°: their line (the dip kept), not the model's.
        assert!((c.cl - 0.5 * (0.15 + 0.6)).abs() < 1e-12, "{}", c.cl);
        assert!(!c.stalled);
        // Outside the thicknesses: the nearest sheet alone.
        assert_eq!(f.reading(0.3, 0.035).sheets[0], (2, 2, 1.0));
        // Below the lowest Reynolds number the drag follows the end polar's power law.
        let low = f.coefficients(&f.reading(0.10, 0.035), 2.5e4, 0.0, 0.0, 0.0);
        let expected = 0.030 * 0.5f64.powf(SectionModel::default().re_exp);
        assert!((low.cd - expected).abs() < 1e-12, "{}", low.cd);
        // Prandtl–Glauert at M 0.6.
        let m = f.coefficients(&r, 1e5, 2f64.to_radians(), 0.6, 0.0);
        assert!((m.cl - c.cl / 0.8).abs() < 1e-12);
    }

    #[test]
    fn beyond_the_points_the_model_carries_on_continuously_and_rotation_delays_stall() {
        let p = polar(0.1, 1e5, 0.02);
        // Just inside and just outside the last point: no jump.
        let a8 = 8f64.to_radians();
        let (inside, _, _) = p.at(a8 - 1e-9, 0.0);
        let (outside, _, _) = p.at(a8 + 1e-9, 0.0);
        assert!((inside - outside).abs() < 1e-6, "{inside} {outside}");
        // Below the first point the model goes on from it: slope 0.1/°, less the first
        // of its smooth negative stall (CLmin −0.4 is 0.2 away at −4°).
        let (cl, _, _) = p.at(-4f64.to_radians(), 0.0);
        assert!((cl - (0.0 - 0.2)).abs() < 0.015, "{cl}");
        // At 16° the 2-D section has stalled; a full delay keeps the lift the line lost
        // since 8° (where 0.0 had been lost): cl back near the line's 1.8.
        let a16 = 16f64.to_radians();
        let (two_d, _, stalled) = p.at(a16, 0.0);
        let (three_d, _, _) = p.at(a16, 1.0);
        assert!(stalled && two_d < 1.2, "{two_d}");
        assert!((three_d - 1.8).abs() < 1e-9, "{three_d}");
        let (half, _, _) = p.at(a16, 0.5);
        assert!((half - 0.5 * (two_d + three_d)).abs() < 1e-9);
    }

    #[test]
    fn csv_round_trips_and_names_bad_rows() {
        let f = family();
        let text = f.to_csv();
        let back = Family::parse_csv(&text, "f.csv").unwrap();
        assert_eq!(back.airfoil, "test");
        assert_eq!(back.sheets(), f.sheets());
        assert_eq!(back.polars[1].points.len(), 4);
        assert!((back.polars[1].section.cd_min - 0.010).abs() < 1e-9);
        assert!((back.polars[1].alpha_cl_max_rad - 8f64.to_radians()).abs() < 1e-9);
        let models = &text[..text.find(POINT_COLUMNS).unwrap_or(text.len())];
        let bad =
            format!("{models}0.2,0.035,1e4,0.1,5,1.4,-0.4,0.1,0.1,0.01,0.03,0.5,-0.3,-0.06,0.8\n");
        let e = Family::parse_csv(&bad, "f.csv").unwrap_err().to_string();
        assert!(
            e.contains("f.csv:7") && e.contains("does not increase"),
            "{e}"
        );
        let e = Family::parse_csv(
            &text.replace("0.1,0.035,50000,4,", "0.1,0.035,50000,-4,"),
            "f.csv",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("does not increase within its polar"), "{e}");
        let e = Family::parse_csv("# airfoil = x\nthickness\n", "g.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("g.csv:2") && e.contains("header"), "{e}");
    }
}
