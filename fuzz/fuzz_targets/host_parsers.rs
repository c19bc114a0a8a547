//! Every parser of outside input on the host — discharge logs, propeller files (APC
//! PER3, UIUC, CSV grids, then the map built from them), cell, drive, mission,
//! budget and aircraft TOML, blade geometries (UIUC, APC PE0, XROTOR decks, then a solver point on
//! what they give), XROTOR output, Xfoil polars and stdout, AVL's FT/ST/FS (strips)/eigenvalue
//! listings and its stdout (mode vectors, C1 setups), thrust-stand logs (Tyto and plain
//! CSV), blade-section families (then a blade reading one) — must answer any text with a value or an error, never a panic. The first byte
//! picks the parser.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use tailless_analyses::propeller::{compare, polar};
use tailless_design::blade::Air;
use tailless_design::blade::family::Family;
use tailless_design::blade::geometry::{Geometry, parse_pe0, parse_uiuc_geometry};
use tailless_design::blade::section::SectionModel;
use tailless_design::definition::Aircraft;
use tailless_formats::bench::BenchLog;
use tailless_formats::cellfile::CellFile;
use tailless_formats::discharge::Discharge;
use tailless_formats::drive::{DriveFile, MotorFile};
use tailless_formats::missionfile;
use tailless_rotor::bemt::Rotor;
use tailless_rotor::sections::rotor_for_style_with;
use tailless_studies::budget::file::Budget;

const FUZZ_DRIVE: &str = "[battery]\ncell = \"li-ion-8000-16c\"\nseries = 6\nparallel = 1\n[motor]\nkv_rpm_per_v = 490.0\nmax_current_a = 44.0\nresistance_ohm = 0.021\n[esc]\nmax_current_a = 60.0\n[wire]\nlength_m = 0.3\ndiameter_m = 0.002\n[propeller]\nformat = \"csv\"\nfiles = [\"p.csv\"]\n";
use tailless_drivers::{avl, xfoil, xrotor};
use tailless_formats::propmap;

/// The blade a fuzzed section family is read along.
const UIUC_GEOMETRY: &str = include_str!("../../tables/propellers/apce_11x7_geom.txt");

/// A geometry that validates must also solve: one point, static and in flight.
fn blade(g: anyhow::Result<Geometry>) {
    if let Ok(g) = g.and_then(Geometry::validated) {
        let r = Rotor::new(g, SectionModel::default());
        let _ = r.point(0.0, 5000.0, &Air::SEA_LEVEL);
        let _ = r.point(15.0, 5000.0, &Air::SEA_LEVEL);
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let text = String::from_utf8_lossy(rest);
    let map = |m: anyhow::Result<propmap::Measured>| {
        if let Ok(m) = m {
            let _ = m.to_map();
        }
    };
    match which % 15 {
        0 => {
            let _ = Discharge::parse(&text, Path::new("log.csv"));
        }
        1 => map(propmap::parse_apc_per3(&text, Path::new("PER3_11x7E.dat"))),
        2 => map(propmap::parse_csv_grid(
            &text,
            Path::new("grid.csv"),
            None,
            None,
        )),
        3 => {
            let (a, b) = text.split_at_checked(text.len() / 2).unwrap_or((&text, ""));
            map(propmap::parse_uiuc(&[
                (a, Path::new("apce_11x7_static_kt0534.txt")),
                (b, Path::new("apce_11x7_kt0535_3003.txt")),
            ]))
        }
        4 => {
            let _ = CellFile::parse(&text, "cell.toml");
        }
        6 => {
            let _ = missionfile::parse(&text, Path::new("mission.toml"));
            let _ = Budget::parse(&text, Path::new("tables/itu-tailless/budget.toml"));
        }
        7 => {
            if let Ok(ac) =
                Aircraft::parse(&text, Path::new("/nonexistent"), Path::new("aircraft.toml"))
            {
                let _ = ac.wing.planform();
            }
        }
        8 => blade(parse_uiuc_geometry(&text, "apce_11x7_geom.txt", 0.2794)),
        9 => blade(parse_pe0(&text, "11x7E-PERF.PE0")),
        10 => blade(xrotor::parse_deck(&text, "p.xrotor").map(|(g, _, _)| g)),
        11 => {
            let _ = xrotor::parse_operating_point(&text, 0.3048);
            let _ = compare::parse_uiuc_reference(&text, "apce_11x7_kt0538_4997.txt");
            if let Ok(p) = tailless_formats::polar::parse_pacc(&text, "x.pol") {
                let _ = polar::fit(&[p]);
            }
            // Xfoil's stdout as the conversation reads it: answer by answer, prompt to prompt.
            let mut rest: &str = &text;
            while let Some(end) = xfoil::prompt_end(rest) {
                let (answer, after) = rest.split_at(end);
                let _ = xfoil::Answer::of(answer);
                rest = after;
            }
        }
        12 => {
            let _ = avl::parse::total_forces(&text);
            let _ = avl::parse::stability(&text);
            let _ = avl::parse::eigenvalues(&text);
            let _ = avl::parse::strips(&text);
            // AVL's stdout: MODE → N's eigenvectors, C1 setups, banner, trailing legs;
            // then the modes named from whatever vectors it gave.
            for listing in avl::parse::mode_vectors(&text) {
                let modes = avl::modes::named(listing.iter().map(|&(re, im, m)| (re, im, Some(m))));
                let _ = avl::modes::eigenvalues(&modes);
            }
            let _ = avl::parse::c1_setups(&text);
            let _ = avl::parse::version(&text);
            let _ = avl::parse::trailing_legs(&text);
        }
        13 => {
            let _ = BenchLog::parse(&text, Path::new("bench.csv"));
        }
        14 => {
            // A section family, then a blade reading it along its radius.
            if let Ok(f) = Family::parse_csv(&text, "family.csv") {
                let g = parse_uiuc_geometry(UIUC_GEOMETRY, "apce_11x7_geom.txt", 0.2794);
                if let Ok(g) = g.and_then(Geometry::validated) {
                    let (r, _) = rotor_for_style_with(g, "apce", std::sync::Arc::new(f));
                    let _ = r.point(0.0, 5000.0, &Air::SEA_LEVEL);
                    let _ = r.point(15.0, 5000.0, &Air::SEA_LEVEL);
                }
            }
        }
        _ => {
            if let Ok(d) = toml::from_str::<DriveFile>(&text) {
                let _ = d.build(Path::new("/nonexistent"));
            }
            // A motor file (`tailless motor fit`'s) over a drive it is read into.
            if let Ok(m) = toml::from_str::<MotorFile>(&text)
                && let Ok(d) = toml::from_str::<DriveFile>(FUZZ_DRIVE)
            {
                let _ = d.with_motor(&m).build(Path::new("/nonexistent"));
            }
        }
    }
});
