use crate::cli::PackArgs;
use crate::output::Output;
use anyhow::{Result, anyhow};
use serde_json::json;
use std::fmt::Write;
use tailless_chart::drawing::Shape;
use tailless_design::definition::Aircraft;
use tailless_design::drawing::planform;
use tailless_design::mass::properties;
use tailless_design::packing::{
    cell_component, pack_aircraft,
    wing::{corners, region_slabs},
};
use tailless_formats::atomic::write_atomic;

pub fn run(a: &PackArgs) -> Result<Output> {
    let ac = Aircraft::load(&a.aircraft)?;
    let p = ac.packing.as_ref().ok_or_else(|| {
        anyhow!(
            "{}: no [packing] and [cell] tables to pack with",
            a.aircraft.display()
        )
    })?;
    let start = std::time::Instant::now();
    let cells = pack_aircraft(&ac, p)?;
    let elapsed_ms = start.elapsed().as_secs_f64() * 1000.0;
    let comps: Vec<_> = cells
        .iter()
        .enumerate()
        .map(|(k, c)| cell_component(k, c, p.cell.mass_kg))
        .collect();
    let props = properties(&comps);
    let mut text = format!(
        "{}: {} cells of {:.0}×{:.0}×{:.0} mm, {:.3} kg, CG ({:.4}, {:.4}, {:.4}) m, packed in {elapsed_ms:.2} ms\n",
        ac.name,
        cells.len(),
        p.cell.length_m * 1e3,
        p.cell.width_m * 1e3,
        p.cell.height_m * 1e3,
        props.mass_kg,
        props.cg_m[0],
        props.cg_m[1],
        props.cg_m[2]
    );
    for r in &p.regions {
        let n = cells.iter().filter(|c| c.region == r.region.name).count();
        let _ = writeln!(
            text,
            "  region {:<12} {n} cells{}",
            r.region.name,
            if r.mirror { " (both sides)" } else { "" }
        );
    }
    if let Some(path) = &a.svg {
        let mut d = planform(
            &ac.name,
            &ac.wing,
            &ac.bodies,
            &[("cells' CG", props.cg_m[0], "#d62728")],
        );
        d.title = format!("{}: {} cells packed", ac.name, cells.len());
        for c in &cells {
            // The footprint: the bottom four corners, projected on the planform.
            let cs = corners(c);
            let foot: Vec<(f64, f64)> = [0usize, 2, 6, 4]
                .iter()
                .map(|&i| (cs[i][1], cs[i][0]))
                .collect();
            d.shapes.push(Shape::Polygon {
                points: foot,
                stroke: "#7a2f0b",
                fill: "#e9a06b",
            });
        }
        for r in &p.regions {
            let (frame, slabs) = region_slabs(&ac.wing, &r.region, &p.cell, p.shrink)?;
            for side in [1.0, -1.0] {
                let pts = frame.corners.iter().map(|c| (side * c[1], c[0])).collect();
                d.shapes.push(Shape::Polygon {
                    points: pts,
                    stroke: "#2c7a2c",
                    fill: "none",
                });
            }
            // The middle slab's cut, three times enlarged, below the views.
            if let (Some(sl), true) = (slabs.get(slabs.len() / 2), r == &p.regions[0]) {
                const K: f64 = 3.0;
                let span = ac.wing.span_m();
                let base = ac
                    .wing
                    .sections
                    .iter()
                    .map(|s| s.tip_le[0] + s.tip_chord_m)
                    .fold(0.0, f64::max)
                    + 0.32 * span;
                let u_mid = 0.5 * (sl.u_fore + sl.u_aft);
                let map = |u: f64, z: f64| (K * (u - u_mid), base - K * z);
                let mut outline: Vec<(f64, f64)> =
                    sl.contour.upper.iter().map(|&(u, z)| map(u, z)).collect();
                outline.extend(sl.contour.lower.iter().rev().map(|&(u, z)| map(u, z)));
                d.shapes.push(Shape::Polygon {
                    points: outline,
                    stroke: "#1f3a5f",
                    fill: "#dbe7f3",
                });
                for q in &sl.rects {
                    let pts = vec![
                        map(q.x0, q.z0),
                        map(q.x1, q.z0),
                        map(q.x1, q.z1),
                        map(q.x0, q.z1),
                    ];
                    d.shapes.push(Shape::Polygon {
                        points: pts,
                        stroke: "#7a2f0b",
                        fill: "#e9a06b",
                    });
                }
                let (_, z_top) = sl.contour.gap(u_mid, u_mid);
                d.shapes.push(Shape::Marker {
                    at: map(sl.u_aft, z_top),
                    color: "#1f3a5f",
                    label: format!("chordwise cut through region {} (×3)", r.region.name),
                });
            }
        }
        write_atomic(path, d.to_svg().as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    let json = json!({
        "count": cells.len(),
        "cells": cells.iter().map(|c| json!({ "region": c.region, "center_m": c.center_m, "dims_m": c.dims_m, "axes": c.axes })).collect::<Vec<_>>(),
        "cg_m": props.cg_m,
        "mass_kg": props.mass_kg,
        "elapsed_ms": elapsed_ms,
    });
    Ok(Output { json, text })
}
