use super::check;
use crate::Real;
use crate::error::{AxisId, LoadError, PropulsionError, TableError};
use crate::solve::find_root;
use crate::table::Grid2;
use crate::table::read::Reader;
use serde::Serialize;

/// Capacity of a map's advance-ratio axis, unless the map says otherwise
/// (`PropellerMapOf<NJ, NR>`: a smaller aircraft need not pay for the largest map).
pub const MAP_ADVANCE_RATIOS: usize = 32;
/// Capacity of a map's rotational-speed axis, unless the map says otherwise.
pub const MAP_SPEEDS: usize = 32;

/// A propeller performance map: `CT` and `CP` over advance ratio `J = V/(n·D)` × speed
/// (RPM), the form measured and computed data come in (one `J` sweep per RPM). Queries
/// take airspeed and speed; thrust and torque scale with the density given.
///
/// Storing `J` instead of airspeed keeps the map rectangular: a propeller's useful `J`
/// range is about the same at every RPM, while its airspeed range grows with RPM.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PropellerMapOf<const NJ: usize, const NR: usize> {
    /// Diameter, m.
    diameter_m: Real,
    ct: Grid2<NJ, NR>,
    cp: Grid2<NJ, NR>,
}

/// A propeller map of the default capacity.
pub type PropellerMap = PropellerMapOf<MAP_ADVANCE_RATIOS, MAP_SPEEDS>;

/// The propeller at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PropellerPoint {
    /// Speed, RPM.
    pub rpm: Real,
    /// Speed, rad/s.
    pub speed_rad_s: Real,
    /// Advance ratio J = V/(nD).
    pub advance_ratio: Real,
    /// Thrust coefficient `T/(ρn²D⁴)`.
    pub ct: Real,
    /// Power coefficient `P/(ρn³D⁵)`.
    pub cp: Real,
    /// Thrust, N.
    pub thrust_n: Real,
    /// Torque, N·m.
    pub torque_nm: Real,
    /// Shaft power `CP·ρ·n³·D⁵`, W.
    pub power_w: Real,
    /// `J·CT/CP` (0 at `J = 0` or without power).
    pub efficiency: Real,
}

fn named(e: TableError) -> PropulsionError {
    match e {
        TableError::OutOfDomain {
            axis: AxisId::X,
            value,
            min,
            max,
        } => PropulsionError::OffMap {
            axis: "advance_ratio",
            value,
            min,
            max,
        },
        TableError::OutOfDomain {
            axis: AxisId::Y,
            value,
            min,
            max,
        } => PropulsionError::OffMap {
            axis: "rpm",
            value,
            min,
            max,
        },
        other => PropulsionError::Table(other),
    }
}

impl<const NJ: usize, const NR: usize> PropellerMapOf<NJ, NR> {
    /// `ct` and `cp` are row-major over `advance_ratio` (rows) × `rpm` (columns).
    pub fn new(
        diameter_m: Real,
        advance_ratio: &[Real],
        rpm: &[Real],
        ct: &[Real],
        cp: &[Real],
    ) -> Result<Self, PropulsionError> {
        let map = Self {
            diameter_m,
            ct: Grid2::try_new(advance_ratio, rpm, ct)?,
            cp: Grid2::try_new(advance_ratio, rpm, cp)?,
        };
        map.check()?;
        Ok(map)
    }

    /// Storage to read into; not a map until [`PropellerMap::read_into`] succeeds.
    pub(crate) const fn empty() -> Self {
        Self {
            diameter_m: 0.0,
            ct: Grid2::empty(),
            cp: Grid2::empty(),
        }
    }

    /// Reads the map from a bundle payload into this storage, then checks it.
    pub(crate) fn read_into(&mut self, r: &mut Reader<'_>) -> Result<(), LoadError> {
        self.diameter_m = r.real()?;
        self.ct.read_into(r, "propeller.ct")?;
        self.cp.read_into(r, "propeller.cp")?;
        Ok(self.check()?)
    }

    /// The diameter's range, the two grids on the same axes, and axes that start at a
    /// positive speed and a non-negative advance ratio.
    fn check(&self) -> Result<(), PropulsionError> {
        let (ct, cp) = (&self.ct, &self.cp);
        check("propeller.diameter_m", self.diameter_m, 0.01, 10.0)?;
        if ct.x_axis() != cp.x_axis() || ct.y_axis() != cp.y_axis() {
            return Err(PropulsionError::Table(TableError::ShapeMismatch {
                expected: ct.x_axis().len() * ct.y_axis().len(),
                found: cp.x_axis().len() * cp.y_axis().len(),
            }));
        }
        check("propeller map lowest rpm", ct.y_axis().min(), 1.0, 1e6)?;
        check(
            "propeller map lowest advance ratio",
            ct.x_axis().min(),
            0.0,
            10.0,
        )?;
        Ok(())
    }

    /// Diameter, m.
    pub fn diameter_m(&self) -> Real {
        self.diameter_m
    }

    /// The CT table over advance ratio and speed.
    pub fn ct_grid(&self) -> &Grid2<NJ, NR> {
        &self.ct
    }

    /// The CP table over advance ratio and speed.
    pub fn cp_grid(&self) -> &Grid2<NJ, NR> {
        &self.cp
    }

    /// (lowest, highest) RPM of the map.
    pub fn rpm_range(&self) -> (Real, Real) {
        (self.ct.y_axis().min(), self.ct.y_axis().max())
    }

    /// (lowest, highest) advance ratio of the map.
    pub fn advance_ratio_range(&self) -> (Real, Real) {
        (self.ct.x_axis().min(), self.ct.x_axis().max())
    }

    /// Thrust, torque and power at an airspeed (m/s), speed (RPM) and density (kg/m³).
    pub fn point(
        &self,
        airspeed_m_s: Real,
        rpm: Real,
        density_kg_m3: Real,
    ) -> Result<PropellerPoint, PropulsionError> {
        check("airspeed_m_s", airspeed_m_s, 0.0, 1000.0)?;
        check("density_kg_m3", density_kg_m3, 1e-4, 10.0)?;
        if !rpm.is_finite() || rpm <= 0.0 {
            let (min, max) = self.rpm_range();
            return Err(PropulsionError::OffMap {
                axis: "rpm",
                value: rpm,
                min,
                max,
            });
        }
        let n = rpm / 60.0;
        let d = self.diameter_m;
        let j = airspeed_m_s / (n * d);
        let ct = self.ct.interpolate(j, rpm).map_err(named)?;
        let cp = self.cp.interpolate(j, rpm).map_err(named)?;
        let n2d4 = density_kg_m3 * n * n * d * d * d * d;
        let thrust_n = ct * n2d4;
        let power_w = cp * n2d4 * n * d;
        let speed_rad_s = n * 2.0 * core::f64::consts::PI as Real;
        let efficiency = if cp > 0.0 && ct > 0.0 {
            j * ct / cp
        } else {
            0.0
        };
        Ok(PropellerPoint {
            rpm,
            speed_rad_s,
            advance_ratio: j,
            ct,
            cp,
            thrust_n,
            torque_nm: power_w / speed_rad_s,
            power_w,
            efficiency,
        })
    }

    /// The lowest speed (RPM) the map covers at an airspeed: where `J` reaches its maximum.
    pub fn lowest_rpm_at(&self, airspeed_m_s: Real) -> Result<Real, PropulsionError> {
        let (rpm_min, rpm_max) = self.rpm_range();
        let (_, j_max) = self.advance_ratio_range();
        // Just inside the J bound so rounding cannot step off the map.
        let rpm_j = 60.0 * airspeed_m_s / (j_max * self.diameter_m) * (1.0 + 1e-5);
        let lo = rpm_min.max(rpm_j);
        if lo > rpm_max {
            let max = j_max * rpm_max / 60.0 * self.diameter_m;
            return Err(PropulsionError::OffMap {
                axis: "airspeed_m_s",
                value: airspeed_m_s,
                min: 0.0,
                max,
            });
        }
        Ok(lo)
    }

    /// The point that gives `thrust_n` (N) at an airspeed (m/s) and density: the lowest
    /// speed on the map with that thrust, bracketed between map nodes.
    pub fn speed_for_thrust(
        &self,
        airspeed_m_s: Real,
        thrust_n: Real,
        density_kg_m3: Real,
    ) -> Result<PropellerPoint, PropulsionError> {
        if !thrust_n.is_finite() {
            return Err(PropulsionError::InvalidParameter {
                field: "thrust_n",
                value: thrust_n,
                min: Real::MIN,
                max: Real::MAX,
            });
        }
        let lo = self.lowest_rpm_at(airspeed_m_s)?;
        let thrust = |rpm: Real| -> Result<Real, PropulsionError> {
            Ok(self.point(airspeed_m_s, rpm, density_kg_m3)?.thrust_n - thrust_n)
        };
        let mut a = lo;
        let mut fa = thrust(a)?;
        let (mut t_min, mut t_max) = (fa, fa);
        let nodes = self
            .ct
            .y_axis()
            .points()
            .iter()
            .copied()
            .filter(|&r| r > lo);
        for b in nodes {
            let fb = thrust(b)?;
            t_min = t_min.min(fb);
            t_max = t_max.max(fb);
            if (fa <= 0.0) != (fb <= 0.0) || fa == 0.0 {
                let rpm = find_root::<Real, PropulsionError, _>(thrust, a, b, (b - a) * 1e-6, 80)?;
                return self.point(airspeed_m_s, rpm, density_kg_m3);
            }
            a = b;
            fa = fb;
        }
        if fa == 0.0 {
            return self.point(airspeed_m_s, a, density_kg_m3);
        }
        Err(PropulsionError::ThrustOffMap {
            thrust_n,
            min_n: t_min + thrust_n,
            max_n: t_max + thrust_n,
        })
    }
}
