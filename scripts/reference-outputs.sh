#!/usr/bin/env bash
# Produces every dataset the notebooks and the Python checks read, under OUT:
# the reference sweeps (and, once it exists, the fleet projection).
# Usage: scripts/reference-outputs.sh EVSWEEP_BINARY OUT
set -euo pipefail
bin="$1"
out="$2"
cd "$(dirname "$0")/.."

# Each line is one evsweep command; a rerun of the same spec rewrites its
# output from scratch, so the script is idempotent.
"$bin" run sweeps/paper-2021.toml --out "$out" --quiet
"$bin" run sweeps/variants.toml --out "$out" --quiet
"$bin" run sweeps/type-approval.toml --out "$out" --quiet
