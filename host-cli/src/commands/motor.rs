//! `tailless motor fit --bench FILE…`: a motor and its ESC's throttle law from thrust-stand
//! runs, written as a motor file.

use crate::cli::{EscFormArg, HalfArg, MotorFitArgs, esc_endpoints, half_of};
use crate::output::Output;
use anyhow::{Result, anyhow, bail};
use serde_json::json;
use std::fmt::Write as _;
use tailless_analyses::propulsion::motor_fit::{EscForm, FitOptions, MotorFit, fit_motor, half};
use tailless_formats::atomic::write_atomic;
use tailless_formats::bench::{BenchLog, BenchRow};

pub fn fit(a: &MotorFitArgs) -> Result<Output> {
    let logs = a
        .bench
        .iter()
        .map(|p| BenchLog::load(p).map_err(|e| anyhow!("{e}")))
        .collect::<Result<Vec<_>>>()?;
    let unit = logs[0].throttle_unit;
    if logs.iter().any(|l| l.throttle_unit != unit) {
        bail!("--bench: the logs give the throttle in different units (µs and %); fit them apart");
    }
    let rows: Vec<BenchRow> = logs
        .iter()
        .flat_map(|l| half(&l.rows, half_of(a.rows)))
        .collect();
    let ends = match &a.esc_endpoints {
        Some(s) => Some(
            esc_endpoints(s)?.ok_or_else(|| anyhow!("--esc-endpoints: LOW,HIGH (µs) for a fit"))?,
        ),
        None => None,
    };
    let esc = match a.esc_efficiency {
        EscFormArg::Constant => EscForm::Constant,
        EscFormArg::Gong => EscForm::Gong,
    };
    let f = fit_motor(
        &rows,
        unit,
        FitOptions {
            kv_rpm_per_v: a.kv,
            endpoints: ends,
            esc,
            higher_order: !a.first_order,
        },
    )?;
    let top_current = rows.iter().map(|r| r.current_a).fold(0.0, f64::max);
    let max_current = match a.max_current {
        Some(i) if i > 0.0 => i,
        Some(i) => bail!("--max-current {i} A: above 0"),
        None => (1.5 * top_current).max(1.0),
    };
    let names: Vec<String> = a.bench.iter().map(|p| p.display().to_string()).collect();
    let mut header = vec![
        format!("Fitted by `tailless motor fit` to {}", names.join(", ")),
        format!(
            "steps: {} of each log; {}",
            match a.rows {
                HalfArg::All => "all",
                HalfArg::Odd => "the odd ones (1st, 3rd, …)",
                HalfArg::Even => "the even ones (2nd, 4th, …)",
            },
            match (a.kv, ends) {
                (Some(kv), _) => format!("Kv given ({kv} RPM/V), the ESC's end points fitted"),
                (None, _) => "the ESC's end points given, Kv fitted".to_string(),
            }
        ),
    ];
    if a.max_current.is_none() {
        header.push(format!(
            "max_current_a: 1.5 × the highest current measured ({top_current:.1} A), the thesis's rating rule"
        ));
    }
    let file = f.motor_file(max_current, &header);
    let mut text = summary(&f);
    if let Some(path) = &a.output {
        write_atomic(path, file.as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    } else {
        text.push('\n');
        text.push_str(&file);
    }
    Ok(Output {
        json: json!({
            "bench": names, "rows": half_of(a.rows),
            "fit": f, "max_current_a": max_current,
            "output": a.output.as_ref().map(|p| p.display().to_string()),
        }),
        text,
    })
}

fn summary(f: &MotorFit) -> String {
    let mut text = format!(
        "{} steps; rms misfit: duty {:.2} % of the bus voltage, ESC input current {:.2} % ({} evaluations)\n",
        f.steps, f.rms_voltage_pct, f.rms_current_pct, f.iterations
    );
    for e in &f.estimates {
        let how = if e.at_bound(f.esc) {
            "at its bound (the steps would put it past)".to_string()
        } else if e.fitted {
            format!("± {:.3e}", e.sigma)
        } else if e.value == 0.0 {
            "not fitted".into()
        } else {
            "given".into()
        };
        let _ = writeln!(text, "  {:<26} {:>13.6e}  {how}", e.param.name(), e.value);
    }
    for t in &f.terms {
        let _ = writeln!(
            text,
            "  tried {}: {:.3e} ± {:.3e}, rms {:.4} → {:.4}: {}",
            t.param.name(),
            t.value,
            t.sigma,
            t.rms_before,
            t.rms_after,
            if t.kept {
                "kept"
            } else {
                "left out (the data do not carry it)"
            }
        );
    }
    text
}
