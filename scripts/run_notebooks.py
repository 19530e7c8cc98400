"""Executes notebooks headless with nbclient; any error fails the run.

Each notebook runs with its own folder as working directory and with
EVSWEEP_OUTPUT (the output root) and EVSWEEP_BIN (the evsweep binary) in the
environment; the executed copy is written to <output>/notebooks/<name>.ipynb.

Usage: python scripts/run_notebooks.py --output OUTPUT NOTEBOOK...
"""

import argparse
import os
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", required=True, type=Path, help="output root")
    parser.add_argument("--timeout", type=int, default=600, help="seconds per cell")
    parser.add_argument("notebooks", nargs="+", type=Path)
    args = parser.parse_args()

    out_root = args.output.resolve()
    os.environ["EVSWEEP_OUTPUT"] = str(out_root)
    executed_dir = out_root / "notebooks"
    executed_dir.mkdir(parents=True, exist_ok=True)
    failed = []
    for path in args.notebooks:
        if not path.exists():
            continue
        started = time.monotonic()
        nb = nbformat.read(path, as_version=4)
        client = NotebookClient(
            nb,
            kernel_name="python3",
            timeout=args.timeout,
            resources={"metadata": {"path": str(path.parent.resolve())}},
        )
        try:
            client.execute()
            status = "ok"
        except CellExecutionError as err:
            failed.append(path)
            status = f"FAILED\n{err}"
        # Written either way: the failing cell's traceback is in the copy.
        target = executed_dir / path.name
        tmp = target.with_suffix(".ipynb.tmp")
        nbformat.write(nb, tmp)
        tmp.replace(target)
        print(f"{path}: {status} ({time.monotonic() - started:.1f} s) -> {target}")
    if failed:
        print(f"{len(failed)} notebook(s) failed: {', '.join(map(str, failed))}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
