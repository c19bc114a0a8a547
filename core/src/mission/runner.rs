//! The mission as a resumable run: [`MissionRun::advance`] flies a bounded number of
//! integration steps and returns, so a browser can stream a mission into a chart and
//! firmware can spread one over its ticks; [`run`] is the same loop flown to the end.
//! The state between calls is owned by the caller: about 1.7 KB, most of it the segment
//! summaries so far.

use super::integrate::{
    Ctx, End, LaunchRun, Next, Quasi, QuasiRun, RollRun, State, Takeoff, Y, landing_start,
};
use super::plan::Mission;
use super::recorder::Recorder;
use super::segment::{EndReason, MAX_SEGMENTS, SegmentKind, SegmentSummary, SpeedChoice, Summary};
use crate::Real;
use crate::battery::DynamicState;
use crate::error::FlightError;
use crate::math::wide;
use crate::performance::TurnSpec;
use crate::propulsion::{MAP_ADVANCE_RATIOS, MAP_SPEEDS};
use crate::vehicle::MAX_PAYLOADS;
use crate::vehicle::VehicleOf;
use heapless::Vec;

/// Where a run is after a call to [`MissionRun::advance`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Progress {
    /// More steps to fly.
    Running,
    /// Every segment flown: [`MissionRun::summary`] is the mission's.
    Finished,
}

/// The integrator a segment is in.
#[derive(Debug, Clone, Copy)]
enum Phase {
    /// The next segment begins (or the mission ends).
    Begin,
    Quasi(QuasiRun),
    Launch(LaunchRun),
    /// A roll, and what its end speed is for.
    Roll(RollRun, AfterRoll),
    Finished,
    Failed(FlightError),
}

#[derive(Debug, Clone, Copy)]
enum AfterRoll {
    /// An acceleration: the next one starts from this speed.
    Accelerate,
    /// A takeoff's ground roll: rotation, transition and obstacle follow.
    Takeoff(Takeoff),
    /// A landing's braking roll.
    Landing,
}

/// A mission in flight. Holds references to the vehicle and the mission and a
/// [`MissionState`]; nothing else is allocated.
#[derive(Debug, Clone)]
pub struct MissionRunOf<'a, const NJ: usize, const NR: usize> {
    v: &'a VehicleOf<NJ, NR>,
    m: &'a Mission,
    state: MissionState,
}

/// A mission in flight for a vehicle of the default map capacity.
pub type MissionRun<'a> = MissionRunOf<'a, MAP_ADVANCE_RATIOS, MAP_SPEEDS>;

/// Where a mission is, without the vehicle and mission it flies: for a caller that owns
/// both beside it (a browser object, which cannot hold a borrow across calls). Always
/// advance it with the vehicle and mission it was started for. About 1.7 KB, mostly the
/// segment summaries so far.
#[derive(Debug, Clone)]
pub struct MissionState {
    st: State,
    phase: Phase,
    /// Time and state at the current segment's start, for its summary.
    seg_start: (f64, Y),
    dropped: [bool; MAX_PAYLOADS],
    /// The airspeed an acceleration starts from: where the previous one ended.
    last_speed: Option<Real>,
    climbing: bool,
    time_to_climb: f64,
    segments: Vec<SegmentSummary, MAX_SEGMENTS>,
}

impl<'a, const NJ: usize, const NR: usize> MissionRunOf<'a, NJ, NR> {
    /// A run of `m` by `v`, at its start.
    pub fn new(v: &'a VehicleOf<NJ, NR>, m: &'a Mission) -> Self {
        Self {
            v,
            m,
            state: MissionState::new(v, m),
        }
    }

    /// Flies at most `max_steps` integration steps (each handed to `rec`), then returns.
    /// A failed run keeps returning its error.
    pub fn advance(
        &mut self,
        rec: &mut impl Recorder,
        max_steps: u32,
    ) -> Result<Progress, FlightError> {
        self.state.advance(self.v, self.m, rec, max_steps)
    }

    /// Where the run is: time, segment, altitude, capacity, energy, the summary so far.
    pub fn state(&self) -> &MissionState {
        &self.state
    }

    /// Whether every segment has been flown.
    pub fn is_finished(&self) -> bool {
        self.state.is_finished()
    }

    /// Mission time, s.
    pub fn time_s(&self) -> f64 {
        self.state.time_s()
    }

    /// The segment being flown (the count of segments when finished).
    pub fn segment(&self) -> usize {
        self.state.segment()
    }

    /// The summary of the segments flown so far (the mission's, once finished).
    pub fn summary(&self) -> Summary {
        self.state.summary()
    }
}

impl MissionState {
    /// At the start of `m` for `v`.
    pub fn new<const NJ: usize, const NR: usize>(v: &VehicleOf<NJ, NR>, m: &Mission) -> Self {
        let s = m.settings();
        let y = Y {
            q: wide(s.start_capacity_used_ah),
            h: s.start_altitude_m,
            x_air: 0.0,
            x_ground: 0.0,
            e: 0.0,
            psi: 0.0,
            cell: DynamicState::rest(),
        };
        Self {
            st: State {
                segment: 0,
                mass: v.mass_kg,
                t: 0.0,
                y,
                min_cell_v: Real::INFINITY,
                max_current: 0.0,
            },
            phase: Phase::Begin,
            seg_start: (0.0, y),
            dropped: [false; MAX_PAYLOADS],
            last_speed: None,
            climbing: true,
            time_to_climb: 0.0,
            segments: Vec::new(),
        }
    }

    /// Flies at most `max_steps` integration steps of `m` for `v` (each handed to
    /// `rec`), then returns. A failed run keeps returning its error.
    pub fn advance<const NJ: usize, const NR: usize>(
        &mut self,
        v: &VehicleOf<NJ, NR>,
        m: &Mission,
        rec: &mut impl Recorder,
        max_steps: u32,
    ) -> Result<Progress, FlightError> {
        let mut c = Ctx {
            v,
            s: *m.settings(),
            rec,
            st: self.st,
        };
        let mut out = Ok(Progress::Running);
        for _ in 0..max_steps {
            match self.step(m, &mut c) {
                Ok(Progress::Running) => {}
                Ok(Progress::Finished) => {
                    out = Ok(Progress::Finished);
                    break;
                }
                Err(e) => {
                    self.phase = Phase::Failed(e);
                    out = Err(e);
                    break;
                }
            }
        }
        self.st = c.st;
        out
    }

    /// Whether every segment has been flown.
    pub fn is_finished(&self) -> bool {
        matches!(self.phase, Phase::Finished)
    }

    /// Mission time, s.
    pub fn time_s(&self) -> f64 {
        self.st.t
    }

    /// The segment being flown (the count of segments when finished).
    pub fn segment(&self) -> usize {
        self.st.segment
    }

    /// Altitude, m.
    pub fn altitude_m(&self) -> Real {
        self.st.y.h
    }

    /// Pack capacity used, A·h.
    pub fn capacity_used_ah(&self) -> f64 {
        self.st.y.q
    }

    /// Pack energy used, W·h.
    pub fn energy_wh(&self) -> f64 {
        self.st.y.e
    }

    /// Ground distance from the start, m.
    pub fn ground_distance_m(&self) -> f64 {
        self.st.y.x_ground
    }

    /// The summary of the segments flown so far (the mission's, once finished).
    pub fn summary(&self) -> Summary {
        Summary {
            total_time_s: self.st.t,
            energy_wh: self.st.y.e,
            min_cell_voltage_v: self.st.min_cell_v,
            max_pack_current_a: self.st.max_current,
            time_to_climb_s: self.time_to_climb,
            segments: self.segments.clone(),
        }
    }

    /// One step of whatever the run is in.
    fn step<R: Recorder, const NJ: usize, const NR: usize>(
        &mut self,
        m: &Mission,
        c: &mut Ctx<'_, R, NJ, NR>,
    ) -> Result<Progress, FlightError> {
        let next: Next = match &mut self.phase {
            Phase::Finished => return Ok(Progress::Finished),
            Phase::Failed(e) => return Err(*e),
            Phase::Begin => {
                if c.st.segment >= m.segments().len() {
                    self.phase = Phase::Finished;
                    return Ok(Progress::Finished);
                }
                self.begin(m, c)?
            }
            Phase::Quasi(q) => q.step(c)?,
            Phase::Launch(l) => l.step(c)?,
            Phase::Roll(roll, after) => match roll.step(c)? {
                None => None,
                Some(reason) => {
                    let v_end = roll.v;
                    Some(match *after {
                        AfterRoll::Accelerate => {
                            self.last_speed = Some(v_end);
                            reason
                        }
                        AfterRoll::Takeoff(t) => t.finish(c, v_end)?,
                        AfterRoll::Landing => reason,
                    })
                }
            },
        };
        if let Some(reason) = next {
            self.end_segment(m, c, reason)?;
        }
        Ok(Progress::Running)
    }

    /// Starts segment `c.st.segment`: its checks, its payload drop, its integrator. Some
    /// segments are over at once (already at their end). Out of line, as are the
    /// integrators' steps: inlined, their large temporaries would share `advance`'s frame
    /// and sit under every step's deepest call chain (4 456 B on thumbv7em when this was measured, 3 968 B without).
    #[inline(never)]
    fn begin<R: Recorder, const NJ: usize, const NR: usize>(
        &mut self,
        m: &Mission,
        c: &mut Ctx<'_, R, NJ, NR>,
    ) -> Result<Next, FlightError> {
        let k = c.st.segment;
        let Some(seg) = m.segments().get(k) else {
            return Ok(None);
        };
        if let Some(h) = seg.start_altitude_m
            && (h - c.st.y.h).abs() > 1.0
        {
            return Err(FlightError::AltitudeDiscontinuity {
                segment: k,
                expected_m: c.st.y.h,
                found_m: h,
            });
        }
        if let Some(name) = &seg.drop_payload {
            let i =
                c.v.payload_index(name)
                    .ok_or(FlightError::UnknownPayload { segment: k })?;
            if let (Some(done), Some(p)) = (self.dropped.get_mut(i), c.v.payloads.get(i))
                && !*done
            {
                *done = true;
                c.st.mass -= p.mass_kg;
            }
        }
        c.st.y.psi = 0.0;
        self.seg_start = (c.st.t, c.st.y);
        let s = *m.settings();
        let (phase, next) = match seg.kind {
            SegmentKind::Launch {
                energy_j,
                angle_rad,
                throttle,
                max_sink_m,
            } => (
                Phase::Launch(LaunchRun::start(
                    c, energy_j, angle_rad, throttle, max_sink_m,
                )?),
                None,
            ),
            SegmentKind::Climb {
                to_altitude_m,
                speed,
                throttle,
            } => {
                let speed = c.speed(speed)?;
                quasi(
                    c,
                    Quasi::Climb { speed, throttle },
                    End::AltitudeAbove(to_altitude_m),
                    s.climb_step_s,
                    EndReason::Altitude,
                    86_400.0,
                )?
            }
            SegmentKind::Glide {
                to_altitude_m,
                speed,
            } => {
                let speed = c.speed(speed)?;
                quasi(
                    c,
                    Quasi::Glide { speed },
                    End::AltitudeBelow(to_altitude_m),
                    s.climb_step_s,
                    EndReason::Altitude,
                    86_400.0,
                )?
            }
            SegmentKind::Cruise { distance_m, speed } => {
                let speed = c.speed(speed)?;
                let x_end = c.st.y.x_ground + wide(distance_m);
                let level = c.level(speed)?;
                quasi(
                    c,
                    level,
                    End::GroundDistance(x_end),
                    s.level_step_s,
                    EndReason::Distance,
                    86_400.0,
                )?
            }
            SegmentKind::Loiter { duration_s, speed } => {
                let speed = c.speed(speed)?;
                let t_end = c.st.t + wide(duration_s);
                let level = c.level(speed)?;
                quasi(
                    c,
                    level,
                    End::Time(t_end),
                    s.level_step_s,
                    EndReason::Duration,
                    duration_s * 1.01 + 1.0,
                )?
            }
            SegmentKind::LoiterUntilDischarged {
                cutoff_multiple,
                reserve_fraction,
                speed,
                max_duration_s,
            } => {
                let speed = c.speed(speed)?;
                let pack = &c.v.powertrain.pack;
                let cell_v = cutoff_multiple * pack.cutoff_v();
                let charge_ah = if reserve_fraction > 0.0 {
                    wide((1.0 - reserve_fraction) * pack.rated_capacity_ah())
                } else {
                    f64::INFINITY
                };
                let level = c.level(speed)?;
                quasi(
                    c,
                    level,
                    End::Discharged { cell_v, charge_ah },
                    s.level_step_s,
                    EndReason::CellVoltage,
                    max_duration_s,
                )?
            }
            SegmentKind::Turn {
                angle_rad,
                speed,
                load_factor,
            } => {
                let speed = c.speed(speed)?;
                let spec = TurnSpec::SpeedLoad {
                    airspeed_m_s: speed,
                    load_factor,
                };
                let turn = spec.resolve()?;
                let duration = angle_rad / turn.rate_rad_s;
                let t_end = c.st.t + wide(duration);
                quasi(
                    c,
                    Quasi::Turn { spec },
                    End::Time(t_end),
                    (duration / 8.0).min(s.level_step_s),
                    EndReason::TurnComplete,
                    duration * 1.01 + 1.0,
                )?
            }
            SegmentKind::Accelerate {
                to_speed_m_s,
                throttle,
            } => {
                let start = c.speed(SpeedChoice::MinThrust).unwrap_or(1.0);
                let v0 = self.last_speed.unwrap_or(start);
                let roll = RollRun::start(c, v0, Some(throttle), None, to_speed_m_s, false, 3600.0);
                (Phase::Roll(roll, AfterRoll::Accelerate), None)
            }
            SegmentKind::Takeoff {
                throttle,
                ground_cl,
                rolling_friction,
                wing_height_m,
                rotation_s,
                obstacle_m,
            } => {
                let (t, roll) = Takeoff::start(
                    c,
                    throttle,
                    ground_cl,
                    rolling_friction,
                    wing_height_m,
                    rotation_s,
                    obstacle_m,
                )?;
                (Phase::Roll(roll, AfterRoll::Takeoff(t)), None)
            }
            SegmentKind::Landing {
                ground_cl,
                braking_friction,
                free_roll_s,
            } => {
                let roll = landing_start(c, ground_cl, braking_friction, free_roll_s)?;
                (Phase::Roll(roll, AfterRoll::Landing), None)
            }
        };
        self.phase = phase;
        Ok(next)
    }

    /// Closes segment `c.st.segment` with its summary; the next one begins at the next
    /// step. Out of line for the same reason as [`MissionState::begin`].
    #[inline(never)]
    fn end_segment<R: Recorder, const NJ: usize, const NR: usize>(
        &mut self,
        m: &Mission,
        c: &mut Ctx<'_, R, NJ, NR>,
        reason: EndReason,
    ) -> Result<(), FlightError> {
        let Some(seg) = m.segments().get(c.st.segment) else {
            return Ok(());
        };
        let (t0, y0) = self.seg_start;
        let is_climb = matches!(
            seg.kind,
            SegmentKind::Launch { .. } | SegmentKind::Climb { .. } | SegmentKind::Takeoff { .. }
        );
        if self.climbing && is_climb {
            self.time_to_climb = c.st.t;
        } else {
            self.climbing = false;
        }
        self.segments
            .push(SegmentSummary {
                kind: seg.kind,
                duration_s: c.st.t - t0,
                distance_m: c.st.y.x_ground - y0.x_ground,
                air_distance_m: c.st.y.x_air - y0.x_air,
                energy_wh: c.st.y.e - y0.e,
                end_reason: reason,
                altitude_end_m: c.st.y.h,
                capacity_used_end_ah: c.st.y.q,
            })
            .map_err(|_| FlightError::CapacityExceeded)?;
        c.st.segment += 1;
        self.phase = Phase::Begin;
        Ok(())
    }
}

/// A quasi-steady segment's phase: its integrator, or done at once when already at its end.
/// Out of line: inlined into each of [`MissionState::begin`]'s six arms it cost 0.9 KB of
/// code on thumbv7em.
#[inline(never)]
fn quasi<R: Recorder, const NJ: usize, const NR: usize>(
    c: &mut Ctx<'_, R, NJ, NR>,
    kind: Quasi,
    end: End,
    dt: Real,
    reason: EndReason,
    limit_s: Real,
) -> Result<(Phase, Next), FlightError> {
    Ok(match QuasiRun::start(c, kind, end, dt, reason, limit_s)? {
        Ok(run) => (Phase::Quasi(run), None),
        Err(reason) => (Phase::Begin, Some(reason)),
    })
}

/// Flies the mission to its end; every step goes to `rec`.
///
/// ```
/// use tailless_core::mission::{Mission, MissionSettings, NullRecorder, Segment, SegmentKind, SpeedChoice, run};
/// use tailless_core::vehicle::Vehicle;
/// # if core::mem::size_of::<tailless_core::Real>() != 4 { return Ok(()); } // the bundle is f32's
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../tables/itu-tailless/bundle.bin");
/// let bytes = std::fs::read(path).map_err(|_| "no bundle")?;
/// // The vehicle is 13 KB: on a microcontroller it lives in static storage.
/// let vehicle = Box::new(Vehicle::from_bundle(&bytes).map_err(|_| "bad bundle")?);
/// // Ten minutes' loiter at 20 m/s, 300 m up.
/// let loiter = Segment {
///     kind: SegmentKind::Loiter { duration_s: 600.0, speed: SpeedChoice::Fixed(20.0) },
///     start_altitude_m: None,
///     drop_payload: None,
/// };
/// let settings = MissionSettings { start_altitude_m: 300.0, ..MissionSettings::default() };
/// let mission = Mission::new(&[loiter], settings).map_err(|_| "bad mission")?;
/// let flown = run(&*vehicle, &mission, &mut NullRecorder).map_err(|_| "not flown")?;
/// assert!((flown.total_time_s - 600.0).abs() < 1.0);
/// // Drag about 3.9 N at 20 m/s is 77 W of thrust power; through a drive 55–65 %
/// // efficient overall, 119–140 W from the pack, 19.8–23.4 W·h in ten minutes.
/// assert!(flown.energy_wh > 19.8 && flown.energy_wh < 23.4, "{}", flown.energy_wh);
/// # Ok::<(), &str>(())
/// ```
pub fn run<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    m: &Mission,
    rec: &mut impl Recorder,
) -> Result<Summary, FlightError> {
    let mut flight = MissionRunOf::new(v, m);
    // Each segment is bounded by its own step limit, so one call flies them all.
    match flight.advance(rec, u32::MAX)? {
        Progress::Finished => Ok(flight.summary()),
        Progress::Running => Err(FlightError::SegmentTimeout {
            segment: flight.segment(),
        }),
    }
}
