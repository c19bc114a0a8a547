//! `tailless prop sections AIRFOIL -o FAMILY.csv`: a blade-section family from Xfoil.

use crate::cli::PropSectionsArgs;
use crate::output::Output;
use anyhow::{Result, anyhow, bail};
use serde_json::json;
use std::fmt::Write as _;
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::stack;
use tailless_formats::atomic::write_atomic;

pub fn sections(a: &PropSectionsArgs) -> Result<Output> {
    use tailless_pipeline::blade_family;
    use tailless_rotor::sections::{REYNOLDS, SHEETS};
    let airfoil = tailless_design::geometry::airfoil::Airfoil::load(&a.airfoil)?;
    let sheets: Vec<(f64, f64)> = if a.sheet.is_empty() {
        SHEETS.to_vec()
    } else {
        a.sheet
            .iter()
            .map(|s| {
                let (t, c) = s
                    .split_once(':')
                    .and_then(|(t, c)| Some((t.trim().parse().ok()?, c.trim().parse().ok()?)))
                    .ok_or_else(|| anyhow!("--sheet '{s}' is not t/c:camber such as 0.12:0.035"))?;
                if !((0.01..0.4).contains(&t) && (0.0..0.15).contains(&c)) {
                    bail!(
                        "--sheet '{s}': t/c {t} outside [0.01, 0.4) or camber {c} outside [0, 0.15)"
                    );
                }
                Ok((t, c))
            })
            .collect::<Result<_>>()?
    };
    let reynolds: Vec<f64> = if a.re.is_empty() {
        REYNOLDS.to_vec()
    } else {
        a.re.clone()
    };
    if let Some(re) = reynolds.iter().find(|r| !(**r >= 1e4 && **r <= 1e7)) {
        bail!("--re {re} outside [1e4, 1e7]");
    }
    if !(a.timeout > 0.0 && a.timeout <= 86_400.0) {
        bail!("--timeout {} s outside (0, 86400]", a.timeout);
    }
    let tools = tailless_pipeline::Tools {
        xfoil: a.xfoil.clone(),
        avl: None,
        python: None,
        timeout_s: a.timeout,
    };
    let dirs = tailless_pipeline::Dirs {
        work: a.work_dir.clone(),
        cache: a.work_dir.join("cache"),
    };
    if !(0.1..=20.0).contains(&a.ncrit) {
        bail!("--ncrit {} outside [0.1, 20]", a.ncrit);
    }
    let made = blade_family::make(&airfoil, &sheets, &reynolds, a.ncrit, &tools, &dirs, true)?;
    write_atomic(&a.out, made.family.to_csv().as_bytes())?;
    let mut text = format!(
        "{}: {} of {} polars fitted ({} from the cache) into {}\n",
        airfoil.name,
        made.family.polars.len(),
        made.runs,
        made.hits,
        a.out.display()
    );
    for s in &made.skipped {
        let _ = writeln!(text, "skipped: {s}");
    }
    if let Some(svg) = &a.svg {
        let mut cl0 = Chart::new(
            &format!("{} family: cl at α = 0", airfoil.name),
            "Re",
            "cl0",
        );
        let mut cd = Chart::new("Minimum drag", "Re", "CDmin");
        let mut clmax = Chart::new("Largest lift", "Re", "CLmax");
        for (k, (start, n, t, c)) in made.family.sheets().into_iter().enumerate() {
            let of = &made.family.polars[start..start + n];
            let label = format!("t/c {t}, camber {c}");
            let xy = |f: fn(&tailless_design::blade::family::FamilyPolar) -> f64| {
                of.iter().map(|p| (p.reynolds, f(p))).collect::<Vec<_>>()
            };
            cl0.add(label.clone(), xy(|p| p.section.cl0), Style::Line, k);
            cd.add(label.clone(), xy(|p| p.section.cd_min), Style::Line, k);
            clmax.add(label, xy(|p| p.section.cl_max), Style::Line, k);
        }
        write_atomic(svg, stack(&[cl0, cd, clmax]).as_bytes())?;
        let _ = writeln!(text, "plot: {}", svg.display());
    }
    let json = json!({
        "airfoil": airfoil.name, "out": a.out, "polars": made.family.polars.len(),
        "runs": made.runs, "cache_hits": made.hits, "skipped": made.skipped,
        "xfoil": made.programs, "ncrit": a.ncrit, "svg": a.svg,
    });
    Ok(Output { json, text })
}
