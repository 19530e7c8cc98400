//! `evsweep run` and `evsweep expand`.

use super::CliError;
use crate::output::{Location, Store};
use crate::run::{self, Progress, RunOptions, StopFlag};
use crate::sweep::{expand_report, load_spec, parse_shard, Plan};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Arguments of `evsweep run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The sweep spec (TOML).
    spec: PathBuf,
    /// Output root: a path, file:///path or s3://bucket/prefix (with the
    /// `s3` feature); the sweep goes to OUT/<name>/.
    #[arg(long, default_value = "output", value_parser = parse_out)]
    out: Location,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    shards: ShardArgs,
    /// No progress output.
    #[arg(long, short)]
    quiet: bool,
    /// Print where the time went (validation, expansion, simulation, encoding, IO).
    #[arg(long)]
    timings: bool,
    /// Refuse grids larger than this.
    #[arg(long, default_value_t = 10_000_000)]
    max_cells: u64,
    /// Set a parameter of every cell by its path, over the spec's `[base]`
    /// (repeatable; not an axis): `vehicle.mass.payload_kg=300`.
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = super::set::parse_set)]
    set: Vec<(String, toml::Value)>,
    /// Cells per output chunk (default 1024 summary-only, 32 with time series).
    #[arg(long)]
    chunk_cells: Option<u64>,
}

/// The shard options of `evsweep run` and `evsweep charging`.
#[derive(Debug, Args)]
pub struct ShardArgs {
    /// Run shard k of n (0 <= k < n): a disjoint part of the cells (a
    /// sweep's cells i with i mod n = k; a charging run's vehicles v with
    /// v mod n = k).
    #[arg(long, default_value = "0/1")]
    pub shard: String,
    /// Finish an interrupted run of the same spec (and shard).
    #[arg(long)]
    pub resume: bool,
    /// Replace an existing output of a different spec.
    #[arg(long)]
    pub force: bool,
}

/// Parses an output root (`--out`, and the readers' folders): a path,
/// `file:///path` or `s3://bucket/prefix`. An S3 URL in a build without
/// the `s3` feature is refused here (exit 2), saying how to build it.
pub fn parse_out(s: &str) -> Result<Location, String> {
    check_out(s, cfg!(feature = "s3"))
}

/// [`parse_out`] in a build with (`s3_built`) or without the `s3` feature.
fn check_out(s: &str, s3_built: bool) -> Result<Location, String> {
    let loc = Location::parse(s)?;
    if loc.is_s3() && !s3_built {
        return Err(format!("`{s}`: {}", crate::output::S3_BUILD_HINT));
    }
    Ok(loc)
}

/// Opens an output root parsed by [`parse_out`]; a failure (bad AWS
/// configuration) is bad input.
pub fn open_out(loc: &Location) -> Result<Store, CliError> {
    Store::open(loc).map_err(|e| CliError::input(super::chain(&e)))
}

/// Arguments of `evsweep expand`.
#[derive(Debug, Args)]
pub struct ExpandArgs {
    /// The sweep spec (TOML).
    spec: PathBuf,
    /// How many cells to list.
    #[arg(long, default_value_t = 10)]
    first: usize,
    /// Refuse grids larger than this.
    #[arg(long, default_value_t = 10_000_000)]
    max_cells: u64,
}

/// Loads and validates a spec file: nothing runs on a bad spec.
pub fn load(path: &Path, max_cells: u64) -> Result<Plan, CliError> {
    load_with(path, max_cells, &[])
}

/// [`load`] with `--set` entries laid over the spec's `[base]`.
pub fn load_with(
    path: &Path,
    max_cells: u64,
    sets: &[(String, toml::Value)],
) -> Result<Plan, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::input(format!("cannot read sweep spec {}: {e}", path.display())))?;
    let text = if sets.is_empty() {
        text
    } else {
        super::set::spec_with(&text, &path.display().to_string(), sets)?
    };
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    // Relative paths in a spec are taken from the working directory, like the
    // command line's own paths, so `evsweep run sweeps/x.toml` finds `cycles/…`.
    let base_dir = if base.as_os_str().is_empty() || Path::new("cycles").exists() {
        PathBuf::from(".")
    } else {
        base
    };
    load_spec(&text, &path.display().to_string(), &base_dir, max_cells).map_err(CliError::input)
}

/// Loads and validates spec `text` that has no file (the Python bindings'
/// TOML strings and dicts): errors name `source` as they would a file, and
/// relative paths in it are taken from the working directory.
pub fn load_text(text: &str, source: &str, max_cells: u64) -> Result<Plan, CliError> {
    load_spec(text, source, Path::new("."), max_cells).map_err(CliError::input)
}

/// The notes and warnings `evsweep run` prints about a loaded plan before
/// it runs (idle axes, cold cells without cabin heating), without the
/// `evsweep: ` prefix.
pub fn plan_notes(plan: &Plan) -> Vec<String> {
    let mut notes: Vec<String> = crate::sweep::idle_axes(plan)
        .into_iter()
        .map(|w| format!("warning: {}: {w}", plan.source_name))
        .collect();
    if let Some((cold, n)) = crate::sweep::cold_cells_without_cabin(plan) {
        if cold > 0 {
            notes.push(format!(
                "note: {}: {cold} of {n} cells run below {} °C without cabin heating \
                 (variant paper2021 or cabin_climate = false; `variant = \"extended\"` heats the cabin)",
                plan.source_name,
                crate::sim::config::COLD_WITHOUT_CABIN_C
            ));
        }
    }
    notes
}

/// The error `evsweep run` ends with when cells failed (exit code 1).
pub fn failed_cells(report: &run::RunReport) -> Result<(), CliError> {
    if report.failed > 0 {
        return Err(CliError::runtime(format!(
            "{} of {} cells failed; their errors are in the summary's `error` column",
            report.failed, report.cells
        )));
    }
    Ok(())
}

/// Prints a warning for each axis that changes no cell (stderr).
fn warn_idle_axes(plan: &Plan) {
    for w in crate::sweep::idle_axes(plan) {
        eprintln!("evsweep: warning: {}: {w}", plan.source_name);
    }
}

/// Runs `evsweep expand`.
pub fn expand(args: ExpandArgs) -> Result<(), CliError> {
    let plan = load(&args.spec, args.max_cells)?;
    warn_idle_axes(&plan);
    super::unix::print(&expand_report(&plan, args.first))
}

/// Runs `evsweep run`; `stop` stops it between chunks.
pub fn run(args: RunArgs, stop: &StopFlag) -> Result<(), CliError> {
    let t0 = Instant::now();
    let (k, n) = parse_shard(&args.shards.shard).map_err(CliError::input)?;
    if args.threads == Some(0) {
        return Err(CliError::input("--threads must be at least 1"));
    }
    let plan = load_with(&args.spec, args.max_cells, &args.set)?;
    for n in plan_notes(&plan) {
        eprintln!("evsweep: {n}");
    }
    let validate = t0.elapsed();
    let store = open_out(&args.out)?;
    let opts = RunOptions {
        out: store.display_path(),
        threads: args.threads,
        shard: (k, n),
        resume: args.shards.resume,
        force: args.shards.force,
        chunk_cells: args.chunk_cells,
        stop: Some(stop),
    };
    let shard_cells = plan.grid.shard(k, n).count() as u64;
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        None
    } else {
        let b = ProgressBar::with_draw_target(Some(shard_cells), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} cells  {per_sec}  ETA {eta}  {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Some(b)
    };
    let last_line = Mutex::new(Instant::now());
    let quiet = args.quiet;
    let progress = |p: Progress| {
        if let Some(b) = &bar {
            b.set_position(p.done);
            if p.failed > 0 {
                b.set_message(format!("{} failed", p.failed));
            }
        } else if !quiet {
            // Plain periodic lines when not on a terminal.
            let mut last = last_line.lock().unwrap_or_else(|e| e.into_inner());
            if last.elapsed() >= Duration::from_secs(5) || p.done == p.total {
                *last = Instant::now();
                let rate = p.done as f64 / t0.elapsed().as_secs_f64().max(1e-9);
                eprintln!(
                    "evsweep: {}/{} cells ({} failed), {:.0} cells/s",
                    p.done, p.total, p.failed, rate
                );
            }
        }
    };
    let result = run::run_in(&plan, &opts, &store, &progress);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report = result.map_err(|e| CliError {
        code: e.exit_code(),
        message: super::chain(&e),
    })?;
    for r in &report.repaired {
        eprintln!(
            "evsweep: {}: {}; chunk {} was run again",
            r.path.display(),
            r.reason,
            r.chunk
        );
    }
    if !args.quiet {
        eprintln!(
            "evsweep: {} → {} ({} cells, {} simulated, {} failed, {} time-series rows, {:.1} MB) in {:.2} s",
            plan.spec.name,
            report.root.display(),
            report.cells,
            report.simulated,
            report.failed,
            report.timeseries_rows,
            report.bytes as f64 / 1e6,
            t0.elapsed().as_secs_f64()
        );
        let notebook = super::hints::notebook_for(&plan.spec.name);
        eprint!(
            "{}",
            super::hints::next_steps(&report.root, notebook.as_deref())
        );
    }
    if args.timings {
        eprint!("{}", run::timings_table(&report.timings, validate));
    }
    failed_cells(&report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn s3_roots_need_the_feature_and_other_schemes_are_refused() {
        let e = check_out("s3://b/x", false).unwrap_err();
        assert!(
            e.contains("`s3://b/x`") && e.contains("--features s3"),
            "{e}"
        );
        assert!(check_out("s3://b/x", true).unwrap().is_s3());
        assert_eq!(
            check_out("file:///tmp/o", false).unwrap(),
            Location::Local("/tmp/o".into())
        );
        let e = check_out("gs://b/x", true).unwrap_err();
        assert!(e.contains("unsupported scheme `gs://`"), "{e}");
    }
}
