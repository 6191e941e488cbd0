#!/usr/bin/env python3
"""Check a bmac VTK animation folder with real clients: meshio and pyvista.

Usage:
    check_vtk.py RUN_DIR [EXPECTED.json] [--png OUT.png] [--gif OUT.gif]

RUN_DIR holds one STEM.pvd, its frames STEM_NNNNNN.vtu and optionally the pad STEM_pad.vtu
(as written by bmac::output::vtk). Checks, failing with exit code 1 on the first problem:

- every .vtu opens with meshio.read and with pyvista, both give the same points and arrays;
- strip frames have the cell arrays layer, saturation, paper_modulus_pa, hygro_strain,
  curvature_per_m, bending_stress_pa, the point array displacement_m (3 components), and the
  field arrays TimeValue (1 value) and TipPosition (3 values); all cells are hexahedra with a
  positive volume (pyvista compute_cell_sizes); the pad has layer == 2; saturation,
  paper_modulus_pa and hygro_strain are NaN on the tape cells (layer 1) and finite on the paper;
- TipPosition lies on the mesh's tip face: the points whose undeformed x (points minus
  displacement) is largest lie on one straight segment through the reference line's tip, so
  the distance from TipPosition to that line is below 1e-12 m, and its y is 0;
- the .pvd lists every frame file in the folder exactly once, in increasing time order, each
  time equal to the frame's TimeValue, and the pad (if any) as part 1 at every time;
  pyvista.PVDReader gives the same time values and two blocks per time when there is a pad.

EXPECTED.json (optional) holds values the run must reproduce:
    {
      "tolerance_m": 1e-9,                      # default 1e-9
      "times": [0.0, 0.5, 1.0],                 # the exact list of frame times (optional)
      "tips": [{"time": 1.79, "z": 0.003},      # TipPosition of the frame at that time
               {"time": 0.5, "x": 0.0299, "z": 0.0012}],
      "gap_m": 0.003                            # the pad's near face (its lowest z)
    }
A tip entry names the frame by time (matched to 1e-12 s) and may give x and/or z.

--png renders the last frame off-screen, coloured by saturation, with the pad; --gif renders
every frame into an animated GIF. Rendering needs no X server: VTK_DEFAULT_OPENGL_WINDOW
defaults to vtkEGLRenderWindow here.
"""

import json
import os
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

import meshio  # noqa: E402
import numpy as np  # noqa: E402
import pyvista as pv  # noqa: E402

pv.OFF_SCREEN = True

CELL_ARRAYS = ["layer", "saturation", "paper_modulus_pa", "hygro_strain", "curvature_per_m", "bending_stress_pa"]
# The paper's own arrays: NaN on tape cells.
PAPER_ONLY = ["saturation", "paper_modulus_pa", "hygro_strain"]
POINT_ARRAY = "displacement_m"
VTK_HEXAHEDRON = 12


class CheckError(Exception):
    pass


def need(cond, msg):
    if not cond:
        raise CheckError(msg)


def parse_pvd(pvd):
    root = ET.parse(pvd).getroot()
    need(root.tag == "VTKFile" and root.attrib.get("type") == "Collection", f"{pvd}: not a VTK Collection")
    coll = root.find("Collection")
    need(coll is not None, f"{pvd}: no Collection element")
    rows = []
    for ds in coll.findall("DataSet"):
        rows.append((float(ds.attrib["timestep"]), int(ds.attrib.get("part", 0)), ds.attrib["file"]))
    need(rows, f"{pvd}: no DataSet")
    return rows


def check_same(a, b, what):
    a = np.asarray(a)
    b = np.asarray(b)
    need(a.shape == b.shape, f"{what}: shapes differ between meshio {a.shape} and pyvista {b.shape}")
    need(np.array_equal(a, b, equal_nan=True), f"{what}: values differ between meshio and pyvista")


def check_file(path):
    """Open one .vtu with both clients; return a summary dict."""
    m = meshio.read(path)
    g = pv.read(path)
    need(isinstance(g, pv.UnstructuredGrid), f"{path}: pyvista did not read an UnstructuredGrid")
    need(g.n_points == len(m.points) and g.n_points > 0, f"{path}: point counts {g.n_points} vs {len(m.points)}")
    check_same(m.points, g.points, f"{path}: points")
    need(len(m.cells) == 1 and m.cells[0].type == "hexahedron", f"{path}: cells are not all hexahedra")
    need(np.all(g.celltypes == VTK_HEXAHEDRON), f"{path}: pyvista cell types are not all VTK_HEXAHEDRON")
    n_cells = len(m.cells[0].data)
    need(g.n_cells == n_cells, f"{path}: cell counts {g.n_cells} vs {n_cells}")
    volumes = g.compute_cell_sizes(length=False, area=False, volume=True).cell_data["Volume"]
    need(np.all(volumes > 0), f"{path}: {np.sum(volumes <= 0)} cells with non-positive volume (min {volumes.min()})")
    for name, data in m.cell_data.items():
        need(name in g.cell_data, f"{path}: pyvista lacks cell array {name}")
        check_same(data[0], g.cell_data[name], f"{path}: cell array {name}")
    for name, data in m.point_data.items():
        need(name in g.point_data, f"{path}: pyvista lacks point array {name}")
        check_same(data, g.point_data[name], f"{path}: point array {name}")
    need(POINT_ARRAY in m.point_data, f"{path}: no point array {POINT_ARRAY}")
    need(m.point_data[POINT_ARRAY].shape == (len(m.points), 3), f"{path}: {POINT_ARRAY} is not a 3-vector per point")
    layer = m.cell_data.get("layer")
    need(layer is not None, f"{path}: no cell array layer")
    layer = layer[0]
    info = {"path": path, "mesh": g, "cells": n_cells, "volume_min": float(volumes.min())}
    if np.all(layer == 2):
        info["kind"] = "pad"
        info["z_min"] = float(m.points[:, 2].min())
        return info
    info["kind"] = "strip"
    names = list(m.cell_data.keys())
    need(names == CELL_ARRAYS, f"{path}: cell arrays {names}, expected {CELL_ARRAYS}")
    need(set(np.unique(layer)) <= {0, 1}, f"{path}: layer values {np.unique(layer)}")
    for name in PAPER_ONLY:
        values = m.cell_data[name][0]
        need(np.all(np.isnan(values[layer == 1])), f"{path}: {name} is not NaN on the tape cells")
        need(np.all(np.isfinite(values[layer == 0])), f"{path}: {name} is not finite on the paper cells")
    need("TimeValue" in m.field_data and "TipPosition" in m.field_data, f"{path}: field data {list(m.field_data)}")
    t = np.asarray(m.field_data["TimeValue"]).ravel()
    tip = np.asarray(m.field_data["TipPosition"]).ravel()
    need(t.shape == (1,), f"{path}: TimeValue has {t.size} values")
    need(tip.shape == (3,), f"{path}: TipPosition has {tip.size} values")
    check_same(t, np.asarray(g.field_data["TimeValue"]).ravel(), f"{path}: TimeValue")
    check_same(tip, np.asarray(g.field_data["TipPosition"]).ravel(), f"{path}: TipPosition")
    need(tip[1] == 0.0, f"{path}: TipPosition y = {tip[1]}")
    # TipPosition on the tip face: the points of the last station lie on one line in x-z.
    undeformed_x = m.points[:, 0] - m.point_data[POINT_ARRAY][:, 0]
    face = m.points[np.isclose(undeformed_x, undeformed_x.max(), rtol=0, atol=1e-15)][:, [0, 2]]
    need(len(face) >= 2, f"{path}: tip face has {len(face)} points")
    far = face[np.argmax(np.linalg.norm(face - face[0], axis=1))]
    d = far - face[0]
    need(np.linalg.norm(d) > 0, f"{path}: tip face is a point")
    r = tip[[0, 2]] - face[0]
    dist = abs(d[0] * r[1] - d[1] * r[0]) / np.linalg.norm(d)
    need(dist < 1e-12, f"{path}: TipPosition is {dist:.3e} m off the tip face")
    info["time"] = float(t[0])
    info["tip"] = tip
    return info


def render(meshes_at_times, out_png=None, out_gif=None):
    """meshes_at_times: list of (time, strip mesh, pad mesh or None)."""
    strip_all = [s for _, s, _ in meshes_at_times]
    bounds = np.array([s.bounds for s in strip_all] + [p.bounds for _, _, p in meshes_at_times if p is not None])
    lo = bounds[:, [0, 2, 4]].min(axis=0)
    hi = bounds[:, [1, 3, 5]].max(axis=0)
    centre = 0.5 * (lo + hi)
    size = float(np.max(hi - lo))
    fit = (lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])

    def scene(pl, t, strip, pad):
        pl.add_mesh(strip, scalars="saturation", clim=[0, 1], cmap="viridis",
                    scalar_bar_args={"title": "saturation"})
        if pad is not None:
            pl.add_mesh(pad, color="lightgrey", opacity=0.8)
        pl.add_text(f"t = {t:.3f} s", font_size=12)
        # Seen from the -y side, a little from above; fitted to every frame and the pad.
        pl.camera_position = [(centre[0], centre[1] - 2.0 * size, centre[2] + 0.5 * size), tuple(centre), (0, 0, 1)]
        pl.reset_camera(bounds=fit)

    results = {}
    if out_png:
        t, strip, pad = meshes_at_times[-1]
        pl = pv.Plotter(off_screen=True, window_size=(800, 600))
        scene(pl, t, strip, pad)
        img = pl.screenshot(out_png, return_img=True)
        pl.close()
        need(Path(out_png).stat().st_size > 0, f"{out_png} is empty")
        need(img.std() > 1, f"{out_png} is blank")
        results["png"] = out_png
    if out_gif:
        pl = pv.Plotter(off_screen=True, window_size=(640, 480))
        pl.open_gif(out_gif, fps=5)
        for t, strip, pad in meshes_at_times:
            pl.clear()
            scene(pl, t, strip, pad)
            pl.write_frame()
        pl.close()
        import imageio.v3 as iio
        frames = iio.imread(out_gif, index=None)
        need(len(frames) == len(meshes_at_times), f"{out_gif}: {len(frames)} frames, expected {len(meshes_at_times)}")
        results["gif"] = out_gif
    return results


def main(argv):
    args = list(argv)
    out_png = out_gif = None
    for flag in ("--png", "--gif"):
        if flag in args:
            i = args.index(flag)
            need(i + 1 < len(args), f"{flag} needs a file name")
            value = args[i + 1]
            del args[i : i + 2]
            if flag == "--png":
                out_png = value
            else:
                out_gif = value
    need(1 <= len(args) <= 2, __doc__)
    run = Path(args[0])
    expected = json.loads(Path(args[1]).read_text()) if len(args) == 2 else {}
    tol = float(expected.get("tolerance_m", 1e-9))

    pvds = sorted(run.glob("*.pvd"))
    need(len(pvds) == 1, f"{run}: expected one .pvd, found {[p.name for p in pvds]}")
    pvd = pvds[0]
    rows = parse_pvd(pvd)

    infos = {}
    for vtu in sorted(run.glob("*.vtu")):
        infos[vtu.name] = check_file(str(vtu))
    strips = {n: i for n, i in infos.items() if i["kind"] == "strip"}
    pads = {n: i for n, i in infos.items() if i["kind"] == "pad"}
    need(strips, f"{run}: no strip frames")
    need(len(pads) <= 1, f"{run}: more than one pad file")

    part0 = [(t, f) for t, p, f in rows if p == 0]
    part1 = [(t, f) for t, p, f in rows if p == 1]
    times = [t for t, _ in part0]
    need(times == sorted(times) and len(set(times)) == len(times), f"{pvd}: times not strictly increasing: {times}")
    need(sorted(f for _, f in part0) == sorted(strips), f"{pvd}: lists {sorted(f for _, f in part0)}, folder has {sorted(strips)}")
    for t, f in part0:
        need(strips[f]["time"] == t, f"{pvd}: {f} at t = {t} but its TimeValue is {strips[f]['time']}")
    if pads:
        (pad_name,) = pads
        need([t for t, _ in part1] == times and all(f == pad_name for _, f in part1), f"{pvd}: pad not listed at every time")
    else:
        need(not part1, f"{pvd}: lists a part 1 but there is no pad file")

    reader = pv.PVDReader(str(pvd))
    need(list(reader.time_values) == times, f"PVDReader times {reader.time_values} != {times}")
    by_time = {t: strips[f] for t, f in part0}
    pad_mesh = next(iter(pads.values()))["mesh"] if pads else None
    scenes = []
    for t in reader.time_values:
        reader.set_active_time_value(t)
        block = reader.read()
        need(len(block) == (2 if pads else 1), f"PVDReader at t = {t}: {len(block)} blocks")
        strip = block[0]
        need(list(strip.cell_data.keys()) == CELL_ARRAYS, f"PVDReader at t = {t}: arrays {list(strip.cell_data.keys())}")
        need(float(np.asarray(strip.field_data["TimeValue"]).ravel()[0]) == t, f"PVDReader at t = {t}: TimeValue")
        scenes.append((t, strip, block[1] if pads else None))

    if "times" in expected:
        need(times == [float(x) for x in expected["times"]], f"times {times} != expected {expected['times']}")
    for entry in expected.get("tips", []):
        t = float(entry["time"])
        match = [i for tt, i in by_time.items() if abs(tt - t) <= 1e-12]
        need(len(match) == 1, f"no frame at t = {t} (frames at {times})")
        tip = match[0]["tip"]
        for axis, k in (("x", 0), ("y", 1), ("z", 2)):
            if axis in entry:
                err = abs(tip[k] - float(entry[axis]))
                need(err <= tol, f"tip {axis} at t = {t}: {tip[k]!r} vs expected {entry[axis]!r} (off by {err:.3e} m)")
    if "gap_m" in expected:
        need(pads, "expected a pad (gap_m given) but there is none")
        z = next(iter(pads.values()))["z_min"]
        need(abs(z - float(expected["gap_m"])) <= tol, f"pad near face at z = {z}, expected {expected['gap_m']}")

    rendered = render(scenes, out_png, out_gif) if (out_png or out_gif) else {}

    print(f"check_vtk: {run}: {len(strips)} frames at t = {times[0]} .. {times[-1]} s, "
          f"{next(iter(strips.values()))['cells']} cells each, pad: {'yes' if pads else 'no'}, "
          f"min cell volume {min(i['volume_min'] for i in infos.values()):.3e} m^3, "
          f"{len(expected.get('tips', []))} expected tips matched"
          + "".join(f", {k} {v}" for k, v in rendered.items()))
    print("check_vtk: OK")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except CheckError as e:
        print(f"check_vtk: FAILED: {e}", file=sys.stderr)
        sys.exit(1)
