use tailless_core::Real;
use tailless_core::battery::{Cell, CellParams, DynamicState, Dynamics, Pack, presets};
use tailless_core::estimator::{Estimator, EstimatorConfig, Measurement, flag};
use tailless_core::math::Scalar;

/// 4S3P of the generic 1 A·h cell, one 20 mΩ, 60 s RC branch a cell.
fn pack() -> Pack {
    let d = Dynamics {
        rc_ohm: [0.02, 0.0],
        rc_tau_s: [60.0, 0.0],
        ..Dynamics::default()
    };
    Pack::new(Cell::new(presets::generic_li_ion()).unwrap(), 4, 3)
        .unwrap()
        .with_dynamics(d)
        .unwrap()
}

const T: Real = 298.15;

/// A flight made by the model itself, every second: 4 A for a minute, 1 A for four, to
/// `to_ah` used; each sample's truth (charge used, A·h) beside what the sensors read, the
/// current with `offset_a` added and the voltage with ±`noise_v` of deterministic noise.
fn flight(to_ah: f64, offset_a: Real, noise_v: Real) -> Vec<(f64, Measurement)> {
    let p = pack();
    let mut state = DynamicState::rest();
    let (mut q, mut i_prev) = (0.0f64, 0.0 as Real);
    let mut seed: u32 = 12345;
    let mut out = vec![];
    for k in 0..100_000u32 {
        let i: Real = if k == 0 {
            0.0
        } else if (k / 60) % 5 == 0 {
            4.0
        } else {
            1.0
        };
        if k > 0 {
            let mean = 0.5 * (i + i_prev);
            p.advance(&mut state, q as Real, mean, T, 1.0);
            q += f64::from(mean) / 3600.0;
        }
        i_prev = i;
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let u = (seed >> 8) as Real / (1u32 << 24) as Real - 0.5;
        let v = p.voltage_in_state_v(q as Real, i, T, &state).unwrap() + 2.0 * noise_v * u;
        out.push((q, Measurement::new(f64::from(k), v, i + offset_a, T)));
        if q >= to_ah {
            break;
        }
    }
    out
}

#[test]
fn the_voltage_corrects_a_current_offset_that_counting_alone_carries() {
    // 0.15 A of offset over 1.5 h: counting alone is 0.23 A·h (7.5 % of the pack) off at
    // the end. Measured: the filter within 9 mA·h after its first 10 min, the offset
    // learned as 0.143 A.
    let log = flight(2.4, 0.15, 0.01);
    let mut est = Estimator::new(pack(), EstimatorConfig::default());
    let mut counted = 0.0f64;
    let mut worst: f64 = 0.0;
    for (k, (truth, m)) in log.iter().enumerate() {
        let e = *est.update(m);
        assert!(e.state_of_charge.is_finite() && e.remaining_ah.is_finite());
        // An offset the filter learns is not the model disagreeing with the pack.
        assert_eq!(e.flags & flag::MODEL_MISMATCH, 0, "at {} s", m.time_s);
        if k > 0 {
            counted += f64::from(m.pack_current_a) / 3600.0;
        }
        if k > 600 {
            worst = worst.max((e.charge_used_ah - truth).abs());
        }
    }
    let truth = log.last().unwrap().0;
    let e = est.estimate();
    // The energy left: the charge left at a cell voltage between the cutoff and full
    // (4S), and the time left that energy over the averaged power.
    let power = e.average_current_a * log.last().unwrap().1.pack_voltage_v;
    assert!(
        e.remaining_wh > e.remaining_ah * 4.0 * 2.75 && e.remaining_wh < e.remaining_ah * 4.0 * 4.2,
        "{} W·h for {} A·h",
        e.remaining_wh,
        e.remaining_ah
    );
    assert!((e.remaining_wh * 3600.0 / e.remaining_s - power).abs() < 0.1 * power);
    let counting_error = (counted - truth).abs();
    assert!(counting_error > 0.19, "{counting_error}");
    assert!(
        worst < 0.045,
        "worst {worst} A·h off after the first 10 min"
    );
    assert!(
        (e.charge_used_ah - truth).abs() < 0.5 * counting_error,
        "{} against {truth}",
        e.charge_used_ah
    );
}

#[test]
fn a_partly_discharged_pack_starts_from_its_voltage_at_rest() {
    // The flight's sample at 1.5 A·h used, at rest (the 1 A legs are not rest; a rest
    // sample made here): the filter's first estimate within 3 % of the pack.
    let p = pack();
    let v = p.voltage_v(1.5, 0.0, T).unwrap();
    let mut est = Estimator::new(p, EstimatorConfig::default());
    let e = *est.update(&Measurement::new(100.0, v, 0.0, T));
    assert!(
        (e.charge_used_ah - 1.5).abs() < 0.09,
        "{}",
        e.charge_used_ah
    );
    assert!(
        (e.state_of_charge - 0.5).abs() < 0.03,
        "{}",
        e.state_of_charge
    );
    assert!(e.state_of_charge_sigma > 0.0 && e.state_of_charge_sigma < 0.2);
}

#[test]
fn sensor_faults_are_flagged_and_never_make_a_nan() {
    let log = flight(1.0, 0.0, 0.005);
    let mut est = Estimator::new(pack(), EstimatorConfig::default());
    for (_, m) in &log[..1200] {
        est.update(m);
    }
    let before = *est.estimate();
    let mut m = log[1200].1;
    // A NaN voltage: ignored, flagged, the estimate as it was.
    m.pack_voltage_v = Real::NAN;
    let e = *est.update(&m);
    assert_eq!(e.flags, flag::NON_FINITE_INPUT);
    assert_eq!(e.charge_used_ah, before.charge_used_ah);
    // A 2 V spike on the 4S pack (0.5 V a cell, beyond the 5σ gate of the 60 mV the
    // filter allows the model): counted, the voltage rejected, the charge barely moved.
    let mut m = log[1200].1;
    m.pack_voltage_v += 2.0;
    let e = *est.update(&m);
    assert!(e.flags & flag::VOLTAGE_REJECTED != 0, "{:#x}", e.flags);
    assert!((e.charge_used_ah - log[1200].0).abs() < 0.02);
    // Time going backwards: ignored and flagged; the next sample counts from it.
    let mut m = log[1201].1;
    m.time_s -= 50.0;
    let e = *est.update(&m);
    assert_eq!(e.flags, flag::TIME_NOT_ADVANCING);
    // A jump of ten minutes: counted with the mean current, flagged.
    let mut m = log[1201].1;
    m.time_s += 600.0;
    let e = *est.update(&m);
    assert!(e.flags & flag::TIME_JUMP != 0);
    // Charging: counted down, the voltage not used, still finite.
    let mut m = log[1202].1;
    m.time_s += 601.0;
    m.pack_current_a = -3.0;
    let e = *est.update(&m);
    assert!(e.flags & flag::CHARGING != 0);
    for x in [
        e.state_of_charge,
        e.remaining_ah,
        e.charge_used_sigma_ah,
        e.resistance_scale,
    ] {
        assert!(x.is_finite(), "{e:?}");
    }
}

fn at(t: f64, v: Real, i: Real) -> Measurement {
    Measurement::new(t, v, i, T)
}

#[test]
fn ardupilot_counts_against_its_capacity() {
    use tailless_core::estimator::baseline::{ArduPilot, ArduPilotParams};
    // 2 A for 30 min out of 2 A·h: half left, 30 min at 2 A; a 0.2 A·h reserve takes 6 min.
    let mut a = ArduPilot::new(ArduPilotParams {
        capacity_ah: 2.0,
        reserve_ah: 0.2,
    });
    let mut out = a.update(&at(0.0, 16.0, 2.0));
    for k in 1..=1800 {
        out = a.update(&at(f64::from(k), 16.0, 2.0));
    }
    assert!((out.state_of_charge - 0.5).abs() < 1e-5, "{out:?}");
    assert!((out.remaining_ah - 0.8).abs() < 1e-5);
    assert!((out.remaining_s - 1440.0).abs() < 0.05, "{out:?}");
}

#[test]
fn px4_fuses_its_voltage_into_the_count_and_averages_from_15_amps() {
    use tailless_core::estimator::baseline::{Px4, Px4Params};
    let p = Px4Params {
        n_cells: 4,
        v_empty: 3.5,
        v_charged: 4.1,
        capacity_ah: 5.0,
        r_internal_ohm: 0.0,
    };
    // Full by its voltage; then at rest at 20 % by the voltage: the estimate follows at
    // w = 3·10⁻²·0.8 a sample once the 1 s filter has settled, to 0.2.
    let mut px4 = Px4::new(p);
    assert_eq!(px4.update(&at(0.0, 4.0 * 4.1, 0.0)).state_of_charge, 1.0);
    let v20 = 4.0 * (3.5 + 0.2 * 0.6);
    let mut out = px4.update(&at(1.0, v20, 0.0));
    for k in 2..=50 {
        out = px4.update(&at(f64::from(k), v20, 0.0));
    }
    // The average current after 50 s of none: 15 A·e⁻¹.
    let i_avg = 15.0 * Scalar::exp(-1.0 as Real);
    assert!(
        (out.remaining_s - out.remaining_ah * 3600.0 / i_avg).abs() < 0.01 * out.remaining_s,
        "{out:?}"
    );
    for k in 51..=2000 {
        out = px4.update(&at(f64::from(k), v20, 0.0));
    }
    assert!((out.state_of_charge - 0.2).abs() < 1e-3, "{out:?}");
    // Its online resistance: V = 4.0 − 0.05·I a cell, the current alternating.
    let mut px4 = Px4::new(Px4Params {
        r_internal_ohm: -1.0,
        ..p
    });
    for k in 0..200 {
        let i: Real = if k % 2 == 0 { 1.0 } else { 5.0 };
        px4.update(&at(f64::from(k), 4.0 * (4.0 - 0.05 * i), i));
    }
    assert!(
        (px4.resistance_ohm() - 0.05).abs() < 1e-3,
        "{}",
        px4.resistance_ohm()
    );
}

/// The vehicle's needs: the table holds level flight's own answer at each altitude (the
/// loiter at 1.3 × stall where the minimum-power speed is slower), linear between.
#[test]
fn flight_power_is_level_flight_at_the_two_speeds() {
    use super::performance::{sea_level, wing};
    use tailless_core::estimator::flight::{FlightPower, LOITER_STALL_MARGIN};
    use tailless_core::performance::{
        min_power_speed_m_s, min_thrust_speed_m_s, stall_speed_m_s, steady_level,
    };
    let v = wing();
    let p = FlightPower::of(&v, v.mass_kg()).unwrap();
    let mut f = sea_level(&v);
    f.capacity_used_ah = 0.5
        * v.powertrain().pack().cell().rated_capacity_ah()
        * Real::from(v.powertrain().pack().parallel());
    let loiter = min_power_speed_m_s(&v, &f)
        .unwrap()
        .max(LOITER_STALL_MARGIN * stall_speed_m_s(&v, &f).unwrap());
    let cruise = min_thrust_speed_m_s(&v, &f)
        .unwrap()
        .max(LOITER_STALL_MARGIN * stall_speed_m_s(&v, &f).unwrap());
    let n = p.at(0.0);
    assert_eq!(n.loiter_speed_m_s, loiter);
    assert_eq!(n.cruise_speed_m_s, cruise);
    let lp = steady_level(&v, &f, loiter)
        .unwrap()
        .circuit
        .electrical_power_w;
    assert_eq!(n.loiter_power_w, lp);
    assert!(n.cruise_power_w >= n.loiter_power_w, "{n:?}");
    let (a, b, mid) = (p.at(0.0), p.at(500.0), p.at(250.0));
    let half = 0.5 * (a.loiter_power_w + b.loiter_power_w);
    assert!((mid.loiter_power_w - half).abs() < 1e-3 * half, "{mid:?}");
    // Thinner air: faster, and more power, higher up.
    assert!(b.loiter_speed_m_s > a.loiter_speed_m_s && b.loiter_power_w > a.loiter_power_w);
}

/// The loiter time from a full pack: the energy to cutoff at the loiter's current over the
/// power. Against the cell's own 128-interval Simpson integral: within 1 % (0.6 %
/// measured; eight intervals, the exponential zone near full is what they miss); a
/// trapezoid between the full and the cutoff voltage (what a cruder estimate would do)
/// is off by more than that, so the test tells them apart.
#[test]
fn loiter_time_is_the_energy_to_cutoff_over_the_power() {
    use super::performance::wing;
    use tailless_core::estimator::flight::FlightPower;
    let v = wing();
    let pack = *v.powertrain().pack();
    let (ns, np) = (Real::from(pack.series()), Real::from(pack.parallel()));
    let mut est = Estimator::new(pack, EstimatorConfig::default());
    let power = FlightPower::of(&v, v.mass_kg()).unwrap();
    est.set_flight_power(power);
    // The standard day at sea level, so the table's sea-level row is the one flown.
    let isa: Real = 288.15;
    let volts = pack.voltage_v(0.0, 0.0, isa).unwrap();
    let mut m = Measurement::new(0.0, volts, 0.0, isa);
    m.altitude_m = 0.0;
    let e = *est.update(&m);
    let p = power.at(0.0).loiter_power_w;
    let i_cell = p / volts / np;
    let cell = pack.cell();
    let reference_wh = ns * np * cell.energy_to_cutoff_wh(i_cell, isa).unwrap();
    let ours_wh = e.loiter_remaining_s * p / 3600.0;
    assert!(
        (ours_wh - reference_wh).abs() < 0.01 * reference_wh,
        "{ours_wh} W·h against {reference_wh}, q0 {}",
        e.charge_used_ah
    );
    let q_cut = cell.capacity_to_cutoff_ah(i_cell, isa).unwrap();
    let v0 = cell.voltage_v(0.0, i_cell, isa).unwrap();
    let trapezoid_wh = ns * np * q_cut * 0.5 * (v0 + cell.cutoff_v());
    assert!(
        (trapezoid_wh - reference_wh).abs() > 0.01 * reference_wh,
        "trapezoid {trapezoid_wh}"
    );
    assert!(
        e.loiter_remaining_sigma_s > 0.0 && e.loiter_remaining_sigma_s < 0.2 * e.loiter_remaining_s
    );
    // The range: the cruise time at the best-range speed, into no wind.
    let c = power.at(0.0);
    assert!((e.range_m - e.cruise_remaining_s * c.cruise_speed_m_s).abs() < 1e-3 * e.range_m);
}

/// The return: the energy left after flying home into the wind, and −∞ when the wind is
/// faster than the best-range speed.
#[test]
fn return_margin_counts_the_way_home_into_the_wind() {
    use super::performance::wing;
    use tailless_core::estimator::flight::FlightPower;
    let v = wing();
    let pack = *v.powertrain().pack();
    let power = FlightPower::of(&v, v.mass_kg()).unwrap();
    let needs = power.at(0.0);
    let isa: Real = 288.15;
    let volts = pack.voltage_v(0.0, 0.0, isa).unwrap();
    let margin = |home_m: Real, wind: Real| {
        let mut est = Estimator::new(pack, EstimatorConfig::default());
        est.set_flight_power(power);
        let mut m = Measurement::new(0.0, volts, 0.0, isa);
        m.altitude_m = 0.0;
        m.home_distance_m = home_m;
        m.headwind_m_s = wind;
        *est.update(&m)
    };
    let still = margin(0.0, 0.0);
    let home = margin(10_000.0, 5.0);
    let leg_wh = needs.cruise_power_w * 10_000.0 / (needs.cruise_speed_m_s - 5.0) / 3600.0;
    assert!((still.return_margin_wh - home.return_margin_wh - leg_wh).abs() < 1e-3 * leg_wh);
    assert!(home.range_m < still.range_m);
    assert_eq!(
        margin(1000.0, needs.cruise_speed_m_s + 1.0).return_margin_wh,
        Real::NEG_INFINITY
    );
}

/// The faults the estimate itself cannot tell from the numbers' types: samples missed, a
/// stuck current sensor, an offset one. Each is flagged; the charge stays near the truth.
#[test]
fn dropped_samples_a_stuck_and_an_offset_sensor_are_flagged() {
    // Dropped: every second, then a 3 s step.
    let log = flight(0.6, 0.0, 0.0);
    let mut est = Estimator::new(pack(), EstimatorConfig::default());
    for (_, m) in &log[..100] {
        assert_eq!(est.update(m).flags & flag::SAMPLE_DROPPED, 0);
    }
    assert_ne!(est.update(&log[102].1).flags & flag::SAMPLE_DROPPED, 0);

    // Stuck: from 10 min on the sensor holds its last reading through the 4 A / 1 A legs.
    let mut est = Estimator::new(pack(), EstimatorConfig::default());
    let held = log[600].1.pack_current_a;
    let mut first_stuck = None;
    let mut worst: f64 = 0.0;
    for (k, (truth, m)) in log.iter().enumerate() {
        let mut m = *m;
        if k >= 600 {
            m.pack_current_a = held;
        }
        let e = *est.update(&m);
        if k < 600 {
            assert_eq!(e.flags & flag::CURRENT_STUCK, 0, "sample {k}");
        } else if e.flags & flag::CURRENT_STUCK != 0 && first_stuck.is_none() {
            first_stuck = Some(k);
        }
        assert!(e.charge_used_ah.is_finite());
        worst = worst.max((e.charge_used_ah - truth).abs());
    }
    // Within one 5-minute load cycle of the sensor sticking.
    let k = first_stuck.expect("a stuck sensor flagged");
    assert!(worst < 0.3, "the charge {worst} A·h off");
    assert!(k < 600 + 300 + 2, "{k}");

    // Offset: 0.3 A high on a 3 A·h pack (10 % of 1C), learned and flagged.
    let log = flight(1.5, 0.3, 0.0);
    let mut est = Estimator::new(pack(), EstimatorConfig::default());
    let mut e = *est.estimate();
    for (_, m) in &log {
        e = *est.update(m);
    }
    assert_ne!(
        e.flags & flag::CURRENT_OFFSET,
        0,
        "{} ± {}",
        e.current_offset_a,
        e.current_offset_sigma_a
    );
    assert!(e.current_offset_a > 0.1, "{e:?}");
}

/// The tables' power, corrected by the flight: level at the loiter speed drawing 10 % more
/// than the table says, the scale learned (to 1.10 within 1 % after half an hour), and the
/// loiter time shortened by it; climbing or off the loiter speed, nothing is learned.
#[test]
fn the_tables_power_is_scaled_to_what_the_pack_delivers() {
    use super::performance::wing;
    use tailless_core::estimator::flight::FlightPower;
    let v = wing();
    let pack = *v.powertrain().pack();
    let power = FlightPower::of(&v, v.mass_kg()).unwrap();
    let needs = power.at(0.0);
    let isa: Real = 288.15;
    let fly = |airspeed: Real, climb_m_s: Real| {
        let mut est = Estimator::new(pack, EstimatorConfig::default());
        est.set_flight_power(power);
        let mut e = *est.estimate();
        // The pack as the model has it, drawing 1.1 × the table's power.
        let (mut q, mut v_pack) = (0.0 as Real, pack.voltage_v(0.0, 0.0, isa).unwrap());
        for k in 0..1800u32 {
            let t = f64::from(k);
            let i = 1.1 * needs.loiter_power_w / v_pack;
            q += i / 3600.0;
            v_pack = pack.voltage_v(q, i, isa).unwrap();
            let mut m = Measurement::new(t, v_pack, i, isa);
            m.airspeed_m_s = airspeed;
            m.altitude_m = climb_m_s * k as Real;
            e = *est.update(&m);
        }
        e
    };
    let level = fly(needs.loiter_speed_m_s, 0.0);
    assert!(
        (level.power_scale - 1.1).abs() < 0.011,
        "{}",
        level.power_scale
    );
    assert_eq!(fly(needs.loiter_speed_m_s + 3.0, 0.0).power_scale, 1.0);
    assert_eq!(fly(needs.loiter_speed_m_s, 2.0).power_scale, 1.0);
}

#[test]
fn a_wrong_cell_file_is_flagged_and_the_estimate_falls_back_to_counting() {
    // The right cells: the windowed innovation about 1 or below (measured: at most 0.16)
    // and never a mismatch. The pack flown on another cell's file instead of its own 1 A·h
    // cells' (another 2 A·h cell: a curve 0.2 V higher, its cutoff 3.0 V), which the
    // filter follows by learning a −1.1 A "offset" on a 1.6 A mean: flagged from 1.02 A·h
    // used (34 % of the 3 A·h pack; the windowed innovation alone flags only from 1.85),
    // its offset and scales back to their last good values, and from then
    // each sample's charge is the count's step and the capacity scale stays put.
    let log = flight(2.4, 0.0, 0.01);
    let mut right = Estimator::new(pack(), EstimatorConfig::default());
    let mut worst_ratio: Real = 0.0;
    for (_, m) in &log {
        let e = *right.update(m);
        assert_eq!(e.flags & flag::MODEL_MISMATCH, 0, "at {} s", m.time_s);
        worst_ratio = worst_ratio.max(e.innovation_ratio);
    }
    assert!(worst_ratio < 1.0, "{worst_ratio}");
    let other = CellParams::basic(3.95, 3.0, 2.0, 0.02, 0.3, 3.0, 2.0);
    let other = Pack::new(Cell::new(other).unwrap(), 4, 3).unwrap();
    let mut wrong = Estimator::new(other, EstimatorConfig::default());
    let mut first = None;
    let mut before: Option<(f64, Real, Real)> = None;
    for (k, (truth, m)) in log.iter().enumerate() {
        let e = *wrong.update(m);
        assert!(e.state_of_charge.is_finite() && e.remaining_ah.is_finite());
        let flagged = e.flags & flag::MODEL_MISMATCH != 0;
        if flagged && first.is_none() {
            first = Some(*truth);
        }
        if flagged && let Some((q0, scale, offset)) = before {
            // The count less the offset as learned (the offset too stays put).
            let mean = 0.5 * (log[k - 1].1.pack_current_a + m.pack_current_a) - offset;
            let counted = q0 + f64::from(mean) / 3600.0;
            assert!(
                (e.charge_used_ah - counted).abs() < 1e-9,
                "at {} s",
                m.time_s
            );
            assert_eq!((e.capacity_scale, e.current_offset_a), (scale, offset));
        }
        before = flagged.then_some((e.charge_used_ah, e.capacity_scale, e.current_offset_a));
    }
    let first = first.expect("the wrong cell file was never flagged");
    assert!(first < 1.2, "flagged only from {first} A·h");
}
