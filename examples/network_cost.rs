//! The cost of one network run: the six-edge, two-valve tree of `tests/it/network.rs`
//! (`tools/reference/assay_network.py`, "asymmetric"), every arrival located, at rtol 1e-12
//! and 1e-9. `cargo run --release --example network_cost`.

use bmac::flow::network::{Edge, Network};
use bmac::flow::PathSegment;
use bmac::materials::WickingMedium;

fn segment(length: f64, width: f64, paper: (f64, f64, f64, f64), incline_deg: f64, faces: f64) -> PathSegment {
    let (thickness, porosity, permeability, capillary_pressure) = paper;
    PathSegment {
        length,
        width,
        incline: incline_deg.to_radians(),
        medium: WickingMedium {
            permeability,
            capillary_pressure,
            porosity,
            thickness,
            viscosity: 1.002e-3,
            density: 998.2,
        },
        evaporation: 0.0,
        exposed_faces: faces,
    }
}

fn main() {
    let g41 = (220e-6, 0.75, 2e-12, 1567.6);
    let g1 = (180e-6, 0.69, 1e-12, 3000.0);
    let edge = |parent, segment| Edge { parent, segment };
    let network = Network {
        edges: vec![
            edge(None, segment(0.02, 4e-3, g41, 0.0, 2.0)),
            edge(Some(0), segment(0.01, 2e-3, g41, 0.0, 2.0)),
            edge(Some(0), segment(0.03, 1.5e-3, g1, 5.0, 1.0)),
            edge(Some(1), segment(0.02, 4e-3, g41, 0.0, 1.0)),
            edge(Some(2), segment(0.015, 1e-3, g1, 0.0, 2.0)),
            edge(Some(4), segment(0.02, 4e-3, g41, 0.0, 1.0)),
        ],
        inlet_pressure: 20.0,
    };
    let targets: Vec<Vec<f64>> = network.edges.iter().map(|e| vec![e.segment.length]).collect();
    for rtol in [1e-12, 1e-9] {
        let runs = 2000;
        let start = std::time::Instant::now();
        let mut last = None;
        for _ in 0..runs {
            last = Some(network.run(&targets, 5000.0, f64::INFINITY, rtol));
        }
        let each = start.elapsed().as_secs_f64() / runs as f64;
        let run = last.unwrap();
        println!(
            "rtol {rtol:e}: {:.1} us a run, {:?} steps, strip arrivals {:?} {:?}",
            each * 1e6,
            run.steps,
            run.times[3],
            run.times[5]
        );
    }
}
