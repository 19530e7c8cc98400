//! `evsweep fleet` (the `evsweep-fleet` binary, which `evsweep fleet …`
//! runs): the fleet and grid-demand projection over a finished sweep.

use clap::{CommandFactory, Parser};
use evsweep::cli::{chain, CliError};
use evsweep_fleet::{run_fleet_command, FleetPaths};
use std::path::PathBuf;
use std::process::ExitCode;

/// Projects a fleet's energy (battery and grid side, TWh/a, real world
/// against type approval) and its hourly grid demand from a finished sweep.
#[derive(Debug, Parser)]
#[command(
    name = "evsweep-fleet",
    bin_name = "evsweep fleet",
    version = evsweep::cli::VERSION,
    after_help = "Example:\n  evsweep run sweeps/fleet-germany.toml\n  evsweep run sweeps/fleet-germany-type-approval.toml\n  evsweep fleet fleets/germany-2030.toml --from output/fleet-germany"
)]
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

/// Parses the command line, runs the projection and returns the exit code:
/// bad input (the fleet file, a sweep that lacks a cell the fleet needs) is
/// 2, a failure to read or write is 1.
pub fn main() -> ExitCode {
    evsweep::cli::run_command(FleetArgs::command(), run)
}

/// Runs the projection.
fn run(args: FleetArgs) -> Result<(), CliError> {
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
            CliError::runtime(chain(&e))
        }
    })?;
    if !args.quiet {
        return evsweep::cli::print(&format!("{report}\n"));
    }
    Ok(())
}
