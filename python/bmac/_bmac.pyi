"""The compiled extension of bmac: the CLI's code paths, returning its JSON and CSV texts.
Every function takes keyword arguments only. Use the functions of the `bmac` package; these
are their plumbing."""

from typing import Callable, List, Optional, Tuple

__version__: str

class DesignError(ValueError):
    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    key: Optional[str]
    rule: str
    value: Optional[str]

class SolverError(RuntimeError):
    status: str
    failure: Optional[str]
    report_json: Optional[str]

class BudgetError(ValueError): ...

def check(*, path: Optional[str] = None, text: Optional[str] = None, name: str = "<string>", catalog: Optional[str] = None) -> str: ...
def run(
    *,
    path: Optional[str] = None,
    text: Optional[str] = None,
    name: str = "<string>",
    catalog: Optional[str] = None,
    stop_at_actuation: bool = False,
) -> str: ...
def record(
    *,
    path: Optional[str] = None,
    text: Optional[str] = None,
    name: str = "<string>",
    catalog: Optional[str] = None,
    stop_at_actuation: bool = False,
    series_samples: Optional[int] = None,
    field_times: List[float] = ...,
) -> Tuple[Optional[str], Optional[str]]: ...
def animation(
    *,
    path: Optional[str] = None,
    text: Optional[str] = None,
    name: str = "<string>",
    catalog: Optional[str] = None,
    stop_at_actuation: bool = False,
    frames: Optional[int] = None,
    every: Optional[float] = None,
    until: Optional[float] = None,
    zlib: bool = False,
) -> Tuple[List[Tuple[float, bytes]], bytes]: ...
def sweep(
    *,
    path: str,
    threads: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
    catalog: Optional[str] = None,
    stop_at_actuation: bool = False,
    start: Optional[Callable[[int], object]] = None,
    progress: Optional[Callable[[int], object]] = None,
) -> str: ...
def command(*, args: List[str]) -> str: ...
