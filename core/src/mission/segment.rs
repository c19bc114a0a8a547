use crate::Real;
use heapless::{String, Vec};

/// Segments a mission holds at most.
pub const MAX_SEGMENTS: usize = 16;

/// How a segment picks its airspeed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum SpeedChoice {
    /// True airspeed, m/s.
    Fixed(Real),
    /// Max `CL^1.5/CD` (stick-fixed): best endurance and climb rate.
    MinPower,
    /// Max `CL/CD` (stick-fixed): best range and glide.
    MinThrust,
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SegmentKind {
    /// Hand or catapult launch: `v = √(2e/m)` at an angle, CLmax, constant throttle,
    /// until climbing at or above the start altitude.
    Launch {
        energy_j: Real,
        angle_rad: Real,
        throttle: Real,
        max_sink_m: Real,
    },
    /// Raymer's takeoff: ground roll to 1.1 V_stall at `ground_cl` with rolling friction,
    /// ground effect on the induced drag at `wing_height_m`, rotation for `rotation_s`,
    /// transition arc at 1.15 V_stall, climb over `obstacle_m`.
    Takeoff {
        throttle: Real,
        ground_cl: Real,
        rolling_friction: Real,
        wing_height_m: Real,
        rotation_s: Real,
        obstacle_m: Real,
    },
    /// Steady climb at a throttle to an altitude (m).
    Climb {
        to_altitude_m: Real,
        speed: SpeedChoice,
        throttle: Real,
    },
    /// Level acceleration at a throttle, to a speed (m/s) or until thrust meets drag.
    Accelerate {
        to_speed_m_s: Option<Real>,
        throttle: Real,
    },
    /// Steady level turn through an angle (rad) at a speed and load factor.
    Turn {
        angle_rad: Real,
        speed: SpeedChoice,
        load_factor: Real,
    },
    /// Steady level flight over a ground distance (m).
    Cruise {
        distance_m: Real,
        speed: SpeedChoice,
    },
    /// Steady level flight for a time (s).
    Loiter {
        duration_s: Real,
        speed: SpeedChoice,
    },
    /// Steady level flight until the cell voltage falls to `cutoff_multiple × cutoff`,
    /// or, sooner, until the charge used reaches `1 − reserve_fraction` of the pack's
    /// rated capacity (a landing reserve; 0: none).
    LoiterUntilDischarged {
        cutoff_multiple: Real,
        reserve_fraction: Real,
        speed: SpeedChoice,
        max_duration_s: Real,
    },
    /// Unpowered steady glide down to an altitude (m).
    Glide {
        to_altitude_m: Real,
        speed: SpeedChoice,
    },
    /// Raymer's unpowered landing roll: touchdown at 1.15 V_stall, free roll for
    /// `free_roll_s`, then braking until the ground speed is 0.
    Landing {
        ground_cl: Real,
        braking_friction: Real,
        free_roll_s: Real,
    },
}

impl SegmentKind {
    pub fn name(&self) -> &'static str {
        match self {
            SegmentKind::Launch { .. } => "launch",
            SegmentKind::Takeoff { .. } => "takeoff",
            SegmentKind::Climb { .. } => "climb",
            SegmentKind::Accelerate { .. } => "accelerate",
            SegmentKind::Turn { .. } => "turn",
            SegmentKind::Cruise { .. } => "cruise",
            SegmentKind::Loiter { .. } => "loiter",
            SegmentKind::LoiterUntilDischarged { .. } => "loiter_until_discharged",
            SegmentKind::Glide { .. } => "glide",
            SegmentKind::Landing { .. } => "landing",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub kind: SegmentKind,
    /// When given, the altitude (m) the segment expects to start at: checked against
    /// where the previous segment ended.
    pub start_altitude_m: Option<Real>,
    /// A payload (by name) dropped at the start of the segment.
    pub drop_payload: Option<String<24>>,
}

/// Why a segment ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    Altitude,
    Distance,
    Duration,
    CellVoltage,
    /// The charge used reached the segment's reserve.
    Reserve,
    Speed,
    /// Thrust met drag: the maximum speed at that throttle.
    MaxSpeed,
    TurnComplete,
    /// The drive could no longer hold the segment's thrust (throttle above 1, or the pack's
    /// power limit) before the cell voltage reached its target.
    PowerLimit,
    /// Climbing at or above the start altitude (launch), or over the obstacle (takeoff).
    Airborne,
    Stopped,
}

impl EndReason {
    pub fn name(&self) -> &'static str {
        match self {
            EndReason::Altitude => "altitude",
            EndReason::Distance => "distance",
            EndReason::Duration => "duration",
            EndReason::CellVoltage => "cell_voltage",
            EndReason::Reserve => "reserve",
            EndReason::Speed => "speed",
            EndReason::MaxSpeed => "max_speed",
            EndReason::TurnComplete => "turn_complete",
            EndReason::PowerLimit => "power_limit",
            EndReason::Airborne => "airborne",
            EndReason::Stopped => "stopped",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SegmentSummary {
    pub kind: SegmentKind,
    /// s.
    pub duration_s: f64,
    /// Ground distance, m.
    pub distance_m: f64,
    /// Air distance, m.
    pub air_distance_m: f64,
    /// Pack energy used, W·h.
    pub energy_wh: f64,
    pub end_reason: EndReason,
    pub altitude_end_m: Real,
    /// Pack capacity used at the segment's end, A·h.
    pub capacity_used_end_ah: f64,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    /// s.
    pub total_time_s: f64,
    /// Pack energy used, W·h.
    pub energy_wh: f64,
    pub min_cell_voltage_v: Real,
    pub max_pack_current_a: Real,
    /// Time from the start to the end of the last launch, takeoff or climb segment that
    /// precedes the first other segment, s.
    pub time_to_climb_s: f64,
    pub segments: Vec<SegmentSummary, MAX_SEGMENTS>,
}
