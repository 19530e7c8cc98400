//! The sweep executor: rayon workers simulate the cells of a [`Plan`] chunk
//! by chunk, encode each chunk's Parquet files in memory, and send them
//! through a bounded channel to one writer thread, which writes them
//! atomically and then records the chunk as done in the manifest. Memory
//! stays flat however large the grid: at most a few chunks are in flight.
//!
//! Determinism: a chunk is a fixed list of cells (by shard and chunk size),
//! its rows are ordered by cell, and every cell's inputs come from the spec
//! alone, so the files are identical on 1 or N threads.
//!
//! Faults: a run takes its shard's lock first ([`lock`]: a second process
//! on the same shard is refused, naming the first's pid), and an output
//! directory it cannot create or write is bad input, refused before any
//! cell runs. A chunk's files appear complete under their final names or
//! not at all (`output::atomic`), and the manifest lists a chunk, with the
//! number and size of its files, only after they are in place; `--resume`
//! checks those files and reruns every chunk not listed or not intact
//! ([`shard`]). A stop request ([`StopFlag`], set by the binary on
//! SIGINT/SIGTERM) abandons the chunks in progress, writes those finished,
//! and records the shard as interrupted.

mod design;
pub mod lock;
mod pool;
pub mod shard;
mod stop;

pub use shard::{open_shard, open_shard_in, Opened, Repaired, ShardSpec};
pub use stop::{signal_name, StopFlag};

use crate::output::{
    self, ColumnKind, EncodedFile, OutputError, StepColumns, Store, SummaryRow, Timings,
};
use crate::sim::record::NoRecord;
use crate::sim::run_trip;
use crate::sim::summary::TripSummary;
use crate::sweep::{Cell, CellId, ParamValue, Plan, Resolver, TimeseriesMode};
use design::{axis_kinds, design_columns, design_row};
use lock::{LockError, ShardLock};
use pool::RecordPool;
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::sync_channel;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How to run a plan.
#[derive(Debug, Clone)]
pub struct RunOptions<'a> {
    /// Output root; the sweep goes to `<out>/<name>/`.
    pub out: PathBuf,
    /// Worker threads (`None`: all cores).
    pub threads: Option<usize>,
    /// This process runs shard `k` of `n`.
    pub shard: (u64, u64),
    /// Continue an interrupted run of the same spec.
    pub resume: bool,
    /// Replace an existing output of a different spec.
    pub force: bool,
    /// Cells per chunk (`None`: 1024 summary-only, 32 with time series).
    pub chunk_cells: Option<u64>,
    /// Stop between chunks when this is set (`None`: run to the end): the
    /// binary's signal flag, or one of the caller's (a call from Python).
    pub stop: Option<&'a StopFlag>,
}

/// What a finished run did.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The sweep directory.
    pub root: PathBuf,
    /// Cells of this shard.
    pub cells: u64,
    /// Cells simulated in this invocation (resumed chunks excluded).
    pub simulated: u64,
    /// Cells that failed (recorded with their error).
    pub failed: u64,
    /// Time-series rows written.
    pub timeseries_rows: u64,
    /// Bytes written.
    pub bytes: u64,
    /// Where the time went.
    pub timings: Timings,
    /// Done chunks `--resume` found damaged and ran again.
    pub repaired: Vec<Repaired>,
}

/// Progress, as the writer thread sees it.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Cells done (resumed chunks included).
    pub done: u64,
    /// Cells of this shard.
    pub total: u64,
    /// Failed so far.
    pub failed: u64,
}

/// A long job's progress callback, `(done, total)` units of its work (a
/// charging run's vehicle-years, an extension round's cells), called
/// after every chunk from the thread that commits it.
#[derive(Clone, Copy)]
pub struct ProgressFn<'a>(pub &'a (dyn Fn(u64, u64) + Sync));

impl std::fmt::Debug for ProgressFn<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ProgressFn(..)")
    }
}

/// The first line where spec text `new` differs from `old`, for the
/// refusal of a different spec: `line 12: "seed = 1" here, "seed = 2" there`.
pub fn first_difference(old: &str, new: &str) -> String {
    let (mut a, mut b) = (old.lines(), new.lines());
    for n in 1.. {
        match (a.next(), b.next()) {
            (Some(x), Some(y)) if x == y => continue,
            (None, None) => break,
            (x, y) => {
                let show = |l: Option<&str>| {
                    l.map_or("(end of spec)".to_string(), |l| format!("`{}`", l.trim()))
                };
                return format!("line {n} of the spec: {} here, {} there", show(y), show(x));
            }
        }
    }
    "the spec texts differ only in line endings".to_string()
}

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The output directory holds another spec's results (bad input, exit 2).
    #[error("{root} holds the output of a different spec ('{existing}'; {differs}); use --force to replace it, or --out elsewhere")]
    DifferentSpec {
        /// The sweep directory.
        root: PathBuf,
        /// The other sweep's name.
        existing: String,
        /// What differs: the first line of the spec text that does
        /// ([`first_difference`]).
        differs: String,
    },
    /// `--resume` with nothing to resume from (bad input).
    #[error("--resume: {0} has no manifest of this shard to resume from; run without --resume to start it")]
    NothingToResume(PathBuf),
    /// A manifest that cannot be read (bad input).
    #[error("{reason}: the manifest is damaged; {}", if *resume {
        "cannot resume from it: run without --resume to start this shard over"
    } else {
        "remove it, or use --force to replace the whole output"
    })]
    DamagedManifest {
        /// The manifest.
        path: PathBuf,
        /// What is wrong with it (names the file).
        reason: String,
        /// Whether `--resume` wanted it.
        resume: bool,
    },
    /// The output directory cannot be created or written (bad input).
    #[error("output directory {path}: {error}")]
    OutputDir {
        /// The directory (or the file in its place).
        path: PathBuf,
        /// The OS error.
        error: std::io::Error,
    },
    /// Another process runs this shard into this directory.
    #[error("{}: another evsweep ({}) is running shard {shard} into {root}; wait for it to finish or stop it", path.display(), match pid { Some(p) => format!("pid {p}"), None => "pid unknown, perhaps on another host".to_string() })]
    Locked {
        /// The lock file.
        path: PathBuf,
        /// The sweep directory.
        root: PathBuf,
        /// `k/n`.
        shard: String,
        /// The holder's pid.
        pid: Option<u32>,
    },
    /// Stopped by a signal between chunks; the manifest is consistent.
    #[error("interrupted by {}: {done} of {total} chunks are written and recorded in {root}; run the same command with --resume to finish", signal_name(*signal))]
    Interrupted {
        /// The signal.
        signal: i32,
        /// Chunks done.
        done: u64,
        /// Chunks of the shard.
        total: u64,
        /// The sweep directory.
        root: PathBuf,
    },
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The thread pool could not start.
    #[error("cannot start {0} worker threads")]
    Threads(usize),
    /// A filesystem operation outside the Parquet writer failed.
    #[error("{path}: {error}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The error (in the message, so not a `source`).
        error: std::io::Error,
    },
}

impl RunError {
    /// Whether this is bad input (exit code 2) rather than a runtime failure.
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            RunError::DifferentSpec { .. }
                | RunError::NothingToResume(_)
                | RunError::DamagedManifest { .. }
                | RunError::OutputDir { .. }
        )
    }

    /// The exit code: 2 bad input, 128 + signal when interrupted, else 1.
    pub fn exit_code(&self) -> u8 {
        match self {
            RunError::Interrupted { signal, .. } => 128u8.saturating_add(*signal as u8),
            e if e.is_input_error() => 2,
            _ => 1,
        }
    }
}

/// Whether an error creating or writing into the output directory means
/// the user pointed it somewhere unwritable (bad input, not a failure).
fn unwritable(e: &std::io::Error) -> bool {
    use std::io::ErrorKind::*;
    matches!(
        e.kind(),
        PermissionDenied | ReadOnlyFilesystem | NotADirectory | AlreadyExists
    ) || e.raw_os_error() == Some(libc::EPERM)
}

/// [`take_root`] for a local store; nothing for an object store, where the
/// manifest's compare-and-swap refuses a second writer instead.
pub fn take_root_in(root: &Store, k: u64, n: u64) -> Result<Option<ShardLock>, RunError> {
    root.as_local().map(|dir| take_root(dir, k, n)).transpose()
}

/// Creates the sweep directory and takes shard `k/n`'s lock in it (held
/// until the returned lock is dropped).
pub fn take_root(root: &std::path::Path, k: u64, n: u64) -> Result<ShardLock, RunError> {
    let dir_err = |error: std::io::Error| {
        if unwritable(&error) {
            RunError::OutputDir {
                path: root.to_path_buf(),
                error,
            }
        } else {
            RunError::Io {
                path: root.to_path_buf(),
                error,
            }
        }
    };
    std::fs::create_dir_all(root).map_err(dir_err)?;
    ShardLock::acquire(root, k, n).map_err(|e| match e {
        LockError::Held { path, pid } => RunError::Locked {
            path,
            root: root.to_path_buf(),
            shard: format!("{k}/{n}"),
            pid,
        },
        LockError::Io { error, .. } => dir_err(error),
    })
}

/// The resolved spec as the manifest records it.
fn resolved_json(plan: &Plan, chunk: u64) -> serde_json::Value {
    let every_s = match plan.spec.output.timeseries {
        TimeseriesMode::Off => None,
        TimeseriesMode::Every { every_s } => Some(every_s),
    };
    serde_json::json!({
        "name": plan.spec.name,
        "description": plan.spec.description,
        "seed": plan.spec.seed,
        "cells": plan.grid.len(),
        // Sampled axes are listed under "sample" (their values are in the cells table).
        "axes": plan.grid.axis_names().iter().enumerate().filter(|(_, name)| !crate::sweep::sample::is_sampled(plan.spec.sample.as_ref(), name)).map(|(a, name)| serde_json::json!({
            "name": &**name,
            "values": plan.grid.axis_values(a).iter().map(|v| v.to_string()).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "sample": plan.spec.sample.as_ref().map(crate::sweep::sample::manifest_json),
        "base": plan.grid.base().iter().map(|(k, v)| (k.to_string(), serde_json::Value::String(v.to_string()))).collect::<serde_json::Map<_, _>>(),
        "partition_by": plan.spec.output.partition_by.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
        "timeseries_every_s": every_s,
        "compression": plan.spec.output.compression.name(),
        "chunk_cells": chunk,
    })
}

/// One cell's result.
struct CellResult {
    cell: Cell,
    summary: Result<TripSummary, String>,
    records: StepColumns,
    design: Result<Vec<ParamValue>, Arc<str>>,
}

/// One chunk, simulated and encoded.
struct ChunkDone {
    chunk: u64,
    files: Vec<EncodedFile>,
    cells: u64,
    failed: u64,
    ts_rows: u64,
    expand_s: f64,
    simulate_s: f64,
    encode_s: f64,
}

/// Runs (this shard of) the plan into the local directory `opts.out`.
/// `progress` is called from the writer thread after every chunk.
pub fn run(
    plan: &Plan,
    opts: &RunOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<RunReport, RunError> {
    run_in(plan, opts, &Store::Local(opts.out.clone()), progress)
}

/// [`run`] into the output root `out` (a local directory or an S3
/// prefix; `opts.out` is not used). On S3 there is no lock: a second
/// writer of the same shard fails on the manifest's compare-and-swap or on
/// a part file's conditional create (`output::store`).
pub fn run_in(
    plan: &Plan,
    opts: &RunOptions,
    out: &Store,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<RunReport, RunError> {
    let started = Instant::now();
    let (k, n) = opts.shard;
    let root = out.join(&plan.spec.name);
    // Held to the end of the run; the kernel drops it however we end.
    let _lock = take_root_in(&root, k, n)?;
    let mut sh = shard::open(plan, opts, &root)?;
    let (chunk_cells, repaired) = (sh.chunk_cells, std::mem::take(&mut sh.repaired));
    let stop = || opts.stop.and_then(StopFlag::requested);

    let shard_cells = if n == 0 || k >= n {
        0
    } else {
        (plan.grid.len() - k).div_ceil(n)
    };
    let chunks = shard_cells.div_ceil(chunk_cells);
    let todo: Vec<u64> = (0..chunks)
        .filter(|c| !sh.status.chunks_done.contains_key(c))
        .collect();

    let axis_names: Vec<Arc<str>> = plan.grid.axis_names().to_vec();
    let kinds = axis_kinds(plan);
    let partition_by: Vec<usize> = plan
        .spec
        .output
        .partition_by
        .iter()
        .filter_map(|p| axis_names.iter().position(|a| a == p))
        .collect();
    let axes = output::AxisColumns::new(axis_names.clone(), partition_by).with_kinds(kinds.clone());
    let (design_names, design_kinds) = design_columns(plan, &kinds);
    let compression = plan.spec.output.compression;
    let resolver = Resolver::new(plan);
    let every_s = match plan.spec.output.timeseries {
        TimeseriesMode::Off => None,
        TimeseriesMode::Every { every_s } => Some(every_s),
    };

    let threads = opts.threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|_| RunError::Threads(threads))?;
    // A rendezvous channel: a finished chunk waits in its producer until
    // the writer takes it, so at most one chunk per worker is in memory
    // (a queue of finished chunks would fill whenever writing lags, and
    // memory would then depend on the grid's size). `None`: a chunk
    // abandoned on a stop request.
    let (tx, rx) = sync_channel::<Result<Option<ChunkDone>, OutputError>>(0);
    let record_pool = RecordPool::new(if every_s.is_some() {
        pool.current_num_threads() * chunk_cells as usize
    } else {
        0
    });

    let mut report = RunReport {
        root: root.display_path(),
        cells: shard_cells,
        simulated: 0,
        failed: sh.status.cells_failed,
        timeseries_rows: 0,
        bytes: 0,
        timings: sh.status.timings,
        repaired,
    };
    let mut first_error: Option<RunError> = None;

    let job = ChunkJob {
        plan,
        resolver: &resolver,
        axes: &axes,
        design_names: &design_names,
        design_kinds: &design_kinds,
        chunk_cells,
        shard: (k, n),
        every_s,
        compression,
        record_pool: &record_pool,
        stop: &stop,
    };
    let next = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        // One dispatcher per worker thread takes the next chunk and runs it
        // in the pool (its cells in parallel): at most that many chunks are
        // in flight, however many the grid has. (A parallel iterator over
        // the chunks would let a worker waiting inside one chunk steal and
        // start another, so memory would grow with the number of chunks.)
        let producers: Vec<_> = (0..pool.current_num_threads().max(1))
            .map(|_| {
                let tx = tx.clone();
                let (next, todo, pool) = (&next, &todo, &pool);
                let (job, stop) = (&job, &stop);
                scope.spawn(move || {
                    while stop().is_none() {
                        let Some(&chunk) = todo.get(next.fetch_add(1, Ordering::Relaxed)) else {
                            break;
                        };
                        let done = pool.install(|| simulate_chunk(job, chunk));
                        // The writer stops receiving only after an IO error;
                        // then nothing is left to do.
                        if tx.send(done).is_err() {
                            break;
                        }
                    }
                })
            })
            .collect();
        drop(tx);
        let mut done_cells = sh.status.cells_done;
        for msg in rx {
            // After an error, and after a stop request, chunks that arrive
            // are abandoned (the one being written when the signal came is
            // finished: a stop is only looked at between chunks).
            if first_error.is_some() || stop().is_some() {
                continue;
            }
            let c = match msg {
                Ok(Some(c)) => c,
                Ok(None) => continue,
                Err(e) => {
                    first_error = Some(e.into());
                    continue;
                }
            };
            let result = (|| {
                sh.status.timings.expand_s += c.expand_s;
                sh.status.timings.simulate_s += c.simulate_s;
                sh.status.timings.encode_s += c.encode_s;
                let bytes = sh.commit(&root, c.chunk, &c.files, c.cells, c.failed)?;
                report.simulated += c.cells;
                report.failed += c.failed;
                report.timeseries_rows += c.ts_rows;
                report.bytes += bytes;
                done_cells += c.cells;
                progress(Progress {
                    done: done_cells,
                    total: shard_cells,
                    failed: report.failed,
                });
                Ok::<(), RunError>(())
            })();
            if let Err(e) = result {
                first_error = Some(e);
            }
        }
        for p in producers {
            let _ = p.join();
        }
    });
    sh.status.timings.total_s += started.elapsed().as_secs_f64();
    report.timings = sh.status.timings;
    let ended = sh.close(&root, first_error.is_some(), stop(), chunks);
    match first_error {
        Some(e) => Err(e),
        None => ended.map(|()| report),
    }
}

/// What every chunk of a run shares.
struct ChunkJob<'a> {
    plan: &'a Plan,
    resolver: &'a Resolver,
    axes: &'a output::AxisColumns,
    design_names: &'a [Arc<str>],
    design_kinds: &'a [ColumnKind],
    chunk_cells: u64,
    shard: (u64, u64),
    every_s: Option<f64>,
    compression: output::Compression,
    record_pool: &'a RecordPool,
    stop: &'a (dyn Fn() -> Option<i32> + Sync),
}

/// Simulates and encodes chunk `chunk` (in a rayon worker); `None` if a
/// stop request came before all its cells ran.
fn simulate_chunk(job: &ChunkJob, chunk: u64) -> Result<Option<ChunkDone>, OutputError> {
    let ChunkJob {
        plan,
        resolver,
        axes,
        design_names,
        design_kinds,
        chunk_cells,
        shard: (k, n),
        every_s,
        compression,
        record_pool,
        stop,
    } = *job;
    let t0 = Instant::now();
    let first = k + chunk * chunk_cells * n;
    let cells: Vec<Cell> = (0..chunk_cells)
        .map(|i| first + i * n)
        .take_while(|&i| i < plan.grid.len())
        .map(|i| plan.grid.cell(i))
        .collect();
    let expand_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let record = every_s.is_some();
    // Cells of a chunk in parallel too; `collect` keeps their order, and
    // stops at the first cell skipped on a stop request.
    let results: Option<Vec<CellResult>> = cells
        .into_par_iter()
        .map(|cell| {
            stop()
                .is_none()
                .then(|| simulate_cell(plan, resolver, cell, every_s, design_names, record_pool))
        })
        .collect();
    let Some(results) = results else {
        return Ok(None);
    };
    let simulate_s = t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    let file = output::part_file_name(k as u32, n as u32, chunk);
    let rows: Vec<SummaryRow> = results
        .iter()
        .map(|r| SummaryRow {
            cell_id: r.cell.id,
            cell_index: r.cell.index,
            axes: &r.cell.axes,
            result: r.summary.as_ref().map_err(|e| e.as_str()),
        })
        .collect();
    let mut files = output::encode_partitioned_summary(axes, &rows, &file, compression)?;
    let mut ts_rows = 0;
    if record {
        let ts: Vec<(CellId, &[ParamValue], &StepColumns)> = results
            .iter()
            .filter(|r| r.summary.is_ok())
            .map(|r| (r.cell.id, r.cell.axes.as_slice(), &r.records))
            .collect();
        // (Decimated as recorded: see `simulate_cell`.)
        let ts_files = output::encode_partitioned_timeseries(axes, &ts, None, &file, compression)?;
        ts_rows = ts_files.iter().map(|f| f.rows).sum();
        files.extend(ts_files);
    }
    drop(rows);
    let failed = results.iter().filter(|r| r.summary.is_err()).count() as u64;
    let cells = results.len() as u64;
    // The design rows move out of the results (no copies); the record
    // buffers go back to the pool.
    let design: Vec<(CellId, u64, Vec<ParamValue>)> = results
        .into_iter()
        .map(|r| {
            record_pool.give(r.records);
            let id = r.cell.id;
            r.design
                .map(|d| (id, r.cell.index, d))
                .map_err(|column| OutputError::Table {
                    path: PathBuf::from(output::CELLS_TABLE).join(&file),
                    message: format!("cell {id}: no value for the design column `{column}`"),
                })
        })
        .collect::<Result<_, _>>()?;
    let batch = output::cells_batch_with_kinds(design_names, Some(design_kinds), &design)?;
    files.push(output::encode_cells(&batch, &file, compression)?);
    let encode_s = t2.elapsed().as_secs_f64();
    Ok(Some(ChunkDone {
        chunk,
        files,
        cells,
        failed,
        ts_rows,
        expand_s,
        simulate_s,
        encode_s,
    }))
}

fn simulate_cell(
    plan: &Plan,
    resolver: &Resolver,
    cell: Cell,
    every_s: Option<f64>,
    design_names: &[Arc<str>],
    record_pool: &RecordPool,
) -> CellResult {
    let mut records = StepColumns::default();
    let summary = resolver.resolve(&cell).map_err(|e| e.message).map(|trip| {
        if let Some(every_s) = every_s {
            // Steps are kept at multiples of the interval, as recorded;
            // every step when the interval is not longer than the step.
            let steps = trip.route.steps();
            let dt = trip.route.dt_s;
            let (every, kept) = if every_s > dt + 1e-9 {
                // (Steps end at k·dt, k = 1 … steps: at most this many multiples.)
                let kept = (steps as f64 * dt / every_s).floor() as usize + 1;
                (Some(every_s), kept.min(steps))
            } else {
                (None, steps)
            };
            records = record_pool.take(every, kept);
            run_trip(&trip.vehicle, &trip.route, &trip.conditions, &mut records)
        } else {
            run_trip(&trip.vehicle, &trip.route, &trip.conditions, &mut NoRecord)
        }
    });
    let design = design_row(plan, resolver, &cell, design_names);
    CellResult {
        cell,
        summary,
        records,
        design,
    }
}

/// Human-readable timings for `--timings`.
pub fn timings_table(t: &Timings, validate: Duration) -> String {
    format!(
        "timings (thread-seconds for the parallel phases):\n  validate spec   {:>9.3} s\n  expand grid     {:>9.3} s\n  simulate        {:>9.3} s\n  encode Parquet  {:>9.3} s\n  write (IO)      {:>9.3} s\n  total (wall)    {:>9.3} s\n",
        validate.as_secs_f64(),
        t.expand_s,
        t.simulate_s,
        t.encode_s,
        t.io_s,
        t.total_s
    )
}
