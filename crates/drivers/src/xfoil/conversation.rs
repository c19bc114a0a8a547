//! One Xfoil session driven a command at a time: each `ALFA` is answered before the next
//! is chosen, so a point that does not converge can be approached again from a converged
//! neighbour instead of the sweep carrying on from a broken boundary layer (see
//! [`super::sweep`]). Everything sent and everything printed is kept as the session's
//! `{tag}_stdin.txt` and `{tag}_stdout.txt`, as a scripted session's are.

use crate::{Program, exit_words, kill_group, last_lines};
use anyhow::{Context, Result, anyhow, bail};
use std::io::{Read as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::Instant;

/// Longest the setup (loading, paneling, the viscous parameters, `PACC`) may take.
const SETUP_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(20);

/// What Xfoil printed for one `ALFA`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Answer {
    pub converged: bool,
    /// Newton iterations it took (or spent failing).
    pub iterations: usize,
    /// The section lift coefficient of the last iteration (`CL =`, four decimals as the
    /// polar file's), the converged one when `converged`.
    pub cl: Option<f64>,
}

impl Answer {
    /// What Xfoil printed between an `ALFA` and its next prompt, read.
    pub fn of(printed: &str) -> Self {
        Answer {
            converged: printed.contains("Point added to stored polar")
                && !printed.contains("VISCAL:  Convergence failed"),
            iterations: printed.matches("rms:").count(),
            cl: printed
                .rsplit_once("CL =")
                .and_then(|(_, t)| t.split_whitespace().next())
                .and_then(|w| w.parse().ok()),
        }
    }
}

/// A running Xfoil in OPER, viscous, with polar accumulation on.
pub struct Conversation {
    child: Child,
    stdin: ChildStdin,
    chunks: Receiver<Vec<u8>>,
    /// Printed and not yet consumed.
    unread: String,
    sent: String,
    printed: String,
    deadline: Instant,
    dir: PathBuf,
    tag: String,
    timeout_s: f64,
    /// Newton iterations over the session.
    pub iterations: usize,
    /// Every α asked, in order.
    pub asked: Vec<f64>,
    in_setup: bool,
}

impl Drop for Conversation {
    fn drop(&mut self) {
        // The files stay whatever happened: they are what a user opens to see why.
        let _ = std::fs::write(self.dir.join(format!("{}_stdin.txt", self.tag)), &self.sent);
        let _ = std::fs::write(
            self.dir.join(format!("{}_stdout.txt", self.tag)),
            &self.printed,
        );
        kill_group(&mut self.child);
    }
}

/// The OPER menu's prompt (`.OPERv   c>`, `.OPERva   c>`, …): Xfoil is waiting for the
/// next command. Its end in `text`, if there.
pub fn prompt_end(text: &str) -> Option<usize> {
    let mut from = 0;
    while let Some(i) = text[from..].find(".OPER") {
        let start = from + i + ".OPER".len();
        let rest = &text[start..];
        let letters = rest.len()
            - rest
                .trim_start_matches(|c: char| c.is_ascii_alphabetic())
                .len();
        let after = &rest[letters..];
        let blanks = after.len() - after.trim_start_matches(' ').len();
        if blanks > 0 && after[blanks..].starts_with("c>") {
            return Some(start + letters + blanks + 2);
        }
        from = start;
    }
    None
}

impl Conversation {
    /// Starts `program` in `dir` (on X display `display`, if given) and sends `header`,
    /// which must leave Xfoil at the OPER prompt; returns once that prompt is reached
    /// after `ready` has been printed.
    pub fn start(
        program: &Program,
        display: Option<&str>,
        dir: &Path,
        tag: &str,
        header: &str,
        ready: &str,
    ) -> Result<Self> {
        let stderr_path = dir.join(format!("{tag}_stderr.txt"));
        // gfortran buffers a piped stdout: without this a prompt never arrives.
        let mut command = program.command(dir);
        if let Some(d) = display {
            command.env("DISPLAY", d);
        }
        let mut child = command
            .env("GFORTRAN_UNBUFFERED_PRECONNECTED", "y")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(&stderr_path)?)
            .spawn()
            .with_context(|| {
                format!(
                    "cannot start {} ({})",
                    program.name,
                    program.executable.display()
                )
            })?;
        let stdin = child
            .stdin
            .take()
            .ok_or_else(|| anyhow!("no stdin to Xfoil"))?;
        let mut stdout = child
            .stdout
            .take()
            .ok_or_else(|| anyhow!("no stdout from Xfoil"))?;
        let (tx, chunks) = channel();
        std::thread::spawn(move || {
            let mut buf = [0u8; 65536];
            while let Ok(n) = stdout.read(&mut buf) {
                if n == 0 || tx.send(buf[..n].to_vec()).is_err() {
                    break;
                }
            }
        });
        let mut c = Conversation {
            child,
            stdin,
            chunks,
            unread: String::new(),
            sent: String::new(),
            printed: String::new(),
            deadline: Instant::now() + program.timeout,
            dir: dir.to_path_buf(),
            tag: tag.to_string(),
            timeout_s: program.timeout.as_secs_f64(),
            iterations: 0,
            asked: vec![],
            in_setup: false,
        };
        c.send(header)?;
        // The setup takes well under a second. One that goes wrong (an airfoil file Xfoil
        // cannot read) leaves the rest of the header to the main menu, which answers
        // "not recognized" and then waits for ever: that answer ends it at once.
        let session_deadline = c.deadline;
        c.deadline = c.deadline.min(Instant::now() + SETUP_TIMEOUT);
        c.in_setup = true;
        let mut seen = String::new();
        while !seen.contains(ready) {
            seen.push_str(&c.until_prompt()?);
        }
        c.in_setup = false;
        c.deadline = session_deadline;
        Ok(c)
    }

    fn send(&mut self, text: &str) -> Result<()> {
        self.sent.push_str(text);
        self.stdin
            .write_all(text.as_bytes())
            .and_then(|()| self.stdin.flush())
            .map_err(|e| {
                anyhow!(
                    "Xfoil stopped reading its commands ({e}); {}",
                    self.last_words()
                )
            })
    }

    fn last_words(&self) -> String {
        format!(
            "it printed last: «{}»; its files are in {}",
            last_lines(&self.printed, 3),
            self.dir.display()
        )
    }

    /// What Xfoil prints up to and including its next OPER prompt.
    fn until_prompt(&mut self) -> Result<String> {
        loop {
            if let Some(end) = prompt_end(&self.unread) {
                let rest = self.unread.split_off(end);
                return Ok(std::mem::replace(&mut self.unread, rest));
            }
            let left = self.deadline.saturating_duration_since(Instant::now());
            match self.chunks.recv_timeout(left) {
                Ok(chunk) => {
                    let text = String::from_utf8_lossy(&chunk);
                    self.printed.push_str(&text);
                    self.unread.push_str(&text);
                    if self.in_setup && self.printed.contains("not recognized") {
                        kill_group(&mut self.child);
                        bail!(
                            "Xfoil did not take its setup commands (an airfoil file it cannot read?); {}",
                            self.last_words()
                        );
                    }
                }
                Err(RecvTimeoutError::Timeout) => {
                    kill_group(&mut self.child);
                    if self.in_setup {
                        bail!(
                            "Xfoil did not finish its setup within {:.0} s; {}",
                            SETUP_TIMEOUT.as_secs_f64().min(self.timeout_s),
                            self.last_words()
                        );
                    }
                    bail!(
                        "Xfoil did not finish within {:.1} s; {}",
                        self.timeout_s,
                        self.last_words()
                    );
                }
                Err(RecvTimeoutError::Disconnected) => {
                    let status = self.child.wait().map_or_else(
                        |_| "an unknown status".to_string(),
                        |s| exit_words(s.code()),
                    );
                    let stderr =
                        std::fs::read_to_string(self.dir.join(format!("{}_stderr.txt", self.tag)))
                            .unwrap_or_default();
                    // A lost display is said on stderr ("Cannot open display", X errors).
                    bail!(
                        "Xfoil exited with {status} mid-session; {}{}",
                        self.last_words(),
                        match last_lines(&stderr, 2) {
                            t if t.is_empty() => String::new(),
                            t => format!("; stderr ends: «{t}»"),
                        }
                    );
                }
            }
        }
    }

    /// One operating point at `alpha_deg`, from whatever boundary layer the last left.
    pub fn alfa(&mut self, alpha_deg: f64) -> Result<Answer> {
        self.send(&format!("alfa {alpha_deg}\n"))?;
        let answer = Answer::of(&self.until_prompt()?);
        self.iterations += answer.iterations;
        self.asked.push(alpha_deg);
        Ok(answer)
    }

    /// The next point starts from a fresh boundary layer. Xfoil's `INIT` toggles whether
    /// it will (it does not set it), so its answer is read and it is sent again if it
    /// turned the other way.
    pub fn fresh_boundary_layer(&mut self) -> Result<()> {
        for _ in 0..2 {
            self.send("init\n")?;
            if self.until_prompt()?.contains("will be initialized") {
                return Ok(());
            }
        }
        bail!(
            "Xfoil's INIT never said the boundary layer would be initialized; {}",
            self.last_words()
        )
    }

    /// Ends the session: leaves OPER (closing the polar file) and quits; its output
    /// ends when it has exited.
    pub fn finish(mut self) -> Result<()> {
        self.send("pacc\n\nquit\n")?;
        loop {
            let left = self.deadline.saturating_duration_since(Instant::now());
            match self.chunks.recv_timeout(left) {
                Ok(chunk) => self.printed.push_str(&String::from_utf8_lossy(&chunk)),
                Err(RecvTimeoutError::Disconnected) => {
                    let _ = self.child.wait();
                    return Ok(());
                }
                Err(RecvTimeoutError::Timeout) => bail!(
                    "Xfoil did not quit within {:.1} s; {}",
                    self.timeout_s,
                    self.last_words()
                ),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Answer, prompt_end};

    /// The end of Xfoil 6.99's answer to `ALFA 0` on MH 78 at Re 1e5 (the ITU bundle's
    /// session): the polar file's row says cl 0.2623.
    const CONVERGED: &str = "   6   rms: 0.9738E-03   max: 0.9721E-02   D at   52  1
       a =  0.000      CL =  0.2623
      Cm =  0.0016     CD =  0.02051   =>   CDf =  0.00843    CDp =  0.01208

   7   rms: 0.9172E-05   max: -.5686E-04   D at   51  1
       a =  0.000      CL =  0.2623
      Cm =  0.0016     CD =  0.02051   =>   CDf =  0.00844    CDp =  0.01207
      9.000   10.1468   0.020510   0.003249   0.007807   0.004559    0.4051     #

 Point added to stored polar  1
 Point written to save file  run.pol
";

    #[test]
    fn an_answer_gives_its_verdict_iterations_and_last_cl() {
        let a = Answer::of(CONVERGED);
        assert_eq!((a.converged, a.iterations, a.cl), (true, 2, Some(0.2623)));
        let failed = "  30   rms: 0.1E-01   max: 0.1E+00\n       a = 16.000      CL =  0.9512\n VISCAL:  Convergence failed\n      9.000   28.3101   0.064622\n";
        let a = Answer::of(failed);
        assert_eq!((a.converged, a.cl), (false, Some(0.9512)));
        assert_eq!(Answer::of(" Polar accumulation enabled\n").cl, None);
        assert_eq!(Answer::of("  CL = ****").cl, None);
    }

    #[test]
    fn the_oper_prompt_is_found_and_other_prompts_are_not() {
        let t = " XFOIL   c>  \n.OPERi   c>  ";
        assert_eq!(prompt_end(t), Some(t.len() - 2));
        assert_eq!(prompt_end(" XFOIL   c>  \n..VPAR   c>  "), None);
        // ".OPER    Direct operating point(s)" in the main menu's list is no prompt.
        assert_eq!(prompt_end("  .OPER    Direct operating point(s)\n"), None);
        let t = "a = 2.0\n.OPERva   c>   Calculating";
        assert_eq!(&t[..prompt_end(t).unwrap()], "a = 2.0\n.OPERva   c>");
        assert_eq!(prompt_end(".OPERva   c"), None);
    }
}
