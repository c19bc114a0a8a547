//! Vehicle files (`vehicle.toml`): mass, reference geometry, the analytic polar (or, once
//! the table pipeline writes them, tables), payloads, and the drive file by path.

use crate::drive::DriveFile;
use anyhow::{Context, Result, anyhow};
use serde::Deserialize;
use std::path::Path;
use tailless_core::Real;
use tailless_core::aero::{Aerodynamics, ClMax, QuadraticPolar};
use tailless_core::math::Scalar;
use tailless_core::vehicle::{Payload, Vehicle, VehicleParts};

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleFile {
    pub name: String,
    /// Take-off mass with every payload, kg.
    pub mass_kg: f64,
    pub reference_area_m2: f64,
    pub span_m: f64,
    /// Mean aerodynamic chord, m.
    pub mac_m: f64,
    /// Centre of gravity, body frame (x aft, y starboard, z up from the root leading
    /// edge), m.
    #[serde(default)]
    pub cg_m: [f64; 3],
    /// The drive file, relative to this file.
    pub drive: String,
    pub aero: AeroSpec,
    #[serde(default)]
    pub payloads: Vec<PayloadSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroSpec {
    /// `CD0 = cd0_a · Re^cd0_b`, Re on the MAC.
    pub cd0_a: f64,
    #[serde(default)]
    pub cd0_b: f64,
    #[serde(default)]
    pub k1: f64,
    pub k2: f64,
    pub cl_max: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    pub name: String,
    pub mass_kg: f64,
}

/// The core's payload list from (name, mass kg) pairs, names checked for its 24 bytes.
pub fn payloads<'a>(
    items: impl IntoIterator<Item = (&'a str, f64)>,
) -> Result<heapless::Vec<Payload, { tailless_core::vehicle::MAX_PAYLOADS }>> {
    let mut out = heapless::Vec::new();
    for (name, mass_kg) in items {
        let name = heapless::String::try_from(name)
            .map_err(|_| anyhow!("payload name '{name}' is longer than 24 bytes"))?;
        out.push(Payload {
            name,
            mass_kg: Real::of(mass_kg),
        })
        .map_err(|_| {
            anyhow!(
                "more than {} payloads",
                tailless_core::vehicle::MAX_PAYLOADS
            )
        })?;
    }
    Ok(out)
}

#[derive(Debug, Clone)]
pub struct LoadedVehicle {
    pub name: String,
    pub vehicle: Vehicle,
}

/// What to call a bundle's vehicle: the aircraft's name from the `provenance.toml` that
/// `tailless tables` writes beside it, else the file's stem ("bundle" is no name: then its
/// directory's).
fn bundle_name(path: &Path) -> String {
    let stem = |p: &Path| p.file_stem().map(|s| s.to_string_lossy().into_owned());
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    let from_provenance = dir
        .and_then(|d| std::fs::read_to_string(d.join("provenance.toml")).ok())
        .and_then(|t| t.parse::<toml::Table>().ok())
        .and_then(|t| t.get("aircraft_name")?.as_str().map(str::to_string));
    from_provenance
        .or_else(|| stem(path).filter(|s| s != "bundle"))
        .or_else(|| {
            dir.and_then(|d| std::path::absolute(d).ok())
                .and_then(|d| stem(&d))
        })
        .unwrap_or_else(|| "bundle".into())
}

impl VehicleFile {
    /// A vehicle TOML file, or a vehicle bundle (`.bin`, as `tailless bundle` writes).
    pub fn load(path: &Path) -> Result<LoadedVehicle> {
        if path.extension().is_some_and(|e| e == "bin") {
            let bytes = std::fs::read(path)
                .with_context(|| format!("cannot read vehicle bundle {}", path.display()))?;
            let vehicle = Vehicle::from_bundle(&bytes)
                .map_err(|e| anyhow!("vehicle bundle {}: {e}", path.display()))?;
            return Ok(LoadedVehicle {
                name: bundle_name(path),
                vehicle,
            });
        }
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read vehicle file {}", path.display()))?;
        let f: VehicleFile = toml::from_str(&text).map_err(|e| {
            crate::keys::toml_error(&format!("vehicle file {}", path.display()), &text, &e)
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let drive = DriveFile::load(&dir.join(&f.drive))?;
        let payloads = payloads(f.payloads.iter().map(|p| (p.name.as_str(), p.mass_kg)))?;
        let a = &f.aero;
        let vehicle = Vehicle::new(VehicleParts {
            mass_kg: Real::of(f.mass_kg),
            reference_area_m2: Real::of(f.reference_area_m2),
            span_m: Real::of(f.span_m),
            mac_m: Real::of(f.mac_m),
            cg_m: [
                Real::of(f.cg_m[0]),
                Real::of(f.cg_m[1]),
                Real::of(f.cg_m[2]),
            ],
            aero: Aerodynamics {
                stick_fixed: QuadraticPolar {
                    cd0_a: Real::of(a.cd0_a),
                    cd0_b: Real::of(a.cd0_b),
                    k1: Real::of(a.k1),
                    k2: Real::of(a.k2),
                },
                cl_max: ClMax::Constant(Real::of(a.cl_max)),
                trimmed: None,
            },
            powertrain: drive.powertrain,
            payloads,
        })
        .map_err(|e| anyhow!("vehicle file {}: {e}", path.display()))?;
        Ok(LoadedVehicle {
            name: f.name,
            vehicle,
        })
    }
}
