//! Bodies that hang under or sit on the wing (`[[body]]`): a centre pod, motor nacelles,
//! camera turrets. Their shape for the drag buildup, their mass for the mass table.

use super::{Component, only, string, vector};
use crate::fields::Fields;
use crate::units;
use anyhow::{Result, bail};
use toml::Table;

/// Which form-factor law a body's drag takes (Raymer §12.5.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyKind {
    /// A fuselage or pod: `FF = 0.9 + 5/λ^1.5 + λ/400`.
    Pod,
    /// A nacelle or store: `FF = 1 + 0.35/λ`.
    Nacelle,
}

/// A body, its axis along x (body frame: origin at the root leading edge, x aft, z up).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Body {
    pub name: String,
    pub description: String,
    pub kind: BodyKind,
    pub length_m: f64,
    /// The largest cross-section: width (y) and height (z), m; a round body has both equal.
    pub width_m: f64,
    pub height_m: f64,
    /// The nose (front end of the axis), m.
    pub nose_m: [f64; 3],
    /// As measured (CAD, a mesh); else estimated from the shape ([`Body`] in the analyses).
    pub wetted_area_m2: Option<f64>,
    /// Raymer's interference factor Q: 1.0 for a pod faired into the wing, 1.5 for a
    /// nacelle mounted directly on it, 1.3 within one diameter of it.
    pub interference: f64,
    /// Fraction of the body's length that runs laminar (0: all turbulent).
    pub laminar_fraction: f64,
    pub mass_kg: Option<f64>,
}

impl Body {
    /// The mass-table entry: at mid-length on the axis, the inertia of a uniform
    /// ellipsoid of the body's length, width and height (`I = m·(b² + c²)/20`).
    pub fn component(&self) -> Option<Component> {
        let m = self.mass_kg?;
        let (l, w, h) = (self.length_m, self.width_m, self.height_m);
        let [x, y, z] = self.nose_m;
        Some(Component {
            name: format!("body {}", self.name),
            description: self.description.clone(),
            mass_kg: m,
            cg_m: Some([x + 0.5 * l, y, z]),
            inertia_kg_m2: Some([
                [m * (w * w + h * h) / 20.0, 0.0, 0.0],
                [0.0, m * (l * l + h * h) / 20.0, 0.0],
                [0.0, 0.0, m * (l * l + w * w) / 20.0],
            ]),
            payload: false,
        })
    }
}

pub(super) fn parse(t: &Table, at: &str) -> Result<Body> {
    only(
        t,
        at,
        &[
            "name",
            "description",
            "kind",
            "length",
            "diameter",
            "width",
            "height",
            "nose",
            "wetted_area",
            "interference",
            "laminar_fraction",
            "mass",
        ],
    )?;
    let f = Fields {
        t,
        at: at.to_string(),
    };
    let kind = match string(&f, "kind")?.as_deref() {
        None | Some("pod") | Some("fuselage") => BodyKind::Pod,
        Some("nacelle") => BodyKind::Nacelle,
        Some(other) => return Err(f.err("kind", format!("'{other}': use pod or nacelle"))),
    };
    let length_m = f.need("length", units::length_m)?;
    let diameter = f.quantity("diameter", units::length_m)?;
    let (width_m, height_m) = match (
        diameter,
        f.quantity("width", units::length_m)?,
        f.quantity("height", units::length_m)?,
    ) {
        (Some(d), None, None) => (d, d),
        (None, Some(w), Some(h)) => (w, h),
        _ => bail!("{at}: give either diameter, or width and height"),
    };
    for (key, v) in [
        ("length", length_m),
        ("width", width_m),
        ("height", height_m),
    ] {
        let key = if diameter.is_some() && key != "length" {
            "diameter"
        } else {
            key
        };
        if !(v > 0.0 && v <= 10.0) {
            return Err(f.err(key, format!("{v} m must be in (0, 10] m")));
        }
    }
    let wetted_area_m2 = f.quantity("wetted_area", units::area_m2)?;
    if let Some(s) = wetted_area_m2
        && !(s > 0.0 && s <= 100.0)
    {
        return Err(f.err("wetted_area", format!("{s} m² must be in (0, 100] m²")));
    }
    let mass_kg = f.quantity("mass", units::mass_kg)?;
    if let Some(m) = mass_kg
        && !(0.0..=25.0).contains(&m)
    {
        return Err(f.err("mass", format!("{m} kg must be in [0, 25] kg")));
    }
    let default_q = match kind {
        BodyKind::Pod => 1.0,
        BodyKind::Nacelle => 1.5,
    };
    Ok(Body {
        name: string(&f, "name")?.ok_or_else(|| f.err("name", "missing"))?,
        description: string(&f, "description")?.unwrap_or_default(),
        kind,
        length_m,
        width_m,
        height_m,
        nose_m: vector(&f, "nose")?.unwrap_or([0.0; 3]),
        wetted_area_m2,
        interference: f.number("interference", Some(default_q), 0.5, 3.0)?,
        laminar_fraction: f.number("laminar_fraction", Some(0.0), 0.0, 1.0)?,
        mass_kg,
    })
}

/// The `[[body]]` tables of the aircraft file.
pub(super) fn parse_all(root: &Table, at: &str) -> Result<Vec<Body>> {
    let mut out = vec![];
    for (k, b) in super::tables(root, "body", at)?.into_iter().enumerate() {
        let b = parse(b, &format!("{at} body[{k}]"))?;
        if out.iter().any(|o: &Body| o.name == b.name) {
            bail!("{at} body[{k}]: a second body named '{}'", b.name);
        }
        out.push(b);
    }
    Ok(out)
}
