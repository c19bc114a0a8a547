//! A mission flown for a person: when it fails, where (the segment by index and kind, the
//! time and distance flown) and what the failure means for this vehicle (a table lookup
//! named as the table and axis it is, with the way out). The core's errors are small
//! `Copy` values that fit a microcontroller; the words are added here, on the host.

use tailless_core::Real;
use tailless_core::atmosphere;
use tailless_core::error::{AxisId, FlightError, TableError};
use tailless_core::math::Scalar;
use tailless_core::mission::{
    Mission, MissionRunOf, MissionState, Progress, Recorder, SegmentKind, Step, Summary,
};
use tailless_core::vehicle::VehicleOf;

/// Flies `m` to its end, every step to `rec`; a failure says where and why.
pub fn fly<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    m: &Mission,
    rec: &mut impl Recorder,
) -> anyhow::Result<Summary> {
    let mut flight = MissionRunOf::new(v, m);
    match flight.advance(rec, u32::MAX) {
        Ok(Progress::Finished) => Ok(flight.summary()),
        Ok(Progress::Running) => Err(anyhow::anyhow!(
            "{}: did not end within its step limit",
            place(m, flight.state())
        )),
        Err(e) => Err(anyhow::anyhow!("{}", failure(v, m, flight.state(), &e))),
    }
}

/// Where the mission failed and why, the core's own "segment k" said once.
pub fn failure<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    m: &Mission,
    st: &MissionState,
    e: &FlightError,
) -> String {
    let k = st.segment();
    let why = match *e {
        FlightError::LaunchSink { segment, sink_m } => {
            let allowed = match m.segments().get(segment).map(|s| s.kind) {
                Some(SegmentKind::Launch { max_sink_m, .. }) => {
                    format!(" {} m", sig(max_sink_m.to_f64()))
                }
                _ => String::new(),
            };
            format!(
                "the launch sank {} m, more than the{allowed} allowed (max_sink): a harder throw (energy), a steeper angle or more throttle",
                sig(sink_m.to_f64())
            )
        }
        _ => explain(v, e),
    };
    let why = why
        .strip_prefix(&format!("segment {k}: "))
        .or_else(|| why.strip_prefix(&format!("segment {k} ")))
        .map_or(why.clone(), str::to_string);
    format!("{}: {why}", place(m, st))
}

/// "segment 2 (cruise), 1 h 02 min (3722 s) and 85.3 km into the mission".
pub fn place(m: &Mission, st: &MissionState) -> String {
    let k = st.segment();
    let kind = m
        .segments()
        .get(k)
        .map_or("after the last", |s| s.kind.name());
    let t = st.time_s();
    let when = if t < 60.0 {
        clock(t)
    } else {
        format!("{} ({t:.0} s)", clock(t))
    };
    format!(
        "segment {k} ({kind}), {when} and {} into the mission",
        distance(st.ground_distance_m())
    )
}

fn clock(t_s: f64) -> String {
    let m = (t_s / 60.0).floor();
    if m < 1.0 {
        format!("{t_s:.1} s")
    } else if m < 60.0 {
        format!("{m:.0} min {:02.0} s", (t_s - 60.0 * m).floor())
    } else {
        format!("{:.0} h {:02.0} min", (m / 60.0).floor(), m % 60.0)
    }
}

fn distance(m: f64) -> String {
    if m < 1000.0 {
        format!("{m:.0} m")
    } else {
        format!("{:.1} km", m / 1000.0)
    }
}

/// The core's error in this vehicle's terms: a table lookup outside its range is named as
/// the table and axis it is, with what it means for the flight.
pub fn explain<const NJ: usize, const NR: usize>(v: &VehicleOf<NJ, NR>, e: &FlightError) -> String {
    let FlightError::Table(TableError::OutOfDomain {
        axis,
        value,
        min,
        max,
    }) = *e
    else {
        return e.to_string();
    };
    let aero = v.aero();
    if let Some(t) = &aero.trimmed
        && axis == AxisId::X
        && t.cd.x_axis().min() == min
        && t.cd.x_axis().max() == max
    {
        let why = if value < min {
            "the aircraft would fly faster than the tables reach (a speed given as a bare number is m/s: was \"65 ft/s\" meant?)"
        } else {
            "the aircraft would fly slower than the tables reach, near or past the stall"
        };
        return format!(
            "the trimmed drag table CD(CL, Re): CL = {} is outside its range [{}, {}]: {why}",
            sig(value.to_f64()),
            sig(min.to_f64()),
            sig(max.to_f64())
        );
    }
    if let tailless_core::aero::ClMax::Table(t) = &aero.cl_max
        && t.axis().min() == min
        && t.axis().max() == max
    {
        return format!(
            "the CLmax table over the air's kinematic viscosity: ν = {} m²/s is outside its range [{}, {}] m²/s (the air is colder, warmer or higher than the tables were made for)",
            sig(value.to_f64()),
            sig(min.to_f64()),
            sig(max.to_f64())
        );
    }
    e.to_string()
}

/// The cell voltage (V) the model gives at times strictly between two recorded steps of
/// one segment where the voltage moved by 10 mV or more, every 5 mV of the move (at most
/// 60), as (time s, cell V); none otherwise. A loiter's 300 s steps would draw the knee at
/// the end of a discharge as two straight lines. Between the steps the charge, current
/// and altitude go linearly and the cells keep the first step's dynamic state (their RC
/// branches settle in seconds, against minutes between steps). At the second step it is
/// that step's own voltage to the bit.
pub fn cell_voltage_between<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    temperature_offset_k: Real,
    a: &Step,
    b: &Step,
) -> Vec<(f64, f64)> {
    if !voltage_moved(a, b) {
        return vec![];
    }
    let moved = (b.cell_voltage_v - a.cell_voltage_v).to_f64().abs();
    let pack = v.powertrain().pack();
    let series = f64::from(pack.series());
    let n = ((moved / 0.005).ceil() as usize).min(60);
    (1..n)
        .filter_map(|k| {
            let f = k as f64 / n as f64;
            let lerp = |x: f64, y: f64| x + f * (y - x);
            let alt = lerp(a.altitude_m.to_f64(), b.altitude_m.to_f64());
            let air = atmosphere::air(Real::of(alt), temperature_offset_k).ok()?;
            let volts = pack
                .voltage_in_state_v(
                    Real::of(lerp(a.capacity_used_ah, b.capacity_used_ah)),
                    Real::of(lerp(a.pack_current_a.to_f64(), b.pack_current_a.to_f64())),
                    air.temperature_k,
                    &a.cell_state,
                )
                .ok()?;
            Some((lerp(a.time_s, b.time_s), volts.to_f64() / series))
        })
        .collect()
}

/// Whether [`cell_voltage_between`] has points to give between `a` and `b`: steps of one
/// segment the cell voltage moved 10 mV or more between. A recorder that cannot hold the
/// vehicle asks this to keep only the pairs it will need.
pub fn voltage_moved(a: &Step, b: &Step) -> bool {
    a.segment == b.segment && (b.cell_voltage_v - a.cell_voltage_v).to_f64().abs() >= 0.01
}

/// Four significant figures, as a person reads a number.
pub fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0);
    if digits <= 6 {
        let s = format!("{v:.*}", digits as usize);
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_clocks_read_as_a_person_writes_them() {
        assert_eq!(sig(0.7156899), "0.7157");
        assert_eq!(sig(2.75), "2.75");
        assert_eq!(sig(16697.4), "16697");
        assert_eq!(sig(0.0388123), "0.03881");
        assert_eq!(sig(1.3), "1.3");
        assert_eq!(sig(1.5e-5), "1.500e-5");
        assert_eq!(clock(12.34), "12.3 s");
        assert_eq!(clock(197.0), "3 min 17 s");
        assert_eq!(clock(3722.0), "1 h 02 min");
        assert_eq!(distance(850.0), "850 m");
        assert_eq!(distance(85_312.0), "85.3 km");
    }
}
