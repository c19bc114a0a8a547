//! `tailless explore STUDY -o DIR`: every case of a design study through the whole chain,
//! `--jobs` cases at a time, each worker with its own long-lived AVL process; Xfoil and
//! AVL results shared by content through `DIR/cache`, propeller maps through
//! `DIR/props`. One record per case is appended as it completes, so a killed study
//! resumes where it stopped (`explore` again with the same `-o`); `--shard K/N` runs a
//! deterministic share, and `explore merge` joins the shards.

/// `tailless explore report`: the study's page from its records.
pub fn report(a: &crate::cli::ExploreReportArgs) -> Result<Output> {
    let said =
        tailless_studies::explore::report::report(&tailless_studies::explore::report::Request {
            records: a.records.clone(),
            study: a.study.clone(),
            filter: a.filter.clone(),
            baseline: a.baseline.clone(),
            out: a.out.clone(),
        })?;
    Ok(Output {
        json: said.json,
        text: said.text,
    })
}

use crate::cli::{ExploreMergeArgs, ExploreRunArgs};
use crate::output::Output;
use anyhow::{Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressStyle};
use records::{Appender, Record};
use serde_json::json;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;
use study::Study;
use tailless_drivers::avl::AvlSession;
use tailless_formats::atomic::write_atomic;
use tailless_pipeline::Tools;
use tailless_studies::explore::{case, records, study};
use tailless_studies::failures::{FailureGroup, group_failures};

/// A worker's stack: a vehicle is built and flown on it.
const WORKER_STACK_BYTES: usize = 64 << 20;

pub fn run(a: &ExploreRunArgs) -> Result<Output> {
    let path = a
        .study
        .as_ref()
        .ok_or_else(|| anyhow!("give the study file"))?;
    let study = Study::load(path)?;
    let points = study.points()?;
    let total = points.len();
    tailless_formats::atomic::make_dir(&a.out)?;
    let records_path = a.out.join(records::file_name(a.shard));
    let (before, complete) = records::read(&records_path)?;
    if let Some(r) = before.iter().find(|r| r.study != study.id) {
        bail!(
            "{} holds records of another study ({}, this one is {}): give another --out",
            records_path.display(),
            r.study,
            study.id
        );
    }
    let done: std::collections::BTreeSet<usize> = before.iter().map(|r| r.case).collect();
    let in_shard = |i: usize| a.shard.is_none_or(|(k, n)| i % n == k - 1);
    let share = (0..total).filter(|&i| in_shard(i)).count();
    let mut pending: Vec<usize> = (0..total)
        .filter(|&i| in_shard(i) && !done.contains(&i))
        .collect();
    if let Some(l) = a.limit {
        pending.truncate(l);
    }
    let tools = Tools {
        xfoil: a.tools.xfoil.clone(),
        avl: a.tools.avl.clone(),
        python: a.tools.python.clone(),
        timeout_s: a.tools.timeout,
    };
    let backend = tools.avl_backend()?;
    let shared = case::Shared::new(study, tools, &a.out, a.cache.as_deref(), a.keep_work)?;
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, 256);
    let bar = ProgressBar::new(share as u64).with_style(
        ProgressStyle::with_template("explore [{bar:30}] {pos}/{len} {per_sec} eta {eta} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position((share - pending.len().min(share)) as u64);
    // The baseline through the same chain, once per output directory (the report
    // compares the optimum with it); a failed one is run again, as its failure may have
    // been the machine's (Xfoil missing), not the design's.
    let baseline_path = a.out.join("baseline.json");
    let kept: Option<Record> = std::fs::read_to_string(&baseline_path)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let baseline_failure = match kept {
        Some(b) if b.failure.is_none() => None,
        _ => {
            let mut avl = AvlSession::new(backend.clone(), false);
            let mut b = case::run_baseline(&shared, total, a.shard, &mut avl)?;
            b.cases = total;
            write_atomic(&baseline_path, serde_json::to_string_pretty(&b)?.as_bytes())?;
            if let Some(f) = &b.failure {
                eprintln!(
                    "warning: the baseline failed at {}: {}; the report has nothing to compare the optimum with (it is run again next time)",
                    f.stage, f.reason
                );
            }
            b.failure
        }
    };
    let mut out = Appender::open(&records_path, complete)?;
    let t0 = Instant::now();
    let mut new: Vec<Record> = Vec::with_capacity(pending.len());
    let mut processes = 0;
    let mut keep = |mut r: Record, new: &mut Vec<Record>| -> Result<()> {
        r.cases = total;
        out.append(&r)?;
        bar.inc(1);
        if let Some(f) = &r.failure {
            bar.set_message(format!("case {} failed: {}", r.case, f.stage));
        }
        new.push(r);
        Ok(())
    };
    if let Some((&first, rest)) = pending.split_first() {
        // The first case alone: the polars every case shares are computed once, then
        // the workers take them from the cache.
        let mut avl = AvlSession::new(backend.clone(), true);
        let r = case::run_case(&shared, first, &points[first], &mut avl);
        keep(r, &mut new)?;
        if rest.is_empty() {
            processes += avl.processes;
        }
        let next = AtomicUsize::new(0);
        let stop = AtomicBool::new(false);
        let (tx, rx) = std::sync::mpsc::channel::<Record>();
        let started = std::thread::scope(|scope| -> Result<usize> {
            let mut handles = vec![];
            let mut first_session = Some(avl);
            for _ in 0..jobs.min(rest.len()) {
                let tx = tx.clone();
                let mut avl = first_session
                    .take()
                    .unwrap_or_else(|| AvlSession::new(backend.clone(), true));
                let (shared, points, next, stop) = (&shared, &points, &next, &stop);
                let h = std::thread::Builder::new()
                    .stack_size(WORKER_STACK_BYTES)
                    .spawn_scoped(scope, move || {
                        while !stop.load(Ordering::Relaxed) {
                            let k = next.fetch_add(1, Ordering::Relaxed);
                            let Some(&i) = rest.get(k) else { break };
                            let r = case::run_case(shared, i, &points[i], &mut avl);
                            if tx.send(r).is_err() {
                                break;
                            }
                        }
                        avl.processes
                    })?;
                handles.push(h);
            }
            drop(tx);
            let mut failed = None;
            for r in rx {
                if let Err(e) = keep(r, &mut new) {
                    stop.store(true, Ordering::Relaxed);
                    failed = Some(e);
                    break;
                }
            }
            let mut n = 0;
            for h in handles {
                n += h
                    .join()
                    .map_err(|_| anyhow!("an explore worker panicked"))?;
            }
            match failed {
                Some(e) => Err(e),
                None => Ok(n),
            }
        })?;
        processes += started;
    }
    let wall = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let (all, _) = records::read(&records_path)?;
    let all = records::join(vec![(records_path.clone(), all)])?;
    let csv_path = records_path.with_extension("csv");
    write_atomic(&csv_path, records::csv(&all).as_bytes())?;
    let mut out = summary(
        &shared.study,
        &all,
        &new,
        wall,
        processes,
        share,
        &records_path,
    )?;
    if let Some(f) = &baseline_failure {
        let _ = writeln!(out.text, "  baseline failed at {}: {}", f.stage, f.reason);
    }
    out.json["baseline_failure"] = serde_json::to_value(&baseline_failure)?;
    Ok(out)
}

/// The counts, the failures by reason, the time by stage, the filtered best.
fn summary(
    study: &Study,
    all: &[Record],
    new: &[Record],
    wall: f64,
    processes: usize,
    share: usize,
    records_path: &std::path::Path,
) -> Result<Output> {
    let failed: Vec<&Record> = all.iter().filter(|r| r.failure.is_some()).collect();
    let reasons = group_failures(failed.iter().filter_map(|r| {
        r.failure
            .as_ref()
            .map(|f| (r.case, f.stage.as_str(), f.reason.as_str()))
    }));
    let mut stages: BTreeMap<String, f64> = BTreeMap::new();
    for r in new {
        for (s, t) in &r.seconds {
            *stages.entry(s.clone()).or_default() += t;
        }
    }
    let stage_total: f64 = stages.values().sum();
    let value = |r: &Record, name: &str| {
        r.responses
            .get(name)
            .or_else(|| r.inputs.get(name))
            .copied()
    };
    let passing: Vec<&Record> = all
        .iter()
        .filter(|r| r.failure.is_none())
        .filter(|r| {
            study
                .filters
                .iter()
                .all(|f| value(r, &f.name).is_some_and(|x| f.holds(x)))
        })
        .collect();
    let best = passing
        .iter()
        .filter_map(|r| Some((*r, value(r, "endurance_s")?)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let rate = new.len() as f64 / wall.max(1e-9);
    let mut text = format!(
        "{}: {} of {} cases done ({} this run in {:.1} s, {:.2} cases/s, {} AVL processes); {} failed, {} pass the {} filters\n",
        study.name,
        all.len(),
        share,
        new.len(),
        wall,
        rate,
        processes,
        failed.len(),
        passing.len(),
        study.filters.len()
    );
    let _ = writeln!(text, "  records: {}", records_path.display());
    for g in &reasons {
        let _ = writeln!(text, "  failed at {}: {}", g.stage, g.line());
    }
    if stage_total > 0.0 {
        let _ = writeln!(text, "  time by stage (summed over this run's cases):");
        for (s, t) in &stages {
            let _ = writeln!(
                text,
                "    {s:<16} {t:>9.2} s  {:>5.1} %",
                100.0 * t / stage_total
            );
        }
    }
    if let Some((r, e)) = best {
        let _ = writeln!(
            text,
            "  best endurance passing the filters: case {} at {:.0} s ({:.1} min)",
            r.case,
            e,
            e / 60.0
        );
        for (k, v) in &r.inputs {
            let _ = writeln!(text, "    {k} = {v:.4}");
        }
    }
    Ok(Output {
        json: json!({
            "study": study.name, "id": study.id, "records": records_path,
            "sampling": study.method(),
            "cases": share, "done": all.len(), "this_run": new.len(), "wall_s": wall,
            "cases_per_s": rate, "avl_processes": processes, "failed": failed.len(),
            "passing": passing.len(),
            "failures": reasons.iter().map(FailureGroup::json).collect::<Vec<_>>(),
            "seconds_by_stage": stages,
            "best": best.map(|(r, e)| json!({"case": r.case, "endurance_s": e, "inputs": r.inputs, "responses": r.responses})),
        }),
        text,
    })
}

pub fn merge(a: &ExploreMergeArgs) -> Result<Output> {
    let all = records::load_all(&a.records)?;
    let Some(first) = all.first() else {
        bail!("no records in {:?}", a.records);
    };
    let total = first.cases;
    let missing = records::missing(&all, total);
    let mut lines = String::new();
    for r in &all {
        lines.push_str(&serde_json::to_string(r)?);
        lines.push('\n');
    }
    write_atomic(&a.out, lines.as_bytes())?;
    let csv_path = a.out.with_extension("csv");
    write_atomic(&csv_path, records::csv(&all).as_bytes())?;
    let mut text = format!(
        "{} cases of {total} from {} file(s) into {} and {}\n",
        all.len(),
        records::files_of(&a.records)?.len(),
        a.out.display(),
        csv_path.display()
    );
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(20).map(usize::to_string).collect();
        let _ = writeln!(
            text,
            "  missing {} case(s): {}{}",
            missing.len(),
            shown.join(", "),
            if missing.len() > 20 { ", …" } else { "" }
        );
    }
    Ok(Output {
        json: json!({
            "out": a.out, "csv": csv_path, "cases": total, "records": all.len(),
            "missing": missing,
        }),
        text,
    })
}
