//! Drive files (`drive.toml`): the battery pack, the wire–ESC–motor–gearbox–propeller
//! chain, how many drives, and the secondary load. Every field names its unit; paths
//! are relative to the drive file. See `tables/itu-tailless/drive.toml` for an example
//! with every field explained.

use crate::cellfile::{CellFile, CellModel};
use crate::propmap::{self, Coverage, Measured};
use crate::{regress, units};
use anyhow::{Context, Result, anyhow, bail};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use tailless_core::Real;
use tailless_core::battery::{CellParams, Dynamics};
use tailless_core::math::Scalar;
use tailless_core::propulsion::{
    Drive, Esc, EscEfficiency, Gearbox, Motor, Powertrain, PropellerMap, Wire,
    esc_resistance_from_rating_ohm,
};

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveFile {
    /// Identical drives in parallel on the pack.
    #[serde(default = "one_u8")]
    pub drives: u8,
    /// Avionics and payload current straight from the pack, A.
    #[serde(default)]
    pub secondary_current_a: f64,
    pub battery: BatterySpec,
    pub motor: MotorSpec,
    pub esc: EscSpec,
    pub wire: WireSpec,
    #[serde(default)]
    pub gearbox: GearboxSpec,
    /// Required to build a drive from the file alone; [`DriveFile::assemble`] takes the
    /// map instead (the browser keeps the loaded vehicle's).
    #[serde(default)]
    pub propeller: Option<PropellerSpec>,
}

fn one_u8() -> u8 {
    1
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatterySpec {
    /// A cell TOML file (relative to the drive file) or a built-in cell name; with
    /// `params`, the name of the cell those parameters describe.
    pub cell: String,
    /// The cell's parameters inline (a cell file's `[params]`), instead of a file.
    #[serde(default)]
    pub params: Option<CellParams>,
    /// The cells' polarization dynamics and heating inline (a cell file's `[dynamics]`),
    /// over the cell file's own.
    #[serde(default)]
    pub dynamics: Option<Dynamics<Real>>,
    /// Which of the cell file's models the pack flies: `auto` (its `[ecm]` tables when it
    /// has them, else Tremblay's `[params]`), `tremblay` or `ecm`.
    #[serde(default)]
    pub model: CellModel,
    /// The cell taken at this nominal capacity ("8 Ah", "8000 mAh"): the cell file's
    /// charges scaled and its resistances divided by the same factor, as that many of it
    /// in parallel ([`CellFile::at_capacity`]). Absent: the cell as its file gives it.
    #[serde(default)]
    pub cell_capacity: Option<String>,
    pub series: u16,
    pub parallel: u16,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorSpec {
    pub kv_rpm_per_v: f64,
    pub max_current_a: f64,
    /// Winding resistance, Ω; when absent, estimated from Kv and `mass_kg` by the
    /// reduced-order regression (`tailless propulsion regressions`).
    #[serde(default)]
    pub resistance_ohm: Option<f64>,
    /// No-load current, A; when absent, estimated from Kv (T-Motor U7 class).
    #[serde(default)]
    pub no_load_current_a: Option<f64>,
    #[serde(default)]
    pub resistance_r2_ohm_per_a2: f64,
    #[serde(default)]
    pub no_load_i1_a_s_per_rad: f64,
    #[serde(default)]
    pub no_load_i2_a_s2_per_rad2: f64,
    #[serde(default)]
    pub mass_kg: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrottleEfficiency {
    pub a1_per_v: f64,
    pub a0: f64,
    pub b_per_a: f64,
    pub c1_per_v: f64,
    pub c0: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EscSpec {
    pub max_current_a: f64,
    /// Constant efficiency in (0, 1]; or give `[esc.throttle_efficiency]` instead.
    #[serde(default)]
    pub efficiency: Option<f64>,
    #[serde(default)]
    pub throttle_efficiency: Option<ThrottleEfficiency>,
    /// Series resistance, Ω; from the rating (21) when absent.
    #[serde(default)]
    pub resistance_ohm: Option<f64>,
    #[serde(default)]
    pub mass_kg: Option<f64>,
    /// The command pulses of zero and full duty, µs, `[low, high]`: how a thrust-stand
    /// log's throttle maps to the duty (`tailless drive check`; default 1000, 2000).
    #[serde(default)]
    pub throttle_endpoints_us: Option<[f64; 2]>,
}

/// A motor file (what `tailless motor fit` writes): a drive file's `[motor]`, and the
/// parts of its `[esc]` a bench run determines (end points, efficiency, resistance).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorFile {
    pub motor: MotorSpec,
    #[serde(default)]
    pub esc: Option<EscLawSpec>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EscLawSpec {
    #[serde(default)]
    pub throttle_endpoints_us: Option<[f64; 2]>,
    #[serde(default)]
    pub efficiency: Option<f64>,
    #[serde(default)]
    pub throttle_efficiency: Option<ThrottleEfficiency>,
    #[serde(default)]
    pub resistance_ohm: Option<f64>,
}

impl MotorFile {
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read motor file {}", path.display()))?;
        toml::from_str(&text).map_err(|e| {
            crate::keys::toml_error(&format!("motor file {}", path.display()), &text, &e)
        })
    }
}

impl DriveFile {
    /// The drive file at `path`, unbuilt (to change parts of it before [`DriveFile::build`]).
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read drive file {}", path.display()))?;
        Self::parse(&text, path)
    }

    /// The drive file of `text`, called `origin` in errors.
    pub fn parse(text: &str, origin: &Path) -> Result<Self> {
        toml::from_str(text).map_err(|e| {
            crate::keys::toml_error(&format!("drive file {}", origin.display()), text, &e)
        })
    }

    /// This drive with `m`'s motor, and its ESC's law where `m` gives one.
    pub fn with_motor(mut self, m: &MotorFile) -> Self {
        self.motor = m.motor.clone();
        if let Some(e) = &m.esc {
            if e.efficiency.is_some() || e.throttle_efficiency.is_some() {
                self.esc.efficiency = e.efficiency;
                self.esc.throttle_efficiency = e.throttle_efficiency.clone();
            }
            if e.throttle_endpoints_us.is_some() {
                self.esc.throttle_endpoints_us = e.throttle_endpoints_us;
            }
            if e.resistance_ohm.is_some() {
                self.esc.resistance_ohm = e.resistance_ohm;
            }
        }
        self
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireSpec {
    /// Total conductor length, both leads, m.
    pub length_m: f64,
    /// Conductor diameter, m; or give `ampacity_a` and the diameter follows from (25).
    #[serde(default)]
    pub diameter_m: Option<f64>,
    #[serde(default)]
    pub ampacity_a: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearboxSpec {
    #[serde(default = "one")]
    pub ratio: f64,
    #[serde(default = "one")]
    pub efficiency: f64,
}

impl Default for GearboxSpec {
    fn default() -> Self {
        Self {
            ratio: 1.0,
            efficiency: 1.0,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PropellerSpec {
    /// "apc-per3", "uiuc", "csv" (airspeed_m_s,rpm,thrust_n,torque_nm) or "bench"
    /// (thrust-stand logs of this propeller on any motors: a static map).
    pub format: String,
    /// Data files, relative to the drive file.
    pub files: Vec<String>,
    /// Diameter, m: for "csv", needed unless the file has a `# diameter_m = …` line; for
    /// the others it overrides the file's, applying its coefficients at this diameter.
    #[serde(default)]
    pub diameter_m: Option<f64>,
    /// Air density the "csv" data were measured at, kg/m³ (default: the file's
    /// `# density_kg_m3 = …` line, else 1.225).
    #[serde(default)]
    pub density_kg_m3: Option<f64>,
    #[serde(default)]
    pub rpm_min: Option<f64>,
    #[serde(default)]
    pub rpm_max: Option<f64>,
}

/// A drive file, loaded.
#[derive(Debug, Clone)]
pub struct LoadedDrive {
    pub powertrain: Powertrain,
    pub cell_name: String,
    pub coverage: Coverage,
    /// Estimates made for missing fields, and their range warnings.
    pub notes: Vec<String>,
}

fn field(name: &str, e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("{name}: {e}")
}

impl PropellerSpec {
    pub fn measured(&self, dir: &Path) -> Result<Measured> {
        let paths: Vec<PathBuf> = self.files.iter().map(|f| dir.join(f)).collect();
        let texts = paths
            .iter()
            .map(|p| {
                std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))
            })
            .collect::<Result<Vec<String>>>()?;
        let files: Vec<(&str, &Path)> = texts
            .iter()
            .map(String::as_str)
            .zip(paths.iter().map(PathBuf::as_path))
            .collect();
        self.measured_from(&files)
    }

    /// [`PropellerSpec::measured`] on the files' texts already read (a browser's), each
    /// with the path that names it.
    pub fn measured_from(&self, files: &[(&str, &Path)]) -> Result<Measured> {
        let mut m = match self.format.as_str() {
            "apc-per3" => {
                let [(text, p)] = files else {
                    bail!("propeller.files: apc-per3 takes one file")
                };
                propmap::parse_apc_per3(text, p)?
            }
            "uiuc" => propmap::parse_uiuc(files)?,
            "bench" => {
                let d = self.diameter_m.ok_or_else(|| {
                    anyhow!("propeller.diameter_m: a \"bench\" map needs the diameter, m")
                })?;
                return Ok(
                    propmap::from_bench(files, d, self.density_kg_m3.unwrap_or(1.225))?
                        .rpm_between(
                            self.rpm_min.unwrap_or(0.0),
                            self.rpm_max.unwrap_or(f64::INFINITY),
                        ),
                );
            }
            "csv" => {
                let [(text, p)] = files else {
                    bail!("propeller.files: csv takes one file")
                };
                return Ok(
                    propmap::parse_csv_grid(text, p, self.diameter_m, self.density_kg_m3)?
                        .rpm_between(
                            self.rpm_min.unwrap_or(0.0),
                            self.rpm_max.unwrap_or(f64::INFINITY),
                        ),
                );
            }
            other => bail!(
                "propeller.format = \"{other}\": use \"apc-per3\", \"uiuc\", \"csv\" or \"bench\""
            ),
        };
        if let Some(d) = self.diameter_m {
            m = m.at_diameter(d);
        }
        Ok(m.rpm_between(
            self.rpm_min.unwrap_or(0.0),
            self.rpm_max.unwrap_or(f64::INFINITY),
        ))
    }
}

impl DriveFile {
    pub fn load(path: &Path) -> Result<LoadedDrive> {
        let file = DriveFile::read(path)?;
        file.build(path.parent().unwrap_or(Path::new(".")))
            .with_context(|| format!("drive file {}", path.display()))
    }

    pub fn build(&self, dir: &Path) -> Result<LoadedDrive> {
        let spec = self
            .propeller
            .as_ref()
            .ok_or_else(|| anyhow!("[propeller]: missing (format and files of the map)"))?;
        let (propeller, coverage) = spec.measured(dir)?.to_map()?;
        let (powertrain, cell_name, mut notes) = self.assemble(dir, propeller)?;
        notes.extend(coverage.notes.iter().cloned());
        Ok(LoadedDrive {
            powertrain,
            cell_name,
            coverage,
            notes,
        })
    }

    /// The drive of this file around a propeller map given: the powertrain, the cell's
    /// name, and notes on what was estimated.
    pub fn assemble(
        &self,
        dir: &Path,
        propeller: PropellerMap,
    ) -> Result<(Powertrain, String, Vec<String>)> {
        let cell_spec = dir.join(&self.battery.cell);
        let cell_file = if let Some(params) = self.battery.params {
            CellFile {
                name: self.battery.cell.clone(),
                chemistry: String::new(),
                source: "the drive file's [battery.params]".into(),
                params,
                dynamics: None,
                ecm: None,
            }
        } else if cell_spec.exists() {
            CellFile::load(&cell_spec.display().to_string())?
        } else {
            CellFile::load(&self.battery.cell)?
        };
        let b = &self.battery;
        let cell_file = match &b.cell_capacity {
            Some(text) => {
                let ah = units::capacity_ah(text)
                    .map_err(|e| anyhow!("battery.cell_capacity = \"{text}\": {e}"))?;
                cell_file
                    .at_capacity(ah)
                    .map_err(|e| anyhow!("battery: {e:#}"))?
            }
            None => cell_file,
        };
        let pack = cell_file
            .pack(b.series, b.parallel, b.model, b.dynamics)
            .map_err(|e| anyhow!("battery: {e:#}"))?;
        let m = &self.motor;
        let mut notes = vec![];
        if pack.equivalent_circuit().is_some() && b.dynamics.is_some() {
            notes.push(format!(
                "battery: [battery.dynamics] is the Tremblay cell's and is not used: the cells fly their tabulated equivalent circuit ([ecm] of {}; model = \"tremblay\" flies the dynamics)",
                cell_file.name
            ));
        }
        let resistance = match (m.resistance_ohm, m.mass_kg) {
            (Some(r), _) => r,
            (None, Some(mass)) => {
                let (r, w) = regress::motor_resistance()?.predict(&[m.kv_rpm_per_v, mass]);
                notes.push(format!(
                    "motor.resistance_ohm estimated from Kv and mass: {r:.4} ohm"
                ));
                notes.extend(w);
                r
            }
            (None, None) => {
                bail!("motor: give resistance_ohm, or mass_kg to estimate it from Kv and mass")
            }
        };
        let no_load = match m.no_load_current_a {
            Some(i) => i,
            None => {
                let (i, w) = regress::motor_no_load_current()?.predict(&[m.kv_rpm_per_v]);
                notes.push(format!(
                    "motor.no_load_current_a estimated from Kv (T-Motor U7 class): {i:.3} A"
                ));
                notes.extend(w);
                i
            }
        };
        let motor = Motor {
            resistance_r2_ohm_per_a2: Real::of(m.resistance_r2_ohm_per_a2),
            no_load_i1_a_s_per_rad: Real::of(m.no_load_i1_a_s_per_rad),
            no_load_i2_a_s2_per_rad2: Real::of(m.no_load_i2_a_s2_per_rad2),
            ..Motor::first_order(
                Real::of(m.kv_rpm_per_v),
                Real::of(resistance),
                Real::of(no_load),
                Real::of(m.max_current_a),
            )
            .map_err(|e| field("motor", e))?
        }
        .validated()
        .map_err(|e| field("motor", e))?;
        let e = &self.esc;
        let efficiency = match (e.efficiency, &e.throttle_efficiency) {
            (Some(eta), None) => EscEfficiency::Constant(Real::of(eta)),
            (None, Some(t)) => EscEfficiency::Throttle {
                a1_per_v: Real::of(t.a1_per_v),
                a0: Real::of(t.a0),
                b_per_a: Real::of(t.b_per_a),
                c1_per_v: Real::of(t.c1_per_v),
                c0: Real::of(t.c0),
            },
            (None, None) => EscEfficiency::Constant(1.0),
            (Some(_), Some(_)) => {
                bail!("esc: give efficiency or [esc.throttle_efficiency], not both")
            }
        };
        if let Some([low, high]) = e.throttle_endpoints_us
            && !(low >= 0.0 && high > low && high <= 3000.0)
        {
            bail!("esc.throttle_endpoints_us [{low}, {high}]: low below high, within 0..3000 µs");
        }
        let imax = Real::of(e.max_current_a);
        let esc = Esc {
            efficiency,
            resistance_ohm: e
                .resistance_ohm
                .map_or_else(|| esc_resistance_from_rating_ohm(imax), Real::of),
            max_current_a: imax,
        }
        .validated()
        .map_err(|e| field("esc", e))?;
        let w = &self.wire;
        let diameter = match (w.diameter_m, w.ampacity_a) {
            (Some(d), _) => Real::of(d),
            (None, Some(a)) => Wire::diameter_from_ampacity_m(Real::of(a)),
            (None, None) => bail!("wire: give diameter_m or ampacity_a"),
        };
        let mut wire =
            Wire::copper(Real::of(w.length_m), diameter).map_err(|e| field("wire", e))?;
        if let Some(a) = w.ampacity_a {
            wire.ampacity_a = Real::of(a);
        }
        let gearbox = Gearbox::new(
            Real::of(self.gearbox.ratio),
            Real::of(self.gearbox.efficiency),
        )
        .map_err(|e| field("gearbox", e))?;
        let drive = Drive {
            wire,
            esc,
            motor,
            gearbox,
            propeller,
        };
        let powertrain =
            Powertrain::new(pack, drive, self.drives, Real::of(self.secondary_current_a))
                .map_err(|e| field("drive", e))?;
        Ok((powertrain, cell_file.name, notes))
    }
}
