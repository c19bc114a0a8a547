//! Golden vectors: fixed inputs through the core whose outputs must be bit-identical on
//! every target the core runs on (x86_64 host, wasm32, thumbv7em). `no_std` so the
//! same list can run inside the wasm and firmware builds.
#![no_std]

use tailless_core::Real;
use tailless_core::atmosphere::air;
use tailless_core::battery::DynamicState;
use tailless_core::battery::{Cell, presets};
use tailless_core::math::Scalar;
use tailless_core::mission::{
    Mission, MissionSettings, NullRecorder, Segment, SegmentKind, SpeedChoice, run,
};
use tailless_core::propulsion::Conditions;
use tailless_core::table::Grid2;
use tailless_core::vehicle::{Vehicle, VehicleStore};

/// The ITU aircraft's committed bundle (`tables/itu-tailless/bundle.bin`, f32 core), as
/// every target decodes it.
pub const ITU_BUNDLE: &[u8] = include_bytes!("../../tables/itu-tailless/bundle.bin");

/// The ITU aircraft on Molicel P42A cells flying their tabulated equivalent circuit
/// (`tests/data/itu-molicel/`, format 4, f32 core).
pub const ITU_MOLICEL_BUNDLE: &[u8] = include_bytes!("../data/itu-molicel/bundle.bin");

/// The ITU endurance mission of `tables/itu-tailless/mission.toml`, in SI.
pub fn itu_mission() -> Option<Mission> {
    let seg = |kind| Segment {
        kind,
        start_altitude_m: None,
        drop_payload: None,
    };
    let segments = [
        seg(SegmentKind::Launch {
            energy_j: 380.0,
            angle_rad: 0.174_532_93,
            throttle: 1.0,
            max_sink_m: 3.0,
        }),
        seg(SegmentKind::Climb {
            to_altitude_m: 304.8,
            speed: SpeedChoice::Fixed(16.764),
            throttle: 0.8,
        }),
        seg(SegmentKind::LoiterUntilDischarged {
            cutoff_multiple: 1.05,
            reserve_fraction: 0.0,
            speed: SpeedChoice::Fixed(19.812),
            max_duration_s: 36_000.0,
        }),
    ];
    Mission::new(&segments, MissionSettings::default()).ok()
}

/// The ITU vehicle read from its bundle into `store` (None when this core cannot read
/// it: the f64 core refuses the f32 bundle by name).
pub fn itu_vehicle(store: &mut VehicleStore) -> Option<&Vehicle> {
    store.load(ITU_BUNDLE).ok()
}

/// The cases on the committed ITU bundle: decoding, circuit solves both ways and the
/// whole endurance mission (its sums reported in `Real`'s width).
fn itu_cases(f: &mut impl FnMut(&str, u32, Real)) {
    if core::mem::size_of::<Real>() != 4 {
        // The bundle is the f32 core's; the f64 core refuses it (tested in core).
        return;
    }
    let mut store = VehicleStore::new();
    let Some(v) = itu_vehicle(&mut store) else {
        f("itu_bundle_decoded", 0, Real::NAN);
        return;
    };
    f("itu_bundle_mass_kg", 0, v.mass_kg());
    f("itu_bundle_mac_m", 0, v.mac_m());
    let pt = v.powertrain();
    for (k, (airspeed, thrust, throttle, q)) in [
        (0.0, 20.0, 1.0, 0.0),
        (19.812, 4.0, 0.6, 2.0),
        (25.0, 8.0, 0.9, 5.5),
    ]
    .into_iter()
    .enumerate()
    {
        let c = Conditions {
            airspeed_m_s: airspeed,
            density_kg_m3: 1.19,
            capacity_used_ah: q,
            temperature_k: 288.15,
            cell_state: DynamicState::rest(),
        };
        let by_thrust = pt.solve_thrust(thrust, &c);
        f(
            "itu_thrust_solve_pack_current_a",
            k as u32,
            by_thrust.map_or(Real::NAN, |s| s.pack_current_a),
        );
        f(
            "itu_thrust_solve_throttle",
            k as u32,
            by_thrust.map_or(Real::NAN, |s| s.throttle),
        );
        let by_throttle = pt.solve_throttle(throttle, &c);
        f(
            "itu_throttle_solve_thrust_n",
            k as u32,
            by_throttle.map_or(Real::NAN, |s| s.thrust_n),
        );
        f(
            "itu_throttle_solve_cell_voltage_v",
            k as u32,
            by_throttle.map_or(Real::NAN, |s| s.cell_voltage_v),
        );
    }
    let summary = itu_mission().and_then(|m| run(v, &m, &mut NullRecorder).ok());
    let sums = |g: fn(&tailless_core::mission::Summary) -> f64| {
        summary.as_ref().map_or(Real::NAN, |s| g(s) as Real)
    };
    f("itu_mission_total_time_s", 0, sums(|s| s.total_time_s));
    f("itu_mission_energy_wh", 0, sums(|s| s.energy_wh));
    f(
        "itu_mission_min_cell_voltage_v",
        0,
        summary.as_ref().map_or(Real::NAN, |s| s.min_cell_voltage_v),
    );
    // The f64 sum's own bits, in four 16-bit words (each exact in an f32): every target
    // must agree to the last bit of the f64.
    let t = summary
        .as_ref()
        .map_or(f64::NAN, |s| s.total_time_s)
        .to_bits();
    for k in 0..4u32 {
        let word = (t >> (48 - 16 * k)) & 0xffff;
        f("itu_mission_total_time_f64_bits", k, word as Real);
    }
}

/// The ITU mission on the table cell: the bundle's circuit decoded, a thrust solve part
/// way down the charge, and the mission's sums to the table cell's end.
fn itu_table_cell_cases(f: &mut impl FnMut(&str, u32, Real)) {
    if core::mem::size_of::<Real>() != 4 {
        return;
    }
    let mut store = VehicleStore::new();
    let Ok(v) = store.load(ITU_MOLICEL_BUNDLE) else {
        f("itu_ecm_bundle_decoded", 0, Real::NAN);
        return;
    };
    let pt = v.powertrain();
    let c = Conditions {
        airspeed_m_s: 19.812,
        density_kg_m3: 1.19,
        capacity_used_ah: 9.0,
        temperature_k: 278.15,
        cell_state: DynamicState {
            rc_v: [0.02, 0.01],
            temperature_k: 290.0,
            ..DynamicState::rest()
        },
    };
    f(
        "itu_ecm_thrust_solve_pack_current_a",
        0,
        pt.solve_thrust(4.0, &c)
            .map_or(Real::NAN, |s| s.pack_current_a),
    );
    let summary = itu_mission().and_then(|m| run(v, &m, &mut NullRecorder).ok());
    let s = summary.as_ref();
    f(
        "itu_ecm_mission_total_time_s",
        0,
        s.map_or(Real::NAN, |s| s.total_time_s as Real),
    );
    f(
        "itu_ecm_mission_energy_wh",
        0,
        s.map_or(Real::NAN, |s| s.energy_wh as Real),
    );
    f(
        "itu_ecm_mission_min_cell_voltage_v",
        0,
        s.map_or(Real::NAN, |s| s.min_cell_voltage_v),
    );
}

/// Every golden case as the line `golden/core-f32.txt` holds: `name[k] bits value`, the
/// bits those of the value as an f32. The host, wasm32 and thumbv7em all print with this.
pub fn render(w: &mut impl core::fmt::Write) -> core::fmt::Result {
    let mut result = Ok(());
    for_each_case(|name, k, v| {
        if result.is_ok() {
            let v32 = v.to_f64() as f32;
            result = writeln!(w, "{name}[{k}] {:08x} {v32:e}", v32.to_bits());
        }
    });
    result
}

/// Calls `f(name, value)` for every golden case; a failed evaluation reports NaN, which
/// never matches a golden value.
pub fn for_each_case(mut f: impl FnMut(&str, u32, Real)) {
    // A subnormal product: an FPU flushing to zero (FZ) would print 0 here.
    let tiny = core::hint::black_box(Real::MIN_POSITIVE) * core::hint::black_box(0.25);
    f("subnormal_product", 0, tiny);
    itu_cases(&mut f);
    estimator_cases(&mut f);
    table_estimator_cases(&mut f);
    for (k, h) in [
        -500.0, 0.0, 304.8, 1000.0, 5000.0, 11_000.0, 15_000.0, 20_000.0, 32_000.0, 47_000.0,
    ]
    .into_iter()
    .enumerate()
    {
        let a = air(h, 10.0);
        f(
            "density_kg_m3",
            k as u32,
            a.map_or(Real::NAN, |a| a.density_kg_m3),
        );
        f(
            "pressure_pa",
            k as u32,
            a.map_or(Real::NAN, |a| a.pressure_pa),
        );
        f(
            "kinematic_viscosity_m2_s",
            k as u32,
            a.map_or(Real::NAN, |a| a.kinematic_viscosity_m2_s),
        );
        f(
            "speed_of_sound_m_s",
            k as u32,
            a.map_or(Real::NAN, |a| a.speed_of_sound_m_s),
        );
    }
    let cell = Cell::new(tailless_core::battery::CellParams {
        peukert_p: 1.05,
        alpha_k: 3000.0,
        beta_k: 2500.0,
        gamma_ah_per_k: 0.002,
        ..presets::generic_li_ion()
    });
    for (k, (q, i, t)) in [
        (0.0, 1.0, 298.15),
        (0.3, 0.5, 298.15),
        (0.6, 2.0, 273.15),
        (0.85, 1.0, 313.15),
        (0.2, 0.01, 298.15),
    ]
    .into_iter()
    .enumerate()
    {
        let v = cell.and_then(|c| c.voltage_v(q, i, t));
        f("cell_voltage_v", k as u32, v.unwrap_or(Real::NAN));
        let back = cell.and_then(|c| v.and_then(|v| c.capacity_used_from_voltage(v, i, t)));
        f(
            "cell_inverse_ah",
            k as u32,
            back.map_or(Real::NAN, |e| e.capacity_used_ah),
        );
        let cut = cell.and_then(|c| c.capacity_to_cutoff_ah(i, t));
        f("cell_to_cutoff_ah", k as u32, cut.unwrap_or(Real::NAN));
    }
    ecm_cases(&mut f);
    itu_table_cell_cases(&mut f);
    let xs = [0.0, 5.0, 10.0, 20.0];
    let ys = [1000.0, 3000.0, 6000.0];
    let z = [
        0.5, 4.0, 16.0, 0.2, 3.5, 15.0, -0.1, 3.0, 14.0, -1.0, 1.5, 12.0,
    ];
    let g = Grid2::<4, 3>::try_new(&xs, &ys, &z);
    for (k, (x, y)) in [(0.0, 1000.0), (7.3, 2222.0), (19.9, 5999.0)]
        .into_iter()
        .enumerate()
    {
        f(
            "grid2_bilinear",
            k as u32,
            g.as_ref()
                .map_or(Real::NAN, |g| g.interpolate(x, y).unwrap_or(Real::NAN)),
        );
        f(
            "grid2_inverse_y",
            k as u32,
            g.as_ref()
                .map_or(Real::NAN, |g| g.inverse_y(x, 5.0).unwrap_or(Real::NAN)),
        );
    }
}

/// The equivalent-circuit example cell: a pulsed minute-by-minute load stepped through
/// its tables between and beyond their temperatures (the logs, the exponentials, the
/// Arrhenius run-on), its terminal voltage after each; and charge and energy to cutoff.
fn ecm_cases(f: &mut impl FnMut(&str, u32, Real)) {
    use tailless_core::battery::EcmState;
    let cell = tailless_core::battery::ecm::example();
    let mut s = EcmState::<Real>::rested(0.0);
    for (k, (i, t)) in [
        (3.0, 298.15),
        (0.0, 290.0),
        (8.0, 275.0),
        (-2.0, 255.0),
        (5.0, 310.0),
        (1.0, 283.15),
    ]
    .into_iter()
    .enumerate()
    {
        cell.step(&mut s, i, t, 60.0);
        f("ecm_terminal_v", k as u32, cell.terminal_v(&s, i, t).0);
        f("ecm_cell_temperature_k", k as u32, s.temperature_k);
    }
    for (k, (i, t)) in [(2.0, 290.0), (10.0, 263.15), (1.0, 253.15)]
        .into_iter()
        .enumerate()
    {
        let r = cell.to_cutoff(&EcmState::rested(0.2), i, t);
        f(
            "ecm_to_cutoff_ah",
            k as u32,
            r.map_or(Real::NAN, |r| r.charge_ah as Real),
        );
        f(
            "ecm_to_cutoff_wh",
            k as u32,
            r.map_or(Real::NAN, |r| r.energy_wh as Real),
        );
    }
}

/// The on-board estimator and PX4's method over a short flight the model makes itself:
/// a 4S3P of the generic cell with one RC branch, 6 A for a minute then 2 A, sampled every
/// second, the current sensor reading 0.2 A high.
fn estimator_cases(f: &mut impl FnMut(&str, u32, Real)) {
    if core::mem::size_of::<Real>() != 4 {
        // The f32 core's bits alone (the golden test says why).
        return;
    }
    use tailless_core::battery::{Dynamics, Pack};
    use tailless_core::estimator::baseline::{Px4, Px4Params};
    use tailless_core::estimator::{Estimator, EstimatorConfig, Measurement};
    let dynamics = Dynamics {
        rc_ohm: [0.02, 0.0],
        rc_tau_s: [60.0, 0.0],
        ..Dynamics::default()
    };
    let Ok(pack) = Cell::new(presets::generic_li_ion())
        .and_then(|c| Pack::new(c, 4, 3))
        .and_then(|p| p.with_dynamics(dynamics))
    else {
        f("estimator_charge_used_ah", 0, Real::NAN);
        return;
    };
    let mut est = Estimator::new(pack, EstimatorConfig::default());
    let mut px4 = Px4::new(Px4Params {
        n_cells: 4,
        v_empty: 3.5,
        v_charged: 4.05,
        capacity_ah: 3.0,
        r_internal_ohm: -1.0,
    });
    let mut state = DynamicState::rest();
    let (mut q, mut i_prev) = (0.0 as Real, 0.0 as Real);
    for k in 0..=180u32 {
        let i: Real = match k {
            0 => 0.0,
            1..=60 => 6.0,
            _ => 2.0,
        };
        if k > 0 {
            let mean = 0.5 * (i + i_prev);
            pack.advance(&mut state, q, mean, 298.15, 1.0);
            q += mean / 3600.0;
        }
        i_prev = i;
        let v = pack
            .voltage_in_state_v(q, i, 298.15, &state)
            .unwrap_or(Real::NAN);
        let m = Measurement::new(f64::from(k), v, i + 0.2, 298.15);
        let e = *est.update(&m);
        let b = px4.update(&m);
        if k % 60 == 0 {
            let n = k / 60;
            f("estimator_charge_used_ah", n, Real::of(e.charge_used_ah));
            f("estimator_soc_sigma", n, e.state_of_charge_sigma);
            f("estimator_current_offset_a", n, e.current_offset_a);
            f("estimator_remaining_ah", n, e.remaining_ah);
            f("px4_state_of_charge", n, b.state_of_charge);
        }
    }
}

/// A 4S1P of the core's example table cell (three temperatures, two branches, thermal).
pub fn table_pack() -> Option<tailless_core::battery::Pack> {
    let mut pack = Cell::new(presets::generic_li_ion())
        .and_then(|c| tailless_core::battery::Pack::new(c, 4, 1))
        .ok()?;
    pack.set_equivalent_circuit(Some(&tailless_core::battery::ecm::example()))
        .ok()?;
    Some(pack)
}

/// A drive `pack` makes itself at 290 K from `start_ah` used (rested), every second for
/// `seconds`: rest, then 6 A for a minute, 2 A, and a 10 A burst of 5 s every 50 s; each
/// sample as the sensors read it, the current `offset_a` high.
pub fn table_drive(
    pack: &tailless_core::battery::Pack,
    start_ah: Real,
    seconds: u32,
    offset_a: Real,
    mut take: impl FnMut(u32, &tailless_core::estimator::Measurement),
) {
    let mut state = DynamicState::rest();
    let (mut q, mut i_prev) = (start_ah, 0.0 as Real);
    for k in 0..seconds {
        let i: Real = match k {
            0 => 0.0,
            _ if k % 50 < 5 => 10.0,
            1..=60 => 6.0,
            _ => 2.0,
        };
        if k > 0 {
            let mean = 0.5 * (i + i_prev);
            pack.advance(&mut state, q, mean, 290.0, 1.0);
            q += mean / 3600.0;
        }
        i_prev = i;
        let v = pack
            .voltage_in_state_v(q, i, 290.0, &state)
            .unwrap_or(Real::NAN);
        let m = tailless_core::estimator::Measurement::new(f64::from(k), v, i + offset_a, 290.0);
        take(k, &m);
    }
}

/// The table cell's filter over five minutes of [`table_drive`] from 0.3 A·h used, the
/// sensor 0.1 A high; the remaining charge from its forward runs.
fn table_estimator_cases(f: &mut impl FnMut(&str, u32, Real)) {
    if core::mem::size_of::<Real>() != 4 {
        return;
    }
    use tailless_core::estimator::{Estimator, EstimatorConfig};
    let Some(pack) = table_pack() else {
        f("table_estimator_charge_used_ah", 0, Real::NAN);
        return;
    };
    let mut est = Estimator::new(pack, EstimatorConfig::default());
    table_drive(&pack, 0.3, 301, 0.1, |k, m| {
        let e = *est.update(m);
        if k % 100 == 0 {
            let n = k / 100;
            f(
                "table_estimator_charge_used_ah",
                n,
                Real::of(e.charge_used_ah),
            );
            f("table_estimator_soc_sigma", n, e.state_of_charge_sigma);
            f("table_estimator_resistance_scale", n, e.resistance_scale);
            f("table_estimator_remaining_ah", n, e.remaining_ah);
            f("table_estimator_remaining_wh", n, e.remaining_wh);
        }
    });
}
