//! Quantities as users type them ("1000ft", "25 °C", "2C", "3000mAh") into SI.
//!
//! Each parser knows the units of one kind of quantity, so "2C" is a C-rate where a
//! current is expected and degrees Celsius where a temperature is.

/// Splits "12.5 ft" into (12.5, "ft").
fn split(s: &str) -> Result<(f64, String), String> {
    let t = s.trim();
    let end = t
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '+'
                || c == '-'
                || ((c == 'e' || c == 'E')
                    && t[i + c.len_utf8()..]
                        .starts_with(|n: char| n.is_ascii_digit() || n == '-' || n == '+')))
        })
        .map_or(t.len(), |(i, _)| i);
    let (num, unit) = t.split_at(end);
    let value: f64 = num
        .parse()
        .map_err(|_| format!("'{s}' does not start with a number"))?;
    if !value.is_finite() {
        return Err(format!("'{s}' is not a finite number"));
    }
    Ok((value, unit.trim().to_string()))
}

fn unknown(s: &str, allowed: &str) -> String {
    format!("'{s}' has an unknown unit; use one of: {allowed}")
}

/// Length or altitude in metres: m, km, ft, in, cm, mm (bare number: m).
pub fn length_m(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    let f = match u.as_str() {
        "" | "m" => 1.0,
        "km" => 1000.0,
        "ft" | "'" => 0.3048,
        "in" | "\"" => 0.0254,
        "cm" => 0.01,
        "mm" => 0.001,
        _ => return Err(unknown(s, "m, km, ft, in, cm, mm")),
    };
    Ok(v * f)
}

/// Absolute temperature in kelvin from C, °C, degC, K, F, °F (bare number: °C).
pub fn temperature_k(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    let k = match u.as_str() {
        "" | "C" | "°C" | "degC" | "c" => v + 273.15,
        "K" | "k" => v,
        "F" | "°F" | "degF" | "f" => (v - 32.0) * 5.0 / 9.0 + 273.15,
        _ => return Err(unknown(s, "C, °C, K, F")),
    };
    if k <= 0.0 {
        return Err(format!("'{s}' is below absolute zero"));
    }
    Ok(k)
}

/// Temperature difference in kelvin from K, C, °C, F, °F (bare number: K).
pub fn temperature_delta_k(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    match u.as_str() {
        "" | "K" | "C" | "°C" | "degC" => Ok(v),
        "F" | "°F" | "degF" => Ok(v * 5.0 / 9.0),
        _ => Err(unknown(s, "K, C, F")),
    }
}

/// A discharge current: in amperes, or a C-rate that needs the cell's capacity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Current {
    Amperes(f64),
    CRate(f64),
}

impl Current {
    /// Amperes, given the rated capacity (A·h) a C-rate refers to.
    pub fn amperes(self, capacity_ah: f64) -> f64 {
        match self {
            Current::Amperes(a) => a,
            Current::CRate(c) => c * capacity_ah,
        }
    }
}

/// Current from A, mA or C (a C-rate, multiples of the rated capacity per hour); bare: A.
pub fn current(s: &str) -> Result<Current, String> {
    let (v, u) = split(s)?;
    match u.as_str() {
        "" | "A" | "a" => Ok(Current::Amperes(v)),
        "mA" => Ok(Current::Amperes(v / 1000.0)),
        "C" | "c" => Ok(Current::CRate(v)),
        _ => Err(unknown(s, "A, mA, C (C-rate)")),
    }
}

/// Current in A from A or mA (no C-rate: nothing to refer it to); bare: A.
pub fn current_a(s: &str) -> Result<f64, String> {
    match current(s)? {
        Current::Amperes(a) => Ok(a),
        Current::CRate(_) => Err(format!("'{s}': a current in A or mA, not a C-rate")),
    }
}

/// Capacity in A·h from Ah, mAh, As/C (coulomb); bare: A·h.
pub fn capacity_ah(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    match u.as_str() {
        "" | "Ah" | "A·h" | "Ah." => Ok(v),
        "mAh" | "mA·h" => Ok(v / 1000.0),
        "As" | "coulomb" => Ok(v / 3600.0),
        _ => Err(unknown(s, "Ah, mAh")),
    }
}

/// Voltage in volts from V, mV; bare: V.
pub fn voltage_v(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    match u.as_str() {
        "" | "V" | "v" => Ok(v),
        "mV" => Ok(v / 1000.0),
        _ => Err(unknown(s, "V, mV")),
    }
}

/// Resistance in ohms from ohm, Ω, mohm, mΩ; bare: Ω.
pub fn resistance_ohm(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    match u.as_str() {
        "" | "ohm" | "Ω" => Ok(v),
        "mohm" | "mΩ" | "milliohm" => Ok(v / 1000.0),
        _ => Err(unknown(s, "ohm, mohm")),
    }
}

/// Mass in kilograms from kg, g, lb, oz; bare: kg.
pub fn mass_kg(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    let f = match u.as_str() {
        "" | "kg" => 1.0,
        "g" => 0.001,
        "lb" | "lbs" => 0.453_592_37,
        "oz" => 0.028_349_523_125,
        _ => return Err(unknown(s, "kg, g, lb, oz")),
    };
    Ok(v * f)
}

/// Speed in m/s from m/s, ft/s, kt, km/h, mph; bare: m/s.
pub fn speed_m_s(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    let f = match u.as_str() {
        "" | "m/s" => 1.0,
        "ft/s" | "fps" => 0.3048,
        "kt" | "kn" | "knots" => 1852.0 / 3600.0,
        "km/h" | "kph" => 1.0 / 3.6,
        "mph" => 0.447_04,
        _ => return Err(unknown(s, "m/s, ft/s, kt, km/h, mph")),
    };
    Ok(v * f)
}

/// Force in newtons from N, lbf, kgf, gf (grams of thrust); bare: N.
pub fn force_n(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    let f = match u.as_str() {
        "" | "N" => 1.0,
        "lbf" | "lb" => 4.448_221_615_260_5,
        "kgf" | "kg" => 9.806_65,
        "gf" | "g" => 0.009_806_65,
        _ => return Err(unknown(s, "N, lbf, kgf, gf")),
    };
    Ok(v * f)
}

/// Torque in N·m from N·m (also N⋅m, N.m, Nm, N m), mN·m, N·cm, kgf·cm, ozf·in, lbf·in,
/// lbf·ft (the dot may be `·`, `⋅`, `.`, `*` or nothing); bare: N·m.
pub fn torque_nm(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    let joined: String = u
        .chars()
        .filter(|c| !matches!(c, '·' | '⋅' | '.' | '*' | ' ' | '-'))
        .collect::<String>()
        .to_lowercase();
    let f = match joined.as_str() {
        "" | "nm" => 1.0,
        "mnm" => 1e-3,
        "ncm" => 1e-2,
        "kgfcm" | "kgcm" => 9.806_65e-2,
        "ozfin" | "ozin" => 4.448_221_615_260_5 / 16.0 * 0.0254,
        "lbfin" | "lbin" => 4.448_221_615_260_5 * 0.0254,
        "lbfft" | "lbft" => 4.448_221_615_260_5 * 0.3048,
        _ => {
            return Err(unknown(
                s,
                "N·m, mN·m, N·cm, kgf·cm, ozf·in, lbf·in, lbf·ft",
            ));
        }
    };
    Ok(v * f)
}

/// Area in m² from m^2, ft^2, in^2, cm^2 (also m², ft², sq ft); bare: m².
pub fn area_m2(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    let f = match u.as_str() {
        "" | "m^2" | "m²" | "m2" => 1.0,
        "ft^2" | "ft²" | "ft2" | "sq ft" => 0.3048 * 0.3048,
        "in^2" | "in²" | "in2" | "sq in" => 0.0254 * 0.0254,
        "cm^2" | "cm²" | "cm2" => 1e-4,
        _ => return Err(unknown(s, "m^2, ft^2, in^2, cm^2")),
    };
    Ok(v * f)
}

/// Angle in radians from deg, °, rad; bare: degrees.
pub fn angle_rad(s: &str) -> Result<f64, String> {
    let (v, u) = split(s)?;
    match u.as_str() {
        "" | "deg" | "°" | "degrees" => Ok(v.to_radians()),
        "rad" => Ok(v),
        _ => Err(unknown(s, "deg, rad")),
    }
}

/// Duration in seconds from s, min, h; bare: s.
pub fn duration_s(s: &str) -> Result<f64, String> {
    let t = s.trim();
    for (suffix, f) in [("min", 60.0), ("h", 3600.0), ("s", 1.0)] {
        if let Some(n) = t.strip_suffix(suffix) {
            return n
                .trim()
                .parse::<f64>()
                .map(|v| v * f)
                .map_err(|_| format!("'{s}' is not a duration"));
        }
    }
    t.parse::<f64>()
        .map_err(|_| format!("'{s}' is not a duration (s, min, h)"))
}

/// A fraction: "20 %" or 0.2.
pub fn fraction(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let (n, f) = match t.strip_suffix('%') {
        Some(n) => (n, 0.01),
        None => (t, 1.0),
    };
    n.trim()
        .parse::<f64>()
        .map(|v| v * f)
        .map_err(|_| format!("'{s}' is not a fraction (\"20 %\" or 0.2)"))
}

/// A plain finite number (RPM, an advance ratio: quantities with no unit to choose).
pub fn number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("'{s}' is not a number"))
}

/// One value, or a sweep `a..b:step`, of a quantity parsed by `one`.
pub fn values(s: &str, one: fn(&str) -> Result<f64, String>) -> Result<Vec<f64>, String> {
    if s.contains("..") {
        range(s, one)
    } else {
        one(s).map(|x| vec![x])
    }
}

/// A sweep `a..b:step` of a quantity parsed by `one` (each part may carry a unit).
pub fn range(s: &str, one: fn(&str) -> Result<f64, String>) -> Result<Vec<f64>, String> {
    let (span, step) = s
        .split_once(':')
        .ok_or_else(|| format!("'{s}' is not a range like 0..30:2"))?;
    let (a, b) = span
        .split_once("..")
        .ok_or_else(|| format!("'{s}' is not a range like 0..30:2"))?;
    stepped(one(a)?, one(b)?, one(step)?).map_err(|e| format!("range '{s}' {e}"))
}

/// `a, a + step, …` up to `b` (within 1e-9 of a step), as `a..b:step` reads.
pub fn stepped(a: f64, b: f64, step: f64) -> Result<Vec<f64>, String> {
    if !(step > 0.0 && b >= a) {
        return Err("needs a positive step and an end not below its start".into());
    }
    let n = ((b - a) / step + 1e-9).floor() as usize;
    if n > 10_000 {
        return Err("has more than 10000 points".into());
    }
    Ok((0..=n).map(|k| a + step * k as f64).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions() {
        assert_eq!(length_m("1000ft").unwrap(), 304.8);
        assert_eq!(length_m("1000 ft").unwrap(), 304.8);
        assert!((length_m("12in").unwrap() - 0.3048).abs() < 1e-15);
        assert_eq!(length_m("-50").unwrap(), -50.0);
        assert_eq!(length_m("1.5e3 m").unwrap(), 1500.0);
        assert!((temperature_k("25C").unwrap() - 298.15).abs() < 1e-12);
        assert!((temperature_k("77F").unwrap() - 298.15).abs() < 1e-12);
        assert_eq!(temperature_k("300K").unwrap(), 300.0);
        assert_eq!(temperature_delta_k("18F").unwrap(), 10.0);
        assert_eq!(temperature_delta_k("-10").unwrap(), -10.0);
        assert_eq!(current("2C").unwrap(), Current::CRate(2.0));
        assert_eq!(current("2.5").unwrap(), Current::Amperes(2.5));
        assert_eq!(current("500mA").unwrap(), Current::Amperes(0.5));
        assert_eq!(capacity_ah("3000mAh").unwrap(), 3.0);
        assert_eq!(voltage_v("2500mV").unwrap(), 2.5);
        assert_eq!(resistance_ohm("25mohm").unwrap(), 0.025);
        assert_eq!(mass_kg("70g").unwrap(), 0.07);
        assert!((area_m2("8.186 ft^2").unwrap() - 0.760_504).abs() < 1e-6);
        assert!((angle_rad("15 deg").unwrap() - 0.261_799_4).abs() < 1e-7);
        assert!((speed_m_s("65ft/s").unwrap() - 19.812).abs() < 1e-12);
        assert!((force_n("1lbf").unwrap() - 4.448_221_615_260_5).abs() < 1e-12);
        // Torque: 1 kgf·cm = 0.0980665 N·m; 1 ozf·in = 7.0615518e-3 N·m (NIST SP 811).
        assert_eq!(torque_nm("0.773 N⋅m").unwrap(), 0.773);
        assert!((torque_nm("1 kgf·cm").unwrap() - 0.098_066_5).abs() < 1e-15);
        assert!((torque_nm("1 oz-in").unwrap() - 7.061_551_8e-3).abs() < 1e-10);
        assert!((torque_nm("2 Nm").unwrap() - torque_nm("200 N.cm").unwrap()).abs() < 1e-12);
        assert!(torque_nm("1 N").unwrap_err().contains("kgf·cm"));
        assert_eq!(
            range("0..30:10", speed_m_s).unwrap(),
            vec![0.0, 10.0, 20.0, 30.0]
        );
        assert_eq!(
            range("0.2..1:0.2", |s| s.parse().map_err(|_| String::new()))
                .unwrap()
                .len(),
            5
        );
        assert_eq!(mass_kg("1lb").unwrap(), 0.453_592_37);
    }

    #[test]
    fn errors_name_the_input_and_the_units() {
        let e = length_m("10 parsecs").unwrap_err();
        assert!(e.contains("10 parsecs") && e.contains("ft"), "{e}");
        assert!(
            temperature_k("-300C")
                .unwrap_err()
                .contains("absolute zero")
        );
        assert!(current("abc").unwrap_err().contains("number"));
        assert!(length_m("nan").is_err());
    }
}
