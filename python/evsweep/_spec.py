"""A spec argument (a path, TOML text or a dict) as the core takes it.

:func:`run`, :func:`charging` and :func:`evsweep.dask.run` take a spec
the same three ways; this module is the one place that tells them apart.
A string is TOML text when it has a newline or an ``=`` and does not end
in ``.toml``; otherwise it is a path. A dict (as ``tomllib`` reads a spec)
becomes TOML text with its keys in the dict's order (:mod:`._toml`).
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any, Iterator, Mapping, Union

from . import _evsweep, _toml
from .errors import EvsweepError

__all__ = ["Spec", "as_file", "name", "name_in", "source", "text"]

#: A spec: a path to a TOML file, TOML text, or the spec as a dict.
Spec = Union[str, "os.PathLike[str]", Mapping[str, Any]]


def source(spec: Spec) -> tuple[str | None, str | None, str]:
    """``(path, text, source)``: exactly one of path and text, and the
    name the core's messages give the spec (the path, ``<string>`` or
    ``<dict NAME>``)."""
    if isinstance(spec, Mapping):
        return None, _toml.dumps(spec), f"<dict {spec.get('name', '?')}>"
    if isinstance(spec, os.PathLike):
        return os.fspath(spec), None, os.fspath(spec)
    if isinstance(spec, str):
        if "\n" in spec or ("=" in spec and not spec.endswith(".toml")):
            return None, spec, "<string>"
        return spec, None, spec
    raise TypeError(f"spec must be a path, TOML text or a dict, not {type(spec).__name__}")


def text(spec: Spec) -> tuple[str, str]:
    """``(text, source)``: the spec's TOML text (a file read) and its name."""
    path, body, src = source(spec)
    if body is None:
        body = Path(path).read_text()  # type: ignore[arg-type]
    return body, src


def name(spec: Spec) -> str:
    """The spec's ``name`` (its output folder's name)."""
    return name_in(*text(spec))


def name_in(body: str, src: str) -> str:
    """The ``name`` in spec text ``body`` (``src`` names it in errors)."""
    return str(json.loads(_evsweep.toml_to_json(body, src))["name"])


@contextlib.contextmanager
def as_file(spec: Spec, base: str | os.PathLike[str] = ".") -> Iterator[str]:
    """A path to the spec for a command that reads a spec file.

    A path is given as it is. Text or a dict is written, for the duration
    of the block, to a hidden temporary file in ``base``: a command takes
    a spec file's relative paths (``fleet = "../fleets/…"``) from the
    file's folder, so they are taken from ``base``.
    """
    path, body, src = source(spec)
    if body is None:
        yield path  # type: ignore[misc]
        return
    fd, tmp = tempfile.mkstemp(prefix=".evsweep-spec-", suffix=".toml", dir=os.fspath(base))
    try:
        with os.fdopen(fd, "w") as f:
            f.write(body)
        try:
            yield tmp
        except EvsweepError as e:
            # The messages name the spec as the caller gave it.
            raise type(e)(e.message.replace(tmp, src), e.code) from None
    finally:
        os.unlink(tmp)
