//! `bmac reproduce`'s results: the seed paper's (Kumar et al., *Micro* 2023, 3, 785) Table 3,
//! Fig. 7, the trends of Figs. 10–13 and Table 1's groups, rerun with bmac's corrected model, each
//! beside the paper's number, as a typed [`Report`]. `output::reproduce` formats it; the CLI
//! writes it. `docs/errata.md` lists what bmac does instead where the paper is wrong.
//!
//! The seed design is compiled in (`designs/seed-bmac.toml`), so the report needs no file.

mod fig7;
mod table1;
mod table3;
mod trends;

use serde::Serialize;

pub use fig7::Fig7;
pub use table1::{Groups, Table1};
pub use table3::{Table3, Table3Row};
pub use trends::{Shapes, Trend};

use crate::calibrate::least_squares::FitError;
use crate::design::{Catalog, DesignError, SourceFile};
use crate::sim::{BudgetExceeded, Fidelity};

/// The seed design, compiled in.
const SEED_DESIGN: &str = include_str!("../../designs/seed-bmac.toml");

/// Why the report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// The compiled-in seed design did not resolve.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The HSMAC run of Fig. 7 was refused by its work budget.
    #[error(transparent)]
    Budget(#[from] BudgetExceeded),
    /// The HSMAC run of Fig. 7 ended with a failed status.
    #[error("the HSMAC run of Fig. 7 failed: {0}")]
    Run(&'static str),
    /// ψ could not be fitted to the HSMAC front of Fig. 7.
    #[error("fitting the HSMAC front: {0}")]
    Fit(#[from] FitError),
}

/// Every result of `bmac reproduce`, and the files it wrote (filled in by the caller).
#[derive(Debug, Serialize)]
pub struct Report {
    pub schema: &'static str,
    pub table3: Table3,
    pub fig7: Fig7,
    pub trends: Vec<Trend>,
    pub table1: Table1,
    pub files: Vec<String>,
}

/// The seed design, resolved against the built-in catalog.
fn seed() -> Result<crate::design::Design, DesignError> {
    crate::design::parse(&SourceFile::new("designs/seed-bmac.toml", SEED_DESIGN.into()), &Catalog::builtin())
}

/// Root mean square of `values`.
fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// Every result of the report (no files yet), and the shapes of its figures.
pub fn solve() -> Result<(Report, Shapes), ReproduceError> {
    let design = seed()?;
    let mut spec = design.spec.clone();
    spec.fidelity = Fidelity::Reduced;
    let (trend_list, shapes) = trends::trends(&spec);
    let report = Report {
        schema: "bmac.reproduce/1",
        table3: table3::table3(&spec),
        fig7: fig7::fig7(&design.spec)?,
        trends: trend_list,
        table1: table1::table1(&spec),
        files: Vec::new(),
    };
    Ok((report, shapes))
}
