//! The library's API for the other crates of this workspace: the fleet
//! projection's binary (crates/evsweep-fleet) and the Python bindings
//! (crates/evsweep-py). What the commands do, reachable without running
//! the command line (a trip as `evsweep trip --json` gives it, a sweep's
//! plan as `evsweep run` loads it, a command line run in this process
//! with its own stop flag and progress), and the manners every evsweep
//! binary shares (exit codes, a closed stdout, `--version`). The
//! definitions stay beside the commands in `cli`; this module does no IO
//! of its own.

pub use crate::cli::remote::ReadDir;
pub use crate::cli::set::resolve_with;
pub use crate::cli::sweep::{failed_cells, load_text, load_with, parse_out, plan_notes};
pub use crate::cli::trip::{simulate, TripOutcome};
pub use crate::cli::unix::print;
pub use crate::cli::{chain, run_args, run_command, CliError, Session, VERSION};
