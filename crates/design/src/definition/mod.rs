//! The aircraft definition (`aircraft.toml`): the wing's sections and controls, the
//! components and structure for the mass table, and the drive and mission files by path.
//! Quantities take units as text ("12 in", "8.186 ft^2", "15 deg", "7.573 kg") or SI
//! numbers. The schema, field by field, is `tables/itu-tailless/aircraft.toml`.

use crate::fields::Fields;
use crate::geometry::airfoil::Airfoil;
use crate::geometry::wing::{Control, ControlKind, SectionDef, Wing};
use crate::units;
use anyhow::{Result, anyhow, bail};
use std::path::{Path, PathBuf};
use toml::{Table, Value};

mod body;
pub use body::{Body, BodyKind};

/// A mass in the mass table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Component {
    pub name: String,
    pub description: String,
    pub mass_kg: f64,
    /// Body frame, m; components without one count in the total mass only.
    pub cg_m: Option<[f64; 3]>,
    /// About the component's own CG, body axes, kg·m²: [[Ixx, −Ixy, −Ixz], …] as a tensor.
    pub inertia_kg_m2: Option<[[f64; 3]; 3]>,
    pub payload: bool,
}

/// How the structure's mass is found (MODELS §6).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum Structure {
    /// Monocoque shell over the wetted area: `m = Swet·ρ·t` (11).
    Shell {
        density_kg_m3: f64,
        thickness_m: f64,
    },
    /// A fraction `MF` of the total: `m = MF/(1 − MF)·Σ other masses`.
    MassFraction(f64),
    /// A given mass, kg.
    Mass(f64),
}

#[derive(Debug, Clone)]
pub struct Aircraft {
    pub name: String,
    pub dir: PathBuf,
    pub wing: Wing,
    pub components: Vec<Component>,
    pub structure: Option<Structure>,
    pub drive: Option<PathBuf>,
    pub mission: Option<PathBuf>,
    pub packing: Option<Packing>,
    /// Pods, nacelles: their drag is built up apart from the wing's, their masses are in
    /// `components` (as "body <name>") where given.
    pub bodies: Vec<Body>,
    pub boundary_layer: BoundaryLayer,
    /// Where the definition came from (a file, or the name a study gave it) and its
    /// text: what a bundle's provenance records of it.
    pub origin: PathBuf,
    pub text: String,
}

/// How the section polars' boundary layer transitions (`[boundary_layer]`), as Xfoil's
/// `VPAR` takes it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BoundaryLayer {
    /// e^N amplification ratio at transition. Default 9, Xfoil's own (Drela's "average
    /// wind tunnel"): the thesis's polars and the committed bundle use it; a painted or
    /// sanded foam wing in gusty air is nearer 5–7, a polished sailplane 11–13.
    pub ncrit: f64,
    /// Transition forced (a trip, a seam, the spar cap's step) at these chord fractions of
    /// the upper and lower surfaces, unless free transition comes first; default 1, free.
    pub xtr_top: f64,
    pub xtr_bottom: f64,
}

impl Default for BoundaryLayer {
    fn default() -> Self {
        Self {
            ncrit: 9.0,
            xtr_top: 1.0,
            xtr_bottom: 1.0,
        }
    }
}

/// Where and how the battery cells are packed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Packing {
    pub cell: CellShape,
    /// Chords given to the packer are scaled by this (skin and structure thickness).
    pub shrink: f64,
    /// The total cell count is cut (aft cells first) to a multiple of this: the series count.
    pub series_multiple: usize,
    /// A component the packed cells stand in for (removed from the mass table).
    pub replaces: Option<String>,
    pub regions: Vec<PackRegion>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PackRegion {
    pub region: Region,
    pub mirror: bool,
    /// Cells per region, both sides together when mirrored.
    pub min_cells: usize,
    pub max_cells: Option<usize>,
}

fn tables<'a>(t: &'a Table, key: &str, at: &str) -> Result<Vec<&'a Table>> {
    match t.get(key) {
        None => Ok(vec![]),
        Some(Value::Array(a)) => a
            .iter()
            .enumerate()
            .map(|(k, v)| {
                v.as_table()
                    .ok_or_else(|| anyhow!("{at}.{key}[{k}] must be a table"))
            })
            .collect(),
        Some(_) => bail!("{at}.{key} must be an array of tables ([[{key}]])"),
    }
}

fn only(t: &Table, at: &str, allowed: &[&str]) -> Result<()> {
    tailless_formats::keys::only(t, at, allowed)
}

fn string(f: &Fields, key: &str) -> Result<Option<String>> {
    match f.t.get(key) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s.clone())),
        Some(v) => Err(f.err(key, format!("expected text, got {v}"))),
    }
}

fn vector(f: &Fields, key: &str) -> Result<Option<[f64; 3]>> {
    match f.t.get(key) {
        None => Ok(None),
        Some(Value::Array(a)) if a.len() == 3 => {
            let mut out = [0.0; 3];
            for (k, v) in a.iter().enumerate() {
                out[k] = match v {
                    Value::Integer(i) => *i as f64,
                    Value::Float(x) => *x,
                    Value::String(s) => units::length_m(s).map_err(|e| f.err(key, e))?,
                    other => {
                        return Err(f.err(key, format!("element {k} = {other} is not a length")));
                    }
                };
            }
            Ok(Some(out))
        }
        Some(v) => Err(f.err(key, format!("expected [x, y, z], got {v}"))),
    }
}

fn airfoil(
    dir: &Path,
    f: &Fields,
    key: &str,
    cache: &mut Vec<(PathBuf, Airfoil)>,
) -> Result<Airfoil> {
    let name =
        string(f, key)?.ok_or_else(|| f.err(key, "missing (a Selig or Lednicer .dat file)"))?;
    let path = dir.join(&name);
    if let Some((_, a)) = cache.iter().find(|(p, _)| *p == path) {
        return Ok(a.clone());
    }
    if !path.exists() {
        return Err(f.err(
            key,
            format!(
                "airfoil file '{name}' not found (looked for {})",
                path.display()
            ),
        ));
    }
    let a = Airfoil::load(&path)?;
    cache.push((path, a.clone()));
    Ok(a)
}

impl Aircraft {
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow!("cannot read aircraft file {}: {e}", path.display()))?;
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        Self::parse(&text, &dir, path)
    }

    pub fn parse(text: &str, dir: &Path, origin: &Path) -> Result<Self> {
        let root: Table = toml::from_str(text).map_err(|e| {
            tailless_formats::keys::toml_error(
                &format!("aircraft file {}", origin.display()),
                text,
                &e,
            )
        })?;
        let mut ac = Self::read(&root, dir, origin)
            .map_err(|e| tailless_formats::keys::locate(e, &root, text))?;
        ac.text = text.to_string();
        Ok(ac)
    }

    /// The aircraft of a TOML table (a study's case, written in memory), its paths
    /// relative to `dir`, called `origin` in errors and provenance.
    pub fn from_table(root: &Table, dir: &Path, origin: &Path) -> Result<Self> {
        let text = toml::to_string(root)?;
        Self::parse(&text, dir, origin)
    }

    fn read(root: &Table, dir: &Path, origin: &Path) -> Result<Self> {
        let at = format!("aircraft file {}", origin.display());
        only(
            root,
            &at,
            &[
                "name",
                "wing",
                "component",
                "structure",
                "drive",
                "mission",
                "packing",
                "cell",
                "body",
                "boundary_layer",
            ],
        )?;
        let top = Fields {
            t: root,
            at: at.clone(),
        };
        let name = string(&top, "name")?.unwrap_or_else(|| "aircraft".into());
        let wing_t = root
            .get("wing")
            .and_then(Value::as_table)
            .ok_or_else(|| anyhow!("{at}: no [wing] table"))?;
        let wat = format!("{at} [wing]");
        only(
            wing_t,
            &wat,
            &["section", "target_area", "target_aspect_ratio"],
        )?;
        let wf = Fields {
            t: wing_t,
            at: wat.clone(),
        };
        let mut cache = vec![];
        let mut defs = vec![];
        for (k, s) in tables(wing_t, "section", &wat)?.into_iter().enumerate() {
            let sat = format!("{at} wing.section[{k}]");
            only(
                s,
                &sat,
                &[
                    "root_chord",
                    "span",
                    "taper",
                    "sweep",
                    "dihedral",
                    "twist",
                    "twist_pivot",
                    "root_airfoil",
                    "tip_airfoil",
                    "thickness_scaler",
                    "control",
                ],
            )?;
            let f = Fields {
                t: s,
                at: sat.clone(),
            };
            let thickness = f.number("thickness_scaler", Some(1.0), 0.1, 3.0)?;
            let root_airfoil =
                airfoil(dir, &f, "root_airfoil", &mut cache)?.thickness_scaled(thickness);
            let tip_airfoil = match string(&f, "tip_airfoil")? {
                Some(_) => airfoil(dir, &f, "tip_airfoil", &mut cache)?.thickness_scaled(thickness),
                None => root_airfoil.clone(),
            };
            let mut controls = vec![];
            for (j, c) in tables(s, "control", &sat)?.into_iter().enumerate() {
                let cat = format!("{sat}.control[{j}]");
                only(
                    c,
                    &cat,
                    &[
                        "kind",
                        "span_start",
                        "span_end",
                        "root_chord_ratio",
                        "tip_chord_ratio",
                    ],
                )?;
                let cf = Fields {
                    t: c,
                    at: cat.clone(),
                };
                let kind = match string(&cf, "kind")?.as_deref() {
                    Some("elevon") => ControlKind::Elevon,
                    Some("aileron") => ControlKind::Aileron,
                    Some("flap") => ControlKind::Flap,
                    Some("slat") => ControlKind::Slat,
                    other => bail!("{cat}.kind = {other:?}: use elevon, aileron, flap or slat"),
                };
                let root_ratio = cf.number("root_chord_ratio", None, 0.0, 1.0)?;
                controls.push(Control {
                    kind,
                    span_start: cf.number("span_start", Some(0.0), 0.0, 1.0)?,
                    span_end: cf.number("span_end", Some(1.0), 0.0, 1.0)?,
                    root_chord_ratio: root_ratio,
                    tip_chord_ratio: cf.number("tip_chord_ratio", Some(root_ratio), 0.0, 1.0)?,
                });
            }
            defs.push(SectionDef {
                root_chord_m: f.quantity("root_chord", units::length_m)?,
                span_m: f.need("span", units::length_m)?,
                taper: f.number("taper", Some(1.0), -10.0, 10.0)?,
                sweep_rad: f.quantity("sweep", units::angle_rad)?.unwrap_or(0.0),
                dihedral_rad: f.quantity("dihedral", units::angle_rad)?.unwrap_or(0.0),
                twist_rad: f.quantity("twist", units::angle_rad)?.unwrap_or(0.0),
                twist_pivot: f.number("twist_pivot", Some(0.25), -1.0, 2.0)?,
                root_airfoil,
                tip_airfoil,
                controls,
            });
        }
        let wing = Wing::build(defs).map_err(|e| anyhow!("{at}: {e}"))?;
        let target_area = wf.quantity("target_area", units::area_m2)?;
        let target_ar = match wf.t.get("target_aspect_ratio") {
            None => None,
            Some(_) => Some(wf.number("target_aspect_ratio", None, 0.5, 50.0)?),
        };
        if let Some(s) = target_area
            && (s.is_nan() || s <= 0.0)
        {
            return Err(wf.err("target_area", format!("{s} m² must be positive")));
        }
        let wing = wing.to_targets(target_area, target_ar);
        let mut components = vec![];
        for (k, c) in tables(root, "component", &at)?.into_iter().enumerate() {
            let cat = format!("{at} component[{k}]");
            only(
                c,
                &cat,
                &["name", "description", "mass", "cg", "inertia", "payload"],
            )?;
            let f = Fields {
                t: c,
                at: cat.clone(),
            };
            let mass = f.need("mass", units::mass_kg)?;
            if mass.is_nan() || mass < 0.0 {
                return Err(f.err("mass", format!("{mass} kg must not be negative")));
            }
            let inertia = match c.get("inertia") {
                None => None,
                Some(_) => {
                    // [Ixx, Iyy, Izz] or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz], kg·m², products as ∫xy dm.
                    let v: Vec<f64> = c["inertia"]
                        .as_array()
                        .map(|a| {
                            a.iter()
                                .filter_map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)))
                                .collect()
                        })
                        .unwrap_or_default();
                    let (ixx, iyy, izz, ixy, ixz, iyz) = match v.as_slice() {
                        [a, b, cc] => (*a, *b, *cc, 0.0, 0.0, 0.0),
                        [a, b, cc, d, e, g] => (*a, *b, *cc, *d, *e, *g),
                        _ => return Err(f.err(
                            "inertia",
                            "expected [Ixx, Iyy, Izz] or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] in kg·m²",
                        )),
                    };
                    Some([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]])
                }
            };
            components.push(Component {
                name: string(&f, "name")?.ok_or_else(|| f.err("name", "missing"))?,
                description: string(&f, "description")?.unwrap_or_default(),
                mass_kg: mass,
                cg_m: vector(&f, "cg")?,
                inertia_kg_m2: inertia,
                payload: matches!(c.get("payload"), Some(Value::Boolean(true))),
            });
        }
        let bodies = body::parse_all(root, &at)?;
        let boundary_layer = match root.get("boundary_layer") {
            None => BoundaryLayer::default(),
            Some(Value::Table(t)) => {
                let bat = format!("{at} [boundary_layer]");
                only(t, &bat, &["ncrit", "xtr_top", "xtr_bottom"])?;
                let f = Fields { t, at: bat };
                BoundaryLayer {
                    ncrit: f.number("ncrit", Some(9.0), 0.1, 20.0)?,
                    xtr_top: f.number("xtr_top", Some(1.0), 0.0, 1.0)?,
                    xtr_bottom: f.number("xtr_bottom", Some(1.0), 0.0, 1.0)?,
                }
            }
            Some(_) => bail!("{at}: boundary_layer must be a table"),
        };
        for b in &bodies {
            if let Some(c) = b.component() {
                if components.iter().any(|o: &Component| o.name == c.name) {
                    bail!(
                        "{at}: body '{}' has a mass and a component is named '{}' too",
                        b.name,
                        c.name
                    );
                }
                components.push(c);
            }
        }
        let structure = match root.get("structure") {
            None => None,
            Some(Value::Table(t)) => {
                let sat = format!("{at} [structure]");
                only(
                    t,
                    &sat,
                    &["mode", "density", "thickness", "mass_fraction", "mass"],
                )?;
                let f = Fields { t, at: sat.clone() };
                Some(match string(&f, "mode")?.as_deref() {
                    Some("shell") => Structure::Shell {
                        density_kg_m3: f.number("density", None, 1.0, 20_000.0)?,
                        thickness_m: f.need("thickness", units::length_m)?,
                    },
                    Some("mass_fraction") => {
                        Structure::MassFraction(f.number("mass_fraction", None, 0.0, 0.95)?)
                    }
                    Some("mass") => Structure::Mass(f.need("mass", units::mass_kg)?),
                    other => bail!("{sat}.mode = {other:?}: use shell, mass_fraction or mass"),
                })
            }
            Some(_) => bail!("{at}: structure must be a table"),
        };
        let path_of =
            |key: &str| -> Result<Option<PathBuf>> { Ok(string(&top, key)?.map(|p| dir.join(p))) };
        let packing = match (root.get("packing"), root.get("cell")) {
            (None, None) => None,
            (Some(Value::Table(pt)), Some(Value::Table(ct))) => Some(parse_packing(pt, ct, &at)?),
            _ => bail!("{at}: packing needs both a [packing] and a [cell] table"),
        };
        Ok(Self {
            name,
            dir: dir.to_path_buf(),
            wing,
            components,
            structure,
            drive: path_of("drive")?,
            mission: path_of("mission")?,
            packing,
            bodies,
            boundary_layer,
            origin: origin.to_path_buf(),
            text: String::new(),
        })
    }
}

fn parse_packing(pt: &Table, ct: &Table, at: &str) -> Result<Packing> {
    let cat = format!("{at} [cell]");
    only(ct, &cat, &["length", "width", "height", "mass"])?;
    let cf = Fields { t: ct, at: cat };
    let cell = CellShape {
        length_m: cf.need("length", units::length_m)?,
        width_m: cf.need("width", units::length_m)?,
        height_m: cf.need("height", units::length_m)?,
        mass_kg: cf.need("mass", units::mass_kg)?,
    };
    for (name, v) in [
        ("length", cell.length_m),
        ("width", cell.width_m),
        ("height", cell.height_m),
    ] {
        if v.is_nan() || v <= 0.0 || v > 1.0 {
            return Err(cf.err(name, format!("{v} m must be in (0, 1] m")));
        }
    }
    let pat = format!("{at} [packing]");
    only(
        pt,
        &pat,
        &["shrink", "series_multiple", "replaces", "region"],
    )?;
    let pf = Fields {
        t: pt,
        at: pat.clone(),
    };
    let mut regions = vec![];
    for (k, r) in tables(pt, "region", &pat)?.into_iter().enumerate() {
        let rat = format!("{pat} region[{k}]");
        only(
            r,
            &rat,
            &[
                "name",
                "section",
                "fore_inboard",
                "fore_outboard",
                "aft_inboard",
                "aft_outboard",
                "span_start",
                "span_end",
                "mirror",
                "min_cells",
                "max_cells",
            ],
        )?;
        let f = Fields {
            t: r,
            at: rat.clone(),
        };
        let max = match r.get("max_cells") {
            None => None,
            Some(_) => Some(f.number("max_cells", None, 0.0, 1e5)? as usize),
        };
        regions.push(PackRegion {
            region: Region {
                name: string(&f, "name")?.unwrap_or_else(|| format!("region {k}")),
                section: f.number("section", Some(0.0), 0.0, 100.0)? as usize,
                fore_inboard: f.number("fore_inboard", None, 0.0, 1.0)?,
                fore_outboard: f.number("fore_outboard", None, 0.0, 1.0)?,
                aft_inboard: f.number("aft_inboard", None, 0.0, 1.0)?,
                aft_outboard: f.number("aft_outboard", None, 0.0, 1.0)?,
                span_start: f.number("span_start", Some(0.0), 0.0, 1.0)?,
                span_end: f.number("span_end", Some(1.0), 0.0, 1.0)?,
            },
            mirror: !matches!(r.get("mirror"), Some(Value::Boolean(false))),
            min_cells: f.number("min_cells", Some(0.0), 0.0, 1e5)? as usize,
            max_cells: max,
        });
    }
    if regions.is_empty() {
        bail!("{pat}: no [[packing.region]]");
    }
    Ok(Packing {
        cell,
        shrink: pf.number("shrink", Some(1.0), 0.5, 1.0)?,
        series_multiple: pf.number("series_multiple", Some(1.0), 1.0, 1000.0)? as usize,
        replaces: string(&pf, "replaces")?,
        regions,
    })
}

/// A packing region on one section (MODELS §7's six fractions), mirrored to both sides.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Region {
    pub name: String,
    pub section: usize,
    /// Chord fractions of the fore and aft bounds at the region's inboard and outboard ends.
    pub fore_inboard: f64,
    pub fore_outboard: f64,
    pub aft_inboard: f64,
    pub aft_outboard: f64,
    /// Span fractions of the section.
    pub span_start: f64,
    pub span_end: f64,
}

/// A cell: length along the slab (spanwise), width and height in the cut, mass.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CellShape {
    pub length_m: f64,
    pub width_m: f64,
    pub height_m: f64,
    pub mass_kg: f64,
}
