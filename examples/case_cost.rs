//! Time one reduced case through the planner (development aid).
fn main() {
    let design =
        bmac::design::load(std::path::Path::new("designs/seed-bmac.toml"), &bmac::design::Catalog::builtin()).unwrap();
    let spec = design.spec;
    let n = 200_000;
    let t = std::time::Instant::now();
    let mut acc = 0.0;
    for _ in 0..n {
        let r = bmac::sim::run(&spec).unwrap();
        acc += r.actuation_time.unwrap();
    }
    println!("{:.3} us per case ({acc})", t.elapsed().as_secs_f64() / n as f64 * 1e6);
}
