//! The mission's integrator: the state a segment carries, its rates, a fourth-order
//! Runge–Kutta step for the dynamic segments and the quasi-steady step for level flight,
//! and where each segment ends inside its step.

use super::plan::MissionSettings;
use super::recorder::{Recorder, Step};
use super::segment::{EndReason, SpeedChoice};
use crate::Real;
use crate::battery::DynamicState;
use crate::error::{FlightError, PropulsionError};
use crate::math::{Scalar, r, wide};
use crate::performance::{self as perf, Flight, G, TurnSpec};
use crate::propulsion::{CircuitState, Conditions, PropellerPoint};
use crate::solve::find_root_from;
use crate::vehicle::VehicleOf;

/// Steps a segment may take before it is declared stuck.
const MAX_STEPS: u32 = 200_000;

/// The integrated quantities: capacity used (A·h), altitude (m), air and ground
/// distance (m), pack energy (W·h). The running sums are f64 whatever `Real` is: an f32
/// sum of 0.1 s steps stops advancing long before a 16 000 s loiter ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Y {
    pub(super) q: f64,
    pub(super) h: Real,
    pub(super) x_air: f64,
    pub(super) x_ground: f64,
    pub(super) e: f64,
    /// Heading turned since the segment started, rad (turns only: straight segments fly
    /// into the headwind, as MODELS §9 defines it).
    pub(super) psi: Real,
    /// The cells' dynamic state: carried through a step's stages as it was at its start,
    /// then stepped exactly over it ([`settle`]).
    pub(super) cell: DynamicState<Real>,
}

/// Rates of [`Y`] per second, in the model's scalar.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Dy {
    q: Real,
    h: Real,
    x_air: Real,
    x_ground: Real,
    e: Real,
    psi: Real,
}

impl Dy {
    fn plus(self, k: &Dy, s: Real) -> Dy {
        Dy {
            q: self.q + s * k.q,
            h: self.h + s * k.h,
            x_air: self.x_air + s * k.x_air,
            x_ground: self.x_ground + s * k.x_ground,
            e: self.e + s * k.e,
            psi: self.psi + s * k.psi,
        }
    }
}

impl Y {
    /// `self + s·k`: each increment formed in `Real`, added to the sums in f64.
    fn plus(self, k: &Dy, s: Real) -> Y {
        Y {
            q: self.q + wide(s * k.q),
            h: self.h + s * k.h,
            x_air: self.x_air + wide(s * k.x_air),
            x_ground: self.x_ground + wide(s * k.x_ground),
            e: self.e + wide(s * k.e),
            psi: self.psi + s * k.psi,
            cell: self.cell,
        }
    }

    /// Capacity used, A·h, for the models.
    fn q_real(&self) -> Real {
        r(self.q)
    }
}

/// What one evaluation of a quasi-steady segment's rates also tells the recorder.
#[derive(Debug, Clone, Copy)]
struct Info {
    airspeed: Real,
    gamma: Real,
    cl: Real,
    cd: Real,
    pack_current: Real,
    cell_voltage: Real,
    throttle: Real,
    circuit: Option<CircuitState>,
}

pub(super) struct Ctx<'a, R: Recorder, const NJ: usize, const NR: usize> {
    pub(super) v: &'a VehicleOf<NJ, NR>,
    pub(super) s: MissionSettings,
    pub(super) rec: &'a mut R,
    pub(super) st: State,
}

/// What the integrators carry from step to step (and a [`super::MissionRun`] between
/// calls).
#[derive(Debug, Clone, Copy)]
pub(super) struct State {
    pub(super) segment: usize,
    /// Mass now, kg (payloads dropped come off).
    pub(super) mass: Real,
    /// Mission time, s.
    pub(super) t: f64,
    pub(super) y: Y,
    pub(super) min_cell_v: Real,
    pub(super) max_current: Real,
}

impl<R: Recorder, const NJ: usize, const NR: usize> Ctx<'_, R, NJ, NR> {
    pub(super) fn flight(&self, h: Real, q: f64) -> Flight {
        Flight {
            altitude_m: h,
            temperature_offset_k: self.s.temperature_offset_k,
            capacity_used_ah: r(q),
            mass_kg: self.st.mass,
            cd0_increment: self.s.cd0_increment,
            cell_state: self.st.y.cell,
        }
    }

    fn record(&mut self, i: &Info) {
        self.st.min_cell_v = self.st.min_cell_v.min(i.cell_voltage);
        self.st.max_current = self.st.max_current.max(i.pack_current);
        self.rec.record(&Step {
            segment: self.st.segment,
            time_s: self.st.t,
            altitude_m: self.st.y.h,
            airspeed_m_s: i.airspeed,
            air_distance_m: self.st.y.x_air,
            ground_distance_m: self.st.y.x_ground,
            capacity_used_ah: self.st.y.q,
            energy_wh: self.st.y.e,
            gamma_rad: i.gamma,
            cl: i.cl,
            cd: i.cd,
            pack_current_a: i.pack_current,
            cell_voltage_v: i.cell_voltage,
            throttle: i.throttle,
            cell_state: self.st.y.cell,
            circuit: i.circuit,
        });
    }

    pub(super) fn speed(&self, c: SpeedChoice) -> Result<Real, FlightError> {
        let f = self.flight(self.st.y.h, self.st.y.q);
        match c {
            SpeedChoice::Fixed(v) => Ok(v),
            SpeedChoice::MinPower => perf::min_power_speed_m_s(self.v, &f),
            SpeedChoice::MinThrust => perf::min_thrust_speed_m_s(self.v, &f),
        }
    }

    /// Level flight at a speed from the current state: the propeller point it holds.
    pub(super) fn level(&self, speed: Real) -> Result<Quasi, FlightError> {
        let f = self.flight(self.st.y.h, self.st.y.q);
        let s = perf::steady_level(self.v, &f, speed)?;
        let air = f.air()?;
        let per_drive = s.aero.drag_n / Real::from(self.v.powertrain.drives);
        let prop = self.v.powertrain.drive.propeller.speed_for_thrust(
            speed,
            per_drive,
            air.density_kg_m3,
        )?;
        Ok(Quasi::Level {
            speed,
            prop,
            cl: s.aero.cl,
            cd: s.aero.cd,
        })
    }

    /// The drive off: only the secondary load, at the pack's voltage.
    fn idle(&self, f: &Flight) -> Result<(Real, Real), FlightError> {
        let pt = &self.v.powertrain;
        let air = f.air()?;
        let i = pt.secondary_current_a;
        let vp =
            pt.pack
                .voltage_in_state_v(f.capacity_used_ah, i, air.temperature_k, &f.cell_state)?;
        Ok((i, vp))
    }
}

fn from_circuit(c: &CircuitState, airspeed: Real, gamma: Real, cl: Real, cd: Real) -> Info {
    Info {
        airspeed,
        gamma,
        cl,
        cd,
        pack_current: c.pack_current_a,
        cell_voltage: c.cell_voltage_v,
        throttle: c.throttle,
        circuit: Some(*c),
    }
}

/// Rates of the quasi-steady segments.
#[derive(Debug, Clone, Copy)]
pub(super) enum Quasi {
    /// Level flight keeps altitude, mass and speed, so thrust and the propeller's
    /// operating point stay put: only the battery side of the circuit is solved per step.
    Level {
        speed: Real,
        prop: PropellerPoint,
        cl: Real,
        cd: Real,
    },
    Turn {
        spec: TurnSpec,
    },
    Climb {
        speed: Real,
        throttle: Real,
    },
    Glide {
        speed: Real,
    },
}

fn rates<R: Recorder, const NJ: usize, const NR: usize>(
    c: &Ctx<'_, R, NJ, NR>,
    kind: Quasi,
    y: &Y,
) -> Result<(Dy, Info), FlightError> {
    let f = Flight {
        cell_state: y.cell,
        ..c.flight(y.h, y.q)
    };
    let wind = c.s.headwind_m_s;
    let (i, vp, dh, vh, info) = match kind {
        Quasi::Level {
            speed,
            prop,
            cl,
            cd,
        } => {
            let air = f.air()?;
            let cond = Conditions {
                airspeed_m_s: speed,
                density_kg_m3: air.density_kg_m3,
                capacity_used_ah: y.q_real(),
                temperature_k: air.temperature_k,
                cell_state: y.cell,
            };
            let circuit = c.v.powertrain.solve_propeller_point(prop, &cond)?;
            let info = from_circuit(&circuit, speed, 0.0, cl, cd);
            (
                circuit.pack_current_a,
                circuit.pack_voltage_v,
                0.0,
                speed,
                info,
            )
        }
        Quasi::Turn { spec } => {
            let s = perf::steady_turn(c.v, &f, spec)?;
            let speed = s.turn.airspeed_m_s;
            let info = from_circuit(&s.circuit, speed, 0.0, s.aero.cl, s.aero.cd);
            (
                s.circuit.pack_current_a,
                s.circuit.pack_voltage_v,
                0.0,
                speed,
                info,
            )
        }
        Quasi::Climb { speed, throttle } => {
            let s = perf::steady_climb(c.v, &f, speed, throttle)?;
            let info = from_circuit(&s.circuit, speed, s.gamma_rad, s.aero.cl, s.aero.cd);
            (
                s.circuit.pack_current_a,
                s.circuit.pack_voltage_v,
                s.rate_of_climb_m_s,
                speed * Scalar::cos(s.gamma_rad),
                info,
            )
        }
        Quasi::Glide { speed } => {
            let g = perf::glide(c.v, &f, speed)?;
            let (i, vp) = c.idle(&f)?;
            let ns = Real::from(c.v.powertrain.pack.series());
            let info = Info {
                airspeed: speed,
                gamma: g.gamma_rad,
                cl: g.aero.cl,
                cd: g.aero.cd,
                pack_current: i,
                cell_voltage: vp / ns,
                throttle: 0.0,
                circuit: None,
            };
            (
                i,
                vp,
                -g.sink_rate_m_s,
                speed * Scalar::cos(g.gamma_rad),
                info,
            )
        }
    };
    let (x_ground, psi) = match kind {
        // The wind is fixed to the earth: in a turn the ground speed is
        // |V·(cos ψ, sin ψ) − (w, 0)|, the heading ψ advancing at the turn rate.
        Quasi::Turn { spec } => {
            let rate = spec.resolve()?.rate_rad_s;
            let (cos, sin) = (Scalar::cos(y.psi), Scalar::sin(y.psi));
            let (gx, gy) = (vh * cos - wind, vh * sin);
            (Scalar::sqrt(gx * gx + gy * gy), rate)
        }
        _ => (vh - wind, 0.0),
    };
    let dy = Dy {
        q: i / 3600.0,
        h: dh,
        x_air: vh,
        x_ground,
        e: vp * i / 3600.0,
        psi,
    };
    Ok((dy, info))
}

/// One RK4 step of length `dt` from `y`, given the rates `k1` at `y`.
fn rk4<R: Recorder, const NJ: usize, const NR: usize>(
    c: &Ctx<'_, R, NJ, NR>,
    kind: Quasi,
    y: &Y,
    k1: &Dy,
    dt: Real,
) -> Result<Y, FlightError> {
    let (k2, _) = rates(c, kind, &y.plus(k1, dt / 2.0))?;
    let (k3, _) = rates(c, kind, &y.plus(&k2, dt / 2.0))?;
    let (k4, _) = rates(c, kind, &y.plus(&k3, dt))?;
    // y + dt/6·(k1 + 2·k2 + 2·k3 + k4)
    let sum = k1.plus(&k2, 2.0).plus(&k3, 2.0).plus(&k4, 1.0);
    let out = y.plus(&sum, dt / 6.0);
    Ok(out)
}

/// The cells' dynamic state at the end of a step `dt` s long from `y0` to `y1`, stepped
/// exactly at the step's mean pack current (its charge over its length) and `y0`'s air.
/// Static cells: `y1`'s as it is, nothing spent.
fn settle<R: Recorder, const NJ: usize, const NR: usize>(
    c: &Ctx<'_, R, NJ, NR>,
    y0: &Y,
    y1: &Y,
    dt: Real,
) -> Result<DynamicState<Real>, FlightError> {
    let pack = &c.v.powertrain.pack;
    let mut cell = y0.cell;
    if pack.is_static() || dt <= 0.0 {
        return Ok(cell);
    }
    let air = c.flight(y0.h, y0.q).air()?;
    let current = r((y1.q - y0.q) * 3600.0) / dt;
    pack.advance(&mut cell, y0.q_real(), current, air.temperature_k, dt);
    Ok(cell)
}

/// A quasi-steady step of length `h` from `y0` (rates `k0` there): its end with the
/// cells' state settled over it, and the rates there.
fn quasi_step<R: Recorder, const NJ: usize, const NR: usize>(
    c: &Ctx<'_, R, NJ, NR>,
    kind: Quasi,
    y0: &Y,
    k0: &Dy,
    h: Real,
) -> Result<(Y, (Dy, Info)), FlightError> {
    let mut y1 = rk4(c, kind, y0, k0, h)?;
    y1.cell = settle(c, y0, &y1, h)?;
    Ok((y1, rates(c, kind, &y1)?))
}

/// Moves the clock on by `dt` s; a step too small to move it is an error, not a hang.
fn advance<R: Recorder, const NJ: usize, const NR: usize>(
    c: &mut Ctx<'_, R, NJ, NR>,
    dt: Real,
) -> Result<(), FlightError> {
    let t1 = c.st.t + wide(dt);
    if t1 <= c.st.t {
        return Err(FlightError::TimeStalled {
            segment: c.st.segment,
        });
    }
    c.st.t = t1;
    Ok(())
}

/// Where a quasi-steady segment ends: `g ≥ 0` means done.
#[derive(Debug, Clone, Copy)]
pub(super) enum End {
    /// Mission time, s.
    Time(f64),
    /// Ground distance from the mission's start, m.
    GroundDistance(f64),
    AltitudeAbove(Real),
    AltitudeBelow(Real),
    /// Cell voltage at or below `cell_v` (V), or the charge used at or above `charge_ah`
    /// (A·h; infinite: no reserve), whichever comes first; an infeasible circuit also ends
    /// the segment.
    Discharged {
        cell_v: Real,
        charge_ah: f64,
    },
}

/// `cell_voltage` (V) is the cell's at `y`.
fn end_value(end: End, t: f64, y: &Y, cell_voltage: Real) -> Real {
    match end {
        End::Time(t_end) => r(t - t_end),
        End::GroundDistance(x) => r(y.x_ground - x),
        End::AltitudeAbove(h) => y.h - h,
        End::AltitudeBelow(h) => h - y.h,
        End::Discharged { cell_v, charge_ah } => {
            let (by_voltage, by_charge) = (cell_v - cell_voltage, r(y.q - charge_ah));
            if by_charge > by_voltage {
                by_charge
            } else {
                by_voltage
            }
        }
    }
}

/// Whether a discharge that ended at `y` ended on its reserve rather than its voltage.
fn on_reserve(end: End, y: &Y, cell_voltage: Real) -> bool {
    match end {
        End::Discharged { cell_v, charge_ah } => r(y.q - charge_ah) > cell_v - cell_voltage,
        _ => false,
    }
}

/// Feasibility errors that mean "the pack is done", the natural end of a discharge.
fn pack_done(e: &FlightError) -> bool {
    matches!(
        e,
        FlightError::Propulsion(
            PropulsionError::BelowCutoff { .. }
                | PropulsionError::PowerUnavailable { .. }
                | PropulsionError::ThrottleAboveOne { .. }
                | PropulsionError::Battery(_)
        )
    )
}

/// Counts one step of a segment's integrator: past [`MAX_STEPS`] the segment has run away.
fn count_step(steps: &mut u32, segment: usize) -> Result<(), FlightError> {
    *steps += 1;
    if *steps > MAX_STEPS {
        Err(FlightError::SegmentTimeout { segment })
    } else {
        Ok(())
    }
}

/// How a segment's integrator answers one step: go on, or done for this reason.
pub(super) type Next = Option<EndReason>;

/// A quasi-steady segment in flight: RK4 steps until its end, then the last step cut to
/// land on it.
#[derive(Debug, Clone, Copy)]
pub(super) struct QuasiRun {
    kind: Quasi,
    end: End,
    dt: Real,
    reason: EndReason,
    t_limit: f64,
    k1: Dy,
    /// The cell voltage (V) at the current state: the one thing of the last point's
    /// record a step needs, kept instead of the whole record (a circuit state) to keep
    /// the run, and every frame that moves it, small.
    cell_voltage: Real,
    steps: u32,
}

impl QuasiRun {
    /// Records the starting state; `Err(reason)` when the segment is over before a step.
    pub(super) fn start<R: Recorder, const NJ: usize, const NR: usize>(
        c: &mut Ctx<'_, R, NJ, NR>,
        kind: Quasi,
        end: End,
        dt: Real,
        reason: EndReason,
        limit_s: Real,
    ) -> Result<Result<Self, EndReason>, FlightError> {
        let (k1, info) = rates(c, kind, &c.st.y)?;
        c.record(&info);
        if end_value(end, c.st.t, &c.st.y, info.cell_voltage) >= 0.0 {
            let on_reserve = on_reserve(end, &c.st.y, info.cell_voltage);
            return Ok(Err(if on_reserve {
                EndReason::Reserve
            } else {
                reason
            }));
        }
        Ok(Ok(QuasiRun {
            kind,
            end,
            dt,
            reason,
            t_limit: c.st.t + wide(limit_s),
            k1,
            cell_voltage: info.cell_voltage,
            steps: 0,
        }))
    }

    #[inline(never)] // its frame stays off the runner's (see MissionState::begin)
    pub(super) fn step<R: Recorder, const NJ: usize, const NR: usize>(
        &mut self,
        c: &mut Ctx<'_, R, NJ, NR>,
    ) -> Result<Next, FlightError> {
        let (kind, end) = (self.kind, self.end);
        let voltage_end = matches!(end, End::Discharged { .. });
        count_step(&mut self.steps, c.st.segment)?;
        if c.st.t >= self.t_limit {
            return if voltage_end {
                Ok(Some(EndReason::Duration))
            } else {
                Err(FlightError::SegmentTimeout {
                    segment: c.st.segment,
                })
            };
        }
        let step = self.dt.min(r(self.t_limit - c.st.t)).max(1e-3);
        // A step whose stages leave the feasible region ends a discharge; elsewhere it is an error.
        let trial = quasi_step(c, kind, &c.st.y, &self.k1, step);
        // The end condition at the full step's end: ≥ 0 when the segment ends within it.
        let g_step = match &trial {
            Ok((y1, (_, i1))) => end_value(end, c.st.t + wide(step), y1, i1.cell_voltage),
            Err(e) if voltage_end && pack_done(e) => 1.0,
            Err(e) => return Err(*e),
        };
        if g_step < 0.0 {
            if let Ok((y1, (k, i))) = trial {
                advance(c, step)?;
                c.st.y = y1;
                self.k1 = k;
                self.cell_voltage = i.cell_voltage;
                c.record(&i);
            }
            return Ok(None);
        }
        // Land on the end: the step length where the end condition is met.
        let (t0, y0, k0) = (c.st.t, c.st.y, self.k1);
        let g = |h: Real| -> Result<Real, FlightError> {
            match quasi_step(c, kind, &y0, &k0, h) {
                Ok((y1, (_, i1))) => Ok(end_value(end, t0 + wide(h), &y1, i1.cell_voltage)),
                Err(e) if voltage_end && pack_done(&e) => Ok(1.0),
                Err(e) => Err(e),
            }
        };
        let g0 = end_value(end, t0, &y0, self.cell_voltage);
        let h = if g0 >= 0.0 {
            0.0
        } else {
            // 10 ms on the end time: far below any step, and the altitude, distance and
            // time ends are nearly linear in it, so the search takes few RK4 trials.
            find_root_from::<Real, FlightError, _>(g, (0.0, g0), (step, g_step), 0.01, 80)?
        };
        // The root may sit a hair past a feasibility edge: step back until feasible.
        let mut h_ok = h;
        for _ in 0..40 {
            match quasi_step(c, kind, &y0, &k0, h_ok) {
                Ok((y1, (_, i1))) => {
                    c.st.t = t0 + wide(h_ok);
                    c.st.y = y1;
                    c.record(&i1);
                    // Stopped by infeasibility before the voltage target: say so.
                    let short = end_value(end, c.st.t, &c.st.y, i1.cell_voltage) < -1e-3;
                    return Ok(Some(if voltage_end && short {
                        EndReason::PowerLimit
                    } else if on_reserve(end, &c.st.y, i1.cell_voltage) {
                        EndReason::Reserve
                    } else {
                        self.reason
                    }));
                }
                Err(e) if voltage_end && pack_done(&e) => h_ok *= 0.999,
                Err(e) => return Err(e),
            }
        }
        Ok(Some(self.reason))
    }
}

/// Accelerations (m/s²) of the launch dynamics (79)(80) at CLmax and a throttle, with
/// what the recorder sees.
fn launch_forces<R: Recorder, const NJ: usize, const NR: usize>(
    c: &Ctx<'_, R, NJ, NR>,
    vh: Real,
    vv: Real,
    h: Real,
    q: f64,
    throttle: Real,
) -> Result<(Real, Real, Info), FlightError> {
    let f = c.flight(h, q);
    let air = f.air()?;
    let speed = Scalar::sqrt(vh * vh + vv * vv);
    let gamma = Scalar::atan2(vv, vh);
    let cl = c.v.aero.cl_max(air.kinematic_viscosity_m2_s)?;
    let qs = 0.5 * air.density_kg_m3 * speed * speed * c.v.reference_area_m2;
    let re = speed * c.v.mac_m / air.kinematic_viscosity_m2_s;
    let cd = c.v.aero.cd(cl, re, false)? + f.cd0_increment;
    let cond = Conditions {
        airspeed_m_s: speed,
        density_kg_m3: air.density_kg_m3,
        capacity_used_ah: r(q),
        temperature_k: air.temperature_k,
        cell_state: f.cell_state,
    };
    let circuit = c.v.powertrain.solve_throttle(throttle, &cond)?;
    let (lift, drag, thrust, w) = (qs * cl, qs * cd, circuit.thrust_n, c.st.mass * G);
    let (sin, cos) = (Scalar::sin(gamma), Scalar::cos(gamma));
    let ah = ((thrust - drag) * cos - lift * sin) / c.st.mass;
    let av = (lift * cos - w + (thrust - drag) * sin) / c.st.mass;
    let info = Info {
        airspeed: speed,
        gamma,
        cl,
        cd,
        pack_current: circuit.pack_current_a,
        cell_voltage: circuit.cell_voltage_v,
        throttle,
        circuit: Some(circuit),
    };
    Ok((ah, av, info))
}

/// The state a fraction `phi` of the way from `a` to `b`.
fn lerp(a: &Y, b: &Y, phi: Real) -> Y {
    let p = wide(phi);
    Y {
        q: a.q + p * (b.q - a.q),
        h: a.h + phi * (b.h - a.h),
        x_air: a.x_air + p * (b.x_air - a.x_air),
        x_ground: a.x_ground + p * (b.x_ground - a.x_ground),
        e: a.e + p * (b.e - a.e),
        psi: a.psi + phi * (b.psi - a.psi),
        cell: b.cell,
    }
}

/// Launch: `v = √(2e/m)` at an angle, then the point-mass dynamics at CLmax and a
/// constant throttle (Heun's method, second order), until the vehicle climbs at or above
/// its start altitude — that end placed inside its step, where the later of the two
/// conditions (altitude back at the start, vertical acceleration up) is met; sinking more
/// than `max_sink` is an error.
#[derive(Debug, Clone, Copy)]
pub(super) struct LaunchRun {
    vh: Real,
    vv: Real,
    h0: Real,
    throttle: Real,
    max_sink: Real,
    /// Horizontal and vertical acceleration (m/s²) at the current state, and what the
    /// recorder saw there.
    at: (Real, Real, Info),
    steps: u32,
}

impl LaunchRun {
    /// The release: speed and angle, the forces there, recorded.
    pub(super) fn start<R: Recorder, const NJ: usize, const NR: usize>(
        c: &mut Ctx<'_, R, NJ, NR>,
        energy_j: Real,
        angle: Real,
        throttle: Real,
        max_sink: Real,
    ) -> Result<Self, FlightError> {
        let v0 = Scalar::sqrt(2.0 * energy_j / c.st.mass);
        // Launch speed is relative to the ground; the air moves against the flight at the
        // headwind.
        let (vh, vv) = (
            v0 * Scalar::cos(angle) + c.s.headwind_m_s,
            v0 * Scalar::sin(angle),
        );
        let at = launch_forces(c, vh, vv, c.st.y.h, c.st.y.q, throttle)?;
        c.record(&at.2);
        Ok(LaunchRun {
            vh,
            vv,
            h0: c.st.y.h,
            throttle,
            max_sink,
            at,
            steps: 0,
        })
    }

    /// One Heun step, then the end condition at its end (placed inside the step when met).
    #[inline(never)] // its frame stays off the runner's (see MissionState::begin)
    pub(super) fn step<R: Recorder, const NJ: usize, const NR: usize>(
        &mut self,
        c: &mut Ctx<'_, R, NJ, NR>,
    ) -> Result<Next, FlightError> {
        count_step(&mut self.steps, c.st.segment)?;
        let (vh, vv, h0, throttle) = (self.vh, self.vv, self.h0, self.throttle);
        let (wind, dt) = (c.s.headwind_m_s, c.s.dynamic_step_s);
        let (ah, av, info) = self.at;
        let (t_p, y_p) = (c.st.t, c.st.y);
        let i1 = info.pack_current;
        let p1 = info
            .circuit
            .map_or(0.0, |s| s.pack_voltage_v * s.pack_current_a);
        // Heun: predict with the start's rates, correct with the mean of both ends.
        let (vh_p, vv_p) = (vh + ah * dt, vv + av * dt);
        let (h_p, q_p) = (c.st.y.h + vv * dt, c.st.y.q + wide(i1 * dt / 3600.0));
        let (ah2, av2, info2) = launch_forces(c, vh_p, vv_p, h_p, q_p, throttle)?;
        let p2 = info2
            .circuit
            .map_or(0.0, |s| s.pack_voltage_v * s.pack_current_a);
        c.st.y.h += 0.5 * (vv + vv_p) * dt;
        c.st.y.x_air += wide(0.5 * (vh + vh_p) * dt);
        c.st.y.x_ground += wide((0.5 * (vh + vh_p) - wind) * dt);
        c.st.y.q += wide(0.5 * (i1 + info2.pack_current) * dt / 3600.0);
        c.st.y.e += wide(0.5 * (p1 + p2) * dt / 3600.0);
        self.vh = vh + 0.5 * (ah + ah2) * dt;
        self.vv = vv + 0.5 * (av + av2) * dt;
        c.st.y.cell = settle(c, &y_p, &c.st.y, dt)?;
        advance(c, dt)?;
        let at = launch_forces(c, self.vh, self.vv, c.st.y.h, c.st.y.q, throttle)?;
        self.at = at;
        let (_, av1, info1) = at;
        if av1 > 0.0 && c.st.y.h >= h0 {
            // Where the later of the two conditions was met, linearly inside the step.
            let frac_h = if y_p.h < h0 && c.st.y.h > y_p.h {
                (h0 - y_p.h) / (c.st.y.h - y_p.h)
            } else {
                0.0
            };
            let frac_a = if av <= 0.0 { -av / (av1 - av) } else { 0.0 };
            let phi = frac_h.max(frac_a).clamp(0.0, 1.0);
            c.st.t = t_p + wide(phi) * (c.st.t - t_p);
            c.st.y = lerp(&y_p, &c.st.y, phi);
            c.record(&info1);
            return Ok(Some(EndReason::Airborne));
        }
        c.record(&info1);
        if h0 - c.st.y.h > self.max_sink {
            return Err(FlightError::LaunchSink {
                segment: c.st.segment,
                sink_m: h0 - c.st.y.h,
            });
        }
        Ok(None)
    }
}

/// Level or ground acceleration `dv/dt` (m/s²) at an airspeed, with the recorder's view.
/// `ground` = (CL on the ground, friction coefficient, ground-effect factor on K2).
fn along<R: Recorder, const NJ: usize, const NR: usize>(
    c: &Ctx<'_, R, NJ, NR>,
    speed: Real,
    q: f64,
    throttle: Option<Real>,
    ground: Option<(Real, Real, Real)>,
) -> Result<(Real, Info), FlightError> {
    let f = c.flight(c.st.y.h, q);
    let air = f.air()?;
    let w = c.st.mass * G;
    let qs = 0.5 * air.density_kg_m3 * speed * speed * c.v.reference_area_m2;
    let re = (speed * c.v.mac_m / air.kinematic_viscosity_m2_s).max(1.0);
    let p = &c.v.aero.stick_fixed;
    let (cl, cd, friction_n) = match ground {
        Some((cl, mu, k_ge)) => {
            let cd = p.cd0(re) + f.cd0_increment + p.k1 * cl + k_ge * p.k2 * cl * cl;
            (cl, cd, mu * (w - qs * cl).max(0.0))
        }
        None => {
            let cl = w / qs.max(1e-6);
            (cl, c.v.aero.cd(cl, re, false)? + f.cd0_increment, 0.0)
        }
    };
    let (thrust, info) = match throttle {
        Some(d) => {
            let cond = Conditions {
                airspeed_m_s: speed,
                density_kg_m3: air.density_kg_m3,
                capacity_used_ah: r(q),
                temperature_k: air.temperature_k,
                cell_state: f.cell_state,
            };
            let s = c.v.powertrain.solve_throttle(d, &cond)?;
            (s.thrust_n, from_circuit(&s, speed, 0.0, cl, cd))
        }
        None => {
            let (i, vp) = c.idle(&f)?;
            let ns = Real::from(c.v.powertrain.pack.series());
            (
                0.0,
                Info {
                    airspeed: speed,
                    gamma: 0.0,
                    cl,
                    cd,
                    pack_current: i,
                    cell_voltage: vp / ns,
                    throttle: 0.0,
                    circuit: None,
                },
            )
        }
    };
    Ok(((thrust - qs * cd - friction_n) / c.st.mass, info))
}

fn pack_power(i: &Info) -> Real {
    i.circuit.map_or(i.cell_voltage * i.pack_current, |s| {
        s.pack_voltage_v * s.pack_current_a
    })
}

/// Integrates `dv/dt` along the ground or in level flight (Heun) from an airspeed: to a
/// target speed, to zero ground speed (`stop`), or until thrust meets drag. The last step
/// is shortened to land on the target.
#[derive(Debug, Clone, Copy)]
pub(super) struct RollRun {
    /// Airspeed now, m/s.
    pub(super) v: Real,
    throttle: Option<Real>,
    ground: Option<(Real, Real, Real)>,
    goal: Option<Real>,
    stop: bool,
    t_end: f64,
    steps: u32,
}

impl RollRun {
    pub(super) fn start<R: Recorder, const NJ: usize, const NR: usize>(
        c: &Ctx<'_, R, NJ, NR>,
        v: Real,
        throttle: Option<Real>,
        ground: Option<(Real, Real, Real)>,
        target: Option<Real>,
        stop: bool,
        limit_s: Real,
    ) -> Self {
        RollRun {
            v,
            throttle,
            ground,
            goal: if stop { Some(c.s.headwind_m_s) } else { target },
            stop,
            t_end: c.st.t + wide(limit_s),
            steps: 0,
        }
    }

    #[inline(never)] // its frame stays off the runner's (see MissionState::begin)
    pub(super) fn step<R: Recorder, const NJ: usize, const NR: usize>(
        &mut self,
        c: &mut Ctx<'_, R, NJ, NR>,
    ) -> Result<Next, FlightError> {
        count_step(&mut self.steps, c.st.segment)?;
        if c.st.t >= self.t_end {
            return Err(FlightError::SegmentTimeout {
                segment: c.st.segment,
            });
        }
        let (v, throttle, ground, goal) = (self.v, self.throttle, self.ground, self.goal);
        let (wind, y0) = (c.s.headwind_m_s, c.st.y);
        let (a1, i1) = along(c, v, c.st.y.q, throttle, ground)?;
        c.record(&i1);
        if goal.is_none() && a1 < 1e-3 {
            return Ok(Some(EndReason::MaxSpeed));
        }
        let mut h = c.s.dynamic_step_s;
        let v_pred = v + a1 * h;
        let mut last = false;
        if let Some(g) = goal
            && (v_pred - g) * (v - g) <= 0.0
            && v_pred != v
        {
            h *= ((g - v) / (v_pred - v)).clamp(0.0, 1.0);
            last = true;
        }
        let q_pred = c.st.y.q + wide(i1.pack_current * h / 3600.0);
        let (a2, i2) = along(c, (v + a1 * h).max(0.0), q_pred, throttle, ground)?;
        let v1 = v + 0.5 * (a1 + a2) * h;
        c.st.y.x_air += wide(0.5 * (v + v1) * h);
        c.st.y.x_ground += wide((0.5 * (v + v1) - wind) * h);
        c.st.y.q += wide(0.5 * (i1.pack_current + i2.pack_current) * h / 3600.0);
        c.st.y.e += wide(0.5 * (pack_power(&i1) + pack_power(&i2)) * h / 3600.0);
        c.st.y.cell = settle(c, &y0, &c.st.y, h)?;
        if !last {
            advance(c, h)?;
            self.v = v1;
            return Ok(None);
        }
        c.st.t += wide(h);
        self.v = goal.unwrap_or(v1);
        c.record(&i2);
        Ok(Some(if self.stop {
            EndReason::Stopped
        } else {
            EndReason::Speed
        }))
    }
}

/// Raymer's ground-effect factor on the induced drag, `(16h/b)²/(1 + (16h/b)²)`.
fn ground_effect(wing_height_m: Real, span_m: Real) -> Real {
    let r = 16.0 * wing_height_m / span_m;
    r * r / (1.0 + r * r)
}

/// Adds `time` s of steady flight at `info`'s current, covering `horizontal` m of air.
fn coast<R: Recorder, const NJ: usize, const NR: usize>(
    c: &mut Ctx<'_, R, NJ, NR>,
    time: Real,
    horizontal: Real,
    climb: Real,
    info: &Info,
) -> Result<(), FlightError> {
    let y0 = c.st.y;
    c.st.t += wide(time);
    c.st.y.h += climb;
    c.st.y.x_air += wide(horizontal);
    c.st.y.x_ground += wide(horizontal - c.s.headwind_m_s * time);
    c.st.y.q += wide(info.pack_current * time / 3600.0);
    c.st.y.e += wide(pack_power(info) * time / 3600.0);
    c.st.y.cell = settle(c, &y0, &c.st.y, time)?;
    c.record(info);
    Ok(())
}

/// Raymer's takeoff: ground roll to 1.1 V_stall, rotation, a transition arc at n = 1.2
/// and 1.15 V_stall (`R = V²/(0.2·g)`), then the climb over the obstacle.
/// Raymer's takeoff after its ground roll to 1.1 V_stall (a [`RollRun`]): rotation, a
/// transition arc at n = 1.2 and 1.15 V_stall (`R = V²/(0.2·g)`), then the climb over the
/// obstacle.
#[derive(Debug, Clone, Copy)]
pub(super) struct Takeoff {
    throttle: Real,
    ground_cl: Real,
    k_ge: Real,
    v_stall: Real,
    rotation_s: Real,
    obstacle: Real,
}

impl Takeoff {
    /// The takeoff's parameters and its ground roll.
    pub(super) fn start<R: Recorder, const NJ: usize, const NR: usize>(
        c: &Ctx<'_, R, NJ, NR>,
        throttle: Real,
        ground_cl: Real,
        mu: Real,
        wing_height: Real,
        rotation_s: Real,
        obstacle: Real,
    ) -> Result<(Self, RollRun), FlightError> {
        let f = c.flight(c.st.y.h, c.st.y.q);
        let v_stall = perf::stall_speed_m_s(c.v, &f)?;
        let k_ge = ground_effect(wing_height, c.v.span_m);
        let start = c.s.headwind_m_s.max(0.0);
        let roll = RollRun::start(
            c,
            start,
            Some(throttle),
            Some((ground_cl, mu, k_ge)),
            Some(1.1 * v_stall),
            false,
            600.0,
        );
        Ok((
            Takeoff {
                throttle,
                ground_cl,
                k_ge,
                v_stall,
                rotation_s,
                obstacle,
            },
            roll,
        ))
    }

    /// Rotation, transition and the climb over the obstacle, from lift-off speed `v_to`.
    #[inline(never)] // its frame stays off the runner's (see MissionState::begin)
    pub(super) fn finish<R: Recorder, const NJ: usize, const NR: usize>(
        &self,
        c: &mut Ctx<'_, R, NJ, NR>,
        v_to: Real,
    ) -> Result<EndReason, FlightError> {
        let (throttle, ground_cl, k_ge) = (self.throttle, self.ground_cl, self.k_ge);
        let (rotation_s, obstacle) = (self.rotation_s, self.obstacle);
        let (_, ir) = along(
            c,
            v_to,
            c.st.y.q,
            Some(throttle),
            Some((ground_cl, 0.0, k_ge)),
        )?;
        coast(c, rotation_s, v_to * rotation_s, 0.0, &ir)?;
        let v_tr = 1.15 * self.v_stall;
        let f = c.flight(c.st.y.h, c.st.y.q);
        let climb = perf::steady_climb(c.v, &f, v_tr, throttle)?;
        let gamma = climb.gamma_rad;
        let radius = v_tr * v_tr / (0.2 * G);
        let h_tr = radius * (1.0 - Scalar::cos(gamma));
        let horizontal = if h_tr >= obstacle {
            Scalar::sqrt(radius * radius - (radius - obstacle) * (radius - obstacle))
        } else {
            radius * Scalar::sin(gamma)
                + (obstacle - h_tr) * Scalar::cos(gamma) / Scalar::sin(gamma)
        };
        let info = from_circuit(&climb.circuit, v_tr, gamma, climb.aero.cl, climb.aero.cd);
        coast(c, horizontal / v_tr, horizontal, obstacle, &info)?;
        Ok(EndReason::Airborne)
    }
}

/// Raymer's unpowered landing up to its braking roll: touchdown at 1.15 V_stall and a
/// free roll for `free_roll_s`; the braking to a stop is the [`RollRun`] returned.
pub(super) fn landing_start<R: Recorder, const NJ: usize, const NR: usize>(
    c: &mut Ctx<'_, R, NJ, NR>,
    ground_cl: Real,
    braking_friction: Real,
    free_roll_s: Real,
) -> Result<RollRun, FlightError> {
    let f = c.flight(c.st.y.h, c.st.y.q);
    let v_td = 1.15 * perf::stall_speed_m_s(c.v, &f)?;
    let (_, i) = along(c, v_td, c.st.y.q, None, Some((ground_cl, 0.0, 1.0)))?;
    coast(c, free_roll_s, v_td * free_roll_s, 0.0, &i)?;
    Ok(RollRun::start(
        c,
        v_td,
        None,
        Some((ground_cl, braking_friction, 1.0)),
        None,
        true,
        600.0,
    ))
}
