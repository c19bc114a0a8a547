//! The vehicle the performance and mission code fly: mass, reference geometry,
//! aerodynamics, the powertrain, and droppable payloads.

use crate::Real;
use crate::aero::Aerodynamics;
use crate::error::FlightError;
use crate::propulsion::Powertrain;
use heapless::{String, Vec};

/// Droppable payloads a vehicle can carry at most.
pub const MAX_PAYLOADS: usize = 8;

/// A named mass a mission segment can drop.
#[derive(Debug, Clone, PartialEq)]
pub struct Payload {
    pub name: String<24>,
    pub mass_kg: Real,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    /// Take-off mass including every payload, kg.
    pub mass_kg: Real,
    /// Reference (planform) area, m².
    pub reference_area_m2: Real,
    pub span_m: Real,
    /// Mean aerodynamic chord, m: the Reynolds-number length.
    pub mac_m: Real,
    pub aero: Aerodynamics,
    pub powertrain: Powertrain,
    pub payloads: Vec<Payload, MAX_PAYLOADS>,
}

impl Vehicle {
    pub fn validated(self) -> Result<Self, FlightError> {
        for (field, value, min, max) in [
            ("mass_kg", self.mass_kg, 0.01, 1000.0),
            ("reference_area_m2", self.reference_area_m2, 1e-3, 100.0),
            ("span_m", self.span_m, 0.01, 100.0),
            ("mac_m", self.mac_m, 1e-3, 20.0),
        ] {
            if !(value.is_finite() && value >= min && value <= max) {
                return Err(FlightError::InvalidParameter {
                    field,
                    value,
                    min,
                    max,
                });
            }
        }
        let payload: Real = self.payloads.iter().map(|p| p.mass_kg).sum();
        if !(payload >= 0.0 && payload < self.mass_kg) {
            return Err(FlightError::InvalidParameter {
                field: "payloads mass_kg",
                value: payload,
                min: 0.0,
                max: self.mass_kg,
            });
        }
        Ok(Self {
            aero: self.aero.validated()?,
            ..self
        })
    }

    pub fn aspect_ratio(&self) -> Real {
        self.span_m * self.span_m / self.reference_area_m2
    }

    /// Index of the payload with this name.
    pub fn payload_index(&self, name: &str) -> Option<usize> {
        self.payloads.iter().position(|p| p.name.as_str() == name)
    }
}
