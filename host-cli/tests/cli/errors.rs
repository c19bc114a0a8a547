//! The CLI's errors as a user meets them, one bad invocation per family of error: each
//! says where (a file and line, a segment, a field), never a `#` standing for a number,
//! never the same reason twice, and no number with more digits than a person reads.

use super::{fails, tailless};
use std::path::PathBuf;

fn repo(p: &str) -> String {
    super::repo(p).to_string_lossy().into_owned()
}

/// What is wrong with an error message, if anything.
fn faults(e: &str) -> Vec<String> {
    let mut out = vec![];
    // `#` only where a file's own `# key = …` directive is quoted.
    for (i, _) in e.match_indices('#') {
        let quoted = e[i.saturating_sub(1)..].starts_with("`#");
        if !quoted {
            out.push(format!("a '#' at byte {i}"));
        }
    }
    let clauses: Vec<&str> = e
        .split([':', ';', '\n'])
        .map(str::trim)
        .filter(|c| c.len() > 12)
        .collect();
    for (k, c) in clauses.iter().enumerate() {
        if clauses[..k].contains(c) {
            out.push(format!("'{c}' said twice"));
        }
    }
    // Decimals of seven significant digits or more: an f32 printed whole.
    for word in e.split(|c: char| c.is_whitespace() || c == ',' || c == '[' || c == ']') {
        let w = word.trim_end_matches(['.', ')', ';', ':']);
        if w.parse::<f64>().is_ok() && w.contains('.') {
            let digits = w.trim_start_matches(['-', '0', '.']).replace('.', "").len();
            if digits >= 7 {
                out.push(format!("the number {w}"));
            }
        }
    }
    out
}

#[test]
fn the_checker_finds_what_the_issue_found() {
    assert!(!faults("segment #: the launch sank # m").is_empty());
    assert!(
        !faults(
            "x.csv: No such file or directory (os error 2): No such file or directory (os error 2)"
        )
        .is_empty()
    );
    assert!(!faults("the cells would sag to 0.7156899 V").is_empty());
    assert!(
        faults("log.csv:1: unknown directive `# pakc = …` (did you mean `# pack = …`?)").is_empty()
    );
}

#[test]
fn every_family_of_error_says_where_once_and_plainly() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| -> String {
        let p: PathBuf = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    // A bundle is one core width's: the f64 core flies the vehicle file, whose polar has no
    // table to leave, so the bare-speed case is the f32 core's.
    let f32_core = std::mem::size_of::<tailless_core::Real>() == 4;
    let bundle = repo(if f32_core {
        "tables/itu-tailless/bundle.bin"
    } else {
        "tables/itu-tailless/vehicle.toml"
    });
    let drive = repo("tables/itu-tailless/drive.toml");
    let aircraft = repo("tables/itu-tailless/aircraft.toml");
    let mission = std::fs::read_to_string(repo("tables/itu-tailless/mission.toml")).unwrap();
    let long_cruise = write(
        "cruise.toml",
        "[[segment]]\nkind = \"launch\"\nenergy = \"380 J\"\nangle = \"10 deg\"\nmax_sink = \"3 m\"\n[[segment]]\nkind = \"climb\"\nto_altitude = \"1000 ft\"\nspeed = \"55 ft/s\"\nthrottle = 0.8\n[[segment]]\nkind = \"cruise\"\ndistance = \"2000 km\"\nspeed = \"65 ft/s\"\n",
    );
    let bare_speed = write("bare.toml", &mission.replace("\"65 ft/s\"", "\"65\""));
    let misspelt = write(
        "misspelt.toml",
        &mission.replace("throttle = 0.8", "throtle = 0.8"),
    );
    let bad_kind = write(
        "kind.toml",
        &mission.replace("kind = \"climb\"", "kind = \"clim\""),
    );
    let bad_toml = write("broken.toml", "[[segment]\nkind = ");
    let bad_drive = write(
        "drive.toml",
        &std::fs::read_to_string(&drive).unwrap().replace(
            "cell = \"li-ion-8000-16c\"",
            "cell = \"li-ion-8000-16c\"\nserie = 5",
        ),
    );
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "mission".into(),
                "--vehicle".into(),
                bundle.clone(),
                "--mission".into(),
                long_cruise,
            ],
            "segment 2 (cruise)",
        ),
        (
            vec![
                "mission".into(),
                "--vehicle".into(),
                bundle.clone(),
                "--mission".into(),
                misspelt,
            ],
            "did you mean `throttle`?",
        ),
        (
            vec![
                "mission".into(),
                "--vehicle".into(),
                bundle.clone(),
                "--mission".into(),
                bad_kind,
            ],
            "did you mean 'climb'?",
        ),
        (
            vec![
                "mission".into(),
                "--vehicle".into(),
                bundle.clone(),
                "--mission".into(),
                bad_toml,
            ],
            "line 1",
        ),
        (
            vec![
                "mission".into(),
                "--vehicle".into(),
                bundle.clone(),
                "--mission".into(),
                "/nonexistent/m.toml".into(),
            ],
            "/nonexistent/m.toml",
        ),
        (
            vec![
                "propulsion".into(),
                "--drive".into(),
                bad_drive,
                "--thrust".into(),
                "6.5N".into(),
                "--airspeed".into(),
                "20".into(),
            ],
            "unknown key `serie`",
        ),
        (
            vec![
                "propulsion".into(),
                "--drive".into(),
                drive.clone(),
                "--thrust".into(),
                "6.5N".into(),
                "--airspeed".into(),
                "-55ft/s".into(),
            ],
            "airspeed",
        ),
        (
            vec![
                "propulsion".into(),
                "--drive".into(),
                drive.clone(),
                "--thrust".into(),
                "500N".into(),
                "--airspeed".into(),
                "20".into(),
            ],
            "",
        ),
        (
            vec![
                "battery".into(),
                "check".into(),
                "--cell".into(),
                "panasonic-18650pf".into(),
                "/nonexistent/log.csv".into(),
            ],
            "/nonexistent/log.csv",
        ),
        (
            vec![
                "battery".into(),
                "soc".into(),
                "--cell".into(),
                "panasonic-18650pf".into(),
                "--voltage".into(),
                "37.1".into(),
                "--current".into(),
                "2.5".into(),
            ],
            "10S",
        ),
        (
            vec![
                "battery".into(),
                "curve".into(),
                "--current".into(),
                "0C".into(),
            ],
            "above 0 A",
        ),
        (
            vec![
                "battery".into(),
                "curve".into(),
                "--cell".into(),
                "no-such-cell".into(),
            ],
            "no-such-cell",
        ),
        (
            vec![
                "bundle".into(),
                "--vehicle".into(),
                repo("tables/itu-tailless/vehicle.toml"),
                "-o".into(),
                format!("{}/", dir.path().display()),
            ],
            "names a directory",
        ),
        (
            vec![
                "bundle".into(),
                "--vehicle".into(),
                repo("tables/itu-tailless/vehicle.toml"),
                "-o".into(),
                "/nonexistent/dir/x.bin".into(),
            ],
            "does not exist",
        ),
        (
            vec![
                "performance".into(),
                "stall".into(),
                "--vehicle".into(),
                repo("tables/itu-tailless/drive.toml"),
            ],
            "",
        ),
        (
            vec![
                "performance".into(),
                "climb".into(),
                "--vehicle".into(),
                bundle.clone(),
                "--airspeed".into(),
                "3".into(),
                "--throttle".into(),
                "0.8".into(),
            ],
            "",
        ),
        (
            vec!["atmosphere".into(), "--altitude".into(), "90km".into()],
            "",
        ),
        (
            vec![
                "geometry".into(),
                write(
                    "a.toml",
                    &std::fs::read_to_string(&aircraft)
                        .unwrap()
                        .replace("[wing]", "[wing]\nspan = 3"),
                ),
            ],
            "unknown key `span`",
        ),
        (
            vec![
                "prop".into(),
                "point".into(),
                "--diameter".into(),
                "12in".into(),
                "--pitch".into(),
                "8in".into(),
                "--rpm".into(),
                "-6000".into(),
                "--airspeed".into(),
                "15".into(),
            ],
            "",
        ),
        (
            vec![
                "estimate".into(),
                "--cell".into(),
                "panasonic-18650pf".into(),
                "--log".into(),
                write("empty.csv", "time_s,current_a,voltage_v,temperature_c\n"),
            ],
            "",
        ),
    ];
    let mut cases = cases;
    if f32_core {
        cases.push((
            vec![
                "mission".into(),
                "--vehicle".into(),
                bundle.clone(),
                "--mission".into(),
                bare_speed,
            ],
            "CL =",
        ));
    }
    let mut seen = 0;
    for (args, says) in &cases {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let e = fails(&refs);
        let bad = faults(&e);
        assert!(bad.is_empty(), "{args:?}: {bad:?} in: {e}");
        assert!(e.contains(says), "{args:?}: does not say '{says}': {e}");
        assert!(e.starts_with("error: "), "{e}");
        seen += 1;
    }
    assert_eq!(seen, cases.len());
}

#[test]
fn a_studys_failures_are_said_in_a_cases_own_words() {
    // Sea-level temperature swept far enough that some launches sink (to 160 °F: the
    // study's own 100 °F sinks none since the propeller's sections read their Reynolds
    // numbers): their reason is the first such case's, with its numbers, and which cases.
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("robustness.toml");
    let text = std::fs::read_to_string(repo("tables/itu-tailless/robustness.toml")).unwrap();
    // Its vehicle and mission by absolute path; the vehicle file for the f64 core (a
    // bundle is one core width's).
    let vehicle = if std::mem::size_of::<tailless_core::Real>() == 4 {
        "bundle.bin"
    } else {
        "vehicle.toml"
    };
    let text = text
        .replace(
            "range = [\"32 F\", \"100 F\"]",
            "range = [\"32 F\", \"160 F\"]",
        )
        .replace(
            "vehicle = \"bundle.bin\"",
            &format!(
                "vehicle = {:?}",
                repo(&format!("tables/itu-tailless/{vehicle}"))
            ),
        )
        .replace(
            "mission = \"mission.toml\"",
            &format!("mission = {:?}", repo("tables/itu-tailless/mission.toml")),
        );
    std::fs::write(&study, text).unwrap();
    let out = tailless()
        .args(["robustness", study.to_str().unwrap(), "--cases", "300"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("failed:"), "no failed case to read: {text}");
    for line in text.lines().filter(|l| l.contains("failed:")) {
        assert!(faults(line).is_empty(), "{line}");
        assert!(
            line.contains("e.g. case ") && line.contains("segment 0 (launch)"),
            "{line}"
        );
    }
}
