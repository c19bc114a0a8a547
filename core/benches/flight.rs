//! What a mission costs: the propulsion circuit solves every step calls
//! (thrust-prescribed for cruise and loiter, throttle-prescribed for climbs), and the
//! whole ITU-like mission (hand launch, climb to 1000 ft, loiter at 65 ft/s until the
//! cells reach 1.05 × cutoff).
#![allow(clippy::unwrap_used, clippy::expect_used)]
// Compiled with Real = f32 and with Real = f64: each cast is needed in one of the two.
#![allow(clippy::unnecessary_cast)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tailless_core::Real;
use tailless_core::aero::{Aerodynamics, ClMax, QuadraticPolar};
use tailless_core::battery::DynamicState;
use tailless_core::battery::{Cell, CellParams, Pack, presets};
use tailless_core::mission::{
    Mission, MissionSettings, NullRecorder, Segment, SegmentKind, SpeedChoice, run,
};
use tailless_core::propulsion::{
    Conditions, Drive, Esc, EscEfficiency, Gearbox, Motor, Powertrain, PropellerMap, Wire,
    esc_resistance_from_rating_ohm,
};
use tailless_core::vehicle::{Vehicle, VehicleParts};

/// The ITU-like drive: 5S4P 8 A·h, 465 Kv, a 12 in map of 17 J × 11 RPM.
fn powertrain() -> Powertrain {
    let j: Vec<Real> = (0..=16).map(|k| k as Real * 0.05).collect();
    let rpm: Vec<Real> = (2..=12).map(|k| k as Real * 1000.0).collect();
    let (mut ct, mut cp) = (vec![], vec![]);
    for &jj in &j {
        for _ in &rpm {
            ct.push(0.11 - 0.12 * jj);
            cp.push(0.045 - 0.02 * jj * jj);
        }
    }
    let map = PropellerMap::new(0.3048, &j, &rpm, &ct, &cp).unwrap();
    let cell = Cell::new(CellParams {
        capacity_ah: 8.0,
        b_per_ah: 3.5294 / 8.0,
        r0_ohm: None,
        c_rating_per_h: 16.0,
        ..presets::generic_li_ion()
    })
    .unwrap();
    let drive = Drive {
        wire: Wire::copper(0.6, 0.00205).unwrap(),
        esc: Esc {
            efficiency: EscEfficiency::Constant(0.95),
            resistance_ohm: esc_resistance_from_rating_ohm(60.0),
            max_current_a: 60.0,
        },
        motor: Motor::first_order(465.0, 0.025, 1.0, 52.0).unwrap(),
        gearbox: Gearbox::DIRECT,
        propeller: map,
    };
    Powertrain::new(Pack::new(cell, 5, 4).unwrap(), drive, 1, 0.5).unwrap()
}

fn solves(c: &mut Criterion) {
    let p = powertrain();
    let cond = Conditions {
        airspeed_m_s: 19.8,
        density_kg_m3: 1.19,
        capacity_used_ah: 10.0,
        temperature_k: 286.0,
        cell_state: DynamicState::rest(),
    };
    c.bench_function("propulsion thrust-prescribed solve", |b| {
        b.iter(|| p.solve_thrust(black_box(6.5), black_box(&cond)).unwrap())
    });
    c.bench_function("propulsion throttle-prescribed solve", |b| {
        b.iter(|| p.solve_throttle(black_box(0.8), black_box(&cond)).unwrap())
    });
    c.bench_function("propeller speed for thrust", |b| {
        b.iter(|| {
            p.drive()
                .propeller
                .speed_for_thrust(black_box(19.8), black_box(6.5), 1.19)
                .unwrap()
        })
    });
}

fn mission(c: &mut Criterion) {
    let v = Vehicle::new(VehicleParts {
        mass_kg: 7.573,
        reference_area_m2: 0.7605,
        span_m: 2.6,
        mac_m: 0.3,
        cg_m: [0.25, 0.0, 0.0],
        aero: Aerodynamics {
            stick_fixed: QuadraticPolar {
                cd0_a: 0.02,
                cd0_b: 0.0,
                k1: 0.0,
                k2: 0.045,
            },
            cl_max: ClMax::Constant(1.1),
            trimmed: None,
        },
        powertrain: powertrain(),
        payloads: heapless::Vec::new(),
    })
    .unwrap();
    let mut segments: heapless::Vec<Segment, 16> = heapless::Vec::new();
    for kind in [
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
        segments
            .push(Segment {
                kind,
                start_altitude_m: None,
                drop_payload: None,
            })
            .unwrap();
    }
    let m = Mission::new(&segments, MissionSettings::default()).unwrap();
    c.bench_function("mission_itu", |b| {
        b.iter(|| run(black_box(&v), black_box(&m), &mut NullRecorder).unwrap())
    });
    // The same mission, the cells with one RC branch and heating: what carrying the
    // dynamic state costs a mission.
    let mut parts = v.parts();
    let pt = &parts.powertrain;
    let dynamics = tailless_core::battery::Dynamics {
        rc_ohm: [0.01, 0.0],
        rc_tau_s: [60.0, 0.0],
        heat_capacity_j_per_k: 180.0,
        thermal_resistance_k_per_w: 6.0,
        ..Default::default()
    };
    parts.powertrain = Powertrain::new(
        pt.pack().with_dynamics(dynamics).unwrap(),
        pt.drive().clone(),
        pt.drives(),
        pt.secondary_current_a(),
    )
    .unwrap();
    let v_rc = Vehicle::new(parts).unwrap();
    c.bench_function("mission_itu_rc_thermal", |b| {
        b.iter(|| run(black_box(&v_rc), black_box(&m), &mut NullRecorder).unwrap())
    });
    // Reading the vehicle back from its bundle into caller-owned storage: envelope, CRC,
    // every table and every check.
    let mut buf = vec![0u8; 32 * 1024];
    let n = tailless_core::table::bundle::encode(
        &tailless_core::vehicle::VehicleSpec::of(&v),
        &mut buf,
    )
    .unwrap();
    buf.truncate(n);
    let bundle = buf.as_slice();
    let mut store = tailless_core::vehicle::VehicleStore::new();
    c.bench_function("bundle load into a VehicleStore", |b| {
        b.iter(|| store.load(black_box(bundle)).is_ok())
    });
    // The same mission streamed one step per call, as the browser and firmware fly it.
    c.bench_function("mission_itu_one_step_per_call", |b| {
        b.iter(|| {
            let mut flight = tailless_core::mission::MissionRun::new(black_box(&v), black_box(&m));
            for _ in 0..1_000_000 {
                if flight.advance(&mut NullRecorder, 1).unwrap()
                    == tailless_core::mission::Progress::Finished
                {
                    break;
                }
            }
            flight.summary()
        })
    });
}

criterion_group!(benches, solves, mission);
criterion_main!(benches);
