//! Propeller data as users have it, into the core's [`PropellerMap`]:
//! UIUC propeller-database files, APC `PER3_*.dat` performance files and a plain CSV
//! grid `airspeed_m_s,rpm,thrust_n,torque_nm`. Every format becomes sweeps of
//! (J, CT, CP) at one RPM, then one map on a common J axis (no extrapolation: the axis
//! spans only the J range every sweep covers).

use crate::comments::directives;
use anyhow::{Context, Result, anyhow, bail};
use std::path::Path;
use tailless_core::Real;
use tailless_core::math::Scalar;
use tailless_core::propulsion::{MAP_ADVANCE_RATIOS, MAP_SPEEDS, PropellerMap};

/// (J, CT, CP) measured or computed at one rotational speed.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub rpm: f64,
    pub points: Vec<(f64, f64, f64)>,
}

/// Propeller data before it becomes a map.
#[derive(Debug, Clone)]
pub struct Measured {
    pub diameter_m: f64,
    pub sweeps: Vec<Sweep>,
    /// Rows dropped and why (e.g. APC's `-NaN` rows).
    pub notes: Vec<String>,
}

/// What a map covers, for the user to read.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Coverage {
    pub rpms: Vec<f64>,
    /// Per sweep, the J range of the data.
    pub advance_ratio_ranges: Vec<(f64, f64)>,
    /// The J axis of the map: the range every sweep covers.
    pub advance_ratio_axis: (f64, f64),
    pub notes: Vec<String>,
}

fn bad(path: &Path, line: usize, msg: impl std::fmt::Display) -> anyhow::Error {
    crate::lines::LineError::bad(path, line, msg).into()
}

fn numbers(path: &Path, line: usize, text: &str, n: usize) -> Result<Vec<f64>> {
    let v: Result<Vec<f64>, _> = text
        .split_whitespace()
        .map(|w| w.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or(()))
        .collect();
    let v = v.map_err(|_| {
        bad(
            path,
            line,
            format!("expected {n} numbers, got '{}'", text.trim()),
        )
    })?;
    if v.len() != n {
        return Err(bad(
            path,
            line,
            format!("expected {n} numbers, got {}", v.len()),
        ));
    }
    Ok(v)
}

/// Diameter (m) from a name like `apce_11x7`, `PER3_11x7E` or `10x4.7SF`: the number before `x`.
pub fn diameter_from_name(name: &str) -> Option<f64> {
    let stem = name.rsplit('/').next()?;
    let x = stem.find('x')?;
    let digits: String = stem[..x]
        .chars()
        .rev()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    let inches: f64 = digits.chars().rev().collect::<String>().parse().ok()?;
    Some(inches * 0.0254)
}

/// UIUC files of one propeller: `*_static_*.txt` (`RPM CT CP`) and forward-flight
/// `*_<rpm>.txt` (`J CT CP eta`). Forward-flight files within 3 % in RPM are one sweep;
/// the static data give each sweep its J = 0 point.
pub fn read_uiuc(files: &[&Path]) -> Result<Measured> {
    let texts: Vec<(String, &Path)> = files
        .iter()
        .map(|&p| {
            Ok((
                std::fs::read_to_string(p)
                    .with_context(|| format!("cannot read {}", p.display()))?,
                p,
            ))
        })
        .collect::<Result<_>>()?;
    let refs: Vec<(&str, &Path)> = texts.iter().map(|(t, p)| (t.as_str(), *p)).collect();
    parse_uiuc(&refs)
}

/// [`read_uiuc`] on texts already read, each with the path that names it.
pub fn parse_uiuc(files: &[(&str, &Path)]) -> Result<Measured> {
    let mut statics: Vec<(f64, f64, f64)> = vec![];
    let mut flights: Vec<Sweep> = vec![];
    let mut diameter = None;
    for &(text, path) in files {
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        diameter = diameter.or_else(|| diameter_from_name(&name));
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or_else(|| bad(path, 1, "empty file"))?;
        let cols: Vec<&str> = header.split_whitespace().collect();
        if cols == ["RPM", "CT", "CP"] {
            for (i, l) in lines {
                let v = numbers(path, i + 1, l, 3)?;
                statics.push((v[0], v[1], v[2]));
            }
        } else if cols == ["J", "CT", "CP", "eta"] {
            let rpm: f64 = name
                .rsplit('_')
                .next()
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| bad(path, 1, "a forward-flight file's name must end in _<rpm>"))?;
            let mut points = vec![];
            for (i, l) in lines {
                let v = numbers(path, i + 1, l, 4)?;
                points.push((v[0], v[1], v[2]));
            }
            flights.push(Sweep { rpm, points });
        } else if cols.first() == Some(&"r/R") {
            continue; // a geometry file: not performance data
        } else {
            bail!(
                "{}:1: not a UIUC performance file (header '{}')",
                path.display(),
                header.trim()
            );
        }
    }
    let diameter_m =
        diameter.ok_or_else(|| anyhow!("cannot tell the diameter from the file names; give it"))?;
    statics.sort_by(|a, b| a.0.total_cmp(&b.0));
    flights.sort_by(|a, b| a.rpm.total_cmp(&b.rpm));
    let mut merged: Vec<Sweep> = vec![];
    for f in flights {
        match merged.last_mut() {
            Some(last) if (f.rpm - last.rpm).abs() <= 0.03 * last.rpm => {
                let n = last.points.len() as f64;
                let m = f.points.len() as f64;
                last.rpm = (last.rpm * n + f.rpm * m) / (n + m);
                last.points.extend(f.points);
            }
            _ => merged.push(f),
        }
    }
    let mut notes = vec![];
    for s in &mut merged {
        match interp(&statics, s.rpm) {
            Some((ct, cp)) => s.points.push((0.0, ct, cp)),
            None => notes.push(format!(
                "no static data at {:.0} RPM: that sweep starts at its first measured J",
                s.rpm
            )),
        }
    }
    if merged.is_empty() {
        bail!("no forward-flight files among the UIUC files given");
    }
    Ok(Measured {
        diameter_m,
        sweeps: merged,
        notes,
    })
}

/// An APC `PER3_*.dat` file: one block per RPM (`PROP RPM = n`), rows of
/// `V(mph) J Pe Ct Cp PWR Torque Thrust`. J is recomputed from V (printed with more
/// digits than J); rows with APC's `-NaN` are dropped and counted.
pub fn read_apc_per3(path: &Path) -> Result<Measured> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    parse_apc_per3(&text, path)
}

/// [`read_apc_per3`] on text already read; `path` names it in errors.
pub fn parse_apc_per3(text: &str, path: &Path) -> Result<Measured> {
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let diameter_m = text
        .split_whitespace()
        .next()
        .and_then(diameter_from_name)
        .or_else(|| diameter_from_name(&name))
        .ok_or_else(|| {
            bad(
                path,
                1,
                "cannot tell the diameter from the header or the file name",
            )
        })?;
    let mut sweeps: Vec<Sweep> = vec![];
    let mut nan_rows = 0;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("PROP RPM =") {
            let rpm: f64 = rest
                .trim()
                .parse()
                .map_err(|_| bad(path, i + 1, format!("bad RPM '{}'", rest.trim())))?;
            sweeps.push(Sweep {
                rpm,
                points: vec![],
            });
            continue;
        }
        let Some(sweep) = sweeps.last_mut() else {
            continue;
        };
        if t.is_empty() || !t.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '.') {
            continue;
        }
        if t.contains("NaN") {
            nan_rows += 1;
            continue;
        }
        let v = numbers(path, i + 1, t, 8)?;
        let n = sweep.rpm / 60.0;
        let j = v[0] * 0.447_04 / (n * diameter_m);
        sweep.points.push((j, v[3], v[4]));
    }
    if sweeps.is_empty() {
        bail!(
            "{}: no 'PROP RPM =' blocks: not an APC PER3 file",
            path.display()
        );
    }
    let notes = if nan_rows > 0 {
        vec![format!("{nan_rows} rows with -NaN dropped")]
    } else {
        vec![]
    };
    Ok(Measured {
        diameter_m,
        sweeps,
        notes,
    })
}

/// A CSV grid `airspeed_m_s,rpm,thrust_n,torque_nm` (any order, `#` comments) measured
/// at `density_kg_m3`, for a propeller of `diameter_m`. Either may be left to the file's
/// own `# diameter_m = …` / `# density_kg_m3 = …` comment lines (`tailless prop map`
/// writes them); a value given here wins.
pub fn read_csv_grid(
    path: &Path,
    diameter_m: Option<f64>,
    density_kg_m3: Option<f64>,
) -> Result<Measured> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    parse_csv_grid(&text, path, diameter_m, density_kg_m3)
}

/// The first `# key = value` comment line's value that is a number.
fn comment_value(text: &str, key: &str) -> Option<f64> {
    directives(text, key).find_map(|(_, v)| v.parse().ok())
}

/// [`read_csv_grid`] on text already read; `path` names it in errors.
pub fn parse_csv_grid(
    text: &str,
    path: &Path,
    diameter_m: Option<f64>,
    density_kg_m3: Option<f64>,
) -> Result<Measured> {
    if let Some((line, key, near)) =
        crate::comments::misspelt(text, &["diameter_m", "density_kg_m3"])
    {
        bail!(
            "{}, line {line}: unknown directive `# {key} = …` (did you mean `# {near} = …`?)",
            path.display()
        );
    }
    let diameter_m = diameter_m
        .or_else(|| comment_value(text, "diameter_m"))
        .ok_or_else(|| {
            anyhow!(
                "{}: no diameter: give propeller.diameter_m or a '# diameter_m = …' line",
                path.display()
            )
        })?;
    let density_kg_m3 = density_kg_m3
        .or_else(|| comment_value(text, "density_kg_m3"))
        .unwrap_or(1.225);
    if !(diameter_m > 0.0 && diameter_m < 10.0 && density_kg_m3 > 0.0 && density_kg_m3 < 2.0) {
        bail!(
            "{}: diameter_m {diameter_m} must be in (0, 10) and density_kg_m3 {density_kg_m3} in (0, 2)",
            path.display()
        );
    }
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (hl, header) = lines.next().ok_or_else(|| bad(path, 1, "no header"))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |c: &str| {
        names.iter().position(|n| *n == c).ok_or_else(|| {
            bad(
                path,
                hl + 1,
                format!("missing column '{c}' (header needs airspeed_m_s,rpm,thrust_n,torque_nm)"),
            )
        })
    };
    let idx = [
        col("airspeed_m_s")?,
        col("rpm")?,
        col("thrust_n")?,
        col("torque_nm")?,
    ];
    let mut sweeps: Vec<Sweep> = vec![];
    for (i, l) in lines {
        let f: Vec<&str> = l.split(',').map(str::trim).collect();
        let mut v = [0.0; 4];
        for (k, &c) in idx.iter().enumerate() {
            v[k] = f
                .get(c)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(path, i + 1, format!("field {} is not a number", c + 1)))?;
        }
        let [vel, rpm, thrust, torque] = v;
        if rpm <= 0.0 || vel < 0.0 {
            return Err(bad(
                path,
                i + 1,
                "rpm must be positive and airspeed_m_s not negative",
            ));
        }
        let n = rpm / 60.0;
        let ct = thrust / (density_kg_m3 * n * n * diameter_m.powi(4));
        let cp = 2.0 * std::f64::consts::PI * torque / (density_kg_m3 * n * n * diameter_m.powi(5));
        let j = vel / (n * diameter_m);
        match sweeps.iter_mut().find(|s| (s.rpm - rpm).abs() < 1e-9) {
            Some(s) => s.points.push((j, ct, cp)),
            None => sweeps.push(Sweep {
                rpm,
                points: vec![(j, ct, cp)],
            }),
        }
    }
    if sweeps.is_empty() {
        bail!("{}: no data rows", path.display());
    }
    Ok(Measured {
        diameter_m,
        sweeps,
        notes: vec![],
    })
}

/// Both values of (x, a, b) rows (sorted by x) at `x`, linearly; None outside the rows.
fn interp(points: &[(f64, f64, f64)], j: f64) -> Option<(f64, f64)> {
    let i = points.windows(2).position(|w| w[0].0 <= j && j <= w[1].0)?;
    let (a, b) = (points[i], points[i + 1]);
    let t = if b.0 > a.0 {
        (j - a.0) / (b.0 - a.0)
    } else {
        0.0
    };
    Some((a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2)))
}

impl Measured {
    /// The data at another diameter (m), same coefficients: geometric similarity.
    pub fn at_diameter(mut self, diameter_m: f64) -> Self {
        self.notes.push(format!(
            "coefficients of a {:.1} in propeller applied at {:.1} in (geometric similarity)",
            self.diameter_m / 0.0254,
            diameter_m / 0.0254
        ));
        self.diameter_m = diameter_m;
        self
    }

    /// Keeps the sweeps between two speeds (RPM).
    pub fn rpm_between(mut self, lo: f64, hi: f64) -> Self {
        self.sweeps.retain(|s| s.rpm >= lo && s.rpm <= hi);
        self
    }

    /// Resamples onto a common J axis and builds the core map.
    pub fn to_map(&self) -> Result<(PropellerMap, Coverage)> {
        let mut sweeps: Vec<Sweep> = self.sweeps.clone();
        for s in &mut sweeps {
            s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
            s.points.dedup_by(|b, a| (a.0 - b.0).abs() < 1e-9);
            if s.points.len() < 2 {
                bail!("the sweep at {:.0} RPM has fewer than 2 points", s.rpm);
            }
        }
        sweeps.sort_by(|a, b| a.rpm.total_cmp(&b.rpm));
        if sweeps.len() > MAP_SPEEDS {
            let n = sweeps.len();
            sweeps = (0..MAP_SPEEDS)
                .map(|k| sweeps[k * (n - 1) / (MAP_SPEEDS - 1)].clone())
                .collect();
        }
        if sweeps.len() < 2 {
            bail!(
                "a map needs sweeps at 2 or more speeds, got {}",
                sweeps.len()
            );
        }
        let ranges: Vec<(f64, f64)> = sweeps
            .iter()
            .map(|s| (s.points[0].0, s.points[s.points.len() - 1].0))
            .collect();
        let j_lo = ranges.iter().map(|r| r.0).fold(f64::NEG_INFINITY, f64::max);
        let j_hi = ranges.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
        if j_hi <= j_lo {
            bail!("the sweeps share no advance-ratio range (common [{j_lo:.3}, {j_hi:.3}])");
        }
        let nj =
            (((j_hi - j_lo) / 0.025).ceil().min(1e6) as usize + 1).clamp(2, MAP_ADVANCE_RATIOS);
        let js: Vec<f64> = (0..nj)
            .map(|k| j_lo + (j_hi - j_lo) * k as f64 / (nj - 1) as f64)
            .collect();
        let (mut ct, mut cp) = (vec![], vec![]);
        for &j in &js {
            for s in &sweeps {
                let (t, p) = interp(&s.points, j.clamp(j_lo, j_hi))
                    .ok_or_else(|| anyhow!("J {j} outside the sweep at {} RPM", s.rpm))?;
                ct.push(Real::of(t));
                cp.push(Real::of(p));
            }
        }
        let j_axis: Vec<Real> = js.iter().map(|&j| Real::of(j)).collect();
        let rpm_axis: Vec<Real> = sweeps.iter().map(|s| Real::of(s.rpm)).collect();
        let map = PropellerMap::new(Real::of(self.diameter_m), &j_axis, &rpm_axis, &ct, &cp)
            .map_err(|e| anyhow!("propeller map: {e}"))?;
        let coverage = Coverage {
            rpms: sweeps.iter().map(|s| s.rpm).collect(),
            advance_ratio_ranges: ranges,
            advance_ratio_axis: (j_lo, j_hi),
            notes: self.notes.clone(),
        };
        Ok((map, coverage))
    }
}

/// The advance-ratio stub a static (bench) map carries: its coefficients are held
/// from J 0 to this, so it serves a static drive and refuses flight (at 5000 RPM on a
/// 16 in propeller, J 0.01 is 0.34 m/s).
pub const STATIC_J_STUB: f64 = 0.01;

/// Thrust-stand runs of one propeller (any motors) into a static map: each running
/// row's `CT = T/(ρn²D⁴)` and `CP = 2πQ/(ρn²D⁵)`, pooled over the files, each fitted as a
/// parabola in RPM (the blade's Reynolds-number effect), sampled at 16 speeds over the
/// rows' range; J only from 0 to [`STATIC_J_STUB`] (a static stand says nothing of
/// flight). Rows without torque cannot give CP: an error.
pub fn from_bench(
    files: &[(&str, &Path)],
    diameter_m: f64,
    density_kg_m3: f64,
) -> Result<Measured> {
    if !(diameter_m > 0.01 && diameter_m < 5.0) {
        bail!("propeller.diameter_m = {diameter_m}: a bench map needs it, 0.01..5 m");
    }
    if !(density_kg_m3 > 0.1 && density_kg_m3 < 2.0) {
        bail!("propeller.density_kg_m3 = {density_kg_m3}: 0.1..2 kg/m³");
    }
    let mut ct = vec![];
    let mut cp = vec![];
    let mut notes = vec![];
    for (text, path) in files {
        let log = crate::bench::BenchLog::parse(text, path)?;
        let c = log.counts;
        notes.push(format!(
            "{}: {} steps ({} idle rows dropped, {} negative readings read as 0, {} repeated steps merged)",
            path.display(),
            log.rows.len(),
            c.idle_rows,
            c.negative_zeroed,
            c.repeated_merged
        ));
        for r in &log.rows {
            let Some(q) = r.torque_nm else {
                bail!(
                    "{}: no torque column: a bench map needs torque for CP",
                    path.display()
                );
            };
            let n = r.rpm / 60.0;
            let k = density_kg_m3 * n * n * diameter_m.powi(4);
            ct.push((r.rpm / 1000.0, r.thrust_n / k));
            cp.push((
                r.rpm / 1000.0,
                2.0 * std::f64::consts::PI * q / (k * diameter_m),
            ));
        }
    }
    let fit = |pts: &[(f64, f64)], what: &str| {
        tailless_lsq::quadratic(pts)
            .ok_or_else(|| anyhow!("bench map: the {what} fit needs 3 or more distinct speeds"))
    };
    let (a, b) = (fit(&ct, "CT")?, fit(&cp, "CP")?);
    let (lo, hi) = ct.iter().fold((f64::INFINITY, 0.0f64), |(l, h), p| {
        (l.min(p.0), h.max(p.0))
    });
    let at = |c: [f64; 3], x: f64| c[0] + c[1] * x + c[2] * x * x;
    let sweeps = (0..16)
        .map(|k| {
            let x = lo + (hi - lo) * k as f64 / 15.0;
            let (t, p) = (at(a, x), at(b, x));
            Sweep {
                rpm: 1000.0 * x,
                points: vec![(0.0, t, p), (STATIC_J_STUB, t, p)],
            }
        })
        .collect();
    notes.push(format!(
        "static map from {} bench steps: CT = {:.5} {:+.5}·k {:+.6}·k², CP = {:.5} {:+.5}·k {:+.6}·k² (k = RPM/1000), J 0..{STATIC_J_STUB} only",
        ct.len(),
        a[0],
        a[1],
        a[2],
        b[0],
        b[1],
        b[2]
    ));
    Ok(Measured {
        diameter_m,
        sweeps,
        notes,
    })
}

#[cfg(test)]
mod bench_tests {
    use super::*;

    /// The 16×5.4 on six motors: the pooled fit reproduces a row worked by hand (the
    /// NeuMotor's top step: 3.947 kgf, 0.773 N·m at 7589 RPM → CT 0.0724, CP 0.0224 at
    /// 1.225 kg/m³), and the map refuses flight beyond its J stub.
    #[test]
    fn a_static_map_from_six_bench_runs() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../host-cli/tests/fixtures/bench/tyto_16x5.4");
        let mut paths: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        paths.sort();
        let texts: Vec<String> = paths
            .iter()
            .map(|p| std::fs::read_to_string(p).unwrap())
            .collect();
        let files: Vec<(&str, &Path)> = texts
            .iter()
            .map(String::as_str)
            .zip(paths.iter().map(|p| p.as_path()))
            .collect();
        let m = from_bench(&files, 0.4064, 1.225).unwrap();
        let (n, d) = (7589.0 / 60.0, 0.4064f64);
        let k = 1.225 * n * n * d.powi(4);
        let (ct, cp) = (
            3.947 * 9.806_65 / k,
            2.0 * std::f64::consts::PI * 0.773 / (k * d),
        );
        assert!(
            (ct - 0.0724).abs() < 5e-4 && (cp - 0.02235).abs() < 5e-4,
            "{ct} {cp}"
        );
        let (map, cov) = m.to_map().unwrap();
        assert_eq!(cov.advance_ratio_axis, (0.0, STATIC_J_STUB));
        let p = map.point(0.0, 7589.0, 1.225).unwrap();
        assert!(
            (Scalar::to_f64(p.thrust_n) / (3.947 * 9.806_65) - 1.0).abs() < 0.04,
            "{p:?}"
        );
        assert!(map.point(5.0, 5000.0, 1.225).is_err());
        assert!(from_bench(&files, 0.4064, 0.0).is_err());
    }
}
