//! What a bundle is built from, read and checked before the first external program
//! starts: a bad drive file is said in milliseconds, not after every Xfoil and AVL run.

use anyhow::{Context, Result, anyhow, bail};
use std::path::{Path, PathBuf};
use tailless_design::definition::Aircraft;
use tailless_formats::drive::{DriveFile, LoadedDrive};

/// The drive a bundle is built around, and where it came from (for the provenance).
#[derive(Debug)]
pub struct Drive {
    pub loaded: LoadedDrive,
    /// The drive file, or the name a study gave the drive it wrote in memory.
    pub origin: PathBuf,
    pub text: String,
}

impl Drive {
    /// The drive file at `path`, its parts read and its powertrain assembled.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read drive file {}", path.display()))?;
        Self::parse(&text, path.parent().unwrap_or(Path::new(".")), path)
    }

    /// The drive of `text`, its files relative to `dir`, called `origin` in errors.
    pub fn parse(text: &str, dir: &Path, origin: &Path) -> Result<Self> {
        let loaded = DriveFile::parse(text, origin)?
            .build(dir)
            .with_context(|| format!("drive file {}", origin.display()))?;
        Ok(Self {
            loaded,
            origin: origin.to_path_buf(),
            text: text.to_string(),
        })
    }

    /// The drive of a TOML table (a study's case), as [`Drive::parse`].
    pub fn from_table(table: &toml::Table, dir: &Path, origin: &Path) -> Result<Self> {
        Self::parse(&toml::to_string(table)?, dir, origin)
    }

    /// The drive the aircraft names (`drive = "…"`).
    pub fn of(ac: &Aircraft) -> Result<Self> {
        let path = ac
            .drive
            .as_ref()
            .ok_or_else(|| anyhow!("{}: no drive file (drive = \"…\")", ac.origin.display()))?;
        Self::load(path)
    }
}

/// The aircraft file at `path` and the drive it names, both read and checked.
pub fn load(path: &Path) -> Result<(Aircraft, Drive)> {
    let ac = Aircraft::load(path)?;
    let drive = Drive::of(&ac)?;
    Ok((ac, drive))
}

impl super::Settings {
    /// The settings the stages cannot check themselves before a program starts (the
    /// drag buildup and the atmosphere check theirs in the stages that run first).
    pub fn check(&self) -> Result<()> {
        self.resolution.check()?;
        self.tools.timeout()?;
        if self.viscous == super::Viscous::Strips && self.polars == super::PolarExtent::ToStall {
            bail!(
                "the strips' drag reads whole polars: polars to the stall only go with the buildup's drag"
            );
        }
        Ok(())
    }
}
