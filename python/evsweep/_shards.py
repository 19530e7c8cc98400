"""One shard of a sweep as a unit of work for any scheduler.

:func:`run_shard` is what a task of :mod:`evsweep.dask` runs, and what a
Ray task, a ``concurrent.futures`` pool or a Slurm array's Python step can
run the same way: shard ``k`` of ``n`` of a spec given as text, resumed
from its manifest when an earlier attempt (a lost worker, a preempted
job) left one, as the README's Kubernetes recipe does with ``--resume``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from . import _evsweep, _spec

__all__ = ["ShardResult", "manifest_status", "run_shard"]


@dataclass(frozen=True)
class ShardResult:
    """What one shard's (last) attempt did."""

    #: The shard's k.
    shard: int
    #: Whether it resumed a manifest an earlier attempt had left.
    resumed: bool
    #: Cells already done (by an earlier attempt) when it started.
    cells_done_before: int
    #: Cells of the shard.
    cells: int


def manifest_status(root: Path, k: int, n: int) -> dict[str, Any]:
    """Shard ``k`` of ``n``'s status in its manifest under the sweep folder
    ``root`` (``status``, ``cells_done``, …); empty if there is none yet."""
    name = "manifest.json" if n == 1 else f"manifest.{k}of{n}.json"
    try:
        m = json.loads((Path(root) / name).read_text())
    except FileNotFoundError:
        return {}
    shards = m.get("shards")
    if isinstance(shards, list) and shards:
        return dict(shards[0])
    if isinstance(shards, dict) and shards:
        return dict(next(iter(shards.values())))
    return dict(m)


def run_shard(
    text: str,
    out: str,
    k: int,
    n: int,
    *,
    source: str = "<string>",
    threads: int | None = None,
    chunk_cells: int | None = None,
    force: bool = False,
    on_progress: Callable[[int, int, int, int], object] | None = None,
) -> ShardResult:
    """Runs shard ``k`` of ``n`` of the spec ``text`` into ``out/<name>/``,
    resuming it if an earlier attempt left its manifest there.

    Args:
        text: the spec as TOML text (``source`` names it in messages).
        out: the output root every attempt of every shard writes to.
        threads: worker threads (default: all cores).
        chunk_cells: cells per chunk: what a resumed attempt keeps.
        force: replace an output of a different spec (a first attempt only).
        on_progress: called with ``(k, done, total, failed)`` after every chunk.
    """
    name = _spec.name_in(text, source)
    before = manifest_status(Path(out) / name, k, n)
    resumed = bool(before)
    cells_before = int(before.get("cells_done", 0))
    total = [0]

    def progress(done: int, cells: int, failed: int) -> None:
        total[0] = cells
        if on_progress is not None:
            on_progress(k, done, cells, failed)

    # The notes about the spec were the caller's to see (it checked the spec).
    _evsweep.run(None, text, source, out, threads, f"{k}/{n}", resumed, force and not resumed, chunk_cells, 10_000_000, "[]", progress)
    return ShardResult(k, resumed, cells_before, total[0])
