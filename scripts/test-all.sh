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
# The whole workspace: the core, the fleet projection (crates/evsweep-fleet)
# and the Python bindings (crates/evsweep-py), without and with the `s3`
# feature (the object-store output, off by default). With the bindings in
# every line, the shared dependencies have one set of features (arrow's
# `ffi` included) and compile once; `cargo build` alone (the README's first
# command) builds the default member, the core, without PyO3 or `ffi`.
echo "== cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings
echo "== cargo clippy --features s3"
cargo clippy --workspace --all-targets --features evsweep/s3 -- -D warnings
# Builds both binaries side by side in $CARGO_TARGET_DIR/debug (the
# integration tests run them), where `evsweep fleet` (the fleet CLI tests,
# the reference outputs, the fleet notebook) finds evsweep-fleet. No separate
# `cargo build`: without the dev-dependencies it resolves other features
# and would compile the dependencies (Polars) a second time. With `s3`, so
# that the binaries the S3 checks run can write to an object store. The
# bindings have no Rust tests (pytest tests them, tests/python/api);
# python-checks.sh builds their wheel from this build's artefacts.
echo "== cargo test --features s3"
cargo test --workspace --all-targets --features evsweep/s3
echo "== Python: reference outputs, readers, notebooks"
bash scripts/python-checks.sh "$CARGO_TARGET_DIR/debug/evsweep"
echo "== S3: a local moto server, shards, kill and resume, faults"
bash scripts/s3-checks.sh "$CARGO_TARGET_DIR/debug/evsweep"
