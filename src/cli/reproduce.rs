//! `bmac reproduce [--out DIR] [--format json]`: rerun the seed paper's results (Kumar et al.,
//! *Micro* 2023, 3, 785) with bmac's corrected model and print each beside the paper's number,
//! with the difference (`src/reproduce`); `--out` writes the plots and `reproduce.json`.

use std::path::{Path, PathBuf};

use clap::Args;

use super::{to_json, CliError, Format, Outcome};
use crate::files::folder::check_folder;
use crate::files::{occupied, write_atomic};
use crate::output::plot::{write_chart, Chart, LineChart, Series};
use crate::output::reproduce::{fig11_chart, fig7_chart, table3_chart, text};
use crate::reproduce::{solve, Report, Shapes};

/// Arguments of `bmac reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Write the plots (SVG and PNG) and `reproduce.json` into this directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Overwrite existing files in --out.
    #[arg(long)]
    pub force: bool,
}

/// The stems of the plots `--out` writes (each as `.svg` and `.png`), in writing order.
const PLOT_STEMS: [&str; 6] = ["table3", "fig7", "fig10", "fig12", "fig13", "fig11"];

/// Every file `--out DIR` writes: the plots and `reproduce.json`.
fn output_files(dir: &Path) -> Vec<PathBuf> {
    let plots = PLOT_STEMS.iter().flat_map(|s| [dir.join(format!("{s}.svg")), dir.join(format!("{s}.png"))]);
    plots.chain([dir.join("reproduce.json")]).collect()
}

fn write_plots(dir: &Path, report: &Report, shapes: &Shapes, force: bool) -> Result<Vec<String>, CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError::Failed(format!("cannot create {}: {e}", dir.display())))?;
    let mut charts: Vec<(String, Chart)> =
        vec![("table3".into(), table3_chart(report).into()), ("fig7".into(), fig7_chart(report).into())];
    for (name, lines) in shapes {
        let title = match name.as_str() {
            "fig10" => "Seed Fig. 10: strip shape for strain loading 0..1",
            "fig12" => "Seed Fig. 12: shape vs saturation via the hygro strain",
            _ => "Seed Fig. 13: shape vs saturation via the modulus",
        };
        let mut chart = LineChart::new(title, "x along the clamp axis (mm)", "travel toward the tape (mm)");
        for (label, points) in lines {
            chart = chart.with_series(Series::line(label.clone(), points.clone()));
        }
        charts.push((name.clone(), chart.into()));
    }
    charts.push(("fig11".into(), fig11_chart(report).into()));
    debug_assert!(charts.iter().map(|c| c.0.as_str()).eq(PLOT_STEMS), "PLOT_STEMS lists every chart");
    let mut files = Vec::new();
    for (stem, chart) in &charts {
        let written = write_chart(dir, stem, chart, force)?;
        files.extend(written.iter().map(|p| p.display().to_string()));
    }
    Ok(files)
}

/// Run `bmac reproduce`.
pub fn execute(args: &ReproduceArgs) -> Result<Outcome, CliError> {
    if let Some(dir) = &args.out {
        // Every file it will write, checked before solving.
        check_folder(dir, args.force, |d| output_files(d).into_iter().filter(|p| occupied(p)).collect())?;
    }
    let (mut report, shapes) = solve()?;
    if let Some(dir) = &args.out {
        report.files = write_plots(dir, &report, &shapes, args.force)?;
        let path = dir.join("reproduce.json");
        write_atomic(&path, to_json(&report).as_bytes(), args.force)?;
        report.files.push(path.display().to_string());
    }
    Ok(Outcome::from(match args.format {
        Format::Json => to_json(&report),
        Format::Text => text(&report),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::WriteError;

    /// Issue 21: a plot refused while writing (a file that appeared after the check before
    /// solving) ended in exit 1; it is a refused overwrite, exit 2, and the file is left alone.
    #[test]
    fn a_plot_refused_while_writing_is_a_refused_overwrite() {
        let (report, shapes) = solve().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let mine = dir.path().join("fig7.png");
        std::fs::write(&mine, "mine").unwrap();
        let e = write_plots(dir.path(), &report, &shapes, false).unwrap_err();
        assert!(matches!(&e, CliError::Write(WriteError::Exists(p)) if *p == mine), "{e}");
        assert_eq!(e.exit_code(), 2);
        assert_eq!(std::fs::read_to_string(&mine).unwrap(), "mine");
    }
}
