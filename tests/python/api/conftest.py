"""Shared helpers of the Python package's tests (pytest, run by
scripts/python-checks.sh from the repository root with EVSWEEP_BIN set)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def evsweep_bin() -> str:
    """The CLI the package is compared with."""
    b = os.environ.get("EVSWEEP_BIN")
    if b:
        return b
    target = os.environ.get("CARGO_TARGET_DIR", str(ROOT / "target"))
    return str(Path(target) / "debug" / "evsweep")


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    """Runs the CLI from the repository root."""
    return subprocess.run([evsweep_bin(), *args], cwd=ROOT, capture_output=True, text=True, check=check)


def cli_json(*args: str) -> dict:
    return json.loads(cli(*args).stdout)


def data_files(root: Path) -> dict[str, bytes]:
    """Every file of a sweep's tables (summary, timeseries, cells), by path."""
    out = {}
    for table in ("summary", "timeseries", "cells"):
        for p in sorted((root / table).rglob("*.parquet")):
            out[str(p.relative_to(root))] = p.read_bytes()
    return out


def parquet_files(root: Path) -> dict[str, bytes]:
    """Every Parquet file below ``root``, by path: each must read whole
    (a file under its final name is always complete)."""
    import polars as pl

    out = {}
    for p in sorted(root.rglob("*.parquet")):
        pl.read_parquet(p)
        out[str(p.relative_to(root))] = p.read_bytes()
    return out


def sobol_spec(name: str, n: int = 32) -> dict:
    """A small sampled sweep: Sobol' over three relative parameters of the
    small car on NEDC, ``n`` base points (``n * 5`` cells)."""
    return {
        "name": name,
        "seed": 2021,
        "base": {"variant": "paper2021", "cycle": "nedc"},
        "axes": {"vehicle": ["small_car"]},
        "sample": {
            "method": "sobol",
            "n": n,
            "indices": True,
            "parameters": {
                "vehicle.mass.payload_kg": {"uniform": [0.0, 2.0], "relative": True},
                "vehicle.body.drag_coefficient": {"uniform": [0.9, 1.1], "relative": True},
                "vehicle.accessories.lighting_kw": {"uniform": [0.5, 1.5], "relative": True},
            },
        },
    }


@pytest.fixture(autouse=True)
def _at_root(monkeypatch: pytest.MonkeyPatch) -> None:
    # Specs and vehicle files name `cycles/…`, `vehicles/…` from the root.
    monkeypatch.chdir(ROOT)
