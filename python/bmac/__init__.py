"""bmac from Python: design paper-microfluidic B-MaC valves in a notebook.

The functions call the same Rust library as the ``bmac`` command (through the extension
``bmac._bmac``), and return the numbers it prints: ``bmac.run(design).actuation_time_s`` is
the ``actuation_time_s`` of ``bmac run DESIGN --format json``, bit for bit.

- :func:`check` and :func:`run` take a design: a path, a TOML string, or a dict with the
  file's structure. They return a :class:`Result` whose attributes are the JSON report's
  fields; :meth:`Result.series` and :meth:`Result.fields` give numpy arrays.
- :func:`sweep` runs a sweep file: a pandas DataFrame with the CLI's result columns (a dict of
  numpy arrays without pandas), with a tqdm progress bar when tqdm is installed.
- :func:`rank`, :func:`size`, :func:`sensitivity` and :func:`fit_wetting` mirror the CLI's
  ``bmac sweep rank``, ``bmac size``, ``bmac sensitivity`` and ``bmac fit wetting``.
- :func:`animation` gives the strip's ``.vtu`` frames as pyvista grids (or meshio meshes).
- Errors: :class:`DesignError` (``file``, ``line``, ``column``, ``key``, ``rule``,
  ``value``), :class:`SolverError` (``status``, ``failure``, ``result``), :class:`BudgetError`.

Long calls release the GIL and stop on Ctrl-C (``KeyboardInterrupt``).
"""

from __future__ import annotations

import csv as _csv
import io as _io
import json as _json
import math as _math
import os as _os
import tempfile as _tempfile
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as _np

from . import _bmac
from ._bmac import BudgetError, DesignError, SolverError

__version__ = _bmac.__version__
__all__ = [
    "Animation",
    "BudgetError",
    "DesignError",
    "Result",
    "SolverError",
    "animation",
    "check",
    "fit_wetting",
    "rank",
    "run",
    "sensitivity",
    "size",
    "sweep",
]

Design = Union[str, "_os.PathLike[str]", Mapping[str, Any]]


# --- designs ---------------------------------------------------------------------------------


def _toml_key(k: str) -> str:
    bare = k.replace("_", "").replace("-", "").isalnum() and k.isascii()
    return k if bare else _json.dumps(k)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if _math.isnan(v):
            return "nan"
        if _math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"a design value must be a number, bool, string or list, not {type(v).__name__}")


def _toml_table(table: Mapping[str, Any], prefix: str, out: List[str]) -> None:
    """Append `table` as TOML: its plain values, then its sub-tables and arrays of tables."""
    nested = []
    for k, v in table.items():
        if isinstance(v, Mapping) or (isinstance(v, (list, tuple)) and v and all(isinstance(x, Mapping) for x in v)):
            nested.append((k, v))
        else:
            out.append(f"{_toml_key(k)} = {_toml_value(v)}")
    for k, v in nested:
        name = f"{prefix}.{_toml_key(k)}" if prefix else _toml_key(k)
        if isinstance(v, Mapping):
            out.append(f"\n[{name}]")
            _toml_table(v, name, out)
        else:
            for item in v:
                out.append(f"\n[[{name}]]")
                _toml_table(item, name, out)


def _dict_to_toml(d: Mapping[str, Any]) -> str:
    """A dict with a design file's structure, as the TOML text of that file (floats written
    with ``repr``, which reads back to the same float)."""
    out: List[str] = []
    _toml_table(d, "", out)
    return "\n".join(out) + "\n"


def _source(design: Design, catalog: Optional[str] = None) -> Dict[str, Any]:
    """The extension's keyword arguments for a design: a path, a TOML text or a dict."""
    cat = None if catalog is None else _os.fspath(catalog)
    if isinstance(design, Mapping):
        return {"text": _dict_to_toml(design), "name": "<dict>", "catalog": cat}
    if isinstance(design, _os.PathLike):
        return {"path": _os.fspath(design), "catalog": cat}
    if isinstance(design, str):
        if "\n" in design or "=" in design:
            return {"text": design, "name": "<string>", "catalog": cat}
        return {"path": design, "catalog": cat}
    raise TypeError(f"a design is a path, a TOML string or a dict, not {type(design).__name__}")


# --- results ---------------------------------------------------------------------------------


def _csv_arrays(text: str) -> Dict[str, _np.ndarray]:
    """A CSV text of numbers as one float array per column; text columns (the design hash,
    the version) as arrays of str."""
    rows = list(_csv.reader(_io.StringIO(text)))
    header, body = rows[0], rows[1:]
    out: Dict[str, _np.ndarray] = {}
    for j, name in enumerate(header):
        cells = [r[j] for r in body]
        try:
            out[name] = _np.array([float(c) if c != "" else _np.nan for c in cells], dtype=float)
        except ValueError:
            out[name] = _np.array(cells, dtype=str)
    return out


class Result:
    """A run's report: every field of ``bmac run --format json`` (or, from :func:`check`, of
    ``bmac check --format json``) is an attribute of the same name (``actuation_time_s``,
    ``tip_travel_max_mm``, ``status``, ``warnings``, ...).

    ``to_dict()`` gives them as a dict; ``series()`` and ``fields(times)`` rerun the design
    recording the time series and the per-cell fields, as ``--series`` and ``--fields`` do.
    """

    def __init__(self, report: Mapping[str, Any], source: Optional[Dict[str, Any]] = None, stop_at_actuation: bool = False):
        self._report = dict(report)
        self._source = source
        self._stop = stop_at_actuation
        for k, v in self._report.items():
            setattr(self, k, v)

    def to_dict(self) -> Dict[str, Any]:
        """The report's fields as a dict (a deep copy), as ``bmac run --format json`` prints them."""
        return _json.loads(_json.dumps(self._report))

    def _need_source(self) -> Dict[str, Any]:
        if self._source is None:
            raise ValueError("this Result has no design to rerun (it was made from a report alone)")
        return self._source

    def series(self, samples: int = 400) -> Dict[str, _np.ndarray]:
        """The time series of ``bmac run --series FILE --series-samples N``: one numpy array per
        CSV column (``time_s``, ``front_position_mm``, ``wetted_length_mm``, ``tip_travel_mm``,
        ``front_point_travel_mm``, ``midplane_travel_mm``, ...), with a row at the actuation."""
        text, _ = _bmac.record(**self._need_source(), stop_at_actuation=self._stop, series_samples=samples)
        return _csv_arrays(text)

    def fields(self, times: Iterable[float]) -> Dict[str, _np.ndarray]:
        """The per-cell fields of ``bmac run --fields FILE --field-times T1,T2,...``: one numpy
        array per CSV column (``time_s``, ``x_mm``, ``pressure_pa``, ``saturation``,
        ``darcy_velocity_mm_per_s``), a row per cell and time."""
        ts = [float(t) for t in times]
        if not ts:
            raise ValueError("fields(times) needs at least one time")
        _, text = _bmac.record(**self._need_source(), stop_at_actuation=self._stop, field_times=ts)
        return _csv_arrays(text)

    def __repr__(self) -> str:
        keys = ("name", "valid", "closes", "actuation_time_s", "tip_travel_max_mm", "status")
        inner = ", ".join(f"{k}={self._report[k]!r}" for k in keys if k in self._report)
        return f"bmac.Result({inner})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Result) and other._report == self._report


def check(design: Design, *, catalog: Optional[str] = None) -> Result:
    """Validate a design (a path, a TOML string or a dict) as ``bmac check --format json``
    does. Returns a :class:`Result` whose attributes are that report's fields (``valid``,
    every resolved ``values`` entry with its origin, ``names``, ``catalog_entries``,
    ``warnings``, ...; ``to_dict()`` gives them all). A bad design raises
    :class:`DesignError` naming the file, line, column, key, rule and value."""
    src = _source(design, catalog)
    return Result(_json.loads(_bmac.check(**src)), src)


def run(design: Design, *, stop_at_actuation: bool = False, catalog: Optional[str] = None) -> Result:
    """Simulate a design (a path, a TOML string or a dict) as ``bmac run --format json`` does.

    Returns a :class:`Result` whose attributes are the report's fields: for the seed valve,
    ``bmac.run('designs/seed-bmac.toml').actuation_time_s`` is the CLI's actuation time.
    ``stop_at_actuation`` is ``--stop-at-actuation``; ``catalog`` is ``--catalog FILE``.

    Raises :class:`DesignError` for a bad design, :class:`BudgetError` for a run over its work
    budget, and :class:`SolverError` (with ``status``, ``failure`` and the failed run's
    ``result``) when the solver fails.
    """
    src = _source(design, catalog)
    try:
        report = _bmac.run(**src, stop_at_actuation=stop_at_actuation)
    except SolverError as e:
        text = getattr(e, "report_json", None)
        e.result = Result(_json.loads(text), src, stop_at_actuation) if text else None
        raise
    return Result(_json.loads(report), src, stop_at_actuation)


# --- sweeps ----------------------------------------------------------------------------------

#: Result columns that hold text, and those that hold true/false.
_TEXT_COLUMNS = {"case_id", "fidelity", "beam_model", "status", "message", "warnings", "violated", "bmac_version", "design_hash"}
_BOOL_COLUMNS = {"closes", "in_window", "feasible"}


def _column(name: str, cells: Sequence[str]) -> _np.ndarray:
    """One results column as numpy: floats (an empty cell NaN) read with Python's exact
    ``float``, ``case_index`` and ``pareto_rank`` as floats too (empty ranks are NaN),
    true/false columns as objects (``True``, ``False``, ``None`` for empty), text as str."""
    if name in _BOOL_COLUMNS:
        return _np.array([{"true": True, "false": False}.get(c) for c in cells], dtype=object)
    if name not in _TEXT_COLUMNS:
        try:
            return _np.array([float(c) if c != "" else _np.nan for c in cells], dtype=float)
        except ValueError:
            pass
    return _np.array(cells, dtype=object)


def _results_columns(text: str) -> Dict[str, _np.ndarray]:
    rows = list(_csv.reader(_io.StringIO(text)))
    header, body = rows[0], rows[1:]
    return {name: _column(name, [r[j] for r in body]) for j, name in enumerate(header)}


def _frame(columns: Dict[str, _np.ndarray], sweep_path: Optional[str]):
    try:
        import pandas as pd
    except ImportError:
        return columns
    df = pd.DataFrame(columns)
    for name in ("case_index",):
        if name in df and not df[name].isna().any():
            df[name] = df[name].astype("int64")
    if sweep_path is not None:
        df.attrs["bmac_sweep"] = sweep_path
    return df


class _Bar:
    """A tqdm progress bar (``tqdm.auto``: a widget in a notebook) when tqdm is installed."""

    def __init__(self, enabled: bool):
        self.bar = None
        self.enabled = enabled

    def start(self, total: int) -> None:
        if not self.enabled:
            return
        try:
            from tqdm.auto import tqdm
        except ImportError:
            return
        self.bar = tqdm(total=total, unit="case", desc="bmac sweep")

    def update(self, n: int) -> None:
        if self.bar is not None:
            self.bar.update(n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def sweep(
    sweep: Union[str, "_os.PathLike[str]"],
    threads: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
    *,
    stop_at_actuation: bool = False,
    progress: bool = True,
    catalog: Optional[str] = None,
):
    """Run a sweep file as ``bmac sweep run SWEEP --out FILE.csv`` does, and return its rows.

    Returns a pandas DataFrame with the CLI's result columns (``case_id``, the swept keys,
    ``actuation_time_s``, ``tip_travel_max_mm``, ``feasible``, ``pareto_rank``, ...) when
    pandas is installed, else a dict of numpy arrays, one per column. ``threads`` is
    ``--threads`` (default: the machine's cores); ``shard=(i, n)`` is ``--shard i/n``. A tqdm
    bar shows the cases done when tqdm is installed (``progress=False``: none). Ctrl-C stops
    the run between chunks of cases (``KeyboardInterrupt``).
    """
    path = _os.fspath(sweep)
    bar = _Bar(progress)
    try:
        text = _bmac.sweep(
            path=path,
            threads=threads,
            shard=None if shard is None else (int(shard[0]), int(shard[1])),
            catalog=None if catalog is None else _os.fspath(catalog),
            stop_at_actuation=stop_at_actuation,
            start=bar.start,
            progress=bar.update,
        )
    finally:
        bar.close()
    return _frame(_results_columns(text), _os.path.abspath(path))


def _results_file(results, tmp: str) -> Tuple[str, Optional[str]]:
    """A results file for the CLI: a path as given, or a DataFrame/dict written as CSV (floats
    with ``repr``, which reads back to the same float)."""
    if isinstance(results, (str, _os.PathLike)):
        return _os.fspath(results), None
    columns = results if isinstance(results, Mapping) else {c: results[c].to_numpy() for c in results.columns}
    sweep_path = getattr(results, "attrs", {}).get("bmac_sweep")
    names = list(columns)
    n = len(next(iter(columns.values()))) if names else 0

    def cell(v: Any) -> str:
        if v is None or (isinstance(v, float) and _math.isnan(v)):
            return ""
        if isinstance(v, (bool, _np.bool_)):
            return "true" if v else "false"
        if isinstance(v, (float, _np.floating)):
            return repr(float(v))
        return str(v)

    path = _os.path.join(tmp, "results.csv")
    with open(path, "w", newline="") as f:
        w = _csv.writer(f, lineterminator="\n")
        w.writerow(names)
        for i in range(n):
            w.writerow([cell(columns[c][i]) for c in names])
    return path, sweep_path


def rank(
    results,
    *,
    sweep: Optional[str] = None,
    objectives: Sequence[str] = (),
    rule: Optional[str] = None,
    weights: Sequence[float] = (),
    top: int = 10,
    catalog: Optional[str] = None,
) -> Dict[str, Any]:
    """Rank a sweep's results as ``bmac sweep rank RESULTS --format json`` does: the report
    (``ranked`` rows with their Pareto rank, and the ``selected`` design) as a dict.

    ``results`` is a results file, or the DataFrame (or dict) :func:`sweep` returned: its
    sweep file is remembered, else give ``sweep=``. ``objectives`` are ``"metric:min"`` or
    ``"metric:max"`` (``--objective``), ``rule`` is ``lexicographic``, ``weighted`` or ``knee``
    (``--rule``), ``weights`` are ``--weights``, ``top`` is ``--top`` (0: every row).
    """
    with _tempfile.TemporaryDirectory(prefix="bmac-rank-") as tmp:
        path, remembered = _results_file(results, tmp)
        args = ["sweep", "rank", path, "--format", "json", "--top", str(int(top))]
        given = sweep if sweep is not None else (remembered if not objectives else None)
        if given is not None:
            args += ["--sweep", _os.fspath(given)]
        for o in objectives:
            args += ["--objective", o]
        if rule is not None:
            args += ["--rule", rule]
        if weights:
            args += ["--weights", ",".join(repr(float(w)) for w in weights)]
        if catalog is not None:
            args += ["--catalog", _os.fspath(catalog)]
        return _json.loads(_bmac.command(args=args))


def size(
    design: Union[str, "_os.PathLike[str]"],
    vary: str,
    target_time: Optional[float] = None,
    *,
    target_travel: Optional[float] = None,
    within: Optional[Tuple[float, float]] = None,
    max_work: Optional[float] = None,
    catalog: Optional[str] = None,
) -> Dict[str, Any]:
    """The value of one key that makes the valve close at ``target_time`` seconds (or reach
    ``target_travel`` mm), as ``bmac size DESIGN --vary KEY --target-time S --format json``
    reports it, as a dict. ``within=(lo, hi)`` is ``--within``, ``max_work`` ``--max-work``."""
    args = ["size", _os.fspath(design), "--vary", vary, "--quiet", "--format", "json"]
    if target_time is not None:
        args += ["--target-time", repr(float(target_time))]
    if target_travel is not None:
        args += ["--target-travel", repr(float(target_travel))]
    if within is not None:
        args += ["--within", f"{float(within[0])!r},{float(within[1])!r}"]
    if max_work is not None:
        args += ["--max-work", repr(float(max_work))]
    if catalog is not None:
        args += ["--catalog", _os.fspath(catalog)]
    return _json.loads(_bmac.command(args=args))


def sensitivity(
    sweep: Union[str, "_os.PathLike[str]"],
    samples: Optional[int] = None,
    *,
    threads: Optional[int] = None,
    catalog: Optional[str] = None,
) -> Dict[str, Any]:
    """Sobol first-order and total indices of the actuation time, travel and ``p_closes`` to
    a sweep's ranges, as ``bmac sensitivity SWEEP --samples N --format json`` reports them
    (with 95 % intervals from independent replicates), as a dict."""
    args = ["sensitivity", _os.fspath(sweep), "--quiet", "--format", "json"]
    if samples is not None:
        args += ["--samples", str(int(samples))]
    if threads is not None:
        args += ["--threads", str(int(threads))]
    if catalog is not None:
        args += ["--catalog", _os.fspath(catalog)]
    return _json.loads(_bmac.command(args=args))


def fit_wetting(
    times: Iterable[float],
    fronts: Iterable[float],
    *,
    paper: Optional[str] = None,
    fluid: Optional[str] = None,
    design: Optional[str] = None,
    incline_deg: Optional[float] = None,
    catalog: Optional[str] = None,
) -> Dict[str, Any]:
    """Calibrate a paper from measured wetting fronts, as ``bmac fit wetting DATA.csv
    --format json`` does: ``times`` in s and ``fronts`` in mm (the CSV's ``time_s`` and
    ``front_mm``). ``paper``/``fluid`` or ``design`` name the materials, ``incline_deg`` the
    strip's incline. The report (the fitted Washburn coefficient with its interval, ...) as a
    dict."""
    ts, xs = [float(t) for t in times], [float(x) for x in fronts]
    if len(ts) != len(xs):
        raise ValueError(f"times and fronts differ in length ({len(ts)} and {len(xs)})")
    with _tempfile.TemporaryDirectory(prefix="bmac-fit-") as tmp:
        data = _os.path.join(tmp, "fronts.csv")
        with open(data, "w") as f:
            f.write("time_s,front_mm\n")
            f.writelines(f"{t!r},{x!r}\n" for t, x in zip(ts, xs))
        args = ["fit", "wetting", data, "--format", "json"]
        for flag, v in (("--paper", paper), ("--fluid", fluid), ("--design", design)):
            if v is not None:
                args += [flag, _os.fspath(v)]
        if incline_deg is not None:
            args += ["--incline-deg", repr(float(incline_deg))]
        if catalog is not None:
            args += ["--catalog", _os.fspath(catalog)]
        return _json.loads(_bmac.command(args=args))


# --- animations ------------------------------------------------------------------------------


class Animation:
    """A run's animation, as ``bmac run --vtk DIR`` writes it, in memory: ``times`` (s), one
    mesh per frame in ``frames`` and the ``pad`` the tip closes on, each a pyvista
    ``UnstructuredGrid`` (or a ``meshio.Mesh``); ``vtu`` holds the ``.vtu`` files' bytes."""

    def __init__(self, times: List[float], frames: List[Any], pad: Any, vtu: List[bytes], pad_vtu: bytes):
        self.times = _np.array(times, dtype=float)
        self.frames = frames
        self.pad = pad
        self.vtu = vtu
        self.pad_vtu = pad_vtu

    def __len__(self) -> int:
        return len(self.frames)

    def __iter__(self):
        return iter(zip(self.times, self.frames))

    def __repr__(self) -> str:
        return f"bmac.Animation({len(self.frames)} frames, t = {self.times[0]:g} .. {self.times[-1]:g} s)"


def _read_vtu(data: bytes, backend: str) -> Any:
    if backend == "meshio":
        import meshio

        # meshio reads .vtu from a file only: a private temporary one.
        with _tempfile.TemporaryDirectory(prefix="bmac-vtu-") as tmp:
            path = _os.path.join(tmp, "frame.vtu")
            with open(path, "wb") as f:
                f.write(data)
            return meshio.read(path, file_format="vtu")
    import pyvista as pv
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

    reader = vtkXMLUnstructuredGridReader()
    reader.ReadFromInputStringOn()
    reader.SetInputString(data.decode("ascii"))
    reader.Update()
    return pv.wrap(reader.GetOutput())


def animation(
    result_or_design: Union[Result, Design],
    frames: Optional[int] = None,
    *,
    every: Optional[float] = None,
    until: Optional[float] = None,
    zlib: bool = False,
    backend: Optional[str] = None,
    catalog: Optional[str] = None,
) -> Animation:
    """The strip's animation of ``bmac run DESIGN --vtk DIR`` without writing files:
    ``frames`` is ``--vtk-frames`` (default 100), ``every`` ``--vtk-every``, ``until``
    ``--vtk-until``, ``zlib`` ``--vtk-zlib``; the actuation is a frame when the valve closes.
    ``backend`` is ``"pyvista"`` (``UnstructuredGrid``s, the default when pyvista is
    installed) or ``"meshio"`` (``meshio.Mesh``es: the same points, cells and arrays)."""
    if isinstance(result_or_design, Result):
        src, stop = result_or_design._need_source(), result_or_design._stop
    else:
        src, stop = _source(result_or_design, catalog), False
    if backend is None:
        try:
            import pyvista  # noqa: F401

            backend = "pyvista"
        except ImportError:
            backend = "meshio"
    if backend not in ("pyvista", "meshio"):
        raise ValueError(f"backend must be 'pyvista' or 'meshio', not {backend!r}")
    vtus, pad = _bmac.animation(**src, stop_at_actuation=stop, frames=frames, every=every, until=until, zlib=zlib)
    meshes = [_read_vtu(b, backend) for _, b in vtus]
    return Animation([t for t, _ in vtus], meshes, _read_vtu(pad, backend), [b for _, b in vtus], pad)
