//! What `bmac run --vtk/--plot` costs (issue 9), and that a run without them costs what it did.
//!
//! `cargo bench --bench run_outputs`. Medians on a shared machine; the run-cost ratios are
//! measured interleaved (A, B, A, B, …) in one process, so drifts of the machine hit both.
//!
//! 1. One VTK frame of the seed strip (200 beam nodes, so 200 or 201 stations with the front):
//!    converting the simulation's `StripFrame` (`output::animation::to_vtk_frame`), encoding
//!    the `.vtu` in memory (`output::vtk::frame_vtu`), and the whole push (encoding plus the
//!    atomic writes of the `.vtu` and the rewritten `.pvd`, each with an fsync).
//! 2. `sim::plan` + `Plan::run` of the seed design with an empty request (what `bmac run`
//!    without output flags asks for, the same call as before this issue) against the requests
//!    of `--series`, `--vtk` (100 frames and the actuation frame) and `--vtk --plot`.
//! 3. The same for the full quasi-static model (`fidelity = "full"`, 200 cells).
//! 4. Writing the whole animation folder of the seed (`write_run_animation`, 101 frames) and
//!    the four plots (`write_run_plots`).

use std::path::Path;
use std::time::Instant;

use bmac::design::Catalog;
use bmac::output::animation::{
    frame_times, run_section, to_vtk_frame, write_run_animation, AnimationOptions, FrameSpacing,
};
use bmac::output::vtk::{frame_vtu, AnimationWriter, Compression, Frame, VtkOptions};
use bmac::sim::{self, Request, RunOptions, ValveSpec};

/// Median seconds per call of `f`, calling it in batches of at least ~2 ms for `budget_s`.
fn median_time(mut f: impl FnMut(), budget_s: f64) -> f64 {
    let t = Instant::now();
    f();
    let once = t.elapsed().as_secs_f64().max(1e-9);
    let batch = ((2e-3 / once).ceil() as usize).clamp(1, 100_000);
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < 7 || (start.elapsed().as_secs_f64() < budget_s && times.len() < 2000) {
        let t = Instant::now();
        for _ in 0..batch {
            f();
        }
        times.push(t.elapsed().as_secs_f64() / batch as f64);
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Medians of several run variants, measured interleaved in rounds.
fn interleaved(variants: &[(&str, RunOptions)], spec: &ValveSpec, rounds: usize) -> Vec<f64> {
    let run = |o: &RunOptions| {
        std::hint::black_box(sim::plan(spec, o).expect("within budget").run(o));
    };
    // The batch size from the empty request, the same for every variant.
    let t = Instant::now();
    run(&variants[0].1);
    let batch = ((2e-3 / t.elapsed().as_secs_f64().max(1e-9)).ceil() as usize).clamp(1, 100_000);
    let mut samples = vec![Vec::new(); variants.len()];
    for _ in 0..rounds {
        for (k, (_, o)) in variants.iter().enumerate() {
            let t = Instant::now();
            for _ in 0..batch {
                run(o);
            }
            samples[k].push(t.elapsed().as_secs_f64() / batch as f64);
        }
    }
    samples
        .into_iter()
        .map(|mut s| {
            s.sort_by(f64::total_cmp);
            s[s.len() / 2]
        })
        .collect()
}

/// The requests of `bmac run` with no flags, `--series`, `--vtk`, and `--vtk --plot` (as
/// `src/cli/run.rs` builds them: 400 series samples; 100 frames over t_end; the plots add 400
/// samples, 7 shapes and 7 field times over the wetting).
fn variants(spec: &ValveSpec) -> Vec<(&'static str, RunOptions)> {
    let t_end = spec.t_end;
    let frames = frame_times(t_end, FrameSpacing::Count(100)).unwrap();
    let series = Request::series(t_end, 400);
    let t_wet = bmac::flow::WashburnPath::new(&spec.path, spec.inlet_pressure).full_wet_time().min(t_end);
    let spaced = |a: f64, b: f64, n: usize| (0..=n).map(|k| a + (b - a) * k as f64 / n as f64).collect::<Vec<_>>();
    let mut all_series: Vec<f64> = series.iter().copied().chain(spaced(0.0, 1.25 * t_wet, 400)).collect();
    all_series.sort_by(f64::total_cmp);
    all_series.dedup();
    let mut all_frames: Vec<f64> = frames.iter().copied().chain(spaced(0.0, t_wet, 6)).collect();
    all_frames.sort_by(f64::total_cmp);
    all_frames.dedup();
    let opts = |request: Request| RunOptions { request, ..RunOptions::default() };
    vec![
        ("no output flags (empty request)", opts(Request::default())),
        ("--series (401 rows)", opts(Request { series_times: series.clone(), ..Request::default() })),
        (
            "--vtk (101 frames incl. actuation)",
            opts(Request { frame_times: frames, frame_at_actuation: true, ..Request::default() }),
        ),
        (
            "--series --vtk --plot",
            opts(Request {
                series_times: all_series,
                field_times: spaced(0.0, t_wet, 6),
                frame_times: all_frames,
                frame_at_actuation: true,
            }),
        ),
    ]
}

fn main() {
    let seed = bmac::design::load(Path::new("designs/seed-bmac.toml"), &Catalog::builtin()).expect("seed").spec;
    let options = AnimationOptions::default();

    // 1. One frame of the seed strip at actuation.
    let request = Request { frame_at_actuation: true, ..Request::default() };
    let run_options = RunOptions { request, ..RunOptions::default() };
    let (result, recording) = sim::plan(&seed, &run_options).unwrap().run(&run_options);
    let strip_frame = &recording.frames[0];
    assert_eq!(Some(strip_frame.time), result.actuation_time);
    let section = run_section(&seed, &options);
    let mut frame = Frame::default();
    to_vtk_frame(strip_frame, &mut frame);
    let stations = frame.stations.len();
    println!("## One VTK frame of the seed strip ({} beam nodes, {stations} stations)\n", seed.beam_nodes);
    println!(
        "| compression | file size (kB) | convert StripFrame (ms) | encode .vtu (ms) | push incl. atomic writes (ms) |"
    );
    println!("|---|---|---|---|---|");
    let mut buffer = Frame::default();
    let convert = median_time(
        || {
            to_vtk_frame(std::hint::black_box(strip_frame), std::hint::black_box(&mut buffer));
            std::hint::black_box(&buffer);
        },
        0.5,
    );
    for compression in [Compression::None, Compression::Zlib { level: 1 }, Compression::Zlib { level: 6 }] {
        let size = frame_vtu(&section, &frame, compression).unwrap().len();
        let encode = median_time(
            || {
                std::hint::black_box(frame_vtu(&section, &frame, compression).unwrap());
            },
            1.0,
        );
        let dir = tempfile::tempdir().unwrap();
        let vtk = VtkOptions { compression, ..VtkOptions::default() };
        let mut writer = AnimationWriter::create(dir.path(), section, None, vtk).unwrap();
        let mut f = frame.clone();
        let mut t = 0.0;
        let push = median_time(
            || {
                t += 1.0;
                f.time = t;
                writer.push(&f).unwrap();
            },
            1.0,
        );
        let label = match compression {
            Compression::None => "none".to_string(),
            Compression::Zlib { level } => format!("zlib {level}"),
        };
        println!(
            "| {label} | {:.0} | {:.4} | {:.3} | {:.3} |",
            size as f64 / 1e3,
            convert * 1e3,
            encode * 1e3,
            push * 1e3
        );
    }

    // 2. and 3. Run cost by request.
    for (name, spec, rounds) in [
        ("seed design, reduced model (`fidelity = \"auto\"`)", seed.clone(), 41),
        (
            "seed design, full quasi-static model (`fidelity = \"full\"`, 200 cells)",
            {
                let mut s = seed.clone();
                s.fidelity = sim::Fidelity::Full;
                s
            },
            21,
        ),
    ] {
        let v = variants(&spec);
        let medians = interleaved(&v, &spec, rounds);
        println!("\n## plan + run of the {name}, medians of {rounds} interleaved rounds\n");
        println!("| request | median wall time (ms) | ratio to no output flags |");
        println!("|---|---|---|");
        for ((label, _), m) in v.iter().zip(&medians) {
            println!("| {label} | {:.4} | {:.3} |", m * 1e3, m / medians[0]);
        }
    }

    // 4. Whole folders.
    let v = variants(&seed);
    let (result, recording) = sim::plan(&seed, &v[3].1).unwrap().run(&v[3].1);
    let frames: Vec<_> = recording.frames.iter().collect();
    let write = median_time(
        || {
            let dir = tempfile::tempdir().unwrap();
            write_run_animation(dir.path(), &seed, result.actuation_time, &frames, &options).unwrap();
        },
        3.0,
    );
    println!("\n## Whole outputs of the seed run\n");
    println!("| output | median wall time (ms) |");
    println!("|---|---|");
    println!("| write_run_animation: {} frames, pad and .pvd, uncompressed | {:.1} |", frames.len(), write * 1e3);
    let data = bmac::output::run_plots::RunPlotData {
        design: "seed-bmac",
        series: &recording.series,
        reference_front: &[],
        front_model: "reduced model",
        reference_name: "Lucas-Washburn (exact)",
        frames: &frames[..8.min(frames.len())],
        fields: &recording.fields,
        gap: seed.gap,
        pad_height: seed.pad_height(),
        actuation_time: result.actuation_time,
        strip_start: seed.path.strip_start(),
        path_length: seed.path.length(),
        time_range: Some((0.0, 60.0)),
    };
    let plots = median_time(
        || {
            let dir = tempfile::tempdir().unwrap();
            bmac::output::run_plots::write_run_plots(dir.path(), &data, false).unwrap();
        },
        3.0,
    );
    println!("| write_run_plots: 4 charts, SVG and PNG | {:.1} |", plots * 1e3);
}
