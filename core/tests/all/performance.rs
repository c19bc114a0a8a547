use super::assert_rel;
use super::propulsion::itu_like;
use proptest::prelude::*;
use tailless_core::aero::{Aerodynamics, ClMax, QuadraticPolar};
use tailless_core::battery::DynamicState;
use tailless_core::performance::{
    self as perf, Flight, G, TurnSpec, breguet, glide, max_speed, min_power_speed_m_s,
    min_thrust_speed_m_s, stall_speed_m_s, steady_climb, steady_level, steady_turn,
};
use tailless_core::vehicle::{Vehicle, VehicleParts};
use tailless_core::{FlightError, Real};

/// An ITU-like wing: 0.7605 m², 2.6 m span, 0.3 m MAC, 7.573 kg; CD = 0.02 + 0.045·CL²
/// (no Reynolds or linear term, so the polar points have closed forms), CLmax 1.1.
pub fn wing() -> Vehicle {
    Vehicle::new(VehicleParts {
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
        powertrain: itu_like(),
        payloads: heapless::Vec::new(),
    })
    .unwrap()
}

pub fn sea_level(v: &Vehicle) -> Flight {
    Flight {
        altitude_m: 0.0,
        temperature_offset_k: 0.0,
        capacity_used_ah: 0.0,
        mass_kg: v.mass_kg(),
        cd0_increment: 0.0,
        cell_state: DynamicState::rest(),
    }
}

#[test]
fn level_flight_balances_lift_and_drag() {
    let v = wing();
    let f = sea_level(&v);
    let s = steady_level(&v, &f, 20.0).unwrap();
    // q = ½·1.225·400 = 245 Pa; CL = 7.573·9.80665/(245·0.7605) = 0.39859; CD = 0.02 + 0.045·CL².
    assert_rel(s.aero.cl, 0.398_59, 1e-4);
    assert_rel(s.aero.cd, 0.02 + 0.045 * 0.398_59 * 0.398_59, 1e-4);
    assert_rel(s.circuit.thrust_n, f64::from(s.aero.drag_n), 1e-4);
    assert!(matches!(
        steady_level(&v, &f, 8.0),
        Err(FlightError::Stall { .. })
    ));
}

#[test]
fn polar_points_and_stall_in_closed_form() {
    let v = wing();
    let f = sea_level(&v);
    let w = 7.573 * 9.806_65;
    let speed = |cl: f64| (2.0 * w / (1.225 * 0.7605 * cl)).sqrt();
    // Min thrust: CL = √(CD0/K2) = 0.66667; min power: CL = √(3·CD0/K2) = 1.1547 > CLmax → CLmax.
    assert_rel(
        min_thrust_speed_m_s(&v, &f).unwrap(),
        speed((0.02f64 / 0.045).sqrt()),
        1e-5,
    );
    assert_rel(
        min_power_speed_m_s(&v, &f).unwrap(),
        speed(1.1 * 0.999),
        1e-5,
    );
    assert_rel(stall_speed_m_s(&v, &f).unwrap(), speed(1.1), 1e-5);
}

#[test]
fn glide_ratio_is_lift_over_drag() {
    let v = wing();
    let f = sea_level(&v);
    let vbg = min_thrust_speed_m_s(&v, &f).unwrap();
    let g = glide(&v, &f, vbg).unwrap();
    assert_rel(g.glide_ratio, f64::from(g.aero.cl / g.aero.cd), 1e-4);
    // Best glide: L/D max = 1/(2√(CD0·K2)) = 16.667, to the small-angle error.
    assert_rel(g.glide_ratio, 1.0 / (2.0 * (0.02f64 * 0.045).sqrt()), 2e-3);
    assert!(g.sink_rate_m_s > 0.0 && g.gamma_rad < 0.0);
}

#[test]
fn climb_balances_along_and_normal_to_the_path() {
    let v = wing();
    let f = sea_level(&v);
    let c = steady_climb(&v, &f, 15.0, 1.0).unwrap();
    let w = 7.573 * G;
    let (sin, cos) = (
        libm::sinf(c.gamma_rad as f32) as Real,
        libm::cosf(c.gamma_rad as f32) as Real,
    );
    assert!((c.circuit.thrust_n - c.aero.drag_n - w * sin).abs() < 1e-3 * w);
    assert_rel(
        c.aero.cl * c.aero.dynamic_pressure_pa * 0.7605,
        f64::from(w * cos),
        1e-4,
    );
    assert!(c.rate_of_climb_m_s > 1.0);
    let draggy = Flight {
        cd0_increment: 0.3,
        ..f
    };
    assert!(matches!(
        steady_climb(&v, &draggy, 15.0, 1.0),
        Err(FlightError::CannotClimb { .. })
    ));
    // 16.5 N of thrust at 15 m/s against 2.1 N of zero-lift drag lifts 1 kg vertically.
    let light = Flight { mass_kg: 1.0, ..f };
    assert!(matches!(
        steady_climb(&v, &light, 15.0, 1.0),
        Err(FlightError::Vertical)
    ));
}

#[test]
fn turn_geometry() {
    // 20 m/s at n = 2: ω = g·√3/20 = 0.849278 rad/s, R = 23.5494 m, bank 60°.
    let t = TurnSpec::SpeedLoad {
        airspeed_m_s: 20.0,
        load_factor: 2.0,
    }
    .resolve()
    .unwrap();
    assert_rel(t.rate_rad_s, 0.849_278, 1e-5);
    assert_rel(t.radius_m, 23.549_4, 1e-5);
    assert_rel(t.bank_rad, core::f64::consts::FRAC_PI_3, 1e-5);
    // Every other pair of the same turn gives it back.
    for spec in [
        TurnSpec::RateRadius {
            rate_rad_s: t.rate_rad_s,
            radius_m: t.radius_m,
        },
        TurnSpec::RateSpeed {
            rate_rad_s: t.rate_rad_s,
            airspeed_m_s: 20.0,
        },
        TurnSpec::RateLoad {
            rate_rad_s: t.rate_rad_s,
            load_factor: 2.0,
        },
        TurnSpec::RadiusSpeed {
            radius_m: t.radius_m,
            airspeed_m_s: 20.0,
        },
        TurnSpec::RadiusLoad {
            radius_m: t.radius_m,
            load_factor: 2.0,
        },
    ] {
        let u = spec.resolve().unwrap();
        assert_rel(u.airspeed_m_s, 20.0, 1e-4);
        assert_rel(u.load_factor, 2.0, 1e-4);
    }
    assert_eq!(
        TurnSpec::SpeedLoad {
            airspeed_m_s: 20.0,
            load_factor: 0.9
        }
        .resolve(),
        Err(FlightError::ImpossibleTurn)
    );
    let v = wing();
    let s = steady_turn(
        &v,
        &sea_level(&v),
        TurnSpec::SpeedLoad {
            airspeed_m_s: 20.0,
            load_factor: 1.2,
        },
    )
    .unwrap();
    assert_rel(s.aero.cl, 1.2 * 0.398_59, 1e-4);
}

#[test]
fn max_speed_is_where_thrust_meets_drag() {
    let v = wing();
    let f = sea_level(&v);
    let s = max_speed(&v, &f, 0.9).unwrap();
    let avail = perf::thrust_available_n(&v, &f, s.airspeed_m_s, 0.9).unwrap();
    assert!(
        (avail - s.aero.drag_n).abs() < 0.02 * s.aero.drag_n,
        "{avail} vs {}",
        s.aero.drag_n
    );
    assert!(s.airspeed_m_s > 20.0);
}

#[test]
fn breguet_hand_worked() {
    // esp 150 W·h/kg, K 0.8, η 0.6, CL 0.8, CD 0.05, ρ 1.225, S 0.76, m 7.5 kg, mb 3 kg:
    //   common = 0.8·540000·0.6/9.80665 = 26431.3; W = 73.550, Wb = 29.420 N;
    //   endurance = common·√0.4655·(0.8^1.5/0.05)·(29.420/73.550^1.5)
    //             = 26431.3·0.68228·14.3108·0.046641 = 12036.7 s;
    //   range = common·16·0.4 = 169 160 m.
    let b = breguet(150.0, 0.8, 0.6, 0.8, 0.05, 1.225, 0.76, 7.5, 3.0).unwrap();
    assert_rel(b.endurance_s, 12_036.7, 1e-3);
    assert_rel(b.range_m, 169_160.0, 1e-3);
    assert_rel(b.endurance_optimal_battery_fraction, 2.0 / 3.0, 1e-7);
}

proptest! {
    /// Heavier needs more current in level flight.
    #[test]
    fn heavier_draws_more(speed in 15.0f64..25.0, dm in 0.2f64..2.0) {
        let v = wing();
        let f = sea_level(&v);
        let heavy = Flight { mass_kg: f.mass_kg + dm as Real, ..f };
        if let (Ok(a), Ok(b)) = (steady_level(&v, &f, speed as Real), steady_level(&v, &heavy, speed as Real)) {
            prop_assert!(b.circuit.pack_current_a > a.circuit.pack_current_a);
        }
    }
}

#[test]
fn a_vehicle_is_made_only_from_parts_in_range() {
    let mut parts = wing().parts();
    parts.mass_kg = 0.0;
    let e = Vehicle::new(parts).unwrap_err();
    assert_eq!(e.to_string(), "mass_kg = 0 is outside [0.01, 1000]");
    let mut parts = wing().parts();
    parts.span_m = Real::NAN;
    assert!(Vehicle::new(parts).is_err());
    // The parts read back are the ones the vehicle flies.
    assert_eq!(Vehicle::new(wing().parts()).unwrap(), wing());
}
