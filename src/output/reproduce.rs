//! `bmac reproduce`'s report as text and as charts (the output layer: no physics).

use crate::output::plot::{LineChart, RefLine, Series};
use crate::reproduce::Report;

pub fn table3_chart(report: &Report) -> LineChart {
    let t3 = &report.table3;
    LineChart::new(
        format!("Seed Table 3: deflection vs wetted length (RMS {:.3} mm)", t3.rms_mm),
        "wetted length (mm)",
        "travel toward the tape (mm)",
    )
    .with_series(Series::markers(
        "paper Table 3 (sign flipped)",
        t3.rows.iter().map(|r| (r.wetted_length_mm, r.paper_mm)).collect(),
    ))
    .with_series(Series::line(
        "bmac: point at the front, clamp-fed",
        t3.rows.iter().map(|r| (r.wetted_length_mm, r.model_mm)).collect(),
    ))
    .with_series(
        Series::line(
            "bmac: tip, clamp-fed",
            t3.rows.iter().map(|r| (r.wetted_length_mm, r.tip_clamp_fed_mm)).collect(),
        )
        .dashed(),
    )
}

pub fn fig7_chart(report: &Report) -> LineChart {
    let f7 = &report.fig7;
    LineChart::new(
        format!("Seed Fig. 7, consistency check: HSMAC front refitted, psi = {:.4} mm^2/s", f7.solver_fit_mm2_per_s),
        "time (s)",
        "wetted length (mm)",
    )
    .with_series(Series::line(
        format!("Lucas-Washburn, psi = {} mm^2/s", f7.paper_lw_mm2_per_s),
        f7.samples.iter().map(|s| (s[0], s[2])).collect(),
    ))
    .with_series(Series::markers(
        format!("bmac HSMAC, {} cells", f7.cells),
        f7.samples.iter().map(|s| (s[0], s[1])).collect(),
    ))
    .with_vline(RefLine::new(f7.full_wet_time_s, format!("full wetting {:.2} s", f7.full_wet_time_s)))
}

pub fn fig11_chart(report: &Report) -> LineChart {
    let f11 = &report.trends[1];
    let base = f11.tip_travel_mm[0];
    LineChart::new(
        "Seed Fig. 11: travel change vs dynamic pressure scale",
        "dynamic pressure scale",
        "tip travel - static (mm)",
    )
    .log_x()
    .log_y()
    .with_series(Series::markers(
        "mid-wetting, l = L/2",
        f11.parameter.iter().zip(&f11.tip_travel_mm).skip(1).map(|(s, t)| (*s, t - base)).collect(),
    ))
}

/// The report as text.
pub fn text(r: &Report) -> String {
    let mut out = String::from("Reproducing Kumar et al., Micro 2023, 3, 785 (seed), with bmac's corrected model\n\n");
    table3_text(&mut out, r);
    fig7_text(&mut out, r);
    trends_text(&mut out, r);
    table1_text(&mut out, r);
    out.push_str("\nErrata of the paper and what bmac does instead: docs/errata.md\n");
    for f in &r.files {
        out.push_str(&format!("wrote {f}\n"));
    }
    out
}

fn table3_text(out: &mut String, r: &Report) {
    let t = &r.table3;
    out.push_str(&format!(
        "Table 3: deflection vs wetted length; bmac = travel of the point at the front, fed at the clamp (R = {:.2} mm)\n  {}\n",
        t.wet_radius_mm, t.chosen_to_fit
    ));
    out.push_str("  wetted mm   paper mm   bmac mm   bmac - paper mm\n");
    for row in &t.rows {
        out.push_str(&format!(
            "  {:>9.1}   {:>8.2}   {:>7.3}   {:>+8.3}\n",
            row.wetted_length_mm, row.paper_mm, row.model_mm, row.difference_mm
        ));
    }
    out.push_str(&format!(
        "  RMS {:.4} mm (brief: ~{:.2}), max error {:.4} mm; the clamp-fed tip instead: RMS {:.3} mm\n",
        t.rms_mm, t.brief_rms_mm, t.max_error_mm, t.tip_clamp_fed_rms_mm
    ));
    if let (Some(e), Some([lo, hi])) = (t.fitted_hygro_strain_max, t.fitted_ci95) {
        out.push_str(&format!(
            "  eps_max fitted to Table 3: {e:.6} (95 % interval {lo:.6} .. {hi:.6}; catalog 0.008)\n"
        ));
    }
}

fn fig7_text(out: &mut String, r: &Report) {
    let f = &r.fig7;
    out.push_str(&format!(
        "\nFig. 7: wetted length vs time, {}\n  paper Lucas-Washburn psi {:.3} mm^2/s; bmac HSMAC ({} cells) run with it, psi fitted back {:.5} mm^2/s (95 % {:.5} .. {:.5}), difference {:+.2e} ({:+.2e} relative)\n  paper CFD value 9 (its C/D, not psi): difference {:+.3}\n  largest |HSMAC - LW| front difference {:.4} mm; full wetting {:.3} s (LW {:.3} s)\n",
        f.check,
        f.paper_lw_mm2_per_s,
        f.cells,
        f.solver_fit_mm2_per_s,
        f.solver_fit_ci95[0],
        f.solver_fit_ci95[1],
        f.difference_from_paper_lw,
        f.relative_difference_from_paper_lw,
        f.difference_from_paper_cfd,
        f.max_front_difference_mm,
        f.full_wet_time_s,
        f.full_wet_time_lw_s
    ));
}

fn trends_text(out: &mut String, r: &Report) {
    out.push_str("\nTrends (the paper prints no values for Figs. 10-13, only the curves)\n");
    for tr in &r.trends {
        let values: Vec<String> = tr.tip_travel_mm.iter().map(|v| format!("{v:.9}")).collect();
        out.push_str(&format!(
            "  {}: {}\n    parameter {:?}\n    tip travel mm {}\n    paper: {}; bmac: {}; {}\n    note: {}\n",
            tr.figure,
            tr.varies,
            tr.parameter,
            values.join(", "),
            tr.paper_trend,
            tr.model_trend,
            if tr.agrees { "agrees" } else { "DISAGREES" },
            tr.note
        ));
    }
}

fn table1_text(out: &mut String, r: &Report) {
    let g = &r.table1;
    out.push_str("\nTable 1 groups (fully wet seed strip; the paper prints the expressions only)\n");
    out.push_str(&format!(
        "  {:<40} {:>11}  {:>11}  {:>11}  {:>11}\n",
        "version", "r_F N m^2", "zeta", "eta s^2", "q 1/m"
    ));
    for (name, v) in [
        ("paper as printed (Sum EI, eps_o 2.5e-6)", &g.paper_literal),
        ("Sum E_i I_i, corrected inputs", &g.sum_ei),
        ("bonded section (bmac)", &g.bonded),
    ] {
        out.push_str(&format!(
            "  {name:<40} {:>11.4e}  {:>11.4e}  {:>11.4e}  {:>11.4e}\n",
            v.flexural_rigidity_n_m2, v.zeta, v.eta_s2, v.q_per_m
        ));
    }
    out.push_str(&format!(
        "  bonded / Sum E_i I_i rigidity: {:.3}\n  {}\n",
        g.rigidity_ratio_bonded_over_sum, g.explanation
    ));
}
