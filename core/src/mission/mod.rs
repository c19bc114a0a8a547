//! Missions (MODELS §10): segments flown in order from the previous segment's final
//! state, each step handed to a [`Recorder`], and a [`Summary`].
//!
//! Quasi-steady segments (climb, cruise, loiter, glide, turn) integrate capacity,
//! altitude, distances and energy with classical RK4 at a segment-sized step, and land
//! exactly on their end (altitude, distance, time, cell voltage) by root-finding the
//! length of the last step. Dynamic segments (launch, acceleration, ground rolls)
//! integrate their speeds the same way at a short step. The thesis used explicit Euler;
//! `tests/all/mission.rs` measures RK4's error against a tiny-step reference.

mod integrate;
mod plan;
mod recorder;
mod runner;
mod segment;
mod spec;

pub use plan::{Mission, MissionSettings};
pub use recorder::{NullRecorder, Recorder, Step};
pub use runner::{MissionRun, MissionRunOf, MissionState, Progress, run};
pub use segment::{
    EndReason, MAX_SEGMENTS, Segment, SegmentKind, SegmentSummary, SpeedChoice, Summary,
};
pub use spec::{MISSION_KIND, MissionSpec};
