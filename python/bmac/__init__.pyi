"""Type stubs of the bmac package (the functions' docstrings are in __init__.py)."""

import os
from typing import Any, Dict, Iterable, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ._bmac import BudgetError as BudgetError
from ._bmac import DesignError as DesignError
from ._bmac import SolverError as SolverError

__version__: str
__all__: List[str]

Design = Union[str, os.PathLike[str], Mapping[str, Any]]
PathLike = Union[str, os.PathLike[str]]

class Result:
    """The fields of `bmac run --format json` (`bmac.run/1`), as attributes; from `check`, those
    of `bmac check --format json` (`bmac.check/1`: schema, name, valid, values, names,
    catalog_entries, warnings, and robustness and target when the design has them)."""

    valid: bool
    values: List[Dict[str, Any]]
    names: List[Dict[str, Any]]
    catalog_entries: List[str]

    schema: str
    bmac_version: str
    design_hash: str
    name: str
    closes: bool
    actuation_time_s: Optional[float]
    target: Optional[Dict[str, Any]]
    actuation_error_s: Optional[float]
    in_window: Optional[bool]
    gap_mm: float
    tip_travel_max_mm: Optional[float]
    full_wet_time_s: Optional[float]
    uptake_ul: Optional[float]
    curvature_wet_per_m: float
    fidelity: str
    fidelity_reason: str
    flow_model: str
    beam_model: str
    status: str
    failure: Optional[str]
    status_detail: Optional[str]
    warnings: List[Dict[str, Any]]
    feed_side: str
    strip_length_mm: float
    steps: int
    pressure_iterations: int
    pressure_corrections: int
    max_divergence_per_s: float
    beam_solves: int
    event_iterations: int
    seed_zeta: float
    seed_eta_s2: float
    seed_q_per_m: float
    bending_rigidity_wet_n_m2: float
    wall_time_s: float
    stopped_at_actuation: bool
    midplane_travel_max_mm: Optional[float]
    laminate_thickness_mm: float
    robustness: Dict[str, Any]
    def __init__(self, report: Mapping[str, Any], source: Optional[Dict[str, Any]] = ..., stop_at_actuation: bool = ...) -> None: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def series(self, samples: int = ...) -> Dict[str, np.ndarray]: ...
    def fields(self, times: Iterable[float]) -> Dict[str, np.ndarray]: ...

class Animation:
    times: np.ndarray
    frames: List[Any]
    pad: Any
    vtu: List[bytes]
    pad_vtu: bytes
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[Tuple[float, Any]]: ...

def check(design: Design, *, catalog: Optional[str] = ...) -> Result: ...
def run(design: Design, *, stop_at_actuation: bool = ..., catalog: Optional[str] = ...) -> Result: ...
def sweep(
    sweep: PathLike,
    threads: Optional[int] = ...,
    shard: Optional[Tuple[int, int]] = ...,
    *,
    stop_at_actuation: bool = ...,
    progress: bool = ...,
    catalog: Optional[str] = ...,
) -> Any: ...
def rank(
    results: Any,
    *,
    sweep: Optional[str] = ...,
    objectives: Sequence[str] = ...,
    rule: Optional[str] = ...,
    weights: Sequence[float] = ...,
    top: int = ...,
    catalog: Optional[str] = ...,
) -> Dict[str, Any]: ...
def size(
    design: PathLike,
    vary: str,
    target_time: Optional[float] = ...,
    *,
    target_travel: Optional[float] = ...,
    within: Optional[Tuple[float, float]] = ...,
    max_work: Optional[float] = ...,
    catalog: Optional[str] = ...,
) -> Dict[str, Any]: ...
def sensitivity(
    sweep: PathLike, samples: Optional[int] = ..., *, threads: Optional[int] = ..., catalog: Optional[str] = ...
) -> Dict[str, Any]: ...
def fit_wetting(
    times: Iterable[float],
    fronts: Iterable[float],
    *,
    paper: Optional[str] = ...,
    fluid: Optional[str] = ...,
    design: Optional[str] = ...,
    incline_deg: Optional[float] = ...,
    catalog: Optional[str] = ...,
) -> Dict[str, Any]: ...
def animation(
    result_or_design: Union[Result, Design],
    frames: Optional[int] = ...,
    *,
    every: Optional[float] = ...,
    until: Optional[float] = ...,
    zlib: bool = ...,
    backend: Optional[str] = ...,
    catalog: Optional[str] = ...,
) -> Animation: ...
