//! `tailless robustness` on the ITU vehicle (issue 18's robustness study, a first slice),
//! from its vehicle file (the bundle is one core width's: these run on both).
use super::*;

fn itu(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tables/itu-tailless")
        .join(name)
        .display()
        .to_string()
}

fn study(dir: &Path, params: &str) -> PathBuf {
    let p = dir.join("study.toml");
    std::fs::write(
        &p,
        format!(
            "vehicle = {:?}\nmission = {:?}\ncases = 40\nseed = 3\n{params}",
            itu("vehicle.toml"),
            itu("mission.toml")
        ),
    )
    .unwrap();
    p
}

const WARM: &str = r#"
[[parameter]]
name = "sea_level_temperature"
range = ["10 C", "30 C"]
[[parameter]]
name = "secondary_current"
range = ["0 A", "7 A"]
[[parameter]]
name = "cell_age"
range = [0, 250]
capacity_loss_per_cycle = 0.0008
"#;

/// Every case flies; the secondary current (up to 7 A beside a loiter's ~5 A) matters
/// most and shortens the flight, the cell's age next; the same seed gives the same study.
#[test]
fn the_secondary_current_matters_most_to_the_itu_endurance() {
    let dir = tempfile::tempdir().unwrap();
    let s = study(dir.path(), WARM);
    let csv = dir.path().join("r.csv");
    let svg = dir.path().join("r.svg");
    let r = json(&[
        "robustness",
        s.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(r["flew"], 40, "{r}");
    let rank = &r["ranking_endurance"]["coefficients"];
    assert_eq!(rank[0][0], "secondary_current", "{rank}");
    assert!(rank[0][1].as_f64().unwrap() < -0.8, "{rank}");
    assert_eq!(rank[1][0], "cell_age", "{rank}");
    assert!(rank[1][1].as_f64().unwrap() < -0.2, "{rank}");
    assert!(f(&r["ranking_endurance"], "r2") > 0.9, "{r}");
    let d = &r["distributions"]["endurance_s"];
    assert!(f(d, "p5") < f(d, "p50") && f(d, "p50") < f(d, "p95"), "{d}");
    // The baseline mission (0.5 A secondary, a new cell) flies 16 697 s; the cases'
    // median carries 3.5 A and 125 cycles.
    assert!(
        f(d, "p50") < 0.8 * 16_697.0 && f(d, "max") < 1.05 * 16_697.0,
        "{d}"
    );
    let again = json(&["robustness", s.to_str().unwrap()]);
    assert_eq!(again["distributions"], r["distributions"]);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with(
        "case,sea_level_temperature,secondary_current,cell_age,endurance_s,energy_wh,"
    ));
    assert_eq!(text.lines().count(), 41);
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains("What matters to the endurance")
    );
}

#[test]
fn a_bad_study_says_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let s = study(
        dir.path(),
        "[[parameter]]\nname = \"wind\"\nrange = [0, 1]\n",
    );
    let e = fails(&["robustness", s.to_str().unwrap()]);
    assert!(e.contains("'wind'") && e.contains("headwind"), "{e}");
    let s = study(
        dir.path(),
        "[[parameter]]\nname = \"empty_weight_fraction\"\nrange = [0.2, 0.4]\n",
    );
    let e = fails(&["robustness", s.to_str().unwrap()]);
    assert!(e.contains("baseline"), "{e}");
}

/// A parameter with a distribution: a normal secondary current (2 A ± 0.5 A, truncated
/// to 0–7 A) puts the cases' currents around 2 A, so the endurance's spread is far
/// narrower than the uniform 0–7 A gives; the report page carries the tables and plots.
#[test]
fn a_normal_parameter_narrows_the_spread_and_the_report_shows_it() {
    let dir = tempfile::tempdir().unwrap();
    let uniform = study(
        dir.path(),
        "[[parameter]]\nname = \"secondary_current\"\nrange = [\"0 A\", \"7 A\"]\n",
    );
    let u = json(&["robustness", uniform.to_str().unwrap()]);
    let normal = study(
        dir.path(),
        "[[parameter]]\nname = \"secondary_current\"\nrange = [\"0 A\", \"7 A\"]\ndistribution = \"normal\"\nmean = \"2 A\"\nsd = \"0.5 A\"\n",
    );
    let report = dir.path().join("report");
    let n = json(&[
        "robustness",
        normal.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    let spread = |r: &Value| {
        let d = &r["distributions"]["endurance_s"];
        f(d, "p95") - f(d, "p5")
    };
    assert!(
        spread(&n) < 0.35 * spread(&u),
        "{} vs {}",
        spread(&n),
        spread(&u)
    );
    assert_eq!(n["parameters"][0]["shape"]["kind"], "normal", "{n}");
    let html = std::fs::read_to_string(report.join("report.html")).unwrap();
    assert!(html.contains("normal 2.0000 ± 0.5000") && html.contains("robustness.svg"));
    assert!(report.join("robustness.svg").is_file() && report.join("cases.csv").is_file());
    let bad = study(
        dir.path(),
        "[[parameter]]\nname = \"secondary_current\"\nrange = [\"0 A\", \"7 A\"]\ndistribution = \"triangular\"\nmode = \"9 A\"\n",
    );
    let e = fails(&["robustness", bad.to_str().unwrap()]);
    assert!(
        e.contains("mode 9") && e.contains("outside the range"),
        "{e}"
    );
}
