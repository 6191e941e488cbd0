//! Cost of robustness and sensitivity (issue 11): one robust case of the seed valve (256
//! samples, five spreads, the reduced model) and one `bmac sensitivity` design (N = 1024 rows,
//! five ranges, 7168 runs), in memory and through a runs file (the sweep pipeline that
//! `--runs FILE` uses: rows streamed to disk, ranked and rewritten, then read back), on 1 and
//! 2 threads. Library calls, best of several repetitions (the machine is shared); `cargo bench
//! --bench robustness`.

#[path = "support/timing.rs"]
mod timing;

use bmac::design::apply::KeyedDesign;
use bmac::design::{Catalog, SourceFile};
use bmac::sweep::sensitivity;
use timing::best;

const SPREADS: &str = "\n[robustness]\nsamples = 256\n[robustness.relative_sd]\n\"paper.washburn_mm2_per_s\" = 0.10\n\"paper.hygro_strain_max\" = 0.08\n\"paper.modulus_wet_mpa\" = 0.10\n\"paper.thickness_um\" = 0.03\n\"tape.thickness_um\" = 0.02\n";

fn main() {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/designs/seed-bmac.toml")).unwrap() + SPREADS;
    let catalog = Catalog::builtin();
    let design = bmac::design::parse(&SourceFile::new("seed-robust.toml", text), &catalog).unwrap();
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let nominal = bmac::sim::run(&design.spec).unwrap();
    let r = design.robustness.clone().unwrap();
    let (sweep, _) = bmac::sweep::load(std::path::Path::new(&format!("{root}/designs/sensitivity-seed.toml"))).unwrap();
    let sweep = sensitivity::saltelli(&sweep, 1024).unwrap().0;
    println!(
        "| threads | robust case (256 samples) | per sample | sensitivity (N = 1024, k = 5, 7168 runs) | per run | through a runs file | file / memory |"
    );
    println!("|---|---|---|---|---|---|---|");
    let dir = std::env::temp_dir().join(format!("bmac-bench-sens-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let runs = dir.join("runs.csv");
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let case = best(50, || {
            pool.install(|| {
                bmac::robust::evaluate(
                    &keyed,
                    &design.inputs,
                    (&nominal, &bmac::sim::RunOptions::default()),
                    &r,
                    "bench",
                    None,
                )
                .unwrap()
            });
        });
        let sens = best(5, || {
            pool.install(|| sensitivity::run(&keyed, &sweep).unwrap());
        });
        let file = best(5, || {
            let plan = bmac::sweep::Plan::new(&sweep).unwrap();
            let hash = bmac::sweep::base::base_hash(&design, &catalog, &sweep.params);
            let options = bmac::sim::RunOptions::default();
            let format = bmac::sweep::results::FileFormat::Csv;
            let engine = bmac::sweep::engine::Engine::new(&sweep, &plan, keyed, &hash, options, format);
            let settings = bmac::sweep::run::RunSettings {
                out: runs.clone(),
                threads,
                shard: (0, 1),
                resume: false,
                force: true,
                top: 0,
                rule: sweep.select.clone(),
                constraints: Vec::new(),
                progress: &|_| {},
                start: &|_| {},
                cancel: None,
            };
            // The pipeline runs the cases on its own pool of `threads`.
            bmac::sweep::run::run_sweep(&engine, &settings).unwrap();
            sensitivity::from_results(&keyed, &sweep, &runs).unwrap();
        });
        println!(
            "| {threads} | {:.3} ms | {:.2} µs | {:.1} ms | {:.2} µs | {:.1} ms | {:.2} |",
            case * 1e3,
            case * 1e6 / 256.0,
            sens * 1e3,
            sens * 1e6 / 7168.0,
            file * 1e3,
            file / sens
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
