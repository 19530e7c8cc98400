//! The `evsweep-fleet` binary: the fleet projection, the only part of
//! evsweep that reads Parquet back with Polars. `evsweep fleet …` runs it
//! (found next to `evsweep` or on PATH), so the core builds without Polars.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
