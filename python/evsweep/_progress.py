"""Progress of a long call: a bar in Jupyter, a line on a terminal, or a callback.

Every long call (:func:`evsweep.run`, :func:`evsweep.sensitivity` while it
extends a sweep, :func:`evsweep.charging`) takes ``progress=`` and passes
:func:`callback`'s result to the extension module, which calls it from the
calling thread after every chunk of work.
"""

from __future__ import annotations

import sys
import time
from typing import Callable, TextIO, Union

#: What ``progress=`` takes: ``True`` (a bar where one can be shown),
#: ``False`` (nothing), or a function called with (done, total, failed).
ProgressArg = Union[bool, Callable[[int, int, int], object]]


def _in_notebook() -> bool:
    shell = sys.modules.get("IPython")
    if shell is None:
        return False
    try:
        ip = shell.get_ipython()  # type: ignore[attr-defined]
    except AttributeError:
        return False
    return ip is not None and type(ip).__name__ == "ZMQInteractiveShell"


class _Bar:
    """A text bar, redrawn at most every 0.2 s and at the end."""

    def __init__(self, label: str, unit: str) -> None:
        self.label = label
        self.unit = unit
        self.last = 0.0
        self.handle = None
        self.out = sys.stderr
        self.tty = sys.stderr.isatty()
        self.notebook = _in_notebook()

    def redirect(self, out: TextIO) -> None:
        """Draws on ``out`` instead of ``sys.stderr`` when that is the
        process's file descriptor 2 (which a command's capture replaces)."""
        try:
            if self.out.fileno() == 2:
                self.out = out
        except (AttributeError, OSError, ValueError):
            pass

    def text(self, done: int, total: int, failed: int) -> str:
        width = 30
        filled = width * done // total if total else width
        tail = f", {failed} failed" if failed else ""
        return f"{self.label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total} {self.unit}{tail}"

    def __call__(self, done: int, total: int, failed: int) -> None:
        now = time.monotonic()
        if done < total and now - self.last < 0.2:
            return
        self.last = now
        line = self.text(done, total, failed)
        if self.notebook:
            from IPython.display import display  # type: ignore[import-not-found]

            if self.handle is None:
                self.handle = display({"text/plain": line}, raw=True, display_id=True)
            else:
                self.handle.update({"text/plain": line}, raw=True)
        elif self.tty:
            end = "\n" if done >= total else ""
            self.out.write("\r" + line + end)
            self.out.flush()


def callback(progress: ProgressArg, label: str, unit: str = "cells") -> Callable[[int, int, int], object] | None:
    """The callback for ``progress=``; None when nothing is to be shown.
    ``label`` names the call on the bar, ``unit`` what it counts."""
    if progress is False or progress is None:
        return None
    if progress is True:
        bar = _Bar(label, unit)
        return bar if (bar.notebook or bar.tty) else None
    if callable(progress):
        return progress
    raise TypeError(f"progress must be True, False or a callable, not {type(progress).__name__}")
