use super::{AeroPoint, Flight, G, aero_point, conditions};
use crate::Real;
use crate::error::FlightError;
use crate::math::Scalar;
use crate::propulsion::CircuitState;
use crate::vehicle::VehicleOf;

/// Two of turn rate (rad/s), radius (m), airspeed (m/s) and load factor fix a level turn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TurnSpec {
    /// Turn rate and radius given.
    RateRadius {
        /// Turn rate, rad/s.
        rate_rad_s: Real,
        /// Turn radius, m.
        radius_m: Real,
    },
    /// Turn rate and airspeed given.
    RateSpeed {
        /// Turn rate, rad/s.
        rate_rad_s: Real,
        /// True airspeed, m/s.
        airspeed_m_s: Real,
    },
    /// Turn rate and load factor given.
    RateLoad {
        /// Turn rate, rad/s.
        rate_rad_s: Real,
        /// Load factor, lift over weight.
        load_factor: Real,
    },
    /// Radius and airspeed given.
    RadiusSpeed {
        /// Turn radius, m.
        radius_m: Real,
        /// True airspeed, m/s.
        airspeed_m_s: Real,
    },
    /// Radius and load factor given.
    RadiusLoad {
        /// Turn radius, m.
        radius_m: Real,
        /// Load factor, lift over weight.
        load_factor: Real,
    },
    /// Airspeed and load factor given.
    SpeedLoad {
        /// True airspeed, m/s.
        airspeed_m_s: Real,
        /// Load factor, lift over weight.
        load_factor: Real,
    },
}

/// A level turn's geometry: `V = ω·R`, `V·ω = g·√(n² − 1)`, `n = 1/cos φ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn {
    /// True airspeed, m/s.
    pub airspeed_m_s: Real,
    /// Load factor, lift over weight.
    pub load_factor: Real,
    /// Turn rate, rad/s.
    pub rate_rad_s: Real,
    /// Turn radius, m.
    pub radius_m: Real,
    /// Bank angle, rad.
    pub bank_rad: Real,
}

fn positive(field: &'static str, v: Real) -> Result<Real, FlightError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(FlightError::InvalidParameter {
            field,
            value: v,
            min: 0.0,
            max: Real::MAX,
        })
    }
}

impl TurnSpec {
    /// The whole turn from the two quantities given, or why they do not make one.
    pub fn resolve(self) -> Result<Turn, FlightError> {
        // `s` = √(n² − 1) = V·ω/g.
        let from_load = |n: Real| -> Result<Real, FlightError> {
            if n.is_finite() && n > 1.0 {
                Ok(Scalar::sqrt(n * n - 1.0))
            } else {
                Err(FlightError::ImpossibleTurn)
            }
        };
        let (v, w) = match self {
            TurnSpec::RateRadius {
                rate_rad_s,
                radius_m,
            } => {
                let w = positive("rate_rad_s", rate_rad_s)?;
                (w * positive("radius_m", radius_m)?, w)
            }
            TurnSpec::RateSpeed {
                rate_rad_s,
                airspeed_m_s,
            } => (
                positive("airspeed_m_s", airspeed_m_s)?,
                positive("rate_rad_s", rate_rad_s)?,
            ),
            TurnSpec::RateLoad {
                rate_rad_s,
                load_factor,
            } => {
                let w = positive("rate_rad_s", rate_rad_s)?;
                (G * from_load(load_factor)? / w, w)
            }
            TurnSpec::RadiusSpeed {
                radius_m,
                airspeed_m_s,
            } => {
                let v = positive("airspeed_m_s", airspeed_m_s)?;
                (v, v / positive("radius_m", radius_m)?)
            }
            TurnSpec::RadiusLoad {
                radius_m,
                load_factor,
            } => {
                let r = positive("radius_m", radius_m)?;
                let v = Scalar::sqrt(G * r * from_load(load_factor)?);
                (v, v / r)
            }
            TurnSpec::SpeedLoad {
                airspeed_m_s,
                load_factor,
            } => {
                let v = positive("airspeed_m_s", airspeed_m_s)?;
                (v, G * from_load(load_factor)? / v)
            }
        };
        let s = v * w / G;
        let load_factor = Scalar::sqrt(1.0 + s * s);
        Ok(Turn {
            airspeed_m_s: v,
            load_factor,
            rate_rad_s: w,
            radius_m: v / w,
            bank_rad: Scalar::atan2(s, 1.0),
        })
    }
}

/// A steady level turn: `L = n·W`, `T = D`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnState {
    /// The turn's geometry.
    pub turn: Turn,
    /// The aerodynamic point at the turn's lift.
    pub aero: AeroPoint,
    /// The propulsion circuit at the thrust that holds it.
    pub circuit: CircuitState,
}

/// The level turn `spec` describes, flown by `v` in `f`'s air: the lift `n·W` and the
/// thrust that balances the drag.
pub fn steady_turn<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    spec: TurnSpec,
) -> Result<TurnState, FlightError> {
    let turn = spec.resolve()?;
    let air = f.air()?;
    let aero = aero_point(
        v,
        f,
        &air,
        turn.airspeed_m_s,
        turn.load_factor * f.weight_n(),
        false,
    )?;
    let circuit = v
        .powertrain
        .solve_thrust(aero.drag_n, &conditions(f, &air, turn.airspeed_m_s))?;
    Ok(TurnState {
        turn,
        aero,
        circuit,
    })
}
