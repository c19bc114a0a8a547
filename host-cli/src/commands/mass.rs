use crate::cli::MassArgs;
use crate::output::Output;
use anyhow::Result;
use serde_json::json;
use std::fmt::Write;
use tailless_chart::drawing::Shape;
use tailless_design::definition::Aircraft;
use tailless_design::drawing::planform;
use tailless_design::mass::{avl_mass_file, mass_table, properties, without_payload};
use tailless_formats::atomic::write_atomic;

pub fn run(a: &MassArgs) -> Result<Output> {
    let ac = Aircraft::load(&a.aircraft)?;
    let mut items = mass_table(&ac)?;
    if a.without_payload {
        items = without_payload(&items);
    }
    let p = properties(&items);
    let plan = ac.wing.planform();
    let margin = (plan.c_point_x_m - p.cg_m[0]) / plan.mac_m;
    let mut text = format!(
        "{}: {:.4} kg, CG ({:.4}, {:.4}, {:.4}) m, {:.1} % of MAC ahead of the C-point\ninertia about the CG (kg·m²): Ixx {:.4}, Iyy {:.4}, Izz {:.4}, Ixz product {:.5}\n\n  component      mass (kg)   x (m)    y (m)    z (m)\n",
        ac.name,
        p.mass_kg,
        p.cg_m[0],
        p.cg_m[1],
        p.cg_m[2],
        100.0 * margin,
        p.inertia_kg_m2[0][0],
        p.inertia_kg_m2[1][1],
        p.inertia_kg_m2[2][2],
        -p.inertia_kg_m2[0][2]
    );
    for c in &items {
        let cg = c.cg_m.map_or("   (no CG)".to_string(), |g| {
            format!("{:>8.4} {:>8.4} {:>8.4}", g[0], g[1], g[2])
        });
        let _ = writeln!(text, "  {:<14} {:>9.4}  {cg}", c.name, c.mass_kg);
    }
    if let Some(path) = &a.avl {
        write_atomic(
            path,
            avl_mass_file(&ac.name, &items, 9.81, 1.225).as_bytes(),
        )?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    if let Some(path) = &a.svg {
        let mut d = planform(
            &format!("{} mass distribution", ac.name),
            &ac.wing,
            &ac.bodies,
            &[("CG", p.cg_m[0], "#d62728")],
        );
        d.title = format!("{}: mass distribution ({:.3} kg)", ac.name, p.mass_kg);
        let max = items
            .iter()
            .map(|c| c.mass_kg)
            .fold(0.0, f64::max)
            .max(1e-9);
        let r_max = 0.08 * plan.span_m / 2.0;
        for c in &items {
            if let Some(g) = c.cg_m {
                // Circle areas in proportion to mass.
                let radius = r_max * (c.mass_kg / max).sqrt();
                d.shapes.push(Shape::Disc {
                    at: (g[1], g[0]),
                    radius,
                    color: "#444444",
                    label: format!("{} {:.2} kg", c.name, c.mass_kg),
                });
            }
        }
        write_atomic(path, d.to_svg().as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    let json = json!({
        "mass_kg": p.mass_kg,
        "cg_m": p.cg_m,
        "inertia_kg_m2": p.inertia_kg_m2,
        "static_margin_to_c_point": margin,
        "components": items,
    });
    Ok(Output { json, text })
}
