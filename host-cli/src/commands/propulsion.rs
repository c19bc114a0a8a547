use crate::cli::{FlightArgs, PointArgs, SweepArgs};
use crate::output::Output;
use anyhow::{Result, bail};
use serde_json::{Value, json};
use std::fmt::Write;
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::stack;
use tailless_core::Real;
use tailless_core::atmosphere;
use tailless_core::battery::DynamicState;
use tailless_core::math::Scalar;
use tailless_core::propulsion::{CircuitState, Conditions};
use tailless_flight::report::{js, rating_warnings, state_json};
use tailless_formats::atomic::write_atomic;
use tailless_formats::drive::{DriveFile, LoadedDrive};
use tailless_formats::units;

/// The drive and the air it flies in.
struct Setup {
    drive: LoadedDrive,
    density_kg_m3: f64,
    temperature_k: f64,
    altitude_m: f64,
    capacity_used_ah: f64,
}

fn setup(f: &FlightArgs) -> Result<Setup> {
    // Optional for clap (the point form and `sweep` share these flags), required here.
    let path = f.drive.as_ref().ok_or_else(|| {
        anyhow::anyhow!("--drive FILE is required (example: tables/itu-tailless/drive.toml)")
    })?;
    let drive = DriveFile::load(path)?;
    let standard = atmosphere::air(Real::of(f.altitude), 0.0)?;
    let offset = f
        .temperature
        .map_or(0.0, |t| t - standard.temperature_k.to_f64());
    let air = atmosphere::air(Real::of(f.altitude), Real::of(offset))?;
    Ok(Setup {
        drive,
        density_kg_m3: air.density_kg_m3.to_f64(),
        temperature_k: air.temperature_k.to_f64(),
        altitude_m: f.altitude,
        capacity_used_ah: f.capacity_used,
    })
}

impl Setup {
    fn conditions(&self, airspeed_m_s: f64) -> Conditions {
        Conditions {
            airspeed_m_s: Real::of(airspeed_m_s),
            density_kg_m3: Real::of(self.density_kg_m3),
            capacity_used_ah: Real::of(self.capacity_used_ah),
            temperature_k: Real::of(self.temperature_k),
            cell_state: DynamicState::rest(),
        }
    }
}

fn warnings(s: &CircuitState, d: &LoadedDrive) -> Vec<String> {
    rating_warnings(s, &d.powertrain)
}

pub fn point(a: &PointArgs) -> Result<Output> {
    let st = setup(&a.flight)?;
    let p = &st.drive.powertrain;
    let c = st.conditions(a.airspeed);
    let s = match (a.thrust, a.throttle) {
        (Some(t), None) => p.solve_thrust(Real::of(t), &c)?,
        (None, Some(d)) => p.solve_throttle(Real::of(d), &c)?,
        _ => bail!("give --thrust or --throttle"),
    };
    let mut warn = warnings(&s, &st.drive);
    warn.extend(st.drive.notes.iter().cloned());
    let mut obj = state_json(&s);
    obj.insert("airspeed_m_s".into(), json!(a.airspeed));
    obj.insert("altitude_m".into(), json!(st.altitude_m));
    obj.insert(
        "density_kg_m3".into(),
        json!(js(Real::of(st.density_kg_m3))),
    );
    obj.insert(
        "temperature_k".into(),
        json!(js(Real::of(st.temperature_k))),
    );
    obj.insert("capacity_used_ah".into(), json!(st.capacity_used_ah));
    obj.insert(
        "cell_model".into(),
        json!(tailless_flight::report::cell_model(p.pack())),
    );
    obj.insert("warnings".into(), json!(warn));
    obj.insert("propeller_map".into(), coverage_json(&st.drive));
    let mut text = format!(
        "{} drive(s), {}S{}P {} ({}), at {:.1} m/s, {:.0} m, {:.1} °C, {:.2} Ah used\n",
        p.drives(),
        p.pack().series(),
        p.pack().parallel(),
        st.drive.cell_name,
        tailless_flight::report::cell_model(p.pack()),
        a.airspeed,
        st.altitude_m,
        st.temperature_k - 273.15,
        st.capacity_used_ah
    );
    let _ = writeln!(
        text,
        "  thrust          {:>9.3} N ({:.3} N per drive)",
        s.thrust_n, s.thrust_per_drive_n
    );
    let _ = writeln!(text, "  throttle        {:>9.4}", s.throttle);
    let _ = writeln!(
        text,
        "  pack            {:>9.3} A  {:>8.3} V  {:>9.1} W",
        s.pack_current_a, s.pack_voltage_v, s.electrical_power_w
    );
    let _ = writeln!(
        text,
        "  cell            {:>9.3} A  {:>8.3} V",
        s.cell_current_a, s.cell_voltage_v
    );
    let _ = writeln!(
        text,
        "  ESC             {:>9.3} A  {:>8.3} V  efficiency {:.4}",
        s.esc_current_a, s.esc_voltage_v, s.esc_efficiency
    );
    let _ = writeln!(
        text,
        "  motor           {:>9.3} A  {:>8.3} V  efficiency {:.4}  {:.0} RPM  {:.4} N·m",
        s.motor_current_a, s.motor_voltage_v, s.motor_efficiency, s.motor_rpm, s.motor_torque_nm
    );
    let _ = writeln!(
        text,
        "  propeller       {:>9.0} RPM {:.4} N·m  efficiency {:.4}  J {:.3}  shaft {:.1} W",
        s.prop_rpm, s.prop_torque_nm, s.prop_efficiency, s.advance_ratio, s.shaft_power_w
    );
    let _ = writeln!(
        text,
        "  losses (W)      battery {:.1}, wires {:.1}, ESC {:.1}, motor {:.1}, gearbox {:.1}",
        s.battery_loss_w, s.wire_loss_w, s.esc_loss_w, s.motor_loss_w, s.gearbox_loss_w
    );
    let _ = writeln!(text, "{}", coverage_text(&st.drive));
    for w in &warn {
        let _ = writeln!(text, "warning: {w}");
    }
    Ok(Output {
        json: Value::Object(obj),
        text,
    })
}

pub fn sweep(a: &SweepArgs) -> Result<Output> {
    let st = setup(&a.flight)?;
    let p = &st.drive.powertrain;
    let speeds = parse_list(&a.airspeed, units::speed_m_s)?;
    let throttles = parse_list(&a.throttle, |s| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| format!("'{s}' is not a throttle"))
    })?;
    let (by_speed, xs, x_name, x_label) = match (speeds.len(), throttles.len()) {
        (_, 1) => (true, speeds.clone(), "airspeed_m_s", "Airspeed (m/s)"),
        (1, _) => (false, throttles.clone(), "throttle", "Throttle"),
        _ => bail!("sweep one of --airspeed and --throttle; give the other a single value"),
    };
    let mut rows: Vec<(f64, CircuitState)> = vec![];
    let mut skipped: Vec<Value> = vec![];
    for &x in &xs {
        let (v, d) = if by_speed {
            (x, throttles[0])
        } else {
            (speeds[0], x)
        };
        match p.solve_throttle(Real::of(d), &st.conditions(v)) {
            Ok(s) => rows.push((x, s)),
            Err(e) => skipped.push(json!({ x_name: x, "reason": e.to_string() })),
        }
    }
    let mut text = format!(
        "swept {} points of {x_name}: {} solved, {} skipped\n{}\n",
        xs.len(),
        rows.len(),
        skipped.len(),
        coverage_text(&st.drive)
    );
    for s in &skipped {
        let _ = writeln!(
            text,
            "  skipped {x_name} = {}: {}",
            s[x_name],
            s["reason"].as_str().unwrap_or("")
        );
    }
    if let Some(path) = &a.csv {
        let mut csv = String::new();
        let header: Vec<String> = std::iter::once(x_name.to_string())
            .chain(
                rows.first()
                    .map(|r| state_json(&r.1))
                    .unwrap_or_default()
                    .keys()
                    .cloned(),
            )
            .collect();
        let _ = writeln!(csv, "{}", header.join(","));
        for (x, s) in &rows {
            let vals: Vec<String> = state_json(s).values().map(|v| v.to_string()).collect();
            let _ = writeln!(csv, "{x},{}", vals.join(","));
        }
        write_atomic(path, csv.as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &a.svg {
        let pts = |f: fn(&CircuitState) -> f64| -> Vec<(f64, f64)> {
            rows.iter().map(|(x, s)| (*x, f(s))).collect()
        };
        let mut thrust = Chart::new("Thrust", x_label, "Thrust (N)");
        thrust.add("total thrust", pts(|s| s.thrust_n.to_f64()), Style::Line, 0);
        let mut current = Chart::new("Current", x_label, "Current (A)");
        current.add(
            "pack current",
            pts(|s| s.pack_current_a.to_f64()),
            Style::Line,
            1,
        );
        current.add(
            "motor current (per drive)",
            pts(|s| s.motor_current_a.to_f64()),
            Style::Dashed,
            3,
        );
        let mut eff = Chart::new("Efficiency", x_label, "Efficiency");
        eff.add(
            "propeller",
            pts(|s| s.prop_efficiency.to_f64()),
            Style::Line,
            2,
        );
        eff.add(
            "motor",
            pts(|s| s.motor_efficiency.to_f64()),
            Style::Line,
            4,
        );
        eff.add("ESC", pts(|s| s.esc_efficiency.to_f64()), Style::Line, 5);
        eff.add(
            "pack to thrust power",
            rows.iter()
                .map(|(x, s)| {
                    let v = if by_speed { *x } else { speeds[0] };
                    (*x, s.thrust_n.to_f64() * v / s.electrical_power_w.to_f64())
                })
                .collect(),
            Style::Dashed,
            0,
        );
        write_atomic(path, stack(&[thrust, current, eff]).as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    let json = json!({
        "swept": x_name,
        "points": rows.iter().map(|(x, s)| { let mut o = state_json(s); o.insert(x_name.into(), json!(x)); Value::Object(o) }).collect::<Vec<_>>(),
        "skipped": skipped,
        "propeller_map": coverage_json(&st.drive),
    });
    Ok(Output { json, text })
}

/// What the propeller map covers: its speeds and advance ratios.
fn coverage_json(d: &LoadedDrive) -> Value {
    let c = &d.coverage;
    json!({
        "diameter_m": js(d.powertrain.drive().propeller.diameter_m()),
        "rpms": c.rpms,
        "advance_ratio_axis": [c.advance_ratio_axis.0, c.advance_ratio_axis.1],
        "advance_ratio_ranges": c.advance_ratio_ranges,
    })
}

fn coverage_text(d: &LoadedDrive) -> String {
    let c = &d.coverage;
    let rpms: Vec<String> = c.rpms.iter().map(|r| format!("{r:.0}")).collect();
    format!(
        "  propeller map   {:.3} m, RPM {}, J {:.3}..{:.3}",
        d.powertrain.drive().propeller.diameter_m(),
        rpms.join(" "),
        c.advance_ratio_axis.0,
        c.advance_ratio_axis.1
    )
}

fn parse_list(s: &str, one: fn(&str) -> Result<f64, String>) -> Result<Vec<f64>> {
    units::values(s, one).map_err(anyhow::Error::msg)
}

pub fn regressions() -> Result<Output> {
    use tailless_formats::regress;
    let fits = [
        regress::motor_resistance()?,
        regress::motor_no_load_current()?,
    ];
    let mut text = String::new();
    for f in &fits {
        let terms: Vec<String> = f
            .inputs
            .iter()
            .zip(&f.coefficients[1..])
            .map(|(n, c)| format!("{n}^{c:.4}"))
            .collect();
        let _ = writeln!(
            text,
            "{}: {} = {:.5} · {}\n  R² {:.3} on {} training rows, {} on {} held out; source {}",
            f.name,
            f.output,
            f.coefficients[0].exp(),
            terms.join(" · "),
            f.r2_train,
            f.train_points,
            f.r2_test.map_or("n/a".to_string(), |r| format!("{r:.3}")),
            f.test_points,
            f.source
        );
        for (n, (lo, hi)) in f.inputs.iter().zip(&f.ranges) {
            let _ = writeln!(text, "  valid for {n} in [{lo}, {hi}]");
        }
    }
    Ok(Output {
        json: json!({ "regressions": fits }),
        text,
    })
}
