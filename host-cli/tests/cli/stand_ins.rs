//! Stand-ins for the stock AVL 3.40 and XROTOR 7.55 executables, behaving as the
//! recordings of the real programs (`tests/fixtures/*-sessions/`) show them:
//!
//! - without a display they abort at XROTOR's `rpm` and AVL's MODE → `N`, printing
//!   `Cannot open display...aborting` and exiting 1, unless plotting was switched off
//!   first (`plop`, `g`, an empty line);
//! - asked to `writ` over an existing file, XROTOR prompts `Overwrite / Append / New
//!   file ?` and takes the script's next line as the answer (then asks again, and takes
//!   one more);
//! - AVL's forces include the trailing vortex legs unless its options' `T` toggled them
//!   off (the stand-in can start either way), which changes its lateral derivatives and
//!   eigenvalues (the answers are the AVL fixture's, or optvl's with `LTRFORCE` off);
//! - AVL's C1 keeps CL and moves the velocity when the density or the bank is set.
//!
//! Their answers are the real programs' fixture listings, with the speed and RPM of the
//! point asked written into XROTOR's.

use super::fixture;
use std::path::{Path, PathBuf};

/// How a stand-in build behaves.
#[derive(Debug, Clone, Copy)]
pub struct Build {
    /// Seconds to sleep before reading stdin (for timeouts).
    pub delay_s: u32,
    /// Whether `plop` → `g` can switch plotting off (a build whose plot library cannot
    /// be told so always needs a display).
    pub plotting_can_be_off: bool,
    /// False for a build without plotting at all: it never opens a window (and answers
    /// `plop` with "not recognized").
    pub needs_display: bool,
    /// AVL only: whether the trailing-leg forces are on at start (stock AVL: on).
    pub trailing_legs: bool,
    /// XROTOR only: answer every point with the fixture's 10 m/s, 5000 RPM, whatever
    /// was asked.
    pub ignores_the_point: bool,
}

impl Default for Build {
    fn default() -> Self {
        Build {
            delay_s: 0,
            plotting_can_be_off: true,
            needs_display: true,
            trailing_legs: true,
            ignores_the_point: false,
        }
    }
}

impl Build {
    /// A build whose plotting cannot be switched off: it always needs a display.
    pub fn always_plotting() -> Self {
        Build {
            plotting_can_be_off: false,
            ..Default::default()
        }
    }

    /// A build without plotting at all: never a window, `plop` not recognized.
    pub fn without_plotting() -> Self {
        Build {
            needs_display: false,
            ..Default::default()
        }
    }
}

/// The shell shared by both: lower-cased command and argument, plotting options.
const PRELUDE: &str = r#"
graphics=$needs
plop=
lower() { printf '%s' "$1" | tr 'A-Z' 'a-z'; }
"#;

fn plop_block(b: Build) -> &'static str {
    if b.plotting_can_be_off && b.needs_display {
        r#"
  if [ -n "$plop" ]; then
    case "$cmd" in
      g) if [ "$graphics" = T ]; then graphics=F; else graphics=T; fi
         echo "  G raphics-enable flag         $graphics";;
      "") plop=;;
    esac
    continue
  fi
  if [ "$cmd" = plop ]; then plop=1; echo "  G raphics-enable flag         $graphics"; continue; fi
"#
    } else {
        r#"
  if [ "$cmd" = plop ]; then echo " PLOP command not recognized."; continue; fi
"#
    }
}

/// A stand-in `xrotor`.
pub fn xrotor(dir: &Path, b: Build) -> PathBuf {
    let op = fixture("xrotor/op_v10_rpm5000.txt").display().to_string();
    let failed = fixture("xrotor/static_v0_attempt_rpm6000.txt")
        .display()
        .to_string();
    let write = if b.ignores_the_point {
        format!("cp '{op}' \"$1\"")
    } else {
        // The fixture's answer, re-labelled with the speed and RPM asked (3 decimals, as
        // XROTOR prints them).
        format!(
            r#"if [ "$v" = "0.01" ]; then cp '{failed}' "$1"; else
      sv=$(awk -v x="$v" 'BEGIN {{ printf "%8.3f", x }}')
      sr=$(awk -v x="$rpm" 'BEGIN {{ printf "%10.3f", x }}')
      sed -e "s/speed(m\/s) :   10.000/speed(m\/s) : $sv/" -e "s/rpm        :   5000.000/rpm        : $sr/" '{op}' > "$1"
    fi"#
        )
    };
    let text = format!(
        r#"#!/bin/sh
sleep {delay}
needs={needs}
{PRELUDE}
write() {{
    {write}
}}
printf '\n =========================\n    XROTOR Version 7.55\n =========================\n'
v=; rpm=
while IFS= read -r line; do
  set -- $line
  cmd=$(lower "$1"); arg=$2
{plop}
  case "$cmd" in
    load) IFS= read -r stations;;
    velo) v=$arg;;
    rpm) rpm=$arg
         if [ "$graphics" = T ]; then echo " Cannot open display...aborting"; exit 1; fi;;
    writ)
      if [ -e "$arg" ]; then
        printf 'File  %s  exists.  Overwrite / Append / New file ?   c>  \n' "$arg"
        IFS= read -r ans
        case "$ans" in
          [Oo]*) write "$arg";;
          [AaNn]*) ;;
          *) printf ' O / A / N  ?   c>  '
             IFS= read -r ans
             case "$ans" in [Oo]*) write "$arg";; *) echo ' No action taken';; esac;;
        esac
      else
        write "$arg"
      fi;;
    quit) exit 0;;
  esac
done
"#,
        delay = b.delay_s,
        needs = if b.needs_display { "T" } else { "F" },
        plop = plop_block(b),
    );
    super::stand_in(dir, "xrotor", &text)
}

/// A stand-in `avl`, answering with the AVL 3.40 fixture's listings of the ITU deck.
pub fn avl(dir: &Path, b: Build) -> PathBuf {
    let fx = |n: &str| fixture(n).display().to_string();
    let text = format!(
        r#"#!/bin/sh
sleep {delay}
needs={needs}
{PRELUDE}
ltr={ltr}
menu=top
v=0; rho=1.225; cl=0.4; bank=0
# Writes a listing, asking first (and eating a line) when the file exists.
put() {{
  if [ -e "$2" ]; then echo "  File exists.  Overwrite?  Y"; IFS= read -r ans; fi
  cp "$1" "$2"
}}
setup() {{
  echo "     Setup of trimmed run case 1/1:   -unnamed-"
  awk -v b="$bank" -v c="$cl" -v v="$v" -v d="$rho" 'BEGIN {{
    printf "      B  bank angle = %6.4g      deg\n      C  CL         = %6.4g\n", b, c
    printf "      V  velocity   = %6.4g      m/s\n      D  air dens.  = %6.4g      kg/m^3\n", v, d }}'
}}
# C1 as AVL does it: a new density or bank keeps CL and moves V; a new V moves CL.
keep_cl() {{
  v=$(awk -v v="$v" -v r0="$rho" -v r1="$1" -v b0="$bank" -v b1="$2" 'BEGIN {{
    pi = 3.14159265358979; c0 = cos(b0 * pi / 180); c1 = cos(b1 * pi / 180)
    printf "%.6g", v * sqrt(r0 * c0 / (r1 * c1)) }}')
  rho=$1; bank=$2
}}
echo "  Athena Vortex Lattice  Program      Version  3.40"
while IFS= read -r line; do
  set -- $line
  cmd=$(lower "$1"); arg=$2
  if [ "$menu" = top ]; then
{plop}
  fi
  case "$menu:$cmd" in
    top:load) ;;
    top:mass) rho=$(awk '$1 == "rho" {{ print $3 }}' "$arg");;
    top:oper) menu=oper;;
    top:mode) menu=mode;;
    top:quit) exit 0;;
    oper:c1) menu=c1; setup;;
    oper:o) menu=options;;
    oper:ft) put '{ft}' "$arg";;
    oper:st) if [ "$ltr" = T ]; then put '{st}' "$arg"; else put '{st_off}' "$arg"; fi;;
    oper:fs) put '{fs}' "$arg";;
    oper:) menu=top;;
    options:t) if [ "$ltr" = T ]; then ltr=F; echo " Forces on trailing legs will not be included"
               else ltr=T; echo " Forces on trailing legs will be included"; fi;;
    options:) menu=oper;;
    c1:v) v=$arg; setup;;
    c1:d) keep_cl "$arg" "$bank"; setup;;
    c1:b) keep_cl "$rho" "$arg"; setup;;
    c1:) menu=oper; echo " Operation of run case 1/1:   -unnamed-";;
    mode:n) if [ "$graphics" = T ]; then echo " Cannot open display...aborting"; exit 1; fi
            cat '{modes}';;
    mode:w) IFS= read -r file
            if [ "$ltr" = T ]; then put '{eig}' "$file"; else put '{eig_off}' "$file"; fi;;
    mode:) menu=top;;
  esac
done
"#,
        delay = b.delay_s,
        needs = if b.needs_display { "T" } else { "F" },
        ltr = if b.trailing_legs { "T" } else { "F" },
        plop = plop_block(b),
        ft = fx("avl/trim_V25_ft.txt"),
        st = fx("avl/trim_V25_st.txt"),
        st_off = fx("avl-sessions/trim_V25_st_no_trailing_legs.txt"),
        fs = fx("avl/trim_V25_fs.txt"),
        eig = fx("avl/trim_V25_eig.txt"),
        eig_off = fx("avl-sessions/trim_V25_eig_no_trailing_legs.txt"),
        modes = fx("avl-sessions/mode_listing.txt"),
    );
    super::stand_in(dir, "avl", &text)
}

/// Runs a stand-in on a script, in `dir`: (exit code, stdout).
pub fn feed(exe: &Path, dir: &Path, stdin: &str) -> (Option<i32>, String) {
    use std::io::Write as _;
    let mut child = std::process::Command::new(exe)
        .current_dir(dir)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let _ = child.stdin.take().unwrap().write_all(stdin.as_bytes());
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}
