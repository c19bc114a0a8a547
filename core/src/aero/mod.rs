//! Vehicle aerodynamics (MODELS §8): a stick-fixed quadratic polar, and optionally the
//! trimmed tables the table-generation pipeline writes. Level, quasi-steady flight uses
//! the trimmed data when present; everything else the stick-fixed polar.

mod polar;

pub use polar::{
    Aerodynamics, ClMax, QuadraticPolar, TRIM_POINTS, TRIM_REYNOLDS_POINTS, TrimmedPolar,
};
