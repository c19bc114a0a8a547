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
use tailless_core::propulsion::{Conditions, Drive, EscEfficiency, Motor, Powertrain, Wire};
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

/// The ESC as a step shows it through a known motor: the motor's terminal voltage and
/// current from the measured speed and torque (the motor's own equations, MODELS §3), so
/// the ESC's duty `Vm/VESC` (VESC the bus voltage less the ESC's resistance drop, as the
/// circuit takes it) and efficiency `Vm·Im/(Vbus·Ibus)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EscSeen {
    pub throttle: f64,
    pub duty: f64,
    pub efficiency: f64,
}

pub fn esc_seen(motor: &Motor, esc_resistance_ohm: f64, log: &BenchLog) -> Vec<EscSeen> {
    log.rows
        .iter()
        .filter_map(|r| {
            let q = r.torque_nm?;
            let w = r.rpm * std::f64::consts::PI / 30.0;
            let m = motor.operate(w as Real, q.max(0.0) as Real).ok()?;
            let (vm, im) = (Scalar::to_f64(m.voltage_v), Scalar::to_f64(m.current_a));
            let v_esc = r.voltage_v - r.current_a * esc_resistance_ohm;
            let p_in = r.voltage_v * r.current_a;
            (v_esc > 0.0 && p_in > 0.0).then(|| EscSeen {
                throttle: r.throttle,
                duty: vm / v_esc,
                efficiency: vm * im / p_in,
            })
        })
        .collect()
}

/// The end points that make `duty = (pulse − low)/(high − low)` the least-squares line
/// through the steps' duties (those between 5 and 95 %: where the ESC neither idles nor
/// saturates), and the rms misfit in duty.
pub fn fit_endpoints(seen: &[EscSeen]) -> Result<(EscEndpoints, f64)> {
    let pts: Vec<(f64, f64)> = seen
        .iter()
        .filter(|s| s.duty > 0.05 && s.duty < 0.95)
        .map(|s| (s.throttle, s.duty))
        .collect();
    if pts.len() < 3 {
        bail!(
            "the ESC's end points need 3 or more steps between 5 and 95 % duty, got {}",
            pts.len()
        );
    }
    let (slope, intercept, _) = tailless_lsq::line(&pts, 1e-9)
        .ok_or_else(|| anyhow!("the ESC's end points need steps at different throttles"))?;
    if slope <= 0.0 {
        bail!("the duty falls as the throttle rises ({slope:.2e} per µs): not an ESC's law");
    }
    let low_us = -intercept / slope;
    let high_us = low_us + 1.0 / slope;
    let rms = (pts
        .iter()
        .map(|(t, d)| (slope * t + intercept - d).powi(2))
        .sum::<f64>()
        / pts.len() as f64)
        .sqrt();
    Ok((EscEndpoints { low_us, high_us }, rms))
}

/// Gong et al.'s ESC efficiency (MODELS (20)) `η = δ·(a1·E + a0) + b·I + c1·E + c0`
/// fitted by least squares to the steps' efficiency as the motor shows it, `δ` the duty
/// and `I` the ESC's input current. A run at one supply voltage cannot tell the voltage
/// terms from the constant ones, so `a1` and `c1` are fitted only when the bus voltage
/// spans 20 % or more, else held at 0. Returns the law and its rms misfit.
pub fn fit_esc_efficiency(seen: &[EscSeen], log: &BenchLog) -> Result<(EscEfficiency, f64)> {
    let rows: Vec<(f64, f64, f64, f64)> = seen
        .iter()
        .filter(|s| s.duty > 0.05 && s.efficiency > 0.0 && s.efficiency < 1.0)
        .filter_map(|s| {
            let r = log.rows.iter().find(|r| r.throttle == s.throttle)?;
            Some((s.duty.min(1.0), r.voltage_v, r.current_a, s.efficiency))
        })
        .collect();
    let (vmin, vmax) = rows.iter().fold((f64::INFINITY, 0.0f64), |(a, b), r| {
        (a.min(r.1), b.max(r.1))
    });
    let with_voltage = vmax > 1.2 * vmin;
    let basis = |d: f64, e: f64, i: f64| -> Vec<f64> {
        if with_voltage {
            vec![d * e, d, i, e, 1.0]
        } else {
            vec![d, i, 1.0]
        }
    };
    let n = if with_voltage { 5 } else { 3 };
    if rows.len() < n + 1 {
        bail!(
            "the ESC efficiency fit needs {} or more steps above 5 % duty, got {}",
            n + 1,
            rows.len()
        );
    }
    let a = nalgebra::DMatrix::from_fn(rows.len(), n, |k, j| {
        let (d, e, i, _) = rows[k];
        basis(d, e, i)[j]
    });
    let y = nalgebra::DVector::from_iterator(rows.len(), rows.iter().map(|r| r.3));
    let c = tailless_lsq::linear(&a, &y).map_err(|e| anyhow!("the ESC efficiency fit: {e}"))?;
    let rms = ((&a * &c - &y).norm_squared() / rows.len() as f64).sqrt();
    let r = |v: f64| v as Real;
    let law = if with_voltage {
        EscEfficiency::Throttle {
            a1_per_v: r(c[0]),
            a0: r(c[1]),
            b_per_a: r(c[2]),
            c1_per_v: r(c[3]),
            c0: r(c[4]),
        }
    } else {
        EscEfficiency::Throttle {
            a1_per_v: 0.0,
            a0: r(c[0]),
            b_per_a: r(c[1]),
            c1_per_v: 0.0,
            c0: r(c[2]),
        }
    };
    Ok((law, rms))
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

    /// Steps made from a known ESC (end points 1070/1990 µs, η = 0.5·δ − 0.005·I + 0.6)
    /// through a first-order motor are fitted back to it.
    #[test]
    fn the_esc_is_recovered_from_steps_made_with_it() {
        let motor = Motor::first_order(490.0, 0.021, 1.1, 44.0).unwrap();
        let ends = EscEndpoints {
            low_us: 1070.0,
            high_us: 1990.0,
        };
        let mut rows = vec![];
        for k in 0..12 {
            let pulse = 1150.0 + 60.0 * k as f64;
            let d = duty(pulse, ThrottleUnit::Microseconds, ends);
            let v = 24.5;
            // A propeller's torque rising with speed squared, solved by fixed point.
            let mut w: f64 = 100.0;
            let mut st = motor.operate(w as Real, 0.0).unwrap();
            for _ in 0..200 {
                let q = 1.2e-6 * w * w;
                st = motor.operate(w as Real, q as Real).unwrap();
                let vm = Scalar::to_f64(st.voltage_v);
                w += 0.5 * (d * v - vm) * 490.0 * std::f64::consts::PI / 30.0;
            }
            let (vm, im) = (Scalar::to_f64(st.voltage_v), Scalar::to_f64(st.current_a));
            // η = 0.5·δ − 0.005·I + 0.6 with I = Vm·Im/(V·η): the quadratic's root.
            let (b, p) = (0.5 * d + 0.6, vm * im / v);
            let eta = 0.5 * (b + (b * b - 0.02 * p).sqrt());
            let i_bus = p / eta;
            rows.push(tailless_formats::bench::BenchRow {
                time_s: None,
                throttle: pulse,
                rpm: w * 30.0 / std::f64::consts::PI,
                thrust_n: 1.0,
                torque_nm: Some(Scalar::to_f64(st.torque_nm)),
                voltage_v: v,
                current_a: i_bus,
                airspeed_m_s: None,
            });
        }
        let log = BenchLog {
            path: "synthetic".into(),
            format: "plain",
            throttle_unit: ThrottleUnit::Microseconds,
            rows,
            counts: Default::default(),
        };
        let seen = esc_seen(&motor, 0.0, &log);
        let (e, rms) = fit_endpoints(&seen).unwrap();
        assert!(
            (e.low_us - 1070.0).abs() < 1.0 && (e.high_us - 1990.0).abs() < 1.0,
            "{e:?}"
        );
        assert!(rms < 1e-3);
        let (law, rms) = fit_esc_efficiency(&seen, &log).unwrap();
        let EscEfficiency::Throttle {
            a0, b_per_a, c0, ..
        } = law
        else {
            panic!("{law:?}")
        };
        let (a0, b, c0) = (
            Scalar::to_f64(a0),
            Scalar::to_f64(b_per_a),
            Scalar::to_f64(c0),
        );
        assert!(
            (a0 - 0.5).abs() < 1e-3 && (b + 0.005).abs() < 1e-4,
            "{law:?}"
        );
        assert!((c0 - 0.6).abs() < 1e-3 && rms < 1e-4, "{law:?} {rms}");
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
