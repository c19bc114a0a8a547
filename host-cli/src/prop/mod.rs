//! Propellers from their geometry (issue 6, in progress): the native blade-element/vortex
//! solver.

pub mod bemt;
