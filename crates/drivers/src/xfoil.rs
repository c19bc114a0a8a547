//! Driving Xfoil (Debian's 6.99): one session per polar — load the airfoil, viscous at
//! one Reynolds and Mach number, `PACC` into a polar file, then α swept outward from 0°
//! (up, a fresh boundary layer, down), so each point starts from a converged neighbour.
//! The session is a conversation ([`conversation`]): each point's answer is read before
//! the next is asked, so a point that does not converge costs at most
//! [`ITERATIONS_PER_ATTEMPT`] and is tried again from the next converged neighbour on
//! its other side (see `sweep`). Points that never converge are absent from the polar
//! and reported as skipped.
//!
//! Debian's Xfoil traps floating-point exceptions and dies with graphics off, so it runs
//! with graphics on, on this process's one virtual display ([`crate::display`]) unless
//! `DISPLAY` is set.

mod conversation;

pub use conversation::{Answer, prompt_end};

use super::Program;
use anyhow::{Context, Result, anyhow, bail};
use conversation::Conversation;
use std::path::{Path, PathBuf};
use std::time::Duration;
use tailless_formats::polar::{Polar, parse_pacc};

/// Newton iterations (Xfoil's `ITER`) one attempt at a point may take. Points from a
/// converged neighbour 0.5° away take 4–10 on the ITU aircraft's MH 78 (up to 32 near
/// stall); one that has not converged in 30 rarely does in 200, which the scripted
/// sessions this replaced spent on it, half of a polar's time at Re 1e5–2.25e5.
pub const ITERATIONS_PER_ATTEMPT: usize = 30;

/// Points in a row not converged after which the boundary layer starts afresh: past
/// that, the sweep is only carrying a broken one along.
const FAILURES_BEFORE_RESTART: usize = 3;

/// How this driver sweeps, for cache keys: a polar cached from another way of sweeping
/// is not this one's (the points that converge differ).
pub fn sweep_identity() -> String {
    format!("conversation iter{ITERATIONS_PER_ATTEMPT} restart{FAILURES_BEFORE_RESTART}")
}

/// Xfoil and how to run it.
#[derive(Debug, Clone)]
pub struct Xfoil {
    pub program: Program,
    /// The Xvfb to start the shared virtual display with, when there is no `DISPLAY`.
    pub xvfb: Option<PathBuf>,
}

/// One polar to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarRequest {
    pub reynolds: f64,
    pub mach: f64,
    /// e^N amplification at which the boundary layer goes turbulent.
    pub ncrit: f64,
    /// Transition forced at these chord fractions of the upper and lower surfaces, if
    /// free transition has not come first (1: free).
    pub xtr_top: f64,
    pub xtr_bottom: f64,
    /// A plain flap (elevon, aileron) deflected by Xfoil's `GDES` `FLAP` before the run.
    pub flap: Option<Flap>,
    /// α values, degrees (any order; swept outward from the one nearest 0).
    pub alphas_deg: Vec<f64>,
    /// Ends the sweep up once it is this many degrees past the highest cl converged so
    /// far: past the first stall only clmax was wanted, and the stalled points are
    /// where Xfoil spends most (half of a polar's Newton iterations at Re 1e5–2.25e5).
    /// `None`: every α is asked.
    pub past_stall_deg: Option<f64>,
    /// Going up, first every this many α of the list, each from the last, to the first
    /// stall; then from a fresh boundary layer one such step below the highest of them,
    /// every α. Below that the flow is attached and Xfoil's answer is the same however
    /// it is reached (cl, cd and cm to the printed digits on MH 78 at the seven Reynolds
    /// numbers of a bundle, from 1° and 2° steps and from a fresh boundary layer at
    /// 4°–14.5°), so the points not asked there are ones clmax does not need. The
    /// coarse rows from where the fine pass starts are dropped. `None` or 1: every α.
    pub coarse_every: Option<usize>,
}

/// A trailing-edge flap: hinge at `hinge_x` of the chord, midway through the thickness
/// there, deflected `deflection_deg` (positive trailing edge down, as AVL's controls).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flap {
    pub hinge_x: f64,
    pub deflection_deg: f64,
}

/// A computed polar, the α values given up on, and where its files are.
#[derive(Debug, Clone)]
pub struct PolarRun {
    pub polar: Polar,
    /// α asked and not converged (those left unasked past the stall are not among them).
    pub skipped_alphas_deg: Vec<f64>,
    /// Xfoil's Newton iterations over the session, failed attempts included.
    pub iterations: usize,
    pub work_dir: PathBuf,
    /// The program as its banner names it, and its path: "XFOIL Version 6.99 (/usr/bin/xfoil)".
    pub program: String,
}

impl Xfoil {
    /// `xfoil` from `configured` or PATH, on a virtual display when there is no `DISPLAY`.
    pub fn find(configured: Option<PathBuf>, timeout: Duration) -> Result<Self> {
        let exe = configured
            .or_else(|| super::on_path("xfoil"))
            .ok_or_else(|| anyhow!("no xfoil on PATH (Debian: apt-get install xfoil xvfb)"))?;
        if !exe.is_file() {
            bail!("cannot start Xfoil: {} is not a file", exe.display());
        }
        let xvfb = if std::env::var_os("DISPLAY").is_some() {
            None
        } else {
            Some(super::on_path("Xvfb").ok_or_else(|| {
                anyhow!("xfoil needs a display: install xvfb (Debian: apt-get install xvfb) or set DISPLAY")
            })?)
        };
        Ok(Xfoil {
            program: Program {
                name: "Xfoil",
                executable: exe,
                wrapper: vec![],
                timeout,
            },
            xvfb,
        })
    }

    /// Runs one polar of the airfoil file (Selig or Lednicer coordinates) in `dir`.
    pub fn polar(&self, airfoil: &Path, req: &PolarRequest, dir: &Path) -> Result<PolarRun> {
        if !(req.reynolds >= 1e3 && req.reynolds <= 1e8) {
            bail!("Reynolds number {} outside 1e3..1e8", req.reynolds);
        }
        if !(0.0..0.9).contains(&req.mach) {
            bail!("Mach number {} outside [0, 0.9)", req.mach);
        }
        if !(0.1..=20.0).contains(&req.ncrit) {
            bail!("Ncrit {} outside [0.1, 20]", req.ncrit);
        }
        if let Some(f) = req.flap
            && !((0.3..=0.98).contains(&f.hinge_x) && f.deflection_deg.abs() <= 30.0)
        {
            bail!(
                "flap hinge at {} of the chord (allowed 0.3..0.98) deflected {}° (allowed ±30°)",
                f.hinge_x,
                f.deflection_deg
            );
        }
        for (name, x) in [("top", req.xtr_top), ("bottom", req.xtr_bottom)] {
            if !(0.0..=1.0).contains(&x) {
                bail!("forced transition ({name}) at {x} of the chord, outside [0, 1]");
            }
        }
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let local = dir.join("airfoil.dat");
        std::fs::copy(airfoil, &local)
            .with_context(|| format!("cannot copy {} into {}", airfoil.display(), dir.display()))?;
        let mut alphas = req.alphas_deg.clone();
        alphas.sort_by(f64::total_cmp);
        alphas.dedup();
        let (down, up): (Vec<f64>, Vec<f64>) = alphas.iter().partition(|&&a| a < 0.0);
        let down: Vec<f64> = down.into_iter().rev().collect();
        let Swept {
            polar,
            iterations,
            asked,
        } = self.sweep(dir, req, &up, &down)?;
        let have = |a: f64| polar.rows.iter().any(|r| (r.0 - a).abs() < 1e-3);
        let skipped: Vec<f64> = up
            .iter()
            .chain(&down)
            .copied()
            .filter(|&a| !have(a) && asked.contains(&a))
            .collect();
        let banner = std::fs::read_to_string(dir.join("run_stdout.txt"))
            .ok()
            .and_then(|t| {
                t.lines()
                    .find(|l| l.contains("XFOIL") && l.contains("Version"))
                    .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
            })
            .unwrap_or_else(|| "XFOIL".into());
        Ok(PolarRun {
            polar,
            skipped_alphas_deg: skipped,
            iterations,
            work_dir: dir.to_path_buf(),
            program: format!("{banner} ({})", self.program.executable.display()),
        })
    }

    /// A conversation with Xfoil in `dir`, on the shared virtual display if there is no
    /// `DISPLAY`.
    fn converse(&self, dir: &Path, header: &str) -> Result<Conversation> {
        const READY: &str = "Polar accumulation enabled";
        let display = match &self.xvfb {
            Some(xvfb) => Some(crate::display::shared(xvfb)?),
            None => None,
        };
        Conversation::start(&self.program, display.as_deref(), dir, "run", header, READY)
    }

    /// Both sweeps outward from 0° in one session (`up` ascending from the first α ≥ 0,
    /// `down` descending from the first below), each point from its converged neighbour.
    /// A point that fails is passed over; when the sweep next converges, the points
    /// passed over are run again from there, nearest first, approaching them from the
    /// other side (a stall's hysteresis often converges that way). After
    /// [`FAILURES_BEFORE_RESTART`] in a row the boundary layer starts afresh. With
    /// [`PolarRequest::coarse_every`], a coarse pass up to the stall comes first, and the
    /// sweep up starts from where it ends.
    fn sweep(&self, dir: &Path, req: &PolarRequest, up: &[f64], down: &[f64]) -> Result<Swept> {
        let file = "run.pol";
        let _ = std::fs::remove_file(dir.join(file)); // PACC appends to an old file
        let mut x = self.converse(dir, &Self::header(req, file))?;
        // (rows the coarse pass wrote, α the fine pass starts at)
        let mut coarse: Option<(usize, f64)> = None;
        let mut fine_up = up;
        if let Some(k) = req.coarse_every.filter(|&k| k > 1)
            && !up.is_empty()
        {
            let (start, rows) = coarse_pass(&mut x, up, k)?;
            coarse = Some((rows, up.get(start).copied().unwrap_or(0.0)));
            x.fresh_boundary_layer()?;
            fine_up = up.get(start..).unwrap_or(up);
        }
        for (k, seq) in [fine_up, down].into_iter().enumerate() {
            if k == 1 && !up.is_empty() && !seq.is_empty() {
                x.fresh_boundary_layer()?;
            }
            let mut passed: Vec<f64> = vec![];
            let mut in_a_row = 0;
            let mut peak: Option<(f64, f64)> = None; // (α, cl) of the highest cl going up
            for &a in seq {
                if let (0, Some(margin), Some((at, _))) = (k, req.past_stall_deg, peak)
                    && a > at + margin + 1e-9
                {
                    break;
                }
                let answer = x.alfa(a)?;
                higher(&mut peak, a, answer);
                if answer.converged {
                    in_a_row = 0;
                    if !passed.is_empty() {
                        for &b in passed.iter().rev() {
                            let again = x.alfa(b)?;
                            higher(&mut peak, b, again);
                            if !again.converged {
                                break;
                            }
                        }
                        passed.clear();
                        x.alfa(a)?; // back where the sweep goes on from
                    }
                } else {
                    passed.push(a);
                    in_a_row += 1;
                    if in_a_row >= FAILURES_BEFORE_RESTART {
                        x.fresh_boundary_layer()?;
                        in_a_row = 0;
                    }
                }
            }
        }
        let (iterations, asked) = (x.iterations, x.asked.clone());
        x.finish()?;
        let mut p = self.read_polar(dir, file, req, coarse)?;
        // A point run again (to go back, or after a restart) is in the file twice.
        let mut rows: Vec<(f64, f64, f64, f64)> = vec![];
        for r in p.rows {
            if !rows.iter().any(|q| (q.0 - r.0).abs() < 1e-3)
                && up.iter().chain(down).any(|&a| (r.0 - a).abs() < 1e-3)
            {
                rows.push(r);
            }
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        p.rows = rows;
        Ok(Swept {
            polar: p,
            iterations,
            asked,
        })
    }

    fn header(req: &PolarRequest, polar_file: &str) -> String {
        // GDES FLAP: hinge x, then 999 to give the hinge's y as a fraction of the
        // thickness (0.5), the deflection; EXEC makes the buffer airfoil the current one.
        let flap = req.flap.map_or_else(String::new, |f| {
            format!(
                "gdes\nflap\n{}\n999\n0.5\n{}\nexec\n\n",
                f.hinge_x, f.deflection_deg
            )
        });
        format!(
            "load airfoil.dat\n{flap}pane\noper\nvisc {}\nmach {}\nvpar\nn {}\nxtr {} {}\n\niter {ITERATIONS_PER_ATTEMPT}\npacc\n{polar_file}\n\n",
            req.reynolds, req.mach, req.ncrit, req.xtr_top, req.xtr_bottom
        )
    }

    /// The polar file, without the first `coarse.0` rows' at or above `coarse.1`: the
    /// coarse pass reached those by jumps up to the stall, where Xfoil's answer depends
    /// on the way there, and the fine pass has its own.
    fn read_polar(
        &self,
        dir: &Path,
        file: &str,
        req: &PolarRequest,
        coarse: Option<(usize, f64)>,
    ) -> Result<Polar> {
        let path = dir.join(file);
        let mut text = std::fs::read_to_string(&path).unwrap_or_default();
        if let Some((n, from)) = coarse {
            text = without_first_rows_from(&text, n, from);
        }
        match parse_pacc(&text, &path.display().to_string()) {
            Ok(p) => Ok(p),
            // Too few converged rows to parse is not fatal here: the caller reports them.
            Err(_) if text.contains("Re =") || text.is_empty() => Ok(Polar {
                name: String::new(),
                reynolds: req.reynolds,
                mach: req.mach,
                rows: vec![],
            }),
            Err(e) => Err(e),
        }
    }
}

/// `text` (a PACC polar file) without those of its first `n` rows whose α is `from` or
/// more.
fn without_first_rows_from(text: &str, n: usize, from: f64) -> String {
    let mut out = String::with_capacity(text.len());
    let (mut in_table, mut row) = (false, 0);
    for line in text.split_inclusive('\n') {
        let t = line.trim();
        if in_table && !t.is_empty() {
            let alpha = t
                .split_whitespace()
                .next()
                .and_then(|w| w.parse::<f64>().ok());
            row += 1;
            if row <= n && alpha.is_some_and(|a| a >= from - 1e-9) {
                continue;
            }
        }
        in_table |= t.starts_with("------");
        out.push_str(line);
    }
    out
}

/// What a session's sweep gave: the polar, Xfoil's Newton iterations, every α asked.
struct Swept {
    polar: Polar,
    iterations: usize,
    asked: Vec<f64>,
}

/// Up every `k`-th α of `up` from its first, each from the last, to the first stall (a
/// point not converged, or no higher than the one before). The index in `up` one coarse
/// step below the highest, where the fine pass starts (0 if none converged), and the
/// rows the pass added to the polar file (one per converged point).
fn coarse_pass(x: &mut Conversation, up: &[f64], k: usize) -> Result<(usize, usize)> {
    let (mut best, mut rows): (Option<(usize, f64)>, usize) = (None, 0);
    for i in (0..up.len()).step_by(k) {
        let Some(&a) = up.get(i) else { break };
        let answer = x.alfa(a)?;
        rows += usize::from(answer.converged);
        match (answer.converged, answer.cl) {
            (true, Some(cl)) if best.is_none_or(|b| cl > b.1) => best = Some((i, cl)),
            _ => break,
        }
    }
    Ok((best.map_or(0, |(i, _)| i.saturating_sub(k)), rows))
}

/// `peak` raised to (α, cl) if `answer` converged above it.
fn higher(peak: &mut Option<(f64, f64)>, alpha: f64, answer: Answer) {
    if let (true, Some(cl)) = (answer.converged, answer.cl)
        && peak.is_none_or(|p| cl > p.1)
    {
        *peak = Some((alpha, cl));
    }
}

/// The sweep against a stand-in Xfoil (a Python script answering as 6.99 does: its OPER
/// prompt, `rms:` lines, "Point added to stored polar" or "VISCAL:  Convergence failed",
/// `INIT` as a toggle, PACC rows), so the order of points asked is what is tested.
#[cfg(all(test, unix))]
mod sweep_tests {
    use super::*;

    const FAKE: &str = r#"#!/usr/bin/env python3
import sys, os
cfg = dict(kv.split("=") for kv in "CONFIG".split(";") if kv)
fail = [float(a) for a in cfg.get("FAKE_FAIL", "").split(",") if a]
from_above = [float(a) for a in cfg.get("FAKE_FROM_ABOVE", "").split(",") if a]
hang = cfg.get("FAKE_HANG")
peak = float(cfg.get("FAKE_PEAK", "90"))
later = float(cfg.get("FAKE_LATER", "90"))  # from here cl rises above the first peak
jumpy = "FAKE_JUMPY" in cfg  # past the peak, a point reached by a jump > 0.5° is 0.05 higher
def cl_at(a):
    if a >= later: return 0.1 * peak + 0.3 * (a - later + 1)
    if a <= peak: return 0.1 * a
    return 0.1 * peak - 0.2 * (a - peak) + (0.05 if jumpy and last is not None and abs(a - last) > 0.5 else 0)
out = sys.stdout
def prompt():
    out.write("\n.OPERva   c>  "); out.flush()
lblini = False; last = None; polar = None; want_file = False
out.write(" XFOIL   c>  "); out.flush()
for line in sys.stdin:
    w = line.split()
    if want_file:
        polar = w[0]; want_file = False
        with open(polar, "w") as f:
            f.write(" Calculated polar for: FAKE\n Mach =   0.000     Re =     0.200 e 6     Ncrit =   9.000\n ------ --------\n")
        out.write(" Polar accumulation enabled\n"); prompt(); continue
    if not w: continue
    c = w[0].lower()
    if c == "pacc" and polar is None: want_file = True; continue
    if c == "quit": break
    if c == "init":
        lblini = not lblini
        out.write(" BLs are assumed to be initialized\n" if lblini else " BLs will be initialized on next point\n"); prompt(); continue
    if c == "alfa":
        a = float(w[1])
        if hang and a == float(hang):
            import time; time.sleep(600)
        ok = a not in fail and not (a in from_above and (last is None or last < a))
        n = 4 if ok else 30
        cl = cl_at(a)
        for i in range(n): out.write(f"   {i+1}   rms: 0.1E-01   max: 0.1E+00\n       a = {a:.3f}      CL = {cl:.4f}\n")
        if ok:
            out.write(" Point added to stored polar  1\n")
            with open(polar, "a") as f: f.write(f"  {a:.3f}  {cl:.4f}  0.01000  0.00500  -0.0500\n")
        else:
            out.write(" VISCAL:  Convergence failed\n")
        lblini = True; last = a
        prompt(); continue
    prompt()
"#;

    /// The stand-in with its failures (`FAKE_FAIL=1,2;FAKE_HANG=3`) written in.
    fn fake(dir: &Path, config: &str, timeout_ms: u64) -> Xfoil {
        std::fs::create_dir_all(dir).unwrap();
        let exe = dir.join("xfoil");
        std::fs::write(&exe, FAKE.replace("CONFIG", config)).unwrap();
        std::process::Command::new("chmod")
            .arg("+x")
            .arg(&exe)
            .status()
            .unwrap();
        Xfoil {
            program: Program {
                name: "Xfoil",
                executable: exe,
                wrapper: vec![],
                timeout: Duration::from_millis(timeout_ms),
            },
            xvfb: None,
        }
    }

    fn run(
        tag: &str,
        env: &[(&str, &str)],
        alphas: &[f64],
        timeout_ms: u64,
    ) -> (Result<PolarRun>, String) {
        run_to(tag, env, alphas, (None, None), timeout_ms)
    }

    /// [`run`] with the sweep up ended `past_stall_deg` past the highest cl, coarse
    /// (every `coarse_every`-th α) below the stall.
    fn run_to(
        tag: &str,
        env: &[(&str, &str)],
        alphas: &[f64],
        (past_stall_deg, coarse_every): (Option<f64>, Option<usize>),
        timeout_ms: u64,
    ) -> (Result<PolarRun>, String) {
        let dir = std::env::temp_dir().join(format!("tailless-xfoil-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let config: Vec<String> = env.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let x = fake(&dir.join("bin"), &config.join(";"), timeout_ms);
        std::fs::write(dir.join("foil.dat"), "FAKE\n1 0\n0 0\n1 0\n").unwrap();
        let req = PolarRequest {
            reynolds: 2e5,
            mach: 0.0,
            ncrit: 9.0,
            xtr_top: 1.0,
            xtr_bottom: 1.0,
            flap: None,
            alphas_deg: alphas.to_vec(),
            past_stall_deg,
            coarse_every,
        };
        let r = x.polar(&dir.join("foil.dat"), &req, &dir.join("work"));
        let sent = std::fs::read_to_string(dir.join("work/run_stdin.txt")).unwrap_or_default();
        (r, sent)
    }

    fn asked(sent: &str) -> Vec<String> {
        sent.lines()
            .filter(|l| l.starts_with("alfa") || *l == "init")
            .map(str::to_string)
            .collect()
    }

    /// A point that fails on the way up converges from the next point above: it is
    /// asked again from there, and the sweep goes back to where it was.
    #[test]
    fn a_point_passed_over_is_run_again_from_above() {
        let (r, sent) = run(
            "above",
            &[("FAKE_FROM_ABOVE", "2")],
            &[-1.0, 0.0, 1.0, 2.0, 3.0, 4.0],
            20_000,
        );
        let r = r.unwrap();
        assert_eq!(
            asked(&sent),
            [
                "alfa 0", "alfa 1", "alfa 2", "alfa 3", "alfa 2", "alfa 3", "alfa 4", "init",
                "alfa -1"
            ]
        );
        let alphas: Vec<f64> = r.polar.rows.iter().map(|r| r.0).collect();
        assert_eq!(
            alphas,
            [-1.0, 0.0, 1.0, 2.0, 3.0, 4.0],
            "each once, in order"
        );
        assert!(r.skipped_alphas_deg.is_empty());
        assert_eq!(
            r.iterations,
            7 * 4 + 30,
            "seven converged at 4, one failed at 30"
        );
    }

    /// Three failures in a row start the boundary layer afresh; the points passed over
    /// are still tried from the next converged one, nearest first, until one fails.
    #[test]
    fn three_failures_in_a_row_restart_the_boundary_layer() {
        let (r, sent) = run(
            "restart",
            &[("FAKE_FAIL", "1,2"), ("FAKE_FROM_ABOVE", "3")],
            &[0.0, 1.0, 2.0, 3.0, 4.0],
            20_000,
        );
        let r = r.unwrap();
        assert_eq!(
            asked(&sent),
            [
                "alfa 0", "alfa 1", "alfa 2", "alfa 3", "init", "alfa 4", "alfa 3", "alfa 2",
                "alfa 4"
            ]
        );
        assert_eq!(r.skipped_alphas_deg, [1.0, 2.0]);
        assert_eq!(r.polar.rows.len(), 3);
    }

    /// Only α below 0: no `INIT` before the down sweep (a fresh session's would turn
    /// initialisation off, and the first point would run on no boundary layer).
    #[test]
    fn a_down_sweep_alone_sends_no_init() {
        let (r, sent) = run("down", &[], &[-4.0, -3.0, -2.0, -1.0], 20_000);
        assert_eq!(asked(&sent), ["alfa -1", "alfa -2", "alfa -3", "alfa -4"]);
        assert_eq!(r.unwrap().polar.rows.len(), 4);
    }

    /// Asked to end past the stall, the sweep up stops 2° past the highest cl, though cl
    /// would rise above it again further up (as post-stall Xfoil solutions can); the
    /// sweep down is whole. A point that failed (5°) and converges from above (5.5°)
    /// with the higher cl moves the stop along with it.
    #[test]
    fn past_the_stall_the_sweep_up_ends() {
        let alphas: Vec<f64> = (0..=24).map(|k| -2.0 + 0.5 * f64::from(k)).collect();
        let (r, sent) = run_to(
            "stall",
            &[
                ("FAKE_PEAK", "5"),
                ("FAKE_LATER", "9"),
                ("FAKE_FROM_ABOVE", "5"),
            ],
            &alphas,
            (Some(2.0), None),
            20_000,
        );
        let r = r.unwrap();
        let up: Vec<String> = (0..=14)
            .map(|k| format!("alfa {}", 0.5 * f64::from(k)))
            .collect();
        let mut want: Vec<&str> = up.iter().take(11).map(String::as_str).collect();
        want.extend([
            "alfa 5.5", "alfa 5", "alfa 5.5", "alfa 6", "alfa 6.5", "alfa 7",
        ]);
        want.extend(["init", "alfa -0.5", "alfa -1", "alfa -1.5", "alfa -2"]);
        assert_eq!(asked(&sent), want);
        let top = r.polar.rows.iter().map(|r| r.1).fold(f64::MIN, f64::max);
        assert_eq!(top, 0.5, "the first stall's cl, not the one above 9°");
        assert!(
            r.skipped_alphas_deg.is_empty(),
            "the α not asked are not reported as not converged: {:?}",
            r.skipped_alphas_deg
        );
    }

    /// Coarse below the stall: every 4th α (2°) up to the first that is lower than the
    /// one before (6°, reached by a jump and so 0.05 higher than from 5.5°), then afresh
    /// from one coarse step below the highest (2°), every α to 2° past the stall. The
    /// coarse rows from 2° up give way to the fine ones; the α not asked below 2° are
    /// not reported as skipped.
    #[test]
    fn coarse_below_the_stall_then_every_alpha_from_a_fresh_boundary_layer() {
        let alphas: Vec<f64> = (0..=20).map(|k| 0.5 * f64::from(k)).collect();
        let (r, sent) = run_to(
            "coarse",
            &[("FAKE_PEAK", "5"), ("FAKE_JUMPY", "1")],
            &alphas,
            (Some(2.0), Some(4)),
            20_000,
        );
        let r = r.unwrap();
        let mut want: Vec<String> = ["alfa 0", "alfa 2", "alfa 4", "alfa 6", "init"]
            .map(String::from)
            .to_vec();
        want.extend((4..=14).map(|k| format!("alfa {}", 0.5 * f64::from(k))));
        assert_eq!(asked(&sent), want);
        let rows: Vec<(f64, f64)> = r.polar.rows.iter().map(|r| (r.0, r.1)).collect();
        let mut expect = vec![(0.0, 0.0)];
        expect.extend((4..=14).map(|k| {
            let a = 0.5 * f64::from(k);
            (
                a,
                if a <= 5.0 {
                    0.1 * a
                } else {
                    0.5 - 0.2 * (a - 5.0)
                },
            )
        }));
        assert_eq!(rows.len(), expect.len(), "{rows:?}");
        for (got, want) in rows.iter().zip(&expect) {
            assert!(
                (got.0 - want.0).abs() < 1e-9 && (got.1 - want.1).abs() < 1e-4,
                "{rows:?}"
            );
        }
        assert!(
            r.skipped_alphas_deg.is_empty(),
            "{:?}",
            r.skipped_alphas_deg
        );
    }

    /// A session that stops answering is killed at the timeout, and says where its files are.
    #[test]
    fn a_hung_point_is_a_timeout() {
        let (r, sent) = run("hang", &[("FAKE_HANG", "1")], &[0.0, 1.0, 2.0], 1500);
        let e = format!("{:#}", r.unwrap_err());
        assert!(e.contains("did not finish within 1.5 s"), "{e}");
        assert!(sent.ends_with("alfa 1\n"), "{sent}");
    }
}
