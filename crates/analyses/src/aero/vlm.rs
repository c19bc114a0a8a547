//! The aircraft as AVL sees it: the deck, the airfoil files and the mass file, in memory,
//! with the mass properties and planform they came from.

use anyhow::Result;
use tailless_design::definition::Aircraft;
use tailless_design::geometry::wing::Planform;
use tailless_design::mass::{MassProperties, avl_mass_file, mass_table, properties};
use tailless_drivers::avl::Input;
use tailless_drivers::avl::deck::{Lattice, deck};

/// AVL's input for the aircraft, and what it was made from.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub input: Input,
    pub mass: MassProperties,
    pub planform: Planform,
}

/// The deck, its airfoils and the mass file (at density `rho`, kg/m³) of `ac`.
pub fn prepare(ac: &Aircraft, rho: f64, lattice: Lattice) -> Result<Prepared> {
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
    Ok(Prepared {
        input: Input {
            deck: d,
            mass: Some(avl_mass_file(&ac.name, &items, 9.80665, rho)),
        },
        mass,
        planform,
    })
}
