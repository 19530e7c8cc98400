//! Integration tests: one binary (see STYLE.md).

mod common;
mod model_reference;
mod sweep_cli;
mod trip_cli;
mod trip_invariants;
