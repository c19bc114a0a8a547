use super::dynamics::{DynamicState, Dynamics};
use super::model::Coefficients;
use crate::Real;
use crate::error::{BatteryError, BundleError};
use crate::math::Scalar;
use crate::solve::find_root;
use crate::table::bundle::BundleKind;
use crate::table::read::Reader;
use serde::{Deserialize, Serialize};

/// Everything that defines a cell, as written in a cell TOML file (`tables/cells/`).
/// Names follow the symbols of MODELS §2 and end in their unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellParams {
    /// Constant voltage `E0`, V.
    pub e0_v: Real,
    /// Cutoff voltage `Vco`, V: the cell is discharged when its terminal voltage reaches it.
    pub cutoff_v: Real,
    /// Rated capacity `Q0` (the model's maximum capacity at the rated current), A·h.
    pub capacity_ah: Real,
    /// Polarization constant `K0` at the reference temperature, V.
    pub k0_v: Real,
    /// Exponential-zone amplitude `A`, V.
    pub a_v: Real,
    /// Exponential-zone rate `B`, 1/(A·h).
    pub b_per_ah: Real,
    /// Linear slope `C`, V/(A·h).
    #[serde(default)]
    pub c_v_per_ah: Real,
    /// Internal resistance `R0` at the reference temperature, Ω; when absent it is
    /// estimated from the C rating by (60).
    #[serde(default)]
    pub r0_ohm: Option<Real>,
    /// Maximum continuous discharge rate (the "C rating"), 1/h, of the nominal capacity.
    pub c_rating_per_h: Real,
    /// Nominal (datasheet) capacity, A·h: what a C-rate refers to. `Q0` when absent; a
    /// fitted `Q0` is the model's maximum capacity, a little above the datasheet's.
    #[serde(default)]
    pub nominal_capacity_ah: Option<Real>,
    /// Peukert exponent `p` (1 = no Peukert effect).
    #[serde(default = "one")]
    pub peukert_p: Real,
    /// Rated discharge time `H`, h.
    #[serde(default = "one")]
    pub rated_time_h: Real,
    /// Reference temperature `T0`, K.
    #[serde(default = "room_k")]
    pub reference_temperature_k: Real,
    /// Arrhenius constant of the polarization `α`, K (0: no temperature effect).
    #[serde(default)]
    pub alpha_k: Real,
    /// Arrhenius constant of the resistance `β`, K.
    #[serde(default)]
    pub beta_k: Real,
    /// Capacity change with temperature `γ`, A·h/K.
    #[serde(default)]
    pub gamma_ah_per_k: Real,
    /// Change of `E0` with temperature, V/K (the Simulink thermal model's reversible
    /// voltage coefficient): `E0(T) = E0 + δ·(T − T0)`.
    #[serde(default)]
    pub e0_v_per_k: Real,
    /// Nominal voltage, V (for the mass estimate); `E0` when absent.
    #[serde(default)]
    pub nominal_v: Option<Real>,
    /// Cell mass, kg; when absent it comes from the specific energy (29).
    #[serde(default)]
    pub mass_kg: Option<Real>,
    /// Specific energy, W·h/kg, used for the mass when `mass_kg` is absent.
    #[serde(default)]
    pub specific_energy_wh_per_kg: Option<Real>,
    /// Ageing: fraction of the rated capacity and C rating lost per cycle.
    #[serde(default)]
    pub capacity_loss_per_cycle: Real,
    /// Ageing: charge–discharge cycles the cell has seen.
    #[serde(default)]
    pub cycles: Real,
}

fn one() -> Real {
    1.0
}

fn room_k() -> Real {
    298.15
}

impl CellParams {
    /// A cell from the terms every cell needs, with every optional term at its
    /// neutral default: no linear slope, resistance from (60), no Peukert, temperature or
    /// ageing effect, 1 h rated time, 25 °C reference, no mass data.
    pub const fn basic(
        e0_v: Real,
        cutoff_v: Real,
        capacity_ah: Real,
        k0_v: Real,
        a_v: Real,
        b_per_ah: Real,
        c_rating_per_h: Real,
    ) -> Self {
        Self {
            e0_v,
            cutoff_v,
            capacity_ah,
            k0_v,
            a_v,
            b_per_ah,
            c_v_per_ah: 0.0,
            r0_ohm: None,
            c_rating_per_h,
            nominal_capacity_ah: None,
            peukert_p: 1.0,
            rated_time_h: 1.0,
            reference_temperature_k: 298.15,
            alpha_k: 0.0,
            beta_k: 0.0,
            gamma_ah_per_k: 0.0,
            e0_v_per_k: 0.0,
            nominal_v: None,
            mass_kg: None,
            specific_energy_wh_per_kg: None,
            capacity_loss_per_cycle: 0.0,
            cycles: 0.0,
        }
    }
}

impl CellParams {
    /// Reads one from a bundle payload, field by field in the order declared above
    /// (postcard's layout of the serde derive; the load round-trip tests keep them in step).
    pub(crate) fn read(r: &mut Reader<'_>) -> Result<Self, BundleError> {
        Ok(Self {
            e0_v: r.real()?,
            cutoff_v: r.real()?,
            capacity_ah: r.real()?,
            k0_v: r.real()?,
            a_v: r.real()?,
            b_per_ah: r.real()?,
            c_v_per_ah: r.real()?,
            r0_ohm: r.opt_real()?,
            c_rating_per_h: r.real()?,
            nominal_capacity_ah: r.opt_real()?,
            peukert_p: r.real()?,
            rated_time_h: r.real()?,
            reference_temperature_k: r.real()?,
            alpha_k: r.real()?,
            beta_k: r.real()?,
            gamma_ah_per_k: r.real()?,
            e0_v_per_k: r.real()?,
            nominal_v: r.opt_real()?,
            mass_kg: r.opt_real()?,
            specific_energy_wh_per_kg: r.opt_real()?,
            capacity_loss_per_cycle: r.real()?,
            cycles: r.real()?,
        })
    }
}

impl BundleKind for CellParams {
    const KIND: u16 = 1;
}

/// Saturation of an inverse (voltage → capacity used) lookup.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Saturation {
    /// The voltage lies on the model's curve.
    None,
    /// The voltage is above the full cell's: reported as full.
    Full,
    /// The voltage is below the curve's usable end: reported as empty.
    Empty,
}

/// The result of an on-board state-of-charge estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SocEstimate {
    /// Capacity already used, A·h.
    pub capacity_used_ah: Real,
    /// `1 − q/Q0` with `Q0` the rated capacity after ageing, in [0, 1].
    pub state_of_charge: Real,
    /// Whether the voltage was beyond the curve's ends, and which.
    pub saturation: Saturation,
}

/// A validated cell. Construction checks every parameter's range; afterwards every
/// query either returns a finite value or a [`BatteryError`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// The parameters it was made from.
    params: CellParams,
    coeffs: Coefficients<Real>,
    c_rating_per_h: Real,
    /// Ageing's fraction of the rated capacity left.
    derate: Real,
}

/// Iteration cap of the inverse and cutoff searches; Illinois converges in about ten.
const MAX_ITER: u32 = 80;

/// `value` if it is finite and in `[min, max]`, else the error naming `field`.
#[inline(always)]
fn check(field: &'static str, value: Real, min: Real, max: Real) -> Result<Real, BatteryError> {
    crate::error::in_range(field, value, min, max)
}

impl Cell {
    /// Storage to overwrite; not a cell (every parameter zero).
    pub(crate) const EMPTY: Self = Self {
        params: CellParams {
            e0_v: 0.0,
            cutoff_v: 0.0,
            capacity_ah: 0.0,
            k0_v: 0.0,
            a_v: 0.0,
            b_per_ah: 0.0,
            c_v_per_ah: 0.0,
            r0_ohm: None,
            c_rating_per_h: 0.0,
            nominal_capacity_ah: None,
            peukert_p: 0.0,
            rated_time_h: 0.0,
            reference_temperature_k: 0.0,
            alpha_k: 0.0,
            beta_k: 0.0,
            gamma_ah_per_k: 0.0,
            e0_v_per_k: 0.0,
            nominal_v: None,
            mass_kg: None,
            specific_energy_wh_per_kg: None,
            capacity_loss_per_cycle: 0.0,
            cycles: 0.0,
        },
        coeffs: Coefficients {
            e0: 0.0,
            k0: 0.0,
            a: 0.0,
            b: 0.0,
            c: 0.0,
            r0: 0.0,
            q0: 0.0,
            p: 0.0,
            h: 0.0,
            t0: 0.0,
            alpha: 0.0,
            beta: 0.0,
            gamma: 0.0,
            e0_t: 0.0,
        },
        c_rating_per_h: 0.0,
        derate: 0.0,
    };

    /// The cell of `params`, every parameter checked against its range.
    pub fn new(params: CellParams) -> Result<Self, BatteryError> {
        let p = &params;
        let e0 = check("e0_v", p.e0_v, 0.1, 10.0)?;
        let cutoff = check("cutoff_v", p.cutoff_v, 0.05, e0)?;
        let q0_rated = check("capacity_ah", p.capacity_ah, 1e-4, 1000.0)?;
        let k0 = check("k0_v", p.k0_v, 0.0, 10.0)?;
        let a = check("a_v", p.a_v, 0.0, 10.0)?;
        let b = check("b_per_ah", p.b_per_ah, 0.0, 1e5)?;
        let c = check("c_v_per_ah", p.c_v_per_ah, 0.0, 1e3)?;
        let c_rating = check("c_rating_per_h", p.c_rating_per_h, 1e-3, 1e3)?;
        let peukert = check("peukert_p", p.peukert_p, 1.0, 2.0)?;
        let h = check("rated_time_h", p.rated_time_h, 1e-3, 1e3)?;
        let t0 = check(
            "reference_temperature_k",
            p.reference_temperature_k,
            200.0,
            400.0,
        )?;
        let alpha = check("alpha_k", p.alpha_k, 0.0, 2e4)?;
        let beta = check("beta_k", p.beta_k, 0.0, 2e4)?;
        let gamma = check(
            "gamma_ah_per_k",
            p.gamma_ah_per_k,
            -0.1 * q0_rated,
            0.1 * q0_rated,
        )?;
        let e0_t = check("e0_v_per_k", p.e0_v_per_k, -0.01, 0.01)?;
        let loss = check(
            "capacity_loss_per_cycle",
            p.capacity_loss_per_cycle,
            0.0,
            0.1,
        )?;
        let cycles = check("cycles", p.cycles, 0.0, 1e6)?;
        if let Some(q) = p.nominal_capacity_ah {
            check("nominal_capacity_ah", q, 1e-4, 1000.0)?;
        }
        if let Some(v) = p.nominal_v {
            check("nominal_v", v, cutoff, 10.0)?;
        }
        if let Some(m) = p.mass_kg {
            check("mass_kg", m, 1e-4, 100.0)?;
        }
        if let Some(e) = p.specific_energy_wh_per_kg {
            check("specific_energy_wh_per_kg", e, 1.0, 2000.0)?;
        }
        // Ageing derates the rated capacity and the C rating alike (thesis A.4).
        let derate = 1.0 - loss * cycles;
        if derate < 0.05 {
            return Err(BatteryError::WornOut);
        }
        let q0 = q0_rated * derate;
        let c_rating_per_h = c_rating * derate;
        let r0 = match p.r0_ohm {
            // A given resistance grows as the cell ages the way estimate (60) does.
            Some(r) => check("r0_ohm", r, 1e-6, 100.0)? / (derate * derate),
            // (60): at its rated maximum current the full cell sags from E0 to cutoff.
            None => {
                let nominal = p.nominal_capacity_ah.unwrap_or(q0_rated) * derate;
                (e0 - cutoff) / (nominal * c_rating_per_h)
            }
        };
        let coeffs = Coefficients {
            e0,
            k0,
            a,
            b,
            c,
            r0,
            q0,
            p: peukert,
            h,
            t0,
            alpha,
            beta,
            gamma,
            e0_t,
        };
        Ok(Self {
            params,
            coeffs,
            c_rating_per_h,
            derate,
        })
    }

    /// The parameters it was made from.
    pub fn params(&self) -> &CellParams {
        &self.params
    }

    /// The model's coefficients, derived once from the parameters.
    pub fn coefficients(&self) -> &Coefficients<Real> {
        &self.coeffs
    }

    /// Cutoff voltage, V.
    pub fn cutoff_v(&self) -> Real {
        self.params.cutoff_v
    }

    /// Rated capacity after ageing, A·h.
    pub fn rated_capacity_ah(&self) -> Real {
        self.coeffs.q0
    }

    /// Nominal capacity after ageing, A·h: the capacity a C-rate refers to.
    pub fn nominal_capacity_ah(&self) -> Real {
        self.params
            .nominal_capacity_ah
            .map_or(self.coeffs.q0, |q| q * self.derate)
    }

    /// Maximum continuous discharge current after ageing, A.
    pub fn max_current_a(&self) -> Real {
        self.c_rating_per_h * self.nominal_capacity_ah()
    }

    /// Internal resistance at the reference temperature (given, or from (60)), Ω.
    pub fn r0_ohm(&self) -> Real {
        self.coeffs.r0
    }

    /// Cell mass, kg: as given, or `Q0·Vnom/esp` (29), or `None` when neither is known.
    pub fn mass_kg(&self) -> Option<Real> {
        let p = &self.params;
        p.mass_kg.or_else(|| {
            p.specific_energy_wh_per_kg
                .map(|esp| p.capacity_ah * p.nominal_v.unwrap_or(p.e0_v) / esp)
        })
    }

    /// Terminal voltage (V) at capacity used (A·h), discharge current (A) and
    /// temperature (K).
    pub fn voltage_v(
        &self,
        q_ah: Real,
        current_a: Real,
        temperature_k: Real,
    ) -> Result<Real, BatteryError> {
        self.coeffs.voltage_v(q_ah, current_a, temperature_k)
    }

    /// Maximum capacity at a current (A) and temperature (K), A·h.
    pub fn max_capacity_ah(
        &self,
        current_a: Real,
        temperature_k: Real,
    ) -> Result<Real, BatteryError> {
        // Evaluating the full cell validates the inputs.
        self.voltage_v(0.0, current_a, temperature_k)?;
        Ok(self.coeffs.max_capacity_ah(current_a, temperature_k))
    }

    /// Capacity (A·h) delivered at a constant current (A) and temperature (K) before the
    /// terminal voltage falls to `end_voltage_v` (V), e.g. the cutoff or a multiple of it.
    pub fn capacity_to_voltage_ah(
        &self,
        end_voltage_v: Real,
        current_a: Real,
        temperature_k: Real,
    ) -> Result<Real, BatteryError> {
        let op = self.coeffs.at(current_a, temperature_k)?;
        let full = op.voltage_v(0.0)?;
        if full <= end_voltage_v {
            return Err(BatteryError::BelowCutoffWhenFull {
                voltage_v: full,
                cutoff_v: end_voltage_v,
            });
        }
        let end = op.usable_end_ah();
        if op.voltage_v(end)? > end_voltage_v {
            return Ok(end);
        }
        find_root(
            |q| Ok(op.voltage_v(q)? - end_voltage_v),
            0.0,
            end,
            end * 1e-6,
            MAX_ITER,
        )
    }

    /// Capacity (A·h) delivered to the cutoff voltage at a constant current and temperature.
    pub fn capacity_to_cutoff_ah(
        &self,
        current_a: Real,
        temperature_k: Real,
    ) -> Result<Real, BatteryError> {
        self.capacity_to_voltage_ah(self.params.cutoff_v, current_a, temperature_k)
    }

    /// Energy (W·h) delivered to the cutoff at a constant current and temperature:
    /// `I·∫V dt = ∫V dq`, by composite Simpson over 128 intervals.
    pub fn energy_to_cutoff_wh(
        &self,
        current_a: Real,
        temperature_k: Real,
    ) -> Result<Real, BatteryError> {
        Ok(Real::of(
            self.to_cutoff_from_ah(0.0, current_a, temperature_k)?.1,
        ))
    }

    /// Charge (A·h) and energy (W·h) the cell still delivers from capacity used `q0_ah`
    /// to its cutoff at a constant current (A) and temperature (K), on the static curve:
    /// the energy `∫V dq` by composite Simpson over 128 intervals, summed in f64.
    pub fn to_cutoff_from_ah(
        &self,
        q0_ah: Real,
        current_a: Real,
        temperature_k: Real,
    ) -> Result<(f64, f64), BatteryError> {
        const N: u32 = 128;
        let q_end = self.capacity_to_cutoff_ah(current_a, temperature_k)?;
        let op = self.coeffs.at(current_a, temperature_k)?;
        let dq = (q_end - q0_ah).max(0.0) / N as Real;
        let mut sum = 0.0f64;
        for k in 0..=N {
            let w = match k {
                0 | N => 1.0,
                k if k % 2 == 1 => 4.0,
                _ => 2.0,
            };
            let q = (q0_ah + k as Real * dq).min(q_end);
            sum += w * op.voltage_v(q)?.to_f64();
        }
        Ok((dq.to_f64() * f64::from(N), sum * dq.to_f64() / 3.0))
    }

    /// Capacity used (A·h) from a measured terminal voltage (V) at a current (A) and
    /// temperature (K): the on-board inverse. A voltage above the full cell's reads as
    /// full, one below the usable end as empty (flagged in `saturation`).
    pub fn capacity_used_from_voltage(
        &self,
        voltage_v: Real,
        current_a: Real,
        temperature_k: Real,
    ) -> Result<SocEstimate, BatteryError> {
        self.capacity_used_from_voltage_in_state(
            voltage_v,
            current_a,
            temperature_k,
            &Dynamics::default(),
            &DynamicState::rest(),
        )
    }

    /// The inverse as [`Cell::capacity_used_from_voltage`], the cell's `dynamics` in the
    /// state `state`: the voltage searched for is the one the model gives with that
    /// overpotential, so a sag the state explains is not read as charge used. At the
    /// cell's temperature `temperature_k` (K).
    pub fn capacity_used_from_voltage_in_state(
        &self,
        voltage_v: Real,
        current_a: Real,
        temperature_k: Real,
        dynamics: &Dynamics<Real>,
        state: &DynamicState<Real>,
    ) -> Result<SocEstimate, BatteryError> {
        if !voltage_v.is_finite() {
            return Err(BatteryError::NonFiniteInput { field: "voltage_v" });
        }
        let op = self.coeffs.at(current_a, temperature_k)?;
        let qmax = op.max_capacity_ah;
        let model = |q: Real| -> Result<Real, BatteryError> {
            Ok(op.voltage_v(q)? - dynamics.overpotential_v(state, q, qmax))
        };
        let full = model(0.0)?;
        let end = op.usable_end_ah();
        let (q, saturation) = if voltage_v >= full {
            (0.0, Saturation::Full)
        } else if voltage_v <= model(end)? {
            (end, Saturation::Empty)
        } else {
            let q = find_root::<Real, BatteryError, _>(
                |q| Ok(model(q)? - voltage_v),
                0.0,
                end,
                end * 1e-6,
                MAX_ITER,
            )?;
            (q, Saturation::None)
        };
        let soc = (1.0 - q / self.coeffs.q0).clamp(0.0, 1.0);
        Ok(SocEstimate {
            capacity_used_ah: q,
            state_of_charge: soc,
            saturation,
        })
    }
}
