use super::cell::{Cell, Saturation, SocEstimate};
use super::dynamics::{DynamicState, Dynamics};
use super::ecm::{EcmParams, EcmState, ToCutoff};
use super::model::AtState;
use crate::Real;
use crate::error::BatteryError;
use crate::math::Scalar;
use crate::solve::find_root;

/// `series × parallel` identical cells (27)(28): the pack voltage is `ns·V`, the pack
/// current `np·I`, the pack capacity `np·q`.
///
/// The cells are one of two kinds behind the one interface below, which missions, the
/// propulsion circuit and the bundle use alike:
/// - the Tremblay–Dessaint cell ([`Cell`]), with its polarization dynamics and
///   temperature ([`Dynamics`]) the static model's unless [`Pack::with_dynamics`] gives
///   them;
/// - the tabulated equivalent circuit ([`EcmParams`]), when
///   [`Pack::set_equivalent_circuit`] gives one: then it alone answers the voltage, the
///   steps and the cutoff, and the [`Cell`] only the ratings (its C-rate's current limit,
///   its mass).
///
/// The cells' state ([`DynamicState`], one cell's, all cells alike) is the caller's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pack {
    /// The cell.
    cell: Cell,
    /// Cells in series.
    series: u16,
    /// Cells in parallel.
    parallel: u16,
    dynamics: Dynamics<Real>,
    equivalent_circuit: Option<EcmParams<Real>>,
}

impl Pack {
    /// Storage to overwrite; not a pack.
    pub(crate) const EMPTY: Self = Self {
        cell: Cell::EMPTY,
        series: 0,
        parallel: 0,
        dynamics: Dynamics {
            polarization_ohm: 0.0,
            polarization_tau_s: 0.0,
            rc_ohm: [0.0; super::dynamics::RC_BRANCHES],
            rc_tau_s: [0.0; super::dynamics::RC_BRANCHES],
            heat_capacity_j_per_k: 0.0,
            thermal_resistance_k_per_w: 0.0,
        },
        equivalent_circuit: None,
    };

    /// `series` × `parallel` of `cell`, each at least 1.
    pub fn new(cell: Cell, series: u16, parallel: u16) -> Result<Self, BatteryError> {
        let mut p = Self::EMPTY;
        p.rebuild(cell, series, parallel, Dynamics::default())?;
        Ok(p)
    }

    /// Makes this storage the pack of `series × parallel` `cell`s with `dynamics`
    /// (validated), without an equivalent circuit: in place, so a bundle's reader never
    /// holds a second pack (and its room for the circuit's tables) on the stack.
    pub(crate) fn rebuild(
        &mut self,
        cell: Cell,
        series: u16,
        parallel: u16,
        dynamics: Dynamics<Real>,
    ) -> Result<(), BatteryError> {
        for (field, n) in [("series", series), ("parallel", parallel)] {
            if n == 0 {
                return Err(BatteryError::InvalidParameter {
                    field,
                    value: 0.0,
                    min: 1.0,
                    max: 65535.0,
                });
            }
        }
        dynamics.validate()?;
        self.cell = cell;
        self.series = series;
        self.parallel = parallel;
        self.dynamics = dynamics;
        self.equivalent_circuit = None;
        Ok(())
    }

    /// Gives the cells a tabulated equivalent circuit (validated), or takes it away.
    pub fn set_equivalent_circuit(
        &mut self,
        circuit: Option<&EcmParams<Real>>,
    ) -> Result<(), BatteryError> {
        if let Some(c) = circuit {
            c.validate()?;
        }
        self.equivalent_circuit = circuit.copied();
        Ok(())
    }

    /// Takes the equivalent circuit away, leaving the Tremblay cell.
    pub fn remove_equivalent_circuit(&mut self) -> Option<EcmParams<Real>> {
        self.equivalent_circuit.take()
    }

    /// Storage for an equivalent circuit read in place (a bundle's): validated by its
    /// reader.
    pub(crate) fn equivalent_circuit_storage(&mut self) -> &mut EcmParams<Real> {
        self.equivalent_circuit.insert(EcmParams::ZERO)
    }

    /// The cells' tabulated equivalent circuit, when they are that kind.
    pub fn equivalent_circuit(&self) -> Option<&EcmParams<Real>> {
        self.equivalent_circuit.as_ref()
    }

    /// The cells' cutoff voltage, V.
    pub fn cutoff_v(&self) -> Real {
        self.equivalent_circuit
            .as_ref()
            .map_or(self.cell.cutoff_v(), |e| e.cutoff_v)
    }

    /// The pack's rated capacity, A·h: what a state of charge is a fraction of.
    pub fn rated_capacity_ah(&self) -> Real {
        let cell = self
            .equivalent_circuit
            .as_ref()
            .map_or(self.cell.rated_capacity_ah(), |e| e.rated_capacity_ah());
        cell * Real::from(self.parallel)
    }

    /// Whether the cells have no state to step: a static Tremblay cell.
    pub fn is_static(&self) -> bool {
        self.equivalent_circuit.is_none() && self.dynamics.is_static()
    }

    /// The cells' temperature (K) the models use in the state `cell` at the ambient
    /// `ambient_k` (K): the state's when the cells heat themselves, else the ambient.
    pub fn cell_temperature_k(&self, cell: &DynamicState<Real>, ambient_k: Real) -> Real {
        match &self.equivalent_circuit {
            Some(e) => e.cell_temperature_k(&ecm_state(0.0, cell), ambient_k),
            None => self.dynamics.cell_temperature_k(cell, ambient_k),
        }
    }

    /// The same pack with its cells' dynamics (validated).
    pub fn with_dynamics(self, dynamics: Dynamics<Real>) -> Result<Self, BatteryError> {
        dynamics.validate()?;
        Ok(Self { dynamics, ..self })
    }

    /// The cells' dynamics (all zero: the static model).
    pub fn dynamics(&self) -> &Dynamics<Real> {
        &self.dynamics
    }

    /// The cell.
    pub fn cell(&self) -> &Cell {
        &self.cell
    }

    /// Cells in series.
    pub fn series(&self) -> u16 {
        self.series
    }

    /// Cells in parallel.
    pub fn parallel(&self) -> u16 {
        self.parallel
    }

    /// Per-cell current (A) for a pack current (A).
    pub fn cell_current_a(&self, pack_current_a: Real) -> Real {
        pack_current_a / Real::from(self.parallel)
    }

    /// Pack terminal voltage (V) at pack capacity used (A·h), pack current (A), temperature
    /// (K), the cells at rest (static model).
    pub fn voltage_v(
        &self,
        q_pack_ah: Real,
        pack_current_a: Real,
        temperature_k: Real,
    ) -> Result<Real, BatteryError> {
        if self.equivalent_circuit.is_some() {
            return self.voltage_in_state_v(
                q_pack_ah,
                pack_current_a,
                temperature_k,
                &DynamicState::rest(),
            );
        }
        self.terminal_v(
            q_pack_ah,
            pack_current_a,
            temperature_k,
            &Dynamics::default(),
            &DynamicState::rest(),
        )
    }

    /// Pack terminal voltage (V) as [`Pack::voltage_v`], with the cells in the dynamic
    /// state `cell` at the ambient temperature `ambient_k` (K): the cells' own temperature
    /// when they have one, less the overpotential the state holds.
    pub fn voltage_in_state_v(
        &self,
        q_pack_ah: Real,
        pack_current_a: Real,
        ambient_k: Real,
        cell: &DynamicState<Real>,
    ) -> Result<Real, BatteryError> {
        self.terminal_v(q_pack_ah, pack_current_a, ambient_k, &self.dynamics, cell)
    }

    // One body for both: the static model's overpotential is exactly 0, so its voltage is
    // the static equations' to the last bit, and the code is there once (flash).
    fn terminal_v(
        &self,
        q_pack_ah: Real,
        pack_current_a: Real,
        ambient_k: Real,
        d: &Dynamics<Real>,
        cell: &DynamicState<Real>,
    ) -> Result<Real, BatteryError> {
        self.at_state_with(q_pack_ah, ambient_k, d, cell)
            .voltage_v(pack_current_a)
    }

    /// The pack at capacity used `q_pack_ah` (A·h), ambient `ambient_k` (K) and dynamic
    /// state `cell`, for a search over the current: [`PackAt::voltage_v`] is
    /// [`Pack::voltage_in_state_v`] to the bit, without the temperature's and the
    /// charge's exponentials at every current tried.
    pub fn at_state<'a>(
        &'a self,
        q_pack_ah: Real,
        ambient_k: Real,
        cell: &'a DynamicState<Real>,
    ) -> PackAt<'a> {
        self.at_state_with(q_pack_ah, ambient_k, &self.dynamics, cell)
    }

    fn at_state_with<'a>(
        &'a self,
        q_pack_ah: Real,
        ambient_k: Real,
        d: &'a Dynamics<Real>,
        cell: &'a DynamicState<Real>,
    ) -> PackAt<'a> {
        let np = Real::from(self.parallel);
        let q = q_pack_ah / np;
        let cells = match &self.equivalent_circuit {
            Some(e) => {
                let s = ecm_state(q.to_f64(), cell);
                let t = e.cell_temperature_k(&s, ambient_k);
                let p = e.at(s.charge_used_ah, t);
                let [v1, v2] = cell.rc_v;
                CellsAt::Table {
                    circuit: e,
                    ocv_less_states_v: p.ocv_v - v1 - v2 - cell.hysteresis_v,
                    r0_ohm: p.r0_ohm,
                }
            }
            None => CellsAt::Tremblay {
                dynamics: d,
                cell,
                q_ah: q,
                at: self
                    .cell
                    .coefficients()
                    .at_state(q, d.cell_temperature_k(cell, ambient_k)),
            },
        };
        PackAt { pack: self, cells }
    }

    /// Advances the cells' dynamic state `cell` over `dt_s` (s) flown at the mean pack
    /// current `pack_current_a` (A), from pack capacity used `q_pack_ah` (A·h) at the
    /// step's start, at the ambient `ambient_k` (K). Nothing to do for static cells.
    pub fn advance(
        &self,
        cell: &mut DynamicState<Real>,
        q_pack_ah: Real,
        pack_current_a: Real,
        ambient_k: Real,
        dt_s: Real,
    ) {
        let np = Real::from(self.parallel);
        let i = pack_current_a / np;
        if let Some(e) = &self.equivalent_circuit {
            let mut s = ecm_state((q_pack_ah / np).to_f64(), cell);
            e.step(&mut s, i, ambient_k, dt_s);
            cell.rc_v = s.rc_v;
            cell.hysteresis_v = s.hysteresis_v;
            cell.temperature_k = s.temperature_k;
            return;
        }
        let d = &self.dynamics;
        if d.is_static() {
            return;
        }
        let c = self.cell.coefficients();
        let mut heat = 0.0;
        if d.is_thermal() {
            let t = d.cell_temperature_k(cell, ambient_k);
            let qmax = c.max_capacity_ah(i.max(0.0), t);
            heat = d.heat_w(c, cell, i, t, (q_pack_ah / np).min(qmax), qmax);
        }
        d.advance(c, cell, i, ambient_k, heat, dt_s);
    }

    /// Pack capacity (A·h) to the cells' cutoff at a constant pack current (A).
    pub fn capacity_to_cutoff_ah(
        &self,
        pack_current_a: Real,
        temperature_k: Real,
    ) -> Result<Real, BatteryError> {
        if self.equivalent_circuit.is_some() {
            let full = self.to_cutoff(0.0, &DynamicState::rest(), pack_current_a, temperature_k)?;
            return Ok(Real::of(full.charge_ah));
        }
        Ok(Real::from(self.parallel)
            * self
                .cell
                .capacity_to_cutoff_ah(self.cell_current_a(pack_current_a), temperature_k)?)
    }

    /// What the pack still delivers before its cells' cutoff from pack capacity used
    /// `q_pack_ah` (A·h) and the cells' state `cell`, at a constant pack current (A) and
    /// the ambient `ambient_k` (K): charge (A·h) and energy (W·h) of the pack, and time
    /// (s). The equivalent circuit's steps to the cutoff
    /// ([`EcmParams::to_cutoff`]), its branches, hysteresis and heating evolving; the
    /// Tremblay cell's closed form from rest (its dynamics settle within the first
    /// minutes of a long discharge), the energy by its own quadrature.
    pub fn to_cutoff(
        &self,
        q_pack_ah: Real,
        cell: &DynamicState<Real>,
        pack_current_a: Real,
        ambient_k: Real,
    ) -> Result<ToCutoff, BatteryError> {
        let (ns, np) = (f64::from(self.series), f64::from(self.parallel));
        let i = pack_current_a / Real::of(np);
        if !(i.is_finite() && i > 0.0) {
            return Err(BatteryError::InvalidParameter {
                field: "current_a",
                value: i,
                min: Real::MIN_POSITIVE,
                max: Real::INFINITY,
            });
        }
        let mut answer = match &self.equivalent_circuit {
            Some(e) => e.to_cutoff(&ecm_state(q_pack_ah.to_f64() / np, cell), i, ambient_k)?,
            None => {
                let t = self.dynamics.cell_temperature_k(cell, ambient_k);
                let q0 = q_pack_ah / Real::of(np);
                let (charge, energy_wh) = self.cell.to_cutoff_from_ah(q0, i, t)?;
                ToCutoff {
                    charge_ah: charge,
                    energy_wh,
                    time_s: charge * 3600.0 / i.to_f64(),
                    reached_cutoff: true,
                    held: super::ecm::Held::NONE,
                }
            }
        };
        answer.charge_ah *= np;
        answer.energy_wh *= np * ns;
        Ok(answer)
    }

    /// Pack capacity used (A·h) from a measured pack voltage (V) and current (A) at the
    /// cell temperature `temperature_k` (K), on the static model: the Tremblay cell's curve,
    /// or the table cell with its branches settled at that current
    /// ([`EcmParams::settled_v`]).
    pub fn capacity_used_from_voltage(
        &self,
        pack_voltage_v: Real,
        pack_current_a: Real,
        temperature_k: Real,
    ) -> Result<SocEstimate, BatteryError> {
        if let Some(e) = &self.equivalent_circuit {
            let i = self.cell_current_a(pack_current_a);
            return self.estimate_on_table(e, pack_voltage_v, temperature_k, |q| {
                e.settled_v(q, i, temperature_k).0
            });
        }
        self.capacity_used_from_curve(pack_voltage_v, pack_current_a, temperature_k)
    }

    /// [`Pack::capacity_used_from_voltage`] on the Tremblay cell's static curve, whatever
    /// else the pack has: for the estimator, which filters on that cell.
    pub(crate) fn capacity_used_from_curve(
        &self,
        pack_voltage_v: Real,
        pack_current_a: Real,
        temperature_k: Real,
    ) -> Result<SocEstimate, BatteryError> {
        self.estimate(
            pack_voltage_v,
            pack_current_a,
            temperature_k,
            &Dynamics::default(),
            &DynamicState::rest(),
        )
    }

    /// Pack capacity used (A·h) from a measured pack voltage (V) and current (A) with
    /// the cells in the dynamic state `cell` (stepped by [`Pack::advance`] with the
    /// measured current): the sag after a climb and the recovery after it are the
    /// overpotential's, not charge used. At the ambient `ambient_k` (K).
    pub fn capacity_used_from_voltage_in_state(
        &self,
        pack_voltage_v: Real,
        pack_current_a: Real,
        ambient_k: Real,
        cell: &DynamicState<Real>,
    ) -> Result<SocEstimate, BatteryError> {
        if let Some(e) = &self.equivalent_circuit {
            let i = self.cell_current_a(pack_current_a);
            let t = self.cell_temperature_k(cell, ambient_k);
            return self.estimate_on_table(e, pack_voltage_v, t, |q| {
                e.terminal_v(&ecm_state(q, cell), i, ambient_k).0
            });
        }
        let t = self.dynamics.cell_temperature_k(cell, ambient_k);
        self.estimate(pack_voltage_v, pack_current_a, t, &self.dynamics, cell)
    }

    /// The inverse on the equivalent circuit: a bracketed root on the charge used between
    /// full and the tables' empty end at the cell temperature `cell_temperature_k` (K) of
    /// the cell voltage `model(q)` (the terminal voltage falls with the charge used, the OCV
    /// being increasing in the state of charge), bounded at [`INVERSE_MAX_ITER`] steps.
    fn estimate_on_table(
        &self,
        e: &EcmParams<Real>,
        pack_voltage_v: Real,
        cell_temperature_k: Real,
        model: impl Fn(f64) -> Real,
    ) -> Result<SocEstimate, BatteryError> {
        if !pack_voltage_v.is_finite() {
            return Err(BatteryError::NonFiniteInput { field: "voltage_v" });
        }
        let np = Real::from(self.parallel);
        let v = pack_voltage_v / Real::from(self.series);
        let q_full = e.capacity_at_ah(cell_temperature_k).to_f64();
        let (q, saturation) = if v >= model(0.0) {
            (0.0, Saturation::Full)
        } else if v <= model(q_full) {
            (q_full, Saturation::Empty)
        } else {
            let q = find_root::<f64, BatteryError, _>(
                |q| Ok((model(q) - v).to_f64()),
                0.0,
                q_full,
                q_full * INVERSE_TOLERANCE,
                INVERSE_MAX_ITER,
            )?;
            (q, Saturation::None)
        };
        let rated = e.rated_capacity_ah().to_f64();
        Ok(SocEstimate {
            capacity_used_ah: Real::of(q) * np,
            state_of_charge: Real::of((1.0 - q / rated).clamp(0.0, 1.0)),
            saturation,
        })
    }

    fn estimate(
        &self,
        pack_voltage_v: Real,
        pack_current_a: Real,
        temperature_k: Real,
        dynamics: &Dynamics<Real>,
        cell: &DynamicState<Real>,
    ) -> Result<SocEstimate, BatteryError> {
        let ns = Real::from(self.series);
        let mut est = self.cell.capacity_used_from_voltage_in_state(
            pack_voltage_v / ns,
            self.cell_current_a(pack_current_a),
            temperature_k,
            dynamics,
            cell,
        )?;
        est.capacity_used_ah *= Real::from(self.parallel);
        Ok(est)
    }

    /// Pack mass of the cells alone, kg, when the cell mass is known.
    pub fn mass_kg(&self) -> Option<Real> {
        self.cell
            .mass_kg()
            .map(|m| m * Real::from(self.series) * Real::from(self.parallel))
    }
}

/// The equivalent circuit's voltage inverse: the charge to 1e-9 of the capacity (below
/// f32's resolution), in at most as many steps as a bisection to it would take.
const INVERSE_TOLERANCE: f64 = 1e-9;
const INVERSE_MAX_ITER: u32 = 40;

/// The equivalent circuit's state for a cell `charge_used_ah` (A·h) from full in the
/// dynamic state `s`.
fn ecm_state(charge_used_ah: f64, s: &DynamicState<Real>) -> EcmState<Real> {
    EcmState {
        charge_used_ah,
        rc_v: s.rc_v,
        hysteresis_v: s.hysteresis_v,
        temperature_k: s.temperature_k,
    }
}

/// See [`Pack::at_state`].
#[derive(Debug, Clone, Copy)]
pub struct PackAt<'a> {
    pack: &'a Pack,
    cells: CellsAt<'a>,
}

/// One cell's model at the state, whichever kind it is.
#[derive(Debug, Clone, Copy)]
enum CellsAt<'a> {
    Tremblay {
        dynamics: &'a Dynamics<Real>,
        cell: &'a DynamicState<Real>,
        /// Capacity used per cell, A·h.
        q_ah: Real,
        at: AtState<'a, Real>,
    },
    Table {
        circuit: &'a EcmParams<Real>,
        /// `OCV − v1 − v2 − h`, V: all but the series drop, which the current decides.
        ocv_less_states_v: Real,
        r0_ohm: Real,
    },
}

impl PackAt<'_> {
    /// Pack terminal voltage (V) at a pack current (A).
    pub fn voltage_v(&self, pack_current_a: Real) -> Result<Real, BatteryError> {
        let p = self.pack;
        let i = pack_current_a / Real::from(p.parallel);
        let v = match &self.cells {
            CellsAt::Tremblay {
                dynamics,
                cell,
                q_ah,
                at,
            } => {
                let (v, qmax) = at.voltage_v(i)?;
                v - dynamics.overpotential_v(cell, *q_ah, qmax)
            }
            CellsAt::Table {
                circuit,
                ocv_less_states_v,
                r0_ohm,
            } => {
                if !i.is_finite() {
                    return Err(BatteryError::NonFiniteInput { field: "current_a" });
                }
                ocv_less_states_v - circuit.series_v(*r0_ohm, i)
            }
        };
        Ok(Real::from(p.series) * v)
    }
}
