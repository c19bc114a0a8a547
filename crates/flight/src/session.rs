//! What the page asks of the core, in plain Rust (so it is tested natively): a vehicle
//! read from a bundle, and its drive, performance and missions as JSON in the CLI's
//! `--json` form. Errors are the core's messages, which name the field, the value and the
//! allowed range.

use crate::flown;
use crate::report::to_json;
use crate::report::{
    CEILING_RATE_M_S, CEILING_TOP_M, breguet_estimate, ceiling_json, climb_json, curve_at, js,
    max_speed_json, rating_warnings, stall_json, state_json, summary_json,
};
use serde_json::Value;
use tailless_core::Real;
use tailless_core::atmosphere;
use tailless_core::battery::DynamicState;
use tailless_core::math::Scalar;
use tailless_core::mission::{Mission, MissionSpec, MissionState, Progress, Recorder, Step};
use tailless_core::performance::{self as perf, Flight};
use tailless_core::propulsion::Conditions;
use tailless_core::table::bundle::decode;
use tailless_core::vehicle::{Vehicle, VehicleStore};

type Result<T> = std::result::Result<T, String>;

/// The air and the pack's state an operating point is at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Where {
    /// Geopotential altitude, m.
    pub altitude_m: f64,
    /// Sea-level temperature above standard, K.
    pub temperature_offset_k: f64,
    /// Pack capacity already used, A·h.
    pub capacity_used_ah: f64,
}

/// One vehicle, in storage the page owns: the bundle's, or one the page put together
/// from its airframe (a drive, a propeller map: the second module's work, handed over as
/// a bundle).
#[derive(Debug)]
pub struct Session {
    store: Box<VehicleStore>,
    name: String,
    /// The bundle's airframe with the page's drive and propeller.
    redriven: Option<Box<VehicleStore>>,
}

fn real(v: f64) -> Real {
    Real::of(v)
}

impl Session {
    /// A session on a bundle (its bytes and file name).
    pub fn new(bundle: &[u8], name: &str) -> Result<Self> {
        let mut s = Self {
            store: Box::default(),
            name: String::new(),
            redriven: None,
        };
        s.load(bundle, name)?;
        Ok(s)
    }

    /// Reads a bundle (as `tailless tables` writes it); on an error the previous vehicle
    /// is gone and the message says why the bundle was refused.
    pub fn load(&mut self, bundle: &[u8], name: &str) -> Result<Value> {
        self.name.clear();
        self.redriven = None;
        self.store
            .load(bundle)
            .map_err(|e| format!("{name}: {e}"))?;
        self.name = name.to_string();
        self.headline()
    }

    /// The vehicle as the page has it: the bundle's with the page's drive and propeller.
    pub fn vehicle(&self) -> Result<&Vehicle> {
        match self.redriven.as_ref().and_then(|s| s.vehicle()) {
            Some(v) => Ok(v),
            None => self.bundled(),
        }
    }

    /// Flies a vehicle the page put together from the loaded bundle's airframe (the
    /// second module's `Made::bundle`); the loaded bundle stays, for
    /// [`Session::reset_vehicle`]. On an error the vehicle is unchanged.
    pub fn set_vehicle(&mut self, bundle: &[u8]) -> Result<Value> {
        let mut store = Box::<VehicleStore>::default();
        store.load(bundle).map_err(|e| format!("vehicle: {e}"))?;
        self.redriven = Some(store);
        self.headline()
    }

    /// Back to the loaded bundle's own vehicle.
    pub fn reset_vehicle(&mut self) -> Result<Value> {
        self.redriven = None;
        self.headline()
    }

    /// The vehicle as the bundle has it.
    fn bundled(&self) -> Result<&Vehicle> {
        self.store
            .vehicle()
            .ok_or_else(|| "no vehicle loaded".to_string())
    }

    /// The propeller map the vehicle flies (the bundle's, or the page's): at each of its
    /// speeds (RPM), CT, CP and η = J·CT/CP against the advance ratio J, for the page to
    /// draw before any other map is chosen.
    pub fn propeller_map(&self) -> Result<Value> {
        let p = &self.vehicle()?.powertrain().drive().propeller;
        let (ct, cp) = (p.ct_grid(), p.cp_grid());
        let j: Vec<f64> = ct.x_axis().points().iter().map(|x| js(*x)).collect();
        let curves: Vec<Value> = ct
            .y_axis()
            .points()
            .iter()
            .enumerate()
            .map(|(r, rpm)| {
                let col = |g: &tailless_core::table::Grid2<_, _>, i: usize| {
                    g.at(i, r).map_or(f64::NAN, js)
                };
                let cts: Vec<f64> = (0..j.len()).map(|i| col(ct, i)).collect();
                let cps: Vec<f64> = (0..j.len()).map(|i| col(cp, i)).collect();
                let eta: Vec<Option<f64>> = (0..j.len())
                    .map(|i| (cts[i] > 0.0 && cps[i] > 0.0).then(|| j[i] * cts[i] / cps[i]))
                    .collect();
                obj! { "rpm" => js(*rpm), "ct" => cts, "cp" => cps, "efficiency" => eta }
            })
            .collect();
        Ok(obj! { "advance_ratio" => j, "curves" => curves })
    }

    /// Mass, geometry, pack and drive, and the sea-level point performance.
    pub fn headline(&self) -> Result<Value> {
        let v = self.vehicle()?;
        let pt = v.powertrain();
        let pack = pt.pack();
        let cell = pack.cell();
        let d = pt.drive();
        let f = self.flight(v, 0.0, 0.0, 0.0);
        let stall = perf::stall_speed_m_s(v, &f).ok().map(js);
        let fastest = perf::max_speed(v, &f, 1.0).ok();
        let climb = perf::max_rate_of_climb(v, &f, 1.0).ok();
        let (rpm_min, rpm_max) = d.propeller.rpm_range();
        // Full throttle standing still at sea level, the pack full: what a thrust stand shows.
        let still = Self::conditions(
            &Where {
                altitude_m: 0.0,
                temperature_offset_k: 0.0,
                capacity_used_ah: 0.0,
            },
            0.0,
        )
        .and_then(|(c, _, _)| pt.solve_throttle(1.0, &c).map_err(|e| e.to_string()));
        let static_full = match still {
            Ok(s) => {
                obj! {
                    "thrust_n" => js(s.thrust_n),
                    "pack_current_a" => js(s.pack_current_a),
                    "prop_rpm" => js(s.prop_rpm),
                    "warnings" => rating_warnings(&s, pt),
                }
            }
            Err(e) => obj! { "error" => e },
        };
        Ok(obj! {
            "name" => self.name,
            "mass_kg" => js(v.mass_kg()),
            "cg_m" => v.cg_m().map(js),
            "reference_area_m2" => js(v.reference_area_m2()),
            "span_m" => js(v.span_m()),
            "mac_m" => js(v.mac_m()),
            "aspect_ratio" => js(v.aspect_ratio()),
            "payloads" => v.payloads().iter().map(|p| obj! {
                "name" => p.name.as_str(),
                "mass_kg" => js(p.mass_kg),
            }).collect::<Vec<_>>(),
            "pack" => obj! {
                "series" => pack.series(),
                "parallel" => pack.parallel(),
                "cell_capacity_ah" => js(pack.rated_capacity_ah() / Real::from(pack.parallel())),
                "cell_cutoff_v" => js(pack.cutoff_v()),
                "cell_model" => crate::report::cell_model(pack),
                "cell_max_current_a" => js(cell.max_current_a()),
            },
            "drive" => obj! {
                "drives" => pt.drives(),
                "motor_kv_rpm_per_v" => d.motor.kv_rad_s_per_v.to_f64() * 30.0 / std::f64::consts::PI,
                "motor_max_current_a" => js(d.motor.max_current_a),
                "esc_max_current_a" => js(d.esc.max_current_a),
                "propeller_diameter_m" => js(d.propeller.diameter_m()),
                "propeller_rpm_range" => [js(rpm_min), js(rpm_max)],
            },
            "static_full_throttle" => static_full,
            "sea_level" => obj! {
                "stall_speed_m_s" => stall,
                "max_speed_m_s" => fastest.map(|l| js(l.airspeed_m_s)),
                "max_rate_of_climb_m_s" => climb.map(|c| js(c.rate_of_climb_m_s)),
                "best_climb_speed_m_s" => climb.map(|c| js(c.airspeed_m_s)),
            },
        })
    }

    fn flight(&self, v: &Vehicle, altitude_m: f64, offset_k: f64, used_ah: f64) -> Flight {
        Flight {
            altitude_m: real(altitude_m),
            temperature_offset_k: real(offset_k),
            capacity_used_ah: real(used_ah),
            mass_kg: v.mass_kg(),
            cd0_increment: 0.0,
            cell_state: DynamicState::rest(),
        }
    }

    fn conditions(w: &Where, airspeed_m_s: f64) -> Result<(Conditions, Real, Real)> {
        let air = atmosphere::air(real(w.altitude_m), real(w.temperature_offset_k))
            .map_err(|e| e.to_string())?;
        Ok((
            Conditions {
                airspeed_m_s: real(airspeed_m_s),
                density_kg_m3: air.density_kg_m3,
                capacity_used_ah: real(w.capacity_used_ah),
                temperature_k: air.temperature_k,
                cell_state: DynamicState::rest(),
            },
            air.density_kg_m3,
            air.temperature_k,
        ))
    }

    /// The circuit at a total thrust (N) or at a throttle (0–1), every stage, as the CLI's
    /// `propulsion --json` gives it.
    pub fn propulsion(
        &self,
        w: &Where,
        airspeed_m_s: f64,
        thrust_n: Option<f64>,
        throttle: Option<f64>,
    ) -> Result<Value> {
        let pt = self.vehicle()?.powertrain();
        let (c, density, temperature) = Self::conditions(w, airspeed_m_s)?;
        let s = match (thrust_n, throttle) {
            (Some(t), None) => pt.solve_thrust(real(t), &c),
            (None, Some(d)) => pt.solve_throttle(real(d), &c),
            _ => return Err("give a thrust or a throttle, not both".into()),
        }
        .map_err(|e| e.to_string())?;
        let mut obj = state_json(&s);
        obj.insert("airspeed_m_s".into(), to_json(&airspeed_m_s));
        obj.insert("altitude_m".into(), to_json(&w.altitude_m));
        obj.insert("density_kg_m3".into(), to_json(&js(density)));
        obj.insert("temperature_k".into(), to_json(&js(temperature)));
        obj.insert("capacity_used_ah".into(), to_json(&w.capacity_used_ah));
        obj.insert("warnings".into(), to_json(&rating_warnings(&s, pt)));
        Ok(Value::Object(obj))
    }

    /// The circuit at a throttle over airspeeds, or at an airspeed over throttles; points
    /// the drive cannot reach are listed with the reason, not dropped silently.
    pub fn sweep(
        &self,
        w: &Where,
        over_airspeed: bool,
        fixed: f64,
        values: &[f64],
    ) -> Result<Value> {
        let pt = self.vehicle()?.powertrain();
        let (name, mut points, mut skipped) = (
            if over_airspeed {
                "airspeed_m_s"
            } else {
                "throttle"
            },
            vec![],
            vec![],
        );
        for &x in values {
            let (airspeed, throttle) = if over_airspeed {
                (x, fixed)
            } else {
                (fixed, x)
            };
            let (c, _, _) = Self::conditions(w, airspeed)?;
            match pt.solve_throttle(real(throttle), &c) {
                Ok(s) => {
                    let mut o = state_json(&s);
                    o.insert(name.into(), to_json(&x));
                    points.push(Value::Object(o));
                }
                Err(e) => skipped.push(obj! { name => x, "reason" => e.to_string() }),
            }
        }
        Ok(obj! { "points" => points, "skipped" => skipped })
    }

    /// Stall and the best speeds, a steady climb at a throttle (at `climb_speed_m_s`, or the
    /// minimum-power speed), the service ceiling at that throttle, and the Breguet
    /// endurance and range, as the CLI's `performance stall | climb | ceiling | breguet --json`.
    pub fn performance(
        &self,
        w: &Where,
        throttle: f64,
        climb_speed_m_s: Option<f64>,
    ) -> Result<Value> {
        let v = self.vehicle()?;
        let f = self.flight(v, w.altitude_m, w.temperature_offset_k, w.capacity_used_ah);
        let e = |e: tailless_core::FlightError| e.to_string();
        if !(0.0..=1.0).contains(&throttle) {
            return Err(format!("throttle {throttle} is outside [0, 1]"));
        }
        let vs = perf::stall_speed_m_s(v, &f).map_err(e)?;
        let vp = perf::min_power_speed_m_s(v, &f).map_err(e)?;
        let vt = perf::min_thrust_speed_m_s(v, &f).map_err(e)?;
        let air = f.air().map_err(e)?;
        let clmax = v.aero().cl_max(air.kinematic_viscosity_m2_s).map_err(e)?;
        let speed = climb_speed_m_s.map_or(vp, real);
        let climb = perf::steady_climb(v, &f, speed, real(throttle))
            .map(|c| climb_json(speed, &c))
            .unwrap_or_else(|err| obj! { "error" => err.to_string() });
        let ceiling = perf::ceiling_m(v, &f, real(throttle), real(CEILING_RATE_M_S), CEILING_TOP_M)
            .map(|h| ceiling_json(h, CEILING_TOP_M, CEILING_RATE_M_S))
            .unwrap_or_else(|err| obj! { "error" => err.to_string() });
        // The CLI's default: 80 % of the pack's energy used.
        let breguet = breguet_estimate(v, &f, 0.8)
            .map(|b| b.to_json())
            .unwrap_or_else(|err| obj! { "error" => err.to_string() });
        let max_speed = max_speed_json(v, &f, real(throttle))
            .unwrap_or_else(|err| obj! { "error" => err.to_string() });
        Ok(obj! {
            "max_speed" => max_speed,
            "stall" => stall_json(vs, clmax, vp, vt),
            "climb" => climb,
            "ceiling" => ceiling,
            "breguet" => breguet,
        })
    }

    /// Thrust required and available (at a throttle) against airspeed, at an altitude.
    pub fn thrust_curve(&self, w: &Where, throttle: f64, airspeeds: &[f64]) -> Result<Value> {
        let v = self.vehicle()?;
        let f = self.flight(v, w.altitude_m, w.temperature_offset_k, w.capacity_used_ah);
        let curve: Vec<Value> = airspeeds
            .iter()
            .map(|&s| {
                let req = perf::thrust_required_n(v, &f, real(s)).ok().map(js);
                let avail = perf::thrust_available_n(v, &f, real(s), real(throttle))
                    .ok()
                    .map(js);
                obj! {
                    "airspeed_m_s" => s,
                    "thrust_required_n" => req,
                    "thrust_available_n" => avail,
                }
            })
            .collect();
        Ok(obj! { "curve" => curve })
    }

    /// The pack's cell discharged at constant cell currents (A) at a temperature (K).
    pub fn discharge(&self, currents_a: &[f64], temperature_k: f64, points: u32) -> Result<Value> {
        let one = self.one_cell()?;
        let curves = currents_a
            .iter()
            .map(|&i| curve_at(&one, i, temperature_k, points).map(|c| c.to_json()))
            .collect::<crate::report::Result<Vec<_>>>()
            .map_err(|e| e.to_string())?;
        Ok(obj! { "temperature_k" => temperature_k, "curves" => curves })
    }

    /// One cell of the vehicle's pack, of its kind (a 1S1P pack).
    fn one_cell(&self) -> Result<tailless_core::battery::Pack> {
        let pack = self.vehicle()?.powertrain().pack();
        let mut one = tailless_core::battery::Pack::new(*pack.cell(), 1, 1)
            .and_then(|p| p.with_dynamics(*pack.dynamics()))
            .map_err(|e| format!("{e}"))?;
        one.set_equivalent_circuit(pack.equivalent_circuit())
            .map_err(|e| format!("{e}"))?;
        Ok(one)
    }

    /// What one cell of the pack still delivers to its cutoff from `from_soc` (fraction)
    /// rested, at each cell current (A) and a temperature (K): `battery capacity`'s
    /// answers, the number the estimator uses.
    pub fn charge_to_cutoff(
        &self,
        currents_a: &[f64],
        temperature_k: f64,
        from_soc: f64,
    ) -> Result<Value> {
        let one = self.one_cell()?;
        let answers = currents_a
            .iter()
            .map(|&i| {
                crate::report::charge_to_cutoff(&one, from_soc, i, temperature_k)
                    .map(|r| r.to_json())
            })
            .collect::<crate::report::Result<Vec<_>>>()
            .map_err(|e| e.to_string())?;
        Ok(obj! {
            "model" => crate::report::cell_model(&one),
            "from_soc" => from_soc,
            "temperature_k" => temperature_k,
            "answers" => answers,
        })
    }

    /// A mission bundle (the second module's `mission_bundle` of a mission file, or
    /// the page's ITU mission bundle) flown to its end: the CLI's summary and every step's time
    /// series.
    pub fn mission(&self, bundle: &[u8]) -> Result<Value> {
        let mut f = self.start_mission(bundle)?;
        if !f.advance(u32::MAX)?.finished {
            return Err(format!(
                "mission: segment {} did not end within its step limit",
                f.state.segment()
            ));
        }
        f.result()
    }

    /// A mission to fly a few steps at a time (the resumable runner), so the page can draw
    /// it as it goes; it flies the vehicle as it is now, whatever the page changes later.
    pub fn start_mission(&self, bundle: &[u8]) -> Result<MissionFlight> {
        let vehicle = Box::new(self.vehicle()?.clone());
        let mission = Box::new(
            decode::<MissionSpec>(bundle)
                .map_err(|e| format!("mission: {e}"))?
                .build()
                .map_err(|e| format!("mission: {e}"))?,
        );
        let state = Box::new(MissionState::new(&vehicle, &mission));
        Ok(MissionFlight {
            vehicle,
            mission,
            state,
            series: Series::default(),
        })
    }
}

/// A mission in flight, owning what it flies: the page's handle on the resumable runner.
#[derive(Debug)]
pub struct MissionFlight {
    vehicle: Box<Vehicle>,
    mission: Box<Mission>,
    state: Box<MissionState>,
    series: Series,
}

/// How far a [`MissionFlight`] has come.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightProgress {
    pub finished: bool,
    /// Mission time, s; the segment being flown, of how many.
    pub time_s: f64,
    pub segment: usize,
    pub segments: usize,
    /// Steps flown so far.
    pub steps: usize,
}

impl MissionFlight {
    /// Flies at most `max_steps` more steps; an error (the core's, naming the segment) ends
    /// the flight and comes back on every later call.
    pub fn advance(&mut self, max_steps: u32) -> Result<FlightProgress> {
        let p = self
            .state
            .advance(&self.vehicle, &self.mission, &mut self.series, max_steps)
            .map_err(|e| {
                format!(
                    "mission, {}",
                    flown::failure(&self.vehicle, &self.mission, &self.state, &e)
                )
            })?;
        Ok(FlightProgress {
            finished: p == Progress::Finished,
            time_s: self.state.time_s(),
            segment: self.state.segment(),
            segments: self.mission.segments().len(),
            steps: self.series.time_s.len(),
        })
    }

    /// The summary so far (the mission's, once finished) and the time series, in the
    /// CLI's `mission --json` form.
    /// The cell voltage with the model's values between the steps where it moved, as the
    /// CLI's `mission --svg` draws it: `{ time_s: [...], cell_voltage_v: [...] }`.
    fn dense_cell_voltage(&self) -> Value {
        let rec = &self.series;
        let offset = self.mission.settings().temperature_offset_k;
        let (mut t, mut v) = (vec![], vec![]);
        let mut pending = rec.moved.iter().peekable();
        for (i, (&ti, &vi)) in rec.time_s.iter().zip(&rec.cell_voltage_v).enumerate() {
            while let Some((_, a, b)) = pending.next_if(|(at, _, _)| *at == i) {
                for (tb, vb) in flown::cell_voltage_between(&self.vehicle, offset, a, b) {
                    t.push(tb);
                    v.push(vb);
                }
            }
            t.push(ti);
            v.push(vi);
        }
        obj! { "time_s" => t, "cell_voltage_v" => v }
    }

    pub fn result(&self) -> Result<Value> {
        let rec = &self.series;
        let mut out = summary_json(&self.state.summary(), rec.time_s.len());
        let series = obj! {
            "time_s" => rec.time_s,
            "altitude_m" => rec.altitude_m,
            "airspeed_m_s" => rec.airspeed_m_s,
            "cell_voltage_v" => rec.cell_voltage_v,
            "pack_current_a" => rec.pack_current_a,
            "capacity_used_ah" => rec.capacity_used_ah,
            "throttle" => rec.throttle,
            "cell_voltage_dense" => self.dense_cell_voltage(),
        };
        // Inserted, not indexed: `out["series"]` would carry Value's panic for a
        // non-object.
        if let Value::Object(m) = &mut out {
            m.insert("series".into(), series);
        }
        Ok(out)
    }
}

/// The time series a chart draws, one column a quantity.
#[derive(Debug, Default)]
struct Series {
    time_s: Vec<f64>,
    altitude_m: Vec<f64>,
    airspeed_m_s: Vec<f64>,
    cell_voltage_v: Vec<f64>,
    pack_current_a: Vec<f64>,
    capacity_used_ah: Vec<f64>,
    throttle: Vec<f64>,
    /// The step before, and the pairs of steps the cell voltage moved between (with the
    /// second's index), for [`flown::cell_voltage_between`] once the flight is read.
    last: Option<Step>,
    moved: Vec<(usize, Step, Step)>,
}

impl Recorder for Series {
    fn record(&mut self, s: &Step) {
        if let Some(a) = self.last.take()
            && flown::voltage_moved(&a, s)
        {
            self.moved.push((self.time_s.len(), a, *s));
        }
        self.last = Some(*s);
        self.time_s.push(s.time_s);
        self.altitude_m.push(js(s.altitude_m));
        self.airspeed_m_s.push(js(s.airspeed_m_s));
        self.cell_voltage_v.push(js(s.cell_voltage_v));
        self.pack_current_a.push(js(s.pack_current_a));
        self.capacity_used_ah.push(s.capacity_used_ah);
        self.throttle.push(js(s.throttle));
    }
}
