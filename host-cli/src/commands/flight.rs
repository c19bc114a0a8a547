use crate::cli::{BundleArgs, MissionArgs, PerfArgs, PerformanceCommand};
use crate::output::Output;
use anyhow::{Result, anyhow};
use serde_json::json;
use std::fmt::Write;
use tailless_chart::Axis;
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::stack;
use tailless_core::Real;
use tailless_core::battery::{DynamicState, ZERO_CELSIUS_K};
use tailless_core::math::Scalar;
use tailless_core::mission::{Mission, SegmentKind, Step, Summary};
use tailless_core::performance::{self as perf, Flight};
use tailless_flight::flown::{cell_voltage_between, fly};
use tailless_flight::report::js;
use tailless_flight::report::{
    CEILING_RATE_M_S, CEILING_TOP_M, breguet_estimate, ceiling_json, climb_json, max_speed_json,
    stall_json, summary_json,
};
use tailless_flight::sensors::Keep;
use tailless_formats::atomic::write_atomic;
use tailless_formats::missionfile;
use tailless_formats::vehicle::{LoadedVehicle, VehicleFile};

pub fn mission(a: &MissionArgs) -> Result<Output> {
    let lv = VehicleFile::load(&a.vehicle)?;
    let m = missionfile::load(&a.mission)?;
    let mut rec = Keep::default();
    let s = fly(&lv.vehicle, &m, &mut rec)
        .map_err(|e| anyhow!("mission {}, {e}", a.mission.display()))?;
    let mut text = format!(
        "{}: {} segments, {:.1} min ({:.0} s), {:.1} Wh, min cell {:.3} V, max pack {:.1} A, time to climb {:.0} s\n\n  segment                    duration (s)  ground (m)   energy (Wh)  end            altitude (m)  used (Ah)\n",
        lv.name,
        s.segments.len(),
        s.total_time_s / 60.0,
        s.total_time_s,
        s.energy_wh,
        s.min_cell_voltage_v,
        s.max_pack_current_a,
        s.time_to_climb_s
    );
    for g in &s.segments {
        let _ = writeln!(
            text,
            "  {:<25} {:>12.1} {:>11.0} {:>13.2}  {:<14} {:>12.1} {:>10.3}",
            g.kind.name(),
            g.duration_s,
            g.distance_m,
            g.energy_wh,
            g.end_reason.name(),
            g.altitude_end_m,
            g.capacity_used_end_ah
        );
    }
    if let Some(path) = &a.csv {
        // Cells with dynamics: their state too (the RC branches' voltages, the filtered
        // current or the table cell's hysteresis, the cells' temperature), so the sag and
        // its recovery can be read.
        let pack = lv.vehicle.powertrain().pack();
        let dynamic = !pack.is_static();
        let table = pack.equivalent_circuit().is_some();
        let mut csv = String::from(
            "segment,time_s,altitude_m,airspeed_m_s,air_distance_m,ground_distance_m,capacity_used_ah,energy_wh,gamma_rad,cl,cd,pack_current_a,cell_voltage_v,throttle",
        );
        if table {
            csv.push_str(",hysteresis_v,rc1_v,rc2_v,cell_temperature_c");
        } else if dynamic {
            csv.push_str(",filtered_current_a,rc1_v,rc2_v,cell_temperature_c");
        }
        csv.push('\n');
        for p in &rec.0 {
            let _ = write!(
                csv,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                p.segment,
                p.time_s,
                js(p.altitude_m),
                js(p.airspeed_m_s),
                p.air_distance_m,
                p.ground_distance_m,
                p.capacity_used_ah,
                p.energy_wh,
                js(p.gamma_rad),
                js(p.cl),
                js(p.cd),
                js(p.pack_current_a),
                js(p.cell_voltage_v),
                js(p.throttle)
            );
            if dynamic {
                let c = &p.cell_state;
                let ambient =
                    tailless_core::atmosphere::air(p.altitude_m, m.settings().temperature_offset_k)
                        .map_or(f64::NAN, |air| air.temperature_k.to_f64());
                let t = pack.cell_temperature_k(c, Real::of(ambient));
                let _ = write!(
                    csv,
                    ",{},{},{},{}",
                    js(if table {
                        c.hysteresis_v
                    } else {
                        c.filtered_current_a
                    }),
                    js(c.rc_v[0]),
                    js(c.rc_v[1]),
                    t.to_f64() - ZERO_CELSIUS_K
                );
            }
            csv.push('\n');
        }
        write_atomic(path, csv.as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &a.svg {
        write_atomic(path, mission_svg(&lv, &m, &s, &rec.0).as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    let json = summary_json(&s, rec.0.len());
    Ok(Output { json, text })
}

/// The mission's five panels (altitude, airspeed, cell voltage, pack current, capacity
/// used), each with the segments' boundaries marked; the voltage panel with the cells'
/// cutoff and the level the discharge loiter stops at, its end drawn from the cell model.
fn mission_svg(lv: &LoadedVehicle, m: &Mission, s: &Summary, steps: &[Step]) -> String {
    let series = |f: fn(&Step) -> f64| -> Vec<(f64, f64)> {
        steps.iter().map(|p| (p.time_s / 60.0, f(p))).collect()
    };
    let mut starts = vec![];
    let mut t = 0.0;
    for g in &s.segments {
        starts.push((t / 60.0, g.kind.name()));
        t += g.duration_s;
    }
    let panel = |title: &str, y: &str, pts: Vec<(f64, f64)>| {
        let mut c = Chart::new(title, "Time (min)", y);
        c.add(title, pts, Style::Line, 0);
        for (t, name) in &starts {
            c.event(*t, *name);
        }
        c
    };
    let pack = lv.vehicle.powertrain().pack();
    let cutoff = pack.cell().cutoff_v().to_f64();
    let mut voltage = panel(
        "Cell voltage",
        "Cell voltage (V)",
        dense_cell_voltage(lv, m, steps),
    );
    voltage.level(cutoff, format!("cutoff {cutoff:.2} V"), Axis::Left);
    for g in &s.segments {
        if let SegmentKind::LoiterUntilDischarged {
            cutoff_multiple, ..
        } = g.kind
            && cutoff_multiple.to_f64() > 1.0
        {
            let stop = cutoff * cutoff_multiple.to_f64();
            voltage.level(
                stop,
                format!(
                    "loiter ends at {:.2} × cutoff, {stop:.2} V",
                    cutoff_multiple.to_f64()
                ),
                Axis::Left,
            );
        }
    }
    stack(&[
        panel(
            "Altitude",
            "Altitude (m)",
            series(|p| p.altitude_m.to_f64()),
        ),
        panel(
            "Airspeed",
            "Airspeed (m/s)",
            series(|p| p.airspeed_m_s.to_f64()),
        ),
        voltage,
        panel(
            "Pack current",
            "Pack current (A)",
            series(|p| p.pack_current_a.to_f64()),
        ),
        panel(
            "Capacity used",
            "Capacity used (A·h)",
            series(|p| p.capacity_used_ah),
        ),
    ])
}

/// The cell voltage against time (min), the model's between recorded steps where the
/// voltage moves ([`cell_voltage_between`]).
fn dense_cell_voltage(lv: &LoadedVehicle, m: &Mission, steps: &[Step]) -> Vec<(f64, f64)> {
    let offset = m.settings().temperature_offset_k;
    let mut out = vec![];
    for w in steps.windows(2) {
        out.push((w[0].time_s / 60.0, w[0].cell_voltage_v.to_f64()));
        let between = cell_voltage_between(&lv.vehicle, offset, &w[0], &w[1]);
        out.extend(between.into_iter().map(|(t, v)| (t / 60.0, v)));
    }
    if let Some(p) = steps.last() {
        out.push((p.time_s / 60.0, p.cell_voltage_v.to_f64()));
    }
    out
}

fn flight(lv: &LoadedVehicle, a: &PerfArgs) -> Flight {
    Flight {
        altitude_m: Real::of(a.altitude),
        temperature_offset_k: Real::of(a.temperature_offset),
        capacity_used_ah: Real::of(a.capacity_used),
        mass_kg: lv.vehicle.mass_kg(),
        cd0_increment: 0.0,
        cell_state: DynamicState::rest(),
    }
}

fn throttle(a: &PerfArgs) -> Result<Real> {
    if (0.0..=1.0).contains(&a.throttle) {
        Ok(Real::of(a.throttle))
    } else {
        Err(anyhow!("--throttle {} is outside [0, 1]", a.throttle))
    }
}

pub fn performance(p: &PerformanceCommand) -> Result<Output> {
    match p {
        PerformanceCommand::MaxSpeed(a) => {
            let lv = VehicleFile::load(&a.vehicle)?;
            let f = flight(&lv, a);
            let d = throttle(a)?;
            let s = perf::max_speed(&lv.vehicle, &f, d)?;
            let text = format!(
                "maximum level speed at throttle {:.2}: {:.2} m/s ({:.1} ft/s), {:.2} N, pack {:.2} A\n",
                a.throttle,
                s.airspeed_m_s,
                s.airspeed_m_s / 0.3048,
                s.aero.drag_n,
                s.circuit.pack_current_a
            );
            let json = max_speed_json(&lv.vehicle, &f, d)?;
            Ok(Output { json, text })
        }
        PerformanceCommand::Climb {
            common: a,
            airspeed,
        } => {
            let lv = VehicleFile::load(&a.vehicle)?;
            let f = flight(&lv, a);
            let d = throttle(a)?;
            let v = match airspeed {
                Some(v) => Real::of(*v),
                None => perf::min_power_speed_m_s(&lv.vehicle, &f)?,
            };
            let c = perf::steady_climb(&lv.vehicle, &f, v, d)?;
            let text = format!(
                "steady climb at {:.2} m/s, throttle {:.2}: {:.2} m/s ({:.0} ft/min), γ {:.2}°, pack {:.2} A\n",
                v,
                a.throttle,
                c.rate_of_climb_m_s,
                c.rate_of_climb_m_s / 0.3048 * 60.0,
                c.gamma_rad.to_f64().to_degrees(),
                c.circuit.pack_current_a
            );
            let json = climb_json(v, &c);
            Ok(Output { json, text })
        }
        PerformanceCommand::Ceiling(a) => {
            let lv = VehicleFile::load(&a.vehicle)?;
            let f = flight(&lv, a);
            let d = throttle(a)?;
            const TOP_M: Real = CEILING_TOP_M;
            let h = perf::ceiling_m(&lv.vehicle, &f, d, Real::of(CEILING_RATE_M_S), TOP_M)?;
            let above = h >= TOP_M;
            let text = if above {
                format!(
                    "service ceiling at throttle {:.2}: at or above the {TOP_M:.0} m search limit\n",
                    a.throttle
                )
            } else {
                format!(
                    "service ceiling at throttle {:.2}: {:.0} m ({:.0} ft)\n",
                    a.throttle,
                    h,
                    h / 0.3048
                )
            };
            let json = ceiling_json(h, TOP_M, CEILING_RATE_M_S);
            Ok(Output { json, text })
        }
        PerformanceCommand::Stall(a) => {
            let lv = VehicleFile::load(&a.vehicle)?;
            let f = flight(&lv, a);
            let vs = perf::stall_speed_m_s(&lv.vehicle, &f)?;
            let vp = perf::min_power_speed_m_s(&lv.vehicle, &f)?;
            let vt = perf::min_thrust_speed_m_s(&lv.vehicle, &f)?;
            let air = f.air()?;
            let clmax = lv.vehicle.aero().cl_max(air.kinematic_viscosity_m2_s)?;
            let text = format!(
                "stall {:.2} m/s (CLmax {:.3}); minimum power {:.2} m/s; minimum thrust {:.2} m/s\n",
                vs, clmax, vp, vt
            );
            let json = stall_json(vs, clmax, vp, vt);
            Ok(Output { json, text })
        }
        PerformanceCommand::Breguet { common: a, usable } => {
            let lv = VehicleFile::load(&a.vehicle)?;
            let f = flight(&lv, a);
            let b = breguet_estimate(&lv.vehicle, &f, Real::of(*usable))?;
            let text = format!(
                "battery {:.2} kg, {:.0} Wh ({:.0} Wh/kg, {:.1} Ah), usable {:.0} %\nendurance {:.0} min at {:.2} m/s (η {:.3}); range {:.1} km at {:.2} m/s (η {:.3})\noptimal battery fraction: {:.3} for endurance, → 1 for range (fixed non-battery weight)\n",
                b.battery_kg,
                b.energy_wh,
                b.specific_energy_wh_per_kg,
                b.capacity_ah,
                100.0 * b.usable,
                b.endurance.endurance_s / 60.0,
                b.endurance_speed_m_s,
                b.endurance_efficiency,
                b.range.range_m / 1000.0,
                b.range_speed_m_s,
                b.range_efficiency,
                b.endurance.endurance_optimal_battery_fraction
            );
            let json = b.to_json();
            Ok(Output { json, text })
        }
    }
}

pub fn bundle(a: &BundleArgs) -> Result<Output> {
    use tailless_core::table::bundle::FORMAT_VERSION;
    use tailless_core::vehicle::VehicleSpec;
    let lv = VehicleFile::load(&a.vehicle)?;
    let buf = tailless_formats::bundle::to_vec(&VehicleSpec::of(&lv.vehicle))
        .map_err(|e| anyhow!("{e}"))?;
    let n = buf.len();
    write_atomic(&a.output, &buf)?;
    let crc = u32::from_le_bytes([buf[n - 4], buf[n - 3], buf[n - 2], buf[n - 1]]);
    let text = format!(
        "wrote {} ({n} bytes, vehicle bundle kind {}, format {FORMAT_VERSION}, CRC-32 {crc:#010x})\n",
        a.output.display(),
        tailless_core::vehicle::VEHICLE_KIND
    );
    let json = json!({ "path": a.output.display().to_string(), "bytes": n, "kind": tailless_core::vehicle::VEHICLE_KIND, "format_version": FORMAT_VERSION, "crc32": crc });
    Ok(Output { json, text })
}
