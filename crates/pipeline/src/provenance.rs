//! `provenance.toml`: which programs, inputs (by hash) and settings made a bundle.

use super::{Drive, Geometry, POLAR_REYNOLDS, STALL_ALTITUDES_M, Settings, hash};
use anyhow::Result;
use std::fmt::Write as _;
use tailless_design::definition::Aircraft;
use tailless_drivers::avl::Input;

pub fn text(
    s: &Settings,
    ac: &Aircraft,
    drive: &Drive,
    g: &Geometry,
    avl_backend: &str,
    xfoil: &str,
) -> Result<String> {
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let mut t = String::new();
    let _ = writeln!(t, "# How {}'s bundle was made (tailless tables).", ac.name);
    // Read back by whatever flies the bundle beside it, to call the vehicle by its name.
    let _ = writeln!(t, "aircraft_name = {:?}", ac.name);
    let _ = writeln!(t, "tailless_version = \"{}\"", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(t, "generated_unix_s = {now}");
    let _ = writeln!(
        t,
        "command = \"tailless tables {} -o {}\"",
        ac.origin.display(),
        s.out.display()
    );
    let _ = writeln!(t, "\n[tools]");
    let _ = writeln!(t, "xfoil = \"{xfoil}\"");
    let _ = writeln!(t, "avl = \"{avl_backend}\"");
    let _ = writeln!(t, "\n[inputs]  # FNV-1a 64 of each input");
    let _ = writeln!(
        t,
        "aircraft = {{ path = \"{}\", hash = \"{}\" }}",
        ac.origin.display(),
        hash(&[&ac.text])
    );
    let _ = writeln!(
        t,
        "avl_deck = {{ path = \"work/avl/{}\", hash = \"{}\" }}",
        Input::DECK_FILE,
        hash(&[&g.prep.input.deck.avl])
    );
    let _ = writeln!(
        t,
        "avl_mass = {{ path = \"work/avl/{}\", hash = \"{}\" }}",
        Input::MASS_FILE,
        hash(&[g.prep.input.mass.as_deref().unwrap_or_default()])
    );
    let _ = writeln!(
        t,
        "drive = {{ path = \"{}\", hash = \"{}\" }}",
        drive.origin.display(),
        hash(&[&drive.text])
    );
    let _ = writeln!(
        t,
        "\n[settings]\nreference_altitude_m = {}\nlaminar_fraction = {}\nextra_cd0 = {}\nstall_reynolds = \"{:?}\"\npolar_reynolds = {:?}\nstall_altitudes_m = {:?}\ncold_day_offset_k = {:?}",
        s.reference_altitude_m,
        s.laminar_fraction,
        s.extra_cd0,
        s.stall_reynolds,
        POLAR_REYNOLDS,
        STALL_ALTITUDES_M,
        crate::COLD_DAY_OFFSET_K
    );
    Ok(t)
}
