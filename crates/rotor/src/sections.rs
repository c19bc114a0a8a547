//! The sections a style's blade is given along its radius when its own airfoils are not
//! known: the committed Clark Y family (Xfoil polars over thickness and Reynolds number,
//! `tables/propellers/clarky-family.csv`, made by `tailless prop sections` with e^N 7),
//! read at each element's thickness and the Reynolds number the element meets.
//!
//! Thickness: the geometry's own where it states it (APC PE0 files do), else the style's
//! distribution, the mean of APC's PE0 thickness columns (11×7E and 9×6E).
//!
//! The family describes APC's thin electric blades (`apce`). The slow flyer's thin,
//! strongly cambered blade (`apcsf`) it does not: Clark Y re-proportioned to its 4.3 %
//! (Clark Y's 3.5 % camber) made CT 75 % low on the 10×4.7SF, and to Eppler 63's 5.3 %
//! camber 34 % low, so that style keeps its one section model (CL0 0.70, see
//! [`section_for_style`]), and says so.
//!
//! e^N 7: Xfoil's guide puts an average wind tunnel at 9 and dirty ones at 4–8, and a
//! propeller's blade meets the wake of the one ahead. Of 5, 7 and 9 on the two APC
//! electric propellers (UIUC geometry; mean |CT|, |CP| %, peak-η error): 9 gave CT 8–14 %
//! low (11×7 8.2/5.7/0.017, 9×6 13.5/10.6/0.018), 5 CT 7–10 % high with peak η 0.05 high
//! (11.8/7.4/0.052, 7.6/3.4/0.052), 7 between (6.6/4.5/0.028, 6.5/4.7/0.028).

use crate::bemt::Rotor;
use crate::parametric::section_for_style;
use anyhow::{Result, anyhow};
use std::sync::{Arc, OnceLock};
use tailless_design::blade::family::Family;
use tailless_design::blade::geometry::Geometry;
use tailless_design::geometry::airfoil::interp;

/// The committed family, as text.
pub const FAMILY_CSV: &str = include_str!("../../../tables/propellers/clarky-family.csv");

/// The family's sheets, (t/c, camber): the thin electric blades' thicknesses, hub to tip,
/// at Clark Y's camber.
pub const SHEETS: [(f64, f64); 4] = [
    (0.10, CLARK_Y_CAMBER),
    (0.13, CLARK_Y_CAMBER),
    (0.16, CLARK_Y_CAMBER),
    (0.20, CLARK_Y_CAMBER),
];

/// The e^N amplification the committed family was made with.
pub const NCRIT: f64 = 7.0;

/// The Reynolds numbers of each sheet: small propellers' blades meet 2e4 near the hub at
/// low RPM and 25-kg aircraft's larger ones 5e5 near the tip.
pub const REYNOLDS: [f64; 10] = [2e4, 3e4, 4.5e4, 6.5e4, 9e4, 1.3e5, 1.9e5, 2.8e5, 4e5, 6e5];

/// Clark Y's largest camber over chord (3.5 %, as the committed coordinates have it).
pub const CLARK_Y_CAMBER: f64 = 0.035;

/// (r/R, t/c) of APC's thin electric blades: the mean of the 11×7E and 9×6E PE0 files.
const APCE_THICKNESS: [(f64, f64); 14] = [
    (0.15, 0.200),
    (0.20, 0.178),
    (0.25, 0.155),
    (0.30, 0.137),
    (0.35, 0.124),
    (0.40, 0.116),
    (0.45, 0.1125),
    (0.50, 0.110),
    (0.55, 0.108),
    (0.60, 0.1055),
    (0.65, 0.104),
    (0.70, 0.1025),
    (0.75, 0.101),
    (0.80, 0.100),
];

/// The committed family, parsed once.
pub fn family() -> Result<Arc<Family>> {
    static FAMILY: OnceLock<std::result::Result<Arc<Family>, String>> = OnceLock::new();
    FAMILY
        .get_or_init(|| {
            Family::parse_csv(FAMILY_CSV, "clarky-family.csv")
                .map(Arc::new)
                .map_err(|e| format!("{e:#}"))
        })
        .clone()
        .map_err(|e| anyhow!(e))
}

/// A style's thickness over chord at r/R.
pub fn style_thickness(x: f64) -> f64 {
    interp(&APCE_THICKNESS, x)
}

/// Whether the family describes the style's blade: the thin electric style at a family
/// with sheets of Clark Y's camber.
pub fn describes(family: &Family, style: &str) -> bool {
    style == "apce"
        && family
            .sheets()
            .iter()
            .any(|s| (s.3 - CLARK_Y_CAMBER).abs() < 0.005)
}

/// The blade of a style with the family's sections along it (the solver's default for a
/// geometry from UIUC, APC or the parametric propeller), reading `family`; a style the
/// family does not describe keeps its one section. The second value says which.
pub fn rotor_for_style_with(
    geometry: Geometry,
    style: &str,
    family: Arc<Family>,
) -> (Rotor, String) {
    if !describes(&family, style) {
        let note = format!(
            "style {style}: one section model along the blade (the {} family does not describe it)",
            family.airfoil
        );
        return (Rotor::new(geometry, section_for_style(style)), note);
    }
    along_blade(geometry, style, family, CLARK_Y_CAMBER)
}

/// The blade reading `family` along its radius whatever its style (a family the user
/// made of the blade's own airfoil), at the family's sheets nearest `camber`.
pub fn along_blade(
    geometry: Geometry,
    style: &str,
    family: Arc<Family>,
    camber: f64,
) -> (Rotor, String) {
    let own = geometry.thickness.clone();
    let thickness = move |x: f64| {
        if own.len() >= 2 {
            interp(&own, x)
        } else {
            style_thickness(x)
        }
    };
    let note = format!(
        "sections along the blade: {} family at each element's t/c ({}) and Reynolds number",
        family.airfoil,
        if geometry.thickness.len() >= 2 {
            "the geometry's"
        } else {
            "the style's"
        }
    );
    let rotor = Rotor::with_family(
        geometry,
        section_for_style(style),
        family,
        thickness,
        camber,
    );
    (rotor, note)
}

/// [`rotor_for_style_with`] on the committed family.
pub fn rotor_for_style(geometry: Geometry, style: &str) -> Result<(Rotor, String)> {
    Ok(rotor_for_style_with(geometry, style, family()?))
}
