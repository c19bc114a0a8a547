//! The on-board estimator for autopilots written in C or C++ (PX4, ArduPilot): the
//! core's [`Estimator`] behind a C ABI.
//!
//! The caller owns all state: a [`TaillessVehicle`] (the tables a bundle holds, ~11 KB,
//! a `static` in practice) and a [`TaillessEstimator`] (under 0.5 KB), both opaque byte
//! arrays whose sizes are constants of the header, so C can allocate them without knowing
//! Rust's layout. Nothing here allocates or panics; every pointer is checked for null and
//! every failure is a [`TaillessStatus`] code.
//!
//! On the host the staticlib links Rust's std for its panic and unwinding runtime (none of
//! it is reached: the core has no reachable panic, checked at link time on thumbv7em);
//! for a microcontroller build it with `--features panic-handler` on
//! `thumbv7em-none-eabihf`, where it is `no_std` throughout.
#![cfg_attr(target_os = "none", no_std)]
// A C ABI is raw pointers: each `unsafe` block says what the caller promised.
#![allow(unsafe_code)]
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use core::mem::{align_of, size_of};
use tailless_core::Real;
use tailless_core::battery::Pack;
use tailless_core::error::{BundleError, LoadError};
use tailless_core::estimator::flight::FlightPower;
use tailless_core::estimator::{Estimate, Estimator, EstimatorConfig, Measurement};
use tailless_core::vehicle::VehicleStore;

/// Bytes of a [`TaillessVehicle`]: room for the largest vehicle the core loads, on 32-
/// and 64-bit targets (13 816 B on x86_64: the trimmed CD table against CL and Reynolds
/// number is 1.3 KB of it, the pack's room for a tabulated equivalent circuit 1.3 KB).
pub const TAILLESS_VEHICLE_SIZE: usize = 14_336;
/// Bytes of a [`TaillessEstimator`], with room for the estimator to grow (its pack holds
/// room for a tabulated equivalent circuit, 1.3 KB; 2 048 until its health monitor took
/// 36 B more than was left; 2 304 until the table cell's filter took its rows at the
/// cells' temperature, the logarithms of its tables, its 6×6 covariance and its forward
/// run, 1.7 KB).
pub const TAILLESS_ESTIMATOR_SIZE: usize = 4_096;

/// Whether this build's state fits the header's storage: always with the f32 core the C
/// ABI is for; a host study's `f64` core doubles the state and its calls answer
/// [`TaillessStatus::BuildUnsupported`] rather than write past the caller's storage.
pub const STATE_FITS: bool = size_of::<VehicleStore>() <= TAILLESS_VEHICLE_SIZE
    && size_of::<Estimator>() <= TAILLESS_ESTIMATOR_SIZE;
const _: () = assert!(size_of::<Real>() != 4 || STATE_FITS);
const _: () = assert!(align_of::<VehicleStore>() <= 8 && align_of::<Estimator>() <= 8);

/// A vehicle's tables, loaded from a bundle by [`tailless_vehicle_load`]. Opaque.
#[repr(C, align(8))]
#[derive(Debug)]
pub struct TaillessVehicle {
    pub opaque: [u8; TAILLESS_VEHICLE_SIZE],
}

/// One pack's estimator, made by [`tailless_estimator_init`]. Opaque.
#[repr(C, align(8))]
#[derive(Debug)]
pub struct TaillessEstimator {
    pub opaque: [u8; TAILLESS_ESTIMATOR_SIZE],
}

/// What a call did: 0 is success, every failure negative.
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaillessStatus {
    Ok = 0,
    /// A pointer argument was null.
    NullPointer = -1,
    /// The bundle is shorter than its header says.
    BundleTruncated = -2,
    /// Not a tailless bundle (its first bytes).
    BundleBadMagic = -3,
    /// Written by another bundle format version: regenerate it with this release.
    BundleVersion = -4,
    /// A bundle of another kind (a cell's, say) where a vehicle's was asked for.
    BundleWrongKind = -5,
    /// Written by a core of the other scalar width (f32 / f64).
    BundleScalarWidth = -6,
    /// The checksum does not match: the bundle is corrupt.
    BundleChecksum = -7,
    /// Bytes after the bundle's end.
    BundleTrailingBytes = -8,
    /// The payload passed its checksum but is not a valid vehicle.
    BundlePayload = -9,
    /// A table in the bundle failed its checks.
    BundleTable = -10,
    /// A vehicle parameter is out of its range.
    BundleInvalid = -11,
    /// The series or parallel count is out of range (1–32 series, 1–64 parallel).
    PackInvalid = -12,
    /// The vehicle was never loaded, or its last load failed.
    VehicleNotLoaded = -13,
    /// The library was built with the `f64` core, whose state does not fit the header's
    /// storage: build it with the default (f32) core.
    BuildUnsupported = -14,
}

/// What the autopilot measures at one sample. NaN in an optional field: not measured.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaillessMeasurement {
    /// Time, s (any origin; must increase).
    pub time_s: f64,
    /// Pack terminal voltage, V.
    pub pack_voltage_v: f32,
    /// Pack current, A, discharge positive.
    pub pack_current_a: f32,
    /// The air's temperature around the pack, K.
    pub temperature_k: f32,
    /// Optional: the cells' temperature, K.
    pub cell_temperature_k: f32,
    /// Optional: true airspeed, m/s.
    pub airspeed_m_s: f32,
    /// Optional: altitude above mean sea level, m.
    pub altitude_m: f32,
    /// Optional: throttle, 0–1.
    pub throttle: f32,
    /// Optional: the wind against the way home, m/s (still air where NaN).
    pub headwind_m_s: f32,
    /// Optional: the distance home, m (0 where NaN).
    pub home_distance_m: f32,
}

impl TaillessMeasurement {
    /// A sample of the three required quantities and the air's temperature, the optional
    /// ones not measured (NaN): for Rust callers; C sets the fields.
    pub const fn new(
        time_s: f64,
        pack_voltage_v: f32,
        pack_current_a: f32,
        temperature_k: f32,
    ) -> Self {
        Self {
            time_s,
            pack_voltage_v,
            pack_current_a,
            temperature_k,
            cell_temperature_k: f32::NAN,
            airspeed_m_s: f32::NAN,
            altitude_m: f32::NAN,
            throttle: f32::NAN,
            headwind_m_s: f32::NAN,
            home_distance_m: f32::NAN,
        }
    }
}

/// What the estimator knows after a sample (the core's `Estimate`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaillessEstimate {
    /// The sample's time, s.
    pub time_s: f64,
    /// Pack charge used, A·h, and its 1σ.
    pub charge_used_ah: f64,
    pub charge_used_sigma_ah: f32,
    /// State of charge against the learned capacity, 0–1, and its 1σ.
    pub state_of_charge: f32,
    pub state_of_charge_sigma: f32,
    /// The cells' resistance and capacity as learned, multiples of the model's.
    pub resistance_scale: f32,
    pub capacity_scale: f32,
    /// Pack charge left before cutoff at the present (averaged) current, A·h.
    pub remaining_ah: f32,
    /// Time to cutoff at the present averaged current, s (infinite at no current), 1σ.
    pub remaining_s: f32,
    pub remaining_sigma_s: f32,
    /// Energy left before cutoff at the present averaged power, W·h.
    pub remaining_wh: f32,
    /// From the vehicle's tables at the present altitude: the loiter (minimum-power) and
    /// best-range airspeeds, m/s, the pack power each takes, W, and the time to cutoff
    /// flying each, s, each with its 1σ.
    pub loiter_speed_m_s: f32,
    pub loiter_power_w: f32,
    pub loiter_remaining_s: f32,
    pub loiter_remaining_sigma_s: f32,
    pub cruise_speed_m_s: f32,
    pub cruise_power_w: f32,
    pub cruise_remaining_s: f32,
    pub cruise_remaining_sigma_s: f32,
    /// The tables' power as this flight has corrected it (1: as tabulated).
    pub power_scale: f32,
    /// Distance to cutoff at the best-range speed into the headwind, m, and its 1σ.
    pub range_m: f32,
    pub range_sigma_m: f32,
    /// Energy left at cutoff after flying home at the best-range speed into the headwind,
    /// W·h (negative: it does not reach; −∞: the wind is faster), and its 1σ.
    pub return_margin_wh: f32,
    pub return_margin_sigma_wh: f32,
    /// The averaged pack current, A, less the learned offset.
    pub average_current_a: f32,
    /// The current sensor's offset as learned, A, and its 1σ.
    pub current_offset_a: f32,
    pub current_offset_sigma_a: f32,
    /// The voltage's normalised innovation averaged over the health window: about 1 when
    /// the cell model fits the pack; above the limit, `TAILLESS_FLAG_MODEL_MISMATCH`.
    pub innovation_ratio: f32,
    /// `TAILLESS_FLAG_*` bits of the sample.
    pub flags: u16,
}

/// Flag bits of [`TaillessEstimate::flags`] (the core's `estimator::flag`).
pub const TAILLESS_FLAG_NON_FINITE_INPUT: u16 = 1;
pub const TAILLESS_FLAG_TIME_NOT_ADVANCING: u16 = 1 << 1;
pub const TAILLESS_FLAG_TIME_JUMP: u16 = 1 << 2;
pub const TAILLESS_FLAG_VOLTAGE_REJECTED: u16 = 1 << 3;
pub const TAILLESS_FLAG_CHARGING: u16 = 1 << 4;
pub const TAILLESS_FLAG_OUTSIDE_MODEL: u16 = 1 << 5;
pub const TAILLESS_FLAG_SAMPLE_DROPPED: u16 = 1 << 6;
pub const TAILLESS_FLAG_CURRENT_STUCK: u16 = 1 << 7;
pub const TAILLESS_FLAG_CURRENT_OFFSET: u16 = 1 << 8;
/// The cell model and the pack disagree (a wrong cell file, a damaged cell): the estimate
/// counts the current alone at the last good capacity until they agree again.
pub const TAILLESS_FLAG_MODEL_MISMATCH: u16 = 1 << 9;
/// A learned resistance or capacity scale is pinned at its bound.
pub const TAILLESS_FLAG_SCALE_AT_BOUND: u16 = 1 << 10;
/// The pack was under load at power-up: its charge came from a loaded voltage. Raised
/// until a tenth of the capacity has been counted.
pub const TAILLESS_FLAG_NOT_RESTED: u16 = 1 << 11;
/// The cells are more than 5 K outside their tables' temperatures: the resistances
/// carried along the Arrhenius law, the estimate less sure.
pub const TAILLESS_FLAG_BEYOND_TABLES: u16 = 1 << 12;

const _: () = assert!(
    TAILLESS_FLAG_OUTSIDE_MODEL == tailless_core::estimator::flag::OUTSIDE_MODEL
        && TAILLESS_FLAG_CHARGING == tailless_core::estimator::flag::CHARGING
        && TAILLESS_FLAG_VOLTAGE_REJECTED == tailless_core::estimator::flag::VOLTAGE_REJECTED
        && TAILLESS_FLAG_TIME_JUMP == tailless_core::estimator::flag::TIME_JUMP
        && TAILLESS_FLAG_TIME_NOT_ADVANCING == tailless_core::estimator::flag::TIME_NOT_ADVANCING
        && TAILLESS_FLAG_NON_FINITE_INPUT == tailless_core::estimator::flag::NON_FINITE_INPUT
        && TAILLESS_FLAG_SAMPLE_DROPPED == tailless_core::estimator::flag::SAMPLE_DROPPED
        && TAILLESS_FLAG_CURRENT_STUCK == tailless_core::estimator::flag::CURRENT_STUCK
        && TAILLESS_FLAG_CURRENT_OFFSET == tailless_core::estimator::flag::CURRENT_OFFSET
        && TAILLESS_FLAG_MODEL_MISMATCH == tailless_core::estimator::flag::MODEL_MISMATCH
        && TAILLESS_FLAG_SCALE_AT_BOUND == tailless_core::estimator::flag::SCALE_AT_BOUND
        && TAILLESS_FLAG_NOT_RESTED == tailless_core::estimator::flag::NOT_RESTED
        && TAILLESS_FLAG_BEYOND_TABLES == tailless_core::estimator::flag::BEYOND_TABLES
);
const _: () = assert!(size_of::<TaillessMeasurement>() == 48);

/// The C side's scalars are f32 whatever the core's `Real` (a host study's `f64` core
/// narrows here).
#[allow(clippy::unnecessary_cast)]
fn narrow(x: Real) -> f32 {
    x as f32
}

fn status_of(e: LoadError) -> TaillessStatus {
    match e {
        LoadError::Bundle(b) => match b {
            BundleError::Truncated { .. } => TaillessStatus::BundleTruncated,
            BundleError::BadMagic => TaillessStatus::BundleBadMagic,
            BundleError::UnsupportedVersion { .. } => TaillessStatus::BundleVersion,
            BundleError::WrongKind { .. } => TaillessStatus::BundleWrongKind,
            BundleError::ScalarWidth { .. } => TaillessStatus::BundleScalarWidth,
            BundleError::ChecksumMismatch { .. } => TaillessStatus::BundleChecksum,
            BundleError::TrailingBytes { .. } => TaillessStatus::BundleTrailingBytes,
            BundleError::Payload | BundleError::BufferTooSmall => TaillessStatus::BundlePayload,
        },
        LoadError::Table { .. } => TaillessStatus::BundleTable,
        LoadError::Invalid(_) => TaillessStatus::BundleInvalid,
    }
}

/// The core's measurement from the C one (the same fields).
#[allow(clippy::useless_conversion)] // f32 → Real is one with the default core
pub fn measurement(m: &TaillessMeasurement) -> Measurement {
    Measurement {
        time_s: m.time_s,
        pack_voltage_v: Real::from(m.pack_voltage_v),
        pack_current_a: Real::from(m.pack_current_a),
        temperature_k: Real::from(m.temperature_k),
        cell_temperature_k: Real::from(m.cell_temperature_k),
        airspeed_m_s: Real::from(m.airspeed_m_s),
        altitude_m: Real::from(m.altitude_m),
        throttle: Real::from(m.throttle),
        headwind_m_s: Real::from(m.headwind_m_s),
        home_distance_m: Real::from(m.home_distance_m),
    }
}

/// The C estimate from the core's.
pub fn estimate(e: &Estimate) -> TaillessEstimate {
    TaillessEstimate {
        time_s: e.time_s,
        charge_used_ah: e.charge_used_ah,
        charge_used_sigma_ah: narrow(e.charge_used_sigma_ah),
        state_of_charge: narrow(e.state_of_charge),
        state_of_charge_sigma: narrow(e.state_of_charge_sigma),
        resistance_scale: narrow(e.resistance_scale),
        capacity_scale: narrow(e.capacity_scale),
        remaining_ah: narrow(e.remaining_ah),
        remaining_s: narrow(e.remaining_s),
        remaining_sigma_s: narrow(e.remaining_sigma_s),
        remaining_wh: narrow(e.remaining_wh),
        loiter_speed_m_s: narrow(e.loiter_speed_m_s),
        loiter_power_w: narrow(e.loiter_power_w),
        loiter_remaining_s: narrow(e.loiter_remaining_s),
        loiter_remaining_sigma_s: narrow(e.loiter_remaining_sigma_s),
        cruise_speed_m_s: narrow(e.cruise_speed_m_s),
        cruise_power_w: narrow(e.cruise_power_w),
        cruise_remaining_s: narrow(e.cruise_remaining_s),
        cruise_remaining_sigma_s: narrow(e.cruise_remaining_sigma_s),
        power_scale: narrow(e.power_scale),
        range_m: narrow(e.range_m),
        range_sigma_m: narrow(e.range_sigma_m),
        return_margin_wh: narrow(e.return_margin_wh),
        return_margin_sigma_wh: narrow(e.return_margin_sigma_wh),
        average_current_a: narrow(e.average_current_a),
        current_offset_a: narrow(e.current_offset_a),
        current_offset_sigma_a: narrow(e.current_offset_sigma_a),
        innovation_ratio: narrow(e.innovation_ratio),
        flags: e.flags,
    }
}

/// The estimator for the vehicle's cells wired `series`S`parallel`P (0 for either: the
/// bundle's own), the core's defaults for the filter: what [`tailless_estimator_init`]
/// makes, for Rust callers and the replays that must match it.
pub fn estimator_for(
    store: &VehicleStore,
    series: u16,
    parallel: u16,
) -> Result<Estimator, TaillessStatus> {
    let v = store.vehicle().ok_or(TaillessStatus::VehicleNotLoaded)?;
    let bundled = v.powertrain().pack();
    let series = if series == 0 {
        bundled.series()
    } else {
        series
    };
    let parallel = if parallel == 0 {
        bundled.parallel()
    } else {
        parallel
    };
    if !(1..=32).contains(&series) || !(1..=64).contains(&parallel) {
        return Err(TaillessStatus::PackInvalid);
    }
    let pack = Pack::new(*bundled.cell(), series, parallel)
        .and_then(|p| p.with_dynamics(*bundled.dynamics()))
        .map_err(|_| TaillessStatus::PackInvalid)?;
    let mut e = Estimator::new(pack, EstimatorConfig::default());
    // The vehicle's needs as the bundle's pack powers it (a repacked aircraft's differ
    // little: the power is the airframe's, the voltage only sets the current).
    if let Ok(p) = FlightPower::of(v, v.mass_kg()) {
        e.set_flight_power(p);
    }
    Ok(e)
}

/// Loads a vehicle bundle (`tailless tables` writes one) into caller-owned storage,
/// checking its format version, checksum and every table. On failure the storage holds
/// no vehicle.
///
/// # Safety
/// `vehicle` points to writable storage of `TAILLESS_VEHICLE_SIZE` bytes aligned to 8;
/// `bundle` to `len` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tailless_vehicle_load(
    vehicle: *mut TaillessVehicle,
    bundle: *const u8,
    len: usize,
) -> TaillessStatus {
    if vehicle.is_null() || bundle.is_null() {
        return TaillessStatus::NullPointer;
    }
    if !STATE_FITS {
        return TaillessStatus::BuildUnsupported;
    }
    let store = vehicle.cast::<VehicleStore>();
    // SAFETY: the caller gives storage of the right size and alignment (both asserted
    // against VehicleStore above); it is written whole before it is read.
    unsafe { store.write(VehicleStore::new()) };
    // SAFETY: initialised just above; `bundle` is `len` readable bytes by the contract.
    let (store, bytes) = unsafe { (&mut *store, core::slice::from_raw_parts(bundle, len)) };
    match store.load(bytes) {
        Ok(_) => TaillessStatus::Ok,
        Err(e) => status_of(e),
    }
}

/// Makes an estimator for the vehicle's cells wired `series`S`parallel`P (0 for either:
/// the bundle's own). It starts on the first sample it is given, its charge from that
/// voltage (best taken at rest).
///
/// # Safety
/// `vehicle` was passed to [`tailless_vehicle_load`]; `estimator` points to writable
/// storage of `TAILLESS_ESTIMATOR_SIZE` bytes aligned to 8.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tailless_estimator_init(
    estimator: *mut TaillessEstimator,
    vehicle: *const TaillessVehicle,
    series: u16,
    parallel: u16,
) -> TaillessStatus {
    if estimator.is_null() || vehicle.is_null() {
        return TaillessStatus::NullPointer;
    }
    if !STATE_FITS {
        return TaillessStatus::BuildUnsupported;
    }
    // SAFETY: a vehicle storage that tailless_vehicle_load initialised, by the contract.
    let store = unsafe { &*vehicle.cast::<VehicleStore>() };
    match estimator_for(store, series, parallel) {
        Ok(e) => {
            // SAFETY: storage of the right size and alignment (asserted above).
            unsafe { estimator.cast::<Estimator>().write(e) };
            TaillessStatus::Ok
        }
        Err(s) => s,
    }
}

/// Takes one sample and writes what is known after it to `out`. Bad samples (NaN, time
/// not advancing, a voltage spike, charging) are flagged in `out->flags`, never an error.
///
/// # Safety
/// `estimator` was made by [`tailless_estimator_init`]; `m` is readable; `out` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tailless_estimator_update(
    estimator: *mut TaillessEstimator,
    m: *const TaillessMeasurement,
    out: *mut TaillessEstimate,
) -> TaillessStatus {
    if estimator.is_null() || m.is_null() || out.is_null() {
        return TaillessStatus::NullPointer;
    }
    // SAFETY: initialised by tailless_estimator_init; the others valid by the contract.
    let (est, m, out) = unsafe { (&mut *estimator.cast::<Estimator>(), &*m, &mut *out) };
    *out = estimate(est.update(&measurement(m)));
    TaillessStatus::Ok
}

/// The sizes the header's constants promise, for a caller to check at start-up against
/// a library built separately.
#[unsafe(no_mangle)]
pub extern "C" fn tailless_estimator_size() -> usize {
    size_of::<Estimator>()
}

#[unsafe(no_mangle)]
pub extern "C" fn tailless_vehicle_size() -> usize {
    size_of::<VehicleStore>()
}

/// The samples of a `tailless estimate --samples-csv` file (`time_s, pack_voltage_v,
/// pack_current_a, temperature_k`, header first), for the replays: `core`'s float parsing
/// reads each back to the bits the CLI wrote, as C's `strtod`/`strtof` do. A line that
/// does not parse ends the samples.
#[allow(clippy::useless_conversion)] // f32 → Real is one with the default core
pub fn samples(text: &str) -> impl Iterator<Item = Measurement> + '_ {
    text.lines().skip(1).map_while(|line| {
        let mut f = line.split(',');
        let t = f.next()?.trim().parse::<f64>().ok()?;
        let mut next = || f.next()?.trim().parse::<f32>().ok().map(Real::from);
        Some(Measurement::new(t, next()?, next()?, next()?))
    })
}

/// One estimate as the replays print it: the sample's index, then the bits of its time,
/// charge used, state of charge, remaining charge and time, resistance scale, loiter
/// time, range, and flags.
#[derive(Debug, Clone, Copy)]
pub struct ReplayLine(usize, TaillessEstimate);

/// As the C side sees it: through [`estimate`], f32 whatever the core's scalar.
pub fn replay_line(k: usize, e: &Estimate) -> ReplayLine {
    ReplayLine(k, estimate(e))
}

impl core::fmt::Display for ReplayLine {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let e = &self.1;
        write!(
            f,
            "{} {:016x} {:016x} {:08x} {:08x} {:08x} {:08x} {:08x} {:08x} {:04x}",
            self.0,
            e.time_s.to_bits(),
            e.charge_used_ah.to_bits(),
            e.state_of_charge.to_bits(),
            e.remaining_ah.to_bits(),
            e.remaining_s.to_bits(),
            e.resistance_scale.to_bits(),
            e.loiter_remaining_s.to_bits(),
            e.range_m.to_bits(),
            e.flags
        )
    }
}

#[cfg(all(target_os = "none", feature = "panic-handler"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
