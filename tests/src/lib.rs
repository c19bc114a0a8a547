//! Golden vectors: fixed inputs through the core whose outputs must be bit-identical on
//! every target the core runs on (x86_64 host, wasm32, thumbv7em). `no_std` so the
//! same list can run inside the wasm and firmware builds.
#![no_std]

use tailless_core::Real;
use tailless_core::atmosphere::air;
use tailless_core::battery::{Cell, presets};
use tailless_core::table::Grid2;

/// Calls `f(name, value)` for every golden case; a failed evaluation reports NaN, which
/// never matches a golden value.
pub fn for_each_case(mut f: impl FnMut(&str, u32, Real)) {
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
