//! The browser's API (the page's modules, `tailless-wasm` and `tailless-wasm-tools`, the
//! same f32 core) against the CLI for the same cases: the figures must be identical,
//! field by field.

use super::json;
use serde_json::Value;
use tailless_wasm::session::{ITU_MISSION, Where};
use tailless_wasm_tools::workshop::PropellerGeometry;

#[path = "../../../wasm/tools/tests/page/mod.rs"]
mod page;
use page::Page;

const BUNDLE: &str = "../tables/itu-tailless/bundle.bin";
const DRIVE: &str = "../tables/itu-tailless/drive.toml";
const MISSION: &str = "../tables/itu-tailless/mission.toml";

/// The page's example is the committed f32 bundle; the f64 core refuses it by name (tested
/// in core), so these comparisons are the f32 core's.
fn f32_core() -> bool {
    core::mem::size_of::<tailless_core::Real>() == 4
}

/// Every numeric field the CLI gives, the page gives the same.
fn same_numbers(cli: &Value, page: &Value, fields: &[&str]) {
    for f in fields {
        let (a, b) = (&cli[*f], &page[*f]);
        assert!(a.is_number(), "{f}: the CLI gave {a}");
        assert_eq!(a, b, "{f}");
    }
}

/// The CLI case both tests fly: 6.5 N at 65 ft/s and 1000 ft, 2 A·h used.
const AT_1000_FT: Where = Where {
    altitude_m: 304.8,
    temperature_offset_k: 0.0,
    capacity_used_ah: 2.0,
};

/// The CLI at a throttle of 0.8, 2 A·h used, 1000 ft, on a drive file, at an airspeed.
fn cli_throttle_point(drive: &str, airspeed: &str) -> Value {
    json(&[
        "propulsion",
        "--drive",
        drive,
        "--throttle",
        "0.8",
        "--airspeed",
        airspeed,
        "--altitude",
        "1000 ft",
        "--capacity-used",
        "2Ah",
    ])
}

fn cli_thrust_point() -> Value {
    json(&[
        "propulsion",
        "--drive",
        DRIVE,
        "--thrust",
        "6.5N",
        "--airspeed",
        "65 ft/s",
        "--altitude",
        "1000 ft",
        "--capacity-used",
        "2Ah",
    ])
}

const CIRCUIT: [&str; 12] = [
    "pack_current_a",
    "pack_voltage_v",
    "cell_voltage_v",
    "esc_current_a",
    "throttle",
    "motor_current_a",
    "motor_rpm",
    "prop_rpm",
    "thrust_n",
    "shaft_power_w",
    "electrical_power_w",
    "density_kg_m3",
];

#[test]
fn a_propulsion_point_is_the_clis() {
    if !f32_core() {
        return;
    }
    let s = Page::itu().unwrap();
    let w = AT_1000_FT;
    let cli = cli_thrust_point();
    let page = s.propulsion(&w, 19.812, Some(6.5), None).unwrap();
    same_numbers(&cli, &page, &CIRCUIT);
    let cli = cli_throttle_point(DRIVE, "15");
    let page = s.propulsion(&w, 15.0, None, Some(0.8)).unwrap();
    same_numbers(&cli, &page, &CIRCUIT);
}

#[test]
fn the_itu_mission_is_the_clis() {
    if !f32_core() {
        return;
    }
    let s = Page::itu().unwrap();
    let cli = json(&["mission", "--vehicle", BUNDLE, "--mission", MISSION]);
    let page = s.mission(ITU_MISSION).unwrap();
    same_numbers(
        &cli,
        &page,
        &[
            "total_time_s",
            "energy_wh",
            "min_cell_voltage_v",
            "max_pack_current_a",
            "time_to_climb_s",
            "steps",
        ],
    );
    assert_eq!(cli["segments"], page["segments"]);
    // One time series point per recorded step, ending at the mission's end.
    let series = &page["series"];
    let n = page["steps"].as_u64().unwrap() as usize;
    assert_eq!(series["time_s"].as_array().unwrap().len(), n);
    assert_eq!(series["time_s"][n - 1], cli["total_time_s"]);
}

#[test]
fn bad_input_is_refused_by_name() {
    if !f32_core() {
        return;
    }
    let mut s = Page::itu().unwrap();
    let w = Where {
        altitude_m: 0.0,
        temperature_offset_k: 0.0,
        capacity_used_ah: 0.0,
    };
    let e = s.propulsion(&w, 10.0, None, Some(1.5)).unwrap_err();
    assert!(e.contains("throttle") && e.contains("1.5"), "{e}");
    let w_bad = Where {
        capacity_used_ah: -1.0,
        ..w
    };
    let e = s.propulsion(&w_bad, 10.0, Some(5.0), None).unwrap_err();
    assert!(e.contains("capacity"), "{e}");
    let e = s
        .mission("[[segment]]\nkind = \"loiter\"\nduration = \"1 h\"\nspeed = \"-3 m/s\"\n")
        .unwrap_err();
    assert!(e.contains("speed"), "{e}");
    // A truncated bundle: refused with the reason, and the store is empty after.
    let bytes = std::fs::read(BUNDLE).unwrap();
    let e = s.load(&bytes[..bytes.len() / 2], "cut.bin").unwrap_err();
    assert!(e.contains("cut.bin") && e.contains("truncated"), "{e}");
    assert!(s.headline().is_err());
    // The whole bundle again: back to the ITU aircraft.
    let h = s.load(&bytes, "bundle.bin").unwrap();
    assert_eq!(h["mass_kg"], serde_json::json!(7.573));
}

#[test]
fn discharge_curves_are_the_cells() {
    if !f32_core() {
        return;
    }
    let s = Page::itu().unwrap();
    let d = s.discharge(&[2.0, 8.0], 298.15, 20).unwrap();
    let curves = d["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 2);
    // More current, less capacity to the cutoff (Peukert and the resistance).
    let q = |k: usize| curves[k]["capacity_to_cutoff_ah"].as_f64().unwrap();
    assert!(q(1) < q(0), "{} vs {}", q(1), q(0));
    let s8 = s.discharge(&[-1.0], 298.15, 20).unwrap_err();
    assert!(s8.contains("current"), "{s8}");
}

#[test]
fn charge_to_cutoff_on_a_table_cell_is_the_clis() {
    // The ITU aircraft on Molicel P42A cells flying their [ecm] tables: the page's answer
    // from the bundle's cells is `battery capacity`'s from the cell file, to the bit; its
    // curves are the tables' too.
    if !f32_core() {
        return;
    }
    let mut s = Page::itu().unwrap();
    let bytes = std::fs::read("../tests/data/itu-molicel/bundle.bin").unwrap();
    let h = s.load(&bytes, "itu-molicel.bin").unwrap();
    assert_eq!(h["pack"]["cell_model"], "ecm");
    assert_eq!(h["pack"]["cell_cutoff_v"], serde_json::json!(2.52));
    let page = s.charge_to_cutoff(&[2.0, 10.0], 273.15, 0.6).unwrap();
    let cli = json(&[
        "battery",
        "capacity",
        "--cell",
        "molicel-p42a",
        "--current",
        "2A,10A",
        "--temperature",
        "0C",
        "--from-soc",
        "60%",
    ]);
    assert_eq!(page["model"], "ecm");
    assert_eq!(cli["answers"], page["answers"]);
    // 0 °C is colder than the one temperature the preset was fitted at: said.
    assert!(
        page["answers"][0]["note"]
            .as_str()
            .unwrap()
            .contains("colder")
    );
    let curves = s.discharge(&[4.2], 298.15, 30).unwrap();
    let cli_curve = json(&[
        "battery",
        "curve",
        "--cell",
        "molicel-p42a",
        "--current",
        "4.2A",
        "--points",
        "30",
    ]);
    assert_eq!(cli_curve["model"], "ecm");
    for f in [
        "capacity_ah",
        "voltage_v",
        "capacity_to_cutoff_ah",
        "energy_wh",
    ] {
        assert_eq!(cli_curve["curves"][0][f], curves["curves"][0][f], "{f}");
    }
    // The Tremblay ITU pack answers too, from a state of charge outside 0–100 % refused.
    s.load(&std::fs::read(BUNDLE).unwrap(), "bundle.bin")
        .unwrap();
    let t = s.charge_to_cutoff(&[3.0], 298.15, 1.0).unwrap();
    assert_eq!(t["model"], "tremblay");
    let e = s.charge_to_cutoff(&[3.0], 298.15, 1.5).unwrap_err();
    assert!(e.contains("1.5") && e.contains("0 to 1"), "{e}");
}

#[test]
fn a_drive_from_parts_is_the_drive_files() {
    if !f32_core() {
        return;
    }
    let mut s = Page::itu().unwrap();
    let text = std::fs::read_to_string(DRIVE).unwrap();
    let parts = &text[..text.find("[propeller]").unwrap()];
    let w = AT_1000_FT;
    // The ITU drive's own parts around the bundle's map: the CLI's figures again.
    s.set_drive(parts).unwrap();
    let cli = cli_thrust_point();
    same_numbers(
        &cli,
        &s.propulsion(&w, 19.812, Some(6.5), None).unwrap(),
        &CIRCUIT,
    );
    // 6S: a different drive, more voltage at the same thrust.
    let six = parts.replace("series = 5", "series = 6");
    let h = s.set_drive(&six).unwrap();
    assert_eq!(h["pack"]["series"], 6);
    let p = s.propulsion(&w, 19.812, Some(6.5), None).unwrap();
    assert!(p["pack_voltage_v"].as_f64() > cli["pack_voltage_v"].as_f64());
    // Zero cells: refused by name, and the 6S drive stays.
    let e = s
        .set_drive(&parts.replace("series = 5", "series = 0"))
        .unwrap_err();
    assert!(e.contains("battery") && e.contains("series"), "{e}");
    assert_eq!(s.headline().unwrap()["pack"]["series"], 6);
    assert_eq!(s.reset_drive().unwrap()["pack"]["series"], 5);
    // The cell typed in (its file's [params] inline): the same figures; a negative
    // capacity is refused by name.
    let cell = std::fs::read_to_string("../tables/cells/li-ion-8000-16c.toml").unwrap();
    let params = &cell[cell.find("[params]").unwrap() + "[params]".len()..];
    let typed = parts.replace(
        "parallel = 4\n",
        &format!("parallel = 4\n[battery.params]{params}"),
    );
    s.set_drive(&typed).unwrap();
    same_numbers(
        &cli,
        &s.propulsion(&w, 19.812, Some(6.5), None).unwrap(),
        &CIRCUIT,
    );
    let e = s
        .set_drive(&typed.replace("capacity_ah = 8.0", "capacity_ah = -8.0"))
        .unwrap_err();
    assert!(
        e.contains("battery") && e.contains("capacity") && e.contains("-8"),
        "{e}"
    );
}

#[test]
fn point_performance_is_the_clis() {
    if !f32_core() {
        return;
    }
    let s = Page::itu().unwrap();
    let at = [
        "--vehicle",
        BUNDLE,
        "--altitude",
        "1000 ft",
        "--throttle",
        "0.8",
    ];
    let w = Where {
        capacity_used_ah: 0.0,
        ..AT_1000_FT
    };
    let page = s.performance(&w, 0.8, Some(16.764)).unwrap();
    let stall = json(&[&["performance", "stall"][..], &at].concat());
    assert_eq!(stall, page["stall"]);
    let max_speed = json(&[&["performance", "max-speed"][..], &at].concat());
    assert_eq!(max_speed, page["max_speed"]);
    let climb = json(
        &[
            &["performance", "climb"][..],
            &at,
            &["--airspeed", "55 ft/s"],
        ]
        .concat(),
    );
    assert_eq!(climb, page["climb"]);
    let ceiling = json(&[&["performance", "ceiling"][..], &at].concat());
    assert_eq!(ceiling, page["ceiling"]);
    let breguet = json(&[
        "performance",
        "breguet",
        "--vehicle",
        BUNDLE,
        "--altitude",
        "1000 ft",
    ]);
    assert_eq!(breguet, page["breguet"]);
    assert!(
        s.performance(&w, 1.5, None)
            .unwrap_err()
            .contains("throttle")
    );
}

/// The ITU propeller as its README makes it: `tailless prop map --diameter 12in --pitch 8in
/// --blades 2 --style apce --rpm 2000..12000:500 --advance-ratio 0..0.84:0.03`.
fn itu_propeller() -> PropellerGeometry {
    PropellerGeometry {
        diameter_m: 12.0 * 0.0254,
        pitch_m: 8.0 * 0.0254,
        blades: 2,
        style: "apce".into(),
        rpm: "2000..12000:500".into(),
        advance_ratio: "0..0.84:0.03".into(),
        altitude_m: 0.0,
        temperature_offset_k: 0.0,
        rpm_min: Some(2000.0),
        rpm_max: Some(12000.0),
    }
}

#[test]
fn a_propeller_from_d_x_p_is_the_committed_map() {
    if !f32_core() {
        return;
    }
    let mut s = Page::itu().unwrap();
    let made = s.set_propeller(&itu_propeller()).unwrap();
    let committed = std::fs::read_to_string("../tables/itu-tailless/prop_12x8_map.csv").unwrap();
    let csv = made["csv"].as_str().unwrap();
    std::fs::write(std::env::temp_dir().join("page_map.csv"), csv).unwrap();
    assert!(
        csv == committed,
        "the page's map differs from the committed one"
    );
    assert_eq!(made["points"], 21 * 29);
    assert_eq!(made["rpms"], 21);
    // The bundle was built on that map: the same point, to the bit.
    let page = s.propulsion(&AT_1000_FT, 19.812, Some(6.5), None).unwrap();
    same_numbers(&cli_thrust_point(), &page, &CIRCUIT);
}

#[test]
fn a_smaller_propeller_is_the_clis_map_and_flies_its_drive() {
    if !f32_core() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("p.csv");
    let cli = json(&[
        "prop",
        "map",
        "--diameter",
        "10in",
        "--pitch",
        "6in",
        "--blades",
        "3",
        "--style",
        "apce",
        "--rpm",
        "3000..12000:1500",
        "--advance-ratio",
        "0..0.7:0.05",
        "-o",
        csv.to_str().unwrap(),
    ]);
    let mut s = Page::itu().unwrap();
    let spec = PropellerGeometry {
        diameter_m: 0.254,
        pitch_m: 6.0 * 0.0254,
        blades: 3,
        rpm: "3000..12000:1500".into(),
        advance_ratio: "0..0.7:0.05".into(),
        rpm_min: None,
        rpm_max: None,
        ..itu_propeller()
    };
    let made = s.set_propeller(&spec).unwrap();
    assert_eq!(
        made["csv"].as_str().unwrap(),
        std::fs::read_to_string(&csv).unwrap()
    );
    for f in [
        "propeller",
        "solver",
        "diameter_m",
        "density_kg_m3",
        "points",
        "rpms",
        "skipped",
        "warnings",
    ] {
        assert_eq!(made[f], cli[f], "{f}");
    }
    assert_eq!(made["headline"]["drive"]["propeller_diameter_m"], 0.254);
    // The ITU drive on that map, as a drive file names it: the CLI's point.
    let text = std::fs::read_to_string(DRIVE).unwrap();
    let drive = dir.path().join("drive.toml");
    let parts = &text[..text.find("[propeller]").unwrap()];
    std::fs::write(
        &drive,
        format!("{parts}[propeller]\nformat = \"csv\"\nfiles = [\"p.csv\"]\n"),
    )
    .unwrap();
    let cli = cli_throttle_point(drive.to_str().unwrap(), "65 ft/s");
    let page = s.propulsion(&AT_1000_FT, 19.812, None, Some(0.8)).unwrap();
    same_numbers(&cli, &page, &CIRCUIT);
    // A bad style is refused by name; the map stays.
    let e = s
        .set_propeller(&PropellerGeometry {
            style: "wooden".into(),
            ..spec.clone()
        })
        .unwrap_err();
    assert!(e.contains("style") && e.contains("wooden"), "{e}");
    // A grid bigger than the core's map is refused before it is computed.
    let e = s
        .set_propeller(&PropellerGeometry {
            rpm: "1000..40000:1000".into(),
            ..spec.clone()
        })
        .unwrap_err();
    assert!(e.contains("40 speeds") && e.contains("32"), "{e}");
    assert_eq!(
        s.headline().unwrap()["drive"]["propeller_diameter_m"],
        0.254
    );
    let h = s.reset_propeller().unwrap();
    assert_eq!(
        h["drive"]["propeller_diameter_m"],
        made["headline"]["drive"]["propeller_diameter_m"]
            .as_f64()
            .map(|_| 0.3048)
            .unwrap()
    );
}

#[test]
fn a_streamed_mission_is_the_whole_one() {
    if !f32_core() {
        return;
    }
    let s = Page::itu().unwrap();
    let whole = s.mission(ITU_MISSION).unwrap();
    let mut f = s.start_mission(ITU_MISSION).unwrap();
    let mut calls = 0;
    while !f.advance(3).unwrap().finished {
        calls += 1;
        assert!(calls < 10_000);
    }
    assert!(calls > 10, "{calls}");
    assert_eq!(f.result().unwrap(), whole);
    // An error names its segment and ends the flight.
    let weak = ITU_MISSION.replace("throttle = 0.8", "throttle = 0.05");
    let mut f = s.start_mission(&weak).unwrap();
    let e = f.advance(100_000).map(|_| ()).unwrap_err();
    assert!(e.contains("segment 1 (climb)") && e.contains("0.05"), "{e}");
    assert!(f.advance(1).is_err());
}

/// The page draws the ITU planform from `tables/itu-tailless/planform.json`: the CLI's
/// `geometry`, `pack` and `mass --json` of its aircraft file, gathered (`UPDATE_GOLDEN=1`
/// rewrites it after a design change).
#[test]
fn the_planform_the_page_draws_is_the_clis() {
    let aircraft = "../tables/itu-tailless/aircraft.toml";
    let geometry = json(&["geometry", aircraft]);
    let mut pack = json(&["pack", aircraft]);
    pack.as_object_mut().unwrap().remove("elapsed_ms");
    let mass = json(&["mass", aircraft]);
    let planform = serde_json::json!({
        "name": "itu-tailless",
        "source": "tailless geometry | pack | mass --json tables/itu-tailless/aircraft.toml",
        "geometry": geometry,
        "cells": pack["cells"],
        "cells_cg_m": pack["cg_m"],
        "cg_m": mass["cg_m"],
        "mass_kg": mass["mass_kg"],
        "static_margin_to_c_point": mass["static_margin_to_c_point"],
    });
    let path = "../tables/itu-tailless/planform.json";
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(path, serde_json::to_string(&planform).unwrap() + "\n").unwrap();
    }
    let committed: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert!(
        committed == planform,
        "planform.json is not the CLI's: UPDATE_GOLDEN=1 after checking why"
    );
}

#[test]
fn an_apc_table_flies_as_the_drive_file_does() {
    if !f32_core() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let per3 = std::fs::read_to_string("../tables/propellers/PER3_11x7E.dat").unwrap();
    std::fs::write(dir.path().join("PER3_11x7E.dat"), &per3).unwrap();
    let text = std::fs::read_to_string(DRIVE).unwrap();
    let parts = &text[..text.find("[propeller]").unwrap()];
    let drive = dir.path().join("drive.toml");
    std::fs::write(
        &drive,
        format!("{parts}[propeller]\nformat = \"apc-per3\"\nfiles = [\"PER3_11x7E.dat\"]\nrpm_min = 2000.0\nrpm_max = 12000.0\n"),
    )
    .unwrap();
    let mut s = Page::itu().unwrap();
    let spec: tailless_formats::drive::PropellerSpec = serde_json::from_str(
        r#"{"format": "apc-per3", "files": ["PER3_11x7E.dat"], "rpm_min": 2000, "rpm_max": 12000}"#,
    )
    .unwrap();
    let out = s
        .set_propeller_data(&spec, std::slice::from_ref(&per3))
        .unwrap();
    assert_eq!(out["coverage"]["rpms"][0], 2000.0);
    let cli = cli_throttle_point(drive.to_str().unwrap(), "15");
    let page = s.propulsion(&AT_1000_FT, 15.0, None, Some(0.8)).unwrap();
    same_numbers(&cli, &page, &CIRCUIT);
    // Cut short: refused with the file's name; the map stays.
    let e = s
        .set_propeller_data(&spec, &[per3[..400].to_string()])
        .unwrap_err();
    assert!(e.contains("PER3_11x7E.dat"), "{e}");
    assert_eq!(
        s.propulsion(&AT_1000_FT, 15.0, None, Some(0.8)).unwrap(),
        page
    );
}

#[test]
fn the_headline_static_thrust_is_the_clis() {
    if !f32_core() {
        return;
    }
    let h = Page::itu().unwrap().headline().unwrap();
    let cli = json(&[
        "propulsion",
        "--drive",
        DRIVE,
        "--throttle",
        "1",
        "--airspeed",
        "0",
    ]);
    let s = &h["static_full_throttle"];
    for f in ["thrust_n", "pack_current_a", "prop_rpm"] {
        assert_eq!(s[f], cli[f], "{f}");
    }
}

/// The page's log replay against `tailless estimate`: the same three estimators' scores
/// on the Panasonic HWFET (a discharge CSV, a built-in cell), and the same answers at the
/// end of the PX4 ULog (the vehicle's cell, the log's six cells in series).
#[test]
fn the_log_replay_is_the_clis() {
    if !f32_core() {
        return;
    }
    let s = Page::itu().unwrap();
    let hwfet = "tests/fixtures/battery/pan18650pf_25C_HWFETa_derived.csv";
    let page = s
        .replay(
            &std::fs::read(hwfet).unwrap(),
            "hwfet.csv",
            "panasonic-18650pf",
            None,
            None,
        )
        .unwrap();
    let cli = json(&["estimate", "--cell", "panasonic-18650pf", "--log", hwfet]);
    assert_eq!(page["runs_to_empty"], true);
    for name in ["tailless", "px4", "ardupilot"] {
        assert_eq!(
            page["scores"][name]["mean_abs_time_error_pct"],
            cli["scores"][name]["mean_abs_time_error_pct"],
            "{name}"
        );
    }
    assert!(page["chart"]["time_min"].as_array().unwrap().len() <= 600);

    let ulog = "tests/fixtures/logs/px4_multicopter_esc_status.ulg";
    let page = s
        .replay(
            &std::fs::read(ulog).unwrap(),
            "flight.ulg",
            "li-ion-8000-16c",
            None,
            None,
        )
        .unwrap();
    let cli = json(&["estimate", "--cell", "li-ion-8000-16c", "--log", ulog]);
    assert_eq!(page["series"], 6);
    for name in ["tailless", "px4", "ardupilot"] {
        assert_eq!(
            page["at_end"][name]["remaining_ah"], cli["at_end"][name]["remaining_ah"],
            "{name}"
        );
    }
    // A corrupt log is refused with the reason.
    let err = s
        .replay(b"ULog\x01\x12\x35\x01garbage", "bad.ulg", "", None, None)
        .unwrap_err();
    assert!(err.contains("battery_status"), "{err}");
}
