use crate::cli::AtmosphereArgs;
use crate::output::Output;
use anyhow::Result;
use serde_json::json;
use tailless_core::Real;
use tailless_core::atmosphere;
use tailless_core::math::Scalar;
use tailless_flight::report::js;

pub fn run(a: &AtmosphereArgs) -> Result<Output> {
    let air = atmosphere::air(Real::of(a.altitude), Real::of(a.temperature_offset))?;
    let json = json!({
        "altitude_m": js(air.altitude_m),
        "temperature_k": js(air.temperature_k),
        "pressure_pa": js(air.pressure_pa),
        "density_kg_m3": js(air.density_kg_m3),
        "viscosity_pa_s": js(air.viscosity_pa_s),
        "kinematic_viscosity_m2_s": js(air.kinematic_viscosity_m2_s),
        "speed_of_sound_m_s": js(air.speed_of_sound_m_s),
    });
    let text = format!(
        "altitude            {:>12.1} m  ({:.0} ft)\n\
         temperature         {:>12.2} K  ({:.2} °C)\n\
         pressure            {:>12.1} Pa\n\
         density             {:>12.5} kg/m³\n\
         viscosity           {:>12.4e} Pa·s\n\
         kinematic viscosity {:>12.4e} m²/s\n\
         speed of sound      {:>12.2} m/s\n",
        air.altitude_m,
        Scalar::to_f64(air.altitude_m) / 0.3048,
        air.temperature_k,
        Scalar::to_f64(air.temperature_k) - 273.15,
        air.pressure_pa,
        air.density_kg_m3,
        air.viscosity_pa_s,
        air.kinematic_viscosity_m2_s,
        air.speed_of_sound_m_s,
    );
    Ok(Output { json, text })
}
