"""A sweep's shards as tasks of a Dask cluster (``distributed``).

:func:`run` submits shard ``k`` of ``n`` (``evsweep run --shard k/n``) as
one task per shard; every task writes its own part files and
``manifest.<k>of<n>.json`` into the same output folder, which every worker
must see (a shared disk, or an ``s3://`` root with an ``s3`` build). A
task whose worker is lost is run again by the scheduler, and that run
resumes its shard from the manifest the lost one left (``--resume``), so
only the chunks not yet done are simulated. When every task is done the
shards' manifests are checked complete: a sweep needs no merge, its part
files are the dataset, equal row for row to a local run's (README: "Beyond
one machine").
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from . import _evsweep, _spec
from ._shards import ShardResult, manifest_status, run_shard

__all__ = ["DaskRun", "ShardResult", "run"]


@dataclass(frozen=True)
class DaskRun(os.PathLike):
    """The output folder of a Dask run, with what each shard's task did."""

    #: The sweep's output folder, ``out/<name>``.
    path: Path
    #: One entry per shard, in shard order.
    shards: list[ShardResult] = field(default_factory=list)

    def __fspath__(self) -> str:
        return os.fspath(self.path)


def run(
    spec: Any,
    client: Any,
    *,
    shards: int,
    out: str | os.PathLike[str] = "output",
    threads: int | None = None,
    chunk_cells: int | None = None,
    force: bool = False,
    retries: int = 3,
    on_progress: Callable[[int, int, int, int], object] | None = None,
) -> DaskRun:
    """Runs a sweep as ``shards`` tasks on a ``distributed.Client``.

    Args:
        spec: a spec file, TOML text or a dict (read here, sent as text).
        client: a connected ``distributed.Client``.
        shards: how many shards (tasks); shard ``k`` runs the cells ``i``
            with ``i mod shards = k``.
        out: the output root every worker writes to (shared disk or S3).
        threads: worker threads per task (default: all cores of its worker).
        chunk_cells: cells per output chunk (the unit a retry resumes from).
        force: replace an existing output of a different spec.
        retries: times the scheduler reruns a shard whose task failed
            (a lost worker is rerun by the scheduler in any case).
        on_progress: called on the worker with ``(shard, done, total,
            failed)`` after every chunk.

    Returns:
        The output folder (a path-like :class:`DaskRun`) and what each shard did.

    Raises:
        EvsweepError: a bad spec (checked here before anything is
            submitted), or a shard that failed on every attempt.
    """
    if shards < 1:
        raise ValueError("shards must be at least 1")
    text, source = _spec.text(spec)
    # Checked here, so that a bad spec fails before any task is submitted.
    _evsweep.check_spec(text, source)
    name = _spec.name_in(text, source)
    out_s = os.fspath(out)
    futures = [
        client.submit(
            run_shard,
            text,
            out_s,
            k,
            shards,
            source=source,
            threads=threads,
            chunk_cells=chunk_cells,
            force=force,
            on_progress=on_progress,
            key=f"evsweep-{name}-{k}of{shards}",
            retries=retries,
            pure=False,
        )
        for k in range(shards)
    ]
    results: list[ShardResult] = client.gather(futures)
    root = Path(out_s) / name
    if "://" not in out_s or out_s.startswith("file://"):
        # The finalisation: every shard's manifest says it is complete.
        for k in range(shards):
            st = manifest_status(root, k, shards)
            if st.get("status") not in ("complete", "completed", "done"):
                from .errors import RunError

                raise RunError(f"{root}: shard {k}/{shards} is not complete (status {st.get('status')!r})")
    return DaskRun(root, sorted(results, key=lambda r: r.shard))
