//! Time to write one VTK strip frame (issue 9: well under 1 ms for a 200-station strip).
//!
//! `cargo bench --bench vtk`. Medians of repeated runs on one core; the machine is shared, so
//! compare rows by ratio. Columns: encoding the `.vtu` bytes in memory (`frame_vtu`: building
//! the arrays, base64, XML), and the whole `AnimationWriter::push` (encoding plus the atomic
//! write of the `.vtu` and the rewritten `.pvd`, each with an fsync).

#[path = "../tests/vtk_support/mod.rs"]
mod vtk_support;

use std::time::Instant;

use bmac::output::vtk::{frame_vtu, AnimationWriter, Compression, Frame, VtkOptions};

fn median_time(mut f: impl FnMut(), budget_s: f64) -> f64 {
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < 5 || (start.elapsed().as_secs_f64() < budget_s && times.len() < 500) {
        let t = Instant::now();
        f();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn main() {
    let section = vtk_support::section();
    println!("| stations | cells | compression | file size (kB) | encode (ms) | push incl. atomic writes (ms) |");
    println!("|---|---|---|---|---|---|");
    for n in [200usize, 2000] {
        // 200 (or 2000) stations: n − 1 equal intervals, plus none at the front (it is at the tip).
        let frame = vtk_support::frame(1.0, n - 1, 60.0, vtk_support::LENGTH);
        assert_eq!(frame.stations.len(), n);
        for compression in [Compression::None, Compression::Zlib { level: 1 }, Compression::Zlib { level: 6 }] {
            let size = frame_vtu(&section, &frame, compression).unwrap().len();
            let encode = median_time(
                || {
                    std::hint::black_box(frame_vtu(&section, &frame, compression).unwrap());
                },
                1.0,
            );
            let dir = tempfile::tempdir().unwrap();
            let opts = VtkOptions { compression, ..VtkOptions::default() };
            let mut writer = AnimationWriter::create(dir.path(), section, None, opts).unwrap();
            let mut f: Frame = frame.clone();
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
                "| {n} | {} | {label} | {:.0} | {:.3} | {:.3} |",
                (n - 1) * (section.tape_cells + section.paper_cells) * section.width_cells,
                size as f64 / 1e3,
                encode * 1e3,
                push * 1e3
            );
        }
    }
}
