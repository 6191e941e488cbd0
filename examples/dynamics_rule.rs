//! Measure the quasi-static error against the dynamic beam over wetting speeds (development
//! aid for the model choice's dynamics rule).
use bmac::sim;
fn main() {
    let base = std::fs::read_to_string("designs/seed-bmac.toml").unwrap();
    for zeta in [0.05, 0.01, 0.2] {
        for psi in [8.344, 20.0, 50.0, 90.0, 200.0, 500.0, 2000.0] {
            let text = base
                .replace("grade = \"whatman-41\"", &format!("grade = \"whatman-41\"\nwashburn_mm2_per_s = {psi}"))
                .replace("fidelity = \"auto\"", &format!("fidelity = \"full\"\ncells = 100\ndamping_ratio = {zeta}"))
                .replace("t_end_s = 300.0", &format!("t_end_s = {}", 400.0 / psi * 2.0));
            let file = bmac::design::SourceFile::new("x.toml", text.clone());
            let d = bmac::design::parse(&file, &bmac::design::Catalog::builtin()).unwrap();
            let mut q = d.spec.clone();
            q.beam_mode = sim::BeamMode::QuasiStatic;
            let mut dy = d.spec.clone();
            dy.beam_mode = sim::BeamMode::Dynamic;
            let rq = sim::run(&q).unwrap();
            let rd = sim::run(&dy).unwrap();
            let (tq, td) = (rq.actuation_time.unwrap(), rd.actuation_time.unwrap());
            let period = rq.fidelity_reason.estimates.wet_period;
            println!(
                "zeta {zeta} psi {psi:7.1}: t_qs {tq:.6} t_dyn {td:.6} err {:.3e} T1/t {:.3e} travel err {:.3e} est {:.3e}",
                (tq - td).abs() / td,
                period / tq,
                (rq.tip_travel_max - rd.tip_travel_max).abs() / rd.tip_travel_max,
                rq.fidelity_reason.estimates.dynamics
            );
        }
    }
}
