//! Every kind of input file refuses a key it does not know: a key slipped into any of its
//! tables fails the command that reads it, and the error names the key and its line.

use super::{repo, tailless};
use proptest::prelude::*;
use std::path::Path;
use toml::{Table, Value};

/// One file kind: the shipped example's directory and file, and the command that reads it
/// (with `{f}` for the file, run in a copy of the directory).
struct Kind {
    name: &'static str,
    dir: &'static str,
    file: &'static str,
    args: &'static [&'static str],
}

const KINDS: [Kind; 9] = [
    Kind {
        name: "mission",
        dir: "tables/itu-tailless",
        file: "mission.toml",
        // The vehicle file, not the bundle: a bundle is one core width's, and this runs
        // on both.
        args: &["mission", "--vehicle", "vehicle.toml", "--mission", "{f}"],
    },
    Kind {
        name: "vehicle",
        dir: "tables/itu-tailless",
        file: "vehicle.toml",
        args: &["mission", "--vehicle", "{f}", "--mission", "mission.toml"],
    },
    Kind {
        name: "drive",
        dir: "tables/itu-tailless",
        file: "drive.toml",
        args: &[
            "propulsion",
            "--drive",
            "{f}",
            "--thrust",
            "6.5N",
            "--airspeed",
            "20",
        ],
    },
    Kind {
        name: "aircraft",
        dir: "tables/itu-tailless",
        file: "aircraft.toml",
        args: &["geometry", "{f}"],
    },
    Kind {
        name: "robustness study",
        dir: "tables/itu-tailless",
        file: "robustness.toml",
        args: &["robustness", "{f}", "--cases", "2"],
    },
    Kind {
        name: "explore study",
        dir: "tables/itu-tailless",
        file: "explore.toml",
        args: &["explore", "{f}", "-o", "study-out", "--limit", "0"],
    },
    Kind {
        name: "cell",
        dir: "tables/cells",
        file: "panasonic-18650pf.toml",
        args: &["battery", "curve", "--cell", "{f}", "--current", "1C"],
    },
    Kind {
        name: "motor",
        dir: "host-cli/tests/fixtures/bench",
        file: "motor.toml",
        args: &[
            "drive",
            "check",
            "--drive",
            "u5_400_drive.toml",
            "--motor",
            "{f}",
            "--bench",
            "tyto_16x5.4/T-motor_16x54_static_T-motor_U5_KV400.csv",
        ],
    },
    Kind {
        name: "blade section",
        dir: "tables/itu-tailless",
        file: "section.toml",
        args: &[
            "prop",
            "point",
            "--diameter",
            "12in",
            "--pitch",
            "8in",
            "--rpm",
            "6000",
            "--airspeed",
            "15",
            "--section",
            "{f}",
        ],
    },
];

/// The files the directories do not ship, written into the copy.
const MOTOR: &str = "[motor]\nkv_rpm_per_v = 400.0\nresistance_ohm = 0.19\nno_load_current_a = 0.9\nmax_current_a = 31.1\n\n[esc]\nresistance_ohm = 0.0\nthrottle_endpoints_us = [1076.3, 1939.5]\nefficiency = 0.98\n";
const SECTION: &str = "cl0 = 0.29\ncl_alpha_per_rad = 6.15\ncl_max = 1.4\ncl_min = -0.4\ncl_alpha_stall_per_rad = 0.1\ndcl_stall = 0.1\ncd_min = 0.0101\ncd2 = 0.0316\ncl_cd_min = 0.54\nre_ref = 300000.0\nre_exp = -0.343\ncm = -0.06\nmach_crit = 0.8\n";

fn copy_dir(from: &Path, to: &Path) {
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            std::fs::create_dir_all(&target).unwrap();
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// The kind's directory copied into a temporary one, with its file in place.
fn workspace(k: &Kind) -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    copy_dir(&repo(k.dir), tmp.path());
    match k.file {
        "motor.toml" => std::fs::write(tmp.path().join(k.file), MOTOR).unwrap(),
        "section.toml" => std::fs::write(tmp.path().join(k.file), SECTION).unwrap(),
        _ => {}
    }
    // The robustness study flies the f32 core's bundle; the f64 core, the vehicle file.
    let study = tmp.path().join("robustness.toml");
    if std::mem::size_of::<tailless_core::Real>() == 8 && study.exists() {
        let text = std::fs::read_to_string(&study).unwrap();
        let text = text.replace("vehicle = \"bundle.bin\"", "vehicle = \"vehicle.toml\"");
        std::fs::write(&study, text).unwrap();
    }
    tmp
}

/// Every table of `t` (arrays of tables item by item), as paths of (key, index) steps.
fn tables(
    t: &Table,
    at: Vec<(String, Option<usize>)>,
    out: &mut Vec<Vec<(String, Option<usize>)>>,
) {
    out.push(at.clone());
    for (k, v) in t {
        match v {
            Value::Table(sub) => {
                let mut p = at.clone();
                p.push((k.clone(), None));
                tables(sub, p, out);
            }
            Value::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    if let Value::Table(sub) = item {
                        let mut p = at.clone();
                        p.push((k.clone(), Some(i)));
                        tables(sub, p, out);
                    }
                }
            }
            _ => {}
        }
    }
}

fn table_at<'a>(t: &'a mut Table, path: &[(String, Option<usize>)]) -> &'a mut Table {
    let mut t = t;
    for (k, i) in path {
        let v = t.get_mut(k).unwrap();
        t = match (v, i) {
            (Value::Table(sub), None) => sub,
            (Value::Array(items), Some(i)) => items[*i].as_table_mut().unwrap(),
            _ => unreachable!(),
        };
    }
    t
}

/// Runs the kind's command in `dir` on `file`; its exit status and stderr.
fn run(k: &Kind, dir: &Path) -> (bool, String) {
    let args: Vec<&str> = k
        .args
        .iter()
        .map(|a| if *a == "{f}" { k.file } else { a })
        .collect();
    let out = tailless().current_dir(dir).args(&args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn every_kind_reads_its_example_rewritten() {
    // The property below is only worth something if the rewritten file (comments gone,
    // order changed) is still read: the refusal is then the key's doing.
    for k in KINDS.iter().filter(|k| k.name != "explore study") {
        let dir = workspace(k);
        let path = dir.path().join(k.file);
        let t: Table = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        std::fs::write(&path, toml::to_string(&t).unwrap()).unwrap();
        let (ok, err) = run(k, dir.path());
        assert!(ok, "{}: the example rewritten fails: {err}", k.name);
    }
}

#[test]
fn a_key_slipped_into_each_table_of_each_kind_is_refused() {
    let mut checked = 0;
    for k in &KINDS {
        let dir = workspace(k);
        let path = dir.path().join(k.file);
        let original: Table = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let mut all = vec![];
        tables(&original, vec![], &mut all);
        for at in &all {
            let mut t = original.clone();
            table_at(&mut t, at).insert("zz_slip".into(), Value::Integer(1));
            std::fs::write(&path, toml::to_string(&t).unwrap()).unwrap();
            let (ok, err) = run(k, dir.path());
            assert!(
                !ok && err.contains("unknown key `zz_slip`"),
                "{} {at:?}: {err}",
                k.name
            );
            checked += 1;
        }
    }
    assert!(checked > 40, "{checked} tables");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn a_key_no_schema_has_is_refused_in_every_table_of_every_kind(
        kind in 0..KINDS.len(),
        pick in any::<prop::sample::Index>(),
        suffix in "[a-z][a-z0-9_]{0,10}",
    ) {
        let k = &KINDS[kind];
        let dir = workspace(k);
        let path = dir.path().join(k.file);
        let mut t: Table = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let mut all = vec![];
        tables(&t, vec![], &mut all);
        let at = pick.get(&all).clone();
        let key = format!("zz_{suffix}");
        table_at(&mut t, &at).insert(key.clone(), Value::Integer(1));
        let text = toml::to_string(&t).unwrap();
        std::fs::write(&path, &text).unwrap();
        let (ok, err) = run(k, dir.path());
        prop_assert!(!ok, "{}: `{key}` in {at:?} was taken", k.name);
        prop_assert!(err.contains(&format!("unknown key `{key}`")), "{}: {err}", k.name);
        let line = text.lines().position(|l| l.starts_with(&key)).map(|i| i + 1);
        prop_assert!(
            line.is_some_and(|l| err.contains(&format!("line {l}"))),
            "{}: the line of `{key}` ({line:?}) not named: {err}", k.name
        );
    }
}

#[test]
fn a_slipped_directive_in_a_log_or_map_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    std::fs::write(
        &log,
        "# pakc = 2S1P\ntime_s,current_a,voltage_v,temperature_c\n0,1,8.2,25\n10,1,8.1,25\n",
    )
    .unwrap();
    let cell = repo("tables/cells/panasonic-18650pf.toml");
    let out = tailless()
        .args(["battery", "check", "--cell"])
        .arg(&cell)
        .arg(&log)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("log.csv:1:") && err.contains("did you mean `# pack = …`"),
        "{err}"
    );
}
