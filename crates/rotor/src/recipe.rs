//! The one propeller-map recipe: a blade, its sections, the air and the grid, as values
//! ([`Spec`]), to the rotor, its points and the map CSV the drive files read ([`map`]).
//! The CLI (`tailless prop map`, which reads the files and picks the solver), the page
//! and the studies all call it, so a map made any of the three ways is the same map.

use crate::bemt::Rotor;

use crate::map::{self, Computed, NATIVE_SOLVER};
use crate::parametric::{Parametric, Regressions};
use crate::sections::{along_blade, rotor_for_style_with};
use anyhow::{Result, anyhow, bail};
use std::fmt::Write as _;
use std::sync::Arc;
use tailless_design::blade::Air;
use tailless_design::blade::family::Family;
use tailless_design::blade::geometry::Geometry;
use tailless_design::blade::section::SectionModel;

/// The blade.
#[derive(Debug, Clone)]
pub enum Blade {
    /// From diameter × pitch, the style's regressions fitted without the measured
    /// propellers named in `held_out` (e.g. `apce_11x7`).
    Parametric {
        propeller: Parametric,
        held_out: Vec<String>,
    },
    /// A measured blade (UIUC, APC PE0, an XROTOR deck), `source` saying which, and the
    /// style whose sections it reads.
    Measured {
        geometry: Geometry,
        source: String,
        style: String,
    },
}

/// What the blade's elements read.
#[derive(Debug, Clone)]
pub enum Sections {
    /// One section model for the whole blade.
    One(SectionModel),
    /// The committed Clark Y family where it describes the style (one section where it
    /// does not, said in a note).
    Committed(Arc<Family>),
    /// A family of the blade's own airfoil, read whatever the style, at its own camber.
    Own(Arc<Family>),
}

impl Sections {
    /// The rotor of `geometry` (of blade style `style`) reading these sections, and what
    /// a family said of the blade.
    pub fn rotor(&self, geometry: Geometry, style: &str) -> (Rotor, Option<String>) {
        match self {
            Sections::One(s) => (Rotor::new(geometry, *s), None),
            Sections::Committed(family) => {
                let (rotor, note) = rotor_for_style_with(geometry, style, family.clone());
                (rotor, Some(note))
            }
            Sections::Own(family) => {
                let camber = family.polars.first().map_or(0.0, |p| p.camber);
                let (rotor, note) = along_blade(geometry, style, family.clone(), camber);
                (rotor, Some(note))
            }
        }
    }
}

/// Where on the map the points are: every RPM with every airspeed (m/s), or with every
/// advance ratio (airspeed = J·n·D).
#[derive(Debug, Clone)]
pub enum Points {
    Airspeeds(Vec<f64>),
    AdvanceRatios(Vec<f64>),
}

/// A propeller map, asked for as values.
#[derive(Debug, Clone)]
pub struct Spec {
    pub blade: Blade,
    pub sections: Sections,
    pub air: Air,
    /// Rotational speeds, RPM, each in (0, [`map::MAX_RPM`]].
    pub rpms: Vec<f64>,
    pub points: Points,
    /// What the caller found making the spec (a section fitted to polars), said after
    /// the blade's own warnings.
    pub notes: Vec<String>,
}

/// A rotor ready to solve, what it is, and what the user should know of it.
#[derive(Debug, Clone)]
pub struct Ready {
    pub rotor: Rotor,
    pub source: String,
    pub warnings: Vec<String>,
}

/// A map made: the points, the CSV the drive files read and what `prop map --json` says.
#[derive(Debug, Clone)]
pub struct Made {
    pub ready: Ready,
    pub computed: Computed,
    pub csv: String,
    pub report: serde_json::Value,
}

impl Spec {
    /// The parametric propeller of `diameter_m` × `pitch_m` as the page and the studies
    /// make it: the hub at 15 % of the tip radius, the style's chord, plastic, the
    /// regressions over every measured propeller, the committed family.
    pub fn parametric(
        diameter_m: f64,
        pitch_m: f64,
        blades: u32,
        style: &str,
        air: Air,
        rpms: Vec<f64>,
        points: Points,
    ) -> Result<Self> {
        Ok(Self {
            blade: Blade::Parametric {
                propeller: Parametric {
                    diameter_m,
                    pitch_m,
                    blades,
                    hub_radius_m: 0.15 * diameter_m / 2.0,
                    style: style.into(),
                    solidity_scale: 1.0,
                    material: "plastic".into(),
                },
                held_out: vec![],
            },
            sections: Sections::Committed(crate::sections::family()?),
            air,
            rpms,
            points,
            notes: vec![],
        })
    }

    /// The rotor: the blade's geometry with its sections.
    pub fn ready(&self) -> Result<Ready> {
        let mut warnings = vec![];
        let (geometry, style, source) = match &self.blade {
            Blade::Parametric {
                propeller,
                held_out,
            } => {
                let held: Vec<&str> = held_out.iter().map(String::as_str).collect();
                let (g, w) = propeller.geometry(&Regressions::fit_excluding(&held)?)?;
                warnings.extend(w);
                let mut source = propeller.describe();
                if !held.is_empty() {
                    let _ = write!(source, " (fitted without {})", held.join(", "));
                }
                (g, propeller.style.clone(), source)
            }
            Blade::Measured {
                geometry,
                source,
                style,
            } => (geometry.clone(), style.clone(), source.clone()),
        };
        warnings.extend(self.notes.iter().cloned());
        let (rotor, note) = self.sections.rotor(geometry, &style);
        warnings.extend(note);
        Ok(Ready {
            rotor,
            source,
            warnings,
        })
    }

    /// The points to solve, (airspeed m/s, RPM), RPM outer: refused where a speed is out
    /// of range or an airspeed or advance ratio negative.
    pub fn grid(&self, diameter_m: f64) -> Result<Vec<(f64, f64)>> {
        if self.rpms.is_empty() {
            bail!("rpm: no speed given");
        }
        for &r in &self.rpms {
            map::check_rpm(r).map_err(|e| anyhow!(e))?;
        }
        let (vs, js) = match &self.points {
            Points::Airspeeds(v) => (Some(v.as_slice()), None),
            Points::AdvanceRatios(j) => (None, Some(j.as_slice())),
        };
        if let Some(x) = vs.into_iter().chain(js).flatten().find(|&&x| x < 0.0) {
            bail!("airspeed and advance ratio must not be negative: {x}");
        }
        Ok(map::grid(&self.rpms, vs, js, diameter_m))
    }
}

/// The map of `spec` by the native solver, one point after another (what wasm32 can run).
pub fn map(spec: &Spec) -> Result<Made> {
    map_with(spec, NATIVE_SOLVER, |rotor, air, grid| {
        Ok(map::collect(
            map::native(rotor, air, grid, |_| {}),
            grid,
            vec![],
            vec![],
        ))
    })
}

/// [`map`] with the points solved by `solve` (the CLI's: over threads, or by XROTOR),
/// the solver called `solver` in the CSV and the report.
pub fn map_with(
    spec: &Spec,
    solver: &str,
    solve: impl FnOnce(&Rotor, &Air, &[(f64, f64)]) -> Result<Computed>,
) -> Result<Made> {
    let ready = spec.ready()?;
    let d = ready.rotor.geometry.diameter_m();
    let grid = spec.grid(d)?;
    let computed = solve(&ready.rotor, &spec.air, &grid)?;
    if computed.points.is_empty() {
        bail!("no point of the map was solved");
    }
    let notes = map::sections_read(&ready.rotor, &computed.points, &spec.air);
    let csv = map::to_csv(
        &computed.points,
        &ready.source,
        solver,
        d,
        &spec.air,
        &notes,
    );
    let report = map::report_json(
        &computed,
        solver,
        &ready.source,
        d,
        &spec.air,
        spec.rpms.len(),
        &ready.warnings,
    );
    Ok(Made {
        ready,
        computed,
        csv,
        report,
    })
}
