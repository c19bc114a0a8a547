//! Host-side propulsion: drive files and propeller data importers.

pub mod drive;
pub mod propmap;
pub mod regress;
