//! What a budget writes: the Markdown table (the README's), the CSV, the JSON rows and
//! the bar chart.

use super::case::Outcome;
use super::file::Target;
use super::rows::{Done, share};
use anyhow::{Result, anyhow, bail};
use serde_json::json;
use std::fmt::Write as _;
use tailless_chart::Chart;
use tailless_chart::Style;
use tailless_chart::stack;
use tailless_formats::atomic::write_atomic;

fn hours(s: f64) -> String {
    format!("{:.2} h", s / 3600.0)
}

pub(super) fn markdown(
    done: &[Done],
    base: &Outcome,
    targets: &[Target],
    together: Option<&std::result::Result<Outcome, String>>,
    parts_s: f64,
    notes: &[String],
) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "Baseline (every choice as the files make it): **{:.0} s ({})**{}.",
        base.endurance_s,
        hours(base.endurance_s),
        targets
            .iter()
            .map(|g| format!(
                "; {} {:.0} s ({}), {:.0} s below",
                g.name,
                g.endurance_s,
                hours(g.endurance_s),
                base.endurance_s - g.endurance_s
            ))
            .collect::<String>()
    );
    let _ = writeln!(t);
    let _ = write!(
        t,
        "| choice | option | endurance | Δ | pack energy | loiter power |"
    );
    for g in targets {
        let _ = write!(t, " share of the gap to {} |", g.name);
    }
    let _ = writeln!(t);
    let _ = writeln!(
        t,
        "|---|---|---|---|---|---|{}",
        "---|".repeat(targets.len())
    );
    let mut line =
        |choice: &str, option: &str, baseline: bool, o: &std::result::Result<Outcome, String>| {
            let mark = if baseline { " (baseline)" } else { "" };
            match o {
                Ok(o) => {
                    let d = o.endurance_s - base.endurance_s;
                    let _ = write!(
                        t,
                        "| {choice} | {option}{mark} | {:.0} s ({}) | {} | {:.0} W·h | {:.1} W |",
                        o.endurance_s,
                        hours(o.endurance_s),
                        if baseline {
                            "—".to_string()
                        } else {
                            format!("{d:+.0} s")
                        },
                        o.energy_wh,
                        o.last_segment_power_w
                    );
                    for g in targets {
                        let s = share(base.endurance_s, o.endurance_s, g);
                        let _ = write!(
                            t,
                            " {} |",
                            if baseline {
                                "—".to_string()
                            } else {
                                format!("{:+.0} %", 100.0 * s)
                            }
                        );
                    }
                }
                Err(e) => {
                    let _ = write!(t, "| {choice} | {option} | failed: {e} | | | |");
                    for _ in targets {
                        let _ = write!(t, " |");
                    }
                }
            }
            let _ = writeln!(t);
        };
    for d in done {
        line(d.row.choice, &d.row.option, d.row.baseline, &d.outcome);
    }
    if let Some(o) = together {
        line(
            "together",
            "each choice at its option furthest below the baseline",
            false,
            o,
        );
    }
    let _ = writeln!(t);
    if let Some(Ok(o)) = together {
        let _ = writeln!(
            t,
            "The parts' changes sum to {parts_s:+.0} s; flown together they change the endurance by {:+.0} s.",
            o.endurance_s - base.endurance_s
        );
    }
    let _ = writeln!(
        t,
        "Pack energy: what the mission drew from the pack; loiter power: the pack's mean power over the last segment (what the choice asks, against what the pack gives). A share is the part of the baseline's distance to that endurance the option closes (negative: it widens it)."
    );
    for n in notes {
        let _ = writeln!(t, "Note: {n}.");
    }
    t
}

pub(super) fn row_json(d: &Done, base: &Outcome, targets: &[Target]) -> serde_json::Value {
    let shares = |o: &Outcome| -> serde_json::Map<String, serde_json::Value> {
        targets
            .iter()
            .map(|g| {
                (
                    g.name.clone(),
                    json!(share(base.endurance_s, o.endurance_s, g)),
                )
            })
            .collect()
    };
    json!({
        "choice": d.row.choice, "option": d.row.option, "baseline": d.row.baseline,
        "case": d.row.slug,
        "outcome": d.outcome.as_ref().ok(),
        "failure": d.outcome.as_ref().err(),
        "delta_s": d.outcome.as_ref().ok().map(|o| o.endurance_s - base.endurance_s),
        "shares": d.outcome.as_ref().ok().map(shares),
    })
}

pub(super) fn csv(done: &[Done], base: &Outcome) -> String {
    let mut t = String::from(
        "choice,option,baseline,endurance_s,delta_s,energy_wh,loiter_power_w,end_reason,failure\n",
    );
    let q = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
    for d in done {
        match &d.outcome {
            Ok(o) => {
                let _ = writeln!(
                    t,
                    "{},{},{},{},{},{},{},{},",
                    q(d.row.choice),
                    q(&d.row.option),
                    d.row.baseline,
                    o.endurance_s,
                    o.endurance_s - base.endurance_s,
                    o.energy_wh,
                    o.last_segment_power_w,
                    o.end_reason
                );
            }
            Err(e) => {
                let _ = writeln!(
                    t,
                    "{},{},{},,,,,,{}",
                    q(d.row.choice),
                    q(&d.row.option),
                    d.row.baseline,
                    q(e)
                );
            }
        }
    }
    t
}

/// Each option's endurance as a bar from the baseline's (the options together last), the
/// targets marked.
pub(super) fn chart(
    done: &[Done],
    base: &Outcome,
    targets: &[Target],
    together: Option<&std::result::Result<Outcome, String>>,
) -> String {
    let mut c = Chart::new(
        "Endurance with one modelling choice switched (bars from the baseline)",
        "endurance (h)",
        "",
    );
    let mut shown: Vec<(String, f64)> = done
        .iter()
        .filter(|d| !d.row.baseline)
        .filter_map(|d| {
            let o = d.outcome.as_ref().ok()?;
            Some((format!("{}: {}", d.row.choice, d.row.option), o.endurance_s))
        })
        .collect();
    if let Some(Ok(o)) = together {
        shown.push(("all of the lowest together".into(), o.endurance_s));
    }
    let n = shown.len();
    let b = base.endurance_s / 3600.0;
    for (k, (name, e)) in shown.iter().enumerate() {
        let y = (n - k) as f64;
        c.y_names.push((y, name.clone()));
        let color = usize::from(*e < base.endurance_s);
        c.add("", vec![(b, y), (e / 3600.0, y)], Style::Bar, color);
    }
    let span = [0.4, n as f64 + 0.6];
    let upright = |x: f64| span.iter().map(|&y| (x, y)).collect::<Vec<_>>();
    c.add("", upright(b), Style::Dashed, 2);
    c.event(b, format!("baseline {}", hours(base.endurance_s)));
    for g in targets {
        let x = g.endurance_s / 3600.0;
        c.add("", upright(x), Style::Dashed, 3);
        c.event(x, format!("{} {}", g.name, hours(g.endurance_s)));
    }
    c.width_px = 1000.0;
    c.height_px = (140.0 + 34.0 * n as f64).max(320.0);
    stack(&[c])
}

/// The table written into `readme` between its budget markers.
pub(super) fn splice(readme: &std::path::Path, table: &str) -> Result<()> {
    const BEGIN: &str = "<!-- tailless budget: begin -->";
    const END: &str = "<!-- tailless budget: end -->";
    let text = std::fs::read_to_string(readme)
        .map_err(|e| anyhow!("cannot read {}: {e}", readme.display()))?;
    let (Some(i), Some(j)) = (text.find(BEGIN), text.find(END)) else {
        bail!(
            "{}: no `{BEGIN}` … `{END}` lines to write the table between",
            readme.display()
        );
    };
    if j < i {
        bail!("{}: `{END}` comes before `{BEGIN}`", readme.display());
    }
    let out = format!(
        "{}{BEGIN}\n{table}{END}{}",
        &text[..i],
        &text[j + END.len()..]
    );
    write_atomic(readme, out.as_bytes())
}
