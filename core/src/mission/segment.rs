use crate::Real;
use heapless::{String, Vec};

/// Segments a mission holds at most.
pub const MAX_SEGMENTS: usize = 16;

/// How a segment picks its airspeed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum SpeedChoice {
    /// True airspeed, m/s.
    Fixed(Real),
    /// Max `CL^1.5/CD` (stick-fixed): best endurance and climb rate.
    MinPower,
    /// Max `CL/CD` (stick-fixed): best range and glide.
    MinThrust,
}

/// What a mission segment flies, and the condition that ends it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SegmentKind {
    /// Hand or catapult launch: `v = √(2e/m)` at an angle, CLmax, constant throttle,
    /// until climbing at or above the start altitude.
    Launch {
        /// Energy the launcher gives, J (`v = √(2e/m)`).
        energy_j: Real,
        /// Launch angle above the horizon, rad.
        angle_rad: Real,
        /// Throttle held through the launch, 0..1.
        throttle: Real,
        /// The most it may sink below its start, m, before the launch fails.
        max_sink_m: Real,
    },
    /// Raymer's takeoff: ground roll to 1.1 V_stall at `ground_cl` with rolling friction,
    /// ground effect on the induced drag at `wing_height_m`, rotation for `rotation_s`,
    /// transition arc at 1.15 V_stall, climb over `obstacle_m`.
    Takeoff {
        /// Throttle held through the takeoff, 0..1.
        throttle: Real,
        /// Lift coefficient on the ground roll.
        ground_cl: Real,
        /// Rolling friction coefficient.
        rolling_friction: Real,
        /// Wing height above the ground, m, for the ground effect.
        wing_height_m: Real,
        /// Rotation time, s.
        rotation_s: Real,
        /// Obstacle height to clear, m.
        obstacle_m: Real,
    },
    /// Steady climb at a throttle to an altitude (m).
    Climb {
        /// Altitude to climb to, m.
        to_altitude_m: Real,
        /// Airspeed of the climb.
        speed: SpeedChoice,
        /// Throttle held, 0..1.
        throttle: Real,
    },
    /// Level acceleration at a throttle, to a speed (m/s) or until thrust meets drag.
    Accelerate {
        /// Airspeed to reach, m/s; none: until thrust meets drag.
        to_speed_m_s: Option<Real>,
        /// Throttle held, 0..1.
        throttle: Real,
    },
    /// Steady level turn through an angle (rad) at a speed and load factor.
    Turn {
        /// Heading change, rad.
        angle_rad: Real,
        /// Airspeed of the turn.
        speed: SpeedChoice,
        /// Load factor, lift over weight (above 1).
        load_factor: Real,
    },
    /// Steady level flight over a ground distance (m).
    Cruise {
        /// Ground distance, m.
        distance_m: Real,
        /// Airspeed.
        speed: SpeedChoice,
    },
    /// Steady level flight for a time (s).
    Loiter {
        /// Time, s.
        duration_s: Real,
        /// Airspeed.
        speed: SpeedChoice,
    },
    /// Steady level flight until the cell voltage falls to `cutoff_multiple × cutoff`,
    /// or, sooner, until the charge used reaches `1 − reserve_fraction` of the pack's
    /// rated capacity (a landing reserve; 0: none).
    LoiterUntilDischarged {
        /// End at this multiple of the cells' cutoff voltage.
        cutoff_multiple: Real,
        /// Landing reserve, a fraction of the pack's rated capacity, in [0, 0.95].
        reserve_fraction: Real,
        /// Airspeed.
        speed: SpeedChoice,
        /// Longest it may last, s.
        max_duration_s: Real,
    },
    /// Unpowered steady glide down to an altitude (m).
    Glide {
        /// Altitude to glide down to, m.
        to_altitude_m: Real,
        /// Airspeed of the glide.
        speed: SpeedChoice,
    },
    /// Raymer's unpowered landing roll: touchdown at 1.15 V_stall, free roll for
    /// `free_roll_s`, then braking until the ground speed is 0.
    Landing {
        /// Lift coefficient on the ground roll.
        ground_cl: Real,
        /// Braking friction coefficient.
        braking_friction: Real,
        /// Time rolling free before the brakes, s.
        free_roll_s: Real,
    },
}

impl SegmentKind {
    /// The kind's name as mission files write it (`loiter_until_discharged`).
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

/// One segment of a mission: its kind, the altitude it expects to start at, a payload
/// it drops.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// What the segment flies and when it ends.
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
    /// The target altitude was reached.
    Altitude,
    /// The ground distance was flown.
    Distance,
    /// The time was up.
    Duration,
    /// The cell voltage fell to its target.
    CellVoltage,
    /// The charge used reached the segment's reserve.
    Reserve,
    /// The target airspeed was reached.
    Speed,
    /// Thrust met drag: the maximum speed at that throttle.
    MaxSpeed,
    /// The heading change was made.
    TurnComplete,
    /// The drive could no longer hold the segment's thrust (throttle above 1, or the pack's
    /// power limit) before the cell voltage reached its target.
    PowerLimit,
    /// Climbing at or above the start altitude (launch), or over the obstacle (takeoff).
    Airborne,
    /// The ground roll came to rest.
    Stopped,
}

impl EndReason {
    /// The reason's name as records write it (`cell_voltage`).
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

/// What one segment flew: its time, distances, energy and why it ended.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SegmentSummary {
    /// The segment flown.
    pub kind: SegmentKind,
    /// s.
    pub duration_s: f64,
    /// Ground distance, m.
    pub distance_m: f64,
    /// Air distance, m.
    pub air_distance_m: f64,
    /// Pack energy used, W·h.
    pub energy_wh: f64,
    /// Why it ended.
    pub end_reason: EndReason,
    /// Altitude at its end, m.
    pub altitude_end_m: Real,
    /// Pack capacity used at the segment's end, A·h.
    pub capacity_used_end_ah: f64,
}

/// What a mission flew: its time, energy, extremes and each segment.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    /// s.
    pub total_time_s: f64,
    /// Pack energy used, W·h.
    pub energy_wh: f64,
    /// Lowest cell voltage of the mission, V.
    pub min_cell_voltage_v: Real,
    /// Highest pack current of the mission, A.
    pub max_pack_current_a: Real,
    /// Time from the start to the end of the last launch, takeoff or climb segment that
    /// precedes the first other segment, s.
    pub time_to_climb_s: f64,
    /// Each segment's summary, in order.
    pub segments: Vec<SegmentSummary, MAX_SEGMENTS>,
}
