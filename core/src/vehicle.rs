//! The vehicle the performance and mission code fly: mass, reference geometry,
//! aerodynamics, the powertrain, and droppable payloads.

use crate::Real;
use crate::aero::Aerodynamics;
use crate::battery::{Cell, CellParams, Dynamics, EcmParams, Pack};
use crate::error::{BundleError, FlightError, LoadError};
use crate::propulsion::DriveOf;
use crate::propulsion::PowertrainOf;
use crate::propulsion::PropellerMapOf;
use crate::propulsion::{Esc, Gearbox, MAP_ADVANCE_RATIOS, MAP_SPEEDS, Motor, Wire};
use crate::table::bundle::{BundleKind, FORMAT_VERSION, versioned_payload_of};
use crate::table::read::Reader;
use heapless::{String, Vec};
use serde::{Deserialize, Serialize};

/// Droppable payloads a vehicle can carry at most.
pub const MAX_PAYLOADS: usize = 8;

/// A named mass a mission segment can drop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Payload {
    /// Its name, as a mission's `drop_payload` names it.
    pub name: String<24>,
    /// Its mass, kg.
    pub mass_kg: Real,
}

/// What a vehicle is made of, as plain data: [`Vehicle::new`] checks it and makes the
/// [`Vehicle`] the performance and mission code fly.
#[derive(Debug, Clone, PartialEq)]
pub struct VehiclePartsOf<const NJ: usize, const NR: usize> {
    /// Take-off mass including every payload, kg.
    pub mass_kg: Real,
    /// Centre of gravity in the body frame (x aft, y starboard, z up from the root
    /// leading edge), m.
    pub cg_m: [Real; 3],
    /// Reference (planform) area, m².
    pub reference_area_m2: Real,
    /// Span, m.
    pub span_m: Real,
    /// Mean aerodynamic chord, m: the Reynolds-number length.
    pub mac_m: Real,
    /// The aerodynamic tables.
    pub aero: Aerodynamics,
    /// The pack and the drives.
    pub powertrain: PowertrainOf<NJ, NR>,
    /// What a mission may drop.
    pub payloads: Vec<Payload, MAX_PAYLOADS>,
}

/// The parts of a [`Vehicle`].
pub type VehicleParts = VehiclePartsOf<MAP_ADVANCE_RATIOS, MAP_SPEEDS>;

/// A vehicle whose every part was checked: only [`Vehicle::new`] (and a bundle's
/// [`VehicleSpec::build`]) make one, and its fields are read through methods, so nothing
/// out of range reaches the models.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleOf<const NJ: usize, const NR: usize> {
    pub(crate) mass_kg: Real,
    pub(crate) cg_m: [Real; 3],
    pub(crate) reference_area_m2: Real,
    pub(crate) span_m: Real,
    pub(crate) mac_m: Real,
    pub(crate) aero: Aerodynamics,
    pub(crate) powertrain: PowertrainOf<NJ, NR>,
    pub(crate) payloads: Vec<Payload, MAX_PAYLOADS>,
}

/// A vehicle whose propeller map has the default capacity ([`MAP_ADVANCE_RATIOS`] × [`MAP_SPEEDS`]); [`VehicleOf`] for another.
pub type Vehicle = VehicleOf<MAP_ADVANCE_RATIOS, MAP_SPEEDS>;

impl<const NJ: usize, const NR: usize> VehicleOf<NJ, NR> {
    /// Checks mass, geometry, payloads and the aerodynamics against their ranges.
    pub fn new(p: VehiclePartsOf<NJ, NR>) -> Result<Self, FlightError> {
        let v = Self {
            mass_kg: p.mass_kg,
            cg_m: p.cg_m,
            reference_area_m2: p.reference_area_m2,
            span_m: p.span_m,
            mac_m: p.mac_m,
            aero: p.aero,
            powertrain: p.powertrain,
            payloads: p.payloads,
        };
        v.check()?;
        Ok(v)
    }

    /// A vehicle read from a bundle, returned by value: for hosts. On a small stack
    /// read it into a [`VehicleStore`] the caller owns.
    pub fn from_bundle(bundle: &[u8]) -> Result<Self, LoadError> {
        let mut v = Self::empty();
        v.read_bundle(bundle)?;
        Ok(v)
    }

    const fn empty() -> Self {
        Self {
            mass_kg: 0.0,
            cg_m: [0.0; 3],
            reference_area_m2: 0.0,
            span_m: 0.0,
            mac_m: 0.0,
            aero: Aerodynamics::empty(),
            powertrain: PowertrainOf::empty(),
            payloads: Vec::new(),
        }
    }

    /// Reads a [`VehicleSpec`] bundle into this storage, each table into the table
    /// already here, checking every part as [`Vehicle::new`] does. On an error the
    /// contents are partly overwritten: callers keep them from use ([`VehicleStore`]).
    fn read_bundle(&mut self, bundle: &[u8]) -> Result<(), LoadError> {
        let (version, payload) = versioned_payload_of(bundle, VEHICLE_KIND)?;
        let mut r = Reader::new(payload);
        self.mass_kg = r.real()?;
        self.cg_m = [r.real()?, r.real()?, r.real()?];
        self.reference_area_m2 = r.real()?;
        self.span_m = r.real()?;
        self.mac_m = r.real()?;
        self.aero.read_into(&mut r)?;
        self.powertrain.read_into(&mut r)?;
        self.payloads.clear();
        for _ in 0..r.seq_len()? {
            let payload = Payload {
                name: r.string()?,
                mass_kg: r.real()?,
            };
            self.payloads
                .push(payload)
                .map_err(|_| FlightError::CapacityExceeded)?;
        }
        let pack = &mut self.powertrain.pack;
        if version >= 4 && r.some()? {
            let circuit = pack.equivalent_circuit_storage();
            circuit.read_into(&mut r)?;
            if version == 4 && !circuit.one_capacity() {
                // Format 4 read the OCV on each temperature's own capacity: this cell
                // would read differently now, and silently.
                return Err(BundleError::UnsupportedVersion {
                    found: version,
                    oldest: FORMAT_VERSION,
                    newest: FORMAT_VERSION,
                }
                .into());
            }
        } else {
            pack.remove_equivalent_circuit();
        }
        r.finish()?;
        Ok(self.check()?)
    }

    fn check(&self) -> Result<(), FlightError> {
        for (field, value, min, max) in [
            ("mass_kg", self.mass_kg, 0.01, 1000.0),
            ("reference_area_m2", self.reference_area_m2, 1e-3, 100.0),
            ("span_m", self.span_m, 0.01, 100.0),
            ("mac_m", self.mac_m, 1e-3, 20.0),
        ] {
            FlightError::check(field, value, min, max)?;
        }
        let payload: Real = self.payloads.iter().map(|x| x.mass_kg).sum();
        if !(payload >= 0.0 && payload < self.mass_kg) {
            return Err(FlightError::InvalidParameter {
                field: "payloads mass_kg",
                value: payload,
                min: 0.0,
                max: self.mass_kg,
            });
        }
        self.aero.check()
    }

    /// The parts, to change and check again (`Vehicle::new(v.parts())`).
    pub fn parts(&self) -> VehiclePartsOf<NJ, NR> {
        VehiclePartsOf {
            mass_kg: self.mass_kg,
            cg_m: self.cg_m,
            reference_area_m2: self.reference_area_m2,
            span_m: self.span_m,
            mac_m: self.mac_m,
            aero: self.aero.clone(),
            powertrain: self.powertrain.clone(),
            payloads: self.payloads.clone(),
        }
    }

    /// Take-off mass including every payload, kg.
    pub fn mass_kg(&self) -> Real {
        self.mass_kg
    }

    /// Centre of gravity (x aft, y starboard, z up from the root leading edge), m.
    pub fn cg_m(&self) -> [Real; 3] {
        self.cg_m
    }

    /// Reference (planform) area, m².
    pub fn reference_area_m2(&self) -> Real {
        self.reference_area_m2
    }

    /// Span, m.
    pub fn span_m(&self) -> Real {
        self.span_m
    }

    /// Mean aerodynamic chord, m.
    pub fn mac_m(&self) -> Real {
        self.mac_m
    }

    /// The aerodynamic tables.
    pub fn aero(&self) -> &Aerodynamics {
        &self.aero
    }

    /// The pack and the drives.
    pub fn powertrain(&self) -> &PowertrainOf<NJ, NR> {
        &self.powertrain
    }

    /// What a mission may drop, not yet dropped.
    pub fn payloads(&self) -> &[Payload] {
        &self.payloads
    }

    /// Span² over reference area.
    pub fn aspect_ratio(&self) -> Real {
        self.span_m * self.span_m / self.reference_area_m2
    }

    /// Index of the payload with this name.
    pub fn payload_index(&self, name: &str) -> Option<usize> {
        self.payloads.iter().position(|p| p.name.as_str() == name)
    }
}

/// Everything a vehicle is made of, as it travels in a bundle (kind 3): the cell's
/// parameters rather than the validated cell, so loading re-validates everything. The
/// host writes it ([`VehicleSpec::of`], then [`crate::table::bundle::encode`]); it is
/// read back field by field, in this order, by [`VehicleStore::load`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleSpecOf<const NJ: usize, const NR: usize> {
    /// Take-off mass including every payload, kg.
    pub mass_kg: Real,
    /// Centre of gravity in the body frame, m.
    pub cg_m: [Real; 3],
    /// Reference (planform) area, m².
    pub reference_area_m2: Real,
    /// Span, m.
    pub span_m: Real,
    /// Mean aerodynamic chord, m.
    pub mac_m: Real,
    /// The aerodynamic tables.
    pub aero: Aerodynamics,
    /// The cell's parameters (its ratings, where the cells fly `ecm`).
    pub cell: CellParams,
    /// Cells in series.
    pub series: u16,
    /// Cells in parallel.
    pub parallel: u16,
    /// The cells' polarization dynamics and heating (all zero: the static model).
    pub dynamics: Dynamics<Real>,
    /// The wires from the pack to each ESC.
    pub wire: Wire,
    /// Each drive's ESC.
    pub esc: Esc,
    /// Each drive's motor.
    pub motor: Motor,
    /// Each drive's gearbox.
    pub gearbox: Gearbox,
    /// Each drive's propeller map.
    pub propeller: PropellerMapOf<NJ, NR>,
    /// Identical drives in parallel on the pack.
    pub drives: u8,
    /// Avionics and payload current straight from the pack, A.
    pub secondary_current_a: Real,
    /// What a mission may drop.
    pub payloads: Vec<Payload, MAX_PAYLOADS>,
    /// The cells' tabulated equivalent circuit, when they fly on one (then `cell` gives
    /// only the ratings); last, and new in format 4, so a format-3 vehicle is the same
    /// bytes without it.
    pub equivalent_circuit: Option<EcmParams<Real>>,
}

/// The bundle form of a [`Vehicle`].
pub type VehicleSpec = VehicleSpecOf<MAP_ADVANCE_RATIOS, MAP_SPEEDS>;

/// The bundle kind of a vehicle, [`VehicleSpec`]'s whatever its map's capacity.
pub const VEHICLE_KIND: u16 = 3;

impl<const NJ: usize, const NR: usize> BundleKind for VehicleSpecOf<NJ, NR> {
    const KIND: u16 = VEHICLE_KIND;
}

impl<const NJ: usize, const NR: usize> VehicleSpecOf<NJ, NR> {
    /// The spec of a vehicle (for writing a bundle).
    pub fn of(v: &VehicleOf<NJ, NR>) -> Self {
        let pt = &v.powertrain;
        let d = &pt.drive;
        Self {
            mass_kg: v.mass_kg,
            cg_m: v.cg_m,
            reference_area_m2: v.reference_area_m2,
            span_m: v.span_m,
            mac_m: v.mac_m,
            aero: v.aero.clone(),
            cell: *pt.pack.cell().params(),
            series: pt.pack.series(),
            parallel: pt.pack.parallel(),
            dynamics: *pt.pack.dynamics(),
            wire: d.wire,
            esc: d.esc,
            motor: d.motor,
            gearbox: d.gearbox,
            propeller: d.propeller.clone(),
            drives: pt.drives,
            secondary_current_a: pt.secondary_current_a,
            payloads: v.payloads.clone(),
            equivalent_circuit: pt.pack.equivalent_circuit().copied(),
        }
    }

    /// Validates every part and assembles the vehicle.
    pub fn build(&self) -> Result<VehicleOf<NJ, NR>, FlightError> {
        let cell = Cell::new(self.cell)?;
        let mut pack = Pack::new(cell, self.series, self.parallel)?.with_dynamics(self.dynamics)?;
        pack.set_equivalent_circuit(self.equivalent_circuit.as_ref())?;
        let drive = DriveOf {
            wire: self.wire,
            esc: self.esc,
            motor: self.motor,
            gearbox: self.gearbox,
            propeller: self.propeller.clone(),
        };
        let powertrain = PowertrainOf::new(pack, drive, self.drives, self.secondary_current_a)?;
        VehicleOf::new(VehiclePartsOf {
            mass_kg: self.mass_kg,
            cg_m: self.cg_m,
            reference_area_m2: self.reference_area_m2,
            span_m: self.span_m,
            mac_m: self.mac_m,
            aero: self.aero.clone(),
            powertrain,
            payloads: self.payloads.clone(),
        })
    }
}

/// Storage the caller owns for a vehicle read from a bundle: a `static` on a
/// microcontroller, a field of the page's state in a browser. Loading writes the
/// tables where they will stay, so it needs a few hundred bytes of stack whatever the
/// vehicle's size; the vehicle is lent out only after every check passed.
#[derive(Debug, Clone)]
pub struct VehicleStoreOf<const NJ: usize, const NR: usize> {
    vehicle: VehicleOf<NJ, NR>,
    loaded: bool,
}

/// Storage for a [`Vehicle`].
pub type VehicleStore = VehicleStoreOf<MAP_ADVANCE_RATIOS, MAP_SPEEDS>;

impl<const NJ: usize, const NR: usize> Default for VehicleStoreOf<NJ, NR> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const NJ: usize, const NR: usize> VehicleStoreOf<NJ, NR> {
    /// Empty storage for a propeller map of at most `NJ` advance ratios × `NR` speeds
    /// (`VehicleStore::new()` for the default capacity, `VehicleStoreOf::<12, 8>::new()`
    /// for a smaller map and a smaller store); `const`, so it can be a `static`.
    pub const fn new() -> Self {
        Self {
            vehicle: VehicleOf::empty(),
            loaded: false,
        }
    }

    /// Checks the bundle's envelope, reads its vehicle into this storage and checks
    /// every part. On an error the store is empty.
    pub fn load(&mut self, bundle: &[u8]) -> Result<&VehicleOf<NJ, NR>, LoadError> {
        self.loaded = false;
        self.vehicle.read_bundle(bundle)?;
        self.loaded = true;
        Ok(&self.vehicle)
    }

    /// The vehicle last loaded, if the last load succeeded.
    pub fn vehicle(&self) -> Option<&VehicleOf<NJ, NR>> {
        self.loaded.then_some(&self.vehicle)
    }
}
