//! The aircraft as AVL sees it: the deck, the airfoil files and the mass file written
//! into a work directory, with the mass properties and planform they came from.

use anyhow::{Context, Result};
use std::path::Path;
use tailless_design::definition::Aircraft;
use tailless_design::geometry::wing::Planform;
use tailless_design::mass::{MassProperties, avl_mass_file, mass_table, properties};
use tailless_drivers::avl::deck::{Lattice, deck};

/// What was written, and from what.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub deck_file: &'static str,
    pub mass_file: &'static str,
    pub mass: MassProperties,
    pub planform: Planform,
}

/// Writes `aircraft.avl`, its airfoils and `aircraft.mass` (at density `rho`) into `dir`.
pub fn prepare(ac: &Aircraft, dir: &Path, rho: f64, lattice: Lattice) -> Result<Prepared> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let items = mass_table(ac)?;
    let mass = properties(&items);
    let planform = ac.wing.planform();
    let d = deck(
        &ac.name,
        &ac.wing,
        mass.cg_m,
        [planform.area_m2, planform.mac_m, planform.span_m],
        lattice,
    );
    std::fs::write(dir.join("aircraft.avl"), &d.avl)?;
    for (name, text) in &d.airfoils {
        std::fs::write(dir.join(name), text)?;
    }
    std::fs::write(
        dir.join("aircraft.mass"),
        avl_mass_file(&ac.name, &items, 9.80665, rho),
    )?;
    Ok(Prepared {
        deck_file: "aircraft.avl",
        mass_file: "aircraft.mass",
        mass,
        planform,
    })
}
