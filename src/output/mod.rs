//! The Parquet/JSON boundary: Arrow schemas of the three tables, the
//! Hive-partitioned atomic Parquet writer, and the sweep manifest.
//!
//! This is the only module that knows Arrow and Parquet, and the only one in
//! the library (besides reading specs) that does file IO. The pure parts —
//! partition paths ([`partition_path`]), grouping rows by partition
//! ([`divide_by_partition`]) and building record batches ([`summary_batch`],
//! [`timeseries_batch`], [`cells_batch`]) — do no IO and are unit-tested
//! without it; the writers ([`write_parquet_atomic`],
//! [`write_partitioned_summary`], [`write_partitioned_timeseries`]) and
//! [`Manifest`] do the IO.
//!
//! Layout under `<out>/<sweep>/`:
//!
//! ```text
//! manifest.json
//! cells/part-<k>of<n>-<chunk>.parquet                the design matrix
//! summary/<k=v>/…/part-<k>of<n>-<chunk>.parquet      one row per cell
//! timeseries/<k=v>/…/part-<k>of<n>-<chunk>.parquet   one row per cell and step
//! ```
//!
//! Every file evsweep writes goes through one atomic writer ([`atomic`]:
//! temporary name, write, fsync, rename, directory fsync), so a file under
//! its final name is always complete; file names are
//! deterministic per (shard, chunk) ([`part_file_name`]), so rewriting a
//! chunk after a crash replaces its files instead of duplicating them.

pub mod atomic;
mod batch;
mod columns;
mod csv;
pub mod fault;
mod manifest;
mod partition;
mod props;
#[cfg(feature = "s3")]
pub mod s3;
pub mod store;
pub mod table;
mod totals;
mod tsfile;
mod verify;
mod write;

#[cfg(test)]
mod tests;

pub use atomic::{remove_temporaries, write_atomic, write_files, write_files_with, Stale};
pub use batch::{
    cells_batch, cells_batch_with_kinds, summary_batch, summary_schema, timeseries_batch,
    timeseries_schema, StepColumns, SummaryRow, STEP_COLUMNS, SUMMARY_COLUMNS,
};
pub use columns::{infer_kinds, AxisColumns, ColumnKind};
pub use csv::encode_csv;
pub use manifest::{
    is_manifest_file, manifest_file, rfc3339_utc, spec_hash, ChunkRecord, Manifest, ShardState,
    ShardStatus, Timings, MANIFEST_FILE, SCHEMA_VERSION,
};
pub use partition::{decode_partition_value, divide_by_partition, partition_path};
pub use props::{
    summary_writer_properties, writer_properties, writer_properties_for, Compression,
    ROW_GROUP_ROWS,
};
pub use store::{LocalCopy, Location, Store, S3_BUILD_HINT};
pub use totals::{table_totals, TableTotals};
pub use verify::{check_parquet, shard_parts, shard_parts_in, shard_parts_of, PartFile};
pub use write::{
    encode_cells, encode_parquet, encode_partitioned_summary, encode_partitioned_timeseries,
    first_u64, part_file_name, read_part, read_table, table_parts, write_cells, write_chunk_files,
    write_chunk_files_to, write_encoded, write_parquet_atomic, write_partitioned_summary,
    write_partitioned_timeseries, EncodedFile, FileInfo, HivePartition, CELLS_TABLE,
    SMALL_FILE_ROWS, SUMMARY_TABLE, TIMESERIES_TABLE,
};

use arrow_schema::ArrowError;
use parquet::errors::ParquetError;
use std::path::PathBuf;

/// Errors of the output layer. Every variant that concerns a file names it.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file system operation failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Parquet encoding or decoding failed, not tied to a file.
    #[error(transparent)]
    Parquet(#[from] ParquetError),
    /// Parquet encoding or decoding of a given file failed.
    #[error("{}: {source}", path.display())]
    ParquetFile {
        /// The file being written or read.
        path: PathBuf,
        /// The underlying error.
        source: ParquetError,
    },
    /// Building an Arrow array or batch failed.
    #[error(transparent)]
    Arrow(#[from] ArrowError),
    /// Reading or writing JSON (the manifest) failed.
    #[error("{}: {source}", path.display())]
    Json {
        /// The JSON file.
        path: PathBuf,
        /// The underlying error.
        source: serde_json::Error,
    },
    /// A parameter column holds values of incompatible types (only `Int`
    /// and `Float` mix, into `Float64`).
    #[error("column `{column}`, row {row}: a {found} value in a {expected} column")]
    ColumnType {
        /// Column (parameter path) name.
        column: String,
        /// Row index within the batch.
        row: usize,
        /// The column's type.
        expected: &'static str,
        /// The offending value's type.
        found: &'static str,
    },
    /// A row has a different number of parameter values than there are columns.
    #[error("row {row}: {found} parameter values for {expected} columns")]
    RowWidth {
        /// Row index within the batch.
        row: usize,
        /// Number of columns.
        expected: usize,
        /// Number of values in the row.
        found: usize,
    },
    /// A partition column index is out of range, or repeated.
    #[error("partition column index {index} is invalid for {columns} axis columns")]
    PartitionIndex {
        /// The bad index.
        index: usize,
        /// Number of axis columns.
        columns: usize,
    },
    /// The decimation interval is not a positive finite number.
    #[error(
        "time-series interval every_s = {every_s} must be a positive finite number of seconds"
    )]
    InvalidEvery {
        /// The value given.
        every_s: f64,
    },
    /// A count does not fit its column type.
    #[error("{what} = {value} does not fit its column type")]
    Overflow {
        /// What overflowed.
        what: &'static str,
        /// The value.
        value: u64,
    },
    /// The manifest was written by an evsweep with another layout.
    #[error("{}: schema_version {found}, but this evsweep reads and writes {supported}", path.display())]
    SchemaVersion {
        /// The manifest.
        path: PathBuf,
        /// Version in the file.
        found: u32,
        /// The version this build writes and reads.
        supported: u32,
    },
    /// An object store (or the location of one) failed or refused a request.
    #[error("{location}: {message}")]
    Store {
        /// The URL of the object or prefix concerned.
        location: String,
        /// What went wrong, after the retries.
        message: String,
    },
    /// A conditional write found another writer's object: the second
    /// writer of a part file, or a manifest changed since it was read.
    #[error("{location}: {message}")]
    Conflict {
        /// The URL of the object.
        location: String,
        /// What was found.
        message: String,
    },
    /// Files read back from a table cannot be combined.
    #[error("{}: {message}", path.display())]
    Table {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Result of the output layer.
pub type Result<T, E = OutputError> = std::result::Result<T, E>;

/// Attaches a path to an IO error.
pub(crate) fn io_err(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> OutputError {
    let path = path.into();
    move |source| OutputError::Io { path, source }
}
