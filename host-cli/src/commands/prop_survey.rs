//! `tailless prop check --survey DIR`: every propeller of a directory from each of its
//! geometry sources, one table and one plot.

use crate::cli::PropCheckArgs;
use crate::output::Output;
use anyhow::Result;
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;
use tailless_analyses::propeller::compare;
use tailless_analyses::propeller::survey::Source;
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::stack;
use tailless_design::blade::Air;
use tailless_formats::atomic::write_atomic;
use tailless_rotor::bemt::Rotor;
use tailless_rotor::parametric::section_for_style;

/// `prop check --survey DIR`: every propeller of DIR from each of its geometry sources.
pub fn survey(a: &PropCheckArgs, dir: &Path) -> Result<Output> {
    use tailless_analyses::propeller::survey::{self, Row};
    let air = Air::standard(a.propeller.altitude, a.propeller.temperature_offset)?;
    let props = survey::discover(dir)?;
    let family = crate::cli::blade_sections(&a.propeller.blade_sections)?;
    let mut rows: Vec<Row> = vec![];
    for p in &props {
        let refs = survey::references(p)?;
        for source in Source::ALL {
            let Some(g) = p.geometry(source)? else {
                continue;
            };
            let rotor = match &family {
                Some(f) => f.rotor(g, &p.style).0,
                None => Rotor::new(g, section_for_style(&p.style)),
            };
            rows.push(survey::row(p, source, &rotor, &air, &refs));
        }
    }
    let pct = |v: f64| {
        if v.is_finite() {
            format!("{:>5.1}", 100.0 * v)
        } else {
            "    —".into()
        }
    };
    let mut text = format!(
        "{} propellers of {} against their UIUC runs (ρ {:.4} kg/m³; CT and CP errors over measured CT ≥ {})\n",
        props.len(),
        dir.display(),
        air.density_kg_m3,
        compare::CT_FLOOR
    );
    let _ = writeln!(
        text,
        "{:<14} {:<14} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
        "propeller", "source", "|CT| %", "CT±", "|CP| %", "CP±", "|Δη|", "T0± %", "Q0± %"
    );
    for r in &rows {
        let _ = writeln!(
            text,
            "{:<14} {:<14} {:>7} {:>7} {:>7} {:>7} {:>7.3} {:>7} {:>7}",
            r.propeller,
            r.source.label(),
            pct(r.ct_mean_rel),
            pct(r.ct_bias_rel),
            pct(r.cp_mean_rel),
            pct(r.cp_bias_rel),
            r.eta_peak_error,
            pct(r.static_ct_bias_rel),
            pct(r.static_cp_bias_rel)
        );
    }
    let mut per_source = vec![];
    for source in Source::ALL {
        let of: Vec<&Row> = rows.iter().filter(|r| r.source == source).collect();
        if of.is_empty() {
            continue;
        }
        let m = |f: fn(&Row) -> f64| of.iter().map(|r| f(r)).sum::<f64>() / of.len() as f64;
        let s = json!({
            "source": source, "propellers": of.len(),
            "ct_mean_rel": m(|r| r.ct_mean_rel), "cp_mean_rel": m(|r| r.cp_mean_rel),
            "eta_peak_error": m(|r| r.eta_peak_error),
            "static_ct_rel": m(|r| r.static_ct_rel), "static_cp_rel": m(|r| r.static_cp_rel),
        });
        let _ = writeln!(
            text,
            "{:<29} mean |CT| {} %, |CP| {} %, |Δη peak| {:.3}, static thrust {} %, torque {} %",
            format!("{} ({} propellers):", source.label(), of.len()),
            pct(m(|r| r.ct_mean_rel)).trim(),
            pct(m(|r| r.cp_mean_rel)).trim(),
            m(|r| r.eta_peak_error),
            pct(m(|r| r.static_ct_rel)).trim(),
            pct(m(|r| r.static_cp_rel)).trim()
        );
        per_source.push(s);
    }
    if let Some(svg) = &a.svg {
        let charts: Vec<Chart> = Source::ALL
            .iter()
            .flat_map(|&source| {
                let of: Vec<&Row> = rows.iter().filter(|r| r.source == source).collect();
                let mut ct = Chart::new(
                    &format!("CT, {}: computed against measured", source.label()),
                    "measured CT",
                    "computed CT",
                );
                let mut cp = Chart::new(
                    &format!("CP, {}: computed against measured", source.label()),
                    "measured CP",
                    "computed CP",
                );
                let top_ct = of
                    .iter()
                    .flat_map(|r| &r.ct_pairs)
                    .map(|p| p.0)
                    .fold(0.0, f64::max);
                let top_cp = of
                    .iter()
                    .flat_map(|r| &r.cp_pairs)
                    .map(|p| p.0)
                    .fold(0.0, f64::max);
                for (k, r) in of.iter().enumerate() {
                    ct.add(r.propeller.clone(), r.ct_pairs.clone(), Style::Markers, k);
                    cp.add(r.propeller.clone(), r.cp_pairs.clone(), Style::Markers, k);
                }
                ct.add(
                    "equal",
                    vec![(0.0, 0.0), (top_ct, top_ct)],
                    Style::Dashed,
                    of.len(),
                );
                cp.add(
                    "equal",
                    vec![(0.0, 0.0), (top_cp, top_cp)],
                    Style::Dashed,
                    of.len(),
                );
                (!of.is_empty()).then_some([ct, cp])
            })
            .flatten()
            .collect();
        write_atomic(svg, stack(&charts).as_bytes())?;
        let _ = writeln!(text, "plot: {}", svg.display());
    }
    let json = json!({
        "directory": dir, "density_kg_m3": air.density_kg_m3, "ct_floor": compare::CT_FLOOR,
        "propellers": props, "rows": rows, "sources": per_source, "svg": a.svg,
    });
    Ok(Output { json, text })
}
