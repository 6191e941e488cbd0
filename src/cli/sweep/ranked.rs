//! The ranked table as text: the rows, the ties, and the selected design with its rule.

use crate::size::g;
use crate::sweep::run::{self, Ranked};
use crate::sweep::{Constraint, Metric, Objective, SelectRule};

/// The ranked table as text, and the selected design with the rule that selected it.
pub fn ranked_text(r: &Ranked, objectives: &[Objective], constraints: &[Constraint], rule: &SelectRule) -> String {
    let mut metrics: Vec<Metric> = vec![Metric::ActuationTimeS];
    for m in objectives.iter().map(|o| o.metric).chain(constraints.iter().map(|c| c.metric)) {
        if !metrics.contains(&m) {
            metrics.push(m);
        }
    }
    let score_name = match rule {
        SelectRule::Weighted(_) => Some("score_S"),
        SelectRule::Knee => Some("knee_D"),
        SelectRule::Lexicographic => None,
    };
    let mut out = String::new();
    let objectives_text: Vec<String> = objectives.iter().map(|o| format!("{} {}", o.metric, o.sense.name())).collect();
    if r.top.is_empty() {
        out.push_str("no rows to rank\n");
        return out;
    }
    out.push_str(&format!(
        "ranked top {} (feasible first, by Pareto rank, then by the {} rule{}; then by case index):\n",
        r.top.len(),
        rule.name(),
        if objectives.is_empty() {
            String::from(": no objectives, every feasible case is rank 1")
        } else {
            format!(" over {}", objectives_text.join(", "))
        }
    ));
    let rows = ranked_rows_text(r, &metrics, score_name);
    out.push_str(&aligned(&rows));
    out.push('\n');
    out.push_str(&ties_text(r, objectives));
    match r.selected() {
        None => out.push_str("selected: none (no feasible case)\n"),
        Some(s) => out.push_str(&selected_text(r, s, objectives, rule)),
    }
    out
}

/// How many cases the samples cannot tell from the best, and what would.
pub(super) fn ties_text(r: &Ranked, objectives: &[Objective]) -> String {
    let Some(first) = objectives.first().filter(|_| r.tied > 0) else { return String::new() };
    let next: Vec<String> = objectives[1..].iter().map(|o| format!("{} {}", o.metric, o.sense.name())).collect();
    let by = if next.is_empty() { format!("its estimate of {}", first.metric) } else { next.join(", then ") };
    let mut out = match r.tied {
        1 => format!("tied: none; no other feasible case's 95 % interval on {} overlaps the best's\n", first.metric),
        n => format!(
            "tied: {n} feasible cases are statistically tied with the best on {} (95 % intervals overlap; `=` in the table), selected among them by {by}\n",
            first.metric
        ),
    };
    if r.tied > 1 {
        match r.separating_factor {
            Some(f) => out.push_str(&format!(
                "      about {} times the [robustness] samples would separate the first two (intervals shrink as 1/sqrt(samples))\n",
                g(f.max(1.0).ceil())
            )),
            None => out.push_str("      the first two have the same estimate: no sample count separates them\n"),
        }
    }
    out.push('\n');
    out
}

/// The ranked table: position, case id, rank, the varied keys, the metrics, the score, the status.
pub(super) fn ranked_rows_text(r: &Ranked, metrics: &[Metric], score_name: Option<&str>) -> Vec<Vec<String>> {
    let c = &r.columns;
    let mut header: Vec<String> = vec!["#".into(), "case_id".into(), "rank".into()];
    header.extend(c.keys().iter().cloned());
    header.extend(metrics.iter().map(|m| m.name().to_string()));
    if let Some(s) = score_name {
        header.push(s.into());
    }
    header.push("status".into());
    let mut rows = vec![header];
    for row in &r.top {
        let position = if row.tied_with_best { format!("{}=", row.position) } else { row.position.to_string() };
        let mut cells =
            vec![position, row.fields[0].clone(), row.rank.map(|x| x.to_string()).unwrap_or_else(|| "-".into())];
        for i in 2..2 + c.keys().len() {
            cells.push(number_cell(&row.fields[i]));
        }
        for m in metrics {
            cells.push(number_cell(&row.fields[c.metric(*m)]));
        }
        if score_name.is_some() {
            cells.push(row.score.map(|s| format!("{s:.4}")).unwrap_or_else(|| "-".into()));
        }
        cells.push(row.fields[c.tail("status")].clone());
        rows.push(cells);
    }
    rows
}

/// The selected case: the rule's reason, its keys and every metric it has.
pub(super) fn selected_text(r: &Ranked, s: &run::RankedRow, objectives: &[Objective], rule: &SelectRule) -> String {
    let c = &r.columns;
    let objectives_text: Vec<String> = objectives.iter().map(|o| format!("{} {}", o.metric, o.sense.name())).collect();
    let mut out = String::new();
    let how = match rule {
        SelectRule::Lexicographic if objectives.is_empty() => "the first feasible case".to_string(),
        SelectRule::Lexicographic => format!(
            "among the non-dominated feasible cases, the best {} (ties by the next objective)",
            objectives_text.join(", then ")
        ),
        SelectRule::Weighted(w) => {
            let terms: Vec<String> =
                objectives.iter().zip(w).map(|(o, w)| format!("{}*n({})", g(*w), o.metric)).collect();
            format!(
                "the smallest S = {} over objectives normalised to [0, 1] on the feasible cases{}",
                terms.join(" + "),
                s.score.map(|x| format!(" (S = {x:.4})")).unwrap_or_default()
            )
        }
        SelectRule::Knee => format!(
            "the first-front case farthest from the hyperplane through the front's extremes{}",
            s.score.map(|x| format!(" (D = {x:.4} in normalised objectives)")).unwrap_or_default()
        ),
    };
    out.push_str(&format!(
        "selected by rule {}: case {} (case_index {}): {}\n",
        rule.name(),
        s.fields[0],
        s.fields[1],
        how
    ));
    let keys: Vec<String> = c.keys().iter().enumerate().map(|(j, k)| format!("{k} = {}", s.fields[2 + j])).collect();
    out.push_str(&format!("  {}\n", keys.join(", ")));
    let ms: Vec<String> = Metric::ALL
        .iter()
        .filter(|m| !s.fields[c.metric(**m)].is_empty())
        .map(|m| format!("{} = {}", m.name(), number_cell(&s.fields[c.metric(*m)])))
        .collect();
    out.push_str(&format!("  {}\n", ms.join(", ")));
    out
}

pub(super) fn number_cell(text: &str) -> String {
    if text.is_empty() {
        return "-".into();
    }
    match text.parse::<f64>() {
        Ok(x) => sig(x, 6),
        Err(_) => text.to_string(),
    }
}

/// `x` with `n` significant digits, no trailing zeros.
pub(super) fn sig(x: f64, n: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{}", x + 0.0);
    }
    let e = x.abs().log10().floor() as i32;
    if !(-4..=9).contains(&e) {
        return format!("{:.*e}", (n - 1).max(0) as usize, x);
    }
    let digits = (n - 1 - e).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Rows of cells as left-aligned columns.
pub(crate) fn aligned(rows: &[Vec<String>]) -> String {
    let n = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> =
        (0..n).map(|j| rows.iter().filter_map(|r| r.get(j)).map(|c| c.chars().count()).max().unwrap_or(0)).collect();
    let mut out = String::new();
    for r in rows {
        let mut line = String::new();
        for (j, cell) in r.iter().enumerate() {
            if j > 0 {
                line.push_str("  ");
            }
            line.push_str(cell);
            if j + 1 < r.len() {
                line.push_str(&" ".repeat(widths[j] - cell.chars().count()));
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}
