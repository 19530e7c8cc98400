//! `evsweep fleet`: the fleet and grid-demand projection over a finished sweep.

use super::CliError;
use crate::fleet::{run_fleet_command, FleetPaths};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `evsweep fleet`.
#[derive(Debug, Args)]
pub struct FleetArgs {
    /// The fleet spec (TOML, e.g. fleets/germany-2030.toml).
    fleet: PathBuf,
    /// The real-world sweep's output folder, e.g. output/fleet-germany.
    #[arg(long)]
    from: PathBuf,
    /// The type-approval sweep's output folder (default: the fleet's
    /// `type_approval.sweep`, beside the --from folder).
    #[arg(long)]
    type_approval: Option<PathBuf>,
    /// Where the tables go (default: FROM/fleet/<fleet name>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print nothing on success.
    #[arg(long, short)]
    quiet: bool,
}

/// Runs `evsweep fleet`: bad input (the fleet file, a sweep that lacks a
/// cell the fleet needs) is exit code 2, a failure to read or write is 1.
pub fn run(args: FleetArgs) -> Result<(), CliError> {
    let report = run_fleet_command(FleetPaths {
        fleet: &args.fleet,
        from: &args.from,
        type_approval: args.type_approval.as_deref(),
        out: args.out.as_deref(),
    })
    .map_err(|e| {
        if e.is_input_error() {
            CliError::input(e)
        } else {
            CliError::runtime(super::chain(&e))
        }
    })?;
    if !args.quiet {
        return super::unix::print(&format!("{report}\n"));
    }
    Ok(())
}
