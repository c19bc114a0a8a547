//! An endurance's error budget (`tailless budget BUDGET.toml -o DIR`). The aircraft as its
//! files describe it is the baseline; each modelling choice (wing drag, pod allowance,
//! propeller, cell, secondary load, end condition) is switched to each of its other
//! options while the rest stay, every case through the table pipeline and the mission,
//! and each option's change of the endurance is put against the distance from the
//! baseline to each target (a flight, another model). An explanation, not a calibration:
//! nothing is fitted to a target.

use super::case::{Case, CellChoice, Outcome, Propeller, Shared};
use super::file::{Blades, Budget};
use super::report::{chart, csv, markdown, row_json, splice};
use super::rows::{Done, Row};
use crate::Said;
use anyhow::{Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;
use tailless_core::math::Scalar;
use tailless_core::mission::SegmentKind;
use tailless_drivers::avl::AvlSession;
use tailless_formats::atomic::write_atomic;
use tailless_pipeline::Tools;
use tailless_pipeline::Viscous;

/// What a budget is asked for.
#[derive(Debug, Clone)]
pub struct Request {
    /// The budget file.
    pub budget: PathBuf,
    /// Where its tables, plot and cases go.
    pub out: PathBuf,
    /// A cache of external runs to share (default: `out/cache`).
    pub cache: Option<PathBuf>,
    /// A README whose marked section takes the table.
    pub readme: Option<PathBuf>,
    /// The external programs.
    pub tools: Tools,
}

/// The budget of `a`: every case through the tables and the mission, the files written.
pub fn run(a: &Request) -> Result<Said> {
    let started = Instant::now();
    let budget = Budget::load(&a.budget)?;
    let sh = Shared::new(budget, a.tools.clone(), &a.out, a.cache.as_deref())?;
    let props = std::path::absolute(&a.out)?.join("props");
    let mut notes = vec![];
    let single = match &sh.budget.map_recipe {
        Some(_) => {
            let family = props.join("family.csv");
            sh.map(Blades::Family, &family)?;
            let own = drive_map(&sh);
            let same = own
                .as_ref()
                .is_some_and(|p| std::fs::read(p).ok() == std::fs::read(&family).ok());
            notes.push(if same {
                "the drive's map is the recipe's, byte for byte".to_string()
            } else {
                "the drive's map is not the recipe's (the propeller rows compare the recipe's one-section map with the drive's own)".to_string()
            });
            let single = props.join("single.csv");
            sh.map(Blades::Single, &single)?;
            Some(single)
        }
        None => None,
    };
    let rows = rows(&sh, single)?;
    let bar = ProgressBar::new(rows.len() as u64 + 1).with_style(
        ProgressStyle::with_template("budget [{bar:30}] {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let backend = sh.tools.avl_backend()?;
    let mut avl = AvlSession::new(backend, true);
    let mut flown: Vec<(Case, std::result::Result<Outcome, String>)> = vec![];
    // External runs over every case: from the cache, and in all.
    let mut runs = (0usize, 0usize);
    let mut fly = |slug: &str, case: &Case, avl: &mut AvlSession| {
        if let Some((_, o)) = flown.iter().find(|(c, _)| c == case) {
            return o.clone();
        }
        let o = sh.run(slug, case, avl).map_err(|e| format!("{e:#}"));
        if let Ok(r) = &o {
            runs.0 += r.cache_hits;
            runs.1 += r.external_runs;
        }
        let o = o.map(|r| r.outcome);
        flown.push((case.clone(), o.clone()));
        o
    };
    let mut done: Vec<Done> = vec![];
    for row in rows {
        bar.set_message(format!("{}: {}", row.choice, row.option));
        let outcome = fly(&row.slug, &row.case, &mut avl);
        done.push(Done { row, outcome });
        bar.inc(1);
    }
    let baseline = done
        .iter()
        .find(|d| d.row.baseline)
        .and_then(|d| d.outcome.as_ref().ok())
        .cloned()
        .ok_or_else(|| {
            let why = done
                .iter()
                .find(|d| d.row.baseline)
                .and_then(|d| d.outcome.as_ref().err().cloned())
                .unwrap_or_default();
            anyhow!("the baseline did not fly: {why}")
        })?;
    // Every choice at its option furthest below the baseline, together: whether the
    // parts add up.
    let mut together = sh.baseline();
    let mut parts_s = 0.0;
    let mut any = false;
    for choice in CHOICES {
        let lowest = done
            .iter()
            .filter(|d| d.row.choice == choice && !d.row.baseline)
            .filter_map(|d| d.outcome.as_ref().ok().map(|o| (d, o.endurance_s)))
            .filter(|(_, e)| *e < baseline.endurance_s)
            .min_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((d, e)) = lowest {
            merge(&mut together, &d.row.case, choice);
            parts_s += e - baseline.endurance_s;
            any = true;
        }
    }
    let together = if any {
        bar.set_message("together");
        Some(fly("together", &together, &mut avl))
    } else {
        None
    };
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let targets = &sh.budget.targets;
    let md = markdown(
        &done,
        &baseline,
        targets,
        together.as_ref(),
        parts_s,
        &notes,
    );
    std::fs::create_dir_all(&a.out)?;
    let json = json!({
        "budget": a.budget, "aircraft": sh.budget.aircraft_as_named,
        "baseline": baseline, "targets": targets,
        "rows": done.iter().map(|d| row_json(d, &baseline, targets)).collect::<Vec<_>>(),
        "together": together.as_ref().map(|o| match o {
            Ok(o) => json!({"outcome": o, "delta_s": o.endurance_s - baseline.endurance_s,
                "sum_of_parts_delta_s": parts_s}),
            Err(e) => json!({"failure": e}),
        }),
        "notes": notes, "seconds": wall, "cache_hits": runs.0, "external_runs": runs.1,
        "files": {"markdown": a.out.join("budget.md"), "csv": a.out.join("budget.csv"),
            "svg": a.out.join("budget.svg"), "json": a.out.join("budget.json")},
    });
    write_atomic(&a.out.join("budget.md"), md.as_bytes())?;
    write_atomic(&a.out.join("budget.csv"), csv(&done, &baseline).as_bytes())?;
    write_atomic(
        &a.out.join("budget.svg"),
        chart(&done, &baseline, targets, together.as_ref()).as_bytes(),
    )?;
    let mut stable = json.clone();
    // The committed twin carries no wall time, so a rerun that changes nothing changes
    // no byte.
    if let Some(o) = stable.as_object_mut() {
        for k in ["seconds", "cache_hits", "external_runs"] {
            o.remove(k);
        }
    }
    write_atomic(
        &a.out.join("budget.json"),
        format!("{}\n", serde_json::to_string_pretty(&stable)?).as_bytes(),
    )?;
    if let Some(readme) = &a.readme {
        splice(readme, &md)?;
    }
    let mut text = md.clone();
    let _ = writeln!(
        text,
        "\n{} cases in {wall:.1} s ({} of {} Xfoil and AVL runs from the cache); written: {}/budget.{{md,csv,svg,json}}{}",
        flown.len(),
        runs.0,
        runs.1,
        a.out.display(),
        a.readme
            .as_ref()
            .map(|r| format!(", and the table into {}", r.display()))
            .unwrap_or_default()
    );
    Ok(Said { json, text })
}

const CHOICES: [&str; 6] = [
    "wing drag",
    "pod allowance",
    "propeller",
    "cell",
    "secondary load",
    "end condition",
];

/// The drive's own map file, when it has one.
fn drive_map(sh: &Shared) -> Option<std::path::PathBuf> {
    let files = sh.drive.get("propeller")?.get("files")?.as_array()?;
    files.first()?.as_str().map(std::path::PathBuf::from)
}

/// `into` with `from`'s option of `choice`.
fn merge(into: &mut Case, from: &Case, choice: &str) {
    match choice {
        "wing drag" => into.viscous = from.viscous,
        "pod allowance" => {
            into.extra_cd0 = from.extra_cd0;
            into.body = from.body;
        }
        "propeller" => into.propeller = from.propeller.clone(),
        "cell" => into.cell = from.cell.clone(),
        "secondary load" => into.secondary_current_a = from.secondary_current_a,
        _ => into.reserve = from.reserve,
    }
}

/// Every option of every choice the budget file names, the baseline first.
fn rows(sh: &Shared, single: Option<std::path::PathBuf>) -> Result<Vec<Row>> {
    let b = &sh.budget;
    let base = sh.baseline();
    let mut out = vec![];
    let mut push = |choice: &'static str, option: String, slug: &str, case: Case| {
        out.push(Row {
            baseline: case == base,
            choice,
            option,
            slug: slug.to_string(),
            case,
        });
    };
    let with = |f: &dyn Fn(&mut Case)| {
        let mut c = base.clone();
        f(&mut c);
        c
    };
    push(
        "wing drag",
        "flat-plate buildup on the MAC".into(),
        "baseline",
        base.clone(),
    );
    if b.strips {
        push(
            "wing drag",
            "strips: each AVL strip's Xfoil cd".into(),
            "wing-drag-strips",
            with(&|c| c.viscous = Viscous::Strips),
        );
    }
    for x in with_baseline(&b.extra_cd0, base.extra_cd0) {
        push(
            "pod allowance",
            format!("CD0 {x} on the wing area"),
            &format!("pod-{x}"),
            with(&|c| c.extra_cd0 = x),
        );
    }
    if !b.body.is_empty() {
        let names: Vec<&str> = b
            .body
            .iter()
            .filter_map(|t| t.get("name").and_then(toml::Value::as_str))
            .collect();
        push(
            "pod allowance",
            format!("{} as a [[body]], no allowance", names.join(", ")),
            "pod-body",
            with(&|c| {
                c.body = true;
                c.extra_cd0 = 0.0;
            }),
        );
    }
    push(
        "propeller",
        "the drive's map".into(),
        "baseline",
        base.clone(),
    );
    if let Some(single) = single {
        push(
            "propeller",
            "one section along the blade".into(),
            "propeller-single",
            with(&|c| c.propeller = Propeller::Map(single.clone())),
        );
    }
    if let Some((file, d)) = &b.per3 {
        let name = file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        push(
            "propeller",
            format!("APC {name} at {:.1} in", d / 0.0254),
            "propeller-per3",
            with(&|c| c.propeller = Propeller::Per3(file.clone(), *d)),
        );
    }
    let cell_name = sh
        .drive
        .get("battery")
        .and_then(|b| b.get("cell"))
        .and_then(toml::Value::as_str)
        .unwrap_or("?")
        .to_string();
    push(
        "cell",
        format!("the drive's ({cell_name})"),
        "baseline",
        base.clone(),
    );
    if let Some(fitted) = &b.fitted_cell {
        let capacity_ah = sh.drive_cell_capacity_ah()?;
        let file = tailless_formats::cellfile::CellFile::load(fitted)?;
        let mut models = vec![("tremblay", "Tremblay")];
        if file.ecm.is_some() {
            models.push(("ecm", "equivalent circuit"));
        }
        for (model, label) in models {
            push(
                "cell",
                format!("{fitted} at {capacity_ah} A·h, {label}"),
                &format!("cell-{model}"),
                with(&|c| {
                    c.cell = CellChoice::Fitted {
                        cell: fitted.clone(),
                        capacity_ah,
                        model,
                    }
                }),
            );
        }
    }
    for i in with_baseline(&b.secondary_a, base.secondary_current_a) {
        push(
            "secondary load",
            format!("{i} A"),
            &format!("secondary-{i}"),
            with(&|c| c.secondary_current_a = i),
        );
    }
    let multiple = sh.mission.segments().iter().find_map(|s| match s.kind {
        SegmentKind::LoiterUntilDischarged {
            cutoff_multiple, ..
        } => Some(cutoff_multiple.to_f64()),
        _ => None,
    });
    if let Some(m) = multiple {
        push(
            "end condition",
            format!("{} × the cell's cutoff voltage", short(m)),
            "baseline",
            base.clone(),
        );
        if let Some(r) = b.reserve {
            push(
                "end condition",
                format!("a {:.0} % reserve of the rated capacity", 100.0 * r),
                "end-reserve",
                with(&|c| c.reserve = Some(r)),
            );
        }
    } else if b.reserve.is_some() {
        bail!("end.reserve: the mission has no loiter_until_discharged segment");
    }
    Ok(out)
}

/// A choice's options in increasing order, the baseline's value among them once.
fn with_baseline(options: &[f64], baseline: f64) -> Vec<f64> {
    let mut all = options.to_vec();
    if !all.contains(&baseline) {
        all.push(baseline);
    }
    all.sort_by(f64::total_cmp);
    all
}

/// A number to 4 decimals, no trailing zeros (an f32 field read as f64: 1.05, not 1.0499999523).
fn short(x: f64) -> String {
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}
