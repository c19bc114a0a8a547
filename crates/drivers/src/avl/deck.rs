//! The `.avl` geometry deck of an aircraft's wing: one surface, `YDUPLICATE` about the
//! x–z plane, an AVL section at every wing-section boundary and at every control's ends
//! (AVL's controls run between sections), airfoils as `AFILE`s written beside the deck,
//! reference area, chord and span from the planform and Xref at the CG.
//!
//! An elevon is two AVL controls on the same hinge: `elevon` (pitch, `SgnDup` +1: both
//! sides alike) and `aileron` (roll, `SgnDup` −1) — the deflections add on each side.

use std::fmt::Write as _;
use tailless_design::geometry::airfoil::Airfoil;
use tailless_design::geometry::wing::{ControlKind, Wing};

/// A deck and the airfoil files it names: (file name, Selig-format text).
#[derive(Debug, Clone)]
pub struct Deck {
    pub avl: String,
    pub airfoils: Vec<(String, String)>,
}

/// Vortices per AVL strip (chordwise) and strips per half-span (spanwise), cosine-spaced
/// both ways. AVL's work grows with the cube of their product (its influence matrix is
/// factored every case), so a design study takes a coarser lattice than a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Lattice {
    pub chordwise: u32,
    pub spanwise: u32,
}

impl Lattice {
    /// What `tailless tables` uses: 12 × 26 on the half-span.
    pub const TABLES: Lattice = Lattice {
        chordwise: 12,
        spanwise: 26,
    };

    /// Within AVL's limits for one surface (NVMAX 5000 vortices here, counting both sides).
    pub fn check(&self) -> Result<(), String> {
        let ok = (2..=40).contains(&self.chordwise)
            && (4..=100).contains(&self.spanwise)
            && 2 * self.chordwise * self.spanwise <= 5000;
        if ok {
            Ok(())
        } else {
            Err(format!(
                "AVL lattice {} × {}: chordwise 2..40, spanwise 4..100, 2·chordwise·spanwise ≤ 5000",
                self.chordwise, self.spanwise
            ))
        }
    }
}

/// AVL's name and `SgnDup` for each control a kind stands for.
fn avl_controls(kind: ControlKind) -> &'static [(&'static str, f64)] {
    match kind {
        ControlKind::Elevon => &[("elevon", 1.0), ("aileron", -1.0)],
        ControlKind::Aileron => &[("aileron", -1.0)],
        ControlKind::Flap => &[("flap", 1.0)],
        ControlKind::Slat => &[("slat", 1.0)],
    }
}

/// Selig format: name, then upper surface TE → LE, lower LE → TE.
pub fn selig(a: &Airfoil) -> String {
    let mut s = format!("{}\n", a.name);
    for &(x, y) in a.upper.iter().rev() {
        let _ = writeln!(s, "{x:.6} {y:.6}");
    }
    for &(x, y) in a.lower.iter().skip(1) {
        let _ = writeln!(s, "{x:.6} {y:.6}");
    }
    s
}

fn file_name(a: &Airfoil, k: usize) -> String {
    let stem: String = a
        .name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .take(24)
        .collect();
    format!("af{k}_{stem}.dat")
}

/// The deck for `wing` with the moment reference at `cg_m` and the planform's
/// reference area (m²), chord (m) and span (m), on `lattice`.
pub fn deck(
    title: &str,
    wing: &Wing,
    cg_m: [f64; 3],
    [sref, cref, bref]: [f64; 3],
    lattice: Lattice,
) -> Deck {
    let mut airfoils: Vec<(String, String, String)> = vec![]; // (name, file, text)
    let mut afile = |a: &Airfoil| -> String {
        let text = selig(a);
        if let Some(f) = airfoils.iter().find(|f| f.2 == text) {
            return f.1.clone();
        }
        let f = file_name(a, airfoils.len());
        airfoils.push((a.name.clone(), f.clone(), text));
        f
    };
    let mut d = String::new();
    let _ = writeln!(d, "{}", title.chars().take(78).collect::<String>());
    let _ = writeln!(d, "#Mach\n0.0\n#IYsym   IZsym   Zsym\n 0       0       0.0");
    let _ = writeln!(
        d,
        "#Sref      Cref      Bref\n{sref:.6}  {cref:.6}  {bref:.6}"
    );
    let _ = writeln!(
        d,
        "#Xref      Yref      Zref\n{:.6}  0.0  {:.6}",
        cg_m[0], cg_m[2]
    );
    let _ = writeln!(d, "#CDp\n0.0\n#");
    let _ = writeln!(
        d,
        "SURFACE\nWing\n#Nchord  Cspace   Nspan  Sspace\n{:<8} 1.0      {:<6} 1.0\n#\nYDUPLICATE\n0.0\n#\nANGLE\n0.0\n#",
        lattice.chordwise, lattice.spanwise
    );
    for s in &wing.sections {
        // Stations along this section: its ends and every control's ends.
        let mut etas = vec![0.0, 1.0];
        for c in &s.controls {
            etas.push(c.span_start);
            etas.push(c.span_end);
        }
        etas.sort_by(f64::total_cmp);
        etas.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let is_first = std::ptr::eq(s, &wing.sections[0]);
        for &eta in etas.iter().skip(usize::from(!is_first)) {
            let le = s.le_at(eta);
            let chord = s.chord_at(eta);
            let twist = s.root_twist_rad + (s.tip_twist_rad - s.root_twist_rad) * eta;
            let foil = if eta < 0.5 {
                &s.root_airfoil
            } else {
                &s.tip_airfoil
            };
            let _ = writeln!(
                d,
                "SECTION\n#Xle      Yle       Zle     Chord     Ainc\n{:.6}  {:.6}  {:.6}  {chord:.6}  {:.4}\nAFILE\n{}",
                le[0],
                le[1],
                le[2],
                twist.to_degrees(),
                afile(foil)
            );
            for c in &s.controls {
                if eta < c.span_start - 1e-9 || eta > c.span_end + 1e-9 {
                    continue;
                }
                let t = ((eta - c.span_start) / (c.span_end - c.span_start)).clamp(0.0, 1.0);
                let ratio = c.root_chord_ratio + (c.tip_chord_ratio - c.root_chord_ratio) * t;
                for &(name, sgn) in avl_controls(c.kind) {
                    let _ = writeln!(
                        d,
                        "CONTROL\n#name  gain  Xhinge  XYZhvec  SgnDup\n{name}  1.0  {:.4}  0.0 0.0 0.0  {sgn:.1}",
                        1.0 - ratio
                    );
                }
            }
        }
    }
    Deck {
        avl: d,
        airfoils: airfoils.into_iter().map(|(_, f, t)| (f, t)).collect(),
    }
}
