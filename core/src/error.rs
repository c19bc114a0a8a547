//! Small `Copy` error enums, one per operation family. Each says what was wrong and,
//! where a value was out of range, the value and the range allowed.

use crate::Real;
use core::fmt;

/// Which axis of a table a lookup failed on. Callers that know what the axis means
/// (airspeed, rotational speed, …) translate this into their own, named error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisId {
    /// The first axis (rows).
    X,
    /// The second axis (columns).
    Y,
}

/// Building or querying a gridded table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TableError {
    /// An axis needs at least two points.
    TooFewPoints {
        /// Points given.
        len: usize,
    },
    /// More points than the table's fixed capacity.
    CapacityExceeded {
        /// Points given.
        len: usize,
        /// Points the table holds.
        capacity: usize,
    },
    /// An axis point or table value is NaN or infinite.
    NonFinite {
        /// Index of the first such value.
        index: usize,
    },
    /// Axis points must be strictly increasing.
    NotIncreasing {
        /// Index of the first point not above the one before.
        index: usize,
    },
    /// The values do not match the axis lengths.
    ShapeMismatch {
        /// Values the axes call for.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// A query outside the axis range: tables never extrapolate.
    OutOfDomain {
        /// The axis queried.
        axis: AxisId,
        /// The value asked for.
        value: Real,
        /// The axis's first point.
        min: Real,
        /// The axis's last point.
        max: Real,
    },
    /// A query value is NaN or infinite.
    NonFiniteQuery {
        /// The axis queried.
        axis: AxisId,
    },
    /// An inverse lookup needs strictly monotone values along the row.
    NotMonotone,
    /// The target of an inverse lookup lies outside the row's values.
    TargetOutOfRange {
        /// The value searched for.
        target: Real,
        /// The row's least value.
        min: Real,
        /// The row's greatest value.
        max: Real,
    },
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::TooFewPoints { len } => write!(f, "an axis needs at least 2 points, got {len}"),
            Self::CapacityExceeded { len, capacity } => {
                write!(f, "{len} points exceed the table capacity of {capacity}")
            }
            Self::NonFinite { index } => write!(f, "value at index {index} is not finite"),
            Self::NotIncreasing { index } => {
                write!(f, "axis is not strictly increasing at index {index}")
            }
            Self::ShapeMismatch { expected, found } => {
                write!(f, "expected {expected} values, found {found}")
            }
            Self::OutOfDomain {
                axis,
                value,
                min,
                max,
            } => write!(
                f,
                "{axis:?} = {value} is outside the table's range [{min}, {max}] (no extrapolation)"
            ),
            Self::NonFiniteQuery { axis } => write!(f, "query on axis {axis:?} is not finite"),
            Self::NotMonotone => f.write_str("row is not strictly monotone: cannot invert"),
            Self::TargetOutOfRange { target, min, max } => {
                write!(
                    f,
                    "target {target} is outside the row's values [{min}, {max}]"
                )
            }
        }
    }
}

impl core::error::Error for TableError {}

/// Decoding or encoding a bundle envelope.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BundleError {
    /// Fewer bytes than the envelope's fixed header and checksum.
    Truncated {
        /// Bytes the envelope needs.
        needed: usize,
        /// Bytes given.
        available: usize,
    },
    /// The input does not start with the bundle magic bytes.
    BadMagic,
    /// A bundle written by another format version.
    UnsupportedVersion {
        /// The bundle's format version.
        found: u16,
        /// The oldest format this core reads.
        oldest: u16,
        /// The newest format this core reads.
        newest: u16,
    },
    /// The bundle holds another kind of payload than the one asked for.
    WrongKind {
        /// The payload kind the envelope says (1 cell, 2 propeller map, 3 vehicle).
        found: u16,
        /// The kind asked for.
        expected: u16,
    },
    /// Written by a core of another scalar width (f32 vs the `f64` feature).
    ScalarWidth {
        /// Width of the bundle's scalars, bits.
        found_bits: u8,
        /// Width of this core's `Real`, bits.
        expected_bits: u8,
    },
    /// The CRC-32 over header and payload does not match: the bundle is corrupt.
    ChecksumMismatch {
        /// The CRC-32 the envelope carries.
        stored: u32,
        /// The CRC-32 of the payload as read.
        computed: u32,
    },
    /// Bytes after the checksum.
    TrailingBytes {
        /// Bytes after the payload.
        extra: usize,
    },
    /// The payload passed the checksum but is not a valid value of its kind.
    Payload,
    /// The output buffer is too small to encode into.
    BufferTooSmall,
}

impl fmt::Display for BundleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Truncated { needed, available } => {
                write!(f, "bundle truncated: needs {needed} bytes, has {available}")
            }
            Self::BadMagic => f.write_str("not a tailless bundle (bad magic bytes)"),
            Self::UnsupportedVersion {
                found,
                oldest,
                newest,
            } => write!(
                f,
                "bundle format version {found} is not supported (this build reads versions {oldest} to {newest}); regenerate it"
            ),
            Self::ScalarWidth {
                found_bits,
                expected_bits,
            } => write!(
                f,
                "bundle was written by a {found_bits}-bit core and this core is {expected_bits}-bit: write it again with a core of this width"
            ),
            Self::WrongKind { found, expected } => {
                write!(
                    f,
                    "bundle holds payload kind {found}, expected kind {expected}"
                )
            }
            Self::ChecksumMismatch { stored, computed } => write!(
                f,
                "bundle is corrupt: CRC-32 {computed:#010x} does not match the stored {stored:#010x}"
            ),
            Self::TrailingBytes { extra } => write!(f, "{extra} unexpected bytes after the bundle"),
            Self::Payload => f.write_str("bundle payload does not decode as its declared kind"),
            Self::BufferTooSmall => f.write_str("output buffer too small for the bundle"),
        }
    }
}

impl core::error::Error for BundleError {}

/// Loading a bundle into storage the caller owns: the envelope or its bytes are bad, a
/// table in it is not valid, or a part is outside its range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadError {
    /// The envelope is bad: magic, version, kind, scalar width, checksum or length.
    Bundle(BundleError),
    /// The table named `table` (e.g. `propeller.ct`) failed its checks.
    Table {
        /// The table's name.
        table: &'static str,
        /// What is wrong with it.
        error: TableError,
    },
    /// A part of the vehicle is outside its range.
    Invalid(FlightError),
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Bundle(e) => e.fmt(f),
            Self::Table { table, error } => write!(f, "table {table}: {error}"),
            Self::Invalid(e) => e.fmt(f),
        }
    }
}

impl core::error::Error for LoadError {}

impl From<BundleError> for LoadError {
    fn from(e: BundleError) -> Self {
        Self::Bundle(e)
    }
}

impl From<FlightError> for LoadError {
    fn from(e: FlightError) -> Self {
        Self::Invalid(e)
    }
}

impl From<PropulsionError> for LoadError {
    fn from(e: PropulsionError) -> Self {
        Self::Invalid(FlightError::from(e))
    }
}

impl From<BatteryError> for LoadError {
    fn from(e: BatteryError) -> Self {
        Self::Invalid(FlightError::from(e))
    }
}

/// The standard atmosphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AtmosphereError {
    /// Altitude (geopotential, m) outside the modelled layers.
    AltitudeOutOfRange {
        /// The altitude asked for, m.
        altitude_m: Real,
        /// The model's lowest altitude, m.
        min_m: Real,
        /// The model's highest altitude, m.
        max_m: Real,
    },
    /// Sea-level temperature offset (K) outside the allowed range.
    TemperatureOffsetOutOfRange {
        /// The offset asked for, K.
        offset_k: Real,
        /// The least offset allowed, K.
        min_k: Real,
        /// The greatest offset allowed, K.
        max_k: Real,
    },
    /// An input is NaN or infinite.
    NonFinite {
        /// The input's name.
        field: &'static str,
    },
}

impl fmt::Display for AtmosphereError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::AltitudeOutOfRange {
                altitude_m,
                min_m,
                max_m,
            } => write!(
                f,
                "altitude {altitude_m} m is outside the atmosphere model's range [{min_m}, {max_m}] m"
            ),
            Self::TemperatureOffsetOutOfRange {
                offset_k,
                min_k,
                max_k,
            } => write!(
                f,
                "temperature offset {offset_k} K is outside the allowed range [{min_k}, {max_k}] K"
            ),
            Self::NonFinite { field } => write!(f, "{field} is not a finite number"),
        }
    }
}

impl core::error::Error for AtmosphereError {}

/// A bracketed root search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveError {
    /// The function has the same sign at both ends of the bracket.
    NotBracketed,
    /// The iteration cap was reached before the tolerance.
    NotConverged {
        /// Iterations spent.
        iterations: u32,
    },
    /// The function returned NaN or infinity inside the bracket.
    NonFinite,
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NotBracketed => f.write_str("no sign change in the search interval"),
            Self::NotConverged { iterations } => {
                write!(f, "did not converge in {iterations} iterations")
            }
            Self::NonFinite => f.write_str("function not finite inside the search interval"),
        }
    }
}

impl core::error::Error for SolveError {}

/// Building or evaluating a battery cell or pack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BatteryError {
    /// A cell parameter outside its allowed range.
    InvalidParameter {
        /// The field's name.
        field: &'static str,
        /// The value given.
        value: Real,
        /// The least allowed.
        min: Real,
        /// The greatest allowed.
        max: Real,
    },
    /// An input (current, capacity used, temperature, voltage) is NaN or infinite.
    NonFiniteInput {
        /// The input's name.
        field: &'static str,
    },
    /// Discharge current (A) is negative: the model covers discharge only.
    NegativeCurrent {
        /// The current given, A.
        current_a: Real,
    },
    /// Capacity used (A·h) is negative.
    NegativeCapacityUsed {
        /// The capacity used given, A·h.
        capacity_used_ah: Real,
    },
    /// Capacity used has reached the cell's maximum capacity at this current and
    /// temperature: the polarization term is singular there.
    Exhausted {
        /// Capacity used, A·h.
        capacity_used_ah: Real,
        /// The cell's maximum at this current and temperature, A·h.
        max_capacity_ah: Real,
    },
    /// Temperature and Peukert effects leave no capacity at all.
    NoCapacity {
        /// The capacity left, A·h.
        capacity_ah: Real,
    },
    /// At this current the cell is below its cutoff voltage even when full.
    BelowCutoffWhenFull {
        /// The full cell's voltage at this current, V.
        voltage_v: Real,
        /// The cutoff, V.
        cutoff_v: Real,
    },
    /// Ageing has used up the cell's whole rated capacity.
    WornOut,
    /// A computed voltage is not finite (the inputs sit on a singular point).
    NonFiniteResult,
    /// An internal root search failed.
    Solve(SolveError),
    /// An equivalent-circuit cell's open-circuit voltage does not rise with the state of
    /// charge between this point and the one before it.
    OcvNotIncreasing {
        /// The state-of-charge point.
        soc_index: usize,
        /// The temperature row.
        temperature_index: usize,
    },
}

impl fmt::Display for BatteryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::InvalidParameter {
                field,
                value,
                min,
                max,
            } => {
                write!(
                    f,
                    "cell parameter {field} = {value} is outside [{min}, {max}]"
                )
            }
            Self::NonFiniteInput { field } => write!(f, "{field} is not a finite number"),
            Self::NegativeCurrent { current_a } => write!(
                f,
                "current {current_a} A is negative: the cell model covers discharge (current >= 0) only"
            ),
            Self::NegativeCapacityUsed { capacity_used_ah } => {
                write!(f, "capacity used {capacity_used_ah} Ah is negative")
            }
            Self::Exhausted {
                capacity_used_ah,
                max_capacity_ah,
            } => write!(
                f,
                "capacity used {capacity_used_ah} Ah reaches the cell's maximum {max_capacity_ah} Ah at this current and temperature"
            ),
            Self::NoCapacity { capacity_ah } => write!(
                f,
                "temperature and current leave a cell capacity of {capacity_ah} Ah: nothing to discharge"
            ),
            Self::BelowCutoffWhenFull {
                voltage_v,
                cutoff_v,
            } => write!(
                f,
                "at this current the full cell gives {voltage_v} V, already below its cutoff {cutoff_v} V"
            ),
            Self::WornOut => f.write_str("ageing derate leaves no rated capacity"),
            Self::NonFiniteResult => f.write_str("cell voltage is not finite at these inputs"),
            Self::Solve(e) => write!(f, "cell inverse: {e}"),
            Self::OcvNotIncreasing {
                soc_index,
                temperature_index,
            } => write!(
                f,
                "ocv_v at temperature {temperature_index}, state of charge point {soc_index} is not above the point before it: the open-circuit voltage must rise with the charge"
            ),
        }
    }
}

impl core::error::Error for BatteryError {}

impl From<SolveError> for BatteryError {
    fn from(e: SolveError) -> Self {
        Self::Solve(e)
    }
}

/// Building a drive component or solving the propulsion circuit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PropulsionError {
    /// A component parameter outside its allowed range.
    InvalidParameter {
        /// The field's name.
        field: &'static str,
        /// The value given.
        value: Real,
        /// The least allowed.
        min: Real,
        /// The greatest allowed.
        max: Real,
    },
    /// A query outside the propeller map: the axis ("airspeed_m_s", "rpm",
    /// "advance_ratio"), the value and the map's range. Maps never extrapolate.
    OffMap {
        /// The axis: `airspeed_m_s`, `rpm` or `advance_ratio`.
        axis: &'static str,
        /// The value asked for.
        value: Real,
        /// The map's least value on the axis.
        min: Real,
        /// The map's greatest value on the axis.
        max: Real,
    },
    /// The prescribed thrust (N, per drive) is outside what the map gives at this airspeed.
    ThrustOffMap {
        /// The thrust asked for, N per drive.
        thrust_n: Real,
        /// The least the map gives here, N.
        min_n: Real,
        /// The most the map gives here, N.
        max_n: Real,
    },
    /// The prescribed throttle is outside what the map reaches at this airspeed.
    ThrottleOffMap {
        /// The throttle asked for.
        throttle: Real,
        /// The least throttle the map reaches here.
        min: Real,
        /// The most throttle the map reaches here.
        max: Real,
    },
    /// The motor needs more voltage than the ESC has: throttle above 1.
    ThrottleAboveOne {
        /// The throttle the motor would need.
        throttle: Real,
    },
    /// The requested throttle is not in [0, 1].
    ThrottleOutOfRange {
        /// The throttle asked for.
        throttle: Real,
    },
    /// The battery cannot deliver the electrical power the drives need at any current.
    PowerUnavailable {
        /// The power the drives need, W.
        required_w: Real,
    },
    /// The cells would sag below their cutoff voltage.
    BelowCutoff {
        /// The cell voltage it would reach, V.
        cell_voltage_v: Real,
        /// The cutoff, V.
        cutoff_v: Real,
    },
    /// The ESC efficiency model left (0, 1] at this operating point.
    EscEfficiencyOutOfRange {
        /// The efficiency the law gave.
        efficiency: Real,
    },
    /// The propeller map holds no usable data (bad table).
    Table(TableError),
    /// The battery model failed at the circuit's operating point.
    Battery(BatteryError),
    /// An internal root search failed.
    Solve(SolveError),
}

impl fmt::Display for PropulsionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::InvalidParameter {
                field,
                value,
                min,
                max,
            } => {
                write!(f, "{field} = {value} is outside [{min}, {max}]")
            }
            Self::OffMap {
                axis,
                value,
                min,
                max,
            } => write!(
                f,
                "{axis} = {value} is outside the propeller map's range [{min}, {max}] (no extrapolation)"
            ),
            Self::ThrustOffMap {
                thrust_n,
                min_n,
                max_n,
            } => write!(
                f,
                "thrust {thrust_n} N per drive is outside what the propeller map gives at this airspeed, [{min_n}, {max_n}] N"
            ),
            Self::ThrottleOffMap { throttle, min, max } => write!(
                f,
                "throttle {throttle} is outside what the propeller map reaches at this airspeed, [{min}, {max}]"
            ),
            Self::ThrottleAboveOne { throttle } => write!(
                f,
                "the motor needs throttle {throttle} > 1: the battery voltage is too low for this thrust"
            ),
            Self::ThrottleOutOfRange { throttle } => {
                write!(f, "throttle {throttle} is outside [0, 1]")
            }
            Self::PowerUnavailable { required_w } => write!(
                f,
                "the battery cannot supply {required_w} W to the drives at any current"
            ),
            Self::BelowCutoff {
                cell_voltage_v,
                cutoff_v,
            } => write!(
                f,
                "the cells would sag to {cell_voltage_v} V, below their cutoff {cutoff_v} V"
            ),
            Self::EscEfficiencyOutOfRange { efficiency } => write!(
                f,
                "the ESC efficiency model gives {efficiency}, outside (0, 1], at this operating point"
            ),
            Self::Table(e) => write!(f, "propeller map: {e}"),
            Self::Battery(e) => write!(f, "battery: {e}"),
            Self::Solve(e) => write!(f, "propulsion circuit: {e}"),
        }
    }
}

impl core::error::Error for PropulsionError {}

impl From<BatteryError> for PropulsionError {
    fn from(e: BatteryError) -> Self {
        Self::Battery(e)
    }
}

impl From<SolveError> for PropulsionError {
    fn from(e: SolveError) -> Self {
        Self::Solve(e)
    }
}

impl From<TableError> for PropulsionError {
    fn from(e: TableError) -> Self {
        Self::Table(e)
    }
}

/// Aerodynamics, point performance and missions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FlightError {
    /// A parameter or input outside its allowed range.
    InvalidParameter {
        /// The field's name.
        field: &'static str,
        /// The value given.
        value: Real,
        /// The least allowed.
        min: Real,
        /// The greatest allowed.
        max: Real,
    },
    /// A mission segment's field outside its allowed range.
    InvalidSegment {
        /// The segment's index, from 0.
        segment: usize,
        /// The field's name.
        field: &'static str,
        /// The value given.
        value: Real,
        /// The least allowed.
        min: Real,
        /// The greatest allowed.
        max: Real,
    },
    /// An integration step that did not advance the time (a step below the clock's
    /// resolution): the segment cannot end.
    TimeStalled {
        /// The segment's index, from 0.
        segment: usize,
    },
    /// The lift coefficient needed (CL) exceeds CLmax: below stall speed.
    Stall {
        /// The lift coefficient needed.
        cl: Real,
        /// The most the wing gives here.
        cl_max: Real,
    },
    /// Thrust is less than drag at every climb angle.
    CannotClimb {
        /// Thrust less the level-flight drag at this airspeed, N (not positive).
        excess_thrust_n: Real,
    },
    /// Thrust exceeds weight plus drag: the steady climb would be vertical.
    Vertical,
    /// The turn's two given quantities are inconsistent (e.g. load factor below 1).
    ImpossibleTurn,
    /// No speed in the searched range satisfies the condition (e.g. max speed below stall).
    NoSolution,
    /// A mission segment starts at another altitude than the previous one ended at.
    AltitudeDiscontinuity {
        /// The segment's index, from 0.
        segment: usize,
        /// Where the previous segment ended, m.
        expected_m: Real,
        /// Where this one says it starts, m.
        found_m: Real,
    },
    /// A launch sank more than allowed below its start.
    LaunchSink {
        /// The segment's index, from 0.
        segment: usize,
        /// How far it sank below its start, m.
        sink_m: Real,
    },
    /// A segment did not reach its end within its time limit.
    SegmentTimeout {
        /// The segment's index, from 0.
        segment: usize,
    },
    /// The payload to drop is not on board.
    UnknownPayload {
        /// The segment's index, from 0.
        segment: usize,
    },
    /// The mission holds more segments, or the vehicle more payloads, than fit.
    CapacityExceeded,
    /// A table lookup failed.
    Table(TableError),
    /// The propulsion circuit failed.
    Propulsion(PropulsionError),
    /// The atmosphere model refused the altitude or day.
    Atmosphere(AtmosphereError),
    /// A root search failed.
    Solve(SolveError),
}

impl fmt::Display for FlightError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::InvalidParameter {
                field,
                value,
                min,
                max,
            } => {
                write!(f, "{field} = {value} is outside [{min}, {max}]")
            }
            Self::InvalidSegment {
                segment,
                field,
                value,
                min,
                max,
            } => write!(
                f,
                "segment {segment}: {field} = {value} is outside [{min}, {max}]"
            ),
            Self::TimeStalled { segment } => write!(
                f,
                "segment {segment}: a step did not advance the time (step below the clock's resolution)"
            ),
            Self::Stall { cl, cl_max } => {
                write!(
                    f,
                    "the lift coefficient needed, {cl}, exceeds CLmax {cl_max}: below stall speed"
                )
            }
            Self::CannotClimb { excess_thrust_n } => write!(
                f,
                "cannot climb: thrust minus drag is {excess_thrust_n} N at zero climb angle"
            ),
            Self::Vertical => {
                f.write_str("thrust exceeds weight: the steady climb would be vertical")
            }
            Self::ImpossibleTurn => f.write_str(
                "the turn's two given quantities are inconsistent (load factor must exceed 1)",
            ),
            Self::NoSolution => {
                f.write_str("no speed in the searched range satisfies the condition")
            }
            Self::AltitudeDiscontinuity {
                segment,
                expected_m,
                found_m,
            } => write!(
                f,
                "segment {segment} starts at {found_m} m but the previous one ended at {expected_m} m"
            ),
            Self::LaunchSink { segment, sink_m } => {
                write!(
                    f,
                    "segment {segment}: the launch sank {sink_m} m, more than allowed"
                )
            }
            Self::SegmentTimeout { segment } => {
                write!(
                    f,
                    "segment {segment} did not reach its end within its time limit"
                )
            }
            Self::UnknownPayload { segment } => {
                write!(f, "segment {segment} drops a payload that is not on board")
            }
            Self::CapacityExceeded => {
                f.write_str("more segments or payloads than the fixed capacity")
            }
            Self::Table(e) => write!(f, "aerodynamic table: {e}"),
            Self::Propulsion(e) => write!(f, "{e}"),
            Self::Atmosphere(e) => write!(f, "{e}"),
            Self::Solve(e) => write!(f, "performance: {e}"),
        }
    }
}

impl core::error::Error for FlightError {}

impl FlightError {
    /// `value` if it is finite and in `[min, max]`, else the error naming `field`.
    #[inline(always)]
    pub(crate) fn check(
        field: &'static str,
        value: Real,
        min: Real,
        max: Real,
    ) -> Result<Real, Self> {
        in_range(field, value, min, max)
    }
}

/// An error family that can say a field is outside its allowed range.
pub(crate) trait OutOfRange {
    fn out_of_range(field: &'static str, value: Real, min: Real, max: Real) -> Self;
}

macro_rules! out_of_range {
    ($($family:ident),*) => {$(
        impl OutOfRange for $family {
            fn out_of_range(field: &'static str, value: Real, min: Real, max: Real) -> Self {
                Self::InvalidParameter { field, value, min, max }
            }
        }
    )*};
}
out_of_range!(BatteryError, PropulsionError, FlightError);

/// The core's one range check: `value` if it is finite and in `[min, max]`, else `E`'s
/// error naming `field`, its value and the range. Each family calls it through a typed
/// `check`.
// One call per checked field instead of the error built inline at each: code size on a
// microcontroller (one copy per family, as before).
#[inline(never)]
pub(crate) fn in_range<E: OutOfRange>(
    field: &'static str,
    value: Real,
    min: Real,
    max: Real,
) -> Result<Real, E> {
    if value.is_finite() && value >= min && value <= max {
        Ok(value)
    } else {
        Err(E::out_of_range(field, value, min, max))
    }
}

impl From<TableError> for FlightError {
    fn from(e: TableError) -> Self {
        Self::Table(e)
    }
}

impl From<PropulsionError> for FlightError {
    fn from(e: PropulsionError) -> Self {
        Self::Propulsion(e)
    }
}

impl From<AtmosphereError> for FlightError {
    fn from(e: AtmosphereError) -> Self {
        Self::Atmosphere(e)
    }
}

impl From<SolveError> for FlightError {
    fn from(e: SolveError) -> Self {
        Self::Solve(e)
    }
}

impl From<BatteryError> for FlightError {
    fn from(e: BatteryError) -> Self {
        Self::Propulsion(PropulsionError::Battery(e))
    }
}
