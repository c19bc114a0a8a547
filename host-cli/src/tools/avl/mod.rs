//! AVL (Drela & Youngren): the deck from an aircraft ([`deck`]), cases run many per
//! process, results as types. Backends: an `avl` executable (stdin commands; its `FT`,
//! `ST` and eigenvalue listings are parsed by [`parse`]) or, when there is none, the
//! `optvl` Python package (the same Fortran) through `optvl_bridge.py`, which reads the
//! same `.avl` and `.mass` files and answers in JSON.

pub mod deck;
mod executable;
pub mod parse;

use super::Program;
use anyhow::{Context, Result, anyhow, bail};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The bridge script, written beside each deck (and part of every AVL cache key).
pub const BRIDGE: &str = include_str!("optvl_bridge.py");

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
    /// (y of the strip's leading edge m, chord m, cl) along the starboard wing.
    pub strips: Vec<(f64, f64, f64)>,
    #[serde(default)]
    pub eigenvalues: Vec<(f64, f64)>,
}

#[derive(Debug, Deserialize)]
struct BridgeCase {
    #[serde(default)]
    error: Option<String>,
    #[serde(flatten)]
    solution: Option<Solution>,
}

#[derive(Debug, Deserialize)]
struct BridgeReply {
    optvl_version: String,
    cases: Vec<BridgeCase>,
}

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

    /// Runs every case on the deck and mass file in `dir` in one process.
    pub fn run(&self, dir: &Path, deck: &str, mass: Option<&str>, cases: &[Case]) -> Result<Batch> {
        match self {
            Backend::Executable(avl) => executable::run(avl, dir, deck, mass, cases),
            Backend::Optvl(python) => {
                std::fs::write(dir.join("optvl_bridge.py"), BRIDGE)?;
                let req = serde_json::json!({ "geometry": deck, "mass": mass, "cases": cases });
                let mut p = python.clone();
                p.wrapper = vec![python.executable.clone().into_os_string()];
                p.executable = PathBuf::from("optvl_bridge.py");
                let run = p.session(dir, "optvl", &req.to_string())?;
                let text = std::fs::read_to_string(&run.stdout_path).unwrap_or_default();
                let stderr = std::fs::read_to_string(&run.stderr_path).unwrap_or_default();
                if stderr.contains("No module named 'optvl'") {
                    bail!(
                        "optvl is not installed for {} (pip install optvl), and no avl executable is on PATH",
                        python.executable.display()
                    );
                }
                let reply: BridgeReply = serde_json::from_str(&text).with_context(|| {
                    format!(
                        "optvl bridge gave no JSON (exit {:?}); see {}",
                        run.exit_code,
                        run.stderr_path.display()
                    )
                })?;
                if reply.cases.len() != cases.len() {
                    bail!(
                        "optvl bridge answered {} of {} cases",
                        reply.cases.len(),
                        cases.len()
                    );
                }
                let results = reply
                    .cases
                    .into_iter()
                    .map(|c| match (c.error, c.solution) {
                        (Some(e), _) => Err(e),
                        (None, Some(s)) => Ok(s),
                        (None, None) => Err("no result".into()),
                    })
                    .collect();
                Ok(Batch {
                    results,
                    backend: format!("optvl {}", reply.optvl_version),
                    work_dir: dir.to_path_buf(),
                })
            }
        }
    }
}
