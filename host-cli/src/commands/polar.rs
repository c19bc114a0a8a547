//! `tailless polar AIRFOIL`: Xfoil polars at several Reynolds numbers, in parallel.

use tailless_analyses::aero::polar::fits;

use tailless_formats::polar::Polar;

use crate::cli::PolarArgs;
use crate::output::Output;
use anyhow::{Result, anyhow, bail};
use rayon::prelude::*;
use serde_json::json;
use std::fmt::Write as _;
use std::time::Duration;
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::stack;
use tailless_drivers::xfoil::{PolarRequest, Xfoil};
use tailless_formats::atomic::write_atomic;
use tailless_formats::polar::Row;
use tailless_formats::units;

/// cl–α, cd–cl and cm–α, one line per polar.
pub(super) fn polar_charts(title: &str, polars: &[&Polar]) -> [Chart; 3] {
    let (mut cl_a, mut cd_cl, mut cm_a) = (
        Chart::new(&format!("Lift — {title}"), "α (deg)", "cl"),
        Chart::new("Drag polar", "cl", "cd"),
        Chart::new("Pitching moment", "α (deg)", "cm"),
    );
    // Polars at rising Reynolds numbers are a family in order: one ramp of colours.
    for c in [&mut cl_a, &mut cd_cl, &mut cm_a] {
        c.sequential = true;
    }
    for (k, p) in polars.iter().enumerate() {
        let label = format!("Re {:.0}", p.reynolds);
        let xy = |f: fn(&Row) -> (f64, f64)| p.rows.iter().map(f).collect();
        cl_a.add(label.clone(), xy(|r| (r.0, r.1)), Style::Line, k);
        cd_cl.add(label.clone(), xy(|r| (r.1, r.2)), Style::Line, k);
        cm_a.add(label, xy(|r| (r.0, r.3)), Style::Line, k);
    }
    [cl_a, cd_cl, cm_a]
}

pub fn run(a: &PolarArgs) -> Result<Output> {
    let alphas = units::range(&a.alpha, |s| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| format!("'{s}' is not an angle in degrees"))
    })
    .map_err(|e| anyhow!("--alpha: {e}"))?;
    if a.re.is_empty() {
        bail!("--re: give one or more Reynolds numbers");
    }
    if let Some(d) = a.past_stall
        && !(d > 0.0 && d <= 30.0)
    {
        bail!("--past-stall {d}° outside (0, 30]");
    }
    if !(a.timeout > 0.0 && a.timeout <= 3600.0) {
        bail!("--timeout {} s outside (0, 3600]", a.timeout);
    }
    let xfoil = Xfoil::find(a.xfoil.clone(), Duration::from_secs_f64(a.timeout))?;
    let runs: Vec<_> =
        a.re.par_iter()
            .map(|&re| {
                let req = PolarRequest {
                    reynolds: re,
                    mach: a.mach,
                    ncrit: a.ncrit,
                    xtr_top: a.xtr_top,
                    xtr_bottom: a.xtr_bottom,
                    flap: a.flap_deflection.map(|d| tailless_drivers::xfoil::Flap {
                        hinge_x: a.flap_hinge,
                        deflection_deg: d,
                    }),
                    alphas_deg: alphas.clone(),
                    past_stall_deg: a.past_stall,
                    coarse_every: None,
                };
                xfoil.polar(&a.airfoil, &req, &a.work_dir.join(format!("re{re:.0}")))
            })
            .collect::<Result<_>>()?;
    let mut text = format!(
        "{} (Xfoil, Ncrit {}, M {})\n",
        a.airfoil.display(),
        a.ncrit,
        a.mach
    );
    let mut polars = vec![];
    let mut csv = String::from("re,alpha_deg,cl,cd,cm\n");
    for r in &runs {
        let p = &r.polar;
        let fitted = fits(p).ok();
        let _ = write!(
            text,
            "  Re {:>9.0}: {} of {} points",
            p.reynolds,
            p.rows.len(),
            alphas.len()
        );
        match &fitted {
            Some(f) => {
                let _ = writeln!(
                    text,
                    "; clmax {:.3} at {:.1}°, cl = {:.4}·α + {:.3}, cd = {:.5} {:+.5}·cl {:+.5}·cl², best cl/cd {:.1} at cl {:.2}",
                    f.cl_max,
                    f.alpha_cl_max_deg,
                    f.lift_slope_per_deg,
                    f.cl_at_zero_alpha,
                    f.cd0,
                    f.k1,
                    f.k2,
                    f.best_cl_cd.3,
                    f.best_cl_cd.1
                );
            }
            None => {
                let _ = writeln!(text, "; too few points for the fits");
            }
        }
        if !r.skipped_alphas_deg.is_empty() {
            let _ = writeln!(
                text,
                "    not converged (skipped): α {:?}",
                r.skipped_alphas_deg
            );
        }
        for row in &p.rows {
            let _ = writeln!(
                csv,
                "{},{},{},{},{}",
                p.reynolds, row.0, row.1, row.2, row.3
            );
        }
        polars.push(json!({
            "reynolds": p.reynolds, "mach": p.mach, "rows": p.rows, "fits": fitted,
            "skipped_alpha_deg": r.skipped_alphas_deg, "work_dir": r.work_dir,
        }));
    }
    if let Some(path) = &a.csv {
        write_atomic(path, csv.as_bytes())?;
    }
    if let Some(path) = &a.svg {
        let ps: Vec<&Polar> = runs.iter().map(|r| &r.polar).collect();
        let name = a
            .airfoil
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into());
        write_atomic(path, stack(&polar_charts(&name, &ps)).as_bytes())?;
        let _ = writeln!(text, "plot: {}", path.display());
    }
    Ok(Output {
        json: json!({ "airfoil": a.airfoil, "ncrit": a.ncrit, "polars": polars }),
        text,
    })
}
