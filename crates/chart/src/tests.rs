use super::*;

/// The value of `attr="…"` in an SVG element's line.
fn attr(line: &str, name: &str) -> f64 {
    line.split(&format!(" {name}=\""))
        .nth(1)
        .and_then(|r| r.split('"').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN)
}

fn plot_top(svg: &str) -> f64 {
    let frame = svg
        .lines()
        .find(|l| l.contains(r##"stroke="#333333""##))
        .unwrap();
    attr(frame, "y")
}

#[test]
fn ticks_are_round() {
    // 2.2 in about 8 steps: 0.2 would take 11, so 0.5.
    assert_eq!(ticks(0.0, 2.2, 8), (0.0, 2.5, 0.5));
    assert_eq!(ticks(2.93, 4.18, 6), (2.5, 4.5, 0.5));
    assert_eq!(ticks(0.0, 3600.0, 8), (0.0, 4000.0, 500.0));
    // A constant gets a band of round ticks, not a step of 1e-13.
    let (lo, hi, step) = ticks(2.0, 2.0, 5);
    assert!(lo <= 1.9 && hi >= 2.1 && step == 0.05, "{lo} {hi} {step}");
    assert_eq!(fmt_tick(-0.0, 0.5), "0.0");
    assert_eq!(fmt_tick(-1e-17, 0.5), "0.0");
    assert_eq!(fmt_tick(3.5, 0.5), "3.5");
    assert_eq!(fmt_tick(12000.0, 2000.0), "12000");
}

#[test]
fn the_legend_sits_above_the_plot_and_a_lone_series_has_none() {
    let mut c = Chart::new("T <1>", "Capacity used (A·h)", "Voltage (V)");
    c.add(
        "model",
        vec![(0.0, 4.1), (1.0, 3.7), (2.0, 3.0)],
        Style::Line,
        0,
    );
    c.add(
        "data",
        vec![(0.0, 4.0), (f64::NAN, 1.0), (2.0, 3.1)],
        Style::Markers,
        1,
    );
    let svg = c.to_svg();
    assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
    assert!(svg.contains("T &lt;1&gt;") && svg.contains("Capacity used (A·h)"));
    let top = plot_top(&svg);
    for label in [">model</text>", ">data</text>"] {
        let line = svg.lines().find(|l| l.contains(label)).unwrap();
        assert!(
            attr(line, "y") < top,
            "{label} at y {} inside the plot from {top}",
            attr(line, "y")
        );
    }
    assert_eq!(
        svg.matches("<circle").count(),
        2 + 1,
        "two finite points and the legend's"
    );

    let mut one = Chart::new("Altitude", "Time (min)", "Altitude (m)");
    one.add("Altitude", vec![(0.0, 0.0), (1.0, 300.0)], Style::Line, 0);
    let svg = one.to_svg();
    assert_eq!(
        svg.matches(">Altitude</text>").count(),
        1,
        "the title only: {svg}"
    );
    let mut named = Chart::new("Lift", "α (deg)", "cl");
    named.add("Re 200000", vec![(0.0, 0.0), (1.0, 0.1)], Style::Line, 0);
    assert!(
        named.to_svg().contains(">Re 200000</text>"),
        "a name that says more stays"
    );
}

#[test]
fn a_long_legend_wraps_into_rows_and_the_plot_moves_down() {
    let mut c = Chart::new("t", "x", "y");
    for k in 0..12 {
        c.add(
            format!("{} RPM", 2000 + 1000 * k),
            vec![(0.0, k as f64), (1.0, 1.0)],
            Style::Line,
            k,
        );
    }
    let svg = c.to_svg();
    let top = plot_top(&svg);
    let ys: Vec<f64> = svg
        .lines()
        .filter(|l| l.contains(" RPM</text>"))
        .map(|l| attr(l, "y"))
        .collect();
    assert_eq!(ys.len(), 12);
    assert!(ys.iter().all(|y| *y < top));
    let mut rows = ys.clone();
    rows.dedup();
    assert!(rows.len() >= 2, "one row for 12 entries: {ys:?}");
    // Every entry's right edge inside the chart.
    for l in svg.lines().filter(|l| l.contains(" RPM</text>")) {
        assert!(attr(l, "x") + 7.0 * 9.0 <= c.width_px, "{l}");
    }
}

#[test]
fn every_series_gets_its_own_colour() {
    let colours = |n: usize, sequential: bool| -> Vec<String> {
        let mut c = Chart::new("t", "x", "y");
        c.sequential = sequential;
        for k in 0..n {
            c.add(
                format!("s{k}"),
                vec![(0.0, 0.0), (1.0, k as f64)],
                Style::Line,
                k,
            );
        }
        c.colors()
    };
    for (n, sequential) in [(2, false), (7, false), (8, false), (12, false), (4, true)] {
        let got = colours(n, sequential);
        let mut unique = got.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(
            unique.len(),
            n,
            "{n} series, sequential {sequential}: {got:?}"
        );
    }
    // Seven or fewer: Okabe–Ito's; a family of twelve: the ramp from purple up.
    assert_eq!(colours(2, false), ["#0072B2", "#D55E00"]);
    assert_eq!(colours(12, false)[0], "#440154");
    // A model and its data share a colour.
    let mut c = Chart::new("t", "x", "y");
    c.add("model", vec![(0.0, 0.0)], Style::Line, 3);
    c.add("data", vec![(0.0, 0.0)], Style::Markers, 3);
    c.add("other", vec![(0.0, 0.0)], Style::Line, 5);
    assert_eq!(c.colors(), ["#0072B2", "#0072B2", "#D55E00"]);
}

#[test]
fn events_levels_and_end_notes_are_drawn_and_named() {
    let mut c = Chart::new("Cell voltage", "Time (min)", "Cell voltage (V)");
    c.add(
        "cell",
        vec![(0.0, 4.1), (100.0, 3.6), (200.0, 2.9)],
        Style::Line,
        0,
    )
    .end_note = Some("cutoff reached".into());
    c.event(3.3, "climb");
    c.event(4.0, "loiter");
    c.level(2.75, "cutoff 2.75 V", Axis::Left);
    let svg = c.to_svg();
    for text in [
        ">climb</text>",
        ">loiter</text>",
        ">cutoff 2.75 V</text>",
        ">cutoff reached</text>",
    ] {
        assert!(svg.contains(text), "{text} missing");
    }
    // The level is inside the y range even though no point reaches it.
    let level = svg
        .lines()
        .filter(|l| l.contains(r#"stroke-dasharray="3 3""#))
        .find(|l| attr(l, "x1") == 72.0)
        .unwrap();
    assert!(attr(level, "y1") < c.height_px - 52.0, "{level}");
    // The two events 0.7 min apart step their labels down rather than overprint.
    let y = |t: &str| attr(svg.lines().find(|l| l.contains(t)).unwrap(), "y");
    assert!(y(">loiter</text>") > y(">climb</text>"));
}

#[test]
fn a_right_axis_has_its_own_ticks_and_label() {
    let mut c = Chart::new("", "throttle", "current (A)");
    c.y2_label = Some("efficiency".into());
    c.add(
        "pack current (A)",
        vec![(0.0, 0.0), (1.0, 30.0)],
        Style::Line,
        0,
    );
    c.add("η", vec![(0.0, 0.2), (1.0, 0.8)], Style::Dashed, 1)
        .axis = Axis::Right;
    let svg = c.to_fluid_svg();
    assert!(!svg.contains(" width=\"860\""), "fluid: no size");
    assert!(svg.contains(">efficiency</text>") && svg.contains("(right axis)</text>"));
    assert!(svg.contains(">0.8</text>") && svg.contains(">30</text>"));
    assert_eq!(svg.matches("<path").count(), 2);
}
