//! The aerodynamic table pipeline of `tailless tables`: from an aircraft and its drive
//! (values, [`load`]ed from files or made by a study in memory) to the vehicle bundle the
//! core reads, in six stages, each its own function:
//!
//! 1. [`prepare`]: geometry, cell packing and mass; the AVL deck and mass file.
//! 2. [`section_polars`]: Xfoil polars of every section airfoil at every Reynolds number
//!    (in parallel), their fits, and the section clmax curve.
//! 3. [`parasite`]: the parasite-drag buildup and its `CD0 = a·Re^b` fit.
//! 4. [`avl_sweeps`]: one AVL (or optvl) session for the stick-fixed sweep, the trimmed
//!    sweep and a stability case.
//! 5. [`stall_table`]: stall and CLmax against kinematic viscosity over altitude.
//! 6. [`assemble`]: the core's aerodynamics, the vehicle, its bundle and readable twin.
//!
//! Every input is checked, and every stage that needs no program run, before the first
//! external program starts. Every external run is cached in `OUT/cache/`, keyed by a
//! hash of its input deck and request. Decks pass between the stages in memory: what is
//! written under `OUT/work/` is where the programs read it and a person inspects it.
//! Nothing here writes outside `OUT/cache/` and `OUT/work/`; the caller writes the
//! results once every stage has succeeded.
//!
//! Layer: the table pipeline. Imports: `tailless-core`, `tailless-formats`, `tailless-design`, `tailless-drivers`, `tailless-analyses`.

mod assemble;
pub mod blade_family;
mod cache;
pub mod flaps;
mod inputs;
mod polars;
pub mod profile;
mod provenance;
mod queue;
mod sweeps;

pub use assemble::{Assembled, assemble, stall_table};
pub use cache::{cached, hash};
pub use inputs::{Drive, load};
pub use polars::{SectionPolars, section_polars};
pub use sweeps::{Resolution, Sweeps, avl_sweeps};

use anyhow::{Result, anyhow, bail};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Duration;
use tailless_analyses::aero::parasite::{Buildup, Cd0Fit};
use tailless_analyses::aero::tables::{AeroTables, AirAt, G, StallReynolds};
use tailless_analyses::aero::vlm::Prepared;
use tailless_core::Real;
use tailless_core::atmosphere;
use tailless_core::math::Scalar;
use tailless_design::definition::Aircraft;
use tailless_drivers::avl::AvlSession;
use tailless_formats::polar::Polar;

/// Section-airfoil Reynolds numbers (7, geometric): the envelope of a small UAV's MAC.
pub const POLAR_REYNOLDS: [f64; 7] = [1.0e5, 1.5e5, 2.25e5, 3.4e5, 5.0e5, 7.6e5, 1.14e6];
/// Altitudes (m) of the stall table: its kinematic-viscosity axis covers them, up to
/// the service-ceiling search's top (`tailless performance ceiling`, 10 000 m).
pub const STALL_ALTITUDES_M: [f64; 12] = [
    -1000.0, 0.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0, 7000.0, 8000.0, 9000.0, 10000.0,
];

/// How the pipeline is to build a bundle.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Output directory; the pipeline writes only its `cache/` and `work/`.
    pub out: PathBuf,
    /// Altitude (m) whose air the trimmed CD table's parasite drag is evaluated in.
    pub reference_altitude_m: f64,
    /// Laminar fraction of the wing's chord for skin friction, 0..1.
    pub laminar_fraction: f64,
    /// Parasite drag not on the wing, referred to the wing area.
    pub extra_cd0: f64,
    /// Which Reynolds number a strip's clmax is read at for stall.
    pub stall_reynolds: StallReynolds,
    /// Where the trimmed CD table's wing profile drag comes from.
    pub viscous: Viscous,
    /// How much of each section polar Xfoil is asked for.
    pub polars: PolarExtent,
    /// AVL's lattice and sweep steps.
    pub resolution: Resolution,
    /// Where external runs are cached (default `OUT/cache`): a study's designs share one.
    pub cache: Option<PathBuf>,
    /// No progress bars (a study draws its own).
    pub quiet: bool,
    pub tools: Tools,
}

impl Tools {
    /// The AVL these tools name (an executable, else optvl), not yet identified.
    pub fn avl_backend(&self) -> Result<tailless_drivers::avl::Backend> {
        tailless_drivers::avl::Backend::choose(
            self.avl.clone(),
            self.python.clone(),
            self.timeout()?,
        )
    }
}

/// The wing's viscous drag in the trimmed CD table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Viscous {
    /// The flat-plate buildup on the MAC's Reynolds number (MODELS §8, (34)): the same at
    /// every CL.
    Buildup,
    /// Each AVL strip's section cd from the Xfoil polars at its own cl and Reynolds
    /// number ([`profile`]).
    Strips,
}

/// How much of each section polar Xfoil is asked for.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PolarExtent {
    /// α −4° to 18° every 0.5°: what the polar plots show and the strips' drag reads;
    /// clmax is the highest cl anywhere in it.
    #[default]
    Whole,
    /// What clmax needs, which is all a bundle with the buildup's drag reads of a polar:
    /// α from 0° up every 2° to the first stall, then every 0.5° from a fresh boundary
    /// layer 2° below the highest of those, to 2° past the stall (see
    /// [`PolarRequest::coarse_every`](tailless_drivers::xfoil::PolarRequest)). clmax is
    /// then the first stall's. On the ITU aircraft's MH 78: 1126 Newton iterations
    /// against [`Whole`](Self::Whole)'s 3146, the same clmax at all 7 Reynolds numbers,
    /// and every point equal to Whole's to the printed digits. On the Davis B24 the
    /// same at 6 of 7; at Re 1e5 Xfoil finds, past a first stall (0.845 at 6°) and four
    /// failed points, a branch with 1.252 at 11.5° that the whole sweep takes as clmax.
    ToStall,
}

/// The external programs and how long one session may run.
#[derive(Debug, Clone)]
pub struct Tools {
    /// The xfoil executable (default: `xfoil` on PATH).
    pub xfoil: Option<PathBuf>,
    /// An AVL executable (default: `avl` on PATH, else optvl).
    pub avl: Option<PathBuf>,
    /// Python with optvl (default: python3 on PATH).
    pub python: Option<PathBuf>,
    /// Longest one external session may run, s, in (0, 86400].
    pub timeout_s: f64,
}

impl Tools {
    fn timeout(&self) -> Result<Duration> {
        if !(self.timeout_s > 0.0 && self.timeout_s <= 86_400.0) {
            bail!("--timeout {} s outside (0, 86400]", self.timeout_s);
        }
        Ok(Duration::from_secs_f64(self.timeout_s))
    }
}

/// Where a run keeps its program runs and their cache.
#[derive(Debug, Clone)]
pub struct Dirs {
    pub work: PathBuf,
    pub cache: PathBuf,
}

/// Everything the pipeline computed, before anything is written.
#[derive(Debug)]
pub struct Built {
    pub name: String,
    pub tables: AeroTables,
    /// The wing's profile drag strip by strip beside the buildup's, and the loiter
    /// point's breakdown (None where AVL gave no strips).
    pub profile: Option<profile::ProfileTable>,
    /// Which of the two the trimmed CD table holds.
    pub viscous: Viscous,
    pub weight_n: f64,
    pub reference_area_m2: f64,
    pub mac_m: f64,
    pub span_m: f64,
    /// The vehicle bundle (`bundle.bin`) and its readable twin (`bundle.json`).
    pub bundle: Vec<u8>,
    pub twin: serde_json::Value,
    /// Mass, neutral point, margins, derivatives, modes, drag fits, sea-level stall.
    pub headline: serde_json::Value,
    /// `provenance.toml`.
    pub provenance: String,
    /// The root section's airfoil and its polars, for the charts.
    pub root_airfoil: String,
    pub root_polars: Vec<Polar>,
    /// External runs taken from the cache, and in all.
    pub hits: usize,
    pub runs: usize,
    pub notes: Vec<String>,
    /// Wall time of each stage, s, in order (Xfoil's overlaps the parasite drag's and
    /// AVL's, so they add up to more than the build's).
    pub timings: Vec<(&'static str, f64)>,
}

/// A sea-level day at −30 °C (−45 K from standard), the coldest row of the stall table:
/// its kinematic viscosity (1.08e-5 m²/s) is below the standard air's anywhere the
/// atmosphere model reaches (1.35e-5 at −1000 m), and a cold day's at sea level reads
/// past that: from +2.7 °C down, the robustness studies' cold days fell outside the
/// table.
pub const COLD_DAY_OFFSET_K: f64 = -45.0;

/// The air of every row of the stall and CLmax table, in increasing kinematic viscosity:
/// the cold sea-level day, then the standard air of each of [`STALL_ALTITUDES_M`].
pub fn stall_airs() -> Result<Vec<AirAt>> {
    let mut airs = vec![air_with(0.0, COLD_DAY_OFFSET_K)?];
    for &h in &STALL_ALTITUDES_M {
        airs.push(air_at(h)?);
    }
    Ok(airs)
}

/// The standard atmosphere at an altitude (m), as the stages use it.
pub fn air_at(altitude_m: f64) -> Result<AirAt> {
    air_with(altitude_m, 0.0)
}

/// The atmosphere at an altitude (m) on a day `offset_k` from standard.
pub fn air_with(altitude_m: f64, offset_k: f64) -> Result<AirAt> {
    let a = atmosphere::air(Scalar::of(altitude_m), Scalar::of(offset_k))
        .map_err(|e| anyhow!("atmosphere: {e}"))?;
    Ok(AirAt {
        altitude_m,
        temperature_offset_k: offset_k,
        density: a.density_kg_m3.to_f64(),
        nu: a.kinematic_viscosity_m2_s.to_f64(),
    })
}

/// Stage 1: geometry, packing and mass, and AVL's deck and mass file.
#[derive(Debug)]
pub struct Geometry {
    pub prep: Prepared,
    pub weight_n: f64,
    pub area_m2: f64,
    pub mac_m: f64,
    /// The air of the reference altitude.
    pub reference: AirAt,
}

pub fn prepare(ac: &Aircraft, s: &Settings) -> Result<Geometry> {
    let reference = air_at(s.reference_altitude_m)?;
    let prep = tailless_analyses::aero::vlm::prepare(ac, reference.density, s.resolution.lattice)?;
    Ok(Geometry {
        weight_n: prep.mass.mass_kg * G,
        area_m2: prep.planform.area_m2,
        mac_m: prep.planform.mac_m,
        prep,
        reference,
    })
}

/// Stage 3: the parasite-drag buildup and its fit over the polars' Reynolds numbers.
pub fn parasite(ac: &Aircraft, s: &Settings) -> Result<(Buildup, Cd0Fit)> {
    let parasite =
        Buildup::of_wing(&ac.wing, s.laminar_fraction, s.extra_cd0)?.with_bodies(&ac.bodies);
    let fit = parasite.fit(&POLAR_REYNOLDS)?;
    Ok((parasite, fit))
}

/// One line for the stages, and under it one for a stage's own runs.
#[derive(Debug)]
pub struct Progress {
    bars: MultiProgress,
    stages: ProgressBar,
}

impl Progress {
    fn new(stages: u64, quiet: bool) -> Self {
        let bars = if quiet {
            MultiProgress::with_draw_target(indicatif::ProgressDrawTarget::hidden())
        } else {
            MultiProgress::new()
        };
        let stages = bars.add(
            ProgressBar::new(stages).with_style(
                ProgressStyle::with_template("{prefix} [{pos}/{len}] {msg} {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            ),
        );
        stages.set_prefix("tables");
        Self { bars, stages }
    }

    fn stage(&self, what: &'static str) {
        self.stages.set_message(what);
    }

    fn done(&self) {
        self.stages.inc(1);
    }

    /// A bar for `n` runs of one stage.
    fn runs(&self, n: usize, template: &str) -> ProgressBar {
        self.bars.add(ProgressBar::new(n as u64).with_style(
            ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
        ))
    }
}

/// Runs (or takes from the cache) every stage, in order, with an AVL of its own.
pub fn build(ac: &Aircraft, drive: &Drive, s: &Settings) -> Result<Built> {
    s.check()?;
    let mut avl = AvlSession::new(s.tools.avl_backend()?, false);
    build_with(ac, drive, s, &mut avl)
}

/// [`build`] with the AVL given: a study passes one long-lived session per worker.
pub fn build_with(
    ac: &Aircraft,
    drive: &Drive,
    s: &Settings,
    avl: &mut AvlSession,
) -> Result<Built> {
    s.check()?;
    let dirs = Dirs {
        work: s.out.join("work"),
        cache: s.cache.clone().unwrap_or_else(|| s.out.join("cache")),
    };
    let timeout = s.tools.timeout()?;
    let progress = Progress::new(7, s.quiet);
    let mut clock = Clock::start();

    progress.stage("geometry, packing, mass, decks");
    let geometry = prepare(ac, s)?;
    geometry.prep.input.write(&dirs.work.join("avl"))?;
    progress.done();
    clock.lap("geometry");
    // The buildup checks its settings: before any program, not beside them.
    let t = std::time::Instant::now();
    let (parasite, cd0_fit) = parasite(ac, s)?;
    let parasite_s = t.elapsed().as_secs_f64();

    // The section polars, the parasite drag and the AVL sweeps need only the geometry:
    // Xfoil runs beside AVL, not before it (a cold design's two long waits, overlapped).
    progress.stage("Xfoil polars, parasite drag, AVL sweeps");
    let (sections, sweeps) = std::thread::scope(|scope| {
        let (checked, xfoil_found) = std::sync::mpsc::channel();
        let xfoil = scope.spawn(|| {
            let t = std::time::Instant::now();
            let r = section_polars(ac, s.polars, &s.tools, timeout, &dirs, &progress, checked);
            (r, t.elapsed().as_secs_f64())
        });
        // AVL only once Xfoil is there (or not needed): a missing Xfoil is said at once,
        // not after AVL's cases.
        let go = xfoil_found.recv().is_ok();
        let t = std::time::Instant::now();
        let sweeps = if go {
            avl_sweeps(avl, &s.resolution, &geometry, &dirs)
        } else {
            Err(anyhow!("AVL not run: the section polars failed"))
        };
        let avl_s = t.elapsed().as_secs_f64();
        let xfoil = xfoil
            .join()
            .unwrap_or_else(|_| (Err(anyhow!("the Xfoil stage panicked")), 0.0));
        clock.overlapped(&[("xfoil", xfoil.1), ("parasite", parasite_s), ("avl", avl_s)]);
        (xfoil.0, sweeps)
    });
    // Errors in stage order: a study records the first stage that failed.
    let sections = sections?;
    let sweeps = sweeps?;
    for _ in 0..3 {
        progress.done();
    }

    progress.stage("Xfoil polars of the controls deflected");
    // Only where the trimmed table is to hold the strips' drag: they are five times the
    // plain polars' sessions, and the slowest (a deflected flap at low Re).
    let (controls, flap_runs) = match s.viscous {
        Viscous::Strips => {
            flaps::control_polars(ac, &sweeps.trimmed, &s.tools, timeout, &dirs, &progress)?
        }
        Viscous::Buildup => (vec![], flaps::Runs::default()),
    };
    progress.done();
    clock.lap("xfoil_controls");

    progress.stage("stall and CLmax");
    let mut notes = sections.notes.clone();
    notes.extend(flap_runs.notes.iter().cloned());
    let stall = stall_table(s, &geometry, &sweeps, &sections.clmax, &mut notes)?;
    progress.done();
    clock.lap("stall");

    progress.stage("vehicle bundle");
    let a = assemble(
        s, ac, drive, &geometry, &sections, &controls, parasite, cd0_fit, &sweeps, stall, notes,
    )?;
    let provenance = provenance::text(
        s,
        ac,
        drive,
        &geometry,
        &sweeps.backend,
        &sections.xfoil_tools.join(", "),
    )?;
    progress.done();
    clock.lap("bundle");
    progress.stages.finish_and_clear();
    Ok(Built {
        name: ac.name.clone(),
        weight_n: geometry.weight_n,
        reference_area_m2: geometry.area_m2,
        mac_m: geometry.mac_m,
        span_m: geometry.prep.planform.span_m,
        root_airfoil: sections.root_airfoil(),
        root_polars: sections.root_polars(),
        hits: sections.hits + sweeps.hits + flap_runs.hits,
        runs: sections.runs + 1 + flap_runs.runs,
        tables: a.tables,
        profile: a.profile,
        viscous: s.viscous,
        bundle: a.bundle,
        twin: a.twin,
        headline: a.headline,
        notes: a.notes,
        provenance,
        timings: clock.laps,
    })
}

/// Wall time between laps.
struct Clock {
    last: std::time::Instant,
    laps: Vec<(&'static str, f64)>,
}

impl Clock {
    fn start() -> Self {
        Self {
            last: std::time::Instant::now(),
            laps: vec![],
        }
    }

    fn lap(&mut self, what: &'static str) {
        let now = std::time::Instant::now();
        self.laps.push((what, (now - self.last).as_secs_f64()));
        self.last = now;
    }

    /// Stages that ran at once, each with its own wall time; the next lap starts now.
    fn overlapped(&mut self, stages: &[(&'static str, f64)]) {
        self.laps.extend_from_slice(stages);
        self.last = std::time::Instant::now();
    }
}

fn real(v: f64) -> Real {
    Real::of(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The parasite stage takes the aircraft file's bodies: the ITU wing with a pod
    /// described adds the pod's buildup (worked by hand in the analyses' tests) on top of
    /// the wing's and the blanket term, and the CD0 fit follows the sum as closely.
    #[test]
    fn the_parasite_stage_adds_the_files_bodies() {
        let dir = tempfile::tempdir().unwrap();
        let root =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tables/itu-tailless");
        std::fs::copy(root.join("mh78.dat"), dir.path().join("mh78.dat")).unwrap();
        let text = std::fs::read_to_string(root.join("aircraft.toml")).unwrap();
        let with = format!(
            "{text}\n[[body]]\nname = \"pod\"\nlength = \"0.45 m\"\ndiameter = \"0.1 m\"\n"
        );
        let path = dir.path().join("a.toml");
        let settings = || Settings {
            out: dir.path().join("out"),
            reference_altitude_m: 0.0,
            laminar_fraction: 0.5,
            extra_cd0: 0.004,
            stall_reynolds: tailless_analyses::aero::tables::StallReynolds::Mac,
            viscous: Viscous::Buildup,
            polars: PolarExtent::Whole,
            resolution: Resolution::TABLES,
            cache: None,
            quiet: true,
            tools: Tools {
                xfoil: None,
                avl: None,
                python: None,
                timeout_s: 60.0,
            },
        };
        std::fs::write(&path, &text).unwrap();
        let plain = Aircraft::load(&path).unwrap();
        let (bare, bare_fit) = parasite(&plain, &settings()).unwrap();
        std::fs::write(&path, with).unwrap();
        let podded = Aircraft::load(&path).unwrap();
        let (b, fit) = parasite(&podded, &settings()).unwrap();
        let re = 4e5;
        let pod: f64 = b.body_cd0(re).map(|x| x.1).sum();
        assert!(pod > 9e-4 && pod < 1.2e-3, "{pod}");
        assert!((b.cd0(re) - bare.cd0(re) - pod).abs() < 1e-15);
        assert!((b.cd0(re) - b.wing_cd0(re) - pod - 0.004).abs() < 1e-15);
        // The pod's own power law is close to the wing's: the fit no worse for it.
        assert!(
            fit.max_rel_error < bare_fit.max_rel_error + 1e-3,
            "{fit:?} {bare_fit:?}"
        );
    }
}
