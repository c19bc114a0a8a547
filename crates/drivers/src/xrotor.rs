//! Driving the real XROTOR (Drela & Youngren) when an executable is on PATH or given:
//! one session per map (load the deck once, then `velo`/`rpm`/`writ` per point in
//! OPER), a timeout on the whole session, and the deck, the stdin script, stdout and
//! every point's `WRIT` file kept in a work directory for inspection.
//!
//! XROTOR normalises by flight speed, so V = 0 cannot be solved: static points are run
//! at [`STATIC_AIRSPEED_M_S`]. A point that does not converge (a `NOT CONVERGED` banner,
//! `NaN` fields, or no file) is retried once in a second session, approached from the
//! other end of its speed sweep; if it fails again it is skipped and reported.
//!
//! Each script starts by switching plotting off (stock XROTOR opens a plot window at
//! every `rpm` and aborts without a display); each session's point files are removed
//! before it runs (an old one would be read back as the answer, and XROTOR's `File exists`
//! prompt would eat the next script line); every answer is checked against the speed and
//! RPM asked; and a session that exits non-zero is reported with what XROTOR printed last.

use super::Program;
use anyhow::{Context, Result, anyhow, bail};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;
use tailless_design::blade::geometry::Geometry;
use tailless_design::blade::section::SectionModel;
use tailless_design::blade::{Air, Performance};

/// The airspeed (m/s) XROTOR is given for a static point.
pub const STATIC_AIRSPEED_M_S: f64 = 0.01;

/// An `xrotor` executable and how long one session may take.
#[derive(Debug, Clone)]
pub struct Xrotor {
    pub program: Program,
}

/// The outcome of a batch of points.
#[derive(Debug, Clone)]
pub struct Run {
    /// Per requested point, in order: the result, or None when it was skipped.
    pub results: Vec<Option<Performance>>,
    /// (airspeed m/s, RPM, why) of every skipped point.
    pub skipped: Vec<(f64, f64, String)>,
    /// Points that converged only on the retry.
    pub retried: usize,
    pub work_dir: PathBuf,
}

impl Xrotor {
    /// The `xrotor` given, else the one on PATH, else None (the native solver stands in).
    pub fn find(configured: Option<PathBuf>, timeout: Duration) -> Option<Self> {
        let executable = configured.or_else(|| super::on_path("xrotor"))?;
        Some(Xrotor {
            program: Program {
                name: "XROTOR",
                executable,
                wrapper: vec![],
                timeout,
            },
        })
    }
}

/// The XROTOR 7.x deck for a blade, one aero section, in `air`, with the design point
/// (airspeed m/s, advance ratio V/(ΩR)) XROTOR wants for its normalisation.
pub fn deck(g: &Geometry, s: &SectionModel, air: &Air, design: (f64, f64)) -> String {
    let mut d = String::new();
    let e = |v: f64| {
        format!("{v:>12.5E}")
            .replace("E", "E+")
            .replace("E+-", "E-")
    };
    let _ = writeln!(d, "XROTOR VERSION:  7.55");
    let _ = writeln!(d, "{}", g.name);
    let _ = writeln!(d, "!         Rho          Vso          Rmu           Alt");
    let _ = writeln!(
        d,
        "  {:.5}  {:.3}  {}  999.00",
        air.density_kg_m3,
        air.speed_of_sound_m_s,
        e(air.viscosity_pa_s)
    );
    let _ = writeln!(d, "!         Rad          Vel          Adv         Rake");
    let _ = writeln!(
        d,
        "  {:.5}  {:.4}  {:.5}  0.00000E+00",
        g.radius_m, design.0, design.1
    );
    let _ = writeln!(d, "!         XI0          XIW");
    let _ = writeln!(d, "  {:.5}  0.00000", g.hub_radius_m / g.radius_m);
    let _ = writeln!(d, "!  Naero\n     1\n!   Xisection\n  0.00000E+00");
    let _ = writeln!(d, "!       A0deg        dCLdA        CLmax         CLmin");
    let _ = writeln!(
        d,
        "  {:.4}  {:.4}  {:.4}  {:.5}",
        s.alpha_zero_lift_rad().to_degrees(),
        s.cl_alpha_per_rad,
        s.cl_max,
        s.cl_min
    );
    let _ = writeln!(d, "!  dCLdAstall     dCLstall      Cmconst         Mcrit");
    let _ = writeln!(
        d,
        "  {:.5}  {:.5}  {:.5}  {:.5}",
        s.cl_alpha_stall_per_rad, s.dcl_stall, s.cm, s.mach_crit
    );
    let _ = writeln!(d, "!       CDmin      CLCDmin     dCDdCL^2");
    let _ = writeln!(d, "  {}  {:.5}  {}", e(s.cd_min), s.cl_cd_min, e(s.cd2));
    let _ = writeln!(d, "!       REref        REexp");
    let _ = writeln!(d, "  {}  {:.5}", e(s.re_ref), s.re_exp);
    let _ = writeln!(d, "!LVDuct  LDuct   LWind\n  T       F       F");
    let _ = writeln!(d, "!   II Nblds");
    let _ = writeln!(d, "  {:>4}  {:>4}", g.stations.len(), g.blades);
    let _ = writeln!(d, "!         r/R          C/R     Beta0deg        Ubody");
    for &(x, c, b) in &g.stations {
        let _ = writeln!(d, "  {x:.5}  {c:.5}  {:.4}  0.00000", b.to_degrees());
    }
    d
}

/// The next line's first `n` numbers (Fortran `D` exponents accepted).
fn numbers<'a>(
    lines: &mut impl Iterator<Item = &'a str>,
    n: usize,
    what: &str,
    name: &str,
) -> Result<Vec<f64>> {
    let l = lines
        .next()
        .ok_or_else(|| anyhow!("{name}: ends before {what}"))?;
    let v: Vec<f64> = l
        .split_whitespace()
        .take(n)
        .map(|w| w.replace(['D', 'd'], "E").parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow!("{name}: {what}: expected {n} numbers, got '{l}'"))?;
    if v.len() < n {
        bail!("{name}: {what}: expected {n} numbers, got '{l}'");
    }
    Ok(v)
}

/// Reads an XROTOR deck back: geometry, the first aero section and the deck's air.
pub fn parse_deck(text: &str, name: &str) -> Result<(Geometry, SectionModel, Air)> {
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('!'));
    let banner = lines.next().unwrap_or_default();
    if !banner.to_ascii_uppercase().starts_with("XROTOR") {
        bail!("{name}: not an XROTOR deck (first line '{banner}')");
    }
    let title = lines.next().unwrap_or_default().to_string();
    let mut nums = |n: usize, what: &str| numbers(&mut lines, n, what, name);
    let air_v = nums(3, "Rho Vso Rmu")?;
    let rad = nums(1, "Rad Vel Adv")?[0];
    let xi0 = nums(1, "XI0 XIW")?[0];
    let naero = nums(1, "Naero")?[0];
    if naero < 1.0 {
        bail!("{name}: Naero {naero} must be ≥ 1");
    }
    let mut section = None;
    for _ in 0..(naero as usize).min(64) {
        let _xi = nums(1, "Xisection")?;
        let a = nums(4, "A0deg dCLdA CLmax CLmin")?;
        let b = nums(4, "dCLdAstall dCLstall Cmconst Mcrit")?;
        let c = nums(3, "CDmin CLCDmin dCDdCL^2")?;
        let r = nums(2, "REref REexp")?;
        section.get_or_insert(SectionModel {
            cl0: -a[0].to_radians() * a[1],
            cl_alpha_per_rad: a[1],
            cl_max: a[2],
            cl_min: a[3],
            cl_alpha_stall_per_rad: b[0],
            dcl_stall: b[1],
            cm: b[2],
            mach_crit: b[3],
            cd_min: c[0],
            cl_cd_min: c[1],
            cd2: c[2],
            re_ref: r[0],
            re_exp: r[1],
        });
    }
    let _flags = nums(0, "LVDuct LDuct LWind")?;
    let counts = nums(2, "II Nblds")?;
    let (ii, blades) = (counts[0], counts[1]);
    if !(2.0..=200.0).contains(&ii) || blades.fract() != 0.0 || blades < 1.0 {
        bail!("{name}: II {ii} / Nblds {blades} out of range");
    }
    let mut stations = vec![];
    for _ in 0..ii as usize {
        let v = nums(3, "r/R C/R Beta0deg")?;
        stations.push((v[0], v[1], v[2].to_radians()));
    }
    let geometry = Geometry {
        name: title,
        radius_m: rad,
        hub_radius_m: xi0 * rad,
        blades: blades as u32,
        stations,
        mass_kg: None,
        thickness: vec![],
    }
    .validated()?;
    let air = Air {
        density_kg_m3: air_v[0],
        speed_of_sound_m_s: air_v[1],
        viscosity_pa_s: air_v[2],
    };
    Ok((
        geometry,
        section.ok_or_else(|| anyhow!("{name}: no aero section"))?,
        air,
    ))
}

/// One `WRIT` file: None when XROTOR says it did not converge (or prints NaN).
pub fn parse_operating_point(text: &str, diameter_m: f64) -> Result<Option<Performance>> {
    if text.contains("NOT CONVERGED") {
        return Ok(None);
    }
    let field = |key: &str| -> Option<f64> {
        let at = text.find(key)? + key.len();
        let rest = text[at..].trim_start_matches([' ', ':']);
        rest.split_whitespace().next()?.parse::<f64>().ok()
    };
    let get = |key: &str| field(key).ok_or_else(|| anyhow!("XROTOR output: no '{key}' value"));
    let (ct, cp, j) = (get("Ct:")?, get("Cp:")?, get("J:")?);
    let rho = get("rho(kg/m3) :")?;
    let rpm = get("rpm        :")?;
    let v = get("speed(m/s) :")?;
    if [ct, cp, j, rho, rpm, v].iter().any(|x| !x.is_finite()) {
        return Ok(None);
    }
    let n = rpm / 60.0;
    // Thrust and power from the 4–5-digit coefficients, not the 3-figure dimensional lines.
    let thrust = ct * rho * n * n * diameter_m.powi(4);
    let power = cp * rho * n.powi(3) * diameter_m.powi(5);
    let omega = rpm * std::f64::consts::PI / 30.0;
    Ok(Some(Performance {
        airspeed_m_s: v,
        rpm,
        thrust_n: thrust,
        torque_nm: power / omega,
        power_w: power,
        efficiency: if ct > 0.0 && cp > 0.0 {
            j * ct / cp
        } else {
            0.0
        },
        ct,
        cp,
        j,
        stalled_elements: text.lines().filter(|l| l.contains(" s ")).count(),
        unsolved_elements: 0,
    }))
}

/// Whether a `WRIT` file answers the point asked: XROTOR prints the speed to 3 decimals
/// and the RPM to 3, so anything further off is another point's answer (a stale file).
fn answers(p: &Performance, airspeed_m_s: f64, rpm: f64) -> bool {
    (p.airspeed_m_s - airspeed_m_s).abs() <= 6e-4 + 1e-4 * airspeed_m_s
        && (p.rpm - rpm).abs() <= 6e-4 + 1e-5 * rpm
}

/// One point's outcome in one session.
type Outcome = std::result::Result<Performance, String>;

impl Xrotor {
    /// Runs `points` (airspeed m/s, RPM) in one session (plus one retry session for the
    /// points that fail), keeping every file in `work_dir`.
    pub fn run(
        &self,
        g: &Geometry,
        s: &SectionModel,
        air: &Air,
        points: &[(f64, f64)],
        work_dir: &Path,
    ) -> Result<Run> {
        std::fs::create_dir_all(work_dir)
            .with_context(|| format!("cannot create {}", work_dir.display()))?;
        let design = points
            .iter()
            .find(|p| p.0 > 1.0)
            .map_or((10.0, 0.2), |&(v, rpm)| {
                (v, v / (rpm * std::f64::consts::PI / 30.0 * g.radius_m))
            });
        std::fs::write(work_dir.join("prop.xrotor"), deck(g, s, air, design))?;
        let order: Vec<usize> = (0..points.len()).collect();
        let (mut results, first_failure) = self.session(g, points, &order, work_dir, "run")?;
        let failed: Vec<usize> = (0..points.len()).filter(|&i| results[i].is_err()).collect();
        let mut retried = 0;
        let mut failures: Vec<String> = first_failure.into_iter().collect();
        if !failed.is_empty() {
            let mut again = failed.clone();
            again.reverse();
            let (second, why) = self.session(g, points, &again, work_dir, "retry")?;
            failures.extend(why);
            for &i in &failed {
                match &second[i] {
                    Ok(p) => {
                        retried += 1;
                        results[i] = Ok(*p);
                    }
                    Err(e) => {
                        if let Err(first) = &results[i] {
                            results[i] = Err(if first == e {
                                format!("{e} (twice)")
                            } else {
                                format!("{first}; on the retry, {e}")
                            });
                        }
                    }
                }
            }
        }
        failures.dedup();
        if results.iter().all(Result::is_err) && !failures.is_empty() {
            bail!(
                "XROTOR solved no point: {}; its files are in {}",
                failures.join("; "),
                work_dir.display()
            );
        }
        let skipped = results
            .iter()
            .zip(points)
            .filter_map(|(r, p)| r.as_ref().err().map(|why| (p.0, p.1, why.clone())))
            .collect();
        let mut results: Vec<Option<Performance>> = results.into_iter().map(Result::ok).collect();
        // A static point was run at a token airspeed: report it as the V = 0 it stands for.
        for (r, p) in results.iter_mut().zip(points) {
            if let Some(r) = r.as_mut().filter(|_| p.0 < STATIC_AIRSPEED_M_S) {
                r.airspeed_m_s = p.0;
                r.j = 0.0;
                r.efficiency = 0.0;
            }
        }
        Ok(Run {
            results,
            skipped,
            retried,
            work_dir: work_dir.to_path_buf(),
        })
    }

    /// One session over `order`: per point its answer or why there is none, and, when the
    /// program did not exit cleanly, what it said.
    fn session(
        &self,
        g: &Geometry,
        points: &[(f64, f64)],
        order: &[usize],
        dir: &Path,
        tag: &str,
    ) -> Result<(Vec<Outcome>, Option<String>)> {
        let prefix = format!("{tag}_");
        super::remove_stale(dir, |name| {
            name.strip_prefix(&prefix)
                .and_then(|rest| rest.strip_suffix(".txt"))
                .is_some_and(|n| n.bytes().all(|b| b.is_ascii_digit()))
        })?;
        let mut script = format!("{}load prop.xrotor\n\noper\n", super::PLOTTING_OFF);
        for &i in order {
            let (v, rpm) = points[i];
            let _ = writeln!(
                script,
                "velo {}\nrpm {rpm}\nwrit {tag}_{i:04}.txt",
                v.max(STATIC_AIRSPEED_M_S)
            );
        }
        script.push_str("\nquit\n");
        let run = self.program.session(dir, tag, &script)?;
        let failure = run.failure("XROTOR");
        let mut out: Vec<Outcome> = vec![Err("not asked".into()); points.len()];
        for &i in order {
            let (v, rpm) = points[i];
            let v = v.max(STATIC_AIRSPEED_M_S);
            let path = dir.join(format!("{tag}_{i:04}.txt"));
            out[i] = match std::fs::read_to_string(&path) {
                Err(_) => Err(match &failure {
                    Some(f) => format!("no answer ({f})"),
                    None => format!("XROTOR wrote no {}", path.display()),
                }),
                Ok(text) => match parse_operating_point(&text, g.diameter_m()) {
                    Err(e) => Err(format!("{}: {e:#}", path.display())),
                    Ok(None) => Err("did not converge".into()),
                    Ok(Some(p)) if !answers(&p, v, rpm) => Err(format!(
                        "{} answers {} m/s, {} RPM, not the {v} m/s, {rpm} RPM asked",
                        path.display(),
                        p.airspeed_m_s,
                        p.rpm,
                    )),
                    // Within the printed digits: the point asked, exactly.
                    Ok(Some(p)) => Ok(Performance {
                        airspeed_m_s: v,
                        rpm,
                        ..p
                    }),
                },
            };
        }
        Ok((out, failure))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DECK: &str = include_str!("../../../host-cli/tests/fixtures/xrotor/itu_prop_12x8.xrotor");
    const OP: &str = include_str!("../../../host-cli/tests/fixtures/xrotor/op_v10_rpm5000.txt");
    const FAILED: &str =
        include_str!("../../../host-cli/tests/fixtures/xrotor/static_v0_attempt_rpm6000.txt");

    #[test]
    fn parses_the_fixture_deck() {
        let (g, s, air) = parse_deck(DECK, "itu_prop_12x8.xrotor").unwrap();
        assert_eq!(g.stations.len(), 18);
        assert_eq!(g.blades, 2);
        assert!((g.radius_m - 0.1524).abs() < 1e-9);
        assert!((g.hub_radius_m - 0.15 * 0.1524).abs() < 1e-9);
        assert!((s.alpha_zero_lift_rad().to_degrees() + 2.7027).abs() < 1e-9);
        assert!((s.cd2 - 0.03164).abs() < 1e-12);
        assert_eq!(air.density_kg_m3, 1.19);
    }

    #[test]
    fn a_written_deck_reads_back_the_same() {
        let (g, s, air) = parse_deck(DECK, "x").unwrap();
        let text = deck(&g, &s, &air, (20.0, 0.2));
        let (g2, s2, air2) = parse_deck(&text, "y").unwrap();
        assert_eq!(g2.stations.len(), g.stations.len());
        for (a, b) in g.stations.iter().zip(&g2.stations) {
            assert!((a.0 - b.0).abs() < 1e-5 && (a.1 - b.1).abs() < 1e-5);
            assert!((a.2 - b.2).abs() < 1e-5);
        }
        assert!((s2.cl0 - s.cl0).abs() < 1e-4 && (s2.cd_min - s.cd_min).abs() < 1e-9);
        assert!((air2.viscosity_pa_s - air.viscosity_pa_s).abs() < 1e-10);
    }

    #[test]
    fn parses_the_operating_point_and_the_failure() {
        let p = parse_operating_point(OP, 0.3048).unwrap().unwrap();
        assert_eq!((p.ct, p.cp, p.j), (0.07311, 0.04319, 0.39370));
        // Against the printed 3-figure values: thrust 5.21 N, power 78.2 W.
        assert!((p.thrust_n - 5.21).abs() < 0.01, "{}", p.thrust_n);
        assert!((p.power_w - 78.2).abs() < 0.1, "{}", p.power_w);
        assert!((p.efficiency - 0.6664).abs() < 1e-3);
        assert_eq!(parse_operating_point(FAILED, 0.3048).unwrap(), None);
        assert!(parse_operating_point("garbage", 0.3).is_err());
    }
}
