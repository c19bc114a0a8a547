//! A mission as a bundle payload, so it travels as a vehicle does: checksummed and
//! versioned, read without an allocator. The browser calculator's second module reads a
//! mission file and hands its first module the mission this way.
//!
//! [`SegmentKind`] serialises with an internal `kind` tag for the JSON reports, which
//! serde can only read back with an allocator; the payload's segments are externally
//! tagged instead, through serde's remote derive (a variant or field added to the kind
//! and not here fails to compile).

use super::plan::{Mission, MissionSettings};
use super::segment::{MAX_SEGMENTS, Segment, SegmentKind, SpeedChoice};
use crate::Real;
use crate::error::FlightError;
use crate::table::bundle::BundleKind;
use heapless::{String, Vec};
use serde::{Deserialize, Serialize};

/// The bundle kind of a mission ([`MissionSpec`]).
pub const MISSION_KIND: u16 = 4;

/// The bundle form of a [`Mission`]: its segments and settings, checked again by
/// [`MissionSpec::build`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MissionSpec {
    segments: Vec<SegmentOf, MAX_SEGMENTS>,
    settings: MissionSettings,
}

impl BundleKind for MissionSpec {
    const KIND: u16 = MISSION_KIND;
}

impl MissionSpec {
    /// The spec of a mission (for writing a bundle).
    pub fn of(m: &Mission) -> Self {
        let mut segments = Vec::new();
        for s in m.segments() {
            // A mission holds at most MAX_SEGMENTS, as this does.
            let _ = segments.push(SegmentOf(s.clone()));
        }
        Self {
            segments,
            settings: *m.settings(),
        }
    }

    /// Checks every field against its range and makes the mission.
    pub fn build(&self) -> Result<Mission, FlightError> {
        let mut segments: Vec<Segment, MAX_SEGMENTS> = Vec::new();
        for s in &self.segments {
            let _ = segments.push(s.0.clone());
        }
        Mission::new(&segments, self.settings)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SegmentOf(#[serde(with = "SegmentDef")] Segment);

#[derive(Serialize, Deserialize)]
#[serde(remote = "Segment")]
struct SegmentDef {
    #[serde(with = "KindDef")]
    kind: SegmentKind,
    start_altitude_m: Option<Real>,
    drop_payload: Option<String<24>>,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "SegmentKind")]
enum KindDef {
    Launch {
        energy_j: Real,
        angle_rad: Real,
        throttle: Real,
        max_sink_m: Real,
    },
    Takeoff {
        throttle: Real,
        ground_cl: Real,
        rolling_friction: Real,
        wing_height_m: Real,
        rotation_s: Real,
        obstacle_m: Real,
    },
    Climb {
        to_altitude_m: Real,
        speed: SpeedChoice,
        throttle: Real,
    },
    Accelerate {
        to_speed_m_s: Option<Real>,
        throttle: Real,
    },
    Turn {
        angle_rad: Real,
        speed: SpeedChoice,
        load_factor: Real,
    },
    Cruise {
        distance_m: Real,
        speed: SpeedChoice,
    },
    Loiter {
        duration_s: Real,
        speed: SpeedChoice,
    },
    LoiterUntilDischarged {
        cutoff_multiple: Real,
        reserve_fraction: Real,
        speed: SpeedChoice,
        max_duration_s: Real,
    },
    Glide {
        to_altitude_m: Real,
        speed: SpeedChoice,
    },
    Landing {
        ground_cl: Real,
        braking_friction: Real,
        free_roll_s: Real,
    },
}
