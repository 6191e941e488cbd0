//! Time quasi-static solves of a loaded strip (development aid).
use bmac::beam::{statics::StaticSolver, ProfilePiece, StripProfile};
fn main() {
    for nodes in [200, 800] {
        let wet = ProfilePiece { compression: 1e-10, ..ProfilePiece::unloaded(0.01, 43.16, 3.6e-7, 1.3e-3) };
        let dry = ProfilePiece::unloaded(0.01, 0.0, 2.1e-6, 6.7e-4);
        let solver = StaticSolver::new(nodes);
        let n = 2000;
        let t = std::time::Instant::now();
        let mut acc = 0.0;
        for k in 0..n {
            let l = 0.005 + 0.01 * k as f64 / n as f64;
            let profile =
                StripProfile::new(vec![ProfilePiece { length: l, ..wet }, ProfilePiece { length: 0.02 - l, ..dry }]);
            acc += solver.solve(&profile).unwrap().pose_at(0.02).z;
        }
        println!("{nodes} nodes: {:.2} us per solve ({acc})", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    }
}
