//! The meshes: the strip of a frame as hexahedra through its layers and across its width, with
//! its point and cell arrays, and the pad as one box. [`super::encode`] writes them out.

use super::encode::{Kind, Raw, VtuWriter};
use super::{
    Compression, Frame, Pad, Section, VtkError, CELL_ARRAYS, FIELD_ARRAYS, LAYER_PAD, LAYER_PAPER, LAYER_TAPE,
    POINT_ARRAY,
};

/// Hexahedron connectivity for a structured block of `ni × nk × nj` cells whose points are
/// numbered `(i·(nk+1) + k)·(nj+1) + j`, with point level `k + 1` below level `k` in the local
/// normal direction (so `i`, `j`, `−k` is right-handed). Appends Int64 connectivity and offsets.
fn hex_connectivity(ni: usize, nk: usize, nj: usize, conn: &mut Raw, offsets: &mut Raw) {
    let (pk, pj) = (nk + 1, nj + 1);
    let pid = |i: usize, k: usize, j: usize| ((i * pk + k) * pj + j) as i64;
    let mut end = 0i64;
    for i in 0..ni {
        for k in 0..nk {
            for j in 0..nj {
                // Bottom face (lower z: level k + 1), counter-clockwise seen from +z, then top.
                for p in [
                    pid(i, k + 1, j),
                    pid(i + 1, k + 1, j),
                    pid(i + 1, k + 1, j + 1),
                    pid(i, k + 1, j + 1),
                    pid(i, k, j),
                    pid(i + 1, k, j),
                    pid(i + 1, k, j + 1),
                    pid(i, k, j + 1),
                ] {
                    conn.i64(p);
                }
                end += 8;
                offsets.i64(end);
            }
        }
    }
}

/// The `.vtu` file of one strip frame.
pub fn frame_vtu(section: &Section, frame: &Frame, compression: Compression) -> Result<Vec<u8>, VtkError> {
    section.validate()?;
    frame.validate()?;
    let ns = frame.stations.len();
    let (ni, nk, nj) = (ns - 1, section.tape_cells + section.paper_cells, section.width_cells);
    let n_points = ns * (nk + 1) * (nj + 1);
    let n_cells = ni * nk * nj;
    let (mut points, mut displacement) = point_arrays(section, frame, n_points);
    let mut cells = cell_arrays(section, frame, n_cells);
    let mut conn = Raw::with_capacity(64 * n_cells);
    let mut offsets = Raw::with_capacity(8 * n_cells);
    hex_connectivity(ni, nk, nj, &mut conn, &mut offsets);

    let tip = frame.stations[ns - 1];
    let mut w = VtuWriter::new(compression, 4 * (24 * n_points) + 150 * n_cells);
    w.begin(
        Some(&[(FIELD_ARRAYS[0], &[frame.time][..]), (FIELD_ARRAYS[1], &[tip.x, 0.0, tip.z][..])]),
        n_points,
        n_cells,
    );
    w.open("PointData", &format!(" Vectors=\"{POINT_ARRAY}\""));
    w.array(POINT_ARRAY, Kind::F64, 3, &mut displacement)?;
    w.close("PointData");
    w.open("CellData", &format!(" Scalars=\"{}\"", CELL_ARRAYS[1]));
    w.array(CELL_ARRAYS[0], Kind::U8, 1, &mut cells.layer)?;
    for (name, raw) in CELL_ARRAYS[1..].iter().zip(cells.values.iter_mut()) {
        w.array(name, Kind::F64, 1, raw)?;
    }
    w.close("CellData");
    w.geometry(&mut points, &mut conn, &mut offsets, n_cells)?;
    Ok(w.end())
}

/// The point coordinates and displacements, point (i, k, j) at (i·pk + k)·pj + j: each station's
/// section line at lever arm (h_ref − ζ_k) from the reference line, across the width.
fn point_arrays(sec: &Section, frame: &Frame, n_points: usize) -> (Raw, Raw) {
    let (pk, pj) = (sec.tape_cells + sec.paper_cells + 1, sec.width_cells + 1);
    let lever: Vec<f64> = (0..pk).map(|k| sec.ref_height - sec.zeta(k)).collect();
    let ys: Vec<f64> = (0..pj).map(|j| -0.5 * sec.width + sec.width * j as f64 / sec.width_cells as f64).collect();
    let mut points = Raw::with_capacity(24 * n_points);
    let mut displacement = Raw::with_capacity(24 * n_points);
    for st in &frame.stations {
        let (sin, cos) = st.theta.sin_cos();
        for &d in &lever {
            let px = st.x - d * sin;
            let pz = st.z + d * cos;
            let (ux, uz) = (px - st.s, pz - d);
            for &y in &ys {
                points.f64s(&[px, y, pz]);
                displacement.f64s(&[ux, 0.0, uz]);
            }
        }
    }
    (points, displacement)
}

/// The cell arrays in `CELL_ARRAYS` order: `layer`, then the five f64 arrays.
struct CellArrays {
    layer: Raw,
    values: [Raw; 5],
}

/// Cell (i, k, j) at (i·nk + k)·nj + j; tape levels k < tape_cells first. The stress varies
/// linearly across each layer between its face values; the paper-only arrays are NaN on tape
/// cells.
fn cell_arrays(sec: &Section, frame: &Frame, n_cells: usize) -> CellArrays {
    let nk = sec.tape_cells + sec.paper_cells;
    let mut layer = Raw::with_capacity(n_cells);
    let mut values: [Raw; 5] = std::array::from_fn(|_| Raw::with_capacity(8 * n_cells));
    for iv in &frame.intervals {
        let s = iv.stress;
        for k in 0..nk {
            let (code, sigma) = if k < sec.tape_cells {
                let w = (k as f64 + 0.5) / sec.tape_cells as f64;
                (LAYER_TAPE, s.tape_free_face + (s.tape_interface - s.tape_free_face) * w)
            } else {
                let w = ((k - sec.tape_cells) as f64 + 0.5) / sec.paper_cells as f64;
                (LAYER_PAPER, s.paper_interface + (s.paper_free_face - s.paper_interface) * w)
            };
            // The paper's own fields are NaN on the tape (as on the pad): no reader colours
            // the tape by the paper's saturation or swelling.
            let row = if code == LAYER_TAPE {
                [f64::NAN, f64::NAN, f64::NAN, iv.curvature_per_m, sigma]
            } else {
                [iv.saturation, iv.paper_modulus_pa, iv.hygro_strain, iv.curvature_per_m, sigma]
            };
            for _ in 0..sec.width_cells {
                layer.u8(code);
                for (raw, v) in values.iter_mut().zip(row) {
                    raw.f64(v);
                }
            }
        }
    }
    CellArrays { layer, values }
}

/// The `.vtu` file of the pad: one hexahedron, `layer` = 2, zero displacement.
pub fn pad_vtu(section: &Section, pad: &Pad, compression: Compression) -> Result<Vec<u8>, VtkError> {
    section.validate()?;
    pad.validate()?;
    let half = 0.6 * section.width;
    let (z_near, z_far) = (pad.near_face, pad.near_face + pad.thickness);
    // Same numbering as the strip: level 0 is the larger z.
    let mut points = Raw::with_capacity(8 * 24);
    for x in [pad.x_min, pad.x_max] {
        for z in [z_far, z_near] {
            for y in [-half, half] {
                points.f64s(&[x, y, z]);
            }
        }
    }
    let mut conn = Raw::with_capacity(64);
    let mut offsets = Raw::with_capacity(8);
    hex_connectivity(1, 1, 1, &mut conn, &mut offsets);
    let mut layer = Raw::with_capacity(1);
    layer.u8(LAYER_PAD);
    let mut displacement = Raw::with_capacity(8 * 24);
    displacement.f64s(&[0.0; 24]);
    let mut w = VtuWriter::new(compression, 4096);
    w.begin(None, 8, 1);
    w.open("PointData", &format!(" Vectors=\"{POINT_ARRAY}\""));
    w.array(POINT_ARRAY, Kind::F64, 3, &mut displacement)?;
    w.close("PointData");
    w.open("CellData", " Scalars=\"layer\"");
    w.array("layer", Kind::U8, 1, &mut layer)?;
    w.close("CellData");
    w.geometry(&mut points, &mut conn, &mut offsets, 1)?;
    Ok(w.end())
}
