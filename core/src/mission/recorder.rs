use crate::Real;
use crate::battery::DynamicState;
use crate::propulsion::CircuitState;

/// One integration step as the recorder sees it: the state at the step's end.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Step {
    pub segment: usize,
    /// Mission time, s (running sums are f64 whatever `Real` is).
    pub time_s: f64,
    pub altitude_m: Real,
    pub airspeed_m_s: Real,
    /// Air distance from the mission's start, m.
    pub air_distance_m: f64,
    /// Ground distance from the mission's start, m.
    pub ground_distance_m: f64,
    /// Pack capacity used, A·h.
    pub capacity_used_ah: f64,
    /// Pack energy used, W·h.
    pub energy_wh: f64,
    pub gamma_rad: Real,
    pub cl: Real,
    pub cd: Real,
    pub pack_current_a: Real,
    pub cell_voltage_v: Real,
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
    fn record(&mut self, step: &Step);
}

/// A recorder that keeps nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NullRecorder;

impl Recorder for NullRecorder {
    fn record(&mut self, _: &Step) {}
}
