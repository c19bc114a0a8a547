use super::assert_rel;
use proptest::prelude::*;
use tailless_core::AtmosphereError;
use tailless_core::atmosphere::air;

// f32 carries ~7 digits; the check values carry 5. 5e-5 tells a wrong layer or constant
// apart from rounding.
const TOL: f64 = 5e-5;

#[test]
fn standard_day_check_values_of_models_md() {
    assert_rel(air(0.0, 0.0).unwrap().density_kg_m3, 1.2250, TOL);
    // 1.1117 is the table value at 1000 m geometric (999.84 m geopotential); at 1000 m
    // geopotential the model gives 1.11164, so this one check gets a unit of its last digit.
    assert_rel(air(1000.0, 0.0).unwrap().density_kg_m3, 1.1117, 1e-4);
    assert_rel(air(11_000.0, 0.0).unwrap().density_kg_m3, 0.36392, TOL);
    assert_rel(air(20_000.0, 0.0).unwrap().density_kg_m3, 0.088035, TOL);
    assert_rel(air(11_000.0, 0.0).unwrap().temperature_k, 216.65, 1e-6);
}

#[test]
fn more_coesa_values() {
    let sl = air(0.0, 0.0).unwrap();
    assert_rel(sl.pressure_pa, 101_325.0, 1e-6);
    assert_rel(sl.speed_of_sound_m_s, 340.294, 1e-5);
    assert_rel(sl.viscosity_pa_s, 1.7333e-5, 1e-6);
    assert_rel(sl.kinematic_viscosity_m2_s, 1.7333e-5 / 1.225, 1e-5);
    let a = air(1000.0, 0.0).unwrap();
    assert_rel(a.pressure_pa, 89_874.6, 2e-5);
    assert_rel(a.temperature_k, 281.65, 1e-6);
    // 32 km and the 47 km stratopause (COESA 1976: 868.02 Pa, 1.4275e-3 kg/m³, 270.65 K).
    assert_rel(air(32_000.0, 0.0).unwrap().pressure_pa, 868.02, 5e-5);
    let top = air(47_000.0, 0.0).unwrap();
    assert_rel(top.temperature_k, 270.65, 1e-6);
    assert_rel(top.density_kg_m3, 1.4275e-3, 1e-4);
}

#[test]
fn temperature_offset_keeps_pressure_and_recomputes_density() {
    // The CLI example: 1000 ft, ISA+10. Worked by hand: T = 288.15 − 0.0065·304.8 + 10,
    // p = 101325·(286.1688/288.15)^5.25588 = 97716.57 Pa, ρ = p/(R·T).
    let a = air(304.8, 10.0).unwrap();
    assert_rel(a.temperature_k, 296.1688, 1e-6);
    assert_rel(a.pressure_pa, 97_716.57, 2e-5);
    assert_rel(a.density_kg_m3, 1.149_389, 3e-5);
    assert_rel(a.viscosity_pa_s, 1.770_531e-5, 2e-5);
    assert_rel(a.speed_of_sound_m_s, 344.9964, 1e-5);
    assert_eq!(a.pressure_pa, air(304.8, 0.0).unwrap().pressure_pa);
}

#[test]
fn outside_the_model_is_an_error() {
    assert!(matches!(
        air(47_001.0, 0.0),
        Err(AtmosphereError::AltitudeOutOfRange { .. })
    ));
    assert!(matches!(
        air(-1_001.0, 0.0),
        Err(AtmosphereError::AltitudeOutOfRange { .. })
    ));
    assert!(matches!(
        air(f32::NAN as _, 0.0),
        Err(AtmosphereError::NonFinite {
            field: "altitude_m"
        })
    ));
    assert!(matches!(
        air(0.0, f32::INFINITY as _),
        Err(AtmosphereError::NonFinite { .. })
    ));
    assert!(matches!(
        air(0.0, 150.0),
        Err(AtmosphereError::TemperatureOffsetOutOfRange { .. })
    ));
}

proptest! {
    #[test]
    fn pressure_and_density_fall_with_altitude(h in -1000.0f64..46_999.0, dh in 0.5f64..1000.0, dt in -40.0f64..40.0) {
        let h2 = (h + dh).min(47_000.0);
        let lo = air(h as _, dt as _).unwrap();
        let hi = air(h2 as _, dt as _).unwrap();
        prop_assert!(hi.pressure_pa < lo.pressure_pa);
        prop_assert!(hi.density_kg_m3 < lo.density_kg_m3);
    }

    #[test]
    fn warmer_day_is_thinner_air(h in -1000.0f64..47_000.0, dt in 0.1f64..60.0) {
        let std = air(h as _, 0.0).unwrap();
        let hot = air(h as _, dt as _).unwrap();
        prop_assert!(hot.density_kg_m3 < std.density_kg_m3);
        prop_assert!(hot.speed_of_sound_m_s > std.speed_of_sound_m_s);
        prop_assert!(hot.viscosity_pa_s > std.viscosity_pa_s);
    }
}
