use super::G;
use crate::Real;
use crate::error::FlightError;
use crate::math::Scalar;

/// Electric Breguet range and endurance (A.7), weight constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Breguet {
    /// `K·esp·(η/g)·√(ρS/2)·(CL^1.5/CD)·Wb/W^1.5`, s.
    pub endurance_s: Real,
    /// `K·esp·(η/g)·(CL/CD)·(Wb/W)`, m.
    pub range_m: Real,
    /// For a fixed non-battery weight `W0`, endurance peaks at `Wb/W = 2/3`
    /// (`d/dWb [Wb/(W0 + Wb)^1.5] = 0`); range keeps rising as `Wb/W → 1`.
    pub endurance_optimal_battery_fraction: Real,
    /// Battery weight fraction that maximises range (→ 1).
    pub range_optimal_battery_fraction: Real,
}

/// `esp` in W·h/kg, `usable` the fraction K of the energy used, `efficiency` η from pack
/// to thrust power, masses in kg, density kg/m³, area m².
#[allow(clippy::too_many_arguments)]
pub fn breguet(
    specific_energy_wh_per_kg: Real,
    usable: Real,
    efficiency: Real,
    cl: Real,
    cd: Real,
    density_kg_m3: Real,
    reference_area_m2: Real,
    mass_kg: Real,
    battery_mass_kg: Real,
) -> Result<Breguet, FlightError> {
    if !(battery_mass_kg > 0.0 && battery_mass_kg < mass_kg) {
        return Err(FlightError::InvalidParameter {
            field: "battery_mass_kg",
            value: battery_mass_kg,
            min: 0.0,
            max: mass_kg,
        });
    }
    let esp = specific_energy_wh_per_kg * 3600.0;
    let w = mass_kg * G;
    let wb = battery_mass_kg * G;
    let common = usable * esp * efficiency / G;
    Ok(Breguet {
        endurance_s: common
            * Scalar::sqrt(density_kg_m3 * reference_area_m2 / 2.0)
            * Scalar::powf(cl, 1.5)
            / cd
            * wb
            / Scalar::powf(w, 1.5),
        range_m: common * cl / cd * wb / w,
        endurance_optimal_battery_fraction: 2.0 / 3.0,
        range_optimal_battery_fraction: 1.0,
    })
}
