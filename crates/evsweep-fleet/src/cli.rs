//! `evsweep fleet` (the `evsweep-fleet` binary, which `evsweep fleet …`
//! runs): the fleet and grid-demand projection over a finished sweep.

use clap::{CommandFactory, Parser};
use evsweep::api::{chain, CliError, ReadDir};
use evsweep_fleet::{load_fleet, run_fleet_command, type_approval_dir, FleetPaths, FLEET_DIR};
use std::path::PathBuf;
use std::process::ExitCode;

/// Projects a fleet's energy (battery and grid side, TWh/a, real world
/// against type approval) and its hourly grid demand from a finished sweep.
#[derive(Debug, Parser)]
#[command(
    name = "evsweep-fleet",
    bin_name = "evsweep fleet",
    version = evsweep::api::VERSION,
    after_help = "Example:\n  evsweep run sweeps/fleet-germany.toml\n  evsweep run sweeps/fleet-germany-type-approval.toml\n  evsweep fleet fleets/germany-2030.toml --from output/fleet-germany"
)]
pub struct FleetArgs {
    /// The fleet spec (TOML, e.g. fleets/germany-2030.toml).
    fleet: PathBuf,
    /// The real-world sweep's output folder, e.g. output/fleet-germany
    /// (or s3://bucket/prefix/fleet-germany, with the `s3` feature).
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
    evsweep::api::run_command(FleetArgs::command(), run)
}

/// Folders of a sweep a projection never reads.
const SKIP: [&str; 3] = ["timeseries", "figures", "fleet"];

/// Runs the projection. An `s3://` sweep (and its type-approval sweep) is
/// read from a local copy; without `--out`, the tables go back to the
/// sweep's `fleet/<fleet name>/` prefix.
fn run(args: FleetArgs) -> Result<(), CliError> {
    let from = ReadDir::open(&args.from, &SKIP)?;
    let mut out = args.out.clone();
    let ta = match (&args.type_approval, from.is_remote()) {
        (Some(t), _) => Some(ReadDir::open(t, &SKIP)?),
        (None, false) => None,
        (None, true) => {
            let spec = load_fleet(&args.fleet).map_err(CliError::input)?;
            let beside = type_approval_dir(&spec, &args.from, None);
            out = out.or_else(|| Some(from.path.join(FLEET_DIR).join(&spec.name)));
            Some(ReadDir::open(&beside, &SKIP)?)
        }
    };
    let report = run_fleet_command(FleetPaths {
        fleet: &args.fleet,
        from: &from.path,
        type_approval: ta.as_ref().map(|t| t.path.as_path()),
        out: out.as_deref(),
    })
    .map_err(|e| {
        if e.is_input_error() {
            CliError::input(e)
        } else {
            CliError::runtime(chain(&e))
        }
    })?;
    if args.out.is_none() {
        let n = from.upload(FLEET_DIR)?;
        if from.is_remote() && !args.quiet {
            eprintln!(
                "evsweep: uploaded {n} files to {}/{FLEET_DIR}/",
                args.from.display()
            );
        }
    }
    if !args.quiet {
        return evsweep::api::print(&format!("{report}\n"));
    }
    Ok(())
}
