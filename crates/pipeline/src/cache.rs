//! Every external run is kept in the output's `cache/`, keyed by a hash of what went in,
//! so a rerun with nothing changed starts no program.

use anyhow::Result;
use std::path::Path;
use tailless_formats::atomic::write_atomic;

/// FNV-1a, 64 bit: the cache and provenance key of a text.
pub fn hash(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for b in p.bytes().chain([0u8]) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// Whether `dir` holds a value under `key` (readable or not: [`cached`] decides).
pub(crate) fn is_cached(dir: &Path, key: &str) -> bool {
    entry(dir, key).is_file()
}

fn entry(dir: &Path, key: &str) -> std::path::PathBuf {
    dir.join(format!("{key}.json"))
}

/// The value cached under `key` in `dir` (counted in `hits`), else `compute`'s, stored.
pub fn cached<T: serde::Serialize + serde::de::DeserializeOwned>(
    dir: &Path,
    key: &str,
    hits: &mut usize,
    compute: impl FnOnce() -> Result<T>,
) -> Result<T> {
    let path = entry(dir, key);
    if let Some(v) = std::fs::read_to_string(&path)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
    {
        *hits += 1;
        return Ok(v);
    }
    let v = compute()?;
    std::fs::create_dir_all(dir)?;
    write_atomic(&path, serde_json::to_string(&v)?.as_bytes())?;
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_is_fnv1a_with_a_separator_after_each_part() {
        // FNV-1a 64 of the bytes "a\0" (worked in Python); no parts is the offset basis.
        assert_eq!(hash(&["a"]), "089be207b544f1e4");
        assert_eq!(hash(&[]), "cbf29ce484222325");
        // The separator keeps ["ab", "c"] and ["a", "bc"] apart.
        assert_ne!(hash(&["ab", "c"]), hash(&["a", "bc"]));
    }

    #[test]
    fn a_cached_value_is_computed_once() {
        let dir = std::env::temp_dir().join(format!("tailless-cache-{}", std::process::id()));
        let mut hits = 0;
        let first: u32 = cached(&dir, "k", &mut hits, || Ok(7)).unwrap();
        let again: u32 = cached(&dir, "k", &mut hits, || anyhow::bail!("not again")).unwrap();
        assert_eq!((first, again, hits), (7, 7, 1));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
