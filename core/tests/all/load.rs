//! A vehicle read from a bundle into storage the caller owns.
use super::assert_rel;
use super::performance::wing;
use proptest::prelude::*;
use tailless_core::aero::{ClMax, TrimmedPolar};
use tailless_core::battery::{Cell, CellParams, Pack};
use tailless_core::propulsion::{Drive, Esc, EscEfficiency, Gearbox, Motor, Powertrain};
use tailless_core::table::bundle::{FORMAT_VERSION, HEADER_LEN, MAGIC, encode};
use tailless_core::table::{Grid1, Grid2, crc32};
use tailless_core::vehicle::{Payload, Vehicle, VehicleSpec, VehicleStore};
use tailless_core::{
    BatteryError, BundleError, FlightError, LoadError, PropulsionError, Real, TableError,
};

/// Trimmed CD on `cl` at three Reynolds numbers (columns `ln Re`), its CD0 falling with
/// Reynolds number as `Re^-0.2`.
pub fn trimmed_cd(cl: &[Real]) -> Grid2<32, 8> {
    let re: [Real; 3] = [1e5, 3e5, 1e6];
    let z: Vec<Real> = cl
        .iter()
        .flat_map(|&c| {
            re.map(|r| (0.02 * libm::pow(f64::from(r) / 3e5, -0.2)) as Real + 0.045 * c * c)
        })
        .collect();
    Grid2::try_new(cl, &re.map(|r| libm::log(f64::from(r)) as Real), &z).unwrap()
}

/// The test wing with every optional part present: a CLmax table, trimmed tables and
/// two payloads, so loading walks every branch.
fn rich() -> Vehicle {
    let mut p = wing().parts();
    let cl = [-0.2, 0.0, 0.3, 0.6, 0.9];
    let row = |f: fn(Real) -> Real| Grid1::try_new(&cl, &cl.map(f)).unwrap();
    p.aero.cl_max = ClMax::Table(Grid1::try_new(&[1e-5, 2e-5], &[1.05, 1.1]).unwrap());
    p.aero.trimmed = Some(TrimmedPolar {
        alpha_rad: row(|c| 0.08 * c),
        elevon_rad: row(|c| -0.02 * c),
        cd: trimmed_cd(&cl),
        cm: row(|_| 0.0),
    });
    // Every field of every small part a value of its own, so reading two in the wrong
    // order cannot go unnoticed; the ESC in its throttle-dependent form.
    let d = p.powertrain.drive();
    let drive = Drive {
        esc: Esc {
            efficiency: EscEfficiency::Throttle {
                a1_per_v: 0.001,
                a0: 0.05,
                b_per_a: -0.0005,
                c1_per_v: 0.002,
                c0: 0.8,
            },
            resistance_ohm: 0.003,
            max_current_a: 61.0,
        },
        motor: Motor {
            kv_rad_s_per_v: 48.7,
            resistance_ohm: 0.041,
            resistance_r2_ohm_per_a2: 1e-5,
            no_load_current_a: 1.2,
            no_load_i1_a_s_per_rad: 1e-4,
            no_load_i2_a_s2_per_rad2: 1e-7,
            max_current_a: 52.0,
        },
        gearbox: Gearbox::new(1.5, 0.97).unwrap(),
        ..d.clone()
    };
    let cell = Cell::new(CellParams {
        e0_v: 4.1,
        cutoff_v: 2.9,
        capacity_ah: 3.1,
        k0_v: 0.011,
        a_v: 0.27,
        b_per_ah: 2.3,
        c_v_per_ah: 0.0012,
        r0_ohm: Some(0.031),
        c_rating_per_h: 15.0,
        nominal_capacity_ah: Some(3.0),
        peukert_p: 1.04,
        rated_time_h: 0.95,
        reference_temperature_k: 296.15,
        alpha_k: 2100.0,
        beta_k: 1700.0,
        gamma_ah_per_k: 0.012,
        e0_v_per_k: -4e-4,
        nominal_v: Some(3.6),
        mass_kg: Some(0.069),
        specific_energy_wh_per_kg: Some(250.0),
        capacity_loss_per_cycle: 1e-4,
        cycles: 12.0,
    })
    .unwrap();
    // Every dynamic term different, so a field read out of order shows.
    let dynamics = tailless_core::battery::Dynamics {
        polarization_ohm: 0.004,
        polarization_tau_s: 35.0,
        rc_ohm: [0.006, 0.009],
        rc_tau_s: [12.0, 480.0],
        heat_capacity_j_per_k: 47.0,
        thermal_resistance_k_per_w: 13.0,
    };
    let pack = Pack::new(cell, 5, 4)
        .unwrap()
        .with_dynamics(dynamics)
        .unwrap();
    p.powertrain = Powertrain::new(pack, drive, 2, 0.7).unwrap();
    for (name, mass_kg) in [("camera", 0.4), ("drop", 0.25)] {
        p.payloads
            .push(Payload {
                name: name.try_into().unwrap(),
                mass_kg,
            })
            .unwrap();
    }
    Vehicle::new(p).unwrap()
}

fn bundle_of(v: &Vehicle) -> Vec<u8> {
    let mut buf = vec![0u8; 32 * 1024];
    let n = encode(&VehicleSpec::of(v), &mut buf).unwrap();
    buf.truncate(n);
    buf
}

/// The payload of a bundle, and a bundle around a (changed) payload with a fresh CRC:
/// what a bad writer, not a bad disk, produces.
fn payload(bundle: &[u8]) -> Vec<u8> {
    bundle[HEADER_LEN..bundle.len() - 4].to_vec()
}

fn rewrap(like: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut v = MAGIC.to_vec();
    v.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    v.extend_from_slice(&like[6..8]);
    v.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    v.extend_from_slice(payload);
    let crc = crc32(&v);
    v.extend_from_slice(&crc.to_le_bytes());
    v
}

/// Where the bytes of `needle` first start in `hay`.
fn find(hay: &[u8], needle: &[u8]) -> usize {
    hay.windows(needle.len()).position(|w| w == needle).unwrap()
}

fn real_bytes(x: Real) -> Vec<u8> {
    x.to_le_bytes().to_vec()
}

#[test]
fn a_loaded_vehicle_equals_the_one_written() {
    let v = rich();
    let bytes = bundle_of(&v);
    assert_eq!(Vehicle::from_bundle(&bytes).unwrap(), v);
    let mut store = VehicleStore::new();
    assert!(store.vehicle().is_none());
    assert_eq!(store.load(&bytes).unwrap(), &v);
    // Storage that held a richer vehicle takes a plainer one whole: no table left over.
    let plain = wing();
    assert_eq!(store.load(&bundle_of(&plain)).unwrap(), &plain);
    assert_eq!(store.load(&bytes).unwrap(), &v);
}

#[test]
fn a_failed_load_leaves_the_store_empty() {
    let v = rich();
    let good = bundle_of(&v);
    let mut store = VehicleStore::new();
    store.load(&good).unwrap();
    let mut corrupt = good.clone();
    corrupt[HEADER_LEN + 2] ^= 0x10;
    assert!(matches!(
        store.load(&corrupt),
        Err(LoadError::Bundle(BundleError::ChecksumMismatch { .. }))
    ));
    assert!(store.vehicle().is_none());
}

#[test]
fn a_bad_part_is_named() {
    let v = rich();
    let good = bundle_of(&v);
    // A cutoff above E0 inside an intact envelope: caught by the cell's checks.
    let mut spec = VehicleSpec::of(&v);
    spec.cell = CellParams {
        cutoff_v: 9.0,
        ..spec.cell
    };
    let mut buf = vec![0u8; 32 * 1024];
    let n = encode(&spec, &mut buf).unwrap();
    match Vehicle::from_bundle(&buf[..n]) {
        Err(LoadError::Invalid(FlightError::Propulsion(e))) => {
            assert!(e.to_string().contains("cutoff_v"), "{e}")
        }
        other => panic!("{other:?}"),
    }
    // The propeller's first two advance ratios swapped: the ct table says so.
    let mut p = payload(&good);
    let j = v.powertrain().drive().propeller.ct_grid().x_axis().points();
    let (a, b) = (real_bytes(j[0]), real_bytes(j[1]));
    let at = find(&p, &[a.clone(), b.clone()].concat());
    p[at..at + a.len()].copy_from_slice(&b);
    p[at + a.len()..at + 2 * a.len()].copy_from_slice(&a);
    assert_eq!(
        Vehicle::from_bundle(&rewrap(&good, &p)),
        Err(LoadError::Table {
            table: "propeller.ct",
            error: TableError::NotIncreasing { index: 1 }
        })
    );
    // A NaN in the trimmed drag table.
    let mut p = payload(&good);
    let cd = &v.aero().trimmed.as_ref().unwrap().cd;
    let first_row = [cd.at(0, 0).unwrap(), cd.at(0, 1).unwrap()];
    let at = find(
        &p,
        &[real_bytes(first_row[0]), real_bytes(first_row[1])].concat(),
    );
    let nan = real_bytes(Real::NAN);
    p[at..at + nan.len()].copy_from_slice(&nan);
    assert_eq!(
        Vehicle::from_bundle(&rewrap(&good, &p)),
        Err(LoadError::Table {
            table: "aero.trimmed.cd",
            error: TableError::NonFinite { index: 0 }
        })
    );
}

#[test]
fn short_and_long_payloads_are_refused() {
    let good = bundle_of(&rich());
    let p = payload(&good);
    let short = rewrap(&good, &p[..p.len() - 1]);
    assert_eq!(
        Vehicle::from_bundle(&short),
        Err(LoadError::Bundle(BundleError::Payload))
    );
    let mut long = p.clone();
    long.push(0);
    assert_eq!(
        Vehicle::from_bundle(&rewrap(&good, &long)),
        Err(LoadError::Bundle(BundleError::Payload))
    );
}

proptest! {
    /// Whatever a payload's bytes are changed to, loading never panics, and what it
    /// lets through is a vehicle every constructor check accepts.
    #[test]
    fn any_payload_loads_into_a_valid_vehicle_or_an_error(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
    ) {
        let good = bundle_of(&rich());
        let mut p = payload(&good);
        for (at, byte) in &edits {
            let i = at.index(p.len());
            p[i] = *byte;
        }
        let mut store = VehicleStore::new();
        match store.load(&rewrap(&good, &p)) {
            Ok(v) => prop_assert!(Vehicle::new(v.parts()).is_ok()),
            Err(_) => prop_assert!(store.vehicle().is_none()),
        }
    }
}

#[test]
fn a_smaller_map_loads_into_a_smaller_store_and_flies_the_same() {
    use tailless_core::mission::{
        Mission, MissionSettings, NullRecorder, Segment, SegmentKind, SpeedChoice, run,
    };
    use tailless_core::vehicle::VehicleStoreOf;
    // The test wing's map is 17 advance ratios × 8 speeds.
    let v = wing();
    let bytes = bundle_of(&v);
    let mut small = VehicleStoreOf::<17, 8>::new();
    let big = core::mem::size_of::<VehicleStore>();
    let fitted = core::mem::size_of::<VehicleStoreOf<17, 8>>();
    // The aero tables are the same in both (the trimmed CD grid alone is 1.3 KB).
    assert!(fitted * 2 < big, "{fitted} B against {big} B");
    let loaded = small.load(&bytes).unwrap();
    let seg = |kind| Segment {
        kind,
        start_altitude_m: None,
        drop_payload: None,
    };
    let m = Mission::new(
        &[
            seg(SegmentKind::Climb {
                to_altitude_m: 100.0,
                speed: SpeedChoice::Fixed(16.0),
                throttle: 0.8,
            }),
            seg(SegmentKind::Loiter {
                duration_s: 600.0,
                speed: SpeedChoice::Fixed(18.0),
            }),
        ],
        MissionSettings::default(),
    )
    .unwrap();
    let a = run(&v, &m, &mut NullRecorder).unwrap();
    let b = run(loaded, &m, &mut NullRecorder).unwrap();
    assert_eq!(a.energy_wh.to_bits(), b.energy_wh.to_bits());
    assert_eq!(a.total_time_s.to_bits(), b.total_time_s.to_bits());
    // One speed too few: refused, naming the table and both counts.
    let mut tight = VehicleStoreOf::<17, 7>::new();
    assert_eq!(
        tight.load(&bytes),
        Err(LoadError::Table {
            table: "propeller.ct",
            error: TableError::CapacityExceeded {
                len: 8,
                capacity: 7
            }
        })
    );
}

/// The trimmed drag is read at the flight's Reynolds number, linear in `ln Re` between
/// columns (a linear-in-Re reading is 3.6 % off at the mid point of `1e5…3e5` here), held
/// at the columns' ends, and an error outside the CL axis.
#[test]
fn trimmed_drag_follows_the_reynolds_number() {
    let v = rich();
    let a = v.aero();
    let cd = |cl: Real, re: Real| a.cd(cl, re, true).unwrap();
    let at = |re: f64| 0.02 * (re / 3e5).powf(-0.2) + 0.045 * 0.3 * 0.3;
    assert_rel(cd(0.3, 3e5), at(3e5), 1e-6);
    assert_rel(cd(0.3, 1e5), at(1e5), 1e-6);
    // Half way in ln Re: the mean of the two columns (the power law itself is 0.6 % below).
    let mid = (1e5f64 * 3e5).sqrt();
    assert_rel(cd(0.3, mid as Real), 0.5 * (at(1e5) + at(3e5)), 1e-5);
    assert_rel(cd(0.3, mid as Real), at(mid), 0.007);
    assert_rel(cd(0.3, 1e4), at(1e5), 1e-6);
    assert_rel(cd(0.3, 1e8), at(1e6), 1e-6);
    // Between CL rows and columns at once: bilinear.
    let mixed = 0.5 * (cd(0.0, mid as Real) + cd(0.3, mid as Real));
    assert_rel(cd(0.15, mid as Real), f64::from(mixed), 1e-5);
    assert!(matches!(
        a.cd(1.5, 3e5, true),
        Err(FlightError::Table(TableError::OutOfDomain { .. }))
    ));
    assert!(a.cd(0.3, Real::NAN, true).is_err());
}

/// `plain` with its pack's cells on the table cell `e`.
fn on_table_cell(plain: &Vehicle, e: &tailless_core::battery::EcmParams<Real>) -> Vehicle {
    let mut parts = plain.parts();
    let pt = plain.powertrain();
    let mut pack = *pt.pack();
    pack.set_equivalent_circuit(Some(e)).unwrap();
    parts.powertrain = Powertrain::new(
        pack,
        pt.drive().clone(),
        pt.drives(),
        pt.secondary_current_a(),
    )
    .unwrap();
    Vehicle::new(parts).unwrap()
}

/// A bundle relabelled as format `version`, its checksum made again.
fn with_version(bytes: &[u8], version: u8) -> Vec<u8> {
    let mut out = bytes.to_vec();
    out[4] = version;
    let n = out.len() - 4;
    let crc = crc32(&out[..n]);
    out[n..].copy_from_slice(&crc.to_le_bytes());
    out
}

#[test]
fn a_vehicle_on_an_equivalent_circuit_travels_in_a_bundle() {
    // The table cell is the bundle's last part (since format 4): written and read back whole,
    // and into storage that held a Tremblay vehicle (and back), nothing left over.
    let plain = rich();
    let v = on_table_cell(&plain, &tailless_core::battery::ecm::example());
    let bytes = bundle_of(&v);
    assert_eq!(bytes[4], 5);
    let mut store = VehicleStore::new();
    assert_eq!(store.load(&bytes).unwrap(), &v);
    assert_eq!(store.load(&bundle_of(&plain)).unwrap(), &plain);
    assert_eq!(store.load(&bytes).unwrap(), &v);
    // 1262 B more than the Tremblay vehicle's in f32: 315 scalars (the cutoff, 12 + 4
    // axis points, six 4 × 12 tables, 4 capacities, six constants) and the 2 point counts.
    let extra = bytes.len() - bundle_of(&plain).len();
    assert_eq!(extra, 315 * core::mem::size_of::<Real>() + 2);
    // A table with a falling OCV in the bundle is refused by name.
    let mut bad = *v.powertrain().pack().equivalent_circuit().unwrap();
    bad.ocv_v[1][4] = bad.ocv_v[1][3] - 0.01;
    let p = payload(&bytes);
    // The circuit after its tag: the cutoff and 12 charge points, their count, 4
    // temperatures, their count, then the OCV table row by row.
    let size = core::mem::size_of::<Real>();
    let start = p.len() - (315 * size + 2);
    let at = start + (13 + 4 + 12 + 4) * size + 2;
    let mut changed = p.clone();
    changed[at..at + real_bytes(0.0).len()].copy_from_slice(&real_bytes(bad.ocv_v[1][4]));
    assert!(matches!(
        store.load(&rewrap(&bytes, &changed)),
        Err(LoadError::Invalid(FlightError::Propulsion(
            PropulsionError::Battery(BatteryError::OcvNotIncreasing {
                soc_index: 4,
                temperature_index: 1
            })
        )))
    ));
}

#[test]
fn a_format_4_table_cell_loads_only_when_format_5_reads_it_alike() {
    // Format 5 reads the OCV on the rated capacity, 4 on each temperature's: a format-4
    // cell with one capacity at every temperature is the same cell, one whose capacity
    // varies would read differently and is refused.
    let plain = rich();
    let with = |capacity: [Real; 4]| {
        let mut e = tailless_core::battery::ecm::example();
        e.capacity_ah = capacity;
        let v = on_table_cell(&plain, &e);
        let old = with_version(&bundle_of(&v), 4);
        (v, old)
    };
    let (v, old) = with([2.9; 4]);
    assert_eq!(Vehicle::from_bundle(&old).unwrap(), v);
    let (_, old) = with([2.6, 2.8, 2.9, 2.9]);
    assert_eq!(
        Vehicle::from_bundle(&old),
        Err(LoadError::Bundle(BundleError::UnsupportedVersion {
            found: 4,
            oldest: 5,
            newest: 5
        }))
    );
}

#[test]
fn a_format_3_vehicle_loads_as_the_tremblay_cell_it_was() {
    // A format-3 payload is format 4's without the trailing circuit: rewrapped as 3 it
    // loads as the same vehicle.
    let v = rich();
    let bytes = bundle_of(&v);
    let p = payload(&bytes);
    assert_eq!(
        p.last(),
        Some(&0),
        "format 4 ends with the absent circuit's tag"
    );
    let old = with_version(&rewrap(&bytes, &p[..p.len() - 1]), 3);
    assert_eq!(Vehicle::from_bundle(&old).unwrap(), v);
    // And the ITU tailless bundle as tailless wrote it in format 3 (f32 scalars).
    if !cfg!(feature = "f64") {
        let itu = include_bytes!("../fixtures/itu-tailless-format3.bin");
        assert_eq!(itu[4], 3);
        let loaded = Vehicle::from_bundle(itu).unwrap();
        assert!(loaded.powertrain().pack().equivalent_circuit().is_none());
        assert_eq!(loaded.powertrain().pack().cutoff_v(), 2.75);
    }
}
