//! Cell TOML files (`tables/cells/*.toml`): a name, where the numbers come from, and the
//! `[params]` table of [`CellParams`] — the same names `battery fit` prints — and, for a
//! cell fitted as an equivalent circuit, its tables in `[ecm]` ([`EcmParams`]).

use anyhow::{Context, Result, anyhow};
use serde::{Deserialize, Serialize};
use std::path::Path;
use tailless_core::Real;
use tailless_core::battery::{Cell, CellParams, Dynamics, EcmParams, Pack};
use tailless_core::math::Scalar;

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

    /// This cell taken at a nominal capacity of `capacity_ah` (A·h), as `k` =
    /// `capacity_ah` / its own nominal capacity of it in parallel taken as one cell:
    /// charges, currents' scales, heat capacity and mass × k; resistances, the
    /// exponential and linear rates per A·h and the thermal resistance ÷ k; voltages,
    /// time constants and the temperature laws unchanged. At k times the current and
    /// charge it gives the original cell's voltage (Peukert's `Q0^p/(I·H)^(p−1)` scales
    /// by k too). What a designer asks of "the same chemistry at 8 A·h".
    pub fn at_capacity(&self, capacity_ah: f64) -> Result<Self> {
        let p0 = &self.params;
        let nominal = p0.nominal_capacity_ah.unwrap_or(p0.capacity_ah).to_f64();
        if !(capacity_ah.is_finite() && capacity_ah > 0.0) {
            return Err(anyhow!(
                "cell {}: cell_capacity {capacity_ah} A·h must be above 0",
                self.name
            ));
        }
        let k = capacity_ah / nominal;
        let up = |v: Real| Real::of(v.to_f64() * k);
        let down = |v: Real| Real::of(v.to_f64() / k);
        let mut f = self.clone();
        let p = &mut f.params;
        p.capacity_ah = up(p.capacity_ah);
        p.nominal_capacity_ah = Some(Real::of(capacity_ah));
        p.b_per_ah = down(p.b_per_ah);
        p.c_v_per_ah = down(p.c_v_per_ah);
        p.r0_ohm = p.r0_ohm.map(down);
        p.gamma_ah_per_k = up(p.gamma_ah_per_k);
        p.mass_kg = p.mass_kg.map(up);
        if let Some(d) = f.dynamics.as_mut() {
            d.polarization_ohm = down(d.polarization_ohm);
            d.rc_ohm = d.rc_ohm.map(down);
            d.heat_capacity_j_per_k = up(d.heat_capacity_j_per_k);
            d.thermal_resistance_k_per_w = down(d.thermal_resistance_k_per_w);
        }
        if let Some(e) = f.ecm.as_mut() {
            for t in [&mut e.r0_ohm, &mut e.r1_ohm, &mut e.r2_ohm] {
                *t = t.map(|row| row.map(down));
            }
            e.capacity_ah = e.capacity_ah.map(up);
            e.r0_current_a = up(e.r0_current_a);
            e.hysteresis_per_ah = down(e.hysteresis_per_ah);
            e.heat_capacity_j_per_k = up(e.heat_capacity_j_per_k);
            e.thermal_resistance_k_per_w = down(e.thermal_resistance_k_per_w);
        }
        f.name = format!("{} at {capacity_ah} A·h", self.name);
        f.source = format!("{} (rescaled × {k:.4} from {nominal} A·h)", self.source);
        Ok(f)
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

    /// The 18650PF (2.9 A·h) at 8 A·h: at 8/2.9 times the charge and current it gives the
    /// original's voltage on both its models, warm and cold, to f32 rounding; scaling the
    /// capacity alone (the resistance left) is 40–130 mV off at these currents.
    #[test]
    fn a_cell_at_another_capacity_is_that_many_of_it_in_parallel() {
        use tailless_core::battery::DynamicState;
        let f = CellFile::load("panasonic-18650pf").unwrap();
        let big = f.at_capacity(8.0).unwrap();
        let k = 8.0 / 2.9;
        let mut capacity_only = f.clone();
        capacity_only.params.capacity_ah = Real::of(capacity_only.params.capacity_ah.to_f64() * k);
        capacity_only.params.nominal_capacity_ah = Some(Real::of(8.0));
        for model in [CellModel::Tremblay, CellModel::Ecm] {
            let one = f.pack(1, 1, model, None).unwrap();
            let scaled = big.pack(1, 1, model, None).unwrap();
            assert!(
                (scaled.rated_capacity_ah().to_f64() / one.rated_capacity_ah().to_f64() / k - 1.0)
                    .abs()
                    < 1e-6
            );
            for (q, i, t) in [
                (0.3, 1.0, 298.15),
                (1.5, 5.0, 298.15),
                (2.2, 3.0, 278.15),
                (1.0, 8.0, 263.15),
            ] {
                let v = |p: &Pack, m: f64| {
                    p.voltage_in_state_v(
                        Real::of(q * m),
                        Real::of(i * m),
                        Real::of(t),
                        &DynamicState::rest(),
                    )
                    .unwrap()
                    .to_f64()
                };
                let (v1, vk) = (v(&one, 1.0), v(&scaled, k));
                assert!(
                    (vk - v1).abs() < 2e-5,
                    "{model:?} {q} {i} {t}: {v1} vs {vk}"
                );
                if model == CellModel::Tremblay {
                    let crude = v(&capacity_only.pack(1, 1, model, None).unwrap(), k);
                    assert!((crude - v1).abs() > 0.03, "{q} {i}: {crude} vs {v1}");
                }
            }
        }
        assert!(f.at_capacity(0.0).is_err());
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
