//! `tailless tables AIRCRAFT -o DIR`: geometry, packing and mass; Xfoil polars of the
//! section airfoils; the parasite buildup; AVL stick-fixed and trimmed sweeps; stall and
//! CLmax against kinematic viscosity; the drive and its propeller map — into the vehicle
//! bundle the core reads (`bundle.bin`), its readable twin (`bundle.json`),
//! `provenance.toml` and `tables.svg`.
//!
//! Every external run is cached in `DIR/cache/`, keyed by a hash of its input deck and
//! request, so a rerun with nothing changed starts no program. Nothing in `DIR` is
//! replaced until every stage has succeeded, and then each file atomically.

use crate::aero::parasite::Buildup;
use crate::aero::polar::{Fits, Polar, fits};
use crate::aero::tables::{
    AeroTables, AirAt, ClmaxCurve, G, Stall, StallWing, TrimPoint, induced_polar, stall_on,
};
use crate::aero::vlm::prepare;
use crate::cli::{StallArgs, TablesArgs};
use crate::definition::Aircraft;
use crate::output::{Output, write_atomic};
use crate::plot::{Chart, Style, stack};
use crate::propulsion::drive::DriveFile;
use crate::tools::avl::deck::selig;
use crate::tools::avl::{Backend, Case, Solution};
use crate::tools::xfoil::{PolarRequest, Xfoil};
use anyhow::{Context, Result, anyhow, bail};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};
use tailless_core::aero::{Aerodynamics, ClMax, QuadraticPolar, TRIM_POINTS, TrimmedPolar};
use tailless_core::math::Scalar;
use tailless_core::table::Grid1;
use tailless_core::table::bundle::encode;
use tailless_core::vehicle::{Vehicle, VehicleParts, VehicleSpec};
use tailless_core::{Real, atmosphere};

/// FNV-1a, 64 bit: the cache and provenance key of a text.
pub fn hash(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for b in p.bytes().chain([0u8]) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// Section-airfoil Reynolds numbers (7, geometric): the envelope of a small UAV's MAC.
const POLAR_REYNOLDS: [f64; 7] = [1.0e5, 1.5e5, 2.25e5, 3.4e5, 5.0e5, 7.6e5, 1.14e6];
/// Altitudes (m) of the stall table: its kinematic-viscosity axis covers them.
const STALL_ALTITUDES_M: [f64; 8] = [-1000.0, 0.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0];

fn air_at(altitude_m: f64) -> Result<AirAt> {
    let a = atmosphere::air(Scalar::of(altitude_m), Scalar::of(0.0))
        .map_err(|e| anyhow!("atmosphere: {e}"))?;
    Ok(AirAt {
        altitude_m,
        density: a.density_kg_m3.to_f64(),
        nu: a.kinematic_viscosity_m2_s.to_f64(),
    })
}

fn cached<T: serde::Serialize + serde::de::DeserializeOwned>(
    dir: &Path,
    key: &str,
    hits: &mut usize,
    compute: impl FnOnce() -> Result<T>,
) -> Result<T> {
    let path = dir.join(format!("{key}.json"));
    if let Some(v) = std::fs::read_to_string(&path)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
    {
        *hits += 1;
        return Ok(v);
    }
    let v = compute()?;
    std::fs::create_dir_all(dir)?;
    write_atomic(&path, serde_json::to_string(&v)?.as_bytes())?;
    Ok(v)
}

fn grid(x: &[f64], y: &[f64], what: &str) -> Result<Grid1<TRIM_POINTS>> {
    let xr: Vec<Real> = x.iter().map(|&v| Real::of(v)).collect();
    let yr: Vec<Real> = y.iter().map(|&v| Real::of(v)).collect();
    Grid1::try_new(&xr, &yr).map_err(|e| anyhow!("{what} table: {e}"))
}

/// One Xfoil job's outcome: airfoil index, Reynolds number, polar, skipped α, from cache,
/// and which Xfoil made it.
type PolarJob = (usize, f64, Polar, Vec<f64>, bool, String);

/// Everything the chain computed, before anything is written.
pub struct Built {
    pub name: String,
    pub tables: AeroTables,
    pub weight_n: f64,
    pub reference_area_m2: f64,
    pub mac_m: f64,
    pub bundle: Vec<u8>,
    twin: serde_json::Value,
    headline: serde_json::Value,
    svg: String,
    polar_svg: String,
    provenance: String,
    hits: usize,
    runs: usize,
    notes: Vec<String>,
}

pub fn run(a: &TablesArgs) -> Result<Output> {
    let started = Instant::now();
    let b = build(a)?;
    let out = &a.out;
    // Every stage succeeded: now, and only now, the outputs.
    std::fs::create_dir_all(out)?;
    write_atomic(&out.join("bundle.bin"), &b.bundle)?;
    write_atomic(
        &out.join("bundle.json"),
        serde_json::to_string_pretty(&b.twin)?.as_bytes(),
    )?;
    write_atomic(&out.join("provenance.toml"), b.provenance.as_bytes())?;
    write_atomic(&out.join("tables.svg"), b.svg.as_bytes())?;
    write_atomic(&out.join("polars.svg"), b.polar_svg.as_bytes())?;
    let secs = started.elapsed().as_secs_f64();
    let t = &b.tables;
    let n = b.bundle.len();
    let h = &b.headline;
    let mut text = format!(
        "{}: {} ({n} bytes) in {secs:.2} s ({} of {} external runs from the cache)\n",
        b.name,
        out.join("bundle.bin").display(),
        b.hits,
        b.runs
    );
    let _ = writeln!(
        text,
        "  neutral point {:.4} m, CG {:.4} m, static margin {:.1} % MAC; CLα {:.3}/rad",
        h["xnp_m"].as_f64().unwrap_or(f64::NAN),
        h["cg_m"][0].as_f64().unwrap_or(f64::NAN),
        100.0 * h["static_margin"].as_f64().unwrap_or(f64::NAN),
        h["cl_alpha_per_rad"].as_f64().unwrap_or(f64::NAN)
    );
    let _ = writeln!(
        text,
        "  CD0 = {:.4}·Re^{:.4} ({:.5} at Re 4e5; fit max error {:.2} %), CDi = {:.5}·CL + {:.5}·CL²",
        t.cd0_fit.a,
        t.cd0_fit.b,
        t.cd0_fit.a * 4e5f64.powf(t.cd0_fit.b),
        100.0 * t.cd0_fit.max_rel_error,
        t.induced.1,
        t.induced.2
    );
    if let Some(s) = t.stall.iter().find(|s| s.altitude_m == 0.0) {
        let _ = writeln!(
            text,
            "  sea level: CLmax {:.3}, stall {:.2} m/s ({})",
            s.cl_max, s.stall_speed_m_s, s.method
        );
    }
    for n in &b.notes {
        let _ = writeln!(text, "  note: {n}");
    }
    for s in &t.skipped_cases {
        let _ = writeln!(text, "  skipped AVL case {s}");
    }
    Ok(Output {
        json: json!({
            "bundle": out.join("bundle.bin"), "bytes": n, "seconds": secs, "cache_hits": b.hits,
            "external_runs": b.runs, "headline": b.headline, "notes": b.notes,
            "skipped_cases": t.skipped_cases,
        }),
        text,
    })
}

/// Runs (or takes from the cache) every stage; writes only into `a.out`'s cache/ and work/.
pub fn build(a: &TablesArgs) -> Result<Built> {
    let ac = Aircraft::load(&a.aircraft)?;
    let out = &a.out;
    let work = out.join("work");
    let cache = out.join("cache");
    // One line for the stages, and under it one for the stage's own runs.
    let bars = MultiProgress::new();
    let bar = bars.add(
        ProgressBar::new(6).with_style(
            ProgressStyle::with_template("{prefix} [{pos}/{len}] {msg} {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        ),
    );
    bar.set_prefix("tables");
    if !(a.tools.timeout > 0.0 && a.tools.timeout <= 86_400.0) {
        bail!("--timeout {} s outside (0, 86400]", a.tools.timeout);
    }
    let timeout = Duration::from_secs_f64(a.tools.timeout);
    let reference = air_at(a.reference_altitude)?;

    bar.set_message("geometry, packing, mass, decks");
    let prep = prepare(&ac, &work.join("avl"), reference.density)?;
    let deck_text = std::fs::read_to_string(work.join("avl/aircraft.avl"))?;
    let mass_text = std::fs::read_to_string(work.join("avl/aircraft.mass"))?;
    let weight = prep.mass.mass_kg * G;
    let (s_ref, mac) = (prep.planform.area_m2, prep.planform.mac_m);
    bar.inc(1);

    // Xfoil: every distinct root airfoil at every Reynolds number, in parallel.
    bar.set_message("Xfoil polars");
    let mut foils: Vec<(String, String)> = vec![];
    for s in &ac.wing.sections {
        let text = selig(&s.root_airfoil);
        if !foils.iter().any(|f| f.1 == text) {
            foils.push((s.root_airfoil.name.clone(), text));
        }
    }
    let alphas: Vec<f64> = (0..=44).map(|k| -4.0 + 0.5 * k as f64).collect();
    let mut hits = 0usize;
    let jobs: Vec<(usize, f64)> = (0..foils.len())
        .flat_map(|i| POLAR_REYNOLDS.iter().map(move |&re| (i, re)))
        .collect();
    let runs_bar = bars.add(
        ProgressBar::new(jobs.len() as u64).with_style(
            ProgressStyle::with_template("  Xfoil {bar:30} {pos}/{len} polars")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        ),
    );
    let results: Vec<Result<PolarJob>> = jobs
        .par_iter()
        .map(|&(i, re)| {
            let key = format!(
                "xfoil-{}",
                hash(&[&foils[i].1, &re.to_string(), "n9 a-4..18:0.5"])
            );
            let mut h = 0;
            // The tool's identity travels with its cached result, for the provenance.
            let (polar, skipped, tool): (Polar, Vec<f64>, String) =
                cached(&cache, &key, &mut h, || {
                    // Found only when a run is needed: a warm cache needs no Xfoil.
                    let x = Xfoil::find(a.tools.xfoil.clone(), timeout)?;
                    let dir = work.join(format!("xfoil/{}-re{re:.0}", i));
                    std::fs::create_dir_all(&dir)?;
                    let foil = dir.join("input.dat");
                    std::fs::write(&foil, &foils[i].1)?;
                    let r = x.polar(
                        &foil,
                        &PolarRequest {
                            reynolds: re,
                            mach: 0.0,
                            ncrit: 9.0,
                            alphas_deg: alphas.clone(),
                        },
                        &dir,
                    )?;
                    Ok((r.polar, r.skipped_alphas_deg, r.program))
                })?;
            runs_bar.inc(1);
            Ok((i, re, polar, skipped, h > 0, tool))
        })
        .collect();
    runs_bar.finish_and_clear();
    let mut xfoil_tools: Vec<String> = vec![];
    let mut section_polars: Vec<serde_json::Value> = vec![];
    let mut per_re: Vec<(f64, Vec<Option<Fits>>)> = POLAR_REYNOLDS
        .iter()
        .map(|&re| (re, vec![None; foils.len()]))
        .collect();
    let mut polars = vec![];
    let mut notes = vec![];
    for r in results {
        let (i, re, polar, skipped, hit, tool) = r?;
        if !xfoil_tools.contains(&tool) {
            xfoil_tools.push(tool);
        }
        hits += usize::from(hit);
        if !skipped.is_empty() {
            notes.push(format!(
                "Xfoil {} at Re {re:.0}: {} α not converged, skipped",
                foils[i].0,
                skipped.len()
            ));
        }
        if let Some(slot) = per_re.iter_mut().find(|p| p.0 == re) {
            slot.1[i] = fits(&polar).ok();
        }
        section_polars.push(json!({
            "airfoil": foils[i].0, "reynolds": re, "fits": fits(&polar).ok(),
            "points": polar.rows.len(), "skipped_alpha_deg": skipped,
        }));
        polars.push((i, polar));
    }
    let clmax = ClmaxCurve::from_fits(&per_re);
    for re in &clmax.failed {
        notes.push(format!(
            "Xfoil gave no clmax at Re {re:.0}: 1.0 used there (MODELS §8)"
        ));
    }
    bar.inc(1);

    bar.set_message("parasite drag");
    let parasite = Buildup::of_wing(&ac.wing, a.laminar_fraction, a.extra_cd0)?;
    let cd0_fit = parasite.fit(&POLAR_REYNOLDS)?;
    bar.inc(1);

    // AVL: one process for the stick-fixed sweep, the trimmed sweep and a stability case.
    bar.set_message("AVL sweeps");
    let v_ref = 20.0;
    // Stick fixed to 20°: far enough that the fallback stall is found on nose-heavy wings
    // whose elevon cannot trim to stall.
    let mut cases: Vec<Case> = (0..=24)
        .map(|k| {
            let al = -4.0 + k as f64;
            Case::alpha(&format!("alpha {al}"), v_ref, reference.density, al)
        })
        .collect();
    let trim_cls: Vec<f64> = (1..=26).map(|k| 0.05 * k as f64).collect();
    for &cl in &trim_cls {
        let v = (2.0 * weight / (reference.density * s_ref * cl)).sqrt();
        cases.push(Case::trim(
            &format!("trim CL {cl:.2}"),
            v,
            reference.density,
            cl,
            false,
        ));
    }
    let cl_loiter = 0.4;
    let v_loiter = (2.0 * weight / (reference.density * s_ref * cl_loiter)).sqrt();
    cases.push(Case::trim(
        "stability",
        v_loiter,
        reference.density,
        cl_loiter,
        true,
    ));
    // Which AVL (and its version and settings) is part of the key: one backend's results
    // are never another's.
    let backend = Backend::choose(a.tools.avl.clone(), a.tools.python.clone(), timeout)?;
    let identity = backend.identify(&work.join("avl"), prep.deck_file)?;
    let avl_key = format!(
        "avl-{}",
        hash(&[
            crate::tools::avl::BRIDGE,
            &identity.key(),
            &deck_text,
            &mass_text,
            &serde_json::to_string(&cases)?,
            &prep_airfoils(&work)?
        ])
    );
    let (avl_backend, solutions): (String, Vec<Result<Solution, String>>) =
        cached(&cache, &avl_key, &mut hits, || {
            let batch = backend.run_as(
                &identity,
                &work.join("avl"),
                prep.deck_file,
                Some(prep.mass_file),
                &cases,
            )?;
            Ok((
                format!("{} (precision: {})", batch.backend, batch.precision),
                batch.results,
            ))
        })?;
    let mut skipped_cases = vec![];
    let mut stick = vec![];
    let mut trimmed = vec![];
    let mut stability = None;
    for (c, r) in cases.iter().zip(&solutions) {
        match r {
            Err(e) => skipped_cases.push(format!("{}: {e}", c.name)),
            Ok(s) if c.kind == "alpha" => stick.push(s.clone()),
            Ok(s) if c.name == "stability" => stability = Some(s.clone()),
            Ok(s) => trimmed.push(TrimPoint::of(s)),
        }
    }
    let stability = stability.ok_or_else(|| {
        let why = cases
            .iter()
            .zip(&solutions)
            .find(|(c, _)| c.name == "stability")
            .and_then(|(_, r)| r.as_ref().err())
            .map_or("no result", String::as_str);
        anyhow!("AVL: the trimmed stability case failed: {why}")
    })?;
    let induced = induced_polar(&stick.iter().map(|s| (s.cl, s.cdi)).collect::<Vec<_>>())?;
    // Trim beyond what the elevon can do is not flight: keep a monotone CL run.
    trimmed.retain(|t| t.elevon_deg.abs() < 25.0);
    trimmed.sort_by(|x, y| x.cl.total_cmp(&y.cl));
    if trimmed.len() < 4 {
        bail!(
            "AVL trimmed only {} of {} CL values",
            trimmed.len(),
            trim_cls.len()
        );
    }
    bar.inc(1);

    bar.set_message("stall and CLmax");
    let stick_points: Vec<TrimPoint> = {
        let mut v: Vec<TrimPoint> = stick.iter().map(TrimPoint::of).collect();
        v.sort_by(|x, y| x.cl.total_cmp(&y.cl));
        v
    };
    let mut stall: Vec<Stall> = vec![];
    for &h in &STALL_ALTITUDES_M {
        let air = air_at(h)?;
        let wing = StallWing {
            weight_n: weight,
            area_m2: s_ref,
            mac_m: mac,
            reynolds: a.stall_reynolds,
        };
        let s = stall_on(&trimmed, &clmax, &wing, air, "trimmed")
            .or_else(|| stall_on(&stick_points, &clmax, &wing, air, "stick-fixed"));
        match s {
            Some(s) => stall.push(s),
            None => notes.push(format!(
                "no stall found at {h} m: the strips stay below clmax over the swept CL"
            )),
        }
    }
    if stall.len() < 2 {
        bail!(
            "stall found at {} altitudes; the CLmax table needs 2",
            stall.len()
        );
    }
    bar.inc(1);

    bar.set_message("vehicle bundle");
    let trimmed_cd: Vec<f64> = trimmed
        .iter()
        .map(|t| {
            let v = (2.0 * weight / (reference.density * s_ref * t.cl)).sqrt();
            t.cdi + parasite.cd0(v * mac / reference.nu)
        })
        .collect();
    let cls: Vec<f64> = trimmed.iter().map(|t| t.cl).collect();
    let aero = Aerodynamics {
        stick_fixed: QuadraticPolar {
            cd0_a: Real::of(cd0_fit.a),
            cd0_b: Real::of(cd0_fit.b),
            k1: Real::of(induced.1),
            k2: Real::of(induced.2),
        },
        cl_max: ClMax::Table(grid(
            &stall
                .iter()
                .map(|s| s.kinematic_viscosity_m2_s)
                .collect::<Vec<_>>(),
            &stall.iter().map(|s| s.cl_max).collect::<Vec<_>>(),
            "CLmax",
        )?),
        trimmed: Some(TrimmedPolar {
            alpha_rad: grid(
                &cls,
                &trimmed
                    .iter()
                    .map(|t| t.alpha_deg.to_radians())
                    .collect::<Vec<_>>(),
                "trimmed alpha",
            )?,
            elevon_rad: grid(
                &cls,
                &trimmed
                    .iter()
                    .map(|t| t.elevon_deg.to_radians())
                    .collect::<Vec<_>>(),
                "trimmed elevon",
            )?,
            cd: grid(&cls, &trimmed_cd, "trimmed CD")?,
            cm: grid(
                &cls,
                &trimmed.iter().map(|t| t.cm).collect::<Vec<_>>(),
                "trimmed Cm",
            )?,
        }),
    };
    let drive_path = ac
        .drive
        .clone()
        .ok_or_else(|| anyhow!("{}: no drive file (drive = \"…\")", a.aircraft.display()))?;
    let drive = DriveFile::load(&drive_path)?;
    let payloads = crate::flight::vehicle::payloads(
        ac.components
            .iter()
            .filter(|c| c.payload)
            .map(|c| (c.name.as_str(), c.mass_kg)),
    )?;
    let cg = prep.mass.cg_m;
    let vehicle = Vehicle::new(VehicleParts {
        mass_kg: Real::of(prep.mass.mass_kg),
        cg_m: [Real::of(cg[0]), Real::of(cg[1]), Real::of(cg[2])],
        reference_area_m2: Real::of(s_ref),
        span_m: Real::of(prep.planform.span_m),
        mac_m: Real::of(mac),
        aero,
        powertrain: drive.powertrain,
        payloads,
    })
    .map_err(|e| anyhow!("vehicle: {e}"))?;
    let spec = VehicleSpec::of(&vehicle);
    let mut buf = vec![0u8; 1 << 20];
    let n = encode(&spec, &mut buf).map_err(|e| anyhow!("bundle: {e}"))?;
    buf.truncate(n);
    let tables = AeroTables {
        clmax,
        parasite,
        cd0_fit: cd0_fit.clone(),
        induced,
        trimmed: trimmed.clone(),
        trimmed_reference_altitude_m: a.reference_altitude,
        trimmed_cd: trimmed_cd.clone(),
        stall: stall.clone(),
        skipped_cases: skipped_cases.clone(),
    };
    let margin = (stability.xnp_m - cg[0]) / mac;
    let lateral: serde_json::Map<String, serde_json::Value> =
        ["CYb", "Clb", "Cnb", "Clp", "Cnp", "Clr", "Cnr"]
            .iter()
            .map(|k| (k.to_string(), json!(stability.derivatives.get(*k))))
            .collect();
    let headline = json!({
        "mass_kg": prep.mass.mass_kg, "cg_m": cg, "xnp_m": stability.xnp_m,
        "static_margin": margin, "cl_alpha_per_rad": stability.derivatives.get("CLa"),
        "cm_alpha_per_rad": stability.derivatives.get("Cma"),
        "lateral_derivatives": lateral,
        "modes": stability.modes,
        "cd0_a": cd0_fit.a, "cd0_b": cd0_fit.b, "k1": induced.1, "k2": induced.2,
        "sea_level_stall": stall.iter().find(|s| s.altitude_m == 0.0),
        "eigenvalues": stability.eigenvalues,
    });
    section_polars.sort_by(|x, y| {
        (x["airfoil"].as_str(), x["reynolds"].as_f64())
            .partial_cmp(&(y["airfoil"].as_str(), y["reynolds"].as_f64()))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let twin = json!({
        "headline": headline, "section_polars": section_polars, "tables": tables,
        "vehicle": spec, "notes": notes,
    });
    let root: Vec<&Polar> = polars
        .iter()
        .filter(|(i, _)| *i == 0)
        .map(|(_, p)| p)
        .collect();
    let foil = foils.first().map_or("", |f| f.0.as_str());
    let [lift, drag, moment] = super::polar::polar_charts(foil, &root);
    // The root airfoil's lift chart heads tables.svg too.
    let mut section = lift.clone();
    section.title = format!("Section polars — {foil}");
    let polar_svg = stack(&[lift, drag, moment]);
    let svg = plot(section, &tables, &ac.name);
    let provenance = provenance(
        a,
        &ac,
        &deck_text,
        &mass_text,
        &drive_path,
        &avl_backend,
        &xfoil_tools.join(", "),
    )?;
    bar.inc(1);
    bar.finish_and_clear();
    Ok(Built {
        name: ac.name.clone(),
        tables,
        weight_n: weight,
        reference_area_m2: s_ref,
        mac_m: mac,
        bundle: buf,
        twin,
        headline,
        svg,
        polar_svg,
        provenance,
        hits,
        runs: jobs.len() + 1,
        notes,
    })
}

/// The airfoil files beside the deck, for the AVL cache key.
fn prep_airfoils(work: &Path) -> Result<String> {
    let mut names: Vec<_> = std::fs::read_dir(work.join("avl"))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "dat"))
        .collect();
    names.sort();
    let mut all = String::new();
    for p in names {
        all.push_str(&std::fs::read_to_string(&p)?);
    }
    Ok(all)
}

fn provenance(
    a: &TablesArgs,
    ac: &Aircraft,
    deck: &str,
    mass: &str,
    drive: &Path,
    avl_backend: &str,
    xfoil: &str,
) -> Result<String> {
    let drive_text = std::fs::read_to_string(drive)
        .with_context(|| format!("cannot read {}", drive.display()))?;
    let aircraft_text = std::fs::read_to_string(&a.aircraft)?;
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let mut s = String::new();
    let _ = writeln!(s, "# How {}'s bundle was made (tailless tables).", ac.name);
    let _ = writeln!(s, "tailless_version = \"{}\"", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(s, "generated_unix_s = {now}");
    let _ = writeln!(
        s,
        "command = \"tailless tables {} -o {}\"",
        a.aircraft.display(),
        a.out.display()
    );
    let _ = writeln!(s, "\n[tools]");
    let _ = writeln!(s, "xfoil = \"{xfoil}\"");
    let _ = writeln!(s, "avl = \"{avl_backend}\"");
    let _ = writeln!(s, "\n[inputs]  # FNV-1a 64 of each input");
    let _ = writeln!(
        s,
        "aircraft = {{ path = \"{}\", hash = \"{}\" }}",
        a.aircraft.display(),
        hash(&[&aircraft_text])
    );
    let _ = writeln!(
        s,
        "avl_deck = {{ path = \"work/avl/aircraft.avl\", hash = \"{}\" }}",
        hash(&[deck])
    );
    let _ = writeln!(
        s,
        "avl_mass = {{ path = \"work/avl/aircraft.mass\", hash = \"{}\" }}",
        hash(&[mass])
    );
    let _ = writeln!(
        s,
        "drive = {{ path = \"{}\", hash = \"{}\" }}",
        drive.display(),
        hash(&[&drive_text])
    );
    let _ = writeln!(
        s,
        "\n[settings]\nreference_altitude_m = {}\nlaminar_fraction = {}\nextra_cd0 = {}\nstall_reynolds = \"{:?}\"\npolar_reynolds = {:?}\nstall_altitudes_m = {:?}",
        a.reference_altitude,
        a.laminar_fraction,
        a.extra_cd0,
        a.stall_reynolds,
        POLAR_REYNOLDS,
        STALL_ALTITUDES_M
    );
    Ok(s)
}

/// tables.svg: the section polars' lift chart, then every table.
fn plot(cl_a: Chart, t: &AeroTables, name: &str) -> String {
    let mut trim = Chart::new(&format!("Trimmed level flight — {name}"), "CL", "deg");
    trim.add(
        "α",
        t.trimmed.iter().map(|p| (p.cl, p.alpha_deg)).collect(),
        Style::Line,
        0,
    );
    trim.add(
        "elevon",
        t.trimmed.iter().map(|p| (p.cl, p.elevon_deg)).collect(),
        Style::Line,
        1,
    );
    let mut drag = Chart::new("Drag polar", "CD", "CL");
    drag.add(
        format!("trimmed (CD0 at {:.0} m)", t.trimmed_reference_altitude_m),
        t.trimmed
            .iter()
            .zip(&t.trimmed_cd)
            .map(|(p, cd)| (*cd, p.cl))
            .collect(),
        Style::Line,
        0,
    );
    let cd0 = t.cd0_fit.a * 4e5f64.powf(t.cd0_fit.b);
    drag.add(
        "stick fixed, Re 4e5",
        t.trimmed
            .iter()
            .map(|p| (cd0 + t.induced.1 * p.cl + t.induced.2 * p.cl * p.cl, p.cl))
            .collect(),
        Style::Dashed,
        1,
    );
    let mut st = Chart::new(
        "Stall: section clmax and largest strip cl",
        "Reynolds number (MAC) / 1e5",
        "cl",
    );
    st.add(
        "section clmax (Xfoil)",
        t.clmax.points.iter().map(|p| (p.0 / 1e5, p.1)).collect(),
        Style::Line,
        0,
    );
    st.add(
        "vehicle CLmax at stall",
        t.stall
            .iter()
            .map(|s| (s.reynolds / 1e5, s.cl_max))
            .collect(),
        Style::Markers,
        1,
    );
    let mut cd0 = Chart::new(
        "Parasite drag: buildup and CD0 = a·Re^b",
        "Reynolds number (MAC) / 1e5",
        "CD0",
    );
    cd0.add(
        "buildup",
        t.cd0_fit.points.iter().map(|p| (p.0 / 1e5, p.1)).collect(),
        Style::Markers,
        0,
    );
    cd0.add(
        format!("fit a {:.4}, b {:.4}", t.cd0_fit.a, t.cd0_fit.b),
        t.cd0_fit.points.iter().map(|p| (p.0 / 1e5, p.2)).collect(),
        Style::Line,
        1,
    );
    let mut nu = Chart::new(
        "CLmax against kinematic viscosity (the core's table)",
        "ν (1e-5 m²/s)",
        "CLmax",
    );
    nu.add(
        "CLmax",
        t.stall
            .iter()
            .map(|s| (s.kinematic_viscosity_m2_s * 1e5, s.cl_max))
            .collect(),
        Style::Line,
        0,
    );
    stack(&[cl_a, trim, drag, st, cd0, nu])
}

/// `tailless stall`: the chain's aerodynamic stages (cached in `--work-dir`), then stall
/// at one altitude on the trimmed sweep (stick-fixed fallback).
pub fn stall(a: &StallArgs) -> Result<Output> {
    let b = build(&TablesArgs {
        aircraft: a.aircraft.clone(),
        out: a.work_dir.clone(),
        reference_altitude: 0.0,
        laminar_fraction: 0.5,
        extra_cd0: 0.005,
        stall_reynolds: a.stall_reynolds,
        tools: a.tools.clone(),
    })?;
    let air = air_at(a.altitude)?;
    let t = &b.tables;
    let wing = StallWing {
        weight_n: b.weight_n,
        area_m2: b.reference_area_m2,
        mac_m: b.mac_m,
        reynolds: a.stall_reynolds,
    };
    let s = stall_on(&t.trimmed, &t.clmax, &wing, air, "trimmed")
        .ok_or_else(|| anyhow!("no stall within the trimmed sweep at {} m", a.altitude))?;
    let text = format!(
        "{} at {:.0} m: stall {:.2} m/s, CLmax {:.3} (Re {:.3e}, {})\n",
        b.name, a.altitude, s.stall_speed_m_s, s.cl_max, s.reynolds, s.method
    );
    Ok(Output {
        json: json!({
            "stall_speed_m_s": s.stall_speed_m_s, "clmax": s.cl_max, "altitude_m": a.altitude,
            "reynolds": s.reynolds, "method": s.method, "cache_hits": b.hits,
        }),
        text,
    })
}
