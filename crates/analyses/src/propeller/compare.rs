//! The solver against data: UIUC wind-tunnel files and APC's computed PER3 tables, as
//! mean and max relative CT and CP error per file (or PER3 block) and RPM.

use tailless_rotor::bemt::Rotor;

use anyhow::{Context, Result, anyhow, bail};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;
use tailless_design::blade::Air;
use tailless_formats::propmap;

/// Measured points below this CT are left out of the relative CT and CP errors: near the
/// windmilling J a relative error divides by nearly zero and says nothing, and past it
/// the propeller is no longer one a map is read for.
pub const CT_FLOOR: f64 = 0.02;

/// (J, CT, CP) points at one RPM from one source, and what they are.
#[derive(Debug, Clone)]
pub struct Reference {
    pub source: String,
    pub rpm: f64,
    /// (J, CT, CP); for static data every point has J = 0 and its own RPM in `rpms`.
    pub points: Vec<(f64, f64, f64)>,
    /// Per point, the RPM it was measured at (static files vary RPM, not J).
    pub rpms: Vec<f64>,
}

/// How far the solver is from one reference.
#[derive(Debug, Clone, Serialize)]
pub struct Errors {
    pub source: String,
    pub rpm: f64,
    /// Points compared, and points the solver skipped (not converged).
    pub points: usize,
    pub skipped: usize,
    pub j_min: f64,
    pub j_max: f64,
    /// Points whose measured CT is below [`CT_FLOOR`], left out of the CT errors.
    pub ct_points_left_out: usize,
    pub ct_mean_rel: f64,
    pub ct_max_rel: f64,
    pub cp_mean_rel: f64,
    pub cp_max_rel: f64,
    /// Mean |ΔCT| over every point, the near-windmill ones too.
    pub ct_mean_abs: f64,
}

/// A UIUC performance file as one reference: forward flight (`J CT CP eta`, the RPM from
/// the name) or static (`RPM CT CP`).
pub fn parse_uiuc_reference(text: &str, name: &str) -> Result<Reference> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| anyhow!("{name}: empty file"))?
        .split_whitespace()
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .enumerate()
        .map(|(i, l)| {
            l.split_whitespace()
                .map(|w| w.parse::<f64>().ok().filter(|v| v.is_finite()))
                .collect::<Option<Vec<f64>>>()
                .filter(|v| v.len() == header.len())
                .ok_or_else(|| anyhow!("{name}:{}: expected {} numbers", i + 2, header.len()))
        })
        .collect::<Result<_>>()?;
    match header.as_slice() {
        ["RPM", "CT", "CP"] => Ok(Reference {
            source: name.to_string(),
            rpm: rows.iter().map(|r| r[0]).sum::<f64>() / rows.len().max(1) as f64,
            points: rows.iter().map(|r| (0.0, r[1], r[2])).collect(),
            rpms: rows.iter().map(|r| r[0]).collect(),
        }),
        ["J", "CT", "CP", "eta"] => {
            let rpm: f64 = name
                .trim_end_matches(".txt")
                .rsplit('_')
                .next()
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| anyhow!("{name}: a forward-flight file's name ends in _<rpm>"))?;
            Ok(Reference {
                source: name.to_string(),
                rpm,
                points: rows.iter().map(|r| (r[0], r[1], r[2])).collect(),
                rpms: vec![rpm; rows.len()],
            })
        }
        other => bail!("{name}: not a UIUC performance file (header {other:?})"),
    }
}

/// UIUC performance files (geometry files among them are skipped).
pub fn read_uiuc_references(paths: &[&Path]) -> Result<Vec<Reference>> {
    let mut out = vec![];
    for p in paths {
        let text =
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
        if text.trim_start().starts_with("r/R") {
            continue;
        }
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        out.push(parse_uiuc_reference(&text, &name)?);
    }
    Ok(out)
}

/// An APC PER3 file as one reference per RPM block, between `rpm_min` and `rpm_max`.
pub fn per3_references(path: &Path, rpm_min: f64, rpm_max: f64) -> Result<Vec<Reference>> {
    let m = propmap::read_apc_per3(path)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(m.sweeps
        .into_iter()
        .filter(|s| s.rpm >= rpm_min && s.rpm <= rpm_max)
        .map(|s| Reference {
            source: name.clone(),
            rpm: s.rpm,
            rpms: vec![s.rpm; s.points.len()],
            points: s.points,
        })
        .collect())
}

/// The (airspeed m/s, RPM) of each reference point, for a propeller of `diameter_m`.
pub fn operating_points(reference: &Reference, diameter_m: f64) -> Vec<(f64, f64)> {
    reference
        .points
        .iter()
        .zip(&reference.rpms)
        .map(|(&(j, _, _), &rpm)| (j * rpm / 60.0 * diameter_m, rpm))
        .collect()
}

/// The native solver's (CT, CP) at every reference point, in parallel.
pub fn native(rotor: &Rotor, air: &Air, reference: &Reference) -> Vec<Option<(f64, f64)>> {
    operating_points(reference, rotor.geometry.diameter_m())
        .par_iter()
        .map(|&(v, rpm)| {
            let p = rotor.point(v, rpm, air);
            Some((p.ct, p.cp))
        })
        .collect()
}

/// Errors of `computed` (CT, CP per reference point; None where the solver skipped it).
pub fn errors(reference: &Reference, computed: &[Option<(f64, f64)>]) -> Errors {
    let (mut ct_rel, mut cp_rel, mut ct_abs) = (vec![], vec![], vec![]);
    let pairs = reference
        .points
        .iter()
        .zip(computed)
        .filter_map(|(m, c)| c.map(|c| (m, c)));
    for (&(_, ct, cp), (ct_c, cp_c)) in pairs {
        ct_abs.push((ct_c - ct).abs());
        if ct >= CT_FLOOR {
            ct_rel.push(((ct_c - ct) / ct).abs());
            if cp > 0.0 {
                cp_rel.push(((cp_c - cp) / cp).abs());
            }
        }
    }
    let mean = |v: &[f64]| {
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
    let compared = ct_abs.len();
    let js = reference.points.iter().map(|p| p.0);
    Errors {
        source: reference.source.clone(),
        rpm: reference.rpm,
        points: compared,
        skipped: reference.points.len() - compared,
        j_min: js.clone().fold(f64::INFINITY, f64::min),
        j_max: js.fold(f64::NEG_INFINITY, f64::max),
        ct_points_left_out: compared - ct_rel.len(),
        ct_mean_rel: mean(&ct_rel),
        ct_max_rel: max(&ct_rel),
        cp_mean_rel: mean(&cp_rel),
        cp_max_rel: max(&cp_rel),
        ct_mean_abs: mean(&ct_abs),
    }
}

/// (CT, CP) of APC's PER3 blocks at (J, RPM): linear in J within the two blocks that
/// bracket the RPM, then linear in RPM; None outside them.
pub fn per3_at(blocks: &[Reference], j: f64, rpm: f64) -> Option<(f64, f64)> {
    let at = |b: &Reference| {
        let i = b
            .points
            .windows(2)
            .position(|w| w[0].0 <= j && j <= w[1].0)?;
        let (p, q) = (b.points[i], b.points[i + 1]);
        let t = if q.0 > p.0 {
            (j - p.0) / (q.0 - p.0)
        } else {
            0.0
        };
        Some((p.1 + t * (q.1 - p.1), p.2 + t * (q.2 - p.2)))
    };
    let lo = blocks
        .iter()
        .filter(|b| b.rpm <= rpm)
        .max_by(|a, b| a.rpm.total_cmp(&b.rpm))?;
    let hi = blocks
        .iter()
        .filter(|b| b.rpm >= rpm)
        .min_by(|a, b| a.rpm.total_cmp(&b.rpm))?;
    let (a, b) = (at(lo)?, at(hi)?);
    let t = if hi.rpm > lo.rpm {
        (rpm - lo.rpm) / (hi.rpm - lo.rpm)
    } else {
        0.0
    };
    Some((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per3_interpolates_between_blocks_and_refuses_outside() {
        let block = |rpm: f64, ct: f64| Reference {
            source: "x".into(),
            rpm,
            points: vec![(0.0, ct, 0.05), (0.5, ct - 0.05, 0.04)],
            rpms: vec![rpm; 2],
        };
        let blocks = [block(4000.0, 0.10), block(6000.0, 0.12)];
        let (ct, cp) = per3_at(&blocks, 0.25, 5000.0).unwrap();
        assert!((ct - 0.085).abs() < 1e-12 && (cp - 0.045).abs() < 1e-12);
        assert_eq!(per3_at(&blocks, 0.6, 5000.0), None);
        assert_eq!(per3_at(&blocks, 0.2, 7000.0), None);
    }

    #[test]
    fn errors_leave_out_near_windmill_points_and_skipped_ones() {
        let r = Reference {
            source: "x".into(),
            rpm: 5000.0,
            points: vec![(0.1, 0.10, 0.05), (0.5, 0.05, 0.04), (0.8, 0.01, 0.02)],
            rpms: vec![5000.0; 3],
        };
        let e = errors(&r, &[Some((0.11, 0.05)), None, Some((0.0, 0.03))]);
        assert_eq!((e.points, e.skipped, e.ct_points_left_out), (2, 1, 1));
        assert!((e.ct_mean_rel - 0.1).abs() < 1e-12);
        // The near-windmill point's CP (0.03 against 0.02) is left out with its CT.
        assert_eq!(e.cp_max_rel, 0.0);
    }
}
