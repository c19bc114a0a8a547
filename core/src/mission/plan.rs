//! A mission as the runner accepts it: segments and settings validated once, at
//! [`Mission::new`], so nothing outside its range (a zero or vanishing step, a throttle
//! above 1, a negative distance) reaches the integrators. Every rejection names the
//! field, the value and the allowed range.

use super::segment::{MAX_SEGMENTS, Segment, SegmentKind, SpeedChoice};
use crate::Real;
use crate::error::FlightError;
use heapless::Vec;

/// Conditions and step sizes for a whole mission.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MissionSettings {
    /// Horizontal wind, m/s, positive against the direction of flight.
    pub headwind_m_s: Real,
    /// Offset from the standard atmosphere's temperature, K.
    pub temperature_offset_k: Real,
    /// Added to the parasite drag coefficient (pods, landing gear), dimensionless.
    pub cd0_increment: Real,
    /// Altitude the mission starts at, m.
    pub start_altitude_m: Real,
    /// Pack capacity used at the start, A·h.
    pub start_capacity_used_ah: Real,
    /// RK4 step of level segments (cruise, loiter, turn), s.
    pub level_step_s: Real,
    /// RK4 step of climbs and glides, s.
    pub climb_step_s: Real,
    /// Heun step of launches, accelerations and ground rolls, s.
    pub dynamic_step_s: Real,
}

impl Default for MissionSettings {
    fn default() -> Self {
        Self {
            headwind_m_s: 0.0,
            temperature_offset_k: 0.0,
            cd0_increment: 0.0,
            start_altitude_m: 0.0,
            start_capacity_used_ah: 0.0,
            level_step_s: 300.0,
            climb_step_s: 60.0,
            dynamic_step_s: 0.25,
        }
    }
}

/// The allowed range of each setting: (field, value, min, max).
fn setting_ranges(s: &MissionSettings) -> [(&'static str, Real, Real, Real); 8] {
    [
        ("headwind_m_s", s.headwind_m_s, -50.0, 50.0),
        ("temperature_offset_k", s.temperature_offset_k, -80.0, 80.0),
        ("cd0_increment", s.cd0_increment, 0.0, 1.0),
        ("start_altitude_m", s.start_altitude_m, -500.0, 20_000.0),
        (
            "start_capacity_used_ah",
            s.start_capacity_used_ah,
            0.0,
            10_000.0,
        ),
        // Steps: small enough for accuracy, large enough that a segment ends within its
        // step bound (a 1e-4 s step still flies, with time summed in f64).
        ("level_step_s", s.level_step_s, 0.1, 7200.0),
        ("climb_step_s", s.climb_step_s, 0.01, 600.0),
        ("dynamic_step_s", s.dynamic_step_s, 1e-4, 10.0),
    ]
}

/// Smallest positive value accepted where zero is not (distances, durations, speeds).
const POSITIVE: Real = 1e-6;

/// The allowed range of each field of a segment: (field, value, min, max).
fn segment_ranges(kind: &SegmentKind) -> Vec<(&'static str, Real, Real, Real), 8> {
    let mut v: Vec<(&'static str, Real, Real, Real), 8> = Vec::new();
    let mut add = |f: &'static str, x: Real, lo: Real, hi: Real| {
        let _ = v.push((f, x, lo, hi));
    };
    // Each kind's fields, and the speed it flies at when it has one.
    let speed = match *kind {
        SegmentKind::Launch {
            energy_j,
            angle_rad,
            throttle,
            max_sink_m,
        } => {
            add("energy_j", energy_j, POSITIVE, 1e6);
            add("angle_rad", angle_rad, -0.6, 1.6);
            add("throttle", throttle, 0.0, 1.0);
            add("max_sink_m", max_sink_m, 0.0, 1000.0);
            None
        }
        SegmentKind::Takeoff {
            throttle,
            ground_cl,
            rolling_friction,
            wing_height_m,
            rotation_s,
            obstacle_m,
        } => {
            add("throttle", throttle, POSITIVE, 1.0);
            add("ground_cl", ground_cl, -1.0, 3.0);
            add("rolling_friction", rolling_friction, 0.0, 1.0);
            add("wing_height_m", wing_height_m, 0.0, 10.0);
            add("rotation_s", rotation_s, 0.0, 60.0);
            add("obstacle_m", obstacle_m, 0.0, 1000.0);
            None
        }
        SegmentKind::Climb {
            to_altitude_m,
            speed: s,
            throttle,
        } => {
            add("to_altitude_m", to_altitude_m, -500.0, 20_000.0);
            add("throttle", throttle, POSITIVE, 1.0);
            Some(s)
        }
        SegmentKind::Accelerate {
            to_speed_m_s,
            throttle,
        } => {
            if let Some(x) = to_speed_m_s {
                add("to_speed_m_s", x, 0.1, 300.0);
            }
            add("throttle", throttle, 0.0, 1.0);
            None
        }
        SegmentKind::Turn {
            angle_rad,
            speed: s,
            load_factor,
        } => {
            add("angle_rad", angle_rad, POSITIVE, 1000.0);
            add("load_factor", load_factor, 1.0 + POSITIVE, 10.0);
            Some(s)
        }
        SegmentKind::Cruise {
            distance_m,
            speed: s,
        } => {
            add("distance_m", distance_m, POSITIVE, 1e8);
            Some(s)
        }
        SegmentKind::Loiter {
            duration_s,
            speed: s,
        } => {
            add("duration_s", duration_s, POSITIVE, 1e7);
            Some(s)
        }
        SegmentKind::LoiterUntilDischarged {
            cutoff_multiple,
            reserve_fraction,
            speed: s,
            max_duration_s,
        } => {
            add("cutoff_multiple", cutoff_multiple, 0.5, 2.0);
            add("reserve_fraction", reserve_fraction, 0.0, 0.95);
            add("max_duration_s", max_duration_s, POSITIVE, 1e7);
            Some(s)
        }
        SegmentKind::Glide {
            to_altitude_m,
            speed: s,
        } => {
            add("to_altitude_m", to_altitude_m, -500.0, 20_000.0);
            Some(s)
        }
        SegmentKind::Landing {
            ground_cl,
            braking_friction,
            free_roll_s,
        } => {
            add("ground_cl", ground_cl, -1.0, 3.0);
            add("braking_friction", braking_friction, 0.0, 1.0);
            add("free_roll_s", free_roll_s, 0.0, 60.0);
            None
        }
    };
    if let Some(SpeedChoice::Fixed(x)) = speed {
        add("speed_m_s", x, 0.1, 300.0);
    }
    v
}

/// Segments to fly in order and the settings for all of them; only [`Mission::new`]
/// makes one, so every mission the runner sees is in range.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    /// The segments, in order.
    segments: Vec<Segment, MAX_SEGMENTS>,
    /// The settings it flies in.
    settings: MissionSettings,
}

fn inside(x: Real, lo: Real, hi: Real) -> bool {
    x >= lo && x <= hi
}

impl Mission {
    /// Checks every setting and every segment field against its range.
    pub fn new(segments: &[Segment], settings: MissionSettings) -> Result<Self, FlightError> {
        for (field, value, min, max) in setting_ranges(&settings) {
            if !inside(value, min, max) {
                return Err(FlightError::InvalidParameter {
                    field,
                    value,
                    min,
                    max,
                });
            }
        }
        let mut kept = Vec::new();
        for (k, seg) in segments.iter().enumerate() {
            for (field, value, min, max) in segment_ranges(&seg.kind) {
                if !inside(value, min, max) {
                    return Err(FlightError::InvalidSegment {
                        segment: k,
                        field,
                        value,
                        min,
                        max,
                    });
                }
            }
            if let Some(h) = seg.start_altitude_m
                && !inside(h, -500.0, 20_000.0)
            {
                return Err(FlightError::InvalidSegment {
                    segment: k,
                    field: "start_altitude_m",
                    value: h,
                    min: -500.0,
                    max: 20_000.0,
                });
            }
            kept.push(seg.clone())
                .map_err(|_| FlightError::CapacityExceeded)?;
        }
        Ok(Mission {
            segments: kept,
            settings,
        })
    }

    /// The same segments under other settings, checked as [`Mission::new`] does.
    pub fn with_settings(&self, settings: MissionSettings) -> Result<Self, FlightError> {
        Self::new(&self.segments, settings)
    }

    /// The segments, in order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The settings it flies in.
    pub fn settings(&self) -> &MissionSettings {
        &self.settings
    }
}
