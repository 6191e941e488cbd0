//! Unit tests of the VTK writer: files read back through vtkio (an independent reader), cell
//! volumes, the pad box, refused inputs and exact numbers in the XML.

use super::encode::fmt_f64;
use super::*;
use vtkio::model::{Attribute, ByteOrder, CellType, DataArray, DataSet, ElementType, Vtk};

fn section() -> Section {
    Section {
        width: 5e-3,
        paper_thickness: 180e-6,
        tape_thickness: 60e-6,
        ref_height: 90e-6,
        paper_cells: 2,
        tape_cells: 3,
        width_cells: 4,
    }
}

/// A uniform arc of curvature `kappa` over `n` intervals of a 30 mm strip, with known
/// per-interval values (interval `i` has saturation `i / n`, stresses scaled by `i + 1`).
fn arc_frame(time: f64, n: usize, kappa: f64) -> Frame {
    let len = 30e-3;
    let stations = (0..=n)
        .map(|i| {
            let s = len * i as f64 / n as f64;
            let (x, z) =
                if kappa == 0.0 { (s, 0.0) } else { ((kappa * s).sin() / kappa, (1.0 - (kappa * s).cos()) / kappa) };
            Station { s, x, z, theta: kappa * s }
        })
        .collect();
    let intervals = (0..n)
        .map(|i| {
            let f = (i + 1) as f64;
            Interval {
                saturation: i as f64 / n as f64,
                paper_modulus_pa: 2e9,
                hygro_strain: 1e-3,
                curvature_per_m: kappa,
                stress: LayerStress {
                    tape_free_face: 1e6 * f,
                    tape_interface: 4e6 * f,
                    paper_interface: -2e6 * f,
                    paper_free_face: -6e6 * f,
                },
            }
        })
        .collect();
    Frame { time, stations, intervals }
}

struct ReadBack {
    points: Vec<f64>,
    connectivity: Vec<u64>,
    offsets: Vec<u64>,
    types: Vec<CellType>,
    cell: Vec<(String, ElementType, Vec<f64>)>,
    point: Vec<(String, ElementType, Vec<f64>)>,
}

fn read_back(bytes: &[u8]) -> ReadBack {
    let vtk = Vtk::parse_xml(bytes).expect("vtkio reads the file");
    assert_eq!(vtk.byte_order, ByteOrder::LittleEndian);
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else { panic!("not an UnstructuredGrid") };
    assert_eq!(pieces.len(), 1);
    let piece = pieces.into_iter().next().unwrap().into_loaded_piece_data(None).unwrap();
    let arrays = |attrs: Vec<Attribute>| {
        attrs
            .into_iter()
            .map(|a| match a {
                Attribute::DataArray(DataArray { name, elem, data }) => (name, elem, data.cast_into::<f64>().unwrap()),
                Attribute::Field { name, .. } => panic!("unexpected field {name}"),
            })
            .collect::<Vec<_>>()
    };
    let (connectivity, offsets) = piece.cells.cell_verts.into_xml();
    ReadBack {
        points: piece.points.cast_into::<f64>().unwrap(),
        connectivity,
        offsets,
        types: piece.cells.types,
        cell: arrays(piece.data.cell),
        point: arrays(piece.data.point),
    }
}

fn field_values(bytes: &[u8], name: &str) -> Vec<f64> {
    let text = std::str::from_utf8(bytes).unwrap();
    let start = text.find(&format!("Name=\"{name}\"")).unwrap_or_else(|| panic!("{name} in the file"));
    let open = start + text[start..].find('>').unwrap() + 1;
    let close = open + text[open..].find('<').unwrap();
    text[open..close].split_whitespace().map(|v| v.parse().unwrap()).collect()
}

fn cell_array<'a>(rb: &'a ReadBack, name: &str) -> &'a [f64] {
    &rb.cell.iter().find(|(n, _, _)| n == name).unwrap_or_else(|| panic!("cell array {name}")).2
}

/// Smallest corner Jacobian determinant of each hexahedron (VTK node order).
fn min_corner_jacobians(points: &[f64], connectivity: &[u64]) -> Vec<f64> {
    // Each corner's three edge neighbours, ordered so that the triple is right-handed.
    const NEIGHBOURS: [[usize; 3]; 8] =
        [[1, 3, 4], [2, 0, 5], [3, 1, 6], [0, 2, 7], [7, 5, 0], [4, 6, 1], [5, 7, 2], [6, 4, 3]];
    let p = |i: u64| [points[3 * i as usize], points[3 * i as usize + 1], points[3 * i as usize + 2]];
    connectivity
        .chunks(8)
        .map(|c| {
            NEIGHBOURS
                .iter()
                .enumerate()
                .map(|(corner, nb)| {
                    let o = p(c[corner]);
                    let e: Vec<[f64; 3]> = nb
                        .iter()
                        .map(|&k| {
                            let q = p(c[k]);
                            [q[0] - o[0], q[1] - o[1], q[2] - o[2]]
                        })
                        .collect();
                    let (a, b, d) = (e[0], e[1], e[2]);
                    let cross = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
                    cross[0] * d[0] + cross[1] * d[1] + cross[2] * d[2]
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

#[test]
fn round_trip_through_vtkio_keeps_names_sizes_and_values() {
    let sec = section();
    let n = 20;
    let kappa = 60.0;
    let frame = arc_frame(1.25, n, kappa);
    for compression in [Compression::None, Compression::Zlib { level: 6 }] {
        let bytes = frame_vtu(&sec, &frame, compression).unwrap();
        let rb = read_back(&bytes);
        check_sizes_and_names(&rb, &sec, n);
        check_cell_values(&rb, &sec, n, kappa);
        check_points(&rb, &sec, &frame);
        // Field data: exact time and tip.
        assert_eq!(field_values(&bytes, "TimeValue"), vec![1.25]);
        let tip = frame.stations[n];
        assert_eq!(field_values(&bytes, "TipPosition"), vec![tip.x, 0.0, tip.z]);
    }
}

fn check_sizes_and_names(rb: &ReadBack, sec: &Section, n: usize) {
    let (nk, nj) = (sec.tape_cells + sec.paper_cells, sec.width_cells);
    let n_points = (n + 1) * (nk + 1) * (nj + 1);
    let n_cells = n * nk * nj;
    assert_eq!(rb.points.len(), 3 * n_points);
    assert_eq!(rb.types.len(), n_cells);
    assert!(rb.types.iter().all(|t| *t == CellType::Hexahedron));
    assert_eq!(rb.connectivity.len(), 8 * n_cells);
    assert_eq!(rb.offsets.last().copied(), Some(8 * n_cells as u64));
    let names: Vec<&str> = rb.cell.iter().map(|c| c.0.as_str()).collect();
    assert_eq!(names, CELL_ARRAYS);
    for (name, _, data) in &rb.cell {
        assert_eq!(data.len(), n_cells, "{name}");
    }
    assert_eq!(rb.point.len(), 1);
    assert_eq!(rb.point[0].0, POINT_ARRAY);
    assert_eq!(rb.point[0].1, ElementType::Vectors);
    assert_eq!(rb.point[0].2.len(), 3 * n_points);
}

fn check_cell_values(rb: &ReadBack, sec: &Section, n: usize, kappa: f64) {
    let (nk, nj) = (sec.tape_cells + sec.paper_cells, sec.width_cells);
    // Cell (i, k, j) is number (i·nk + k)·nj + j; tape levels first.
    let id = |i: usize, k: usize, j: usize| (i * nk + k) * nj + j;
    let layer = cell_array(rb, "layer");
    let stress = cell_array(rb, "bending_stress_pa");
    let sat = cell_array(rb, "saturation");
    for i in [0, 7, n - 1] {
        let f = (i + 1) as f64;
        for j in 0..nj {
            // Tape: 3 cells between 1 and 4 MPa·f → centres at 1.5, 2.5, 3.5 MPa·f.
            for (k, want) in [(0, 1.5e6), (1, 2.5e6), (2, 3.5e6)] {
                assert_eq!(layer[id(i, k, j)], f64::from(LAYER_TAPE));
                assert!((stress[id(i, k, j)] - want * f).abs() < 1e-6 * f * 1e6, "tape stress {i} {k}");
            }
            // Paper: 2 cells between −2 and −6 MPa·f → −3, −5 MPa·f.
            for (k, want) in [(3, -3e6), (4, -5e6)] {
                assert_eq!(layer[id(i, k, j)], f64::from(LAYER_PAPER));
                assert!((stress[id(i, k, j)] - want * f).abs() < 1e-6 * f * 1e6, "paper stress {i} {k}");
            }
            for k in 0..nk {
                // The paper's fields on paper cells only; NaN on the tape.
                for name in ["saturation", "paper_modulus_pa", "hygro_strain"] {
                    let v = cell_array(rb, name)[id(i, k, j)];
                    assert_eq!(v.is_nan(), k < sec.tape_cells, "{name} at level {k}: {v}");
                }
                if k >= sec.tape_cells {
                    assert_eq!(sat[id(i, k, j)], i as f64 / n as f64);
                }
                assert_eq!(cell_array(rb, "curvature_per_m")[id(i, k, j)], kappa);
            }
        }
    }
}

fn check_points(rb: &ReadBack, sec: &Section, frame: &Frame) {
    let (nk, nj) = (sec.tape_cells + sec.paper_cells, sec.width_cells);
    let n = frame.stations.len() - 1;
    // Points: point (i, k, j) is (i·(nk+1) + k)·(nj+1) + j.
    let pid = |i: usize, k: usize, j: usize| (i * (nk + 1) + k) * (nj + 1) + j;
    let disp = &rb.point[0].2;
    for (i, k, j) in [(0, 0, 0), (n, 0, nj), (n, nk, 2), (5, 3, 1)] {
        let st = frame.stations[i];
        let zeta = sec.zeta(k);
        let d = sec.ref_height - zeta;
        let y = -0.5 * sec.width + sec.width * j as f64 / nj as f64;
        let want = [st.x - d * st.theta.sin(), y, st.z + d * st.theta.cos()];
        let undeformed = [st.s, y, d];
        let q = pid(i, k, j);
        for c in 0..3 {
            assert!((rb.points[3 * q + c] - want[c]).abs() < 1e-15, "point {i} {k} {j} component {c}");
            let u = want[c] - undeformed[c];
            assert!((disp[3 * q + c] - u).abs() < 1e-15, "displacement {i} {k} {j} component {c}");
        }
    }
    // The clamp section does not move; the tape face is on +z.
    for k in 0..=nk {
        assert!(disp[3 * pid(0, k, 0)].abs() < 1e-18 && disp[3 * pid(0, k, 0) + 2].abs() < 1e-18);
    }
    assert!(rb.points[3 * pid(0, 0, 0) + 2] > rb.points[3 * pid(0, nk, 0) + 2]);
}

#[test]
fn compressed_files_are_smaller_and_equal_after_decoding() {
    let sec = section();
    let frame = arc_frame(0.5, 200, 10.0);
    let raw = frame_vtu(&sec, &frame, Compression::None).unwrap();
    let zip = frame_vtu(&sec, &frame, Compression::Zlib { level: 6 }).unwrap();
    assert!(std::str::from_utf8(&zip).unwrap().contains("compressor=\"vtkZLibDataCompressor\""));
    assert!(zip.len() < raw.len() / 2, "{} vs {}", zip.len(), raw.len());
    let (a, b) = (read_back(&raw), read_back(&zip));
    assert_eq!(a.points, b.points);
    assert_eq!(a.connectivity, b.connectivity);
    // Bit for bit (the tape's NaNs included).
    let bits = |rb: &ReadBack| -> Vec<(String, Vec<u64>)> {
        rb.cell.iter().map(|(n, _, v)| (n.clone(), v.iter().map(|x| x.to_bits()).collect())).collect()
    };
    assert!(bits(&a) == bits(&b), "cell arrays differ after decoding");
    assert_eq!(a.point, b.point);
}

#[test]
fn every_cell_has_positive_volume_even_curled_to_a_full_circle() {
    let sec = section();
    let pad = Pad { near_face: 3e-3, x_min: 10e-3, x_max: 20e-3, thickness: 1e-3 };
    let rb = read_back(&pad_vtu(&sec, &pad, Compression::None).unwrap());
    assert!(min_corner_jacobians(&rb.points, &rb.connectivity)[0] > 0.0, "pad");
    // The check itself: swapping the bottom and top faces turns every cell inside out.
    let rb = read_back(&frame_vtu(&sec, &arc_frame(0.0, 10, 30.0), Compression::None).unwrap());
    let flipped: Vec<u64> = rb.connectivity.chunks(8).flat_map(|c| [&c[4..], &c[..4]].concat()).collect();
    assert!(min_corner_jacobians(&rb.points, &flipped).iter().all(|&j| j < 0.0));
    let len = 30e-3;
    for kappa in [0.0, 20.0, 2.0 * std::f64::consts::PI / len, -50.0, 1000.0] {
        for n in [2, 50, 400] {
            let rb = read_back(&frame_vtu(&sec, &arc_frame(0.0, n, kappa), Compression::None).unwrap());
            let jac = min_corner_jacobians(&rb.points, &rb.connectivity);
            assert_eq!(jac.len(), n * 5 * 4);
            let worst = jac.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(worst > 0.0, "kappa {kappa}, {n} intervals: min corner Jacobian {worst}");
        }
    }
}

#[test]
fn pad_box_sits_at_the_gap() {
    let sec = section();
    let pad = Pad { near_face: 3e-3, x_min: 10e-3, x_max: 20e-3, thickness: 1e-3 };
    let bytes = pad_vtu(&sec, &pad, Compression::None).unwrap();
    let rb = read_back(&bytes);
    let z: Vec<f64> = rb.points.chunks(3).map(|p| p[2]).collect();
    assert_eq!(z.iter().copied().fold(f64::INFINITY, f64::min), 3e-3);
    assert_eq!(z.iter().copied().fold(f64::NEG_INFINITY, f64::max), 4e-3);
    let y: Vec<f64> = rb.points.chunks(3).map(|p| p[1]).collect();
    assert!(y.iter().all(|y| y.abs() == 0.6 * sec.width));
    assert_eq!(cell_array(&rb, "layer"), &[f64::from(LAYER_PAD)]);
    assert!(!std::str::from_utf8(&bytes).unwrap().contains("FieldData"));
}

#[test]
fn bad_input_is_refused() {
    let sec = section();
    let good = arc_frame(0.0, 4, 1.0);
    let mut f = good.clone();
    f.intervals.pop();
    assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
    let mut f = good.clone();
    f.stations[2].theta = f64::NAN;
    assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
    let mut f = good.clone();
    f.stations[2].s = f.stations[1].s;
    assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
    let mut f = good.clone();
    f.intervals[1].stress.paper_free_face = f64::INFINITY;
    assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
    let mut f = good.clone();
    f.time = f64::NAN;
    assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
    let f = Frame { time: 0.0, stations: vec![Station::default()], intervals: vec![] };
    assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
    for bad in [
        Section { tape_cells: 1, ..sec },
        Section { paper_cells: 1, ..sec },
        Section { width_cells: 3, ..sec },
        Section { width: 0.0, ..sec },
        Section { paper_thickness: -1.0, ..sec },
        Section { ref_height: f64::NAN, ..sec },
    ] {
        assert!(matches!(frame_vtu(&bad, &good, Compression::None), Err(VtkError::Invalid(_))), "{bad:?}");
    }
    let pad = Pad { near_face: 1e-3, x_min: 2.0, x_max: 1.0, thickness: 1e-3 };
    assert!(matches!(pad_vtu(&sec, &pad, Compression::None), Err(VtkError::Invalid(_))));
}

#[test]
fn numbers_in_xml_read_back_exactly() {
    for v in [0.0, 1.25, 0.1, 1.0 / 3.0, -2.5e-7, 1e-300, 123456.789, 3e20, f64::MIN_POSITIVE, -0.0] {
        let s = fmt_f64(v);
        assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
        assert!(!s.contains(' '));
    }
    assert_eq!(fmt_f64(1.5), "1.5");
    assert_eq!(fmt_f64(2.5e-7), "2.5e-7");
}
