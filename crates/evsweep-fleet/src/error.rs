//! Why a projection failed: the fleet file (the core's [`FleetError`]), or
//! a step of this crate (reading the fleet file and the sweeps' summaries,
//! writing the tables).

use evsweep::fleet::FleetError;
use evsweep::output::OutputError;
use std::path::PathBuf;

/// Why `evsweep fleet` failed. [`ProjectionError::is_input_error`] tells
/// bad input (exit code 2) from runtime failures (exit code 1).
#[derive(Debug, thiserror::Error)]
pub enum ProjectionError {
    /// The fleet file's content (its TOML, a value out of range).
    #[error(transparent)]
    Fleet(#[from] FleetError),
    /// The fleet file cannot be read.
    #[error("cannot read fleet file {}: {source}", path.display())]
    ReadFleet {
        /// The fleet file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The sweep folder does not exist or has no summary table.
    #[error("{}: no sweep summary here (expected {}/summary/<k=v>/…/part-*.parquet, as `evsweep run` writes it)", path.display(), path.display())]
    NoSummary {
        /// The sweep folder.
        path: PathBuf,
    },
    /// A file in the summary tree that is not a finished Parquet part.
    #[error("{}: not a summary part file; a leftover temporary means the sweep was interrupted (finish it with `evsweep run SPEC --resume`)", path.display())]
    StrayFile {
        /// The file.
        path: PathBuf,
    },
    /// The summary lacks a column the projection needs.
    #[error("{}: the summary has no column `{column}` (written by another evsweep version?)", sweep.display())]
    MissingColumn {
        /// The sweep folder.
        sweep: PathBuf,
        /// The column.
        column: String,
    },
    /// The sweep has no cell for a combination the fleet needs.
    #[error("{}: the sweep lacks the cell {combination} that the fleet needs{reason}; add it to the sweep, or drop it from the fleet", sweep.display())]
    MissingCell {
        /// The sweep folder.
        sweep: PathBuf,
        /// The combination, `vehicle=small_truck technology_year=2030 …`.
        combination: String,
        /// Why, where a parameter that is not an axis of the sweep has
        /// another value in every cell (` (every cell of the sweep has …)`),
        /// else empty.
        reason: String,
    },
    /// The cell the fleet needs failed in the sweep.
    #[error("{}: cell {cell_id} ({combination}) failed in the sweep, and the fleet needs it: {error}", sweep.display())]
    FailedCell {
        /// The sweep folder.
        sweep: PathBuf,
        /// The combination.
        combination: String,
        /// The cell's id.
        cell_id: String,
        /// The cell's error message.
        error: String,
    },
    /// More than one cell matches a combination: the sweep varies other
    /// parameters too, and the fleet cannot choose.
    #[error("{}: {count} cells match {combination}; the sweep also varies {}, which the fleet does not fix (give the fleet a sweep with one cell per combination)", sweep.display(), .other_axes.join(", "))]
    AmbiguousCell {
        /// The sweep folder.
        sweep: PathBuf,
        /// The combination.
        combination: String,
        /// Matching cells.
        count: usize,
        /// The sweep's other axis columns.
        other_axes: Vec<String>,
    },
    /// Scanning or reading the summary failed (the fleet binary's Polars
    /// reader; its message).
    #[error("{}: reading the summary: {message}", sweep.display())]
    Polars {
        /// The sweep folder.
        sweep: PathBuf,
        /// The reader's error message.
        message: String,
    },
    /// Reading a sweep's manifest or writing a table failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Building an output batch failed.
    #[error("building the {table} table: {source}")]
    Arrow {
        /// The table.
        table: &'static str,
        /// The Arrow error.
        source: arrow_schema::ArrowError,
    },
}

impl ProjectionError {
    /// Whether this is bad input (the fleet file, or a sweep that does not
    /// fit the fleet): exit code 2. Otherwise a runtime failure: exit code 1.
    pub fn is_input_error(&self) -> bool {
        match self {
            Self::Fleet(_)
            | Self::ReadFleet { .. }
            | Self::NoSummary { .. }
            | Self::StrayFile { .. }
            | Self::MissingColumn { .. }
            | Self::MissingCell { .. }
            | Self::FailedCell { .. }
            | Self::AmbiguousCell { .. } => true,
            Self::Polars { .. } | Self::Output(_) | Self::Arrow { .. } => false,
        }
    }
}
