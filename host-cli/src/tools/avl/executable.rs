//! The `avl` executable: one process for a batch, OPER commands on stdin, and for each
//! case its `FT`, `ST` and `FS` listings (and `MODE`'s eigenvalues) written to files and
//! parsed. Controls are addressed as AVL numbers them: in order of first appearance in
//! the deck (`d1`, `d2`, …).

use super::{Batch, Case, Solution, parse};
use crate::tools::Program;
use anyhow::Result;
use std::fmt::Write as _;
use std::path::Path;

/// The deck's control names in AVL's order.
fn control_names(deck: &str) -> Vec<String> {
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

/// The stdin script for the batch.
pub fn script(deck_file: &str, mass: Option<&str>, controls: &[String], cases: &[Case]) -> String {
    let mut s = format!("load {deck_file}\n");
    if let Some(m) = mass {
        let _ = writeln!(s, "mass {m}\nmset 0");
    }
    for (k, c) in cases.iter().enumerate() {
        let _ = writeln!(s, "oper");
        // C1: level/banked trim setup — velocity, density, bank — then back to OPER.
        let _ = writeln!(
            s,
            "c1\nv {}\nd {}\nb {}\n",
            c.velocity, c.density, c.bank_deg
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

fn read_case(dir: &Path, k: usize, eigen: bool) -> Result<Solution> {
    let read = |suffix: &str| std::fs::read_to_string(dir.join(format!("case{k}_{suffix}.txt")));
    let ft_text = read("ft")?;
    let ft = parse::total_forces(&ft_text)?;
    let (mut derivatives, xnp) = parse::stability(&read("st")?)?;
    // optvl's names for the two the commands report, beside AVL's own.
    for (avl_name, name) in [("CLa", "dCL/dalpha"), ("Cma", "dCm/dalpha")] {
        if let Some(&v) = derivatives.get(avl_name) {
            derivatives.insert(name.into(), v);
        }
    }
    let strips = parse::strips(&read("fs")?)?;
    let eigenvalues = if eigen {
        parse::eigenvalues(&read("eig")?)?
    } else {
        vec![]
    };
    let cref = derivatives.get("Cref").copied().unwrap_or(f64::NAN);
    let xref = derivatives.get("Xref").copied().unwrap_or(f64::NAN);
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
        derivatives,
        strips,
        eigenvalues,
    })
}

pub fn run(
    avl: &Program,
    dir: &Path,
    deck: &str,
    mass: Option<&str>,
    cases: &[Case],
) -> Result<Batch> {
    let deck_text = std::fs::read_to_string(dir.join(deck))?;
    let controls = control_names(&deck_text);
    for k in 0..cases.len() {
        for suffix in ["ft", "st", "fs", "eig"] {
            // AVL asks before overwriting a file, which would derail the script.
            let _ = std::fs::remove_file(dir.join(format!("case{k}_{suffix}.txt")));
        }
    }
    avl.session(dir, "avl", &script(deck, mass, &controls, cases))?;
    let results = cases
        .iter()
        .enumerate()
        .map(|(k, c)| read_case(dir, k, c.eigen).map_err(|e| format!("{e:#}")))
        .collect();
    Ok(Batch {
        results,
        backend: format!("avl executable {}", avl.executable.display()),
        work_dir: dir.to_path_buf(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_in_deck_order_and_the_trim_script() {
        let deck = include_str!("../../../tests/fixtures/avl/itu_tailless.avl");
        let names = control_names(deck);
        assert_eq!(names, ["elevon", "aileron"]);
        let s = script(
            "itu_tailless.avl",
            Some("itu_tailless.mass"),
            &names,
            &[Case::trim("t", 25.0, 1.19, 0.2627, true)],
        );
        // The fixture's own command file sets up the same case this way.
        assert!(s.starts_with(
            "load itu_tailless.avl\nmass itu_tailless.mass\nmset 0\noper\nc1\nv 25\nd 1.19\nb 0\n\n"
        ));
        assert!(s.contains("a c 0.2627\nd1 pm 0\nd2 rm 0\nx\nx\nft case0_ft.txt\n"));
        assert!(s.contains("mode\nn\nw\ncase0_eig.txt\n") && s.ends_with("quit\n"));
    }
}
