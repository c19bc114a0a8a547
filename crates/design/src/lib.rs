//! The aircraft as designed, before any analysis: airfoils and the wing's geometry, the
//! aircraft definition file that names them, where the battery cells fit, the mass
//! properties, and the propeller blade. Depends on the file formats only.
//!
//! Layer: the aircraft as designed. Imports: `tailless-core`, `tailless-formats`,
//! `tailless-chart` (its drawings).

pub mod blade;
pub mod definition;
pub mod drawing;
pub mod geometry;
pub mod mass;
pub mod packing;

use tailless_formats::{fields, units};
