//! External programs (XROTOR, Xfoil, AVL): found on PATH or configured, run as one
//! scripted session each with a timeout, and every file of the run — the stdin script,
//! stdout, stderr and whatever the program writes — kept in a work directory for
//! inspection. Parsers of their output are pure functions of text, next to each driver.
//!
//! A session's exit status is always read: a program that aborted (the stock AVL and
//! XROTOR do when they cannot open a plot window) is reported with its last words, and
//! files a previous session left behind are removed first, so an old answer is never read
//! back as a new one.
//!
//! Layer: external programs. Imports: `tailless-core`, `tailless-formats`, `tailless-design`.

pub mod avl;
pub mod display;
pub mod xfoil;
pub mod xrotor;

use anyhow::{Context, Result, bail};
use std::ffi::OsString;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A program to drive: its executable, a wrapper to run it under (e.g. the Python of
/// optvl's bridge), and how long one session may take.
#[derive(Debug, Clone)]
pub struct Program {
    pub name: &'static str,
    pub executable: PathBuf,
    pub wrapper: Vec<OsString>,
    pub timeout: Duration,
}

/// What a finished session left behind.
#[derive(Debug, Clone)]
pub struct Session {
    pub stdout_path: PathBuf,
    pub stderr_path: PathBuf,
    /// Exit code (None when killed by a signal).
    pub exit_code: Option<i32>,
}

/// The first commands of a script for the stock AVL and XROTOR: the plotting options
/// (`PLOP`), the graphics-enable flag toggled off (`G`), back to the main menu. Without it
/// they open a plot window at XROTOR's `RPM` and AVL's `MODE` → `N`, and abort with
/// `Cannot open display...aborting` where there is no display; a build without plotting
/// answers "not recognized" and carries on.
pub const PLOTTING_OFF: &str = "plop\ng\n\n";

impl Session {
    /// The exit code as words.
    pub fn status(&self) -> String {
        exit_words(self.exit_code)
    }

    /// None when the program exited 0; else what went wrong, with the last lines it
    /// printed (stdout, then stderr).
    pub fn failure(&self, name: &str) -> Option<String> {
        if self.exit_code == Some(0) {
            return None;
        }
        Some(format!(
            "{name} exited with {}; it printed last: {}",
            self.status(),
            self.last_words()
        ))
    }

    /// The last few non-blank lines of stdout and of stderr, on one line.
    pub fn last_words(&self) -> String {
        let words: Vec<String> = [&self.stdout_path, &self.stderr_path]
            .iter()
            .map(|p| tail(p, 3))
            .filter(|t| !t.is_empty())
            .collect();
        if words.is_empty() {
            "nothing".to_string()
        } else {
            format!("«{}»", words.join(" | "))
        }
    }
}

/// Removes every file in `dir` whose name `stale` accepts: a file left by an earlier
/// session would be read back as this one's answer, or make the program ask whether to
/// overwrite it (which eats the next line of the script).
pub fn remove_stale(dir: &Path, stale: impl Fn(&str) -> bool) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if stale(&name) && e.path().is_file() {
            std::fs::remove_file(e.path())
                .with_context(|| format!("cannot remove the stale {}", e.path().display()))?;
        }
    }
    Ok(())
}

/// The first `name` executable on PATH.
pub fn on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

/// An exit code as words: "status 2", or "a signal" when there is none.
pub(crate) fn exit_words(code: Option<i32>) -> String {
    match code {
        Some(c) => format!("status {c}"),
        None => "a signal".to_string(),
    }
}

/// The last `n` non-blank lines of a file, trimmed, for error messages.
fn tail(path: &Path, n: usize) -> String {
    let text = std::fs::read(path).unwrap_or_default();
    last_lines(&String::from_utf8_lossy(&text), n)
}

/// The last `n` non-blank lines of `text`, trimmed, joined with " / ".
pub(crate) fn last_lines(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    lines[lines.len().saturating_sub(n)..].join(" / ")
}

/// The program's whole process group, if it is still running: a wrapper (a script)
/// killed alone leaves its children running, as `xvfb-run` left Xfoil and Xvfb.
pub(crate) fn kill_group(child: &mut std::process::Child) {
    if matches!(child.try_wait(), Ok(Some(_))) {
        return;
    }
    #[cfg(unix)]
    let _ = Command::new("kill")
        .args(["-KILL", "--", &format!("-{}", child.id())])
        .stderr(Stdio::null())
        .status();
    let _ = child.kill();
    let _ = child.wait();
}

impl Program {
    /// The program under its wrapper, in `dir`, in a process group of its own (so a
    /// timeout's [`kill_group`] takes the wrapper's children with it).
    pub(crate) fn command(&self, dir: &Path) -> Command {
        let mut command = match self.wrapper.split_first() {
            Some((w, rest)) => {
                let mut c = Command::new(w);
                c.args(rest).arg(&self.executable);
                c
            }
            None => Command::new(&self.executable),
        };
        #[cfg(unix)]
        std::os::unix::process::CommandExt::process_group(&mut command, 0);
        command.current_dir(dir);
        command
    }

    /// Feeds `script` to the program's stdin, in `dir`, keeping `{tag}_stdin.txt`,
    /// `{tag}_stdout.txt` and `{tag}_stderr.txt` there. Past the timeout the program is
    /// killed and the error says so, with the end of its stderr.
    pub fn session(&self, dir: &Path, tag: &str, script: &str) -> Result<Session> {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        std::fs::write(dir.join(format!("{tag}_stdin.txt")), script)?;
        let stdout_path = dir.join(format!("{tag}_stdout.txt"));
        let stderr_path = dir.join(format!("{tag}_stderr.txt"));
        let mut command = self.command(dir);
        let mut child = command
            .stdin(Stdio::piped())
            .stdout(std::fs::File::create(&stdout_path)?)
            .stderr(std::fs::File::create(&stderr_path)?)
            .spawn()
            .with_context(|| {
                format!("cannot start {} ({})", self.name, self.executable.display())
            })?;
        if let Some(mut stdin) = child.stdin.take() {
            // A program may exit before reading everything: a broken pipe is not an error.
            let _ = stdin.write_all(script.as_bytes());
        }
        let start = Instant::now();
        let status = loop {
            if let Some(status) = child.try_wait()? {
                break status;
            }
            if start.elapsed() > self.timeout {
                kill_group(&mut child);
                bail!(
                    "{} did not finish within {:.1} s; its files are in {}{}",
                    self.name,
                    self.timeout.as_secs_f64(),
                    dir.display(),
                    match tail(&stderr_path, 5) {
                        t if t.is_empty() => String::new(),
                        t => format!("; stderr ends:\n{t}"),
                    }
                );
            }
            std::thread::sleep(Duration::from_millis(10));
        };
        Ok(Session {
            stdout_path,
            stderr_path,
            exit_code: status.code(),
        })
    }
}

#[cfg(all(test, unix))]
mod timeout_tests {
    use super::*;

    /// A wrapper script whose child outlives it (as `xvfb-run`'s Xfoil does): past the
    /// timeout the whole group goes, the child too.
    #[test]
    fn a_timeout_kills_the_programs_children() {
        let dir = std::env::temp_dir().join(format!("tailless-timeout-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let script = dir.join("stuck.sh");
        let marker = format!("{}", 900_000 + std::process::id() % 90_000);
        std::fs::write(&script, format!("#!/bin/sh\nsleep {marker} &\nwait\n")).unwrap();
        Command::new("chmod")
            .args(["+x"])
            .arg(&script)
            .status()
            .unwrap();
        let p = Program {
            name: "stuck",
            executable: script,
            wrapper: vec![],
            timeout: Duration::from_millis(300),
        };
        let e = p.session(&dir, "run", "").unwrap_err().to_string();
        assert!(e.contains("did not finish within 0.3 s"), "{e}");
        std::thread::sleep(Duration::from_millis(200));
        let left = Command::new("pgrep")
            .args(["-f", &format!("sleep {marker}")])
            .output()
            .unwrap();
        assert!(
            left.stdout.is_empty(),
            "left running: {}",
            String::from_utf8_lossy(&left.stdout)
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
