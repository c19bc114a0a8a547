//! AVL (Drela & Youngren): the deck from an aircraft ([`deck`]), cases run many per
//! process, results as types. Backends: an `avl` executable (stdin commands; its `FT`,
//! `ST` and eigenvalue listings are parsed by [`parse`]) or, when there is none, the
//! `optvl` Python package (the same Fortran) through `optvl_bridge.py`, which reads the
//! same `.avl` and `.mass` files and answers in JSON.
//!
//! Both give the same answers in the same form: forces on the trailing vortex legs
//! included (stock AVL's default, pinned in both), derivatives under one set of names
//! ([`derivatives`]), eigenvalues named and ordered by mode ([`modes`]). Which backend,
//! which version and which precision made a result travel with it ([`Identity`]).

pub mod deck;
pub mod derivatives;
mod executable;
pub mod modes;
pub mod parse;
mod session;

pub use session::AvlSession;

use super::Program;
use anyhow::{Context, Result, anyhow, bail};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The bridge script, written beside each deck (and part of every AVL cache key).
pub const BRIDGE: &str = include_str!("optvl_bridge.py");

/// What AVL reads for one design, held in memory: the deck with the airfoil files it
/// names, and the mass file. The backends write them into the run's directory, where the
/// program reads them and a person can inspect them; nothing reads them back.
#[derive(Debug, Clone)]
pub struct Input {
    pub deck: deck::Deck,
    pub mass: Option<String>,
}

impl Input {
    /// The deck's name in the run's directory.
    pub const DECK_FILE: &'static str = "aircraft.avl";
    /// The mass file's name in the run's directory.
    pub const MASS_FILE: &'static str = "aircraft.mass";

    /// Writes the deck, its airfoils and the mass file into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        std::fs::write(dir.join(Self::DECK_FILE), &self.deck.avl)?;
        for (name, text) in &self.deck.airfoils {
            std::fs::write(dir.join(name), text)?;
        }
        if let Some(m) = &self.mass {
            std::fs::write(dir.join(Self::MASS_FILE), m)?;
        }
        Ok(())
    }

    fn mass_file(&self) -> Option<&'static str> {
        self.mass.as_ref().map(|_| Self::MASS_FILE)
    }
}

/// One flight condition to solve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    pub name: String,
    /// "trim": steady flight at `cl` (level, banked by `bank_deg`, or climbing: the CL
    /// carries W·cosγ/cosφ), pitch by the elevon, roll by the aileron, yaw by sideslip;
    /// "alpha": stick fixed at `alpha_deg` with the controls given.
    pub kind: &'static str,
    pub velocity: f64,
    pub density: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cl: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_deg: Option<f64>,
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub controls: BTreeMap<String, f64>,
    /// Bank angle of a trimmed turn, deg (0: wings level).
    #[serde(skip_serializing_if = "is_zero")]
    pub bank_deg: f64,
    pub eigen: bool,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Case {
    pub fn trim(name: &str, velocity: f64, density: f64, cl: f64, eigen: bool) -> Self {
        Case {
            name: name.into(),
            kind: "trim",
            velocity,
            density,
            cl: Some(cl),
            alpha_deg: None,
            controls: BTreeMap::new(),
            bank_deg: 0.0,
            eigen,
        }
    }

    pub fn alpha(name: &str, velocity: f64, density: f64, alpha_deg: f64) -> Self {
        Case {
            name: name.into(),
            kind: "alpha",
            velocity,
            density,
            cl: None,
            alpha_deg: Some(alpha_deg),
            controls: BTreeMap::new(),
            bank_deg: 0.0,
            eigen: false,
        }
    }
}

/// AVL's answer for one case. Angles in degrees, as AVL gives them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    pub alpha_deg: f64,
    #[serde(default)]
    pub beta_deg: f64,
    pub cl: f64,
    /// Induced drag from the surface forces, and from the Trefftz plane.
    pub cdi: f64,
    pub cdff: f64,
    pub cm: f64,
    pub e: f64,
    pub controls: BTreeMap<String, f64>,
    pub xnp_m: f64,
    pub static_margin: f64,
    /// Stability-axis derivatives (per rad) and control derivatives (per degree).
    pub derivatives: BTreeMap<String, f64>,
    /// (y of the strip's leading edge m, chord m, cl, width m) along the starboard wing.
    pub strips: Vec<(f64, f64, f64, f64)>,
    /// Every eigenvalue (1/s), in the order of `modes` (a pair as +i, then −i).
    #[serde(default)]
    pub eigenvalues: Vec<(f64, f64)>,
    /// The eigenvalues named by mode: short period, phugoid, roll, spiral, Dutch roll.
    #[serde(default)]
    pub modes: Vec<modes::Mode>,
}

/// One case as the bridge answers it: optvl's own derivative names, and each eigenvalue
/// with its eigenvector's magnitudes.
#[derive(Debug, Deserialize)]
struct BridgeSolution {
    alpha_deg: f64,
    #[serde(default)]
    beta_deg: f64,
    cl: f64,
    cdi: f64,
    cdff: f64,
    cm: f64,
    e: f64,
    controls: BTreeMap<String, f64>,
    xnp_m: f64,
    static_margin: f64,
    derivatives: BTreeMap<String, f64>,
    strips: Vec<(f64, f64, f64, f64)>,
    #[serde(default)]
    eigen: Vec<(f64, f64, [f64; 12])>,
}

#[derive(Debug, Deserialize)]
struct BridgeCase {
    #[serde(default)]
    error: Option<String>,
    #[serde(flatten)]
    solution: Option<BridgeSolution>,
}

#[derive(Debug, Deserialize)]
struct BridgeReply {
    optvl_version: String,
    #[serde(default)]
    trailing_legs: bool,
    controls: Vec<String>,
    cases: Vec<BridgeCase>,
}

impl BridgeSolution {
    fn solution(self, controls: &[String]) -> Solution {
        let modes = modes::named(self.eigen.iter().map(|&(re, im, m)| (re, im, Some(m))));
        Solution {
            alpha_deg: self.alpha_deg,
            beta_deg: self.beta_deg,
            cl: self.cl,
            cdi: self.cdi,
            cdff: self.cdff,
            cm: self.cm,
            e: self.e,
            controls: self.controls,
            xnp_m: self.xnp_m,
            static_margin: self.static_margin,
            derivatives: derivatives::from_optvl(&self.derivatives, controls),
            strips: self.strips,
            eigenvalues: modes::eigenvalues(&modes),
            modes,
        }
    }
}

/// Which AVL, of which version and precision, and how it was set: part of every cache
/// key, so a result is never taken for another backend's.
#[derive(Debug, Clone, PartialEq)]
pub struct Identity {
    /// e.g. `AVL 3.40 executable /usr/local/bin/avl` or `optvl 2.5.0 (python3 …)`.
    pub name: String,
    /// `double` for optvl; for an executable, what is known of its build.
    pub precision: &'static str,
    /// The executable's trailing-leg setting before tailless pins it (None: optvl, or an
    /// AVL that does not say).
    pub trailing_legs_default: Option<bool>,
}

impl Identity {
    /// The text that enters cache keys.
    pub fn key(&self) -> String {
        format!(
            "{} | {} | trailing legs {:?}",
            self.name, self.precision, self.trailing_legs_default
        )
    }
}

/// What is known of an executable's precision: its builds are single precision as
/// shipped, but nothing in its output says so.
pub const EXECUTABLE_PRECISION: &str = "as built (stock AVL 3.40: single)";

/// Which AVL runs the cases.
#[derive(Debug, Clone)]
pub enum Backend {
    /// An `avl` executable, fed OPER commands on stdin; its listings are parsed.
    Executable(Program),
    /// The optvl package through the bridge, run by this Python.
    Optvl(Program),
}

/// Results of a batch, in the order asked, and what ran them.
#[derive(Debug, Clone)]
pub struct Batch {
    pub results: Vec<Result<Solution, String>>,
    pub backend: String,
    pub precision: &'static str,
    pub work_dir: PathBuf,
}

impl Backend {
    /// An `avl` executable when given or on PATH, else optvl under `python3`.
    pub fn choose(
        avl: Option<PathBuf>,
        python: Option<PathBuf>,
        timeout: Duration,
    ) -> Result<Self> {
        match avl.or_else(|| super::on_path("avl")) {
            Some(exe) => Ok(Backend::Executable(Program {
                name: "AVL",
                executable: exe,
                wrapper: vec![],
                timeout,
            })),
            None => Self::find(python, timeout),
        }
    }

    /// optvl under `python3` (or the Python given).
    pub fn find(python: Option<PathBuf>, timeout: Duration) -> Result<Self> {
        let py = python
            .or_else(|| super::on_path("python3"))
            .ok_or_else(|| anyhow!("no python3 on PATH for the optvl bridge"))?;
        Ok(Backend::Optvl(Program {
            name: "AVL (optvl)",
            executable: py,
            wrapper: vec![],
            timeout,
        }))
    }

    /// Which AVL this is (a short probe session for an executable: its banner and its
    /// trailing-leg default, on `input`'s deck written into `dir`; for optvl, its
    /// version).
    pub fn identify(&self, dir: &Path, input: &Input) -> Result<Identity> {
        match self {
            Backend::Executable(avl) => {
                input.write(dir)?;
                executable::identify(avl, dir, Input::DECK_FILE)
            }
            Backend::Optvl(python) => {
                // The installed distribution's version, read without importing optvl:
                // its import (numpy, its Fortran) is most of a probe's 0.4 s, and the
                // bridge imports it again for the cases.
                let run = python.session(dir, "optvl_probe", OPTVL_VERSION_PROBE)?;
                let out = std::fs::read_to_string(&run.stdout_path).unwrap_or_default();
                if let Some(e) = optvl_missing(python, &run) {
                    return Err(e);
                }
                let version = out
                    .lines()
                    .find_map(|l| l.strip_prefix("optvl "))
                    .map(str::trim)
                    .filter(|_| run.exit_code == Some(0))
                    .ok_or_else(|| {
                        anyhow!(
                            "cannot import optvl under {}: {}",
                            python.executable.display(),
                            run.last_words()
                        )
                    })?;
                Ok(Identity {
                    name: format!("optvl {version} ({})", python.executable.display()),
                    precision: OPTVL_PRECISION,
                    trailing_legs_default: None,
                })
            }
        }
    }

    /// Runs every case on the deck and mass file in `dir` in one process.
    pub fn run(&self, dir: &Path, input: &Input, cases: &[Case]) -> Result<Batch> {
        let id = self.identify(dir, input)?;
        self.run_as(&id, dir, input, cases)
    }

    /// [`Backend::run`] for a backend already identified.
    pub fn run_as(
        &self,
        id: &Identity,
        dir: &Path,
        input: &Input,
        cases: &[Case],
    ) -> Result<Batch> {
        input.write(dir)?;
        let (deck, mass) = (Input::DECK_FILE, input.mass_file());
        match self {
            Backend::Executable(avl) => {
                let controls = executable::control_names(&input.deck.avl);
                executable::run(avl, id, dir, deck, mass, &controls, cases)
            }
            Backend::Optvl(python) => optvl_run(python, dir, deck, mass, cases),
        }
    }
}

/// optvl computes in double precision.
const OPTVL_PRECISION: &str = "double";

/// Prints `optvl VERSION` from the package's metadata, or says on stderr, as a failed
/// import would, that there is no optvl.
const OPTVL_VERSION_PROBE: &str = "from importlib.metadata import version, PackageNotFoundError
import sys
try:
    print('optvl', version('optvl'))
except PackageNotFoundError:
    sys.exit(\"No module named 'optvl'\")
";

/// The error for a Python that has no optvl, when its session says so.
fn optvl_missing(python: &Program, run: &super::Session) -> Option<anyhow::Error> {
    let stderr = std::fs::read_to_string(&run.stderr_path).unwrap_or_default();
    stderr.contains("No module named 'optvl'").then(|| {
        anyhow!(
            "optvl is not installed for {} (pip install optvl), and no avl executable is on PATH",
            python.executable.display()
        )
    })
}

/// The cases through the optvl bridge, in one Python process.
fn optvl_run(
    python: &Program,
    dir: &Path,
    deck: &str,
    mass: Option<&str>,
    cases: &[Case],
) -> Result<Batch> {
    std::fs::write(dir.join("optvl_bridge.py"), BRIDGE)?;
    let req = serde_json::json!({ "geometry": deck, "mass": mass, "cases": cases });
    let mut p = python.clone();
    p.wrapper = vec![python.executable.clone().into_os_string()];
    p.executable = PathBuf::from("optvl_bridge.py");
    let run = p.session(dir, "optvl", &req.to_string())?;
    if let Some(e) = optvl_missing(python, &run) {
        return Err(e);
    }
    let text = std::fs::read_to_string(&run.stdout_path).unwrap_or_default();
    let reply: BridgeReply = serde_json::from_str(&text).with_context(|| {
        format!(
            "optvl bridge gave no JSON (exit {}): {}; see {}",
            run.status(),
            run.last_words(),
            run.stderr_path.display()
        )
    })?;
    if let Some(f) = run.failure("the optvl bridge") {
        bail!("{f}");
    }
    batch_of(reply, dir, cases)
}

/// A bridge's reply as a batch, checked: trailing legs on, one answer per case.
fn batch_of(reply: BridgeReply, dir: &Path, cases: &[Case]) -> Result<Batch> {
    if !reply.trailing_legs {
        bail!("optvl did not take LTRFORCE = .TRUE. (forces on the trailing legs)");
    }
    if reply.cases.len() != cases.len() {
        bail!(
            "optvl bridge answered {} of {} cases",
            reply.cases.len(),
            cases.len()
        );
    }
    let controls = reply.controls;
    let results = reply
        .cases
        .into_iter()
        .map(|c| match (c.error, c.solution) {
            (Some(e), _) => Err(e),
            (None, Some(s)) => Ok(s.solution(&controls)),
            (None, None) => Err("no result".into()),
        })
        .collect();
    Ok(Batch {
        results,
        backend: format!("optvl {}", reply.optvl_version),
        precision: OPTVL_PRECISION,
        work_dir: dir.to_path_buf(),
    })
}
