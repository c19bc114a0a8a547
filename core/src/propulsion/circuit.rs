//! The propulsion circuit (MODELS §4, thesis 7.8): one pack feeding `drives` identical
//! drives and a secondary load.
//!
//! Thrust-prescribed: the propeller map gives speed and torque for the thrust, the
//! gearbox and motor give the motor's electrical power `Pel`, and the ESC current `x`
//! solves the thesis's fixed point (30)–(33) written as one residual
//! `g(x) = VESC(x)·x·ηESC(x) − Pel`, with `VESC = Vpack(Isec + n·x) − x·(Rw + RESC)`.
//! `g(0) = −Pel < 0`, and `g` rises while the pack can still give more power; from the
//! thesis's own first guess `x0 = Pel/Vpack(Isec)` the bracket is widened geometrically
//! until `g ≥ 0` (the root on the rising branch, the physical one) or until `g` turns
//! down below zero (the pack cannot deliver `Pel` at any current). A bracketed
//! Illinois search then converges for every operating point, where the plain fixed
//! point can oscillate or diverge near the power limit.
//!
//! Throttle-prescribed: a bracketed root on propeller speed of `δ(n) − δtarget`, between
//! the lowest speed the map covers with non-negative thrust and its highest.

use super::{
    Esc, EscEfficiency, Gearbox, MAP_ADVANCE_RATIOS, MAP_SPEEDS, Motor, MotorState, PropellerMapOf,
    PropellerPoint, Wire, rad_s_to_rpm,
};
use crate::Real;
use crate::battery::{Cell, CellParams, DynamicState, Dynamics, Pack, PackAt};
use crate::error::{BatteryError, LoadError, PropulsionError};
use crate::solve::find_root;
use crate::table::read::Reader;

/// One wire–ESC–motor–gearbox–propeller chain.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveOf<const NJ: usize, const NR: usize> {
    /// The wires from the pack to the ESC.
    pub wire: Wire,
    /// The ESC.
    pub esc: Esc,
    /// The motor.
    pub motor: Motor,
    /// The gearbox (ratio 1: direct drive).
    pub gearbox: Gearbox,
    /// The propeller's map.
    pub propeller: PropellerMapOf<NJ, NR>,
}

/// A drive whose propeller map has the default capacity.
pub type Drive = DriveOf<MAP_ADVANCE_RATIOS, MAP_SPEEDS>;

/// The pack, `drives` identical drives in parallel, and a secondary (avionics, payload) load.
#[derive(Debug, Clone, PartialEq)]
pub struct PowertrainOf<const NJ: usize, const NR: usize> {
    pub(crate) pack: Pack,
    pub(crate) drive: DriveOf<NJ, NR>,
    pub(crate) drives: u8,
    /// Secondary current drawn straight from the pack, A.
    pub(crate) secondary_current_a: Real,
}

/// A powertrain whose propeller map has the default capacity.
pub type Powertrain = PowertrainOf<MAP_ADVANCE_RATIOS, MAP_SPEEDS>;

/// Where the circuit operates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditions {
    /// True airspeed, m/s.
    pub airspeed_m_s: Real,
    /// Air density, kg/m³.
    pub density_kg_m3: Real,
    /// Pack capacity already used, A·h.
    pub capacity_used_ah: Real,
    /// Ambient temperature, K (the cells' too, unless their state carries their own).
    pub temperature_k: Real,
    /// The cells' dynamic state (filtered current, RC voltages, temperature):
    /// [`DynamicState::rest`] for a rested pack or a static cell model.
    pub cell_state: DynamicState<Real>,
}

/// Ratings the operating point exceeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct RatingFlags {
    /// The motor's current is above its rating.
    pub motor_current: bool,
    /// The ESC's current is above its rating.
    pub esc_current: bool,
    /// The wires carry more than their ampacity.
    pub wire_ampacity: bool,
    /// The cells are discharged above their C-rate.
    pub cell_c_rate: bool,
}

impl RatingFlags {
    /// Whether any rating is exceeded.
    pub fn any(&self) -> bool {
        self.motor_current || self.esc_current || self.wire_ampacity || self.cell_c_rate
    }
}

/// Every stage of the circuit at one operating point. Currents, voltages, speeds and
/// torques of the drive components are per drive; thrust, powers and losses are totals.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CircuitState {
    /// Current out of the pack, A.
    pub pack_current_a: Real,
    /// Pack terminal voltage, V.
    pub pack_voltage_v: Real,
    /// Current through each cell, A.
    pub cell_current_a: Real,
    /// Each cell's terminal voltage, V.
    pub cell_voltage_v: Real,
    /// Avionics and payload current straight from the pack, A.
    pub secondary_current_a: Real,
    /// Each ESC's input current, A.
    pub esc_current_a: Real,
    /// ESC voltage after the wire and ESC resistances (33), V.
    pub esc_voltage_v: Real,
    /// Each ESC's efficiency, 0..1.
    pub esc_efficiency: Real,
    /// `Vm/VESC` (32).
    pub throttle: Real,
    /// Each motor's current, A.
    pub motor_current_a: Real,
    /// Each motor's voltage, V.
    pub motor_voltage_v: Real,
    /// Each motor's efficiency, 0..1.
    pub motor_efficiency: Real,
    /// Motor speed, rad/s.
    pub motor_speed_rad_s: Real,
    /// Motor speed, RPM.
    pub motor_rpm: Real,
    /// Motor shaft torque, N·m.
    pub motor_torque_nm: Real,
    /// Propeller speed, RPM.
    pub prop_rpm: Real,
    /// Propeller speed, rad/s.
    pub prop_speed_rad_s: Real,
    /// Propeller torque, N·m.
    pub prop_torque_nm: Real,
    /// Propeller efficiency, thrust power over shaft power.
    pub prop_efficiency: Real,
    /// Advance ratio J = V/(nD).
    pub advance_ratio: Real,
    /// Total thrust of all drives, N.
    pub thrust_n: Real,
    /// Thrust of one drive, N.
    pub thrust_per_drive_n: Real,
    /// Propeller shaft power, all drives, W.
    pub shaft_power_w: Real,
    /// Power leaving the pack terminals (drives and secondary load), W.
    pub electrical_power_w: Real,
    /// Losses, all drives, W: the pack's voltage sag × current, wires, ESCs (resistance
    /// and switching), motors, gearboxes.
    pub battery_loss_w: Real,
    /// Wire losses, all drives, W.
    pub wire_loss_w: Real,
    /// ESC losses, all drives, W.
    pub esc_loss_w: Real,
    /// Motor losses, all drives, W.
    pub motor_loss_w: Real,
    /// Gearbox losses, all drives, W.
    pub gearbox_loss_w: Real,
    /// Which ratings the operating point exceeds.
    pub exceeded: RatingFlags,
    /// Battery-model evaluations the solve took.
    pub evaluations: u32,
}

/// The motor's operation and the ESC current found for it, before the rest of the state.
#[derive(Debug, Clone, Copy)]
struct Electrics {
    motor_speed_rad_s: Real,
    motor_torque_nm: Real,
    motor: MotorState,
    esc_current_a: Real,
    trial: Trial,
    evaluations: u32,
}

/// The circuit at a trial ESC current.
#[derive(Debug, Clone, Copy)]
struct Trial {
    pack_current_a: Real,
    pack_voltage_v: Real,
    wire_ohm: Real,
    esc_voltage_v: Real,
    throttle: Real,
    esc_efficiency: Real,
    /// `VESC·x·η − Pel`, W.
    residual_w: Real,
}

/// Geometric widening of the current bracket, and how often.
const WIDEN: Real = 1.25;
const MAX_WIDEN: u32 = 80;
const MAX_ITER: u32 = 80;
/// Throttle slack for rounding at full throttle.
const THROTTLE_SLACK: Real = 1e-4;

impl<const NJ: usize, const NR: usize> PowertrainOf<NJ, NR> {
    /// `drives` identical chains of `drive` on `pack`, with `secondary_current_a` (A)
    /// drawn straight from the pack; every part checked against its range.
    pub fn new(
        pack: Pack,
        drive: DriveOf<NJ, NR>,
        drives: u8,
        secondary_current_a: Real,
    ) -> Result<Self, PropulsionError> {
        let p = Self {
            pack,
            drive,
            drives,
            secondary_current_a,
        };
        p.check()?;
        Ok(p)
    }

    /// Storage to read into; not a powertrain until [`Powertrain::read_into`] succeeds.
    pub(crate) const fn empty() -> Self {
        Self {
            pack: Pack::EMPTY,
            drive: DriveOf {
                wire: Wire {
                    length_m: 0.0,
                    diameter_m: 0.0,
                    resistivity_ohm_m: 0.0,
                    temperature_coefficient_per_k: 0.0,
                    heating_k_per_a2: 0.0,
                    reference_temperature_k: 0.0,
                    density_kg_m3: 0.0,
                    ampacity_a: 0.0,
                },
                esc: Esc {
                    efficiency: EscEfficiency::Constant(0.0),
                    resistance_ohm: 0.0,
                    max_current_a: 0.0,
                },
                motor: Motor {
                    kv_rad_s_per_v: 0.0,
                    resistance_ohm: 0.0,
                    resistance_r2_ohm_per_a2: 0.0,
                    no_load_current_a: 0.0,
                    no_load_i1_a_s_per_rad: 0.0,
                    no_load_i2_a_s2_per_rad2: 0.0,
                    max_current_a: 0.0,
                },
                gearbox: Gearbox::DIRECT,
                propeller: PropellerMapOf::empty(),
            },
            drives: 0,
            secondary_current_a: 0.0,
        }
    }

    /// Reads the powertrain from a bundle payload into this storage (the propeller map
    /// into the map already here), then checks it. The layout is [`VehicleSpec`]'s from
    /// the cell on.
    ///
    /// [`VehicleSpec`]: crate::vehicle::VehicleSpec
    pub(crate) fn read_into(&mut self, r: &mut Reader<'_>) -> Result<(), LoadError> {
        let cell = Cell::new(CellParams::read(r)?)?;
        let (series, parallel) = (r.u16()?, r.u16()?);
        let dynamics = Dynamics::read(r)?;
        self.pack.rebuild(cell, series, parallel, dynamics)?;
        let d = &mut self.drive;
        d.wire = Wire::read(r)?;
        d.esc = Esc::read(r)?;
        d.motor = Motor::read(r)?;
        d.gearbox = Gearbox::read(r)?;
        d.propeller.read_into(r)?;
        self.drives = r.u8()?;
        self.secondary_current_a = r.real()?;
        Ok(self.check()?)
    }

    /// Every part checked here, whatever its maker did: a powertrain is the only way the
    /// wire, ESC, motor and gearbox reach the models.
    fn check(&self) -> Result<(), PropulsionError> {
        super::check("drives", Real::from(self.drives), 1.0, 16.0)?;
        super::check("secondary_current_a", self.secondary_current_a, 0.0, 1000.0)?;
        let d = &self.drive;
        d.wire.validated()?;
        d.esc.validated()?;
        d.motor.validated()?;
        Gearbox::new(d.gearbox.ratio, d.gearbox.efficiency)?;
        Ok(())
    }

    /// The battery pack.
    pub fn pack(&self) -> &Pack {
        &self.pack
    }

    /// One drive (wire, ESC, motor, gearbox, propeller); there are [`Powertrain::drives`].
    pub fn drive(&self) -> &DriveOf<NJ, NR> {
        &self.drive
    }

    /// Identical drives in parallel on the pack.
    pub fn drives(&self) -> u8 {
        self.drives
    }

    /// Secondary current drawn straight from the pack, A.
    pub fn secondary_current_a(&self) -> Real {
        self.secondary_current_a
    }

    fn trial(
        &self,
        x: Real,
        pel: Real,
        motor_voltage_v: Real,
        c: &Conditions,
        battery: &PackAt<'_>,
    ) -> Result<Trial, PropulsionError> {
        let d = &self.drive;
        let pack_current_a = self.secondary_current_a + Real::from(self.drives) * x;
        let pack_voltage_v = battery.voltage_v(pack_current_a)?;
        let wire_ohm = d.wire.resistance_ohm(x, c.temperature_k);
        let esc_voltage_v = pack_voltage_v - x * (wire_ohm + d.esc.resistance_ohm);
        if esc_voltage_v <= 0.0 {
            return Err(PropulsionError::PowerUnavailable {
                required_w: pel * Real::from(self.drives),
            });
        }
        let throttle = motor_voltage_v / esc_voltage_v;
        let esc_efficiency = d.esc.efficiency_at(throttle, esc_voltage_v, x)?;
        Ok(Trial {
            pack_current_a,
            pack_voltage_v,
            wire_ohm,
            esc_voltage_v,
            throttle,
            esc_efficiency,
            residual_w: esc_voltage_v * x * esc_efficiency - pel,
        })
    }

    /// The circuit for a total thrust (N) without the throttle and cutoff checks.
    fn solve_thrust_unchecked(
        &self,
        thrust_n: Real,
        c: &Conditions,
    ) -> Result<CircuitState, PropulsionError> {
        let n = Real::from(self.drives);
        let per_drive = thrust_n / n;
        let prop =
            self.drive
                .propeller
                .speed_for_thrust(c.airspeed_m_s, per_drive, c.density_kg_m3)?;
        self.solve_at(prop, c)
    }

    fn solve_at(
        &self,
        prop: PropellerPoint,
        c: &Conditions,
    ) -> Result<CircuitState, PropulsionError> {
        self.solve_held(prop, c, &self.held_battery(c))
    }

    /// The battery at the conditions' state, fixed over a search: only the current changes.
    fn held_battery<'a>(&'a self, c: &'a Conditions) -> PackAt<'a> {
        self.pack
            .at_state(c.capacity_used_ah, c.temperature_k, &c.cell_state)
    }

    fn solve_held(
        &self,
        prop: PropellerPoint,
        c: &Conditions,
        battery: &PackAt<'_>,
    ) -> Result<CircuitState, PropulsionError> {
        let e = self.electrics(&prop, c, battery)?;
        self.state(prop, e, c)
    }

    /// The motor's operation and the ESC current that feeds it (the current search).
    fn electrics(
        &self,
        prop: &PropellerPoint,
        c: &Conditions,
        battery: &PackAt<'_>,
    ) -> Result<Electrics, PropulsionError> {
        let n = Real::from(self.drives);
        let d = &self.drive;
        let (wm, qm) = d.gearbox.motor_side(prop.speed_rad_s, prop.torque_nm);
        let m = d.motor.operate(wm, qm)?;
        let pel = m.electrical_power_w;
        let required_w = pel * n;
        let unavailable = |e: PropulsionError| match e {
            PropulsionError::Battery(
                BatteryError::Exhausted { .. } | BatteryError::NoCapacity { .. },
            ) => PropulsionError::PowerUnavailable { required_w },
            other => other,
        };
        let mut evaluations = 0u32;
        let mut eval = |x: Real| {
            evaluations += 1;
            self.trial(x, pel, m.voltage_v, c, battery)
                .map_err(unavailable)
        };
        let x = if pel <= 0.0 {
            0.0
        } else {
            // Step 1 of the thesis: x0 = Pel / Vpack(Isec).
            let v_idle = battery.voltage_v(self.secondary_current_a)?;
            let mut hi = (pel / v_idle).max(1e-6);
            let mut lo = 0.0;
            let mut g_prev = -pel;
            let mut found = false;
            for _ in 0..MAX_WIDEN {
                let g = eval(hi)?.residual_w;
                if g >= 0.0 {
                    found = true;
                    break;
                }
                if g < g_prev {
                    // Past the pack's maximum power without reaching Pel.
                    return Err(PropulsionError::PowerUnavailable { required_w });
                }
                g_prev = g;
                lo = hi;
                hi *= WIDEN;
            }
            if !found {
                return Err(PropulsionError::PowerUnavailable { required_w });
            }
            find_root::<Real, PropulsionError, _>(
                |x| Ok(eval(x)?.residual_w),
                lo,
                hi,
                hi * 1e-6,
                MAX_ITER,
            )?
        };
        let t = self
            .trial(x, pel, m.voltage_v, c, battery)
            .map_err(unavailable)?;
        evaluations += 1;
        Ok(Electrics {
            motor_speed_rad_s: wm,
            motor_torque_nm: qm,
            motor: m,
            esc_current_a: x,
            trial: t,
            evaluations,
        })
    }

    /// Every stage's state from the propeller point and the electrics that drive it.
    fn state(
        &self,
        prop: PropellerPoint,
        e: Electrics,
        c: &Conditions,
    ) -> Result<CircuitState, PropulsionError> {
        let n = Real::from(self.drives);
        let d = &self.drive;
        let Electrics {
            motor_speed_rad_s: wm,
            motor_torque_nm: qm,
            motor: m,
            esc_current_a: x,
            trial: t,
            evaluations,
        } = e;
        let pel = m.electrical_power_w;
        let ns = Real::from(self.pack.series());
        let cell_current_a = self.pack.cell_current_a(t.pack_current_a);
        let cell = self.pack.cell();
        // The open-circuit voltage at the cells' temperature: the battery's losses are
        // its sag and its overpotential alike.
        let t_cell = self.pack.cell_temperature_k(&c.cell_state, c.temperature_k);
        let v_rest = self.pack.voltage_v(c.capacity_used_ah, 0.0, t_cell)?;
        let (wp, qp) = (prop.speed_rad_s, prop.torque_nm);
        let motor_shaft = m.shaft_power_w;
        Ok(CircuitState {
            pack_current_a: t.pack_current_a,
            pack_voltage_v: t.pack_voltage_v,
            cell_current_a,
            cell_voltage_v: t.pack_voltage_v / ns,
            secondary_current_a: self.secondary_current_a,
            esc_current_a: x,
            esc_voltage_v: t.esc_voltage_v,
            esc_efficiency: t.esc_efficiency,
            throttle: t.throttle,
            motor_current_a: m.current_a,
            motor_voltage_v: m.voltage_v,
            motor_efficiency: m.efficiency,
            motor_speed_rad_s: wm,
            motor_rpm: rad_s_to_rpm(wm),
            motor_torque_nm: qm,
            prop_rpm: prop.rpm,
            prop_speed_rad_s: wp,
            prop_torque_nm: qp,
            prop_efficiency: prop.efficiency,
            advance_ratio: prop.advance_ratio,
            thrust_n: prop.thrust_n * n,
            thrust_per_drive_n: prop.thrust_n,
            shaft_power_w: wp * qp * n,
            electrical_power_w: t.pack_voltage_v * t.pack_current_a,
            battery_loss_w: (v_rest - t.pack_voltage_v) * t.pack_current_a,
            wire_loss_w: n * x * x * t.wire_ohm,
            esc_loss_w: n
                * (x * x * d.esc.resistance_ohm + t.esc_voltage_v * x * (1.0 - t.esc_efficiency)),
            motor_loss_w: n * (pel - motor_shaft),
            gearbox_loss_w: n * (motor_shaft - wp * qp),
            exceeded: RatingFlags {
                motor_current: m.current_a > d.motor.max_current_a,
                esc_current: x > d.esc.max_current_a,
                wire_ampacity: x > d.wire.ampacity_a,
                cell_c_rate: cell_current_a > cell.max_current_a(),
            },
            evaluations,
        })
    }

    fn checked(&self, s: CircuitState) -> Result<CircuitState, PropulsionError> {
        let cutoff_v = self.pack.cutoff_v();
        if s.cell_voltage_v < cutoff_v {
            return Err(PropulsionError::BelowCutoff {
                cell_voltage_v: s.cell_voltage_v,
                cutoff_v,
            });
        }
        if s.throttle > 1.0 + THROTTLE_SLACK {
            return Err(PropulsionError::ThrottleAboveOne {
                throttle: s.throttle,
            });
        }
        Ok(s)
    }

    /// The circuit state that gives a total thrust (N) at the conditions.
    ///
    /// ```
    /// use tailless_core::battery::DynamicState;
    /// use tailless_core::propulsion::Conditions;
    /// use tailless_core::vehicle::Vehicle;
    /// # if core::mem::size_of::<tailless_core::Real>() != 4 { return Ok(()); } // the bundle is f32's
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../tables/itu-tailless/bundle.bin");
    /// let bytes = std::fs::read(path).map_err(|_| "no bundle")?;
    /// let vehicle = Box::new(Vehicle::from_bundle(&bytes).map_err(|_| "bad bundle")?);
    /// let at = Conditions {
    ///     airspeed_m_s: 19.81,   // 65 ft/s
    ///     density_kg_m3: 1.1901, // 1000 ft, standard day
    ///     capacity_used_ah: 2.0,
    ///     temperature_k: 286.17,
    ///     cell_state: DynamicState::rest(),
    /// };
    /// let s = vehicle.powertrain().solve_thrust(6.5, &at).map_err(|_| "no solution")?;
    /// assert!((s.thrust_n - 6.5).abs() < 1e-3);
    /// // Every watt from the pack is the shaft's, a part's loss or the secondary load's.
    /// let out = s.shaft_power_w + s.wire_loss_w + s.esc_loss_w + s.motor_loss_w
    ///     + s.gearbox_loss_w + s.secondary_current_a * s.pack_voltage_v;
    /// assert!((s.electrical_power_w - out).abs() < 1e-3 * s.electrical_power_w);
    /// // The propeller turns shaft power into 6.5 N × 19.81 m/s = 128.8 W of thrust power.
    /// assert!((s.prop_efficiency * s.shaft_power_w - 6.5 * 19.81).abs() < 0.5);
    /// # Ok::<(), &str>(())
    /// ```
    pub fn solve_thrust(
        &self,
        thrust_n: Real,
        c: &Conditions,
    ) -> Result<CircuitState, PropulsionError> {
        self.checked(self.solve_thrust_unchecked(thrust_n, c)?)
    }

    /// The throttle (32) at a propeller speed (RPM), for the throttle search: throttles
    /// above one and an exhausted pack read as "more than any target" (2).
    /// Only the current search is needed for the throttle; the battery's state is held
    /// for the whole throttle search.
    fn throttle_at(
        &self,
        rpm: Real,
        c: &Conditions,
        battery: &PackAt<'_>,
    ) -> Result<Real, PropulsionError> {
        let prop = self
            .drive
            .propeller
            .point(c.airspeed_m_s, rpm, c.density_kg_m3)?;
        let ns = Real::from(self.pack.series());
        match self.electrics(&prop, c, battery) {
            Ok(e) if e.trial.pack_voltage_v / ns < self.pack.cutoff_v() => Ok(2.0),
            Ok(e) => Ok(e.trial.throttle),
            Err(PropulsionError::PowerUnavailable { .. }) => Ok(2.0),
            Err(e) => Err(e),
        }
    }

    /// The circuit state at a throttle in [0, 1]. The throttle rises with propeller speed
    /// (more motor voltage, more current, less ESC voltage), so the root is bracketed on
    /// speed between the lowest the map covers with non-negative thrust and its highest.
    pub fn solve_throttle(
        &self,
        throttle: Real,
        c: &Conditions,
    ) -> Result<CircuitState, PropulsionError> {
        if !(0.0..=1.0).contains(&throttle) {
            return Err(PropulsionError::ThrottleOutOfRange { throttle });
        }
        let map = &self.drive.propeller;
        let mut rpm_lo = map.lowest_rpm_at(c.airspeed_m_s)?;
        let (_, rpm_hi) = map.rpm_range();
        if map.point(c.airspeed_m_s, rpm_lo, c.density_kg_m3)?.thrust_n < 0.0 {
            // Windmilling at the map's lowest speed: start where the thrust is zero.
            rpm_lo = map
                .speed_for_thrust(c.airspeed_m_s, 0.0, c.density_kg_m3)?
                .rpm;
        }
        let battery = self.held_battery(c);
        let d_lo = self.throttle_at(rpm_lo, c, &battery)?;
        let d_hi = self.throttle_at(rpm_hi, c, &battery)?;
        if d_lo > throttle || d_hi < throttle {
            return Err(PropulsionError::ThrottleOffMap {
                throttle,
                min: d_lo,
                max: d_hi.min(1.0),
            });
        }
        let rpm = find_root::<Real, PropulsionError, _>(
            |r| Ok(self.throttle_at(r, c, &battery)? - throttle),
            rpm_lo,
            rpm_hi,
            (rpm_hi - rpm_lo) * 2e-5,
            MAX_ITER,
        )?;
        let prop = map.point(c.airspeed_m_s, rpm, c.density_kg_m3)?;
        self.checked(self.solve_held(prop, c, &battery)?)
    }

    /// The circuit for a propeller operating point already known (e.g. a whole loiter at
    /// one thrust and airspeed: only the battery changes from step to step).
    pub fn solve_propeller_point(
        &self,
        prop: PropellerPoint,
        c: &Conditions,
    ) -> Result<CircuitState, PropulsionError> {
        self.checked(self.solve_at(prop, c)?)
    }

    /// Full throttle at zero airspeed: the static bench test.
    pub fn static_full_throttle(&self, c: &Conditions) -> Result<CircuitState, PropulsionError> {
        self.solve_throttle(
            1.0,
            &Conditions {
                airspeed_m_s: 0.0,
                ..*c
            },
        )
    }
}
