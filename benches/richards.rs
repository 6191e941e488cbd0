//! Cost of the Richards models (issue 24) against the sharp-front reduced model, on the seed
//! strip (Whatman 41, 20 mm x 4 mm, psi = 8.344 mm2/s) with a van Genuchten estimate (n = 3,
//! theta_r = 0, theta_s = porosity 0.75, alpha chosen so that the sorptivity is Lucas-Washburn's
//! phi sqrt(psi)), and the effect of the swelling exponent A on the travel.
//!
//! `cargo bench --bench richards`. Medians of repeated runs; the machine is shared.

use std::path::Path;

#[path = "support/timing.rs"]
mod timing;

use bmac::design::Catalog;
use bmac::flow::richards::column::{Column, ColumnSegment, ColumnSettings};
use bmac::flow::richards::Similarity;
use bmac::materials::hydraulic::{Hydraulic, RetentionCurve};
use bmac::sim::richards_strip::RichardsStrip;
use timing::median_time;

/// The Grade 41 estimate (n = `n`, sorptivity matched to its Washburn coefficient).
fn grade41(n: f64) -> Hydraulic {
    Similarity::washburn_matched(n, 0.75, 8.344e-6, 2e-12 * 998.2 * 9.80665 / 1.002e-3).expect("profile")
}

fn main() {
    let design = bmac::design::load(Path::new("designs/seed-bmac.toml"), &Catalog::builtin()).expect("seed design");
    let mut spec = design.spec;
    spec.fidelity = bmac::sim::Fidelity::Reduced;
    let h = grade41(3.0);
    println!(
        "Grade 41 estimate, n = 3: alpha = {:.6} 1/m",
        match h.curve {
            RetentionCurve::VanGenuchten { alpha, .. } => alpha,
            _ => 0.0,
        }
    );
    let sharp = median_time(|| drop(std::hint::black_box(bmac::sim::run(&spec))), 1.0);
    let profile_time = median_time(|| drop(std::hint::black_box(Similarity::solve(&h, 0.0, 1.0))), 1.0);
    let profile = Similarity::solve(&h, 0.0, 1.0).expect("profile");
    let strip =
        RichardsStrip { laminate: spec.laminate, length: spec.strip_length, profile: profile.clone(), intervals: 200 };
    let travel_time = median_time(
        || {
            std::hint::black_box(strip.tip(20.0));
        },
        0.5,
    );
    let area = spec.laminate.width * spec.laminate.paper.thickness;
    let seg = ColumnSegment { length: spec.strip_length, area, rise: 0.0, hydraulic: h, initial: 0.0, cells: 200 };
    let column_time = median_time(
        || {
            let mut c = Column::new(&[seg], ColumnSettings::default());
            c.advance_to(48.0).expect("column");
        },
        3.0,
    );
    let mut c = Column::new(&[seg], ColumnSettings::default());
    c.advance_to(48.0).expect("column");
    println!("| model | wall time (ms) |");
    println!("|---|---:|");
    println!("| sharp reduced, whole `sim::run` (seed, reduced) | {:.4} |", sharp * 1e3);
    println!("| similarity profile, one solve (once per material and inlet) | {:.4} |", profile_time * 1e3);
    println!("| reduced Richards tip travel at one time (200 Simpson intervals) | {:.4} |", travel_time * 1e3);
    println!(
        "| full Richards column, 200 cells, 0-48 s ({} steps, {} Picard iterations) | {:.2} |",
        c.steps,
        c.iterations,
        column_time * 1e3
    );
    let l = |t: f64| (8.344e-6 * t).sqrt().min(spec.strip_length);
    let kappa = spec.laminate.section_at(1.0).eigencurvature;
    println!("\n| t (s) | sharp front: travel (mm) | Richards A = 1 (mm) | Richards A = 2 (mm) |");
    println!("|---|---:|---:|---:|");
    for t in [2.0, 5.0, 10.0, 20.0, 40.0] {
        let sharp = (1.0 - (kappa * l(t)).cos()) / kappa + (spec.strip_length - l(t)) * (kappa * l(t)).sin();
        let mut two = strip.clone();
        two.laminate.paper.hygro_strain_exponent = 2.0;
        println!("| {t} | {:.4} | {:.4} | {:.4} |", sharp * 1e3, strip.tip(t).1 * 1e3, two.tip(t).1 * 1e3);
    }
}
