//! A fixed vehicle and mission against uncertain conditions (the thesis's 10.6): each
//! case flies the whole mission through the core in-process, with no external program.
//! Cases run in parallel, and every case is seeded from its index so the results do
//! not depend on the thread count.

use anyhow::{Result, anyhow, bail};
use rayon::prelude::*;
use serde::Serialize;
use tailless_core::Real;
use tailless_core::battery::{Cell, Pack};
use tailless_core::math::Scalar;
use tailless_core::mission::{Mission, NullRecorder, Segment, SegmentKind};
use tailless_core::propulsion::Powertrain;
use tailless_core::vehicle::Vehicle;

/// What an uncertain parameter changes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Knob {
    /// Sea-level air temperature, K (the mission's offset from the standard 288.15 K).
    SeaLevelTemperatureK,
    /// Headwind, m/s.
    HeadwindMS,
    /// Avionics and payload current beside the drives', A.
    SecondaryCurrentA,
    /// Empty mass over take-off mass. The payload and battery masses are held, so the
    /// take-off mass is `m0·(1 − f0)/(1 − f)`, `f0` the vehicle's own fraction.
    EmptyWeightFraction { baseline: f64 },
    /// The altitude of the mission's last climb (the loiter's), m.
    LoiterAltitudeM,
    /// Cell age in cycles, as a linear loss of capacity per cycle (a fraction).
    CellAgeCycles { loss_per_cycle: f64 },
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Uncertain {
    pub name: String,
    pub knob: Knob,
    /// The range sampled, in SI (fractions and cycles as they are).
    pub low: f64,
    pub high: f64,
    /// How the values spread over the range.
    pub shape: Shape,
}

/// A parameter's distribution over its range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Shape {
    Uniform,
    /// Peaked at `mode`, falling linearly to the range's ends.
    Triangular {
        mode: f64,
    },
    /// Normal of `mean` and `sd`, truncated to the range.
    Normal {
        mean: f64,
        sd: f64,
    },
}

impl Uncertain {
    /// The value at the quantile `u` in [0, 1) (a Latin-hypercube coordinate), by the
    /// inverse of the distribution's CDF.
    pub fn at(&self, u: f64) -> f64 {
        let (a, b) = (self.low, self.high);
        match self.shape {
            Shape::Uniform => a + u * (b - a),
            Shape::Triangular { mode: c } => {
                let fc = if b > a { (c - a) / (b - a) } else { 0.5 };
                if u < fc {
                    a + (u * (b - a) * (c - a)).sqrt()
                } else {
                    b - ((1.0 - u) * (b - a) * (b - c)).sqrt()
                }
            }
            Shape::Normal { mean, sd } => {
                let (pa, pb) = (phi((a - mean) / sd), phi((b - mean) / sd));
                let p = (pa + u * (pb - pa)).clamp(1e-300, 1.0 - 1e-16);
                (mean + sd * phi_inverse(p)).clamp(a, b)
            }
        }
    }

    /// Checks the shape's numbers against the range.
    pub fn check(&self) -> Result<()> {
        match self.shape {
            Shape::Uniform => Ok(()),
            Shape::Triangular { mode } if (self.low..=self.high).contains(&mode) => Ok(()),
            Shape::Triangular { mode } => bail!(
                "{}: mode {mode} outside the range {} .. {}",
                self.name,
                self.low,
                self.high
            ),
            Shape::Normal { mean, sd } if sd > 0.0 && mean.is_finite() => Ok(()),
            Shape::Normal { sd, .. } => bail!("{}: sd {sd}: above 0", self.name),
        }
    }
}

/// The standard normal CDF.
fn phi(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// The standard normal quantile: Acklam's rational approximation (relative error below
/// 1.2e-9), refined by one Halley step on [`phi`].
fn phi_inverse(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    let e = phi(x) - p;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (x * x / 2.0).exp();
    x - u / (1.0 + x * u / 2.0)
}

/// One case: its inputs (in the order of the parameters) and what the mission gave.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    pub index: usize,
    pub inputs: Vec<f64>,
    pub endurance_s: Option<f64>,
    pub energy_wh: Option<f64>,
    pub min_cell_voltage_v: Option<f64>,
    pub time_to_climb_s: Option<f64>,
    pub failure: Option<String>,
}

use crate::sampling::latin_hypercube;

/// The vehicle and mission of one case.
fn case_inputs(
    base: &Vehicle,
    mission: &Mission,
    params: &[Uncertain],
    x: &[f64],
) -> Result<(Box<Vehicle>, Mission)> {
    let mut parts = base.parts();
    let mut settings = *mission.settings();
    let mut segments: Vec<Segment> = mission.segments().to_vec();
    let mut pack = *base.powertrain().pack();
    let mut secondary = base.powertrain().secondary_current_a();
    for (p, v) in params.iter().zip(x) {
        match p.knob {
            Knob::SeaLevelTemperatureK => {
                settings.temperature_offset_k = Real::of(v - 288.15);
            }
            Knob::HeadwindMS => settings.headwind_m_s = Real::of(*v),
            Knob::SecondaryCurrentA => secondary = Real::of(*v),
            Knob::EmptyWeightFraction { baseline } => {
                let m0 = Scalar::to_f64(parts.mass_kg);
                parts.mass_kg = Real::of(m0 * (1.0 - baseline) / (1.0 - v));
            }
            Knob::LoiterAltitudeM => {
                let climb = segments
                    .iter_mut()
                    .rev()
                    .find_map(|s| match &mut s.kind {
                        SegmentKind::Climb { to_altitude_m, .. } => Some(to_altitude_m),
                        _ => None,
                    })
                    .ok_or_else(|| anyhow!("loiter_altitude: the mission has no climb"))?;
                *climb = Real::of(*v);
            }
            Knob::CellAgeCycles { loss_per_cycle } => {
                let keep = Real::of(1.0 - loss_per_cycle * v);
                let mut c = *pack.cell().params();
                c.capacity_ah *= keep;
                c.nominal_capacity_ah = c.nominal_capacity_ah.map(|q| q * keep);
                let cell = Cell::new(c).map_err(|e| anyhow!("cell_age: {e}"))?;
                let old = base.powertrain().pack();
                pack = Pack::new(cell, pack.series(), pack.parallel())
                    .and_then(|p| p.with_dynamics(*old.dynamics()))
                    .map_err(|e| anyhow!("cell_age: {e}"))?;
                // The tabulated cell ages as its capacities shrink alike.
                if let Some(e) = old.equivalent_circuit() {
                    let mut aged = *e;
                    for q in &mut aged.capacity_ah {
                        *q *= keep;
                    }
                    pack.set_equivalent_circuit(Some(&aged))
                        .map_err(|e| anyhow!("cell_age: {e}"))?;
                }
            }
        }
    }
    let pt = base.powertrain();
    parts.powertrain = Powertrain::new(pack, pt.drive().clone(), pt.drives(), secondary)
        .map_err(|e| anyhow!("{e}"))?;
    let v = Vehicle::new(parts).map_err(|e| anyhow!("{e}"))?;
    let m = Mission::new(&segments, settings).map_err(|e| anyhow!("{e}"))?;
    Ok((Box::new(v), m))
}

/// Every case of the study; `progress` is called once a case (from any thread).
pub fn run_study(
    base: &Vehicle,
    mission: &Mission,
    params: &[Uncertain],
    cases: usize,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Case>> {
    if cases == 0 || cases > 1_000_000 {
        bail!("cases {cases}: 1 .. 1000000");
    }
    for p in params {
        p.check()?;
        if !(p.low.is_finite() && p.high.is_finite() && p.high >= p.low) {
            bail!(
                "{}: range {} .. {} (low at most high)",
                p.name,
                p.low,
                p.high
            );
        }
    }
    let unit = latin_hypercube(cases, params.len(), seed);
    Ok(unit
        .par_iter()
        .enumerate()
        .map(|(index, u)| {
            let inputs: Vec<f64> = params.iter().zip(u).map(|(p, t)| p.at(*t)).collect();
            let flown = case_inputs(base, mission, params, &inputs)
                .and_then(|(v, m)| tailless_flight::flown::fly(&v, &m, &mut NullRecorder));
            progress();
            match flown {
                Ok(s) => Case {
                    index,
                    inputs,
                    endurance_s: Some(s.total_time_s),
                    energy_wh: Some(s.energy_wh),
                    min_cell_voltage_v: Some(Scalar::to_f64(s.min_cell_voltage_v)),
                    time_to_climb_s: Some(s.time_to_climb_s),
                    failure: None,
                },
                Err(e) => Case {
                    index,
                    inputs,
                    endurance_s: None,
                    energy_wh: None,
                    min_cell_voltage_v: None,
                    time_to_climb_s: None,
                    failure: Some(e.to_string()),
                },
            }
        })
        .collect())
}

/// A response's distribution over the cases that flew.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Distribution {
    pub cases: usize,
    pub mean: f64,
    pub p5: f64,
    pub p50: f64,
    pub p95: f64,
    pub min: f64,
    pub max: f64,
}

/// Percentiles by linear interpolation between order statistics.
pub fn distribution(values: &[f64]) -> Option<Distribution> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let x = p * (v.len() - 1) as f64;
        let (i, f) = (x.floor() as usize, x.fract());
        let hi = v.get(i + 1).copied().unwrap_or(v[i]);
        v[i] + f * (hi - v[i])
    };
    Some(Distribution {
        cases: v.len(),
        mean: v.iter().sum::<f64>() / v.len() as f64,
        p5: q(0.05),
        p50: q(0.5),
        p95: q(0.95),
        min: v[0],
        max: v[v.len() - 1],
    })
}

/// What matters: each parameter's standardized regression coefficient on a response
/// (a linear fit of the response on the inputs, each scaled by its standard deviation;
/// the response's change in standard deviations per standard deviation of the input,
/// the others held), with the fit's R² (near 1: the ranking explains the spread).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ranking {
    pub coefficients: Vec<(String, f64)>,
    pub r2: f64,
}

/// A case's inputs and one response.
type Row<'a> = (&'a [f64], f64);

pub fn rank(
    params: &[Uncertain],
    cases: &[Case],
    get: fn(&Case) -> Option<f64>,
) -> Option<Ranking> {
    let rows: Vec<Row<'_>> = cases
        .iter()
        .filter_map(|c| get(c).map(|y| (c.inputs.as_slice(), y)))
        .collect();
    let n = params.len();
    if rows.len() < n + 2 {
        return None;
    }
    let m = rows.len() as f64;
    let mean = |f: &dyn Fn(&Row<'_>) -> f64| rows.iter().map(f).sum::<f64>() / m;
    let mx: Vec<f64> = (0..n).map(|j| mean(&|r| r.0[j])).collect();
    let sx: Vec<f64> = (0..n)
        .map(|j| (mean(&|r| (r.0[j] - mx[j]).powi(2))).sqrt())
        .collect();
    let my = mean(&|r| r.1);
    let sy = mean(&|r| (r.1 - my).powi(2)).sqrt();
    if sy == 0.0 {
        return None;
    }
    // A parameter held fixed (zero spread) gets a zero column and coefficient.
    let a = nalgebra::DMatrix::from_fn(rows.len(), n, |k, j| {
        if sx[j] > 0.0 {
            (rows[k].0[j] - mx[j]) / sx[j]
        } else {
            0.0
        }
    });
    let y = nalgebra::DVector::from_iterator(rows.len(), rows.iter().map(|r| (r.1 - my) / sy));
    let c = tailless_lsq::linear(&a, &y).ok()?;
    let resid = (&a * &c - &y).norm_squared();
    let mut coefficients: Vec<(String, f64)> = params
        .iter()
        .zip(c.iter())
        .map(|(p, v)| (p.name.clone(), *v))
        .collect();
    coefficients.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    Some(Ranking {
        coefficients,
        r2: 1.0 - resid / y.norm_squared(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_latin_hypercube_uses_every_stratum_once_in_each_dimension() {
        let n = 50;
        let pts = latin_hypercube(n, 3, 7);
        for d in 0..3 {
            let mut strata: Vec<usize> = pts.iter().map(|p| (p[d] * n as f64) as usize).collect();
            strata.sort();
            assert_eq!(strata, (0..n).collect::<Vec<_>>());
        }
        assert_eq!(pts, latin_hypercube(n, 3, 7));
        assert_ne!(pts, latin_hypercube(n, 3, 8));
    }

    #[test]
    fn percentiles_of_a_known_sample() {
        let v: Vec<f64> = (0..=100).map(f64::from).collect();
        let d = distribution(&v).unwrap();
        assert_eq!((d.p5, d.p50, d.p95, d.mean), (5.0, 50.0, 95.0, 50.0));
        assert!(distribution(&[]).is_none());
    }

    /// Quantiles worked by hand: a triangular's median, a normal's ±1σ (Φ(1) =
    /// 0.841344746), truncation to the range, and the inverse CDF's round trip in the
    /// tails.
    #[test]
    fn shapes_put_their_quantiles_where_the_cdf_says() {
        let p = |shape| Uncertain {
            name: "x".into(),
            knob: Knob::HeadwindMS,
            low: 0.0,
            high: 10.0,
            shape,
        };
        // Triangular 0..10 peaked at 2: F(2) = 0.2; the median solves
        // 1 − (10 − x)²/80 = 0.5, x = 10 − √40.
        let t = p(Shape::Triangular { mode: 2.0 });
        assert!((t.at(0.2) - 2.0).abs() < 1e-12);
        assert!((t.at(0.5) - (10.0 - 40f64.sqrt())).abs() < 1e-12);
        assert!((t.at(0.05) - (0.05f64 * 10.0 * 2.0).sqrt()).abs() < 1e-12);
        // Normal(5, 1) over 0..10 is barely truncated: its 84.13 % point is 6.
        let n = p(Shape::Normal { mean: 5.0, sd: 1.0 });
        assert!(
            (n.at(0.841_344_746) - 6.0).abs() < 1e-6,
            "{}",
            n.at(0.841_344_746)
        );
        assert!((n.at(0.5) - 5.0).abs() < 1e-9);
        // Normal(9, 2) truncated to 0..10: never above 10, its median below 9.
        let n = p(Shape::Normal { mean: 9.0, sd: 2.0 });
        assert!(n.at(0.999_999) <= 10.0 && n.at(0.5) < 9.0);
        for q in [1e-10, 1e-4, 0.02, 0.3, 0.7, 0.99, 1.0 - 1e-9] {
            assert!((phi(phi_inverse(q)) / q - 1.0).abs() < 1e-9, "{q}");
        }
        assert!(p(Shape::Triangular { mode: 11.0 }).check().is_err());
        assert!(p(Shape::Normal { mean: 1.0, sd: 0.0 }).check().is_err());
    }

    /// y = 3·a − 1·b + 0·c over a uniform design: the standardized coefficients are the
    /// slopes times the inputs' spreads over the response's, ranked by size.
    #[test]
    fn the_ranking_recovers_a_linear_response() {
        let params: Vec<Uncertain> = ["a", "b", "c"]
            .iter()
            .map(|n| Uncertain {
                name: n.to_string(),
                knob: Knob::HeadwindMS,
                low: 0.0,
                high: 1.0,
                shape: Shape::Uniform,
            })
            .collect();
        let cases: Vec<Case> = latin_hypercube(400, 3, 1)
            .into_iter()
            .enumerate()
            .map(|(index, x)| Case {
                index,
                endurance_s: Some(3.0 * x[0] - x[1]),
                inputs: x,
                energy_wh: None,
                min_cell_voltage_v: None,
                time_to_climb_s: None,
                failure: None,
            })
            .collect();
        let r = rank(&params, &cases, |c| c.endurance_s).unwrap();
        assert_eq!(r.coefficients[0].0, "a");
        assert_eq!(r.coefficients[1].0, "b");
        // Equal spreads: SRC = slope/√(3² + 1²).
        assert!(
            (r.coefficients[0].1 - 3.0 / 10f64.sqrt()).abs() < 0.02,
            "{r:?}"
        );
        assert!(
            (r.coefficients[1].1 + 1.0 / 10f64.sqrt()).abs() < 0.02,
            "{r:?}"
        );
        assert!(r.coefficients[2].1.abs() < 0.02 && r.r2 > 0.999, "{r:?}");
    }
}
