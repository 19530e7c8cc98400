"""evsweep from Python: the Rust core of evsweep, without a process per call.

One trip, a vehicle, a sweep into Hive-partitioned Parquet and its readers,
sensitivity indices, a fleet's charging demand and a calibration, each as
the command line does it (the same configuration, checks, messages and
output files), with keyword arguments:

>>> import evsweep
>>> s = evsweep.trip("small_car", cycle="wltc_class3b")
>>> s["consumption_kwh_per_100km"]                      # doctest: +SKIP
>>> v = evsweep.vehicle("small_car", battery={"capacity_kwh": 77})
>>> out = evsweep.run("sweeps/paper-2021.toml", out="output")   # doctest: +SKIP
>>> evsweep.read(out).collect()                         # doctest: +SKIP

Sweeps spread over a Dask cluster: :func:`evsweep.dask.run`; one shard as
a unit of work for any other scheduler: :func:`run_shard`.
Errors are :class:`EvsweepError` (:class:`InputError`, :class:`RunError`)
with the command line's message. Long calls release the GIL.
"""

from __future__ import annotations

import json
import os
import sys
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Literal, Mapping, Sequence, overload

from . import _evsweep, _spec
from ._progress import ProgressArg, _Bar, callback
from ._spec import Spec
from ._shards import ShardResult, run_shard
from ._vehicle import Section, Vehicle, vehicle
from .errors import EvsweepError, InputError, RunError

if TYPE_CHECKING:
    import polars as pl

__all__ = [
    "EvsweepError",
    "InputError",
    "RunError",
    "Section",
    "ShardResult",
    "Vehicle",
    "__version__",
    "calibrate",
    "charging",
    "read",
    "run",
    "run_shard",
    "sensitivity",
    "trip",
    "vehicle",
]

#: The version and commit of the core, as ``evsweep --version`` prints it.
__version__: str = _evsweep.version()

class EvsweepNote(UserWarning):
    """A note the command line prints on stderr (``evsweep: note: …``)."""


def _notes(notes: Sequence[str]) -> None:
    for n in notes:
        warnings.warn(n, EvsweepNote, stacklevel=3)


def _run_args(args: list[str], progress: Callable[[int, int, int], object] | None = None) -> None:
    """Runs a command in this process with its stdout and stderr captured
    (file descriptors 1 and 2, for the duration of the call): what it says
    for a person on a terminal is not printed; its warnings and notes are
    re-raised as :class:`EvsweepNote` warnings, its errors as exceptions.
    ``progress`` (from :func:`._progress.callback`) is called after every
    chunk of a long command; a bar drawn on the terminal goes to the
    terminal, not to the capture."""
    import tempfile

    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile() as cap, os.fdopen(saved[1], "w", closefd=False) as terminal:
        try:
            if isinstance(progress, _Bar):
                progress.redirect(terminal)
            os.dup2(cap.fileno(), 1)
            os.dup2(cap.fileno(), 2)
            _evsweep.run_args(args, progress)
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            cap.seek(0)
            said = cap.read().decode(errors="replace")
        _notes([line for line in said.splitlines() if "warning:" in line or "note:" in line])


def _sets(set: Mapping[str, Any] | None) -> list[tuple[str, Any]]:
    return list((set or {}).items())


@overload
def trip(
    vehicle: str | os.PathLike[str] | Vehicle = "small_car",
    *,
    drive: str | None = None,
    cycle: str | None = None,
    driver: str | None = None,
    season: str | None = None,
    climate: str | None = None,
    terrain: str | None = None,
    heating: str | None = None,
    variant: str | None = None,
    technology_year: float | None = None,
    seed: int | None = None,
    start_soc: float | None = None,
    month: int | None = None,
    day: int | None = None,
    departure_h: float | None = None,
    conditions: str | None = None,
    bench: str | None = None,
    set: Mapping[str, Any] | None = None,
    timeseries: Literal[False] = False,
    **config: Any,
) -> dict[str, Any]: ...


@overload
def trip(
    vehicle: str | os.PathLike[str] | Vehicle = "small_car",
    *,
    drive: str | None = None,
    cycle: str | None = None,
    driver: str | None = None,
    season: str | None = None,
    climate: str | None = None,
    terrain: str | None = None,
    heating: str | None = None,
    variant: str | None = None,
    technology_year: float | None = None,
    seed: int | None = None,
    start_soc: float | None = None,
    month: int | None = None,
    day: int | None = None,
    departure_h: float | None = None,
    conditions: str | None = None,
    bench: str | None = None,
    set: Mapping[str, Any] | None = None,
    timeseries: Literal[True],
    **config: Any,
) -> tuple[dict[str, Any], "pl.DataFrame"]: ...


def trip(
    vehicle: str | os.PathLike[str] | Vehicle = "small_car",
    *,
    drive: str | None = None,
    cycle: str | None = None,
    driver: str | None = None,
    season: str | None = None,
    climate: str | None = None,
    terrain: str | None = None,
    heating: str | None = None,
    variant: str | None = None,
    technology_year: float | None = None,
    seed: int | None = None,
    start_soc: float | None = None,
    month: int | None = None,
    day: int | None = None,
    departure_h: float | None = None,
    conditions: str | None = None,
    bench: str | None = None,
    set: Mapping[str, Any] | None = None,
    timeseries: bool = False,
    **config: Any,
) -> dict[str, Any] | tuple[dict[str, Any], "pl.DataFrame"]:
    """Simulates one trip, as ``evsweep trip --json`` does.

    Args:
        vehicle: a preset name, a vehicle TOML file, or a :class:`Vehicle`.
        drive: ``bev``, ``fcev`` or ``cng`` (default: the vehicle's own).
        cycle: a cycle spec (``nedc``, ``3*wltc``, ``artemis_urban+artemis_rural``
            or a CSV file) instead of the driver's.
        driver: ``passive``, ``standard`` (default), ``aggressive``, or a VECTO driver.
        season: ``summer`` (default), ``transition``, ``winter``.
        climate: ``germany`` (default), ``madrid``, ``helsinki`` or a climate file.
        terrain: ``flat`` (default), ``hilly``, ``profile``, ``mission``.
        heating: ``none``, ``preheat``, ``en_route``, ``auto`` (default), ``optimal``.
        variant: ``extended`` (default) or ``paper2021``.
        technology_year: the technology year (default 2020).
        seed: seed of the hilly terrain (default 2021).
        start_soc: SoC at departure (default: top of the window).
        month, day, departure_h: a departure instead of the season (all three).
        conditions: ``real_world`` (default), ``type_approval``, ``certification``.
        bench: ``none``, ``epa``, ``epa_sc03``, ``epa_cold``.
        set: parameters by sweep path over everything else, as
            ``--set`` (``{"vehicle.battery.capacity_kwh": 77}``).
        timeseries: also return the per-step record.
        **config: any other field of a trip configuration (a sweep's
            ``[base]``: ``mean_abs_grade``, ``dt_s``, ``ghg_preset``, …).

    Returns:
        The summary: the dict ``evsweep trip --json`` prints (``inputs``
        and every summary field, e.g. ``consumption_kwh_per_100km``). With
        ``timeseries=True``, ``(summary, frame)``: the per-step record as a
        ``polars.DataFrame`` with the columns of ``--timeseries FILE.parquet``.

    Raises:
        InputError: an unknown field, preset or path, a bad value.
    """
    given = dict(
        drive=drive,
        cycle=cycle,
        driver=driver,
        season=season,
        climate=climate,
        terrain=terrain,
        heating=heating,
        variant=variant,
        technology_year=technology_year,
        seed=seed,
        start_soc=start_soc,
        month=month,
        day=day,
        departure_h=departure_h,
        conditions=conditions,
        bench=bench,
    )
    cfg: dict[str, Any] = {k: v for k, v in given.items() if v is not None}
    cfg.update(config)
    sets = _sets(set)
    if isinstance(vehicle, Vehicle):
        cfg["vehicle"] = vehicle.name
        if vehicle.drive and "drive" not in cfg:
            cfg["drive"] = vehicle.drive
        sets = vehicle.sets() + sets
    else:
        cfg["vehicle"] = os.fspath(vehicle)
    text, notes, stream = _evsweep.trip(json.dumps(cfg), json.dumps(sets), bool(timeseries))
    _notes(notes)
    summary = json.loads(text)
    if not timeseries:
        return summary
    import polars as pl

    return summary, pl.DataFrame(stream)


def _shard(shard: str | tuple[int, int]) -> str:
    if isinstance(shard, tuple):
        k, n = shard
        return f"{k}/{n}"
    return shard


def run(
    spec: Spec,
    *,
    out: str | os.PathLike[str] = "output",
    threads: int | None = None,
    shard: str | tuple[int, int] = "0/1",
    resume: bool = False,
    force: bool = False,
    chunk_cells: int | None = None,
    max_cells: int = 10_000_000,
    set: Mapping[str, Any] | None = None,
    progress: ProgressArg = True,
) -> Path:
    """Runs a sweep into Hive-partitioned Parquet, as ``evsweep run`` does.

    Args:
        spec: a spec file (``sweeps/paper-2021.toml``), TOML text, or the
            spec as a dict (as ``tomllib`` reads it).
        out: the output root; the sweep goes to ``out/<name>/``. A path,
            ``file:///path`` or ``s3://bucket/prefix`` (an ``s3`` build).
        threads: worker threads (default: all cores).
        shard: ``"k/n"`` or ``(k, n)``: cells ``i`` with ``i mod n = k``.
        resume: finish an interrupted run of the same spec and shard.
        force: replace an existing output of a different spec.
        chunk_cells: cells per output chunk (default 1024, 32 with time series).
        max_cells: refuse grids larger than this.
        set: parameters of every cell by path over ``[base]`` (a spec file only).
        progress: ``True`` (a bar in Jupyter or on a terminal), ``False``,
            or a function called with ``(done, total, failed)`` cells after
            every chunk (the run waits for it).

    Returns:
        The sweep's output folder, ``out/<name>``.

    Raises:
        InputError: a bad spec (with file, line and field), an output of
            another spec, nothing to resume.
        RunError: failed cells (their errors are in the summary's ``error``
            column), an output that cannot be written.
        KeyboardInterrupt: Ctrl-C; the run stopped between chunks as the
            CLI does, and ``resume=True`` finishes it.
    """
    path, text, source = _spec.source(spec)
    root, notes = _evsweep.run(
        path,
        text,
        source,
        os.fspath(out),
        threads,
        _shard(shard),
        resume,
        force,
        chunk_cells,
        max_cells,
        json.dumps(_sets(set)),
        callback(progress, "evsweep run"),
    )
    _notes(notes)
    return Path(root)


def read(out: str | os.PathLike[str], table: str = "summary", **scan: Any) -> "pl.LazyFrame":
    """A sweep's table as a ``polars.LazyFrame``, Hive partitions as columns.

    Args:
        out: the sweep's output folder (what :func:`run` returns).
        table: ``summary``, ``timeseries`` or ``cells``.
        **scan: passed on to ``polars.scan_parquet`` (``storage_options``, …).
    """
    import polars as pl

    if table not in ("summary", "timeseries", "cells"):
        raise InputError(f"table '{table}': allowed: summary, timeseries, cells", 2)
    root = os.fspath(out).rstrip("/")
    return pl.scan_parquet(f"{root}/{table}/**/*.parquet", hive_partitioning=True, **scan)


def sensitivity(
    out: str | os.PathLike[str],
    *,
    outputs: Sequence[str] = (),
    by: Sequence[str] = (),
    resamples: int = 1000,
    confidence: float = 0.95,
    seed: int = 2021,
    target_ci: float | None = None,
    max_cells: int | None = None,
    threads: int | None = None,
    progress: ProgressArg = True,
) -> "pl.DataFrame":
    """Sobol' indices (or Morris measures) of a finished sampled sweep.

    As ``evsweep sensitivity OUT``: the indices are written to
    ``OUT/sensitivity/indices.parquet`` and returned as a
    ``polars.DataFrame``. With ``target_ci`` the sweep is first extended
    until every interval is that narrow: those rounds are sweeps, shown
    by ``progress`` (as for :func:`run`: the cells of the round running),
    and Ctrl-C stops them between chunks (``KeyboardInterrupt``; the next
    call resumes the round). The analysis alone takes seconds and shows
    nothing.
    """
    import polars as pl

    args = ["sensitivity", os.fspath(out), "--quiet", "--resamples", str(resamples)]
    args += ["--confidence", repr(confidence), "--seed", str(seed)]
    for o in outputs:
        args += ["--output", o]
    for b in by:
        args += ["--by", b]
    if target_ci is not None:
        args += ["--target-ci", repr(target_ci)]
    if max_cells is not None:
        args += ["--max-cells", str(max_cells)]
    if threads is not None:
        args += ["--threads", str(threads)]
    _run_args(args, callback(progress, "evsweep sensitivity"))
    return pl.read_parquet(Path(out) / "sensitivity" / "indices.parquet")


def charging(
    spec: Spec,
    *,
    out: str | os.PathLike[str] = "output",
    threads: int | None = None,
    vehicles_per_class: int | None = None,
    shard: str | tuple[int, int] = "0/1",
    resume: bool = False,
    force: bool = False,
    merge: bool = False,
    base: str | os.PathLike[str] = ".",
    progress: ProgressArg = True,
) -> Path:
    """A fleet's charging demand, as ``evsweep charging SPEC``.

    Args:
        spec: the charging spec: a file (``charging/germany-2030.toml``),
            TOML text, or the spec as a dict (as ``tomllib`` reads it).
        out: output root; the run goes to ``out/charging/<name>/``.
        threads, shard, resume, force: as for :func:`run`.
        vehicles_per_class: sampled vehicles per class (over the spec's).
        merge: reduce the complete shards to the demand tables (no simulation).
        base: the folder the relative paths of a text or dict spec are
            taken from (a file's are taken from its own folder):
            ``"charging"`` for a dict read from ``charging/germany-2030.toml``.
        progress: as for :func:`run`, in vehicle-years.

    Returns:
        The run's folder, ``out/charging/<name>``.

    Ctrl-C stops the run between chunks of vehicle-years as SIGINT stops
    the command, and raises ``KeyboardInterrupt``; ``resume=True`` finishes it.
    """
    with _spec.as_file(spec, base) as path:
        args = _charging_args(path, out, threads, vehicles_per_class, shard, resume, force, merge)
        _run_args(args, callback(progress, "evsweep charging", "vehicle-years"))
    return Path(out) / "charging" / _spec.name(spec)


def _charging_args(
    spec: str,
    out: str | os.PathLike[str],
    threads: int | None,
    vehicles_per_class: int | None,
    shard: str | tuple[int, int],
    resume: bool,
    force: bool,
    merge: bool,
) -> list[str]:
    args = ["charging", spec, "--out", os.fspath(out), "--quiet"]
    if merge:
        args.append("--merge")
    else:
        args += ["--shard", _shard(shard)]
    if threads is not None:
        args += ["--threads", str(threads)]
    if vehicles_per_class is not None:
        args += ["--vehicles-per-class", str(vehicles_per_class)]
    if resume:
        args.append("--resume")
    if force:
        args.append("--force")
    return args


def calibrate(
    file: str | os.PathLike[str],
    measured: Mapping[str, float],
    *,
    out: str | os.PathLike[str] | None = None,
) -> Vehicle:
    """Fits a vehicle to its own measured bench results, as ``evsweep calibrate``.

    Args:
        file: a data sheet or a complete vehicle file.
        measured: wall-side Wh/km AC by bench cycle (``udds``, ``hwfet``,
            ``us06``, ``sc03``): one fits ``aux_kw``, two also ``traction_scale``.
        out: where to write the calibrated vehicle file (default: FILE's
            name with ``_calibrated.toml``, in the working directory).

    Returns:
        The calibrated vehicle (its ``calibration`` table holds the fit).

    No ``progress``: the fit runs a few bench trips per measured cycle
    (well under a second).
    """
    file = os.fspath(file)
    if out is None:
        out = Path(file).stem + "_calibrated.toml"
    pairs = ",".join(f"{c}={float(v)!r}" for c, v in measured.items())
    _run_args(["calibrate", file, "--measured", pairs, "--out", os.fspath(out)])
    return vehicle(os.fspath(out))
