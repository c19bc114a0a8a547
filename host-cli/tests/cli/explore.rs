//! `tailless explore` as a user runs it, with real Xfoil and AVL (optvl): a small study
//! killed mid-run and resumed, then the same study in two shards merged, which must
//! equal the single run's records case for case.
use super::polar::have;
use super::*;

fn study(dir: &Path) -> PathBuf {
    let itu = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tables/itu-tailless/aircraft.toml");
    let p = dir.join("study.toml");
    std::fs::write(
        &p,
        format!(
            r#"name = "small ITU study"
aircraft = {itu:?}
filters = ["static_margin >= 0.06", "span_m <= 3"]
[sampling]
method = "lhs"
cases = 6
seed = 5
[avl]
chordwise = 6
spanwise = 12
[tables]
polars = "to_stall"
[propeller]
diameter = "12 in"
pitch = "8 in"
[[variable]]
path = "aircraft.wing.target_aspect_ratio"
name = "aspect_ratio"
range = [7, 10]
[[variable]]
path = "aircraft.wing.section[0].sweep"
name = "sweep"
range = [12, 20]
unit = "deg"
[[variable]]
path = "propeller.pitch_to_diameter"
range = [0.5, 0.8]
"#
        ),
    )
    .unwrap();
    p
}

fn lines(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .map(|t| t.lines().count())
        .unwrap_or(0)
}

#[test]
fn a_killed_study_resumes_and_merged_shards_equal_the_single_run() {
    if !have("xfoil") || !have("python3") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let s = study(dir.path());
    let cache = dir.path().join("cache");
    let single = dir.path().join("single");
    let records = single.join("records.jsonl");
    let args = |out: &Path| {
        vec![
            "explore".to_string(),
            s.display().to_string(),
            "-o".into(),
            out.display().to_string(),
            "--cache".into(),
            cache.display().to_string(),
        ]
    };
    // Killed (SIGKILL: no chance to tidy up) once two cases are on disk, then a line cut
    // off as a kill mid-write leaves it.
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("tailless"))
        .args(args(&single))
        .args(["--jobs", "1"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while lines(&records) < 2 {
        assert!(t0.elapsed().as_secs() < 300, "no records after 300 s");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the study ended by itself"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = lines(&records);
    assert!((2..6).contains(&before), "{before} records before the kill");
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(&records)
        .unwrap();
    std::io::Write::write_all(&mut file, b"{\"study\":\"0123\",\"case\":5,\"inp").unwrap();
    drop(file);
    let resumed = json(&args(&single).iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(resumed["done"], 6, "{resumed}");
    assert_eq!(resumed["this_run"], 6 - before as u64, "{resumed}");
    let text = std::fs::read_to_string(&records).unwrap();
    let mut cases: Vec<u64> = text
        .lines()
        .map(|l| {
            serde_json::from_str::<Value>(l).unwrap()["case"]
                .as_u64()
                .unwrap()
        })
        .collect();
    cases.sort_unstable();
    assert_eq!(cases, vec![0, 1, 2, 3, 4, 5], "each case once");
    // The ITU wing with these changes flies, and its responses are the wing's.
    assert_eq!(resumed["failed"], 0, "{resumed}");
    let best = &resumed["best"]["responses"];
    assert!(f(best, "endurance_s") > 12_000.0, "{best}");
    assert!((f(best, "area_m2") - 0.7605).abs() < 1e-3, "{best}");
    // The report: the optimum against the baseline (computed once per directory), the
    // Pareto front, the plots, the two planforms to one scale.
    let rep = dir.path().join("report");
    let r = json(&[
        "explore",
        "report",
        single.to_str().unwrap(),
        "--study",
        s.to_str().unwrap(),
        "-o",
        rep.to_str().unwrap(),
    ]);
    assert!(r["optimum"]["case"].is_u64(), "{r}");
    assert!(
        f(&r["baseline"]["responses"], "endurance_s") > 12_000.0,
        "{r}"
    );
    assert!(!r["pareto"].as_array().unwrap().is_empty(), "{r}");
    // Given the records file rather than its directory, the baseline beside it is found.
    let by_file = json(&[
        "explore",
        "report",
        records.to_str().unwrap(),
        "--study",
        s.to_str().unwrap(),
        "-o",
        dir.path().join("report-by-file").to_str().unwrap(),
    ]);
    assert_eq!(by_file["baseline"], r["baseline"]);
    for file in [
        "report.html",
        "planforms.svg",
        "pareto.svg",
        "scatter_all.svg",
        "scatter_filtered.svg",
        "aircraft_optimum.toml",
    ] {
        assert!(rep.join(file).is_file(), "{file} missing");
    }
    let html = std::fs::read_to_string(rep.join("report.html")).unwrap();
    assert!(
        html.contains("Table 9") && html.contains("planforms.svg"),
        "{html}"
    );
    // Nothing left to do: a rerun runs nothing.
    let again = json(&args(&single).iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(again["this_run"], 0, "{again}");

    // The same study in two shards, into one directory, merged. They run as a user types
    // it, from the study's directory with relative paths (which each case's drive file
    // and the AVL server, changing into each design's directory, must still resolve).
    let sharded = dir.path().join("sharded");
    for k in ["1/2", "2/2"] {
        let r = json_in(
            dir.path(),
            &[
                "explore",
                "study.toml",
                "-o",
                "sharded",
                "--cache",
                "cache",
                "--shard",
                k,
            ],
        );
        assert_eq!(r["done"], 3, "{r}");
        assert_eq!(r["failed"], 0, "{r}");
    }
    let merged = dir.path().join("merged.jsonl");
    let m = json(&[
        "explore",
        "merge",
        sharded.to_str().unwrap(),
        "-o",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(m["records"], 6, "{m}");
    assert_eq!(m["missing"].as_array().unwrap().len(), 0, "{m}");
    let a = std::fs::read_to_string(single.join("records.csv")).unwrap();
    let b = std::fs::read_to_string(merged.with_extension("csv")).unwrap();
    assert_eq!(a, b, "merged shards differ from the single run");
    assert_eq!(a.lines().count(), 7);

    // One shard alone merges with the cases it lacks named.
    let part = json(&[
        "explore",
        "merge",
        sharded.join("records-1-of-2.jsonl").to_str().unwrap(),
        "-o",
        dir.path().join("part.jsonl").to_str().unwrap(),
    ]);
    assert_eq!(part["missing"], serde_json::json!([1, 3, 5]), "{part}");
    // Another study's records are not mixed in.
    std::fs::write(
        &s,
        std::fs::read_to_string(&s)
            .unwrap()
            .replace("seed = 5", "seed = 6"),
    )
    .unwrap();
    let e = fails(&args(&single).iter().map(String::as_str).collect::<Vec<_>>());
    assert!(e.contains("another study"), "{e}");
}

#[test]
fn a_study_file_with_a_bad_variable_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let s = study(dir.path());
    let text = std::fs::read_to_string(&s).unwrap();
    let out = dir.path().join("o");
    // Each edit of the good study, and what the refusal must name.
    for (from, to, says) in [
        (
            "section[0].sweep",
            "section[3].sweep",
            ["variable sweep", "section[3].sweep"],
        ),
        (
            "range = [7, 10]",
            "range = [10, 7]",
            ["aspect_ratio", "low ≤ high"],
        ),
        (
            "unit = \"deg\"",
            "unit = \"parsec\"",
            ["variable sweep", "unit \"parsec\""],
        ),
        (
            "chordwise = 6",
            "chordwise = 60",
            ["[avl]", "chordwise 2..40"],
        ),
        (
            "polars = \"to_stall\"",
            "polars = \"sideways\"",
            ["unknown value `sideways`", "whole, to_stall"],
        ),
    ] {
        std::fs::write(&s, text.replace(from, to)).unwrap();
        let e = fails(&["explore", s.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        assert!(says.iter().all(|w| e.contains(w)), "{to}: {e}");
    }
}

/// A baseline that fails (here Xfoil missing) is said on stderr and in the summary, and
/// the next run tries it again rather than keeping the failure: it may have been the
/// machine's, not the design's.
#[test]
fn a_failed_baseline_is_said_and_run_again() {
    let dir = tempfile::tempdir().unwrap();
    let s = study(dir.path());
    let out = dir.path().join("o");
    for run in 0..2 {
        let o = tailless()
            .args(["explore", s.to_str().unwrap(), "-o", out.to_str().unwrap()])
            .args(["--limit", "0", "--xfoil", "/nonexistent/xfoil", "--json"])
            .output()
            .unwrap();
        assert!(o.status.success(), "run {run}");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(
            stderr.contains("the baseline failed at xfoil"),
            "run {run}: {stderr}"
        );
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["baseline_failure"]["stage"], "xfoil", "run {run}: {v}");
    }
}
