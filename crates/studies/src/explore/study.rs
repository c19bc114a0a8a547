//! The study file: the baseline aircraft (its drive and mission come with it), the design
//! variables by path into the aircraft or drive file (or the parametric propeller), the
//! sampling, AVL's resolution and the filters. Everything a case needs is computed from
//! the file and the case's index, so every shard of a study sees the same cases.

use anyhow::{Context, Result, anyhow, bail};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use tailless_analyses::sampling::{self, Method};
use tailless_drivers::avl::deck::Lattice;
use tailless_formats::keys;
use tailless_formats::units;
use tailless_pipeline::{Resolution, hash};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    name: Option<String>,
    /// The baseline aircraft file, relative to the study file.
    aircraft: String,
    /// The mission flown (default: the aircraft file's `mission`).
    mission: Option<String>,
    sampling: SamplingSpec,
    propeller: Option<PropellerSpec>,
    #[serde(default)]
    avl: AvlSpec,
    #[serde(default)]
    tables: TablesSpec,
    #[serde(rename = "variable", default)]
    variables: Vec<VariableSpec>,
    /// Expressions over responses and variables, `name op number` (op one of < <= > >=),
    /// all to hold for a case to pass.
    #[serde(default)]
    filters: Vec<String>,
    #[serde(default)]
    rules: Rules,
}

/// How a case's other fields follow its variables (the thesis's 10.5 assumptions).
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rules {
    /// The motor's resistance and no-load current from its Kv (and the aircraft's
    /// `motor` component mass) by the reduced-order regressions, not the drive file's
    /// values (which belong to the baseline's Kv).
    #[serde(default)]
    pub motor_from_kv: bool,
    /// The structure's mass in proportion to the wing's reference area (`structure.mode
    /// = "mass"` and `wing.target_area` in the aircraft file).
    #[serde(default)]
    pub structure_scales_with_area: bool,
    /// Where the motor's full-throttle static current (sea level) exceeds its rating,
    /// the motor's and ESC's ratings are raised to this factor times it.
    pub rating_from_static_current: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SamplingSpec {
    method: Method,
    /// Cases (Latin hypercube, Sobol).
    cases: Option<usize>,
    /// Levels of every variable (full factorial) unless the variable gives its own.
    levels: Option<usize>,
    #[serde(default = "one")]
    seed: u64,
}

fn one() -> u64 {
    1
}

/// The parametric propeller each case's map is computed for (native solver).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PropellerSpec {
    diameter: String,
    pitch: String,
    #[serde(default = "two")]
    blades: u32,
    #[serde(default = "apce")]
    style: String,
}

fn two() -> u32 {
    2
}

fn apce() -> String {
    "apce".into()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AvlSpec {
    #[serde(default = "chordwise")]
    chordwise: u32,
    #[serde(default = "spanwise")]
    spanwise: u32,
    #[serde(default = "alpha_step")]
    alpha_step_deg: f64,
    #[serde(default = "cl_step")]
    cl_step: f64,
}

fn chordwise() -> u32 {
    8
}
fn spanwise() -> u32 {
    16
}
fn alpha_step() -> f64 {
    2.0
}
fn cl_step() -> f64 {
    0.1
}

impl Default for AvlSpec {
    fn default() -> Self {
        Self {
            chordwise: chordwise(),
            spanwise: spanwise(),
            alpha_step_deg: alpha_step(),
            cl_step: cl_step(),
        }
    }
}

/// The table pipeline's settings, as `tailless tables`'s flags.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TablesSpec {
    #[serde(default = "half")]
    pub laminar_fraction: f64,
    #[serde(default = "extra")]
    pub extra_cd0: f64,
    /// Altitude of the trimmed CD table's air (m, or with a unit).
    #[serde(default = "zero")]
    pub reference_altitude: String,
    /// "whole" (the default, as `tailless tables`) or "to_stall": see `--polars`.
    #[serde(default)]
    pub polars: tailless_pipeline::PolarExtent,
}

fn half() -> f64 {
    0.5
}
fn extra() -> f64 {
    0.005
}
fn zero() -> String {
    "0 m".into()
}

impl Default for TablesSpec {
    fn default() -> Self {
        Self {
            laminar_fraction: half(),
            extra_cd0: extra(),
            reference_altitude: zero(),
            polars: tailless_pipeline::PolarExtent::Whole,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VariableSpec {
    /// `aircraft.<path>`, `drive.<path>` (TOML keys, `name[i]` for the i-th table of an
    /// array) or `propeller.diameter | pitch | pitch_to_diameter`.
    path: String,
    /// Column name (default: the path).
    name: Option<String>,
    /// Low and high, in `unit`.
    range: [f64; 2],
    /// The unit the range is in, as the files take them ("ft^2", "deg", "in", …); none:
    /// the field's own.
    unit: Option<String>,
    /// Levels for a full factorial.
    levels: Option<usize>,
}

/// Which file a variable changes, and where.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    Aircraft(Vec<Key>),
    Drive(Vec<Key>),
    PropellerDiameter,
    PropellerPitch,
    PropellerPitchToDiameter,
}

/// One step of a path: a table key, or an array element.
#[derive(Debug, Clone, PartialEq)]
pub enum Key {
    Name(String),
    Index(usize),
}

#[derive(Debug, Clone)]
pub struct Variable {
    pub name: String,
    pub target: Target,
    pub low: f64,
    pub high: f64,
    pub unit: Option<String>,
    levels: Option<usize>,
}

/// The parametric propeller's baseline, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Propeller {
    pub diameter_m: f64,
    pub pitch_m: f64,
    pub blades: u32,
    pub style: &'static str,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Op {
    Lt,
    Le,
    Gt,
    Ge,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Filter {
    pub text: String,
    pub name: String,
    pub op: Op,
    pub value: f64,
}

impl Filter {
    pub fn parse(text: &str) -> Result<Self> {
        let t = text.trim();
        for (sym, op) in [("<=", Op::Le), (">=", Op::Ge), ("<", Op::Lt), (">", Op::Gt)] {
            if let Some((name, value)) = t.split_once(sym) {
                let value: f64 = value.trim().parse().map_err(|_| {
                    anyhow!("filter \"{text}\": the right side must be a number (SI)")
                })?;
                let name = name.trim().to_string();
                if name.is_empty() {
                    bail!("filter \"{text}\": no response named on the left");
                }
                return Ok(Self {
                    text: t.to_string(),
                    name,
                    op,
                    value,
                });
            }
        }
        bail!("filter \"{text}\": write `name op number` with op one of < <= > >=")
    }

    pub fn holds(&self, x: f64) -> bool {
        match self.op {
            Op::Lt => x < self.value,
            Op::Le => x <= self.value,
            Op::Gt => x > self.value,
            Op::Ge => x >= self.value,
        }
    }
}

/// A study, resolved against its file's directory.
#[derive(Debug, Clone)]
pub struct Study {
    pub name: String,
    /// FNV-1a of the study file's text and the baseline's files: records of another study
    /// are never mixed with this one's.
    pub id: String,
    pub aircraft: PathBuf,
    pub mission: PathBuf,
    pub variables: Vec<Variable>,
    pub propeller: Option<Propeller>,
    pub resolution: Resolution,
    pub tables: TablesSpec,
    pub filters: Vec<Filter>,
    pub rules: Rules,
    method: Method,
    cases: Option<usize>,
    levels: Option<usize>,
    seed: u64,
}

fn parse_path(path: &str) -> Result<Vec<Key>> {
    let mut keys = vec![];
    for part in path.split('.') {
        let (name, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            bail!("path \"{path}\": an empty key");
        }
        keys.push(Key::Name(name.to_string()));
        let mut rest = rest;
        while let Some(r) = rest.strip_prefix('[') {
            let (idx, after) = r
                .split_once(']')
                .ok_or_else(|| anyhow!("path \"{path}\": `[` without `]`"))?;
            let i: usize = idx
                .parse()
                .map_err(|_| anyhow!("path \"{path}\": index `{idx}` is not a number"))?;
            keys.push(Key::Index(i));
            rest = after;
        }
        if !rest.is_empty() {
            bail!("path \"{path}\": `{rest}` after an index");
        }
    }
    Ok(keys)
}

impl Study {
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read study file {}", path.display()))?;
        let f: StudyFile = toml::from_str(&text)
            .map_err(|e| keys::toml_error(&format!("study file {}", path.display()), &text, &e))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::resolve(f, dir).with_context(|| format!("study file {}", path.display()))
    }

    fn resolve(f: StudyFile, dir: &Path) -> Result<Self> {
        let aircraft = std::path::absolute(dir.join(&f.aircraft))?;
        let ac_text = std::fs::read_to_string(&aircraft)
            .with_context(|| format!("aircraft: cannot read {}", aircraft.display()))?;
        let ac: toml::Table = toml::from_str(&ac_text)
            .with_context(|| format!("aircraft file {}", aircraft.display()))?;
        let ac_dir = aircraft.parent().unwrap_or(Path::new("."));
        let mission = match &f.mission {
            Some(m) => dir.join(m),
            None => {
                ac_dir.join(ac.get("mission").and_then(|m| m.as_str()).ok_or_else(|| {
                    anyhow!("mission: not given, and the aircraft file names none")
                })?)
            }
        };
        let mission = std::path::absolute(mission)?;
        let drive_path = ac_dir.join(
            ac.get("drive")
                .and_then(|m| m.as_str())
                .ok_or_else(|| anyhow!("aircraft file {}: no `drive`", aircraft.display()))?,
        );
        let drive_text = std::fs::read_to_string(&drive_path)
            .with_context(|| format!("cannot read drive file {}", drive_path.display()))?;
        let drive: toml::Table = toml::from_str(&drive_text)
            .with_context(|| format!("drive file {}", drive_path.display()))?;
        let propeller = f
            .propeller
            .as_ref()
            .map(|p| -> Result<Propeller> {
                let style = match p.style.as_str() {
                    "apce" => "apce",
                    "apcsf" => "apcsf",
                    s => bail!("propeller.style \"{s}\": apce or apcsf"),
                };
                if !(2..=6).contains(&p.blades) {
                    bail!("propeller.blades {}: 2..6", p.blades);
                }
                Ok(Propeller {
                    diameter_m: units::length_m(&p.diameter)
                        .map_err(|e| anyhow!("propeller.diameter: {e}"))?,
                    pitch_m: units::length_m(&p.pitch)
                        .map_err(|e| anyhow!("propeller.pitch: {e}"))?,
                    blades: p.blades,
                    style,
                })
            })
            .transpose()?;
        let mut variables = vec![];
        for v in &f.variables {
            let name = v.name.clone().unwrap_or_else(|| v.path.clone());
            let target = match v.path.split_once('.') {
                Some(("aircraft", p)) => {
                    let keys = parse_path(p)?;
                    lookup(&ac, &keys).ok_or_else(|| {
                        anyhow!("variable {name}: the aircraft file has no `{p}`")
                    })?;
                    Target::Aircraft(keys)
                }
                Some(("drive", p)) => {
                    let keys = parse_path(p)?;
                    lookup(&drive, &keys)
                        .ok_or_else(|| anyhow!("variable {name}: the drive file has no `{p}`"))?;
                    Target::Drive(keys)
                }
                Some(("propeller", p)) => {
                    if propeller.is_none() {
                        bail!("variable {name}: a [propeller] table is needed to vary it");
                    }
                    match p {
                        "diameter" => Target::PropellerDiameter,
                        "pitch" => Target::PropellerPitch,
                        "pitch_to_diameter" => Target::PropellerPitchToDiameter,
                        _ => bail!(
                            "variable {name}: propeller.{p}: diameter, pitch or pitch_to_diameter"
                        ),
                    }
                }
                _ => bail!(
                    "variable {name}: path \"{}\" must start with aircraft., drive. or propeller.",
                    v.path
                ),
            };
            let [low, high] = v.range;
            if !(low.is_finite() && high.is_finite() && low <= high) {
                bail!("variable {name}: range [{low}, {high}]: finite, low ≤ high");
            }
            if let Some(u) = &v.unit {
                // The unit must be one the files read: try it on the low end.
                si(low, u).map_err(|e| anyhow!("variable {name}: unit \"{u}\": {e}"))?;
            }
            if variables.iter().any(|x: &Variable| x.name == name) {
                bail!("variable {name}: named twice");
            }
            variables.push(Variable {
                name,
                target,
                low,
                high,
                unit: v.unit.clone(),
                levels: v.levels,
            });
        }
        if variables.is_empty() {
            bail!("no [[variable]]: nothing to explore");
        }
        let filters = f
            .filters
            .iter()
            .map(|t| Filter::parse(t))
            .collect::<Result<Vec<_>>>()?;
        let resolution = Resolution {
            lattice: Lattice {
                chordwise: f.avl.chordwise,
                spanwise: f.avl.spanwise,
            },
            alpha_step_deg: f.avl.alpha_step_deg,
            cl_step: f.avl.cl_step,
        };
        resolution.check().context("[avl]")?;
        units::length_m(&f.tables.reference_altitude)
            .map_err(|e| anyhow!("tables.reference_altitude: {e}"))?;
        if !(0.0..=1.0).contains(&f.tables.laminar_fraction) {
            bail!(
                "tables.laminar_fraction {}: 0..1",
                f.tables.laminar_fraction
            );
        }
        match f.sampling.method {
            Method::Factorial => {
                for v in &variables {
                    let l = v.levels.or(f.sampling.levels).ok_or_else(|| {
                        anyhow!(
                            "variable {}: a factorial needs levels (here or in [sampling])",
                            v.name
                        )
                    })?;
                    if !(1..=1000).contains(&l) {
                        bail!("variable {}: levels {l}: 1..1000", v.name);
                    }
                }
            }
            Method::Lhs | Method::Sobol => match f.sampling.cases {
                Some(n) if (1..=10_000_000).contains(&n) => {}
                Some(n) => bail!("sampling.cases {n}: 1..10000000"),
                None => bail!("sampling.cases: how many cases"),
            },
        }
        if f.rules.structure_scales_with_area {
            let mode = ac
                .get("structure")
                .and_then(|t| t.get("mode"))
                .and_then(|m| m.as_str());
            let area = ac.get("wing").and_then(|w| w.get("target_area"));
            if mode != Some("mass") || area.is_none() {
                bail!(
                    "rules.structure_scales_with_area: the aircraft needs structure.mode = \"mass\" and wing.target_area"
                );
            }
        }
        if f.rules.motor_from_kv && component_mass_kg(&ac, "motor").is_none() {
            bail!(
                "rules.motor_from_kv: the aircraft needs a component named \"motor\" with a mass"
            );
        }
        if let Some(k) = f.rules.rating_from_static_current
            && !(1.0..=5.0).contains(&k)
        {
            bail!("rules.rating_from_static_current {k}: 1..5");
        }
        let mission_text = std::fs::read_to_string(&mission)
            .with_context(|| format!("cannot read mission file {}", mission.display()))?;
        // The study as parsed, not its text: comments and layout may change under a
        // running study without orphaning its records.
        let id = hash(&[
            &format!("{f:?}"),
            &ac_text,
            &drive_text,
            &mission_text,
            env!("CARGO_PKG_VERSION"),
        ]);
        Ok(Self {
            name: f
                .name
                .clone()
                .unwrap_or_else(|| format!("{} study", aircraft.display())),
            id,
            aircraft,
            mission,
            variables,
            propeller,
            resolution,
            tables: f.tables,
            filters,
            rules: f.rules,
            method: f.sampling.method,
            cases: f.sampling.cases,
            levels: f.sampling.levels,
            seed: f.sampling.seed,
        })
    }

    /// Every case's variable values (in each variable's unit), in case order.
    pub fn points(&self) -> Result<Vec<Vec<f64>>> {
        let dims = self.variables.len();
        let unit = match self.method {
            Method::Factorial => {
                let levels: Vec<usize> = self
                    .variables
                    .iter()
                    .map(|v| v.levels.or(self.levels).unwrap_or(1))
                    .collect();
                sampling::factorial(&levels)?
            }
            Method::Lhs => sampling::latin_hypercube(self.cases.unwrap_or(1), dims, self.seed),
            Method::Sobol => sampling::sobol(self.cases.unwrap_or(1), dims)?,
        };
        Ok(unit
            .into_iter()
            .map(|u| {
                self.variables
                    .iter()
                    .zip(u)
                    .map(|(v, t)| v.low + t * (v.high - v.low))
                    .collect()
            })
            .collect())
    }

    /// The baseline's own value of every variable, in the variable's unit.
    pub fn baseline_values(&self, aircraft: &toml::Table, drive: &toml::Table) -> Result<Vec<f64>> {
        self.variables
            .iter()
            .map(|v| {
                let from_file = |t: &toml::Table, keys: &[Key]| -> Result<f64> {
                    let x = lookup(t, keys).ok_or_else(|| anyhow!("no value"))?;
                    match &v.unit {
                        Some(u) => {
                            let (parse, one) = parser_of(u).map_err(|e| anyhow!(e))?;
                            let si = quantity(x, parse)
                                .ok_or_else(|| anyhow!("{x} is not a quantity in {u}'s kind"))?;
                            Ok(si / one)
                        }
                        None => x
                            .as_float()
                            .or_else(|| x.as_integer().map(|i| i as f64))
                            .ok_or_else(|| {
                                anyhow!("{x} is not a number (give the variable a unit)")
                            }),
                    }
                };
                let in_unit = |m: f64| -> Result<f64> {
                    Ok(match &v.unit {
                        Some(u) => m / si(1.0, u).map_err(|e| anyhow!(e))?,
                        None => m,
                    })
                };
                let p = self.propeller.as_ref();
                match &v.target {
                    Target::Aircraft(k) => from_file(aircraft, k),
                    Target::Drive(k) => from_file(drive, k),
                    Target::PropellerDiameter => in_unit(p.map_or(0.0, |p| p.diameter_m)),
                    Target::PropellerPitch => in_unit(p.map_or(0.0, |p| p.pitch_m)),
                    Target::PropellerPitchToDiameter => {
                        Ok(p.map_or(0.0, |p| p.pitch_m / p.diameter_m))
                    }
                }
                .with_context(|| format!("variable {}: the baseline's value", v.name))
            })
            .collect()
    }

    pub fn method(&self) -> Method {
        self.method
    }
}

/// The mass of the aircraft's component `name`, kg.
pub fn component_mass_kg(ac: &toml::Table, name: &str) -> Option<f64> {
    ac.get("component")?
        .as_array()?
        .iter()
        .find(|c| c.get("name").and_then(|n| n.as_str()) == Some(name))?
        .get("mass")
        .and_then(|m| quantity(m, units::mass_kg))
}

/// A quantity field (text with a unit, or an SI number) in SI, by `parse`.
pub fn quantity(v: &toml::Value, parse: fn(&str) -> Result<f64, String>) -> Option<f64> {
    match v {
        toml::Value::String(s) => parse(s).ok(),
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The value at `keys`, if there is one.
pub fn lookup<'a>(t: &'a toml::Table, keys: &[Key]) -> Option<&'a toml::Value> {
    let (Key::Name(first), rest) = keys.split_first()? else {
        return None;
    };
    let mut v = t.get(first)?;
    for k in rest {
        v = match k {
            Key::Name(n) => v.as_table()?.get(n)?,
            Key::Index(i) => v.as_array()?.get(*i)?,
        };
    }
    Some(v)
}

/// Sets the value at `keys` (which must exist).
pub fn set(t: &mut toml::Table, keys: &[Key], value: toml::Value) -> Result<()> {
    let Some((Key::Name(first), rest)) = keys.split_first() else {
        bail!("a path must start with a key");
    };
    let mut v = t.get_mut(first).ok_or_else(|| anyhow!("no `{first}`"))?;
    for k in rest {
        v = match k {
            Key::Name(n) => v
                .as_table_mut()
                .and_then(|t| t.get_mut(n))
                .ok_or_else(|| anyhow!("no `{n}`"))?,
            Key::Index(i) => v
                .as_array_mut()
                .and_then(|a| a.get_mut(*i))
                .ok_or_else(|| anyhow!("no element {i}"))?,
        };
    }
    *v = value;
    Ok(())
}

type Parse = fn(&str) -> Result<f64, String>;

/// A value in `unit` in SI, by whichever of the files' quantity parsers takes the unit.
pub fn si(value: f64, unit: &str) -> Result<f64, String> {
    let (parse, _) = parser_of(unit)?;
    parse(&format!("{value} {unit}"))
}

/// The quantity parser that reads `unit`, and one `unit` in SI.
fn parser_of(unit: &str) -> Result<(Parse, f64), String> {
    let parsers: [Parse; 10] = [
        units::length_m,
        units::area_m2,
        units::angle_rad,
        units::mass_kg,
        units::speed_m_s,
        units::current_a,
        units::voltage_v,
        units::resistance_ohm,
        units::capacity_ah,
        units::force_n,
    ];
    parsers
        .iter()
        .find_map(|p| p(&format!("1 {unit}")).ok().map(|one| (*p, one)))
        .ok_or_else(|| "not a length, area, angle, mass, speed, current, voltage, resistance, capacity or force unit".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_take_keys_and_indices() {
        assert_eq!(
            parse_path("wing.section[0].sweep").unwrap(),
            vec![
                Key::Name("wing".into()),
                Key::Name("section".into()),
                Key::Index(0),
                Key::Name("sweep".into())
            ]
        );
        assert!(parse_path("wing..x").is_err());
        assert!(parse_path("a[x]").is_err());
        assert!(parse_path("a[1").is_err());
        let mut t: toml::Table =
            toml::from_str("[wing]\n[[wing.section]]\nsweep = \"15 deg\"\n").unwrap();
        let keys = parse_path("wing.section[0].sweep").unwrap();
        assert_eq!(lookup(&t, &keys).and_then(|v| v.as_str()), Some("15 deg"));
        set(&mut t, &keys, toml::Value::String("20 deg".into())).unwrap();
        assert_eq!(lookup(&t, &keys).and_then(|v| v.as_str()), Some("20 deg"));
        assert!(lookup(&t, &parse_path("wing.section[1].sweep").unwrap()).is_none());
    }

    #[test]
    fn units_convert_to_si_and_filters_compare() {
        assert!((si(8.0, "ft^2").unwrap() - 8.0 * 0.092_903_04).abs() < 1e-12);
        assert!((si(12.0, "in").unwrap() - 0.3048).abs() < 1e-12);
        assert!((si(180.0, "deg").unwrap() - std::f64::consts::PI).abs() < 1e-12);
        assert!(si(1.0, "furlong per fortnight").is_err());
        let f = Filter::parse("static_margin >= 0.06").unwrap();
        assert_eq!(
            (f.name.as_str(), f.op, f.value),
            ("static_margin", Op::Ge, 0.06)
        );
        assert!(f.holds(0.06) && !f.holds(0.0599));
        let f = Filter::parse("span_m < 3").unwrap();
        assert!(f.holds(2.99) && !f.holds(3.0));
        assert!(Filter::parse("span_m = 3").is_err());
        assert!(Filter::parse("span_m < three").is_err());
        assert!(Filter::parse(" <= 3").is_err());
    }
}
