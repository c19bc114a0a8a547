//! One virtual X display (Xvfb) for every Xfoil session of this process: Debian's Xfoil
//! 6.99 dies with graphics off, and `xvfb-run` started a server per session (a tenth of
//! a second and a shell script each, seven times a cold design).
//!
//! The server picks its own free display number (`-displayfd`), so concurrent processes
//! never race for one. It runs under a shell that kills it once the shell's stdin, whose
//! other end only this process holds, reaches its end: that happens however this process
//! ends, killed or not, so no server outlives it.

use anyhow::{Context, Result, anyhow, bail};
use std::io::{BufRead as _, BufReader};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::{Mutex, OnceLock};

/// A running Xvfb and what keeps it alive.
#[derive(Debug)]
pub struct VirtualDisplay {
    /// What `DISPLAY` is set to for a client: ":N".
    pub name: String,
    keeper: Child,
    /// Held, never written: the keeper kills the server when this closes.
    _lifeline: ChildStdin,
}

impl VirtualDisplay {
    /// Starts `xvfb` (the Xvfb executable) and waits, at most `within`, for its number.
    pub fn start(xvfb: &Path, within: std::time::Duration) -> Result<Self> {
        let log = std::env::temp_dir().join(format!("tailless-xvfb-{}.log", std::process::id()));
        // The shell's stdout is the pipe the number arrives on; the server's own stdout
        // goes nowhere, and `cat` waits on the lifeline. Without -noreset the server
        // resets whenever its last client leaves, and a session starting then cannot
        // open the display.
        let script = r#""$0" -displayfd 3 -nolisten tcp -noreset -screen 0 1024x768x24 3>&1 >/dev/null 2>"$1" </dev/null &
server=$!
exec >/dev/null
cat >/dev/null
kill "$server" 2>/dev/null
wait "$server""#;
        let mut keeper = Command::new("sh")
            .arg("-c")
            .arg(script)
            .arg(xvfb)
            .arg(&log)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .with_context(|| format!("cannot start {}", xvfb.display()))?;
        let lifeline = keeper
            .stdin
            .take()
            .ok_or_else(|| anyhow!("no stdin to Xvfb's keeper"))?;
        let stdout = keeper
            .stdout
            .take()
            .ok_or_else(|| anyhow!("no stdout from Xvfb's keeper"))?;
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let read = BufReader::new(stdout).read_line(&mut line);
            let _ = tx.send(read.map(|_| line));
        });
        let number = match rx.recv_timeout(within) {
            Ok(Ok(line)) => line.trim().parse::<u32>().ok(),
            _ => None,
        };
        let Some(number) = number else {
            let _ = keeper.kill();
            let _ = keeper.wait();
            let said = std::fs::read_to_string(&log).unwrap_or_default();
            bail!(
                "Xvfb ({}) gave no display within {:.0} s; it printed last: «{}»",
                xvfb.display(),
                within.as_secs_f64(),
                crate::last_lines(&said, 3)
            );
        };
        Ok(VirtualDisplay {
            name: format!(":{number}"),
            keeper,
            _lifeline: lifeline,
        })
    }
}

/// This process's display, started at the first call; a failed start is tried again at
/// the next call.
pub fn shared(xvfb: &Path) -> Result<String> {
    static SHARED: OnceLock<Mutex<Option<VirtualDisplay>>> = OnceLock::new();
    let mut held = SHARED
        .get_or_init(|| Mutex::new(None))
        .lock()
        .map_err(|_| anyhow!("the virtual display's lock was poisoned"))?;
    if let Some(d) = held.as_mut() {
        if matches!(d.keeper.try_wait(), Ok(None)) {
            return Ok(d.name.clone());
        }
        *held = None; // the server went: a new one
    }
    let d = VirtualDisplay::start(xvfb, std::time::Duration::from_secs(20))?;
    let name = d.name.clone();
    *held = Some(d);
    Ok(name)
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    fn running(pattern: &str) -> bool {
        let out = Command::new("pgrep").args(["-f", pattern]).output();
        out.is_ok_and(|o| !o.stdout.is_empty())
    }

    /// The server answers on the display it gave, and is gone once its lifeline closes
    /// (as when this process ends, however it ends).
    #[test]
    fn the_server_goes_with_its_lifeline() {
        let Some(xvfb) = crate::on_path("Xvfb") else {
            eprintln!("no Xvfb on PATH: not tested");
            return;
        };
        let d = VirtualDisplay::start(&xvfb, std::time::Duration::from_secs(20)).unwrap();
        let n = d.name.trim_start_matches(':').to_string();
        assert!(n.parse::<u32>().is_ok(), "{}", d.name);
        let socket = format!("/tmp/.X11-unix/X{n}");
        assert!(Path::new(&socket).exists(), "{socket}");
        assert!(running("Xvfb -displayfd 3"));
        drop(d);
        let gone = (0..100).any(|_| {
            std::thread::sleep(std::time::Duration::from_millis(50));
            !Path::new(&socket).exists()
        });
        assert!(gone, "the server's socket {socket} is still there");
    }
}
