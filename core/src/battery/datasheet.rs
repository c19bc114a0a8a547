use super::cell::CellParams;
use crate::Real;
use crate::error::BatteryError;

/// Three points read off a datasheet's nominal-current discharge curve (Tremblay's
/// parameter extraction, MODELS §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DatasheetCurve {
    /// Fully charged voltage at the start of the curve, V.
    pub full_v: Real,
    /// End of the exponential zone: capacity (A·h) and voltage (V).
    pub exp_end_ah: Real,
    /// Voltage at the end of the exponential zone, V.
    pub exp_end_v: Real,
    /// End of the nominal (flat) zone: capacity (A·h) and voltage (V).
    pub nominal_end_ah: Real,
    /// Voltage at the end of the nominal zone, V.
    pub nominal_end_v: Real,
    /// Maximum capacity `Q`, A·h.
    pub capacity_ah: Real,
    /// Internal resistance, Ω.
    pub resistance_ohm: Real,
    /// The current the curve was measured at, A.
    pub current_a: Real,
    /// Cutoff voltage, V.
    pub cutoff_v: Real,
    /// Maximum continuous discharge rate, 1/h (C).
    pub c_rating_per_h: Real,
}

impl DatasheetCurve {
    /// The cell parameters whose curve at `current_a` passes through the full point and
    /// the end of the nominal zone exactly, and near the end of the exponential zone
    /// (`exp(−B·Qexp) = exp(−3)`).
    pub fn to_params(&self) -> Result<CellParams, BatteryError> {
        let d = self;
        let invalid = |field, value: Real, min: Real, max: Real| BatteryError::InvalidParameter {
            field,
            value,
            min,
            max,
        };
        let fields = [
            ("full_v", d.full_v),
            ("exp_end_ah", d.exp_end_ah),
            ("exp_end_v", d.exp_end_v),
            ("nominal_end_ah", d.nominal_end_ah),
            ("nominal_end_v", d.nominal_end_v),
            ("capacity_ah", d.capacity_ah),
            ("resistance_ohm", d.resistance_ohm),
            ("current_a", d.current_a),
        ];
        for (field, value) in fields {
            if !value.is_finite() || value < 0.0 {
                return Err(invalid(field, value, 0.0, Real::INFINITY));
            }
        }
        if !(d.exp_end_ah > 0.0 && d.exp_end_ah < d.nominal_end_ah) {
            return Err(invalid("exp_end_ah", d.exp_end_ah, 0.0, d.nominal_end_ah));
        }
        if d.nominal_end_ah >= d.capacity_ah {
            return Err(invalid(
                "nominal_end_ah",
                d.nominal_end_ah,
                d.exp_end_ah,
                d.capacity_ah,
            ));
        }
        if !(d.full_v > d.exp_end_v && d.exp_end_v > d.nominal_end_v) {
            return Err(invalid("exp_end_v", d.exp_end_v, d.nominal_end_v, d.full_v));
        }
        let a = d.full_v - d.exp_end_v;
        let b = 3.0 / d.exp_end_ah;
        let k = (d.full_v - d.nominal_end_v + a * (libm_exp(-b * d.nominal_end_ah) - 1.0))
            * (d.capacity_ah - d.nominal_end_ah)
            / d.nominal_end_ah;
        if !k.is_finite() || k < 0.0 {
            return Err(invalid("nominal_end_v", d.nominal_end_v, 0.0, d.exp_end_v));
        }
        let e0 = d.full_v + k + d.resistance_ohm * d.current_a - a;
        Ok(CellParams {
            r0_ohm: Some(d.resistance_ohm),
            ..CellParams::basic(e0, d.cutoff_v, d.capacity_ah, k, a, b, d.c_rating_per_h)
        })
    }
}

fn libm_exp(x: Real) -> Real {
    crate::math::Scalar::exp(x)
}
