//! Mass properties (MODELS §6): the component table, the structure's mass by either
//! mode, totals, CG and the inertia tensor about the CG by the parallel-axis theorem,
//! and AVL's `.mass` file.
//!
//! Sign convention: `inertia_kg_m2` is the tensor `J = ∫(|r|²·1 − r·rᵀ) dm`, so its
//! off-diagonal terms are the *negated* products of inertia. AVL's mass file wants the
//! products themselves, `Ixy = ∫x·y dm`; [`avl_mass_file`] converts.

use crate::definition::{Aircraft, Component, Structure};
use crate::geometry::wing::Wing;
use anyhow::{Result, bail};
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write;

/// Totals of a mass table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MassProperties {
    pub mass_kg: f64,
    /// Over the components with a CG.
    pub cg_m: [f64; 3],
    /// About the CG, body axes.
    pub inertia_kg_m2: [[f64; 3]; 3],
}

fn to_array(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[(i, j)]))
}

/// The tensor of a point mass at `d` from the reference point, `m·(|d|²·1 − d·dᵀ)`.
fn point_tensor(m: f64, d: Vector3<f64>) -> Matrix3<f64> {
    m * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
}

/// Total mass, CG (over the components that have one) and inertia about that CG.
pub fn properties(items: &[Component]) -> MassProperties {
    let mass_kg: f64 = items.iter().map(|c| c.mass_kg).sum();
    let placed: Vec<(&Component, Vector3<f64>)> = items
        .iter()
        .filter_map(|c| c.cg_m.map(|p| (c, Vector3::from(p))))
        .collect();
    let m_placed: f64 = placed.iter().map(|(c, _)| c.mass_kg).sum();
    let cg = if m_placed > 0.0 {
        placed
            .iter()
            .map(|(c, p)| *p * c.mass_kg)
            .sum::<Vector3<f64>>()
            / m_placed
    } else {
        Vector3::zeros()
    };
    let mut j = Matrix3::zeros();
    for (c, p) in &placed {
        let own = c
            .inertia_kg_m2
            .map(Matrix3::from_row_slice_fn)
            .unwrap_or_else(Matrix3::zeros);
        j += own + point_tensor(c.mass_kg, p - cg);
    }
    MassProperties {
        mass_kg,
        cg_m: [cg.x, cg.y, cg.z],
        inertia_kg_m2: to_array(&j),
    }
}

trait FromRows {
    fn from_row_slice_fn(rows: [[f64; 3]; 3]) -> Self;
}

impl FromRows for Matrix3<f64> {
    fn from_row_slice_fn(rows: [[f64; 3]; 3]) -> Self {
        Matrix3::from_fn(|i, j| rows[i][j])
    }
}

/// The structure spread uniformly over the planform: its CG (the planform centroid)
/// and inertia about that CG, from spanwise strips of the wing.
pub fn structure_component(wing: &Wing, mass_kg: f64, description: &str) -> Component {
    const STRIPS: usize = 40;
    let mut pts: Vec<(f64, Vector3<f64>, f64)> = vec![];
    for side in [1.0, -1.0] {
        for s in &wing.sections {
            for k in 0..STRIPS {
                let e = (k as f64 + 0.5) / STRIPS as f64;
                let le = s.le_at(e);
                let c = s.chord_at(e);
                let dy = (s.tip_le[1] - s.root_le[1]) / STRIPS as f64;
                // A strip is a chordwise line of mass c·dy: its centre at mid-chord, plus
                // its own moment about that centre (c²/12 in pitch and yaw).
                pts.push((
                    c * dy,
                    Vector3::new(le[0] + c / 2.0, side * le[1], le[2]),
                    c,
                ));
            }
        }
    }
    let area: f64 = pts.iter().map(|p| p.0).sum();
    let cg = pts.iter().map(|(a, p, _)| *p * *a).sum::<Vector3<f64>>() / area;
    let mut j = Matrix3::zeros();
    for (a, p, c) in &pts {
        let m = mass_kg * a / area;
        j += point_tensor(m, p - cg);
        j[(1, 1)] += m * c * c / 12.0;
        j[(2, 2)] += m * c * c / 12.0;
    }
    Component {
        name: "structure".into(),
        description: description.into(),
        mass_kg,
        cg_m: Some([cg.x, cg.y, cg.z]),
        inertia_kg_m2: Some(to_array(&j)),
        payload: false,
    }
}

/// The aircraft's components, its packed cells and its structure (when the file gives a
/// mode; a mass fraction is of everything else, cells included).
pub fn mass_table(ac: &Aircraft) -> Result<Vec<Component>> {
    let mut items = ac.components.clone();
    // Packed cells stand in for the component they replace, each with its own inertia.
    if let Some(p) = &ac.packing {
        if let Some(name) = &p.replaces {
            remove(&mut items, name);
        }
        let cells = crate::packing::pack_aircraft(ac, p)?;
        for (k, c) in cells.iter().enumerate() {
            items.push(crate::packing::cell_component(k, c, p.cell.mass_kg));
        }
    }
    let others: f64 = items.iter().map(|c| c.mass_kg).sum();
    if let Some(s) = &ac.structure {
        let (m, how) = match s {
            Structure::Mass(m) => (*m, "given mass".to_string()),
            Structure::Shell {
                density_kg_m3,
                thickness_m,
            } => {
                let swet = ac.wing.planform().wetted_area_m2;
                (
                    swet * density_kg_m3 * thickness_m,
                    format!("shell: {swet:.4} m² × {density_kg_m3} kg/m³ × {thickness_m} m"),
                )
            }
            // MODELS §6: the thesis's (12) without the MF factor is the total mass.
            Structure::MassFraction(mf) => (
                mf / (1.0 - mf) * others,
                format!("{:.1} % of the total", 100.0 * mf),
            ),
        };
        if m.is_nan() || m < 0.0 {
            bail!("structure mass {m} kg is negative");
        }
        items.push(structure_component(&ac.wing, m, &how));
    }
    Ok(items)
}

/// Adds or replaces (by name) a component.
pub fn upsert(items: &mut Vec<Component>, c: Component) {
    match items.iter_mut().find(|x| x.name == c.name) {
        Some(x) => *x = c,
        None => items.push(c),
    }
}

/// Removes a component by name; false when there was none.
pub fn remove(items: &mut Vec<Component>, name: &str) -> bool {
    let n = items.len();
    items.retain(|c| c.name != name);
    items.len() < n
}

/// Every component marked `payload`, dropped.
pub fn without_payload(items: &[Component]) -> Vec<Component> {
    items.iter().filter(|c| !c.payload).cloned().collect()
}

/// AVL's `.mass` file: one line per component, products of inertia as `∫xy dm`.
pub fn avl_mass_file(name: &str, items: &[Component], g: f64, rho: f64) -> String {
    let mut s = format!(
        "# {name}: mass model written by tailless\nLunit = 1.0 m\nMunit = 1.0 kg\nTunit = 1.0 s\ng   = {g}\nrho = {rho}\n#  mass        x           y           z           Ixx         Iyy         Izz         Ixy         Ixz         Iyz\n"
    );
    for c in items {
        let Some([x, y, z]) = c.cg_m else { continue };
        let j = c.inertia_kg_m2.unwrap_or([[0.0; 3]; 3]);
        let _ = writeln!(
            s,
            "  {:.6}  {x:.6}  {y:.6}  {z:.6}  {:.6e}  {:.6e}  {:.6e}  {:.6e}  {:.6e}  {:.6e}   ! {}",
            c.mass_kg,
            j[0][0],
            j[1][1],
            j[2][2],
            // + 0.0 turns AVL-confusing negative zeros into zeros.
            -j[0][1] + 0.0,
            -j[0][2] + 0.0,
            -j[1][2] + 0.0,
            c.name
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::cuboid_inertia;

    fn point(name: &str, m: f64, p: [f64; 3], inertia: Option<[[f64; 3]; 3]>) -> Component {
        Component {
            name: name.into(),
            description: String::new(),
            mass_kg: m,
            cg_m: Some(p),
            inertia_kg_m2: inertia,
            payload: false,
        }
    }

    #[test]
    fn two_point_masses_and_a_cuboid() {
        // 1 kg at x = ±1: CG 0, Iyy = Izz = 2, Ixx = 0.
        let p = properties(&[
            point("a", 1.0, [1.0, 0.0, 0.0], None),
            point("b", 1.0, [-1.0, 0.0, 0.0], None),
        ]);
        assert_eq!(p.cg_m, [0.0, 0.0, 0.0]);
        assert_eq!(
            p.inertia_kg_m2,
            [[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]
        );
        // A point at (1, 1, 0) about the origin: Ixy product ∫xy dm = 1, tensor term −1.
        let q = properties(&[
            point("a", 1.0, [1.0, 1.0, 0.0], None),
            point("o", 1e9, [0.0, 0.0, 0.0], None),
        ]);
        assert!((q.inertia_kg_m2[0][1] + 1.0).abs() < 1e-6);
        // Cuboid 2 kg, 0.3 × 0.1 × 0.05 m: Ixx = 2/12·(0.01 + 0.0025).
        let c = cuboid_inertia(2.0, [0.3, 0.1, 0.05]);
        assert!((c[0][0] - 2.0 / 12.0 * 0.0125).abs() < 1e-15);
        // Two cuboids side by side equal one of twice the length (parallel axes).
        let halves = properties(&[
            point(
                "l",
                1.0,
                [-0.15, 0.0, 0.0],
                Some(cuboid_inertia(1.0, [0.3, 0.1, 0.05])),
            ),
            point(
                "r",
                1.0,
                [0.15, 0.0, 0.0],
                Some(cuboid_inertia(1.0, [0.3, 0.1, 0.05])),
            ),
        ]);
        let whole = cuboid_inertia(2.0, [0.6, 0.1, 0.05]);
        for (i, row) in whole.iter().enumerate() {
            assert!((halves.inertia_kg_m2[i][i] - row[i]).abs() < 1e-12, "{i}");
        }
    }

    #[test]
    fn table_edits_and_payload() {
        let mut t = vec![point("a", 1.0, [0.0; 3], None)];
        upsert(&mut t, point("b", 2.0, [1.0, 0.0, 0.0], None));
        upsert(&mut t, point("a", 3.0, [0.0; 3], None));
        assert_eq!(t.iter().map(|c| c.mass_kg).sum::<f64>(), 5.0);
        assert!(remove(&mut t, "b") && !remove(&mut t, "b"));
        let mut pay = point("camera", 0.5, [0.1, 0.0, 0.0], None);
        pay.payload = true;
        t.push(pay);
        assert_eq!(without_payload(&t).len(), 1);
    }

    #[test]
    fn avl_file_writes_products_with_avls_sign() {
        let mut c = point(
            "p",
            1.0,
            [0.1, 0.2, 0.3],
            Some([[1.0, -0.5, 0.0], [-0.5, 2.0, 0.0], [0.0, 0.0, 3.0]]),
        );
        c.description = "x".into();
        let s = avl_mass_file("t", &[c], 9.81, 1.19);
        let line = s.lines().last().unwrap();
        assert!(
            line.contains("5.000000e-1") && line.ends_with("! p"),
            "{line}"
        );
    }
}
