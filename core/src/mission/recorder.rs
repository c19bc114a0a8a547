use crate::Real;
use crate::battery::DynamicState;
use crate::propulsion::CircuitState;

/// One integration step as the recorder sees it: the state at the step's end.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Step {
    /// The segment's index, from 0.
    pub segment: usize,
    /// Mission time, s (running sums are f64 whatever `Real` is).
    pub time_s: f64,
    /// Altitude, m.
    pub altitude_m: Real,
    /// True airspeed, m/s.
    pub airspeed_m_s: Real,
    /// Air distance from the mission's start, m.
    pub air_distance_m: f64,
    /// Ground distance from the mission's start, m.
    pub ground_distance_m: f64,
    /// Pack capacity used, A·h.
    pub capacity_used_ah: f64,
    /// Pack energy used, W·h.
    pub energy_wh: f64,
    /// Flight-path angle, rad (positive climbing).
    pub gamma_rad: Real,
    /// Lift coefficient.
    pub cl: Real,
    /// Drag coefficient.
    pub cd: Real,
    /// Pack current, A.
    pub pack_current_a: Real,
    /// Cell terminal voltage, V.
    pub cell_voltage_v: Real,
    /// Throttle, 0..1 (0 when the drive is off).
    pub throttle: Real,
    /// The cells' dynamic state (filtered current or hysteresis, RC voltages, temperature;
    /// at rest for a static cell model).
    pub cell_state: DynamicState<Real>,
    /// The full circuit, when the drive was running.
    pub circuit: Option<CircuitState>,
}

/// Receives every step: the host keeps them all, firmware keeps nothing (the summary
/// is returned either way).
pub trait Recorder {
    /// Takes one step, in order.
    fn record(&mut self, step: &Step);
}

/// A recorder that keeps nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NullRecorder;

impl Recorder for NullRecorder {
    fn record(&mut self, _: &Step) {}
}
