#!/usr/bin/env bash
# The Python half of the test command: creates a virtual environment with
# the pinned packages of notebooks/requirements.txt, produces the reference
# outputs, builds and installs the Python package, runs every
# tests/python/test_*.py and the package's tests (tests/python/api/, pytest)
# and executes every notebook
# headless (executed copies land in output/notebooks/).
# Usage: scripts/python-checks.sh EVSWEEP_BINARY
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd)"
bin="$(realpath "$1")"
out="${EVSWEEP_OUTPUT:-$root/output}"
venv="${EVSWEEP_VENV:-$root/.venv}"
req="$root/notebooks/requirements.txt"

# (Re)install only when the pinned requirements changed.
stamp="$venv/.requirements.sha256"
want="$(sha256sum "$req" | cut -d' ' -f1)"
if [[ ! -x "$venv/bin/python" || "$(cat "$stamp" 2>/dev/null)" != "$want" ]]; then
    echo "== creating $venv from $req"
    python3 -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --upgrade pip
    "$venv/bin/python" -m pip install --quiet -r "$req"
    echo "$want" > "$stamp"
fi
py="$venv/bin/python"

# The Python package (pyproject.toml): the abi3 wheel built from this clone
# with maturin, installed into the venv over any earlier build. In the dev
# profile, into $CARGO_TARGET_DIR like the rest: crates/evsweep-py is a
# member of the root workspace, so the wheel links the core and the
# dependencies `cargo test --workspace` compiled (test-all.sh) instead of
# compiling them again in release (`pip install .` builds a release wheel).
echo "== maturin build: the evsweep wheel into $venv"
wheels="$(mktemp -d)"
"$venv/bin/maturin" build --profile dev --locked --quiet --out "$wheels"
"$py" -m pip install --quiet --force-reinstall --no-deps "$wheels"/evsweep-*.whl
rm -rf "$wheels"

echo "== reference outputs into $out"
bash scripts/reference-outputs.sh "$bin" "$out"

# The notebooks and checks read the test-size sensitivity sweep unless told otherwise.
export EVSWEEP_SENSITIVITY_SWEEP="${EVSWEEP_SENSITIVITY_SWEEP:-sensitivity-quick}"
export EVSWEEP_BIN="$bin" EVSWEEP_OUTPUT="$out"
for t in tests/python/test_*.py; do
    [[ -e "$t" ]] || continue
    echo "== $t"
    "$py" "$t"
done

# The package against the CLI (trips, time series, sweeps, errors, the
# GIL, Ctrl-C) and on a local Dask cluster of two worker processes.
echo "== pytest tests/python/api"
"$py" -m pytest -q -p no:cacheprovider tests/python/api

echo "== notebooks"
"$py" scripts/run_notebooks.py --output "$out" notebooks/*.ipynb
