use super::assert_rel;
use super::performance::{sea_level, wing};
use proptest::prelude::*;
use tailless_core::math::r;
use tailless_core::mission::{
    EndReason, Mission, MissionSettings, NullRecorder, Recorder, Segment, SegmentKind, SpeedChoice,
    Step, run,
};
use tailless_core::performance::{glide, min_thrust_speed_m_s};
use tailless_core::vehicle::Payload;
use tailless_core::{FlightError, Real};

fn seg(kind: SegmentKind) -> Segment {
    Segment {
        kind,
        start_altitude_m: None,
        drop_payload: None,
    }
}

/// The ITU mission shape: hand launch, climb to 1000 ft, loiter at 65 ft/s to 1.05 × cutoff.
fn itu_mission(settings: MissionSettings) -> Mission {
    let mut segments: heapless::Vec<Segment, 16> = heapless::Vec::new();
    for k in [
        SegmentKind::Launch {
            energy_j: 400.0,
            angle_rad: 0.17,
            throttle: 1.0,
            max_sink_m: 5.0,
        },
        SegmentKind::Climb {
            to_altitude_m: 304.8,
            speed: SpeedChoice::Fixed(15.0),
            throttle: 1.0,
        },
        SegmentKind::LoiterUntilDischarged {
            cutoff_multiple: 1.05,
            reserve_fraction: 0.0,
            speed: SpeedChoice::Fixed(19.812),
            max_duration_s: 40_000.0,
        },
    ] {
        segments.push(seg(k)).unwrap();
    }
    Mission::new(&segments, settings).unwrap()
}

#[derive(Default)]
struct Keep(Vec<Step>);
impl Recorder for Keep {
    fn record(&mut self, s: &Step) {
        self.0.push(*s);
    }
}

#[test]
fn the_itu_mission_flies_and_adds_up() {
    let v = wing();
    let mut rec = Keep::default();
    let s = run(&v, &itu_mission(MissionSettings::default()), &mut rec).unwrap();
    let reasons: Vec<EndReason> = s.segments.iter().map(|x| x.end_reason).collect();
    assert_eq!(reasons[..2], [EndReason::Airborne, EndReason::Altitude]);
    // This drive runs out of voltage for 19.8 m/s (throttle 1) just before 1.05 × cutoff.
    assert!(
        matches!(reasons[2], EndReason::CellVoltage | EndReason::PowerLimit),
        "{reasons:?}"
    );
    // The energy summed by the integrators is the pack power integrated over the
    // recorded steps (trapezoids; the loiter's power changes slowly between its steps).
    let trapezoids: f64 = rec
        .0
        .windows(2)
        .map(|w| {
            let p = |s: &Step| {
                f64::from(
                    s.circuit
                        .map_or(0.0, |c| c.pack_voltage_v * c.pack_current_a),
                )
            };
            0.5 * (p(&w[0]) + p(&w[1])) * (w[1].time_s - w[0].time_s) / 3600.0
        })
        .sum();
    assert_rel(trapezoids, s.energy_wh, 5e-3);
    assert_eq!(rec.0.last().unwrap().time_s, s.total_time_s);
    assert_rel(s.segments[1].altitude_end_m, 304.8, 1e-4);
    // The loiter ends at 1.05 × 2.75 V per cell, or at throttle 1 above it.
    let last = rec.0.last().unwrap();
    if reasons[2] == EndReason::CellVoltage {
        assert_rel(last.cell_voltage_v, 1.05 * 2.75, 2e-3);
    } else {
        assert!(
            last.throttle > 0.999 && last.cell_voltage_v > 1.05 * 2.75,
            "{last:?}"
        );
    }
    assert!(s.min_cell_voltage_v >= 1.05 * 2.75 - 0.01);
    assert!(s.total_time_s > 3600.0, "{}", s.total_time_s);
    assert!(
        s.time_to_climb_s > 30.0
            && s.time_to_climb_s < s.segments[0].duration_s + s.segments[1].duration_s + 1e-3
    );
    // Steps are in time order and the recorded energy grows.
    assert!(
        rec.0
            .windows(2)
            .all(|w| w[1].time_s >= w[0].time_s && w[1].energy_wh >= w[0].energy_wh)
    );
}

/// A landing reserve ends the loiter when the charge used reaches the rest of the rated
/// capacity, placed inside its step like the voltage end; the voltage then is above the
/// 1.05 × cutoff the reserve-free flight ended at.
#[test]
fn a_reserve_ends_the_loiter_on_the_charge_used() {
    let v = wing();
    let rated = f64::from(v.powertrain().pack().rated_capacity_ah());
    let full = run(
        &v,
        &itu_mission(MissionSettings::default()),
        &mut NullRecorder,
    )
    .unwrap();
    let with_reserve = |fraction: Real| {
        let mut m = itu_mission(MissionSettings::default());
        let mut segments: heapless::Vec<Segment, 16> = m.segments().iter().cloned().collect();
        if let Some(SegmentKind::LoiterUntilDischarged {
            reserve_fraction, ..
        }) = segments.last_mut().map(|s| &mut s.kind)
        {
            *reserve_fraction = fraction;
        }
        m = Mission::new(&segments, MissionSettings::default()).unwrap();
        let mut rec = Keep::default();
        let s = run(&v, &m, &mut rec).unwrap();
        (s, rec.0)
    };
    for fraction in [0.2, 0.5] {
        let (s, steps) = with_reserve(fraction);
        assert_eq!(s.segments[2].end_reason, EndReason::Reserve, "{fraction}");
        let last = steps.last().unwrap();
        // 10 ms of the end time at about 1.2 A per cell: 3e-6 of the capacity.
        assert_rel(
            last.capacity_used_ah,
            (1.0 - f64::from(fraction)) * rated,
            1e-5,
        );
        assert!(last.cell_voltage_v > 1.05 * 2.75 + 0.05, "{last:?}");
        assert!(s.total_time_s < full.total_time_s);
    }
    // A reserve the voltage reaches first changes nothing.
    let (s, _) = with_reserve(0.001);
    assert_eq!(s.total_time_s, full.total_time_s);
    assert_ne!(s.segments[2].end_reason, EndReason::Reserve);
}

#[test]
fn integration_error_against_a_fine_step_reference() {
    let v = wing();
    let coarse = run(
        &v,
        &itu_mission(MissionSettings::default()),
        &mut NullRecorder,
    )
    .unwrap();
    let fine = MissionSettings {
        level_step_s: 1.0,
        climb_step_s: 0.5,
        dynamic_step_s: 0.005,
        ..MissionSettings::default()
    };
    let reference = run(&v, &itu_mission(fine), &mut NullRecorder).unwrap();
    let rel = ((coarse.total_time_s - reference.total_time_s) / reference.total_time_s).abs();
    eprintln!(
        "default steps {} s, fine {} s: {rel:.2e}",
        coarse.total_time_s, reference.total_time_s
    );
    // RK4's error at the default 300 s level step; explicit Euler's is about 2e-3.
    assert!(
        rel < 1e-4,
        "endurance {} vs reference {}: {rel:.2e}",
        coarse.total_time_s,
        reference.total_time_s
    );
}

/// A level loiter of fixed duration at level step `h`: capacity used at its end, A·h.
fn loiter_capacity(h: Real) -> f64 {
    let segments = [seg(SegmentKind::Loiter {
        duration_s: 8_000.0,
        speed: SpeedChoice::Fixed(19.812),
    })];
    let settings = MissionSettings {
        level_step_s: h,
        ..MissionSettings::default()
    };
    fly(&segments, settings).segments[0].capacity_used_end_ah
}

#[test]
fn step_halving_shows_fourth_order_in_the_quasi_steady_segments() {
    // dq/dt = I(q): the pack current rises as the cells sag, so the capacity a fixed
    // loiter uses carries the integrator's error. Halving the step divides RK4's error by
    // 2⁴ = 16 (Euler's by 2, Heun's by 4).
    let reference = loiter_capacity(5.0);
    let steps = [2000.0, 1000.0, 500.0];
    let errors: Vec<f64> = steps
        .iter()
        .map(|&h| (loiter_capacity(h) - reference).abs())
        .collect();
    // Below this the f32 core's rounding of the rates (6e-8 of 24 A·h) hides the
    // integrator's error; the f64 core resolves every step.
    let (floor, pairs) = if std::mem::size_of::<Real>() == 4 {
        (2e-6, 1)
    } else {
        (1e-9, 2)
    };
    let orders: Vec<f64> = errors
        .windows(2)
        .filter(|e| e[1] > floor)
        .map(|e| (e[0] / e[1]).log2())
        .collect();
    eprintln!(
        "loiter capacity {reference} A·h; errors {errors:?} at steps {steps:?} s; observed orders {orders:.2?}"
    );
    assert!(orders.len() >= pairs, "{errors:?}");
    for p in &orders {
        assert!(
            (3.4..4.6).contains(p),
            "observed order {p:.2}, errors {errors:?}"
        );
    }
}

#[test]
fn glide_segment_matches_the_glide_ratio() {
    let v = wing();
    let f = sea_level(&v);
    let vbg = min_thrust_speed_m_s(&v, &f).unwrap();
    let mut segments: heapless::Vec<Segment, 16> = heapless::Vec::new();
    segments
        .push(seg(SegmentKind::Glide {
            to_altitude_m: 0.0,
            speed: SpeedChoice::MinThrust,
        }))
        .unwrap();
    let m = Mission::new(
        &segments,
        MissionSettings {
            start_altitude_m: 300.0,
            ..MissionSettings::default()
        },
    )
    .unwrap();
    let s = run(&v, &m, &mut NullRecorder).unwrap();
    let g0 = glide(&v, &f, vbg).unwrap();
    // Density changes over 300 m; the glide ratio barely does: distance ≈ 300·L/D.
    assert_rel(
        s.segments[0].air_distance_m,
        f64::from(300.0 * g0.glide_ratio),
        5e-3,
    );
    assert_eq!(s.segments[0].end_reason, EndReason::Altitude);
}

#[test]
fn wind_changes_ground_distance_not_air_distance() {
    let v = wing();
    let loiter = |wind: Real| {
        let mut segments: heapless::Vec<Segment, 16> = heapless::Vec::new();
        segments
            .push(seg(SegmentKind::Loiter {
                duration_s: 600.0,
                speed: SpeedChoice::Fixed(20.0),
            }))
            .unwrap();
        run(
            &v,
            &Mission::new(
                &segments,
                MissionSettings {
                    headwind_m_s: wind,
                    ..MissionSettings::default()
                },
            )
            .unwrap(),
            &mut NullRecorder,
        )
        .unwrap()
    };
    let (calm, windy) = (loiter(0.0), loiter(5.0));
    assert_rel(
        windy.segments[0].air_distance_m,
        f64::from(calm.segments[0].air_distance_m),
        1e-5,
    );
    assert_rel(calm.segments[0].air_distance_m, 12_000.0, 1e-4);
    assert_rel(windy.segments[0].distance_m, 12_000.0 - 3000.0, 1e-4);
    assert_rel(windy.segments[0].duration_s, 600.0, 1e-5);
}

#[test]
fn cruise_against_wind_takes_longer() {
    let v = wing();
    let cruise = |wind: Real| {
        let mut segments: heapless::Vec<Segment, 16> = heapless::Vec::new();
        segments
            .push(seg(SegmentKind::Cruise {
                distance_m: 10_000.0,
                speed: SpeedChoice::Fixed(20.0),
            }))
            .unwrap();
        run(
            &v,
            &Mission::new(
                &segments,
                MissionSettings {
                    headwind_m_s: wind,
                    ..MissionSettings::default()
                },
            )
            .unwrap(),
            &mut NullRecorder,
        )
        .unwrap()
    };
    assert_rel(cruise(0.0).segments[0].duration_s, 500.0, 1e-4);
    assert_rel(cruise(4.0).segments[0].duration_s, 625.0, 1e-4);
}

#[test]
fn errors_name_the_segment() {
    let v = wing();
    let mut segments: heapless::Vec<Segment, 16> = heapless::Vec::new();
    segments
        .push(seg(SegmentKind::Loiter {
            duration_s: 60.0,
            speed: SpeedChoice::Fixed(20.0),
        }))
        .unwrap();
    segments
        .push(Segment {
            start_altitude_m: Some(300.0),
            ..seg(SegmentKind::Loiter {
                duration_s: 60.0,
                speed: SpeedChoice::Fixed(20.0),
            })
        })
        .unwrap();
    let m = Mission::new(&segments, MissionSettings::default()).unwrap();
    assert_eq!(
        run(&v, &m, &mut NullRecorder).unwrap_err(),
        FlightError::AltitudeDiscontinuity {
            segment: 1,
            expected_m: 0.0,
            found_m: 300.0
        }
    );
    let mut segments: heapless::Vec<Segment, 16> = heapless::Vec::new();
    segments
        .push(Segment {
            drop_payload: Some(heapless::String::try_from("camera").unwrap()),
            ..seg(SegmentKind::Loiter {
                duration_s: 60.0,
                speed: SpeedChoice::Fixed(20.0),
            })
        })
        .unwrap();
    let m = Mission::new(&segments, MissionSettings::default()).unwrap();
    assert_eq!(
        run(&v, &m, &mut NullRecorder).unwrap_err(),
        FlightError::UnknownPayload { segment: 0 }
    );
}

#[test]
fn dropping_payload_lowers_the_current() {
    let mut parts = wing().parts();
    parts
        .payloads
        .push(Payload {
            name: heapless::String::try_from("camera").unwrap(),
            mass_kg: 1.0,
        })
        .unwrap();
    let v = tailless_core::vehicle::Vehicle::new(parts).unwrap();
    let mut segments: heapless::Vec<Segment, 16> = heapless::Vec::new();
    segments
        .push(seg(SegmentKind::Loiter {
            duration_s: 60.0,
            speed: SpeedChoice::Fixed(20.0),
        }))
        .unwrap();
    segments
        .push(Segment {
            drop_payload: Some(heapless::String::try_from("camera").unwrap()),
            ..seg(SegmentKind::Loiter {
                duration_s: 60.0,
                speed: SpeedChoice::Fixed(20.0),
            })
        })
        .unwrap();
    let m = Mission::new(&segments, MissionSettings::default()).unwrap();
    let mut rec = Keep::default();
    run(&v, &m, &mut rec).unwrap();
    let first = rec
        .0
        .iter()
        .find(|s| s.segment == 0)
        .unwrap()
        .pack_current_a;
    let second = rec
        .0
        .iter()
        .find(|s| s.segment == 1)
        .unwrap()
        .pack_current_a;
    assert!(second < first, "{second} vs {first}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    /// Heavier → shorter loiter until discharged.
    #[test]
    fn heavier_loiters_shorter(extra in 0.3f64..2.0) {
        let v = wing();
        let loiter = |v: &tailless_core::vehicle::Vehicle| {
            let mut segments: heapless::Vec<Segment, 16> = heapless::Vec::new();
            segments.push(seg(SegmentKind::LoiterUntilDischarged { cutoff_multiple: 1.05, reserve_fraction: 0.0, speed: SpeedChoice::Fixed(20.0), max_duration_s: 40_000.0 })).unwrap();
            run(v, &Mission::new(&segments, MissionSettings::default()).unwrap(), &mut NullRecorder).unwrap().total_time_s
        };
        let light = loiter(&v);
        let mut heavier = v.parts();
        heavier.mass_kg += extra as Real;
        let v = tailless_core::vehicle::Vehicle::new(heavier).unwrap();
        prop_assert!(loiter(&v) < light);
    }
}

#[test]
#[ignore = "prints the figures for the closing note"]
fn print_itu_figures() {
    let v = wing();
    let coarse = run(
        &v,
        &itu_mission(MissionSettings::default()),
        &mut NullRecorder,
    )
    .unwrap();
    let fine = MissionSettings {
        level_step_s: 1.0,
        climb_step_s: 0.5,
        dynamic_step_s: 0.005,
        ..MissionSettings::default()
    };
    let reference = run(&v, &itu_mission(fine), &mut NullRecorder).unwrap();
    let mut rec = Keep::default();
    run(&v, &itu_mission(MissionSettings::default()), &mut rec).unwrap();
    println!(
        "coarse {:?}\nreference {:?}\nsteps {}",
        coarse,
        reference.total_time_s,
        rec.0.len()
    );
}

/// The test wing flown through `segments`.
fn fly(segments: &[Segment], settings: MissionSettings) -> tailless_core::mission::Summary {
    run(
        &wing(),
        &Mission::new(segments, settings).unwrap(),
        &mut NullRecorder,
    )
    .unwrap()
}

fn one(kind: SegmentKind, settings: MissionSettings) -> tailless_core::mission::Summary {
    fly(&[seg(kind)], settings)
}

#[test]
fn acceleration_ends_at_its_target_or_at_max_speed() {
    let to = one(
        SegmentKind::Accelerate {
            to_speed_m_s: Some(22.0),
            throttle: 0.9,
        },
        MissionSettings::default(),
    );
    assert_eq!(to.segments[0].end_reason, EndReason::Speed);
    let free = one(
        SegmentKind::Accelerate {
            to_speed_m_s: None,
            throttle: 0.9,
        },
        MissionSettings::default(),
    );
    assert_eq!(free.segments[0].end_reason, EndReason::MaxSpeed);
    let v = wing();
    let vmax = tailless_core::performance::max_speed(&v, &sea_level(&v), 0.9)
        .unwrap()
        .airspeed_m_s;
    // Air distance over time is the mean speed: between the start and the maximum.
    let mean = free.segments[0].air_distance_m / free.segments[0].duration_s;
    let vmax = f64::from(vmax);
    assert!(mean < vmax && mean > 0.7 * vmax, "{mean} vs {vmax}");
}

#[test]
fn landing_roll_is_bounded_by_friction_alone() {
    let v = wing();
    let f = sea_level(&v);
    let v_td = 1.15 * tailless_core::performance::stall_speed_m_s(&v, &f).unwrap();
    let s = one(
        SegmentKind::Landing {
            ground_cl: 0.0,
            braking_friction: 0.4,
            free_roll_s: 1.0,
        },
        MissionSettings::default(),
    );
    assert_eq!(s.segments[0].end_reason, EndReason::Stopped);
    // Free roll v·1 s, then braking: friction alone would stop in v²/(2·μ·g); drag helps.
    let v_td = f64::from(v_td);
    let braking = s.segments[0].distance_m - v_td;
    let friction_only = v_td * v_td / (2.0 * 0.4 * 9.806_65);
    assert!(
        braking < friction_only && braking > 0.8 * friction_only,
        "{braking} vs {friction_only}"
    );
}

#[test]
fn takeoff_clears_the_obstacle() {
    let s = one(
        SegmentKind::Takeoff {
            throttle: 1.0,
            ground_cl: 0.3,
            rolling_friction: 0.04,
            wing_height_m: 0.3,
            rotation_s: 1.0,
            obstacle_m: 10.0,
        },
        MissionSettings::default(),
    );
    assert_eq!(s.segments[0].end_reason, EndReason::Airborne);
    assert_rel(s.segments[0].altitude_end_m, 10.0, 1e-5);
    assert!(
        s.segments[0].distance_m > 10.0 && s.segments[0].distance_m < 500.0,
        "{}",
        s.segments[0].distance_m
    );
}

#[test]
fn a_full_turn_in_wind() {
    // 360° at 20 m/s and n = 1.2: ω = g·√(1.44 − 1)/20 = 0.325257 rad/s, t = 2π/ω = 19.3175 s.
    let calm = one(
        SegmentKind::Turn {
            angle_rad: core::f64::consts::TAU as Real,
            speed: SpeedChoice::Fixed(20.0),
            load_factor: 1.2,
        },
        MissionSettings::default(),
    );
    assert_rel(calm.segments[0].duration_s, 19.3175, 1e-4);
    assert_rel(calm.segments[0].air_distance_m, 20.0 * 19.3175, 1e-4);
    assert_eq!(calm.segments[0].end_reason, EndReason::TurnComplete);
    // With 5 m/s of wind the ground track over a full circle is ∫|V·e(ψ) − w| dt:
    // (V/ω)·4(1 + w/V)·E(k), k² = 4·(w/V)/(1 + w/V)², a complete elliptic integral.
    // Worked: w/V = 0.25 → k² = 0.64, E(0.8) = 1.276350, ground = 61.4906·5·1.276350 = 392.41 m.
    let windy = one(
        SegmentKind::Turn {
            angle_rad: core::f64::consts::TAU as Real,
            speed: SpeedChoice::Fixed(20.0),
            load_factor: 1.2,
        },
        MissionSettings {
            headwind_m_s: 5.0,
            ..MissionSettings::default()
        },
    );
    assert_rel(
        windy.segments[0].air_distance_m,
        f64::from(calm.segments[0].air_distance_m),
        1e-5,
    );
    assert_rel(windy.segments[0].distance_m, 392.41, 2e-3);
}

#[test]
fn a_vehicle_read_from_its_bundle_flies_the_same_mission() {
    use tailless_core::table::bundle::encode;
    use tailless_core::vehicle::{Vehicle, VehicleSpec};
    let v = wing();
    let mut buf = vec![0u8; 32 * 1024];
    let n = encode(&VehicleSpec::of(&v), &mut buf).unwrap();
    let back = Vehicle::from_bundle(&buf[..n]).unwrap();
    let m = itu_mission(MissionSettings::default());
    let a = run(&v, &m, &mut NullRecorder).unwrap();
    let b = run(&back, &m, &mut NullRecorder).unwrap();
    assert_eq!(a.total_time_s.to_bits(), b.total_time_s.to_bits());
}

#[test]
fn a_weak_launch_sinks_into_an_error() {
    let mut segments: heapless::Vec<Segment, 16> = heapless::Vec::new();
    segments
        .push(seg(SegmentKind::Launch {
            energy_j: 60.0,
            angle_rad: 0.0,
            throttle: 0.5,
            max_sink_m: 2.0,
        }))
        .unwrap();
    let m = Mission::new(
        &segments,
        MissionSettings {
            start_altitude_m: 10.0,
            ..MissionSettings::default()
        },
    )
    .unwrap();
    let e = run(&wing(), &m, &mut NullRecorder).unwrap_err();
    assert!(
        matches!(e, FlightError::LaunchSink { segment: 0, .. }),
        "{e}"
    );
}

#[test]
fn settings_and_segments_outside_their_ranges_are_named() {
    let segments = [seg(SegmentKind::Loiter {
        duration_s: 600.0,
        speed: SpeedChoice::Fixed(19.8),
    })];
    for (field, value) in [
        ("dynamic_step_s", 0.0),
        ("level_step_s", -1.0),
        ("climb_step_s", Real::NAN),
    ] {
        let mut s = MissionSettings::default();
        match field {
            "dynamic_step_s" => s.dynamic_step_s = value,
            "level_step_s" => s.level_step_s = value,
            _ => s.climb_step_s = value,
        }
        let e = Mission::new(&segments, s).unwrap_err();
        assert!(
            matches!(e, FlightError::InvalidParameter { field: f, .. } if f == field),
            "{e:?}"
        );
    }
    let e = Mission::new(
        &segments,
        MissionSettings {
            dynamic_step_s: 0.0,
            ..MissionSettings::default()
        },
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "dynamic_step_s = 0 is outside [0.0001, 10]");
    let bad = [
        segments[0].clone(),
        seg(SegmentKind::Climb {
            to_altitude_m: 300.0,
            speed: SpeedChoice::MinPower,
            throttle: 1.5,
        }),
    ];
    let e = Mission::new(&bad, MissionSettings::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "segment 1: throttle = 1.5 is outside [0.000001, 1]"
    );
}

/// Launch, climb, a 2 h loiter and a landing at a dynamic step (s): the landing's
/// (duration s, ground distance m).
fn landing_after_loiter(dynamic_step_s: Real) -> (f64, f64) {
    let segments = [
        seg(SegmentKind::Launch {
            energy_j: 400.0,
            angle_rad: 0.17,
            throttle: 1.0,
            max_sink_m: 5.0,
        }),
        seg(SegmentKind::Loiter {
            duration_s: 7200.0,
            speed: SpeedChoice::Fixed(19.812),
        }),
        seg(SegmentKind::Landing {
            ground_cl: 0.3,
            braking_friction: 0.3,
            free_roll_s: 1.0,
        }),
    ];
    let settings = MissionSettings {
        dynamic_step_s,
        ..MissionSettings::default()
    };
    let s = fly(&segments, settings);
    (s.segments[2].duration_s, s.segments[2].distance_m)
}

#[test]
fn a_tiny_dynamic_step_after_a_long_loiter_still_lands_where_a_coarse_one_does() {
    // With the clock summed in f32, 7200 s + 1e-4 s rounds back to 7200 s: the landing
    // roll stopped advancing. Summed in f64 the tiny step agrees with a coarse one.
    let (t_fine, x_fine) = landing_after_loiter(1e-4);
    let (t, x) = landing_after_loiter(0.05);
    eprintln!("landing: {t_fine:.3} s, {x_fine:.2} m at 1e-4 s; {t:.3} s, {x:.2} m at 0.05 s");
    assert!(t_fine > 3.0, "{t_fine} s");
    assert_rel(t_fine, t, 0.01);
    assert_rel(x_fine, x, 0.01);
}

#[test]
fn a_mission_flown_a_step_at_a_time_is_the_mission_flown_at_once() {
    let v = wing();
    let m = itu_mission(MissionSettings::default());
    let mut whole = Keep::default();
    let at_once = run(&v, &m, &mut whole).unwrap();
    // One step per call, as firmware would spread it over ticks, reading the state between.
    let mut flight = tailless_core::mission::MissionRun::new(&v, &m);
    let mut streamed = Keep::default();
    let mut calls = 0;
    let mut last_t = -1.0;
    while flight.advance(&mut streamed, 1).unwrap() == tailless_core::mission::Progress::Running {
        calls += 1;
        assert!(flight.time_s() >= last_t, "time runs forward");
        last_t = flight.time_s();
        assert!(calls < 100_000, "bounded");
    }
    assert!(flight.is_finished());
    assert_eq!(flight.summary(), at_once);
    assert_eq!(streamed.0, whole.0, "the same steps, bit for bit");
    // Each call records at most one step's worth (a segment's start records one more).
    assert!(
        calls >= whole.0.len() / 2,
        "{calls} calls for {} steps",
        whole.0.len()
    );
    // Chunks of 7 steps give the same again.
    let mut chunked = tailless_core::mission::MissionRun::new(&v, &m);
    let mut chunks = 0;
    while chunked.advance(&mut NullRecorder, 7).unwrap()
        == tailless_core::mission::Progress::Running
    {
        chunks += 1;
        assert!(chunks < 100_000);
    }
    assert_eq!(chunked.summary(), at_once);
}

#[test]
fn a_failed_run_keeps_its_error() {
    let v = wing();
    // Too far to fly: the pack is empty before 10 000 km.
    let segments = [seg(SegmentKind::Cruise {
        distance_m: 1e7,
        speed: SpeedChoice::Fixed(19.812),
    })];
    let m = Mission::new(&segments, MissionSettings::default()).unwrap();
    let mut flight = tailless_core::mission::MissionRun::new(&v, &m);
    let first = flight.advance(&mut NullRecorder, u32::MAX).unwrap_err();
    assert_eq!(flight.advance(&mut NullRecorder, 1).unwrap_err(), first);
    assert!(!flight.is_finished());
}

#[test]
fn outputs_serialize_for_the_browser() {
    let v = wing();
    let mut rec = Keep::default();
    let s = run(&v, &itu_mission(MissionSettings::default()), &mut rec).unwrap();
    let json = serde_json::to_value(&s).unwrap();
    assert_eq!(json["segments"][0]["kind"]["kind"], "launch");
    assert_eq!(json["segments"][1]["end_reason"], "altitude");
    assert_eq!(json["total_time_s"].as_f64(), Some(s.total_time_s));
    let step = serde_json::to_value(rec.0.last().unwrap()).unwrap();
    assert!(step["circuit"]["pack_current_a"].is_number(), "{step}");
}

/// The test wing with its cells' dynamics `d`.
fn wing_with(d: tailless_core::battery::Dynamics<Real>) -> tailless_core::vehicle::Vehicle {
    use tailless_core::propulsion::Powertrain;
    let mut parts = wing().parts();
    let pt = &parts.powertrain;
    parts.powertrain = Powertrain::new(
        pt.pack().with_dynamics(d).unwrap(),
        pt.drive().clone(),
        pt.drives(),
        pt.secondary_current_a(),
    )
    .unwrap();
    tailless_core::vehicle::Vehicle::new(parts).unwrap()
}

/// One RC branch of 10 mΩ and 60 s per cell: 75 mV at the climb's 7.5 A a cell.
fn one_rc() -> tailless_core::battery::Dynamics<Real> {
    tailless_core::battery::Dynamics {
        rc_ohm: [0.01, 0.0],
        rc_tau_s: [60.0, 0.0],
        ..Default::default()
    }
}

/// A full-throttle climb to 300 m (5 s steps), then 1200 s of loiter; every record.
fn climb_then_loiter_all(v: &tailless_core::vehicle::Vehicle, level_step_s: Real) -> Vec<Step> {
    let segments = [
        seg(SegmentKind::Climb {
            to_altitude_m: 300.0,
            speed: SpeedChoice::Fixed(15.0),
            throttle: 1.0,
        }),
        seg(SegmentKind::Loiter {
            duration_s: 1200.0,
            speed: SpeedChoice::Fixed(19.812),
        }),
    ];
    let settings = MissionSettings {
        level_step_s,
        climb_step_s: 5.0,
        ..MissionSettings::default()
    };
    let mut rec = Keep::default();
    run(v, &Mission::new(&segments, settings).unwrap(), &mut rec).unwrap();
    rec.0
}

/// The loiter's records of [`climb_then_loiter_all`].
fn climb_then_loiter(v: &tailless_core::vehicle::Vehicle, level_step_s: Real) -> Vec<Step> {
    climb_then_loiter_all(v, level_step_s)
        .into_iter()
        .filter(|s| s.segment == 1)
        .collect()
}

#[test]
fn the_climbs_sag_recovers_in_the_loiter_and_settles_on_r_times_i() {
    let stat = climb_then_loiter(&wing(), 10.0);
    let dynamic = climb_then_loiter(&wing_with(one_rc()), 10.0);
    // Static cells only sag as charge is used: the loiter's voltage never rises.
    for w in stat.windows(2) {
        assert!(w[1].cell_voltage_v <= w[0].cell_voltage_v + 1e-5);
    }
    // The branch charged in the climb (≈ 5 A a cell) discharges into the loiter's 2.5 A:
    // the voltage climbs back by about 10 mΩ × 2.5 A (more in the colder air, below) in
    // the first two τ, where the static curve falls by 14 mV.
    let at = |steps: &[Step], t: f64| {
        steps
            .iter()
            .min_by(|a, b| (a.time_s - t).abs().total_cmp(&(b.time_s - t).abs()))
            .copied()
            .unwrap()
    };
    let t0 = dynamic[0].time_s;
    let rise = at(&dynamic, t0 + 100.0).cell_voltage_v - dynamic[0].cell_voltage_v;
    assert!(rise > 0.02, "recovery {rise} V");
    // Ten τ on the branch holds R·i: the static curve at the same charge and current less
    // 10 mΩ × the cell current, the branch's resistance warmed (59) like R0 by the air at
    // 300 m, to the f32 voltage's resolution.
    let pack = *wing().powertrain().pack();
    let late = at(&dynamic, t0 + 1100.0);
    let i_cell = late.pack_current_a / 4.0;
    let air = tailless_core::atmosphere::air(late.altitude_m, 0.0).unwrap();
    let v_static = pack
        .cell()
        .voltage_v(r(late.capacity_used_ah / 4.0), i_cell, air.temperature_k)
        .unwrap();
    let c = pack.cell().coefficients();
    let warm = c.resistance_ohm(air.temperature_k) / c.r0;
    assert!(warm > 1.05, "{warm}");
    let want = v_static - 0.01 * warm * i_cell;
    assert!(
        (late.cell_voltage_v - want).abs() < 2e-4,
        "{} against {want}",
        late.cell_voltage_v
    );
}

#[test]
fn a_loiter_step_of_five_time_constants_is_stable_and_lands_where_small_steps_do() {
    // 300 s steps on a 60 s branch: Euler's factor on the branch would be 1 − 5 = −4 a
    // step (divergent); the exact step relaxes the branch fully and stays on the curve.
    let v = wing_with(one_rc());
    let coarse = climb_then_loiter(&v, 300.0);
    let fine = climb_then_loiter(&v, 5.0);
    let (c, f) = (coarse.last().unwrap(), fine.last().unwrap());
    assert!((c.time_s - f.time_s).abs() < 1e-6);
    assert!(
        (c.cell_voltage_v - f.cell_voltage_v).abs() < 1e-3,
        "{} against {}",
        c.cell_voltage_v,
        f.cell_voltage_v
    );
    assert!(
        ((c.capacity_used_ah - f.capacity_used_ah) / f.capacity_used_ah).abs() < 2e-3,
        "{} against {}",
        c.capacity_used_ah,
        f.capacity_used_ah
    );
}

#[test]
fn the_inverse_in_the_cells_state_reads_the_charge_through_the_sag() {
    // On board: the state stepped from the measured current alone, then voltage and
    // current to charge used. The static inverse reads the sag left by the climb as
    // charge; the inverse in the state does not.
    let v = wing_with(one_rc());
    let records = climb_then_loiter_all(&v, 10.0);
    let pack = v.powertrain().pack();
    let ns = Real::from(pack.series());
    let mut state = tailless_core::battery::DynamicState::rest();
    let (mut worst_dynamic, mut worst_static) = (0.0f64, 0.0f64);
    for w in records.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let dt = b.time_s - a.time_s;
        if dt <= 0.0 {
            continue;
        }
        let air_a = tailless_core::atmosphere::air(a.altitude_m, 0.0).unwrap();
        let mean = r((b.capacity_used_ah - a.capacity_used_ah) * 3600.0 / dt);
        pack.advance(
            &mut state,
            r(a.capacity_used_ah),
            mean,
            air_a.temperature_k,
            r(dt),
        );
        // The state stepped on board from the current is the one the mission flew.
        assert!((state.rc_v[0] - b.cell_state.rc_v[0]).abs() < 1e-5);
        let t = tailless_core::atmosphere::air(b.altitude_m, 0.0)
            .unwrap()
            .temperature_k;
        let (vp, i) = (b.cell_voltage_v * ns, b.pack_current_a);
        let dynamic = pack
            .capacity_used_from_voltage_in_state(vp, i, t, &state)
            .unwrap();
        let stat = pack.capacity_used_from_voltage(vp, i, t).unwrap();
        worst_dynamic =
            worst_dynamic.max((f64::from(dynamic.capacity_used_ah) - b.capacity_used_ah).abs());
        worst_static =
            worst_static.max((f64::from(stat.capacity_used_ah) - b.capacity_used_ah).abs());
    }
    // Measured: 13 µA·h in the state; 1.97 A·h (a quarter of the pack) static.
    assert!(
        worst_dynamic < 1e-3,
        "in the state: {worst_dynamic} A·h off"
    );
    assert!(worst_static > 1.0, "static: {worst_static} A·h off");
}

/// The test wing with its 5S4P pack on the core's example equivalent-circuit cell.
fn table_wing() -> tailless_core::vehicle::Vehicle {
    let v = wing();
    let pt = v.powertrain();
    let mut pack = *pt.pack();
    pack.set_equivalent_circuit(Some(&tailless_core::battery::ecm::example()))
        .unwrap();
    let mut parts = v.parts();
    parts.powertrain = tailless_core::propulsion::Powertrain::new(
        pack,
        pt.drive().clone(),
        pt.drives(),
        pt.secondary_current_a(),
    )
    .unwrap();
    tailless_core::vehicle::Vehicle::new(parts).unwrap()
}

#[test]
fn a_mission_flies_the_tabulated_cell_to_its_own_cutoff() {
    let v = table_wing();
    let mut rec = Keep::default();
    let s = run(&v, &itu_mission(MissionSettings::default()), &mut rec).unwrap();
    let loiter = s.segments[2];
    assert!(
        matches!(
            loiter.end_reason,
            EndReason::CellVoltage | EndReason::PowerLimit
        ),
        "{loiter:?}"
    );
    let last = rec.0.last().unwrap();
    // The table cell's cutoff (2.5 V), not the Tremblay cell's (2.75 V).
    if loiter.end_reason == EndReason::CellVoltage {
        assert_rel(last.cell_voltage_v, 1.05 * 2.5, 2e-3);
    }
    // Every recorded voltage is the table cell's in the recorded state: the mission's
    // steps and the pack's answers are one model.
    let pack = v.powertrain().pack();
    for st in rec.0.iter().step_by(50) {
        let Some(c) = st.circuit else { continue };
        let want = pack
            .voltage_in_state_v(
                st.capacity_used_ah as Real,
                c.pack_current_a,
                288.15 - 0.0065 * st.altitude_m,
                &st.cell_state,
            )
            .unwrap()
            / 5.0;
        assert!((st.cell_voltage_v - want).abs() < 2e-3, "{st:?} {want}");
    }
    // The branches carry the load's overpotential and the cell warms above the air.
    assert!(last.cell_state.rc_v[0] > 0.0 && last.cell_state.rc_v[1] > 0.0);
    assert!(last.cell_state.temperature_k > 288.15 - 0.0065 * 304.8);
    // 4 × 2.9 A·h of cells: nearly all of it flown, none beyond.
    let q = loiter.capacity_used_end_ah;
    assert!(q > 0.85 * 11.6 && q < 11.6, "{q}");
    let tremblay = run(
        &wing(),
        &itu_mission(MissionSettings::default()),
        &mut NullRecorder,
    )
    .unwrap();
    assert!((tremblay.total_time_s - s.total_time_s).abs() > 60.0);
}

#[test]
fn the_tabulated_cell_flies_the_same_at_one_and_sixty_second_steps() {
    // A 50-minute loiter: the cell voltage at its end within 1 mV whether the level steps
    // are 1 s or 60 s (the branches are stepped exactly, their resistance linear over
    // the step).
    let v = table_wing();
    let end_v = |h: Real| {
        let mut rec = Keep::default();
        let m = Mission::new(
            &[seg(SegmentKind::Loiter {
                duration_s: 3000.0,
                speed: SpeedChoice::Fixed(16.0),
            })],
            MissionSettings {
                level_step_s: h,
                ..MissionSettings::default()
            },
        )
        .unwrap();
        run(&v, &m, &mut rec).unwrap();
        let last = rec.0.last().unwrap();
        (last.cell_voltage_v, last.capacity_used_ah)
    };
    let (fine, q_fine) = end_v(1.0);
    let (coarse, q_coarse) = end_v(60.0);
    assert!((fine - coarse).abs() < 1e-3, "{fine} vs {coarse}");
    // The charge within 0.05 %: the circuit is solved with the branches' voltages of the
    // step's start, a lag a minute's step feels (2e-4 here).
    assert_rel(q_coarse, q_fine, 5e-4);
}

/// Every segment kind, with a start altitude and a payload drop, as a mission bundle and
/// back: the same mission, field for field; the bundle a vehicle reader refuses by kind,
/// and one bit flipped refused by the checksum.
#[test]
fn a_mission_travels_as_a_bundle_and_comes_back_the_same() {
    use tailless_core::mission::{MISSION_KIND, MissionSpec, SpeedChoice};
    use tailless_core::table::bundle::{decode, encode, payload_of};
    let fixed = SpeedChoice::Fixed(r(19.8));
    let kinds = [
        SegmentKind::Launch {
            energy_j: r(380.0),
            angle_rad: r(0.17),
            throttle: r(1.0),
            max_sink_m: r(3.0),
        },
        SegmentKind::Takeoff {
            throttle: r(1.0),
            ground_cl: r(0.3),
            rolling_friction: r(0.04),
            wing_height_m: r(0.2),
            rotation_s: r(1.0),
            obstacle_m: r(10.7),
        },
        SegmentKind::Climb {
            to_altitude_m: r(300.0),
            speed: SpeedChoice::MinPower,
            throttle: r(0.8),
        },
        SegmentKind::Accelerate {
            to_speed_m_s: Some(r(20.0)),
            throttle: r(1.0),
        },
        SegmentKind::Accelerate {
            to_speed_m_s: None,
            throttle: r(0.9),
        },
        SegmentKind::Turn {
            angle_rad: r(6.0),
            speed: fixed,
            load_factor: r(1.2),
        },
        SegmentKind::Cruise {
            distance_m: r(5000.0),
            speed: SpeedChoice::MinThrust,
        },
        SegmentKind::Loiter {
            duration_s: r(600.0),
            speed: fixed,
        },
        SegmentKind::LoiterUntilDischarged {
            cutoff_multiple: r(1.05),
            reserve_fraction: r(0.2),
            speed: fixed,
            max_duration_s: r(36000.0),
        },
        SegmentKind::Glide {
            to_altitude_m: r(0.0),
            speed: SpeedChoice::MinPower,
        },
        SegmentKind::Landing {
            ground_cl: r(0.3),
            braking_friction: r(0.3),
            free_roll_s: r(1.0),
        },
    ];
    let mut segments: Vec<Segment> = kinds.into_iter().map(seg).collect();
    segments[1].start_altitude_m = Some(r(0.0));
    segments[7].drop_payload = Some(heapless::String::try_from("camera").unwrap());
    let settings = MissionSettings {
        headwind_m_s: r(2.0),
        ..MissionSettings::default()
    };
    let m = Mission::new(&segments, settings).unwrap();
    let mut buf = [0u8; 2048];
    let n = encode(&MissionSpec::of(&m), &mut buf).unwrap();
    let back = decode::<MissionSpec>(&buf[..n]).unwrap().build().unwrap();
    assert_eq!(back.segments(), m.segments());
    assert_eq!(back.settings(), m.settings());
    assert!(payload_of(&buf[..n], MISSION_KIND).is_ok());
    assert!(payload_of(&buf[..n], tailless_core::vehicle::VEHICLE_KIND).is_err());
    buf[20] ^= 1;
    assert!(decode::<MissionSpec>(&buf[..n]).is_err());
}
