"""The long calls (run, charging, sensitivity's extension rounds):
``progress=`` shows a bar or nothing and feeds a callback, and Ctrl-C
stops the call it reaches, and that call alone, as SIGINT stops the
command: ``KeyboardInterrupt`` promptly, every file under its final name
complete, and a resumed (or repeated) call ends where an uninterrupted
one does. Dict and TOML charging specs give the same files."""

from __future__ import annotations

import _thread
import io
import json
import shutil
import sys
import threading
import time
import tomllib
from pathlib import Path

import polars as pl
import pytest

import evsweep
from conftest import ROOT, parquet_files, sobol_spec

CHARGING = "charging/germany-2030.toml"
# Vehicle-years per class of the small charging runs; 2 classes x 4
# scenarios of the worked example.
VPC = 3
SCENARIOS = 4
# Per class for the runs Ctrl-C stops: still one chunk per scenario, long
# enough to stop in the middle.
LONG_VPC = 12


class Terminal(io.StringIO):
    """A stderr that says it is a terminal, so that progress=True draws."""

    def isatty(self) -> bool:
        return True


def test_progress_false_prints_nothing_true_draws_a_bar_and_a_callback_sees_every_chunk(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str]
) -> None:
    term = Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    quiet = evsweep.charging(CHARGING, out=tmp_path / "quiet", vehicles_per_class=VPC, progress=False)
    assert term.getvalue() == ""
    assert capfd.readouterr() == ("", "")
    seen: list[tuple[int, int, int]] = []
    called = evsweep.charging(CHARGING, out=tmp_path / "cb", vehicles_per_class=VPC, progress=lambda *p: seen.append(p))
    total = 2 * VPC * SCENARIOS
    # One report per chunk (one chunk per scenario: 6 < 128 vehicle-years).
    assert seen == [(VPC * 2 * (i + 1), total, 0) for i in range(SCENARIOS)]
    assert term.getvalue() == ""
    evsweep.charging(CHARGING, out=tmp_path / "bar", vehicles_per_class=VPC)
    drawn = term.getvalue()
    assert drawn.startswith("\revsweep charging [") and drawn.endswith(f"] {total}/{total} vehicle-years\n")
    assert parquet_files(quiet) == parquet_files(called)
    # A sampled sweep's extension round reports its cells the same way.
    root = evsweep.run(sobol_spec("sens", 16), out=tmp_path / "s", progress=False)
    rounds: list[tuple[int, int, int]] = []
    evsweep.sensitivity(root, target_ci=1e-6, max_cells=16 * 5 * 2, resamples=50, progress=lambda *p: rounds.append(p))
    assert rounds and rounds[-1] == (16 * 5, 16 * 5, 0)  # the round to N = 32: 16 new points x 5 cells
    assert all(a[0] <= b[0] for a, b in zip(rounds, rounds[1:]))


def interrupted(call, started: threading.Event) -> float:
    """Runs ``call()`` and presses Ctrl-C (``_thread.interrupt_main``, what
    a terminal's SIGINT does) from another thread once ``started`` is set
    (by a progress callback: the work is under way, the GIL released);
    asserts that the call raised KeyboardInterrupt and returns how many
    seconds after the Ctrl-C it did."""
    at: list[float] = []

    def press() -> None:
        if started.wait(300):
            at.append(time.monotonic())
            _thread.interrupt_main()

    presser = threading.Thread(target=press)
    presser.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        started.set()
        presser.join()
    return time.monotonic() - at[0]


def first_report(started: threading.Event):
    """A progress callback that sets ``started`` at the first report."""
    return lambda done, total, failed: started.set()


def test_ctrl_c_stops_charging_and_resume_finishes_it(tmp_path: Path) -> None:
    def run(out: str, **kw) -> Path:
        return evsweep.charging(CHARGING, out=tmp_path / out, vehicles_per_class=LONG_VPC, threads=1, **kw)

    t0 = time.monotonic()
    whole = run("whole", progress=False)
    took = time.monotonic() - t0
    started = threading.Event()
    late = interrupted(lambda: run("cut", progress=first_report(started)), started)
    assert late < 0.5 * took  # stopped at the next chunk, not at the end
    cut = tmp_path / "cut" / "charging" / "germany-2030"
    assert '"interrupted"' in (cut / "manifest.json").read_text()
    parts = parquet_files(cut)  # every file under its final name reads whole
    assert 0 < len(parts) < len(parquet_files(whole))
    assert run("cut", resume=True, progress=False) == cut
    assert parquet_files(cut) == parquet_files(whole)


def test_ctrl_c_stops_a_sensitivity_round_and_the_next_call_resumes_it(tmp_path: Path) -> None:
    root = evsweep.run(sobol_spec("sens", 512), out=tmp_path / "a", progress=False)
    shutil.copytree(root, tmp_path / "b")
    # One extension round, to N = 1024: 2560 cells in three chunks.
    kw = dict(target_ci=1e-6, max_cells=512 * 5 * 2, resamples=50, threads=1)
    t0 = time.monotonic()
    want = evsweep.sensitivity(tmp_path / "b", progress=False, **kw)
    took = time.monotonic() - t0
    started = threading.Event()
    late = interrupted(lambda: evsweep.sensitivity(root, progress=first_report(started), **kw), started)
    assert late < 0.5 * took
    rounds = root / "extension"
    manifests = [json.loads(p.read_text()) for p in rounds.rglob("manifest.json")]
    assert manifests and "interrupted" in json.dumps(manifests)
    parquet_files(rounds)  # every file under its final name reads whole
    assert not (root / "sensitivity" / "indices.parquet").exists()
    got = evsweep.sensitivity(root, progress=False, **kw)
    assert got.equals(want)
    assert parquet_files(root / "sensitivity") == parquet_files(tmp_path / "b" / "sensitivity")


def test_ctrl_c_stops_only_its_own_call(tmp_path: Path) -> None:
    """Two charging runs at once, one on another Python thread: Ctrl-C
    (which Python delivers to the main thread) stops the main thread's run;
    the other finishes, equal to a run alone; the next call is not stopped."""
    alone = evsweep.charging(CHARGING, out=tmp_path / "alone", vehicles_per_class=LONG_VPC, threads=1, progress=False)
    other: dict[str, object] = {}
    started = threading.Event()

    def background() -> None:
        try:
            other["root"] = evsweep.charging(
                CHARGING, out=tmp_path / "other", vehicles_per_class=LONG_VPC, threads=1, progress=lambda *p: started.set()
            )
        except BaseException as e:  # noqa: BLE001 - reported below
            other["error"] = e

    t = threading.Thread(target=background)
    t.start()
    assert started.wait(120)
    mine = threading.Event()
    interrupted(
        lambda: evsweep.charging(CHARGING, out=tmp_path / "main", vehicles_per_class=LONG_VPC, threads=1, progress=first_report(mine)),
        mine,
    )
    t.join()
    assert "error" not in other, other.get("error")
    assert parquet_files(Path(other["root"])) == parquet_files(alone)  # type: ignore[arg-type]
    # No stop left behind: the next call runs to the end.
    again = evsweep.charging(CHARGING, out=tmp_path / "again", vehicles_per_class=VPC, progress=False)
    assert '"interrupted"' not in (again / "manifest.json").read_text()


def test_charging_from_a_dict_or_toml_text_equals_the_file(tmp_path: Path) -> None:
    text = (ROOT / CHARGING).read_text()
    spec = tomllib.loads(text)
    a = evsweep.charging(CHARGING, out=tmp_path / "file", vehicles_per_class=VPC, progress=False)
    b = evsweep.charging(spec, out=tmp_path / "dict", vehicles_per_class=VPC, base="charging", progress=False)
    c = evsweep.charging(text, out=tmp_path / "text", vehicles_per_class=VPC, base="charging", progress=False)
    assert a.name == b.name == c.name == spec["name"]
    want = parquet_files(a)
    assert len(want) >= 2
    assert parquet_files(b) == want and parquet_files(c) == want
    for f in ("summary.json",):
        assert (b / f).read_bytes() == (a / f).read_bytes() == (c / f).read_bytes()
    # No temporary spec is left in `base`; a bad dict names itself.
    assert not list((ROOT / "charging").glob(".evsweep-spec-*"))
    with pytest.raises(evsweep.InputError) as e:
        evsweep.charging({**spec, "year": "x"}, out=tmp_path / "bad", base="charging", progress=False)
    assert e.value.file == "<dict germany-2030>" and ".evsweep-spec-" not in e.value.message
