//! Gridded tables of fixed capacity and the bundle envelope that carries them.
//!
//! Tables validate their axes and values once, at construction (and when read from a
//! bundle, which goes through the same checks), and never extrapolate:
//! a query outside an axis is an error naming the axis, the value and the range.

mod axis;
pub mod bundle;
mod crc;
mod grid1;
mod grid2;
pub mod read;

pub use axis::{Axis, Cell};
pub use crc::crc32;
pub use grid1::Grid1;
pub use grid2::Grid2;
