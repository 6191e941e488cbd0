"""Shared fixtures: the repository, its shipped designs, and the CLI binary the API is compared
with (``$BMAC_BIN``, else ``target/release/bmac`` of this checkout, built by ``cargo build
--release`` or ``cargo test --release``)."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DESIGNS = ROOT / "designs"


def _binary() -> pathlib.Path:
    given = os.environ.get("BMAC_BIN")
    if given:
        return pathlib.Path(given)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if not target.is_absolute():
        target = ROOT / target
    return target / "release" / "bmac"


BMAC = _binary()


def is_sweep(path: pathlib.Path) -> bool:
    """A sweep file names its base design (`base = ...`); a design file has no such key."""
    return any(line.split("=")[0].strip() == "base" for line in path.read_text().splitlines())


SHIPPED_DESIGNS = sorted(p for p in DESIGNS.glob("*.toml") if not is_sweep(p))
SHIPPED_SWEEPS = sorted(p for p in DESIGNS.glob("*.toml") if is_sweep(p))


def cli(*args, cwd=None, check=True) -> subprocess.CompletedProcess:
    if not BMAC.exists():
        pytest.fail(f"the bmac binary {BMAC} is missing: run `cargo build --release` first")
    return subprocess.run([str(BMAC), *map(str, args)], cwd=cwd, capture_output=True, text=True, check=check)


def cli_json(*args, cwd=None):
    return json.loads(cli(*args, "--format", "json", cwd=cwd).stdout)
