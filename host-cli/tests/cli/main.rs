//! The `tailless` binary as a user runs it: one integration-test binary.

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn tailless() -> Command {
    Command::cargo_bin("tailless").unwrap()
}

/// A path from the repository's root.
fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// Runs with `--json`, expects success, returns the one JSON object on stdout.
fn json(args: &[&str]) -> Value {
    json_from(tailless(), args)
}

/// [`json`] run from `dir`, as a user types relative paths there.
fn json_in(dir: &Path, args: &[&str]) -> Value {
    let mut cmd = tailless();
    cmd.current_dir(dir);
    json_from(cmd, args)
}

fn json_from(mut cmd: Command, args: &[&str]) -> Value {
    let out = cmd.args(args).arg("--json").output().unwrap();
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        text.trim().lines().count(),
        1,
        "one JSON object on one line"
    );
    serde_json::from_str(&text).unwrap()
}

/// Runs, expects failure, returns stderr.
fn fails(args: &[&str]) -> String {
    let out = tailless().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(out.stdout.is_empty(), "errors go to stderr only");
    String::from_utf8(out.stderr).unwrap()
}

/// Writes an executable shell script `name` into `dir`: the stand-ins for external
/// programs the tests drive.
fn stand_in(dir: &Path, name: &str, script: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let exe = dir.join(name);
    std::fs::write(&exe, script).unwrap();
    std::fs::set_permissions(&exe, std::fs::Permissions::from_mode(0o755)).unwrap();
    exe
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

mod aero;
mod atmosphere;
mod battery;
mod bench;
mod browser_api;
mod budget;
mod errors;
mod estimate;
mod explore;
mod geometry;
mod input_keys;
mod mission;
mod polar;
mod prop;
mod propulsion;
mod robustness;
mod stand_ins;
mod tables;
