//! Files written whole or not at all.

use anyhow::{Context, Result, bail};
use std::path::Path;

/// Writes `contents` to `path` through a temporary file in the same directory and a
/// rename, so a reader never sees a half-written file and a failure leaves the old one.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    // What the system would say as "Not a directory" or "No such file", in words that
    // tell a file path from a directory.
    let shown = path.display();
    if path.is_dir() || path.as_os_str().to_string_lossy().ends_with('/') {
        bail!(
            "cannot write {shown}: that names a directory, and a file path is wanted here (e.g. {})",
            path.join("out.ext").display()
        );
    }
    if dir.is_file() {
        bail!(
            "cannot write {shown}: {} is a file, not a directory",
            dir.display()
        );
    }
    if !dir.exists() {
        bail!(
            "cannot write {shown}: the directory {} does not exist (make it first)",
            dir.display()
        );
    }
    let name = path
        .file_name()
        .with_context(|| format!("{} is not a file path", path.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = std::fs::write(&tmp, contents).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write {}", path.display()))
}

/// Makes the output directory `path` (and its parents); a file in the way is named as one.
pub fn make_dir(path: &Path) -> Result<()> {
    if path.is_file() {
        bail!(
            "cannot make the output directory {}: it is a file, and a directory is wanted here",
            path.display()
        );
    }
    std::fs::create_dir_all(path)
        .with_context(|| format!("cannot make the output directory {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_whole_and_leaves_nothing_on_failure() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let missing = dir.path().join("no/such/dir/b.txt");
        let e = write_atomic(&missing, b"x").unwrap_err().to_string();
        assert!(e.contains("does not exist"), "{e}");
        let e = write_atomic(dir.path(), b"x").unwrap_err().to_string();
        assert!(e.contains("names a directory"), "{e}");
        let e = write_atomic(&p.join("c.txt"), b"x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("a.txt is a file, not a directory"), "{e}");
        assert!(
            make_dir(&p)
                .unwrap_err()
                .to_string()
                .contains("it is a file")
        );
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(
            names,
            vec![std::ffi::OsString::from("a.txt")],
            "no temporary file left behind"
        );
    }
}
