//! Readable summaries for the terminal.

use super::json::{RobustReport, RunReport};

/// The summary `bmac run` prints by default.
pub fn run_summary(r: &RunReport) -> String {
    let mut out = outcome_lines(r);
    out.push_str(&format!(
        "wet curvature     {:.4} 1/m (radius {:.3} mm)\n",
        r.curvature_wet_per_m,
        1e3 / r.curvature_wet_per_m
    ));
    out.push_str(&format!(
        "Table 1 groups    zeta {:.4e}, eta {:.4e} s^2, q {:.4e} 1/m (Kumar et al. 2023, bonded section)\n",
        r.seed_zeta, r.seed_eta_s2, r.seed_q_per_m
    ));
    out.push_str(&format!("feed side         {}\n", r.feed_side));
    out.push_str(&format!("model             {} (flow {}, beam {})\n", r.fidelity, r.flow_model, r.beam_model));
    out.push_str(&format!("                  {}\n", r.fidelity_reason));
    out.push_str(&format!("status            {}\n", r.status));
    if let Some(d) = &r.status_detail {
        out.push_str(&format!("                  {d}\n"));
    }
    if r.warnings.is_empty() {
        out.push_str("warnings          none\n");
    }
    for (i, w) in r.warnings.iter().enumerate() {
        let head = if i == 0 { "warnings" } else { "" };
        out.push_str(&format!("{head:<18}{}: {}\n", w.code, w.message));
    }
    if let Some(rr) = &r.robustness {
        out.push_str(&robust_summary(rr));
    }
    out.push_str(&format!("wall time         {:.3} ms\n", r.wall_time_s * 1e3));
    out
}

/// The lines of what the run found: the design, the actuation, the largest travel, the target,
/// the uptake and the full wetting, each saying why where it has no value.
fn outcome_lines(r: &RunReport) -> String {
    let mut out = String::new();
    let travel = r.tip_travel_max_mm.map(|t| format!("{t:.3} mm")).unwrap_or_else(|| "unknown".into());
    out.push_str(&format!("design            {}\n", r.name));
    let failed = r.status != "ok";
    match r.actuation_time_s {
        Some(t) => out.push_str(&format!("actuation         closes at {t:.4} s (gap {:.3} mm)\n", r.gap_mm)),
        None if failed => out.push_str("actuation         not determined: the run stopped early (see status)\n"),
        None => {
            out.push_str(&format!("actuation         never closes (max travel {travel} < gap {:.3} mm)\n", r.gap_mm))
        }
    }
    let before = if failed {
        " (before the run stopped)"
    } else if r.stopped_at_actuation {
        " (up to actuation: --stop-at-actuation)"
    } else {
        ""
    };
    out.push_str(&format!("max tip travel    {travel}{before}\n"));
    if let Some(t) = &r.target {
        out.push_str(&target_line(t, r.actuation_error_s, r.in_window));
    }
    if let Some(u) = r.uptake_ul {
        out.push_str(&format!("uptake            {u:.4} uL held by the wet paper at actuation\n"));
    }
    if let Some(Some(v)) = r.evaporated_ul {
        out.push_str(&format!("evaporated        {v:.4} uL by actuation\n"));
    }
    out.push_str(&sample_line(r));
    match r.full_wet_time_s {
        Some(t) => out.push_str(&format!("full wetting      {t:.4} s\n")),
        None if failed => out.push_str("full wetting      not reached before the run stopped\n"),
        None if r.stopped_at_actuation => out.push_str("full wetting      not simulated (stopped at actuation)\n"),
        None => out.push_str("full wetting      not reached by t_end\n"),
    }
    out
}

/// The `[sample]` line: when it runs out and the margin at actuation (nothing without one).
fn sample_line(r: &RunReport) -> String {
    let (Some(exhausted), Some(margin)) = (r.sample_exhausted_s, r.sample_margin_ul) else { return String::new() };
    let when = exhausted.map_or_else(|| "does not run out".into(), |t| format!("runs out at {t:.4} s"));
    let margin = match margin {
        Some(m) if m >= 0.0 => format!(", {m:.4} uL left at actuation"),
        Some(m) => format!(", {:.4} uL short of closing the valve", -m),
        None => String::new(),
    };
    format!("sample            {when}{margin}\n")
}

/// The `[target]` line: the target, the error and whether it closes inside the window.
fn target_line(t: &crate::design::target::Target, error: Option<f64>, in_window: Option<bool>) -> String {
    let window = t.window_s.map(|w| format!(" +- {w} s")).unwrap_or_default();
    let error = error.map(|e| format!("error {e:.4} s")).unwrap_or_else(|| "no error: never closes".into());
    let inside = match in_window {
        Some(true) => ", in the window",
        Some(false) => ", outside the window",
        None => "",
    };
    format!("target            {} s{window}: {error}{inside}\n", t.actuation_time_s)
}

/// The `[robustness]` lines of the run summary: a percentile that falls among samples that
/// never close reads `never`.
fn robust_summary(r: &RobustReport) -> String {
    let p = |x: Option<f64>, unit: &str| x.map(|v| format!("{v:.4} {unit}")).unwrap_or_else(|| "never".into());
    let bound = |x: Option<f64>| x.map(|v| format!("{v:.4}")).unwrap_or_else(|| "?".into());
    // A statistic with its interval: `0.2508 s [0.2491, 0.2533]`.
    let with = |x: Option<f64>, (lo, hi): (Option<f64>, Option<f64>), unit: &str| {
        format!("{} [{}, {}]", p(x, unit), bound(lo), bound(hi))
    };
    let m = &r.summary;
    let spreads: Vec<String> = r.relative_sd.iter().map(|(k, v)| format!("{k} {:.3}", v)).collect();
    let mut out = format!(
        "robustness        {} {} samples ({} streams, {} replicates), seed {}, relative sd: {}\n",
        m.samples,
        r.distribution,
        r.streams,
        m.replicates,
        r.seed,
        if spreads.is_empty() { "none".into() } else { spreads.join(", ") }
    );
    out.push_str("                  (each statistic with its 95 % interval; ? where the samples do not bound it)\n");
    out.push_str(&format!(
        "p_closes          {:.4} [{:.4}, {:.4}]\n",
        m.p_closes, m.p_closes_ci95_lo, m.p_closes_ci95_hi
    ));
    if let Some(w) = m.p_in_window {
        out.push_str(&format!(
            "p_in_window       {w:.4} [{}, {}]\n",
            bound(m.p_in_window_ci95_lo),
            bound(m.p_in_window_ci95_hi)
        ));
    }
    out.push_str(&format!(
        "actuation         p05 {}, p50 {}, p95 {}\n",
        with(m.actuation_p05_s, (m.actuation_p05_s_ci95_lo, m.actuation_p05_s_ci95_hi), "s"),
        with(m.actuation_p50_s, (m.actuation_p50_s_ci95_lo, m.actuation_p50_s_ci95_hi), "s"),
        with(m.actuation_p95_s, (m.actuation_p95_s_ci95_lo, m.actuation_p95_s_ci95_hi), "s")
    ));
    out.push_str(&format!(
        "max tip travel    p05 {}, p50 {}, p95 {}\n",
        with(m.tip_travel_max_p05_mm, (m.tip_travel_max_p05_mm_ci95_lo, m.tip_travel_max_p05_mm_ci95_hi), "mm"),
        with(m.tip_travel_max_p50_mm, (m.tip_travel_max_p50_mm_ci95_lo, m.tip_travel_max_p50_mm_ci95_hi), "mm"),
        with(m.tip_travel_max_p95_mm, (m.tip_travel_max_p95_mm_ci95_lo, m.tip_travel_max_p95_mm_ci95_hi), "mm")
    ));
    out.push_str(&format!("robust wall time  {:.3} ms\n", r.wall_time_s * 1e3));
    out
}

/// The shortest text of `x` that reads back to the same number: plain (`0.125`, `200`) or
/// with an exponent (`2e-12`, `1e9`), whichever is shorter (plain on a tie).
pub fn shortest(x: f64) -> String {
    let (plain, exp) = (format!("{x}"), format!("{x:e}"));
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}
