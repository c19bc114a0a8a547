//! Cell TOML files (`tables/cells/*.toml`): a name, where the numbers come from, and the
//! `[params]` table of [`CellParams`] — the same names `battery fit` prints — and, for a
//! cell fitted as an equivalent circuit, its tables in `[ecm]` ([`EcmParams`]).

use anyhow::{Context, Result, anyhow};
use serde::{Deserialize, Serialize};
use std::path::Path;
use tailless_core::Real;
use tailless_core::battery::{Cell, CellParams, Dynamics, EcmParams, Pack};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellFile {
    pub name: String,
    #[serde(default)]
    pub chemistry: String,
    /// Where the numbers come from (paper, data set, fit command).
    #[serde(default)]
    pub source: String,
    pub params: CellParams,
    /// Polarization dynamics (`[dynamics]`): absent, the static model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamics: Option<Dynamics<Real>>,
    /// The tabulated equivalent circuit (`[ecm]`): when present, the model `battery check`
    /// and `battery capacity` use; `[params]` stays the Tremblay fit of the same logs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ecm: Option<EcmParams<Real>>,
}

/// Which of a cell file's models a pack flies (`model` in a drive file's `[battery]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CellModel {
    /// The tabulated equivalent circuit when the file has `[ecm]`, else Tremblay's.
    #[default]
    Auto,
    /// Tremblay–Dessaint's `[params]` (and `[dynamics]`), whatever else the file has.
    Tremblay,
    /// The `[ecm]` tables; an error when the file has none.
    Ecm,
}

/// Cells shipped with tailless, usable by name wherever a cell file is asked for.
pub const BUILTIN: [(&str, &str); 6] = [
    (
        "generic-li-ion",
        include_str!("../../../tables/cells/generic-li-ion.toml"),
    ),
    (
        "lipo-enertech-2280",
        include_str!("../../../tables/cells/lipo-enertech-2280.toml"),
    ),
    (
        "molicel-p42a",
        include_str!("../../../tables/cells/molicel-p42a.toml"),
    ),
    (
        "li-ion-8000-16c",
        include_str!("../../../tables/cells/li-ion-8000-16c.toml"),
    ),
    (
        "panasonic-18650pf",
        include_str!("../../../tables/cells/panasonic-18650pf.toml"),
    ),
    (
        "efset-18650",
        include_str!("../../../tables/cells/efset-18650.toml"),
    ),
];

/// The cell `battery curve` uses when none is named.
pub const DEFAULT_CELL: &str = "lipo-enertech-2280";

impl CellFile {
    pub fn parse(text: &str, origin: &str) -> Result<Self> {
        let f: CellFile = toml::from_str(text)
            .map_err(|e| crate::keys::toml_error(&format!("cell file {origin}"), text, &e))?;
        Cell::new(f.params).map_err(|e| anyhow!("cell file {origin}: {e}"))?;
        if let Some(d) = &f.dynamics {
            d.validate()
                .map_err(|e| anyhow!("cell file {origin}: [dynamics] {e}"))?;
        }
        if let Some(e) = &f.ecm {
            e.validate()
                .map_err(|e| anyhow!("cell file {origin}: [ecm] {e}"))?;
        }
        Ok(f)
    }

    /// A path to a TOML file, or the name of a built-in cell.
    pub fn load(spec: &str) -> Result<Self> {
        if let Some((name, text)) = BUILTIN.iter().find(|(n, _)| *n == spec) {
            return Self::parse(text, &format!("(built-in {name})"));
        }
        let path = Path::new(spec);
        let text = std::fs::read_to_string(path).with_context(|| {
            let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
            format!(
                "cannot read cell file '{spec}' (built-in cells: {})",
                names.join(", ")
            )
        })?;
        Self::parse(&text, spec)
    }

    pub fn cell(&self) -> Result<Cell> {
        Cell::new(self.params).map_err(|e| anyhow!("cell {}: {e}", self.name))
    }

    /// The tabulated equivalent circuit `model` asks for: the file's `[ecm]` for
    /// [`CellModel::Auto`] when it has one, none for [`CellModel::Tremblay`]; an error for
    /// [`CellModel::Ecm`] on a file without one.
    pub fn equivalent_circuit(&self, model: CellModel) -> Result<Option<&EcmParams<Real>>> {
        match (model, &self.ecm) {
            (CellModel::Tremblay, _) => Ok(None),
            (_, Some(e)) => Ok(Some(e)),
            (CellModel::Auto, None) => Ok(None),
            (CellModel::Ecm, None) => Err(anyhow!(
                "cell {}: model = \"ecm\" but the cell file has no [ecm] tables (fit them with `tailless battery fit --model ecm`, or use model = \"tremblay\")",
                self.name
            )),
        }
    }

    /// `series × parallel` of this cell on the model `model` asks for, the Tremblay cell
    /// with `dynamics` (else the file's `[dynamics]`) when that is the one.
    pub fn pack(
        &self,
        series: u16,
        parallel: u16,
        model: CellModel,
        dynamics: Option<Dynamics<Real>>,
    ) -> Result<Pack> {
        let mut pack = Pack::new(self.cell()?, series, parallel)
            .and_then(|p| p.with_dynamics(dynamics.or(self.dynamics).unwrap_or_default()))
            .map_err(|e| anyhow!("cell {}: {e}", self.name))?;
        pack.set_equivalent_circuit(self.equivalent_circuit(model)?)
            .map_err(|e| anyhow!("cell {}: [ecm] {e}", self.name))?;
        Ok(pack)
    }

    /// TOML text, with `comment` lines (provenance) above it.
    pub fn to_toml(&self, comment: &str) -> Result<String> {
        let mut out = String::new();
        for line in comment.lines() {
            out.push_str("# ");
            out.push_str(line);
            out.push('\n');
        }
        out.push_str(&toml::to_string(self)?);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_cell_parses_and_validates() {
        for (name, _) in BUILTIN {
            let f = CellFile::load(name).unwrap();
            f.cell().unwrap();
            assert!(
                !f.source.is_empty(),
                "{name} must say where its numbers come from"
            );
        }
    }

    #[test]
    fn the_generic_cell_file_is_the_core_preset() {
        let f = CellFile::load("generic-li-ion").unwrap();
        assert_eq!(f.params, tailless_core::battery::presets::generic_li_ion());
    }

    #[test]
    fn bad_files_name_the_field() {
        let text = BUILTIN[0].1.replace("k0_v = ", "k0_v = -1.0 #");
        let e = format!("{:#}", CellFile::parse(&text, "x.toml").unwrap_err());
        assert!(e.contains("x.toml") && e.contains("k0_v = -1"), "{e}");
        let text = BUILTIN[0].1.replace("e0_v", "e0_volts");
        let e = format!("{:#}", CellFile::parse(&text, "x.toml").unwrap_err());
        assert!(e.contains("e0_volts"), "{e}");
    }
}
