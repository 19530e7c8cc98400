#!/usr/bin/env bash
# Runs every test of evsweep on a fresh machine: formatting, lints, the Rust
# unit and integration tests, then the reference sweeps and the notebooks in
# a Python virtual environment this script creates.
set -euo pipefail
cd "$(dirname "$0")/.."
export RUST_BACKTRACE=0
# Outside the clone, so a fresh clone on the same machine reuses compiled dependencies.
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/evsweep/target}"

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --all-targets -- -D warnings
echo "== cargo test"
cargo test --all-targets
echo "== Python: reference outputs, readers, notebooks"
cargo build --bin evsweep
bash scripts/python-checks.sh "$CARGO_TARGET_DIR/debug/evsweep"
