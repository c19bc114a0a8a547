//! The page's charts, drawn by the CLI's own plotting module ([`tailless_chart`]), so a
//! chart in the browser and the same chart from `--svg` follow one set of rules.
//!
//! The page describes a chart as JSON:
//! `{ "x": "airspeed (m/s)", "left": "thrust (N)", "right": "efficiency", "title": "…",
//!    "series": [{ "label": "…", "points": [[x, y], …], "axis": "right", "style": "dashed" }],
//!    "events": [{ "x": 3.3, "label": "climb" }], "levels": [{ "y": 2.75, "label": "cutoff" }],
//!    "sequential": true, "width": 560, "height": 300 }`
//! (`null` for a missing point, as `JSON.stringify` writes NaN).

use serde_json::Value;
use tailless_chart::{Axis, Chart, Style};

fn text(v: &Value, key: &str) -> String {
    v.get(key).and_then(Value::as_str).unwrap_or("").to_string()
}

fn axis(v: &Value) -> Axis {
    if v.get("axis").and_then(Value::as_str) == Some("right") {
        Axis::Right
    } else {
        Axis::Left
    }
}

/// The chart `spec` describes, as an SVG sized by the page.
pub fn chart_svg(spec: &str) -> Result<String, String> {
    let v: Value = serde_json::from_str(spec).map_err(|e| format!("chart: {e}"))?;
    let mut c = Chart::new(&text(&v, "title"), &text(&v, "x"), &text(&v, "left"));
    c.y2_label = v.get("right").and_then(Value::as_str).map(str::to_string);
    c.sequential = v
        .get("sequential")
        .and_then(Value::as_bool)
        .unwrap_or(false);
    c.width_px = v.get("width").and_then(Value::as_f64).unwrap_or(560.0);
    c.height_px = v.get("height").and_then(Value::as_f64).unwrap_or(320.0);
    let series = v
        .get("series")
        .and_then(Value::as_array)
        .ok_or("chart: no series")?;
    for (k, s) in series.iter().enumerate() {
        let points = s
            .get("points")
            .and_then(Value::as_array)
            .map(|pts| {
                pts.iter()
                    .map(|p| {
                        let at = |i: usize| p.get(i).and_then(Value::as_f64).unwrap_or(f64::NAN);
                        (at(0), at(1))
                    })
                    .collect()
            })
            .unwrap_or_default();
        let a = axis(s);
        let style = match s.get("style").and_then(Value::as_str) {
            Some("dashed") => Style::Dashed,
            Some("markers") => Style::Markers,
            Some("faint") => Style::Faint,
            Some(_) => Style::Line,
            // The right axis's lines dashed, as the page has always drawn them.
            None if a == Axis::Right => Style::Dashed,
            None => Style::Line,
        };
        let color = s
            .get("color")
            .and_then(Value::as_u64)
            .map_or(k, |c| c as usize);
        let line = c.add(text(s, "label"), points, style, color);
        line.axis = a;
        if let Some(note) = s.get("end").and_then(Value::as_str) {
            line.end_note = Some(note.to_string());
        }
    }
    for e in v
        .get("events")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
    {
        if let Some(x) = e.get("x").and_then(Value::as_f64) {
            c.event(x, text(e, "label"));
        }
    }
    for l in v
        .get("levels")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
    {
        if let Some(y) = l.get("y").and_then(Value::as_f64) {
            c.level(y, text(l, "label"), axis(l));
        }
    }
    Ok(c.to_fluid_svg())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_page_spec_draws_as_the_cli_does() {
        let svg = super::chart_svg(
            r#"{"x":"throttle","left":"current (A)","right":"efficiency",
                "series":[{"label":"pack current (A)","points":[[0,0],[1,30],[0.5,null]]},
                          {"label":"efficiency","points":[[0,0.2],[1,0.8]],"axis":"right"}],
                "levels":[{"y":25,"label":"ESC limit"}]}"#,
        )
        .unwrap();
        assert!(svg.starts_with("<svg") && !svg.contains(r#" width="560""#));
        assert!(svg.contains(">ESC limit</text>") && svg.contains("(right axis)</text>"));
        assert_eq!(svg.matches("<path").count(), 2);
        assert!(super::chart_svg("{}").unwrap_err().contains("no series"));
    }
}
