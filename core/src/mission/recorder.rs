use crate::Real;
use crate::propulsion::CircuitState;

/// One integration step as the recorder sees it: the state at the step's end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    pub segment: usize,
    pub time_s: Real,
    pub altitude_m: Real,
    pub airspeed_m_s: Real,
    pub air_distance_m: Real,
    pub ground_distance_m: Real,
    /// Pack capacity used, A·h.
    pub capacity_used_ah: Real,
    /// Pack energy used, W·h.
    pub energy_wh: Real,
    pub gamma_rad: Real,
    pub cl: Real,
    pub cd: Real,
    pub pack_current_a: Real,
    pub cell_voltage_v: Real,
    pub throttle: Real,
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
