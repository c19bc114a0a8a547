use super::*;
use crate::polar::have;

fn itu(file: &str) -> PathBuf {
    repo("tables/itu-tailless").join(file)
}

/// The committed budget file with its paths made absolute (it is written elsewhere), and
/// `edit` applied to its text.
fn budget_copy(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(itu("budget.toml")).unwrap();
    let text = text
        .replace(
            "aircraft = \"aircraft.toml\"",
            &format!("aircraft = \"{}\"", itu("aircraft.toml").display()),
        )
        .replace(
            "\"../propellers/PER3_11x7E.dat\"",
            &format!("\"{}\"", repo("tables/propellers/PER3_11x7E.dat").display()),
        );
    let p = dir.join("budget.toml");
    std::fs::write(&p, edit(text)).unwrap();
    p
}

/// The budget's rows, by (choice, option): endurance (s), energy (W·h), loiter power (W),
/// end reason.
fn rows(v: &Value) -> std::collections::BTreeMap<(String, String), (f64, f64, f64, String)> {
    v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let o = &r["outcome"];
            (
                (
                    r["choice"].as_str().unwrap().to_string(),
                    r["option"].as_str().unwrap().to_string(),
                ),
                (
                    f(o, "endurance_s"),
                    f(o, "energy_wh"),
                    f(o, "last_segment_power_w"),
                    o["end_reason"].as_str().unwrap().to_string(),
                ),
            )
        })
        .collect()
}

/// Every choice but the strip-by-strip drag (whose 35 cold Xfoil polars are the slow
/// part; the strips' mission is checked with the tables), through real Xfoil and AVL:
/// every row bit-identical to the committed budget's, the table spliced into a README,
/// and the secondary-load rows against a hand-worked balance.
#[test]
fn the_budget_reproduces_the_committed_rows() {
    if !have("xfoil") || !have("python3") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let budget = budget_copy(dir.path(), |t| t.replace("strips = true", "strips = false"));
    let readme = dir.path().join("README.md");
    std::fs::write(
        &readme,
        "# x\n\n<!-- tailless budget: begin -->\nold\n<!-- tailless budget: end -->\n\nafter\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let v = json(&[
        "budget",
        budget.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--readme",
        readme.to_str().unwrap(),
    ]);
    let committed: Value =
        serde_json::from_str(&std::fs::read_to_string(itu("budget/budget.json")).unwrap()).unwrap();
    let (now, then) = (rows(&v), rows(&committed));
    assert_eq!(now.len() + 1, then.len(), "{now:?}");
    // The committed budget is the default f32 core's, bit for bit; an f64 core agrees to
    // its rounding.
    let f32_core = std::mem::size_of::<tailless_core::Real>() == 4;
    for (k, row) in &now {
        let old = &then[k];
        if f32_core {
            assert_eq!(row, old, "{k:?}");
        } else {
            assert!(
                (row.0 / old.0 - 1.0).abs() < 1e-5 && row.3 == old.3,
                "{k:?}: {row:?} vs {old:?}"
            );
        }
    }
    let base = f(&v["baseline"], "endurance_s");
    let committed_base = f(&committed["baseline"], "endurance_s");
    assert!(if f32_core {
        base == committed_base
    } else {
        (base / committed_base - 1.0).abs() < 1e-5
    });
    // The secondary load is drawn at the pack's voltage (about 4 V a cell over the
    // loiter): 1 A more is 18-21 W more, and the pack gives the same energy within 2 %
    // whatever draws it; the endurance then goes as energy over power.
    let sec = |a: &str| now[&("secondary load".to_string(), a.to_string())].clone();
    let (none, one) = (sec("0 A"), sec("1 A"));
    let dp = one.2 - none.2;
    assert!((18.0..21.0).contains(&dp), "{dp} W per A");
    assert!(
        (one.1 / none.1 - 1.0).abs() < 0.02,
        "{} vs {} W·h",
        one.1,
        none.1
    );
    let ratio = one.0 / none.0;
    let balance = (one.1 / one.2) / (none.1 / none.2);
    assert!((ratio / balance - 1.0).abs() < 0.01, "{ratio} vs {balance}");
    let reserve = &now[&(
        "end condition".to_string(),
        "a 20 % reserve of the rated capacity".to_string(),
    )];
    assert_eq!(reserve.3, "reserve");
    // A share is the part of the distance to the target the option closes.
    let r = v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["option"] == "1 A")
        .unwrap();
    let share = f(&r["shares"], "the flight");
    let expect = (base - one.0) / (base - 10_800.0);
    assert!((share - expect).abs() < 1e-12, "{share} vs {expect}");
    let readme = std::fs::read_to_string(&readme).unwrap();
    let md = std::fs::read_to_string(out.join("budget.md")).unwrap();
    assert!(
        readme.contains(&format!(
            "<!-- tailless budget: begin -->\n{md}<!-- tailless budget: end -->\n\nafter"
        )),
        "{readme}"
    );
    assert!(!readme.contains("old"));
}

/// What the committed README says is what the command wrote; and a bad budget or drive
/// file is refused before any external program runs (none is reachable here).
#[test]
fn the_committed_table_and_bad_files() {
    let readme = std::fs::read_to_string(itu("README.md")).unwrap();
    let md = std::fs::read_to_string(itu("budget/budget.md")).unwrap();
    assert!(
        readme.contains(&format!(
            "<!-- tailless budget: begin -->\n{md}<!-- tailless budget: end -->"
        )),
        "tables/itu-tailless/README.md's budget is not budget/budget.md: rerun the budget command there"
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let no_tools = ["--xfoil", "/nonexistent/xfoil", "--avl", "/nonexistent/avl"];
    let run = |budget: &Path| {
        let mut args = vec![
            "budget",
            budget.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend(no_tools);
        fails(&args)
    };
    let b = budget_copy(dir.path(), |t| t.replace("strips = true", "stripes = true"));
    let e = run(&b);
    assert!(e.contains("stripes") && e.contains("strips"), "{e}");
    let b = budget_copy(dir.path(), |t| {
        t.replace("reserve = \"20 %\"", "reserve = \"120 %\"")
    });
    let e = run(&b);
    assert!(e.contains("end.reserve") && e.contains("0.95"), "{e}");
    // A drive whose pack has no cells in series: said before any Xfoil or AVL.
    let ac_dir = dir.path().join("ac");
    std::fs::create_dir_all(&ac_dir).unwrap();
    for f in [
        "aircraft.toml",
        "mh78.dat",
        "mission.toml",
        "prop_12x8_map.csv",
    ] {
        std::fs::copy(itu(f), ac_dir.join(f)).unwrap();
    }
    let drive = std::fs::read_to_string(itu("drive.toml"))
        .unwrap()
        .replace("series = 5", "series = 0");
    std::fs::write(ac_dir.join("drive.toml"), drive).unwrap();
    let b = budget_copy(dir.path(), |t| {
        t.replace(
            &itu("aircraft.toml").display().to_string(),
            &ac_dir.join("aircraft.toml").display().to_string(),
        )
    });
    let e = run(&b);
    assert!(e.contains("drive.toml") && e.contains("series"), "{e}");
    assert!(!e.contains("xfoil") && !e.contains("avl"), "{e}");
}
