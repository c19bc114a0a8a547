//! The machine-readable results, one form for the CLI's `--json` and the browser's API:
//! the same field names, with their units, and the same numbers.

use serde_json::{Map, Value};
use tailless_core::Real;
use tailless_core::battery::{DynamicState, EcmParams, EcmState, Held, Pack, ZERO_CELSIUS_K};
use tailless_core::math::Scalar;
use tailless_core::mission::Summary;
use tailless_core::performance::{self as perf, Breguet, Climb, Flight};
use tailless_core::propulsion::{CircuitState, PowertrainOf};
use tailless_core::vehicle::VehicleOf;

/// Why a report could not be made: the core's message (naming the field, the value and
/// the allowed range), or this module's. A plain message rather than `anyhow`, so the
/// browser's first module, which reports through here, carries no error chain or
/// backtrace printer; the CLI's `?` still takes it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReportError(pub String);

impl std::fmt::Display for ReportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ReportError {}

impl From<tailless_core::FlightError> for ReportError {
    fn from(e: tailless_core::FlightError) -> Self {
        Self(e.to_string())
    }
}

impl From<tailless_core::BatteryError> for ReportError {
    fn from(e: tailless_core::BatteryError) -> Self {
        Self(e.to_string())
    }
}

/// A report, or why it could not be made.
pub type Result<T> = std::result::Result<T, ReportError>;

/// Any value as JSON (`Null` where serde refuses it, which a report's numbers, strings and
/// lists never are): [`crate::obj!`]'s values, without a panic path.
pub fn to_json<T: serde::Serialize + ?Sized>(v: &T) -> Value {
    serde_json::to_value(v).unwrap_or(Value::Null)
}

/// A core scalar as the JSON number a person would write: an `f32` widened to `f64`
/// prints as 304.79998779296875; its shortest decimal, 304.8, is the same `f32`.
pub fn js(v: Real) -> f64 {
    // Written on the stack, not into a String: a sweep calls this 27 times a point, and
    // the allocation was a third of a 10 000-point sweep's time.
    struct Digits {
        bytes: [u8; 64],
        len: usize,
    }
    impl std::fmt::Write for Digits {
        fn write_str(&mut self, s: &str) -> std::fmt::Result {
            let end = self.len + s.len();
            let to = self.bytes.get_mut(self.len..end).ok_or(std::fmt::Error)?;
            to.copy_from_slice(s.as_bytes());
            self.len = end;
            Ok(())
        }
    }
    let mut d = Digits {
        bytes: [0; 64],
        len: 0,
    };
    // The longest an f32 prints (the least subnormal, signed) is 48 characters; an f64
    // core's tiniest take the String.
    if std::fmt::Write::write_fmt(&mut d, format_args!("{v}")).is_err() {
        return format!("{v}").parse().unwrap_or(f64::NAN);
    }
    d.bytes
        .get(..d.len)
        .and_then(|b| std::str::from_utf8(b).ok())
        .and_then(|s| s.parse().ok())
        .unwrap_or(f64::NAN)
}

/// What an operating point exceeds of the drive's ratings, in words.
pub fn rating_warnings<const NJ: usize, const NR: usize>(
    s: &CircuitState,
    p: &PowertrainOf<NJ, NR>,
) -> Vec<String> {
    let mut w = vec![];
    if s.exceeded.motor_current {
        w.push(format!(
            "motor current {:.1} A exceeds its {:.0} A rating",
            s.motor_current_a,
            p.drive().motor.max_current_a
        ));
    }
    if s.exceeded.esc_current {
        w.push(format!(
            "ESC current {:.1} A exceeds its {:.0} A rating",
            s.esc_current_a,
            p.drive().esc.max_current_a
        ));
    }
    if s.exceeded.wire_ampacity {
        w.push(format!(
            "wire current {:.1} A exceeds its {:.1} A ampacity",
            s.esc_current_a,
            p.drive().wire.ampacity_a
        ));
    }
    if s.exceeded.cell_c_rate {
        w.push(format!(
            "cell current {:.1} A exceeds the cell's {:.1} A (C rating)",
            s.cell_current_a,
            p.pack().cell().max_current_a()
        ));
    }
    w
}

/// A circuit state's fields as `tailless propulsion --json` names them (units in the
/// names), in [`state_values`]' order.
pub const STATE_FIELDS: [&str; 27] = [
    "pack_current_a",
    "pack_voltage_v",
    "cell_current_a",
    "cell_voltage_v",
    "secondary_current_a",
    "esc_current_a",
    "esc_voltage_v",
    "esc_efficiency",
    "throttle",
    "motor_current_a",
    "motor_voltage_v",
    "motor_efficiency",
    "motor_rpm",
    "motor_torque_nm",
    "prop_rpm",
    "prop_torque_nm",
    "prop_efficiency",
    "advance_ratio",
    "thrust_n",
    "thrust_per_drive_n",
    "shaft_power_w",
    "electrical_power_w",
    "battery_loss_w",
    "wire_loss_w",
    "esc_loss_w",
    "motor_loss_w",
    "gearbox_loss_w",
];

/// A circuit state's values, in [`STATE_FIELDS`]' order.
pub fn state_values(s: &CircuitState) -> [Real; 27] {
    [
        s.pack_current_a,
        s.pack_voltage_v,
        s.cell_current_a,
        s.cell_voltage_v,
        s.secondary_current_a,
        s.esc_current_a,
        s.esc_voltage_v,
        s.esc_efficiency,
        s.throttle,
        s.motor_current_a,
        s.motor_voltage_v,
        s.motor_efficiency,
        s.motor_rpm,
        s.motor_torque_nm,
        s.prop_rpm,
        s.prop_torque_nm,
        s.prop_efficiency,
        s.advance_ratio,
        s.thrust_n,
        s.thrust_per_drive_n,
        s.shaft_power_w,
        s.electrical_power_w,
        s.battery_loss_w,
        s.wire_loss_w,
        s.esc_loss_w,
        s.motor_loss_w,
        s.gearbox_loss_w,
    ]
}

/// Every stage, named with its unit.
pub fn state_json(s: &CircuitState) -> Map<String, Value> {
    STATE_FIELDS
        .iter()
        .zip(state_values(s))
        .map(|(k, v)| (k.to_string(), to_json(&js(v))))
        .collect()
}

/// Stall and the two best speeds.
pub fn stall_json(
    stall_m_s: Real,
    clmax: Real,
    min_power_m_s: Real,
    min_thrust_m_s: Real,
) -> Value {
    crate::obj! {
        "stall_speed_m_s" => js(stall_m_s),
        "clmax" => js(clmax),
        "min_power_speed_m_s" => js(min_power_m_s),
        "min_thrust_speed_m_s" => js(min_thrust_m_s),
    }
}

/// The maximum level speed at a throttle, with the thrust required and available from
/// just above stall to 10 % past it (25 points).
pub fn max_speed_json<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    throttle: Real,
) -> std::result::Result<Value, tailless_core::FlightError> {
    let s = perf::max_speed(v, f, throttle)?;
    let v_stall = perf::stall_speed_m_s(v, f)?;
    let top = s.airspeed_m_s * 1.1;
    let curve: Vec<Value> = (0..=24)
        .map(|k| {
            let at = v_stall * 1.02 + (top - v_stall * 1.02) * k as Real / 24.0;
            let req = perf::thrust_required_n(v, f, at).ok().map(js);
            let avail = perf::thrust_available_n(v, f, at, throttle).ok().map(js);
            crate::obj! {
                "airspeed_m_s" => js(at),
                "thrust_required_n" => req,
                "thrust_available_n" => avail,
            }
        })
        .collect();
    Ok(crate::obj! {
        "max_speed_m_s" => js(s.airspeed_m_s),
        "drag_n" => js(s.aero.drag_n),
        "pack_current_a" => js(s.circuit.pack_current_a),
        "curve" => curve,
    })
}

/// A steady climb at an airspeed (m/s).
pub fn climb_json(airspeed_m_s: Real, c: &Climb) -> Value {
    crate::obj! {
        "airspeed_m_s" => js(airspeed_m_s),
        "rate_of_climb_m_s" => js(c.rate_of_climb_m_s),
        "gamma_deg" => c.gamma_rad.to_f64().to_degrees(),
        "pack_current_a" => js(c.circuit.pack_current_a),
        "thrust_n" => js(c.circuit.thrust_n),
    }
}

/// The service ceiling: where the best climb rate falls to `min_rate_m_s`, searched up to
/// `top_m`.
pub fn ceiling_json(ceiling_m: Real, top_m: Real, min_rate_m_s: f64) -> Value {
    crate::obj! {
        "ceiling_m" => js(ceiling_m),
        "at_search_limit" => ceiling_m >= top_m,
        "min_rate_of_climb_m_s" => min_rate_m_s,
    }
}

/// The service ceiling's climb rate, m/s (100 ft/min), and the search's top, m.
pub const CEILING_RATE_M_S: f64 = 0.508;
pub const CEILING_TOP_M: Real = 10_000.0;

/// The electric Breguet endurance (at the minimum-power speed) and range (at the
/// minimum-thrust speed) of a vehicle, with what went into them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BreguetEstimate {
    pub battery_kg: Real,
    /// Pack energy to the cutoff at the rated 1-hour current, 25 °C, W·h.
    pub energy_wh: Real,
    pub specific_energy_wh_per_kg: Real,
    pub capacity_ah: Real,
    /// Fraction of the energy used.
    pub usable: Real,
    pub endurance: Breguet,
    pub endurance_speed_m_s: Real,
    /// Thrust power over electrical power at the endurance speed.
    pub endurance_efficiency: Real,
    pub range: Breguet,
    pub range_speed_m_s: Real,
    pub range_efficiency: Real,
}

pub fn breguet_estimate<const NJ: usize, const NR: usize>(
    v: &VehicleOf<NJ, NR>,
    f: &Flight,
    usable: Real,
) -> Result<BreguetEstimate> {
    let pack = v.powertrain().pack();
    let battery_kg = pack.mass_kg().ok_or_else(|| {
        ReportError(
            "the cell has no mass_kg or specific_energy_wh_per_kg: Breguet needs the battery mass"
                .into(),
        )
    })?;
    let cell = pack.cell();
    let capacity_ah = cell.rated_capacity_ah() * Real::from(pack.parallel());
    let energy_wh = cell.energy_to_cutoff_wh(cell.rated_capacity_ah(), 298.15)?
        * Real::from(pack.series())
        * Real::from(pack.parallel());
    let esp = energy_wh / battery_kg;
    let point = |speed: Real| -> Result<(Real, Real, Real)> {
        let s = perf::steady_level(v, f, speed)?;
        let eta = s.circuit.thrust_n * speed / s.circuit.electrical_power_w;
        Ok((s.aero.cl, s.aero.cd, eta))
    };
    let air = f.air()?;
    let vp = perf::min_power_speed_m_s(v, f)?;
    let vt = perf::min_thrust_speed_m_s(v, f)?;
    let (clp, cdp, etap) = point(vp)?;
    let (clt, cdt, etat) = point(vt)?;
    let at = |eta, cl, cd| {
        perf::breguet(
            esp,
            usable,
            eta,
            cl,
            cd,
            air.density_kg_m3,
            v.reference_area_m2(),
            f.mass_kg,
            battery_kg,
        )
    };
    Ok(BreguetEstimate {
        battery_kg,
        energy_wh,
        specific_energy_wh_per_kg: esp,
        capacity_ah,
        usable,
        endurance: at(etap, clp, cdp)?,
        endurance_speed_m_s: vp,
        endurance_efficiency: etap,
        range: at(etat, clt, cdt)?,
        range_speed_m_s: vt,
        range_efficiency: etat,
    })
}

impl BreguetEstimate {
    pub fn to_json(&self) -> Value {
        crate::obj! {
            "endurance_s" => js(self.endurance.endurance_s),
            "endurance_speed_m_s" => js(self.endurance_speed_m_s),
            "range_m" => js(self.range.range_m),
            "range_speed_m_s" => js(self.range_speed_m_s),
            "battery_mass_kg" => js(self.battery_kg),
            "specific_energy_wh_per_kg" => js(self.specific_energy_wh_per_kg),
            "endurance_optimal_battery_fraction" => js(self.endurance.endurance_optimal_battery_fraction),
            "range_optimal_battery_fraction" => js(self.range.range_optimal_battery_fraction),
        }
    }
}

/// A mission's summary: totals, and one object per segment.
pub fn summary_json(s: &Summary, steps: usize) -> Value {
    let segments: Vec<Value> = s
        .segments
        .iter()
        .map(|g| {
            crate::obj! {
                "kind" => g.kind.name(),
                "duration_s" => g.duration_s,
                "distance_m" => g.distance_m,
                "air_distance_m" => g.air_distance_m,
                "energy_wh" => g.energy_wh,
                "end_reason" => g.end_reason.name(),
                "altitude_end_m" => js(g.altitude_end_m),
                "capacity_used_end_ah" => g.capacity_used_end_ah,
            }
        })
        .collect();
    crate::obj! {
        "total_time_s" => s.total_time_s,
        "energy_wh" => s.energy_wh,
        "min_cell_voltage_v" => js(s.min_cell_voltage_v),
        "max_pack_current_a" => js(s.max_pack_current_a),
        "time_to_climb_s" => s.time_to_climb_s,
        "steps" => steps,
        "segments" => segments,
    }
}

/// Which model a pack's cells fly, as JSON names it: `ecm` (their tabulated equivalent
/// circuit) or `tremblay`.
pub fn cell_model(pack: &Pack) -> &'static str {
    if pack.equivalent_circuit().is_some() {
        "ecm"
    } else {
        "tremblay"
    }
}

/// [`cell_model`] in words, with how a curve of it is drawn.
pub fn cell_model_text(pack: &Pack) -> &'static str {
    if pack.equivalent_circuit().is_some() {
        "equivalent circuit ([ecm], stepped from rest)"
    } else {
        "Tremblay ([params], static curve)"
    }
}

/// The held-edge mask of an equivalent circuit's answer in words ("" when none).
pub fn held_text(h: Held) -> String {
    let mut out = vec![];
    for (flag, name) in [
        (Held::SOC_LOW, "below the lowest charge"),
        (Held::SOC_HIGH, "above full"),
        (
            Held::COLD,
            "colder than the tables (resistances on the Arrhenius law)",
        ),
        (
            Held::HOT,
            "warmer than the tables (resistances on the Arrhenius law)",
        ),
    ] {
        if h.contains(flag) {
            out.push(name);
        }
    }
    out.join(", ")
}

/// What one cell still delivers before its cutoff from a rested state of charge, at a
/// constant current and temperature: the number the estimator uses.
#[derive(Debug, Clone, PartialEq)]
pub struct ChargeToCutoff {
    pub current_a: f64,
    pub temperature_k: f64,
    /// Charge, A·h; energy, W·h; time, s.
    pub charge_ah: f64,
    pub energy_wh: f64,
    pub time_s: f64,
    /// What the answer leans on: the tables' edges held, or their empty end reached
    /// before the cutoff ("" when nothing).
    pub note: String,
}

impl ChargeToCutoff {
    pub fn to_json(&self) -> Value {
        crate::obj! {
            "current_a" => self.current_a,
            "temperature_c" => self.temperature_k - ZERO_CELSIUS_K,
            "charge_ah" => self.charge_ah,
            "energy_wh" => self.energy_wh,
            "time_s" => self.time_s,
            "note" => self.note,
        }
    }
}

/// [`ChargeToCutoff`] of a one-cell pack (either kind) from `from_soc` (fraction of its
/// rated capacity) rested.
pub fn charge_to_cutoff(
    cell: &Pack,
    from_soc: f64,
    current_a: f64,
    temperature_k: f64,
) -> Result<ChargeToCutoff> {
    if !(0.0..=1.0).contains(&from_soc) {
        return Err(ReportError(format!(
            "the state of charge to start from is {from_soc}; give 0 to 1 (0 to 100 %)"
        )));
    }
    let t = Real::of(temperature_k);
    let full = cell.rated_capacity_ah().to_f64() / f64::from(cell.parallel());
    let from = Real::of((1.0 - from_soc) * full);
    let r = cell
        .to_cutoff(from, &DynamicState::rest(), Real::of(current_a), t)
        .map_err(|e| {
            ReportError(format!(
                "{current_a} A at {:.1} °C: {e}",
                temperature_k - ZERO_CELSIUS_K
            ))
        })?;
    let mut note = held_text(r.held);
    if !r.reached_cutoff {
        note = format!("the tables' empty end before the cutoff; {note}");
    }
    Ok(ChargeToCutoff {
        current_a,
        temperature_k,
        charge_ah: r.charge_ah,
        energy_wh: r.energy_wh,
        time_s: r.time_s,
        note,
    })
}

/// A discharge curve of one cell: capacity used (A·h) and terminal voltage (V) to the cutoff.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub current_a: f64,
    pub capacity_ah: Vec<f64>,
    pub voltage_v: Vec<f64>,
    pub capacity_to_cutoff_ah: f64,
    pub energy_wh: f64,
}

impl Curve {
    pub fn to_json(&self) -> Value {
        crate::obj! {
            "current_a" => self.current_a,
            "capacity_ah" => self.capacity_ah,
            "voltage_v" => self.voltage_v,
            "capacity_to_cutoff_ah" => self.capacity_to_cutoff_ah,
            "energy_wh" => self.energy_wh,
        }
    }
}

/// A constant-current discharge (A) at a temperature (K) of a one-cell pack to the
/// cutoff, `points` points denser towards the knee: the Tremblay cell's static curve, or
/// the equivalent circuit stepped from rest (its branches charging up as a lab's
/// discharge does, the cell heating itself).
pub fn curve_at(cell: &Pack, current_a: f64, temperature_k: f64, points: u32) -> Result<Curve> {
    // A zero current "discharges" nothing: a curve of it would be drawn, and mean nothing.
    if current_a.is_nan() || current_a <= 0.0 {
        return Err(ReportError(format!(
            "a discharge curve needs a current above 0 A, not {current_a} A"
        )));
    }
    if let Some(e) = cell.equivalent_circuit() {
        return table_curve(e, current_a, temperature_k, points);
    }
    let cell = cell.cell();
    let (i, t) = (Real::of(current_a), Real::of(temperature_k));
    let q_end = cell
        .capacity_to_cutoff_ah(i, t)
        .map_err(|e| ReportError(format!("discharge at {current_a} A: {e}")))?;
    let energy_wh = js(cell.energy_to_cutoff_wh(i, t)?);
    let mut capacity_ah = Vec::new();
    let mut voltage_v = Vec::new();
    for k in 0..points {
        let q = q_end * knee_spaced(k, points) as Real;
        capacity_ah.push(js(q));
        voltage_v.push(js(cell.voltage_v(q.min(q_end), i, t)?));
    }
    Ok(Curve {
        current_a,
        capacity_ah,
        voltage_v,
        capacity_to_cutoff_ah: js(q_end),
        energy_wh,
    })
}

/// The fraction of the way to the end of the `k`-th of `points`: denser towards the end,
/// where the voltage falls off the knee.
fn knee_spaced(k: u32, points: u32) -> f64 {
    let s = f64::from(k) / f64::from(points.max(2) - 1);
    0.3 * s + 0.7 * (1.0 - (1.0 - s) * (1.0 - s))
}

fn table_curve(
    e: &EcmParams<Real>,
    current_a: f64,
    temperature_k: f64,
    points: u32,
) -> Result<Curve> {
    let (i, t) = (Real::of(current_a), Real::of(temperature_k));
    let cut = e
        .to_cutoff(&EcmState::rested(0.0), i, t)
        .map_err(|err| ReportError(format!("discharge at {current_a} A: {err}")))?;
    // Steps of at most 0.5 % of the charge between the points, as the cutoff's search
    // takes them.
    let most = e.capacity_at_ah(t).to_f64() / 200.0;
    let mut s = EcmState::rested(0.0);
    let mut capacity_ah = Vec::new();
    let mut voltage_v = Vec::new();
    for k in 0..points {
        let q = cut.charge_ah * knee_spaced(k, points);
        while s.charge_used_ah < q - 1e-12 {
            let dq = (q - s.charge_used_ah).min(most);
            e.step(&mut s, i, t, Real::of(dq * 3600.0 / current_a));
        }
        capacity_ah.push(s.charge_used_ah);
        voltage_v.push(js(e.terminal_v(&s, i, t).0));
    }
    Ok(Curve {
        current_a,
        capacity_ah,
        voltage_v,
        capacity_to_cutoff_ah: cut.charge_ah,
        energy_wh: cut.energy_wh,
    })
}

#[cfg(test)]
mod tests {
    use super::js;
    use tailless_core::Real;

    #[test]
    fn a_scalar_is_its_shortest_decimal_to_the_ends_of_the_range() {
        assert_eq!(js(304.8), 304.8);
        if size_of::<Real>() == 4 {
            assert_eq!(js(-Real::MAX), -3.4028235e38);
            // The least subnormal prints as 47 digits after the point, signed: it fits.
            assert_eq!(js(-Real::from_bits(1)), -1e-45);
            assert_eq!(js(Real::MIN_POSITIVE), 1.1754944e-38);
        } else {
            // An f64 core's least subnormal prints 326 characters: past the buffer.
            assert_eq!(js(-Real::MAX), -(Real::MAX as f64));
            assert_eq!(js(Real::from_bits(1)), 5e-324);
        }
        assert!(js(Real::NAN).is_nan());
        assert_eq!(js(Real::INFINITY), f64::INFINITY);
        assert_eq!(js(0.0), 0.0);
    }
}
