//! The first module flies the ITU mission from `wasm/src/itu_mission.bin` without a file
//! reader; it must be the mission bundle this module makes of the mission file, byte for
//! byte (`TAILLESS_BLESS=1` rewrites it after a change to the file).

#[test]
fn the_first_modules_itu_mission_is_the_mission_files() {
    let toml = include_str!("../../../tables/itu-tailless/mission.toml");
    let Ok(bytes) = tailless_wasm_tools::workshop::mission_bundle(toml) else {
        panic!("the ITU mission file did not read")
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../src/itu_mission.bin");
    if std::env::var_os("TAILLESS_BLESS").is_some() {
        std::fs::write(path, &bytes).unwrap();
    }
    let want = std::fs::read(path).unwrap_or_default();
    assert!(
        bytes == want,
        "wasm/src/itu_mission.bin is not the mission file's: TAILLESS_BLESS=1 to rewrite"
    );
}
