//! A drive checked against a thrust stand: each bench step's throttle and bus voltage
//! into the drive model, its RPM, thrust, torque, current and power out, beside what the
//! stand measured.
//!
//! A stand runs on a power supply, not a pack: the source is an ideal "cell" (no
//! polarization, no capacity effect, `E0` the supply's voltage over a series count that
//! keeps it in a cell's range), either at each row's measured bus voltage (so the check
//! tests ESC, motor and propeller alone) or at a set voltage behind a set resistance (a
//! supply and its leads). The stand measures at the ESC's input: the drive's wire is left
//! out.

use anyhow::{Result, anyhow, bail};
use serde::Serialize;
use tailless_core::Real;
use tailless_core::battery::DynamicState;
use tailless_core::battery::{Cell, CellParams, Pack};
use tailless_core::math::Scalar;
use tailless_core::propulsion::{Conditions, Drive, Powertrain, Wire};
use tailless_formats::bench::{BenchLog, ThrottleUnit};

/// Where the stand's power comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BenchSource {
    /// Each row's measured bus voltage, stiff.
    Measured,
    /// A supply at `voltage_v` behind `resistance_ohm`.
    Supply { voltage_v: f64, resistance_ohm: f64 },
}

/// The ESC's throttle end points, µs: `duty = (pulse − low)/(high − low)`, clamped to 0..1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EscEndpoints {
    pub low_us: f64,
    pub high_us: f64,
}

impl Default for EscEndpoints {
    fn default() -> Self {
        Self {
            low_us: 1000.0,
            high_us: 2000.0,
        }
    }
}

/// The quantities a stand measures, SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quantities {
    pub rpm: f64,
    pub thrust_n: f64,
    pub torque_nm: Option<f64>,
    pub current_a: f64,
    pub power_w: f64,
}

/// One bench step and the model's answer (None, with the reason, where it has none).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckRow {
    /// The log's throttle (µs, or a fraction).
    pub throttle: f64,
    pub duty: f64,
    pub bus_voltage_v: f64,
    pub measured: Quantities,
    pub predicted: Option<Quantities>,
    pub skipped: Option<String>,
}

/// An ideal source of `voltage_v` behind `resistance_ohm`, as a pack the core solves.
pub fn ideal_pack(voltage_v: f64, resistance_ohm: f64) -> Result<Pack> {
    if !(voltage_v > 0.5 && voltage_v < 1000.0) {
        bail!("bench source voltage {voltage_v} V: 0.5..1000 V");
    }
    if !(0.0..10.0).contains(&resistance_ohm) {
        bail!("bench source resistance {resistance_ohm} Ω: 0..10 Ω");
    }
    let series = (voltage_v / 4.0).ceil().max(1.0);
    let e0 = voltage_v / series;
    let mut p = CellParams::basic(e0 as Real, (0.05 * e0) as Real, 1000.0, 0.0, 0.0, 0.0, 10.0);
    // The core wants some resistance; a micro-ohm is a stiff supply.
    p.r0_ohm = Some((resistance_ohm / series).max(1e-6) as Real);
    let cell = Cell::new(p).map_err(|e| anyhow!("bench source: {e}"))?;
    Pack::new(cell, series as u16, 1).map_err(|e| anyhow!("bench source: {e}"))
}

/// Duty 0..1 from a row's throttle.
pub fn duty(throttle: f64, unit: ThrottleUnit, ends: EscEndpoints) -> f64 {
    match unit {
        ThrottleUnit::Fraction => throttle,
        ThrottleUnit::Microseconds => (throttle - ends.low_us) / (ends.high_us - ends.low_us),
    }
    .clamp(0.0, 1.0)
}

/// Every running step of `log` through `drive` (its wire left out), static unless the
/// log has airspeeds, in air of `density_kg_m3` at `temperature_k`.
pub fn check(
    drive: &Drive,
    log: &BenchLog,
    source: BenchSource,
    ends: EscEndpoints,
    density_kg_m3: f64,
    temperature_k: f64,
) -> Result<Vec<CheckRow>> {
    if ends.high_us.partial_cmp(&ends.low_us) != Some(std::cmp::Ordering::Greater) {
        bail!(
            "ESC end points {} … {} µs: the high one must be above the low",
            ends.low_us,
            ends.high_us
        );
    }
    let no_wire = Wire {
        length_m: 1e-6,
        ..drive.wire
    };
    let drive = Drive {
        wire: no_wire,
        ..drive.clone()
    };
    let mut out = vec![];
    for r in &log.rows {
        let d = duty(r.throttle, log.throttle_unit, ends);
        let (v, ohm) = match source {
            BenchSource::Measured => (r.voltage_v, 0.0),
            BenchSource::Supply {
                voltage_v,
                resistance_ohm,
            } => (voltage_v, resistance_ohm),
        };
        let measured = Quantities {
            rpm: r.rpm,
            thrust_n: r.thrust_n,
            torque_nm: r.torque_nm,
            current_a: r.current_a,
            power_w: r.voltage_v * r.current_a,
        };
        let solved = ideal_pack(v, ohm)
            .and_then(|pack| {
                Powertrain::new(pack, drive.clone(), 1, 0.0).map_err(|e| anyhow!("{e}"))
            })
            .and_then(|p| {
                p.solve_throttle(
                    d as Real,
                    &Conditions {
                        airspeed_m_s: r.airspeed_m_s.unwrap_or(0.0) as Real,
                        density_kg_m3: density_kg_m3 as Real,
                        capacity_used_ah: 0.0,
                        temperature_k: temperature_k as Real,
                        cell_state: DynamicState::rest(),
                    },
                )
                .map_err(|e| anyhow!("{e}"))
            });
        let (predicted, skipped) = match solved {
            Ok(s) => (
                Some(Quantities {
                    rpm: Scalar::to_f64(s.prop_rpm),
                    thrust_n: Scalar::to_f64(s.thrust_n),
                    torque_nm: Some(Scalar::to_f64(s.prop_torque_nm)),
                    current_a: Scalar::to_f64(s.pack_current_a),
                    power_w: Scalar::to_f64(s.pack_voltage_v) * Scalar::to_f64(s.pack_current_a),
                }),
                None,
            ),
            Err(e) => (None, Some(e.to_string())),
        };
        out.push(CheckRow {
            throttle: r.throttle,
            duty: d,
            bus_voltage_v: r.voltage_v,
            measured,
            predicted,
            skipped,
        });
    }
    Ok(out)
}

/// Residuals of one quantity over the solved rows, per cent of the measured value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Residual {
    pub mean_abs_pct: f64,
    pub bias_pct: f64,
    pub worst_pct: f64,
    pub rows: usize,
}

/// Rows whose measured value is below `floor` are left out of the per cents (a
/// near-idle step's 0.03 kgf would dominate any mean).
pub fn residual(
    rows: &[CheckRow],
    get: impl Fn(&Quantities) -> Option<f64>,
    floor: f64,
) -> Option<Residual> {
    let errs: Vec<f64> = rows
        .iter()
        .filter_map(|r| {
            let m = get(&r.measured)?;
            let p = get(r.predicted.as_ref()?)?;
            (m.abs() >= floor).then(|| 100.0 * (p / m - 1.0))
        })
        .collect();
    if errs.is_empty() {
        return None;
    }
    let n = errs.len() as f64;
    Some(Residual {
        mean_abs_pct: errs.iter().map(|e| e.abs()).sum::<f64>() / n,
        bias_pct: errs.iter().sum::<f64>() / n,
        worst_pct: errs
            .iter()
            .copied()
            .fold(0.0, |a: f64, e| if e.abs() > a.abs() { e } else { a }),
        rows: errs.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use tailless_core::battery::DynamicState;

    #[test]
    fn the_bench_source_is_its_voltage_behind_its_resistance() {
        let p = ideal_pack(24.44, 0.05).unwrap();
        let v = |i: f64| {
            Scalar::to_f64(
                p.voltage_in_state_v(0.0, i as Real, 298.15, &DynamicState::rest())
                    .unwrap(),
            )
        };
        assert!((v(0.0) - 24.44).abs() < 1e-4, "{}", v(0.0));
        assert!(
            (v(20.0) - (24.44 - 20.0 * 0.05)).abs() < 2e-3,
            "{}",
            v(20.0)
        );
        assert!(ideal_pack(0.1, 0.0).is_err() && ideal_pack(24.0, -1.0).is_err());
    }

    #[test]
    fn duty_from_the_pulse_and_the_esc_end_points() {
        let e = EscEndpoints {
            low_us: 1080.0,
            high_us: 1950.0,
        };
        assert_eq!(duty(1080.0, ThrottleUnit::Microseconds, e), 0.0);
        assert!((duty(1515.0, ThrottleUnit::Microseconds, e) - 0.5).abs() < 1e-12);
        assert_eq!(duty(2000.0, ThrottleUnit::Microseconds, e), 1.0);
        assert_eq!(duty(0.4, ThrottleUnit::Fraction, e), 0.4);
    }
}
