//! Battery-cell packing (MODELS §7): regions of the wing filled by the 3D packer,
//! mirrored, held to their min/max counts and to the series multiple by removing the
//! aftmost cells first (which moves the CG forward, where a flying wing wants it).

pub mod section;
pub mod wing;

use crate::definition::{Aircraft, Component, Packing};
use crate::geometry::cuboid_inertia;
use anyhow::{Result, bail};
use nalgebra::Matrix3;
use wing::{PackedCell, pack_region};

fn mirrored(c: &PackedCell) -> PackedCell {
    let mut m = c.clone();
    m.center_m[1] = -m.center_m[1];
    for a in &mut m.axes {
        a[1] = -a[1];
    }
    m
}

/// Packs every region; per region the starboard cells and, when mirrored, their images.
pub fn pack_aircraft(ac: &Aircraft, p: &Packing) -> Result<Vec<PackedCell>> {
    // Starboard cells per region, aftmost last so removal pops them.
    let mut per_region: Vec<(Vec<PackedCell>, bool)> = vec![];
    for r in &p.regions {
        let mut cells = pack_region(&ac.wing, &r.region, &p.cell, p.shrink)?;
        cells.sort_by(|a, b| a.center_m[0].total_cmp(&b.center_m[0]));
        let per = if r.mirror { 2 } else { 1 };
        if let Some(max) = r.max_cells {
            cells.truncate(max / per);
        }
        if cells.len() * per < r.min_cells {
            bail!(
                "packing region '{}' holds {} cells, fewer than its min_cells = {}",
                r.region.name,
                cells.len() * per,
                r.min_cells
            );
        }
        per_region.push((cells, r.mirror));
    }
    // Down to the series multiple: drop the aftmost cell (or mirrored pair) of all regions.
    let count = |v: &[(Vec<PackedCell>, bool)]| {
        v.iter()
            .map(|(c, m)| c.len() * if *m { 2 } else { 1 })
            .sum::<usize>()
    };
    let m = p.series_multiple.max(1);
    while count(&per_region) % m != 0 {
        let aftmost = per_region
            .iter()
            .enumerate()
            .filter_map(|(i, (c, _))| c.last().map(|x| (i, x.center_m[0])))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i);
        match aftmost {
            Some(i) => {
                per_region[i].0.pop();
            }
            None => break,
        }
    }
    let mut out = vec![];
    for (cells, mirror) in per_region {
        for c in &cells {
            out.push(c.clone());
            if mirror {
                out.push(mirrored(c));
            }
        }
    }
    Ok(out)
}

/// A packed cell as a mass-table component, its cuboid inertia turned into body axes.
pub fn cell_component(k: usize, c: &PackedCell, mass_kg: f64) -> Component {
    let local = cuboid_inertia(mass_kg, c.dims_m);
    let r = Matrix3::from_fn(|i, j| c.axes[j][i]);
    let l = Matrix3::from_fn(|i, j| local[i][j]);
    let body = r * l * r.transpose();
    Component {
        name: format!("cell {k}"),
        description: format!("packed cell, region {}", c.region),
        mass_kg,
        cg_m: Some(c.center_m),
        inertia_kg_m2: Some([0, 1, 2].map(|i| [0, 1, 2].map(|j| body[(i, j)]))),
        payload: false,
    }
}
