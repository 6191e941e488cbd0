"""The Python API against the CLI: the same numbers, compared with `==` (issue 25).

The reference of every test is the `bmac` binary of the same checkout, run as a subprocess
(its JSON report, its CSV files, its `.vtu` files): the API must give exactly what the CLI
prints, so every tolerance is zero. The only fields left out are the wall-clock times
(`wall_time_s`, the robustness report's `wall_time_s`), which differ between any two runs.
"""

import csv
import io
import json
import math
import pathlib
import signal
import subprocess
import sys
import threading
import time
import tomllib

import numpy as np
import pytest

import bmac
from conftest import BMAC, DESIGNS, ROOT, SHIPPED_DESIGNS, SHIPPED_SWEEPS, cli, cli_json

#: Fields measured by the clock, not computed from the design.
CLOCK_FIELDS = {"wall_time_s"}


def without_clock(value):
    """`value` with every wall-clock field removed, at any depth."""
    if isinstance(value, dict):
        return {k: without_clock(v) for k, v in value.items() if k not in CLOCK_FIELDS}
    if isinstance(value, list):
        return [without_clock(v) for v in value]
    return value


def test_designs_and_sweeps_are_shipped():
    # Five designs and three sweep files at the time of writing: the loops below are not empty.
    assert len(SHIPPED_DESIGNS) >= 5 and len(SHIPPED_SWEEPS) >= 3


@pytest.mark.parametrize("design", SHIPPED_DESIGNS, ids=lambda p: p.name)
def test_run_gives_the_cli_report_of_every_shipped_design(design):
    expected = cli_json("run", design)
    result = bmac.run(design)
    got = result.to_dict()
    assert set(got) == set(expected)
    assert without_clock(got) == without_clock(expected)
    # The attributes are the fields, with the same names and values.
    for key, value in without_clock(expected).items():
        assert without_clock(getattr(result, key)) == value, key


@pytest.mark.parametrize("design", SHIPPED_DESIGNS, ids=lambda p: p.name)
def test_check_gives_the_cli_report_of_every_shipped_design(design):
    expected = cli_json("check", design)
    result = bmac.check(design)
    assert result.to_dict() == expected
    assert all(getattr(result, key) == value for key, value in expected.items())


def test_the_seed_valve_closes_when_the_cli_says():
    # The "Done when" quoted 1.7891 s; issue 20 (the facing corner closes the gap)
    # moved it to the 1.792 s the README states. The contract is the CLI's number.
    t = bmac.run(str(DESIGNS / "seed-bmac.toml")).actuation_time_s
    assert t == cli_json("run", DESIGNS / "seed-bmac.toml")["actuation_time_s"]
    assert round(t, 3) == 1.792


def test_a_design_as_text_or_dict_runs_as_its_file():
    path = DESIGNS / "assay-valve-a-wash.toml"
    text = path.read_text()
    expected = without_clock(cli_json("run", path))
    assert without_clock(bmac.run(text).to_dict()) == expected
    assert without_clock(bmac.run(tomllib.loads(text)).to_dict()) == expected


def test_stop_at_actuation_is_the_cli_flag():
    design = DESIGNS / "full-dynamic-20mm.toml"
    expected = cli_json("run", design, "--stop-at-actuation")
    got = bmac.run(design, stop_at_actuation=True).to_dict()
    assert got["stopped_at_actuation"] == expected["stopped_at_actuation"]
    assert without_clock(got) == without_clock(expected)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_series_and_fields_are_the_cli_csv_files(tmp_path):
    design = DESIGNS / "seed-bmac.toml"
    series, fields = tmp_path / "s.csv", tmp_path / "f.csv"
    cli("run", design, "--series", series, "--series-samples", 50, "--fields", fields, "--field-times", "0.5,1.5")
    result = bmac.run(design)
    for got, path in ((result.series(samples=50), series), (result.fields([0.5, 1.5]), fields)):
        header, rows = read_csv(path)
        assert list(got) == header
        for j, name in enumerate(header):
            column = [r[j] for r in rows]
            if got[name].dtype.kind == "f":
                assert got[name].tolist() == [float(c) for c in column], name
            else:
                assert got[name].tolist() == column, name
    # The series has its row at the actuation, as the CLI's does (to the CSV's 10 digits).
    t = result.actuation_time_s
    assert np.min(np.abs(result.series(samples=50)["time_s"] - t)) <= 5e-10 * t


def test_a_bad_design_raises_design_error_with_its_place(tmp_path):
    bad = tmp_path / "bad.toml"
    text = (DESIGNS / "seed-bmac.toml").read_text()
    lines = text.splitlines()
    # The strip's length, made negative on the line where the file has it (the first
    # `length_mm` after `[strip]`).
    strip = lines.index("[strip]")
    i = next(n for n in range(strip, len(lines)) if lines[n].startswith("length_mm"))
    lines[i] = "length_mm = -3.0"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(bmac.DesignError) as info:
        bmac.run(bad)
    e = info.value
    stderr = cli("run", bad, check=False).stderr
    assert (e.file, e.line, e.column, e.key) == (str(bad), i + 1, 13, "strip.length_mm")
    assert f"{bad}:{i + 1}:13" in stderr
    assert e.value == "-3" and e.rule.startswith("must be positive")
    assert f"{e.rule.split(' (')[0]}, but is -3" in str(e)
    assert isinstance(e, ValueError)


def test_an_unreadable_design_raises_design_error_naming_it(tmp_path):
    with pytest.raises(bmac.DesignError) as info:
        bmac.check(tmp_path / "missing.toml")
    assert info.value.file == str(tmp_path / "missing.toml") and info.value.line is None


def test_a_run_over_its_work_budget_raises_budget_error():
    text = (DESIGNS / "full-dynamic-20mm.toml").read_text()
    data = tomllib.loads(text)
    data.setdefault("solver", {})["max_work"] = 10.0
    with pytest.raises(bmac.BudgetError, match="max_work"):
        bmac.run(data)


def cells(value):
    """A results cell of a DataFrame as the CSV writes it, for a cell-by-cell comparison."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    return value


def test_a_sweep_dataframe_is_the_cli_csv_cell_by_cell(tmp_path):
    sweep = DESIGNS / "sweep-delay-channel.toml"
    out = tmp_path / "results.csv"
    cli("sweep", "run", sweep, "--out", out, "--quiet")
    header, rows = read_csv(out)
    df = bmac.sweep(sweep, threads=2, progress=False)
    assert list(df.columns) == header
    assert len(df) == len(rows) == 164
    for j, name in enumerate(header):
        if name in CLOCK_FIELDS:
            continue
        column = df[name].tolist()
        for i, cell in enumerate(rows):
            want = cell[j]
            got = cells(column[i])
            if isinstance(got, str):
                assert got == want, (name, i)
            else:
                assert float(got) == float(want), (name, i)


def test_a_shard_is_the_cli_shard(tmp_path):
    sweep = DESIGNS / "sweep-delay-channel.toml"
    out = tmp_path / "shard.csv"
    cli("sweep", "run", sweep, "--out", out, "--shard", "1/4", "--quiet")
    _, rows = read_csv(out)
    df = bmac.sweep(sweep, shard=(1, 4), progress=False)
    assert df["case_id"].tolist() == [r[0] for r in rows]


def test_rank_is_the_cli_rank(tmp_path):
    sweep = DESIGNS / "sweep-delay-channel.toml"
    out = tmp_path / "results.csv"
    cli("sweep", "run", sweep, "--out", out, "--quiet")
    expected = cli_json("sweep", "rank", out, "--top", 5)
    assert bmac.rank(out, top=5) == expected
    # A DataFrame of bmac.sweep ranks as the CLI's file (its sweep file remembered).
    ranked = bmac.rank(bmac.sweep(sweep, progress=False), top=5)
    # All but the results file's path (a temporary copy of the DataFrame) and the clock.
    del ranked["results"], expected["results"]
    assert without_clock(ranked) == without_clock(expected)


def test_size_is_the_cli_size():
    design = DESIGNS / "seed-bmac.toml"
    expected = cli_json("size", design, "--vary", "valve.gap_mm", "--target-time", 3.0, "--quiet")
    got = bmac.size(design, vary="valve.gap_mm", target_time=3.0)
    assert without_clock(got) == without_clock(expected)


def test_sensitivity_is_the_cli_sensitivity():
    sweep = DESIGNS / "sensitivity-seed.toml"
    expected = cli_json("sensitivity", sweep, "--samples", 16, "--quiet")
    got = bmac.sensitivity(sweep, samples=16)
    assert without_clock(got) == without_clock(expected)


def test_fit_wetting_recovers_a_washburn_coefficient_and_is_the_cli_fit(tmp_path):
    # Fronts of the Lucas-Washburn law x = sqrt(psi t), psi = 20 mm^2/s (the closed form).
    psi = 20.0
    times = [2.0 * k for k in range(1, 16)]
    fronts = [math.sqrt(psi * t) for t in times]
    data = tmp_path / "fronts.csv"
    data.write_text("time_s,front_mm\n" + "".join(f"{t!r},{x!r}\n" for t, x in zip(times, fronts)))
    expected = cli_json("fit", "wetting", data, "--paper", "whatman-41", "--fluid", "water-20c")
    got = bmac.fit_wetting(times, fronts, paper="whatman-41", fluid="water-20c")
    # All but the data file's path (the API's is a temporary copy of the two lists).
    del got["data"], expected["data"]
    assert without_clock(got) == without_clock(expected)
    # Exact fronts: the fit returns psi to rounding (measured: 4 ulp, 2e-16 relative).
    assert abs(got["washburn_mm2_per_s"] - psi) <= 1e-12 * psi


def read_pvd_times(pvd):
    import xml.etree.ElementTree as ET

    return sorted({float(d.get("timestep")) for d in ET.parse(pvd).getroot().iter("DataSet") if "pad" not in d.get("file")})


def test_animation_holds_the_cli_vtu_files(tmp_path):
    import pyvista as pv

    design = DESIGNS / "seed-bmac.toml"
    anim_dir = tmp_path / "anim"
    cli("run", design, "--vtk", anim_dir, "--vtk-frames", 8)
    anim = bmac.animation(design, frames=8)
    files = sorted(anim_dir.glob("strip_[0-9]*.vtu"))
    times = read_pvd_times(anim_dir / "strip.pvd")
    assert len(anim) == len(files) == len(times) >= 9  # the evenly spaced frames the run reached
    assert anim.times.tolist() == times
    assert [f.read_bytes() for f in files] == anim.vtu
    assert (anim_dir / "strip_pad.vtu").read_bytes() == anim.pad_vtu
    for grid, f in zip(anim.frames, files):
        on_disk = pv.read(f)
        assert isinstance(grid, pv.UnstructuredGrid)
        assert np.array_equal(grid.points, on_disk.points)
        assert set(grid.cell_data) == set(on_disk.cell_data)
        for name in on_disk.cell_data:
            assert np.array_equal(grid.cell_data[name], on_disk.cell_data[name], equal_nan=True), name


def test_animation_for_meshio_has_the_files_points_cells_and_arrays(tmp_path):
    import meshio

    design = DESIGNS / "seed-bmac.toml"
    cli("run", design, "--vtk", tmp_path, "--vtk-frames", 2, "--vtk-zlib")
    result = bmac.run(design)
    anim = bmac.animation(result, frames=2, zlib=True, backend="meshio")
    on_disk = meshio.read(sorted(tmp_path.glob("strip_[0-9]*.vtu"))[-1])
    last = anim.frames[-1]
    assert np.array_equal(last.points, on_disk.points)
    assert [c.type for c in last.cells] == [c.type for c in on_disk.cells]
    assert all(np.array_equal(a.data, b.data) for a, b in zip(last.cells, on_disk.cells))
    for name in on_disk.cell_data:
        pairs = zip(last.cell_data[name], on_disk.cell_data[name])
        assert all(np.array_equal(a, b, equal_nan=True) for a, b in pairs), name


def test_help_of_run_is_its_docstring():
    assert "bmac run" in bmac.run.__doc__ and "actuation_time_s" in bmac.run.__doc__
    stubs = pathlib.Path(bmac.__file__).with_name("__init__.pyi").read_text()
    for name in bmac.__all__:
        assert name in stubs, name


def test_a_long_call_releases_the_gil():
    # While a sweep runs in a thread, this thread keeps counting: the GIL is free.
    done = threading.Event()
    ticks = 0

    def work():
        bmac.sweep(DESIGNS / "sweep-delay-channel.toml", threads=1, progress=False)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    assert ticks > 50


def test_ctrl_c_stops_a_sweep(tmp_path):
    # A sweep of 2 000 cases (about 20 s on one thread) in a child Python, interrupted
    # 0.5 s after it starts: KeyboardInterrupt within a few chunks (a chunk is about 0.25 s).
    sweep = tmp_path / "long.toml"
    text = (DESIGNS / "sweep-delay-channel.toml").read_text()
    base = DESIGNS / "assay-valve-b-substrate.toml"
    text = text.replace('base = "assay-valve-b-substrate.toml"', f"base = {json.dumps(str(base))}")
    text = text.replace("linspace = [0.0, 40.0, 41]", "linspace = [0.0, 40.0, 500]")
    sweep.write_text(text)
    code = (
        "import sys, time, bmac\n"
        "print('go', flush=True)\n"
        "t = time.monotonic()\n"
        "try:\n"
        f"    bmac.sweep({str(sweep)!r}, threads=1, progress=False)\n"
        "    print('finished', time.monotonic() - t)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', time.monotonic() - t)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "go"
    time.sleep(0.5)
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=120)
    word, seconds = out.split()
    assert word == "interrupted", out
    assert float(seconds) < 5.0


def test_a_failed_run_raises_solver_error_with_the_cli_report(tmp_path):
    # A compression far past the strip's Euler load: the typed status "unstable", exit 1.
    text = (DESIGNS / "seed-bmac.toml").read_text().replace("[solver]", "[load]\naxial_tension_n = -0.1\n\n[solver]", 1)
    design = tmp_path / "unstable.toml"
    design.write_text(text)
    run = cli("run", design, "--format", "json", check=False)
    assert run.returncode == 1
    expected = json.loads(run.stdout)
    with pytest.raises(bmac.SolverError) as info:
        bmac.run(design)
    e = info.value
    assert (e.status, e.failure) == (expected["status"], expected["failure"]) and e.status == "unstable"
    assert without_clock(e.result.to_dict()) == without_clock(expected)


def test_without_pandas_a_sweep_is_a_dict_of_numpy_arrays(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # `import pandas` now raises ImportError
    columns = bmac.sweep(DESIGNS / "sweep-delay-channel.toml", progress=False)
    assert isinstance(columns, dict) and len(columns["case_id"]) == 164
    assert columns["actuation_time_s"].dtype == np.float64
    assert all(isinstance(v, np.ndarray) for v in columns.values())


def test_a_sweep_drives_a_tqdm_bar(monkeypatch):
    import tqdm.auto

    seen = {}

    class Bar:
        def __init__(self, total, **_):
            seen["total"], seen["done"] = total, 0

        def update(self, n):
            seen["done"] += n

        def close(self):
            seen["closed"] = True

    monkeypatch.setattr(tqdm.auto, "tqdm", Bar)
    bmac.sweep(DESIGNS / "sweep-delay-channel.toml")
    assert seen == {"total": 164, "done": 164, "closed": True}
