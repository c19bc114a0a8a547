//! One AVL for many designs. The backend is identified once (optvl's identity costs a
//! Python start and an import, 0.6 s, as much as a coarse design's whole sweep), and
//! optvl runs in one long-lived bridge process (`--serve`) that takes a design per line,
//! restarted every [`DESIGNS_PER_SERVER`] designs because optvl never frees a solver's
//! copy of AVL's library. An executable AVL still runs one session per design: it reads
//! a script and its listings are parsed when it exits.
//!
//! Each design's request and reply are kept in its own directory under the same names
//! a one-off run uses (`optvl_stdin.txt`, `optvl_stdout.txt`), for inspection.

use super::{BRIDGE, Backend, Batch, BridgeReply, Identity, Input, batch_of};
use crate::Program;
use anyhow::{Context, Result, anyhow, bail};
use std::io::{BufRead, BufReader, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};

/// Designs one bridge process takes before it is replaced (optvl keeps about 7 MB per
/// design it has loaded: 100 designs hold 0.7 GB at most).
pub const DESIGNS_PER_SERVER: usize = 100;

/// A backend, its identity once known, and for optvl its server once started.
#[derive(Debug)]
pub struct AvlSession {
    backend: Backend,
    identity: Option<Identity>,
    long_lived: bool,
    server: Option<Server>,
    /// Bridge processes started (one per design when not long-lived).
    pub processes: usize,
}

#[derive(Debug)]
struct Server {
    child: Child,
    stdin: ChildStdin,
    replies: Receiver<String>,
    stderr_path: PathBuf,
    designs: usize,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl AvlSession {
    /// `long_lived`: one optvl process for many designs (ignored for an executable).
    pub fn new(backend: Backend, long_lived: bool) -> Self {
        Self {
            backend,
            identity: None,
            long_lived,
            server: None,
            processes: 0,
        }
    }

    /// Which AVL this is, probed the first time only (on `input` written into `dir`).
    pub fn identity(&mut self, dir: &Path, input: &Input) -> Result<Identity> {
        if let Some(id) = &self.identity {
            return Ok(id.clone());
        }
        let id = self.backend.identify(dir, input)?;
        self.identity = Some(id.clone());
        Ok(id)
    }

    /// Every case on `input`, its files written into `dir`.
    pub fn run(&mut self, dir: &Path, input: &Input, cases: &[super::Case]) -> Result<Batch> {
        let id = self.identity(dir, input)?;
        match (&self.backend, self.long_lived) {
            (Backend::Optvl(python), true) => {
                let python = python.clone();
                input.write(dir)?;
                let mass = input.mass_file();
                self.serve(&python, dir, Input::DECK_FILE, mass, cases)
            }
            _ => {
                self.processes += 1;
                self.backend.run_as(&id, dir, input, cases)
            }
        }
    }

    fn serve(
        &mut self,
        python: &Program,
        dir: &Path,
        deck: &str,
        mass: Option<&str>,
        cases: &[super::Case],
    ) -> Result<Batch> {
        let dir = std::path::absolute(dir)?;
        if self
            .server
            .as_ref()
            .is_some_and(|s| s.designs >= DESIGNS_PER_SERVER)
        {
            self.server = None;
        }
        if self.server.is_none() {
            self.server = Some(start(python, &dir)?);
            self.processes += 1;
        }
        let req = serde_json::json!({
            "dir": dir, "geometry": deck, "mass": mass, "cases": cases,
        })
        .to_string();
        std::fs::write(dir.join("optvl_stdin.txt"), &req)?;
        let Some(server) = self.server.as_mut() else {
            bail!("the optvl server did not start");
        };
        server.designs += 1;
        let sent = writeln!(server.stdin, "{req}").and_then(|()| server.stdin.flush());
        let line = match sent {
            Ok(()) => server.replies.recv_timeout(python.timeout),
            Err(_) => Err(RecvTimeoutError::Disconnected),
        };
        let line = match line {
            Ok(l) => l,
            Err(e) => {
                // The server is gone or stuck: this design fails, the next starts afresh.
                let stderr_path = server.stderr_path.clone();
                self.server = None;
                let tail = std::fs::read_to_string(&stderr_path).unwrap_or_default();
                let tail: Vec<&str> = tail.lines().rev().take(3).collect();
                let what = match e {
                    RecvTimeoutError::Timeout => format!(
                        "did not answer within {:.1} s",
                        python.timeout.as_secs_f64()
                    ),
                    RecvTimeoutError::Disconnected => "exited".to_string(),
                };
                if tail.iter().any(|l| l.contains("No module named 'optvl'")) {
                    bail!(
                        "optvl is not installed for {} (pip install optvl)",
                        python.executable.display()
                    );
                }
                bail!(
                    "the optvl server {what} on {}; its stderr ends: {}",
                    dir.display(),
                    tail.into_iter().rev().collect::<Vec<_>>().join(" / ")
                );
            }
        };
        std::fs::write(dir.join("optvl_stdout.txt"), &line)?;
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(&line)
            && let Some(e) = v.get("error").and_then(|e| e.as_str())
        {
            bail!("optvl bridge: {e}");
        }
        let reply: BridgeReply = serde_json::from_str(&line)
            .with_context(|| format!("optvl server's reply for {}", dir.display()))?;
        batch_of(reply, &dir, cases)
    }
}

/// The bridge in `--serve` mode, its script and stderr in `dir`.
fn start(python: &Program, dir: &Path) -> Result<Server> {
    std::fs::create_dir_all(dir)?;
    let script = dir.join("optvl_bridge.py");
    std::fs::write(&script, BRIDGE)?;
    let stderr_path = dir.join("optvl_server_stderr.txt");
    let mut command = Command::new(&python.executable);
    #[cfg(unix)]
    std::os::unix::process::CommandExt::process_group(&mut command, 0);
    let mut child = command
        .arg("-u")
        .arg(&script)
        .arg("--serve")
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(std::fs::File::create(&stderr_path)?)
        .spawn()
        .with_context(|| format!("cannot start {}", python.executable.display()))?;
    let stdin = child
        .stdin
        .take()
        .ok_or_else(|| anyhow!("no stdin to the optvl server"))?;
    let stdout = child
        .stdout
        .take()
        .ok_or_else(|| anyhow!("no stdout from the optvl server"))?;
    let (tx, replies) = channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    Ok(Server {
        child,
        stdin,
        replies,
        stderr_path,
        designs: 0,
    })
}
