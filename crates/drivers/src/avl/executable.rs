//! The `avl` executable: one process for a batch, OPER commands on stdin, and for each
//! case its `FT`, `ST` and `FS` listings (and `MODE`'s eigenvalues) written to files and
//! parsed. Controls are addressed as AVL numbers them: in order of first appearance in
//! the deck (`d1`, `d2`, …).
//!
//! Plotting is switched off first (the stock program aborts at MODE → N without a
//! display); the trailing-leg forces are pinned on (AVL's default, toggled only where a
//! probe finds a build that has them off); C1 sets bank, then density, then velocity
//! last (setting the density or the bank keeps CL and moves V); and each case's C1 setup,
//! as AVL printed it, is checked against the case asked.

use super::{Batch, Case, Identity, Solution, derivatives, modes, parse};
use crate::{PLOTTING_OFF, Program};
use anyhow::{Context, Result, anyhow};
use std::fmt::Write as _;
use std::path::Path;

/// OPER → options → toggle the trailing-leg forces → back to the main menu.
const TOGGLE_TRAILING_LEGS: &str = "oper\no\nt\n\n\n";

/// The deck's control names in AVL's order.
pub fn control_names(deck: &str) -> Vec<String> {
    let mut names: Vec<String> = vec![];
    let mut lines = deck.lines().map(str::trim).filter(|l| !l.starts_with('#'));
    while let Some(l) = lines.next() {
        if l.eq_ignore_ascii_case("CONTROL")
            && let Some(name) = lines.next().and_then(|n| n.split_whitespace().next())
            && !names.iter().any(|n| n == name)
        {
            names.push(name.to_string());
        }
    }
    names
}

/// Asks the executable its version and trailing-leg default: load the deck, toggle the
/// setting once and read what it says it became.
pub fn identify(avl: &Program, dir: &Path, deck_file: &str) -> Result<Identity> {
    let script = format!("{PLOTTING_OFF}load {deck_file}\n{TOGGLE_TRAILING_LEGS}quit\n");
    let run = avl.session(dir, "avl_probe", &script)?;
    let out = std::fs::read_to_string(&run.stdout_path).unwrap_or_default();
    if let Some(f) = run.failure("AVL") {
        return Err(anyhow!("{f} (probe session, in {})", dir.display()));
    }
    let version = parse::version(&out).unwrap_or_else(|| "(version not printed)".into());
    Ok(Identity {
        name: format!("AVL {version} executable {}", avl.executable.display()),
        precision: super::EXECUTABLE_PRECISION,
        // The probe's toggle reports the opposite of the default.
        trailing_legs_default: parse::trailing_legs(&out).map(|after| !after),
    })
}

/// The stdin script for the batch.
pub fn script(
    deck_file: &str,
    mass: Option<&str>,
    controls: &[String],
    cases: &[Case],
    id: &Identity,
) -> String {
    let mut s = format!("{PLOTTING_OFF}load {deck_file}\n");
    if let Some(m) = mass {
        let _ = writeln!(s, "mass {m}\nmset 0");
    }
    if id.trailing_legs_default == Some(false) {
        s.push_str(TOGGLE_TRAILING_LEGS);
    }
    for (k, c) in cases.iter().enumerate() {
        let _ = writeln!(s, "oper");
        // C1: level/banked trim setup, then back to OPER. Bank and density first: each
        // keeps CL and moves V, so the velocity is set last.
        let _ = writeln!(
            s,
            "c1\nb {}\nd {}\nv {}\n",
            c.bank_deg, c.density, c.velocity
        );
        let d = |name: &str| controls.iter().position(|n| n == name).map(|i| i + 1);
        match c.kind {
            "trim" => {
                let _ = writeln!(s, "a c {}", c.cl.unwrap_or(0.0));
                if let Some(i) = d("elevon") {
                    let _ = writeln!(s, "d{i} pm 0");
                }
                if let Some(i) = d("aileron") {
                    let _ = writeln!(s, "d{i} rm 0");
                }
                if c.bank_deg != 0.0 {
                    let _ = writeln!(s, "b ym 0");
                }
            }
            _ => {
                let _ = writeln!(s, "a a {}", c.alpha_deg.unwrap_or(0.0));
                for (i, name) in controls.iter().enumerate() {
                    let v = c.controls.get(name).copied().unwrap_or(0.0);
                    let _ = writeln!(s, "d{} d{} {v}", i + 1, i + 1);
                }
            }
        }
        // Twice, as AVL's own trim examples do: the second pass converges the trim.
        let _ = writeln!(
            s,
            "x\nx\nft case{k}_ft.txt\nst case{k}_st.txt\nfs case{k}_fs.txt\n"
        );
        if c.eigen {
            let _ = writeln!(s, "mode\nn\nw\ncase{k}_eig.txt\n");
        }
    }
    s.push_str("quit\n");
    s
}

/// Case `k`'s files, parsed; `vectors` is its MODE listing from stdout when it asked for
/// eigenvalues.
fn read_case(
    dir: &Path,
    k: usize,
    eigen: bool,
    controls: &[String],
    vectors: Option<&Vec<parse::ModeVector>>,
) -> Result<Solution> {
    let read = |suffix: &str| {
        let path = dir.join(format!("case{k}_{suffix}.txt"));
        std::fs::read_to_string(&path).with_context(|| format!("AVL wrote no {}", path.display()))
    };
    let ft_text = read("ft")?;
    let ft = parse::total_forces(&ft_text)?;
    let (listing, xnp) = parse::stability(&read("st")?)?;
    let strips = parse::strips(&read("fs")?)?;
    let modes = if eigen {
        let values = parse::eigenvalues(&read("eig")?)?;
        // The file's digits; stdout's vectors (same order, fewer digits) say which mode.
        let vectors = vectors.filter(|v| v.len() == values.len());
        modes::named(
            values
                .iter()
                .enumerate()
                .map(|(i, &(re, im))| (re, im, vectors.and_then(|v| v.get(i)).map(|m| m.2))),
        )
    } else {
        vec![]
    };
    let cref = listing.get("Cref").copied().unwrap_or(f64::NAN);
    let xref = listing.get("Xref").copied().unwrap_or(f64::NAN);
    Ok(Solution {
        alpha_deg: ft.alpha_deg,
        beta_deg: parse::pairs(&ft_text).get("Beta").copied().unwrap_or(0.0),
        cl: ft.cl,
        cdi: ft.cdi,
        cdff: ft.cdff,
        cm: ft.cm,
        e: ft.e,
        controls: ft.controls,
        xnp_m: xnp,
        static_margin: (xnp - xref) / cref,
        derivatives: derivatives::from_listing(&listing, controls),
        strips,
        eigenvalues: modes::eigenvalues(&modes),
        modes,
    })
}

/// Whether AVL's printed C1 setup (4 significant figures) is the case asked.
fn setup_matches(printed: (f64, f64), c: &Case) -> bool {
    let near = |p: f64, want: f64| (p - want).abs() <= 5e-4 * want.abs() + 5e-3;
    near(printed.0, c.velocity) && near(printed.1, c.density)
}

pub fn run(
    avl: &Program,
    id: &Identity,
    dir: &Path,
    deck: &str,
    mass: Option<&str>,
    controls: &[String],
    cases: &[Case],
) -> Result<Batch> {
    // AVL asks before overwriting a file, which would derail the script, and an old file
    // would be read as this run's answer.
    crate::remove_stale(dir, |name| {
        name.strip_prefix("case").is_some_and(|rest| {
            ["_ft.txt", "_st.txt", "_fs.txt", "_eig.txt"]
                .iter()
                .any(|suffix| rest.ends_with(suffix))
        })
    })?;
    let run = avl.session(dir, "avl", &script(deck, mass, controls, cases, id))?;
    let stdout =
        String::from_utf8_lossy(&std::fs::read(&run.stdout_path).unwrap_or_default()).into_owned();
    let failure = run.failure("AVL");
    let setups = parse::c1_setups(&stdout);
    let listings = parse::mode_vectors(&stdout);
    let mut eigen_cases = 0;
    let results = cases
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let vectors = c.eigen.then(|| listings.get(eigen_cases)).flatten();
            eigen_cases += usize::from(c.eigen);
            if let Some(&printed) = setups.get(k)
                && !setup_matches(printed, c)
            {
                return Err(format!(
                    "AVL set up V {} m/s, ρ {} kg/m³ where V {} m/s, ρ {} kg/m³ was asked (C1)",
                    printed.0, printed.1, c.velocity, c.density
                ));
            }
            read_case(dir, k, c.eigen, controls, vectors).map_err(|e| match &failure {
                Some(f) => format!("{e:#} ({f})"),
                None => format!("{e:#}"),
            })
        })
        .collect::<Vec<_>>();
    // Nothing came back and the program failed: the first case says what is missing, and
    // with what the program said last.
    if failure.is_some()
        && let Some(Err(first)) = results.first()
        && results.iter().all(Result::is_err)
    {
        return Err(anyhow!("{first}; its files are in {}", dir.display()));
    }
    Ok(Batch {
        results,
        backend: id.name.clone(),
        precision: id.precision,
        work_dir: dir.to_path_buf(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_in_deck_order_and_the_trim_script() {
        let deck = include_str!("../../../../host-cli/tests/fixtures/avl/itu_tailless.avl");
        let names = control_names(deck);
        assert_eq!(names, ["elevon", "aileron"]);
        let id = Identity {
            name: "AVL".into(),
            precision: "single",
            trailing_legs_default: Some(true),
        };
        let s = script(
            "itu_tailless.avl",
            Some("itu_tailless.mass"),
            &names,
            &[Case::trim("t", 25.0, 1.19, 0.2627, true)],
            &id,
        );
        // Plotting off, then the setup the fixture's own command file makes, with the
        // velocity set after the density.
        assert!(s.starts_with(
            "plop\ng\n\nload itu_tailless.avl\nmass itu_tailless.mass\nmset 0\noper\nc1\nb 0\nd 1.19\nv 25\n\n"
        ));
        let off = Identity {
            trailing_legs_default: Some(false),
            ..id
        };
        let s2 = script("a.avl", None, &names, &[], &off);
        // AVL's printed setup must be the case asked: V moved by a late `d` is caught.
        let c = Case::trim("t", 20.0, 0.7, 0.4, false);
        assert!(setup_matches((20.0, 0.7), &c) && setup_matches((19.99, 0.7), &c));
        assert!(!setup_matches((26.46, 0.7), &c));
        assert_eq!(s2, "plop\ng\n\nload a.avl\noper\no\nt\n\n\nquit\n");
        assert!(s.contains("a c 0.2627\nd1 pm 0\nd2 rm 0\nx\nx\nft case0_ft.txt\n"));
        assert!(s.contains("mode\nn\nw\ncase0_eig.txt\n") && s.ends_with("quit\n"));
    }
}
