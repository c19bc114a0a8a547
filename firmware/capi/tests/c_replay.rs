//! The C ABI as C and C++ see it: the replay program (gcc, linked to the staticlib cargo
//! built for this test) against the Rust replay, bit for bit; the header compiles as C11
//! and as C++17 (the integration sketch); and the calls' errors.

use std::path::{Path, PathBuf};
use std::process::Command;
use tailless_capi::*;
use tailless_core::vehicle::VehicleStore;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn root(p: &str) -> PathBuf {
    Path::new(ROOT).join(p)
}

/// The staticlib cargo built for this test: the newest of `deps/libtailless_capi-*.a`
/// (what `cargo test` writes) and `libtailless_capi.a` (what `cargo build` writes, which
/// may be older).
fn staticlib() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let profile = deps.parent().unwrap();
    let mut found: Vec<PathBuf> = std::fs::read_dir(deps)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("libtailless_capi-") && n.ends_with(".a"))
        })
        .collect();
    found.push(profile.join("libtailless_capi.a"));
    let newest = found
        .into_iter()
        .filter_map(|p| Some((std::fs::metadata(&p).ok()?.modified().ok()?, p)))
        .max()
        .map(|(_, p)| p);
    newest.expect("cargo builds the staticlib with the rlib")
}

fn gcc(args: &[&str], compiler: &str) {
    let out = Command::new(compiler).args(args).output().expect(compiler);
    assert!(
        out.status.success(),
        "{compiler} {args:?}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Every sample of the ArduPilot log (firmware/data/, 980 at 10 Hz) through the C program
/// and through the core directly: the same bits in every field printed, every line.
/// The f64 core's state does not fit the header's storage: its calls refuse.
fn f64_core_refuses() -> bool {
    if STATE_FITS {
        return false;
    }
    let mut v = Box::new(TaillessVehicle {
        opaque: [0; TAILLESS_VEHICLE_SIZE],
    });
    // SAFETY: live storage of the documented size.
    let s = unsafe { tailless_vehicle_load(&mut *v, b"x".as_ptr(), 1) };
    assert_eq!(s, TaillessStatus::BuildUnsupported);
    true
}

#[test]
fn the_c_replay_matches_rust_bit_for_bit() {
    if f64_core_refuses() {
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("c_replay");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("replay");
    let inc = root("firmware/capi/include");
    gcc(
        &[
            "-std=c11",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-I",
            inc.to_str().unwrap(),
            root("firmware/capi/c/replay.c").to_str().unwrap(),
            staticlib().to_str().unwrap(),
            "-lm",
            "-lpthread",
            "-ldl",
            "-o",
            exe.to_str().unwrap(),
        ],
        "gcc",
    );
    let bundle = root("tables/itu-tailless/bundle.bin");
    let log = root("firmware/data/ardupilot_copter_bat.csv");
    let out = Command::new(&exe)
        .args([bundle.to_str().unwrap(), log.to_str().unwrap(), "6", "1"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let c = String::from_utf8(out.stdout).unwrap();

    let mut store = Box::new(VehicleStore::new());
    store.load(&std::fs::read(&bundle).unwrap()).unwrap();
    let mut est = estimator_for(&store, 6, 1).unwrap();
    let text = std::fs::read_to_string(&log).unwrap();
    let rust: Vec<String> = samples(&text)
        .enumerate()
        .map(|(k, m)| replay_line(k, est.update(&m)).to_string())
        .collect();
    assert_eq!(rust.len(), 980);
    let c: Vec<&str> = c.lines().collect();
    assert_eq!(c.len(), rust.len());
    for (k, (a, b)) in c.iter().zip(&rust).enumerate() {
        assert_eq!(a, b, "sample {k}: C against Rust");
    }
    // Not a replay of constants: the charge counted grows, the state of charge falls.
    let soc = |line: &str| u32::from_str_radix(line.split(' ').nth(3).unwrap(), 16).unwrap();
    assert!(f32::from_bits(soc(c[979])) < f32::from_bits(soc(c[0])) - 0.01);
}

#[test]
fn the_header_compiles_as_cpp_with_the_integration_sketch() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cpp");
    std::fs::create_dir_all(&dir).unwrap();
    let inc = root("firmware/capi/include");
    gcc(
        &[
            "-std=c++17",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-I",
            inc.to_str().unwrap(),
            "-c",
            root("firmware/capi/c/autopilot_module.cpp")
                .to_str()
                .unwrap(),
            "-o",
            dir.join("autopilot_module.o").to_str().unwrap(),
        ],
        "g++",
    );
}

#[test]
fn bad_calls_are_status_codes() {
    if f64_core_refuses() {
        return;
    }
    let mut vehicle = Box::new(TaillessVehicle {
        opaque: [0; TAILLESS_VEHICLE_SIZE],
    });
    let mut est = Box::new(TaillessEstimator {
        opaque: [0; TAILLESS_ESTIMATOR_SIZE],
    });
    let bundle = std::fs::read(root("tables/itu-tailless/bundle.bin")).unwrap();
    // SAFETY: every pointer below is to live storage of the documented size, or null.
    unsafe {
        assert_eq!(
            tailless_vehicle_load(std::ptr::null_mut(), bundle.as_ptr(), bundle.len()),
            TaillessStatus::NullPointer
        );
        let mut corrupt = bundle.clone();
        let mid = corrupt.len() / 2;
        corrupt[mid] ^= 1;
        assert_eq!(
            tailless_vehicle_load(&mut *vehicle, corrupt.as_ptr(), corrupt.len()),
            TaillessStatus::BundleChecksum
        );
        // A failed load leaves no vehicle to make an estimator from.
        assert_eq!(
            tailless_estimator_init(&mut *est, &*vehicle, 0, 0),
            TaillessStatus::VehicleNotLoaded
        );
        assert_eq!(
            tailless_vehicle_load(&mut *vehicle, b"nope".as_ptr(), 4),
            TaillessStatus::BundleBadMagic
        );
        assert_eq!(
            tailless_vehicle_load(&mut *vehicle, bundle.as_ptr(), 40),
            TaillessStatus::BundleTruncated
        );
        assert_eq!(
            tailless_vehicle_load(&mut *vehicle, bundle.as_ptr(), bundle.len()),
            TaillessStatus::Ok
        );
        assert_eq!(
            tailless_estimator_init(&mut *est, &*vehicle, 40, 1),
            TaillessStatus::PackInvalid
        );
        assert_eq!(
            tailless_estimator_init(&mut *est, &*vehicle, 0, 0),
            TaillessStatus::Ok
        );
        let m = TaillessMeasurement::new(0.0, f32::NAN, 3.0, 288.0);
        let mut e = std::mem::MaybeUninit::<TaillessEstimate>::uninit();
        assert_eq!(
            tailless_estimator_update(&mut *est, &m, e.as_mut_ptr()),
            TaillessStatus::Ok
        );
        assert_eq!(e.assume_init().flags, TAILLESS_FLAG_NON_FINITE_INPUT);
        assert_eq!(
            tailless_estimator_update(&mut *est, &m, std::ptr::null_mut()),
            TaillessStatus::NullPointer
        );
    }
    assert!(tailless_estimator_size() <= TAILLESS_ESTIMATOR_SIZE);
    assert!(tailless_vehicle_size() <= TAILLESS_VEHICLE_SIZE);
}

/// The committed header is cbindgen's output for the source as it is (CI runs cbindgen
/// and diffs; this checks the parts a stale header would get wrong without it).
#[test]
fn the_header_states_the_sizes_of_the_source() {
    let h = std::fs::read_to_string(root("firmware/capi/include/tailless.h")).unwrap();
    assert!(h.contains(&format!(
        "#define TAILLESS_VEHICLE_SIZE {TAILLESS_VEHICLE_SIZE}"
    )));
    assert!(h.contains(&format!(
        "#define TAILLESS_ESTIMATOR_SIZE {TAILLESS_ESTIMATOR_SIZE}"
    )));
    for f in [
        "tailless_vehicle_load",
        "tailless_estimator_init",
        "tailless_estimator_update",
    ] {
        assert!(h.contains(&format!("{f}(")), "{f}");
    }
}
