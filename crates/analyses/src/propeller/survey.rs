//! Every propeller of a directory against its wind-tunnel runs, from each geometry source
//! it has: UIUC's measured blade (`<style>_<D>x<P>_geom.txt`), APC's own geometry file
//! (`<D>x<P><E|SF>-PERF.PE0`) and the parametric propeller of the same diameter, pitch and
//! style. One row per propeller and source: mean |CT| and |CP| error and their signed
//! bias over the forward-flight runs, peak-efficiency error, and the static thrust and
//! torque error. What `tailless prop check --survey` prints.

use super::compare::{self, CT_FLOOR, Reference};
use anyhow::{Context, Result, anyhow};
use serde::Serialize;
use std::path::{Path, PathBuf};
use tailless_design::blade::Air;
use tailless_design::blade::geometry::{Geometry, parse_pe0, parse_uiuc_geometry};
use tailless_rotor::bemt::Rotor;
use tailless_rotor::parametric::{Parametric, Regressions};

const INCH: f64 = 0.0254;

/// A propeller the directory has runs of, and the geometry files it has.
#[derive(Debug, Clone, Serialize)]
pub struct Propeller {
    /// UIUC's name: `apce_11x7`.
    pub name: String,
    pub style: String,
    pub diameter_in: f64,
    pub pitch_in: f64,
    pub uiuc_geometry: Option<PathBuf>,
    pub pe0: Option<PathBuf>,
    /// Forward-flight and static runs.
    pub runs: Vec<PathBuf>,
}

/// Where a blade's geometry came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// UIUC's measured `r/R c/R beta`.
    Uiuc,
    /// APC's `-PERF.PE0` station table.
    ApcPe0,
    /// The parametric propeller of the same diameter, pitch and style, its regressions
    /// fitted without this propeller when the style has another to fit on.
    Parametric,
}

impl Source {
    pub const ALL: [Source; 3] = [Source::Uiuc, Source::ApcPe0, Source::Parametric];

    pub fn label(self) -> &'static str {
        match self {
            Source::Uiuc => "UIUC geometry",
            Source::ApcPe0 => "APC PE0",
            Source::Parametric => "parametric",
        }
    }
}

/// APC's file stem for a UIUC name: `apce_11x7` → `11x7E`, `apcsf_10x4.7` → `10x47SF`.
pub fn apc_stem(uiuc_name: &str) -> Option<String> {
    let (style, size) = uiuc_name.split_once('_')?;
    let suffix = match style {
        "apce" => "E",
        "apcsf" => "SF",
        _ => return None,
    };
    Some(format!("{}{suffix}", size.replace('.', "")))
}

/// Diameter and pitch (in) from a UIUC name's `<D>x<P>`.
fn size_of(name: &str) -> Option<(f64, f64)> {
    let (_, size) = name.split_once('_')?;
    let (d, p) = size.split_once('x')?;
    Some((d.parse().ok()?, p.parse().ok()?))
}

/// The propellers of `dir`: one per UIUC name with at least one run.
pub fn discover(dir: &Path) -> Result<Vec<Propeller>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read directory {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    files.sort();
    let name_of = |p: &Path| {
        p.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let mut out: Vec<Propeller> = vec![];
    for f in &files {
        let file = name_of(f);
        if !file.ends_with(".txt") || file.ends_with("_geom.txt") {
            continue;
        }
        // `apce_11x7_kt0535_3003.txt`, `apce_11x7_static_kt0534.txt`: the first two fields.
        let mut parts = file.splitn(3, '_');
        let (Some(style), Some(size)) = (parts.next(), parts.next()) else {
            continue;
        };
        let name = format!("{style}_{size}");
        let Some((diameter_in, pitch_in)) = size_of(&name) else {
            continue;
        };
        if let Some(p) = out.iter_mut().find(|p| p.name == name) {
            p.runs.push(f.clone());
            continue;
        }
        let geom = dir.join(format!("{name}_geom.txt"));
        let pe0 = apc_stem(&name).map(|s| dir.join(format!("{s}-PERF.PE0")));
        out.push(Propeller {
            style: style.to_string(),
            diameter_in,
            pitch_in,
            uiuc_geometry: geom.is_file().then_some(geom),
            pe0: pe0.filter(|p| p.is_file()),
            runs: vec![f.clone()],
            name,
        });
    }
    if out.is_empty() {
        return Err(anyhow!(
            "{}: no UIUC runs (<style>_<D>x<P>_<…>.txt) found",
            dir.display()
        ));
    }
    Ok(out)
}

impl Propeller {
    /// The blade from one source, or None when the directory has no such file.
    pub fn geometry(&self, source: Source) -> Result<Option<Geometry>> {
        let read = |p: &Path| {
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))
        };
        let g = match source {
            Source::Uiuc => match &self.uiuc_geometry {
                Some(p) => parse_uiuc_geometry(&read(p)?, &self.name, self.diameter_in * INCH)?,
                None => return Ok(None),
            },
            Source::ApcPe0 => match &self.pe0 {
                Some(p) => parse_pe0(&read(p)?, &self.name)?,
                None => return Ok(None),
            },
            Source::Parametric => {
                let all = Regressions::fit()?;
                let fits = if self.style_has_another(&all) {
                    Regressions::fit_excluding(&[self.name.as_str()])?
                } else {
                    all
                };
                let prop = Parametric {
                    diameter_m: self.diameter_in * INCH,
                    pitch_m: self.pitch_in * INCH,
                    blades: 2,
                    hub_radius_m: 0.15 * 0.5 * self.diameter_in * INCH,
                    style: self.style.clone(),
                    solidity_scale: 1.0,
                    material: "plastic".into(),
                };
                prop.geometry(&fits)?.0
            }
        };
        Ok(Some(g.validated()?))
    }

    /// Whether the parametric source of this propeller was fitted without it.
    pub fn parametric_held_out(&self) -> bool {
        Regressions::fit()
            .map(|all| self.style_has_another(&all))
            .unwrap_or(false)
    }

    /// Whether the style's regressions rest on a propeller besides this one, so they can
    /// be fitted without it.
    fn style_has_another(&self, all: &Regressions) -> bool {
        all.style(&self.style)
            .map(|s| s.propellers.iter().any(|p| *p != self.name))
            .unwrap_or(false)
    }
}

/// One propeller from one source against its runs.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub propeller: String,
    pub source: Source,
    /// Forward-flight runs: mean over the runs of each run's mean |ΔCT|/CT and |ΔCP|/CP
    /// (over the points with measured CT ≥ [`CT_FLOOR`]), and the signed means (computed
    /// − measured).
    pub ct_mean_rel: f64,
    pub cp_mean_rel: f64,
    pub ct_bias_rel: f64,
    pub cp_bias_rel: f64,
    /// Mean over the runs of |computed − measured| peak efficiency, at the runs' J.
    pub eta_peak_error: f64,
    /// Signed mean of the same.
    pub eta_peak_bias: f64,
    /// Static runs: mean |ΔCT|/CT (thrust) and |ΔCP|/CP (torque: CQ = CP/2π), and
    /// their signed means.
    pub static_ct_rel: f64,
    pub static_cp_rel: f64,
    pub static_ct_bias_rel: f64,
    pub static_cp_bias_rel: f64,
    pub forward_runs: usize,
    pub points: usize,
    /// (measured, computed) CT and CP at every forward-flight point the solver gave, for
    /// the plot.
    #[serde(skip)]
    pub ct_pairs: Vec<(f64, f64)>,
    #[serde(skip)]
    pub cp_pairs: Vec<(f64, f64)>,
}

/// (computed − measured)/measured per point, CT (above the floor) and CP.
fn relative(reference: &Reference, computed: &[(f64, f64)]) -> (Vec<f64>, Vec<f64>) {
    let (mut ct, mut cp) = (vec![], vec![]);
    for (&(_, ct_m, cp_m), &(ct_c, cp_c)) in reference.points.iter().zip(computed) {
        if ct_m >= CT_FLOOR {
            ct.push((ct_c - ct_m) / ct_m);
            if cp_m > 0.0 {
                cp.push((cp_c - cp_m) / cp_m);
            }
        }
    }
    (ct, cp)
}

/// The mean of the finite values (a run with nothing compared has no error, not a 0).
fn mean(v: impl IntoIterator<Item = f64>) -> f64 {
    let (s, n) = v
        .into_iter()
        .filter(|x| x.is_finite())
        .fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// The highest J·CT/CP among points with CT above the floor.
fn peak_eta(points: impl Iterator<Item = (f64, f64, f64)>) -> f64 {
    points
        .filter(|&(_, ct, cp)| ct >= CT_FLOOR && cp > 0.0)
        .map(|(j, ct, cp)| j * ct / cp)
        .fold(f64::NAN, f64::max)
}

/// One rotor against one propeller's runs (read from `references`).
pub fn row(
    propeller: &Propeller,
    source: Source,
    rotor: &Rotor,
    air: &Air,
    references: &[Reference],
) -> Row {
    let (mut ct_abs, mut cp_abs, mut ct_sig, mut cp_sig) = (vec![], vec![], vec![], vec![]);
    let (mut eta_err, mut st_ct, mut st_cp) = (vec![], vec![], vec![]);
    let (mut st_ct_sig, mut st_cp_sig) = (vec![], vec![]);
    let (mut ct_pairs, mut cp_pairs) = (vec![], vec![]);
    let mut points = 0;
    for r in references {
        let computed: Vec<(f64, f64)> = compare::native(rotor, air, r)
            .into_iter()
            .map(|c| c.unwrap_or((f64::NAN, f64::NAN)))
            .collect();
        points += computed.len();
        let (ct, cp) = relative(r, &computed);
        let is_static = r.points.iter().all(|p| p.0 == 0.0);
        if is_static {
            st_ct.push(mean(ct.iter().map(|e| e.abs())));
            st_cp.push(mean(cp.iter().map(|e| e.abs())));
            st_ct_sig.push(mean(ct.iter().copied()));
            st_cp_sig.push(mean(cp.iter().copied()));
            continue;
        }
        for (&(_, ct_m, cp_m), &(ct_c, cp_c)) in r.points.iter().zip(&computed) {
            if ct_c.is_finite() {
                ct_pairs.push((ct_m, ct_c));
                cp_pairs.push((cp_m, cp_c));
            }
        }
        ct_abs.push(mean(ct.iter().map(|e| e.abs())));
        cp_abs.push(mean(cp.iter().map(|e| e.abs())));
        ct_sig.push(mean(ct.iter().copied()));
        cp_sig.push(mean(cp.iter().copied()));
        let measured = peak_eta(r.points.iter().copied());
        // At the measured J, CT's floor applied to the computed CT as to the measured.
        let predicted = peak_eta(
            r.points
                .iter()
                .zip(&computed)
                .map(|(&(j, _, _), &(ct, cp))| (j, ct, cp)),
        );
        eta_err.push(predicted - measured);
    }
    Row {
        propeller: propeller.name.clone(),
        source,
        ct_mean_rel: mean(ct_abs),
        cp_mean_rel: mean(cp_abs),
        ct_bias_rel: mean(ct_sig),
        cp_bias_rel: mean(cp_sig),
        eta_peak_error: mean(eta_err.iter().map(|e| e.abs())),
        eta_peak_bias: mean(eta_err.iter().copied()),
        static_ct_rel: mean(st_ct),
        static_cp_rel: mean(st_cp),
        static_ct_bias_rel: mean(st_ct_sig),
        static_cp_bias_rel: mean(st_cp_sig),
        forward_runs: eta_err.len(),
        points,
        ct_pairs,
        cp_pairs,
    }
}

/// The references (UIUC runs) of one propeller.
pub fn references(propeller: &Propeller) -> Result<Vec<Reference>> {
    let paths: Vec<&Path> = propeller.runs.iter().map(PathBuf::as_path).collect();
    compare::read_uiuc_references(&paths)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tables/propellers")
    }

    #[test]
    fn discovers_the_three_shared_propellers_with_both_geometries() {
        let props = discover(&dir()).unwrap();
        let names: Vec<&str> = props.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["apce_11x7", "apce_9x6", "apcsf_10x4.7"]);
        for p in &props {
            assert!(p.uiuc_geometry.is_some() && p.pe0.is_some(), "{p:?}");
            // 7 forward-flight runs and one static file each.
            assert_eq!(p.runs.len(), 8, "{}", p.name);
        }
        assert_eq!(apc_stem("apcsf_10x4.7").as_deref(), Some("10x47SF"));
        assert!(props[0].parametric_held_out() && !props[2].parametric_held_out());
    }

    /// The APC electric propellers from UIUC's geometry with the Clark Y family along the
    /// blade: within 8 % in CT and CP and 0.03 in peak η of the tunnel (measured 6.6/4.5/
    /// 0.028 and 6.5/4.7/0.028), where one section over the blade was 0.064–0.065 high in
    /// peak η; static thrust and torque within 8 %.
    #[test]
    fn the_family_along_the_blade_meets_the_tunnel_where_one_section_did_not() {
        use tailless_rotor::parametric::section_for_style;
        use tailless_rotor::sections::rotor_for_style;
        let props = discover(&dir()).unwrap();
        for p in props.iter().filter(|p| p.style == "apce") {
            let refs = references(p).unwrap();
            let g = p.geometry(Source::Uiuc).unwrap().unwrap();
            let (family, _) = rotor_for_style(g.clone(), &p.style).unwrap();
            let f = row(p, Source::Uiuc, &family, &Air::SEA_LEVEL, &refs);
            assert!(
                f.ct_mean_rel < 0.08 && f.cp_mean_rel < 0.08 && f.eta_peak_error < 0.03,
                "{f:?}"
            );
            assert!(f.static_ct_rel < 0.08 && f.static_cp_rel < 0.08, "{f:?}");
            let single = Rotor::new(g, section_for_style(&p.style));
            let s = row(p, Source::Uiuc, &single, &Air::SEA_LEVEL, &refs);
            assert!(s.eta_peak_error > 0.06, "{s:?}");
        }
    }

    #[test]
    fn peak_efficiency_is_taken_above_the_thrust_floor() {
        // The last point's η is high only because CT and CP are near zero.
        let pts = [(0.2, 0.10, 0.05), (0.5, 0.06, 0.045), (0.8, 0.01, 0.005)];
        let eta = peak_eta(pts.into_iter());
        assert!((eta - 0.5 * 0.06 / 0.045).abs() < 1e-12, "{eta}");
    }
}
