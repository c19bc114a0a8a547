//! Budget files (`tables/itu-tailless/budget.toml`): the aircraft, the endurances the
//! budget explains, and each modelling choice's other options.

use anyhow::{Context, Result, bail};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use tailless_design::blade::Air;
use tailless_formats::units;
use tailless_rotor::parametric::section_for_style;
use tailless_rotor::recipe::{Points, Sections, Spec};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    aircraft: String,
    #[serde(default)]
    target: Vec<RawTarget>,
    #[serde(default)]
    wing_drag: Option<RawWingDrag>,
    #[serde(default)]
    pod: Option<RawPod>,
    #[serde(default)]
    propeller: Option<RawPropeller>,
    #[serde(default)]
    cell: Option<RawCell>,
    #[serde(default)]
    secondary: Option<RawSecondary>,
    #[serde(default)]
    end: Option<RawEnd>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTarget {
    name: String,
    endurance: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWingDrag {
    strips: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPod {
    #[serde(default)]
    extra_cd0: Vec<f64>,
    #[serde(default)]
    body: Vec<toml::Table>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPropeller {
    #[serde(default)]
    map: Option<RawMap>,
    #[serde(default)]
    per3: Option<String>,
    #[serde(default)]
    per3_diameter: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMap {
    diameter: String,
    pitch: String,
    blades: u32,
    style: String,
    rpm: String,
    advance_ratio: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCell {
    fitted: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSecondary {
    currents: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEnd {
    reserve: String,
}

/// An endurance the budget explains the baseline's distance to.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Target {
    pub name: String,
    pub endurance_s: f64,
}

/// A parametric propeller's map (`[propeller.map]`), SI.
#[derive(Debug, Clone)]
pub struct MapRecipe {
    pub diameter_m: f64,
    pub pitch_m: f64,
    pub blades: u32,
    pub style: String,
    pub rpms: Vec<f64>,
    pub advance_ratios: Vec<f64>,
}

impl MapRecipe {
    fn of(raw: RawMap, at: &str) -> Result<Self> {
        let field = |name: &str, e: String| anyhow::anyhow!("{at}: propeller.map.{name}: {e}");
        let diameter_m = units::length_m(&raw.diameter).map_err(|e| field("diameter", e))?;
        let pitch_m = units::length_m(&raw.pitch).map_err(|e| field("pitch", e))?;
        let rpms = units::values(&raw.rpm, units::number).map_err(|e| field("rpm", e))?;
        let advance_ratios = units::values(&raw.advance_ratio, units::number)
            .map_err(|e| field("advance_ratio", e))?;
        let recipe = Self {
            diameter_m,
            pitch_m,
            blades: raw.blades,
            style: raw.style,
            rpms,
            advance_ratios,
        };
        // The recipe's own checks, before any program starts.
        let spec = recipe
            .spec(Blades::Family)
            .map_err(|e| anyhow::anyhow!("{at}: propeller.map: {e:#}"))?;
        spec.ready()
            .and_then(|r| spec.grid(r.rotor.geometry.diameter_m()))
            .map_err(|e| anyhow::anyhow!("{at}: propeller.map: {e:#}"))?;
        Ok(recipe)
    }

    /// The map's spec, along the blade the committed family or one section.
    pub fn spec(&self, blade: Blades) -> Result<Spec> {
        let air = Air::standard(0.0, 0.0)?;
        let mut spec = Spec::parametric(
            self.diameter_m,
            self.pitch_m,
            self.blades,
            &self.style,
            air,
            self.rpms.clone(),
            Points::AdvanceRatios(self.advance_ratios.clone()),
        )?;
        if blade == Blades::Single {
            spec.sections = Sections::One(section_for_style(&self.style));
        }
        Ok(spec)
    }
}

/// What a map's blade reads along its span.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blades {
    Family,
    Single,
}
/// A budget file read, its paths resolved.
#[derive(Debug, Clone)]
pub struct Budget {
    pub aircraft: PathBuf,
    /// The aircraft file as the budget file names it (what the records say).
    pub aircraft_as_named: String,
    pub targets: Vec<Target>,
    /// Also the wing's drag strip by strip.
    pub strips: bool,
    /// The pod allowances (CD0 on the wing area) besides the tables' own.
    pub extra_cd0: Vec<f64>,
    /// `[[body]]` tables of an aircraft file: the pod described, flown with no allowance.
    pub body: Vec<toml::Table>,
    /// The parametric propeller that made the drive's map, solved again with one
    /// section along the blade.
    pub map_recipe: Option<MapRecipe>,
    /// APC's PER3 table of the nearest size, and the diameter (m) it is taken at.
    pub per3: Option<(PathBuf, f64)>,
    /// A fitted cell of the same chemistry, taken at the drive cell's capacity.
    pub fitted_cell: Option<String>,
    /// Secondary currents (A) besides the drive's.
    pub secondary_a: Vec<f64>,
    /// A landing reserve, a fraction of the rated capacity.
    pub reserve: Option<f64>,
}

impl Budget {
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read budget file {}", path.display()))?;
        Self::parse(&text, path)
    }

    /// A budget file's text; `path` is where it was read (its paths are relative to it).
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let at = format!("budget file {}", path.display());
        let raw: Raw =
            toml::from_str(text).map_err(|e| tailless_formats::keys::toml_error(&at, text, &e))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let resolve = |s: &str| -> Result<PathBuf> {
            let p = dir.join(s);
            std::path::absolute(&p).with_context(|| format!("{at}: cannot resolve {s}"))
        };
        let aircraft = resolve(&raw.aircraft)?;
        if !aircraft.is_file() {
            bail!("{at}: aircraft = \"{}\": no such file", raw.aircraft);
        }
        let mut targets = vec![];
        for t in &raw.target {
            let s = units::duration_s(&t.endurance)
                .map_err(|e| anyhow::anyhow!("{at}: target {}: endurance {e}", t.name))?;
            if !(s > 0.0 && s.is_finite()) {
                bail!("{at}: target {}: endurance {s} s must be above 0", t.name);
            }
            targets.push(Target {
                name: t.name.clone(),
                endurance_s: s,
            });
        }
        let pod = raw.pod.unwrap_or(RawPod {
            extra_cd0: vec![],
            body: vec![],
        });
        if let Some(x) = pod.extra_cd0.iter().find(|x| !(0.0..=0.1).contains(*x)) {
            bail!("{at}: pod.extra_cd0 {x} is outside [0, 0.1]");
        }
        let (map_recipe, per3) = match raw.propeller {
            Some(p) => {
                let per3 = match (p.per3, p.per3_diameter) {
                    (Some(f), Some(d)) => {
                        let file = resolve(&f)?;
                        if !file.is_file() {
                            bail!("{at}: propeller.per3 = \"{f}\": no such file");
                        }
                        let d = units::length_m(&d)
                            .map_err(|e| anyhow::anyhow!("{at}: propeller.per3_diameter: {e}"))?;
                        Some((file, d))
                    }
                    (None, None) => None,
                    _ => bail!("{at}: propeller.per3 and per3_diameter go together"),
                };
                let recipe = p.map.map(|m| MapRecipe::of(m, &at)).transpose()?;
                (recipe, per3)
            }
            None => (None, None),
        };
        let mut secondary_a = vec![];
        for c in raw.secondary.map(|s| s.currents).unwrap_or_default() {
            let a = units::current_a(&c)
                .map_err(|e| anyhow::anyhow!("{at}: secondary.currents: {e}"))?;
            if !(0.0..=100.0).contains(&a) {
                bail!("{at}: secondary.currents: {a} A is outside [0, 100]");
            }
            secondary_a.push(a);
        }
        let reserve = match raw.end {
            Some(e) => {
                let f = units::fraction(&e.reserve)
                    .map_err(|x| anyhow::anyhow!("{at}: end.reserve: {x}"))?;
                if !(0.0..=0.95).contains(&f) {
                    bail!("{at}: end.reserve {f} is outside [0, 0.95] of the rated capacity");
                }
                Some(f)
            }
            None => None,
        };
        Ok(Budget {
            aircraft,
            aircraft_as_named: raw.aircraft.clone(),
            targets,
            strips: raw.wing_drag.is_some_and(|w| w.strips),
            extra_cd0: pod.extra_cd0,
            body: pod.body,
            map_recipe,
            per3,
            fitted_cell: raw.cell.map(|c| c.fitted),
            secondary_a,
            reserve,
        })
    }
}
