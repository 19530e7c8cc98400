//! File IO: atomic Parquet files, Hive-partitioned tables, cleanup after a
//! crash, and reading a table back.

use super::atomic::{write_atomic, write_files_with, Stale};
use super::batch::{
    check_every, decimate_cells, summary_batch_with, timeseries_schema, StepColumns, SummaryRow,
};
use super::columns::AxisColumns;
use super::partition::{decode_partition_value, divide_by_partition, partition_path};
use super::props::{summary_writer_properties, writer_properties_for, Compression};
use super::tsfile::encode_timeseries;
use super::{io_err, OutputError, Result, Store};
use crate::sweep::cell::{CellId, ParamValue};
use arrow_array::{ArrayRef, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::{ParquetRecordBatchReader, ParquetRecordBatchReaderBuilder};
use parquet::arrow::ArrowWriter;
use parquet::file::properties::WriterProperties;
use std::fs::{self, File};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Directory of the design matrix under a sweep root.
pub const CELLS_TABLE: &str = "cells";
/// Directory of the summary table under a sweep root.
pub const SUMMARY_TABLE: &str = "summary";
/// Directory of the time-series table under a sweep root.
pub const TIMESERIES_TABLE: &str = "timeseries";

/// The file name of chunk `chunk` of shard `shard` of `shards`:
/// `part-<shard>of<shards>-<chunk:06>.parquet`. Deterministic, so a chunk
/// rewritten on resume replaces its earlier file instead of adding one, and
/// distinct across shards, so n shards can write into one tree.
pub fn part_file_name(shard: u32, shards: u32, chunk: u64) -> String {
    format!("part-{shard}of{shards}-{chunk:06}.parquet")
}

/// A file written: its path relative to the sweep root, rows and bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileInfo {
    /// Path relative to the sweep root, e.g. `summary/vehicle=small_car/part-1of1-000000.parquet`.
    pub path: PathBuf,
    /// Rows in the file.
    pub rows: u64,
    /// Size of the file, bytes.
    pub bytes: u64,
}

/// Writes `batch` to `<dir>/<file_name>` atomically: written as
/// `<dir>/.<file_name>.tmp-<pid>`, fsync'd, then renamed (replacing an
/// earlier file of that name); parent directories are created. A file under
/// its final name is therefore always complete. Returns the bytes written.
pub fn write_parquet_atomic(
    dir: &Path,
    file_name: &str,
    batch: &RecordBatch,
    props: WriterProperties,
) -> Result<u64> {
    let data = encode_parquet(batch, props).map_err(|e| in_file(e, &dir.join(file_name)))?;
    write_atomic(dir, file_name, &data)
}

/// A Parquet file encoded in memory, not yet written: what a worker thread
/// hands the writer thread, so that encoding (the CPU-heavy part) runs in
/// parallel and the single writer only does file IO.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EncodedFile {
    /// Path relative to the sweep root, e.g. `summary/vehicle=small_car/part-1of1-000000.parquet`.
    pub path: PathBuf,
    /// Rows in the file.
    pub rows: u64,
    /// The complete Parquet file.
    pub data: Vec<u8>,
}

/// Encodes `batch` as a complete Parquet file in memory (no IO).
pub fn encode_parquet(batch: &RecordBatch, props: WriterProperties) -> Result<Vec<u8>> {
    let mut w = ArrowWriter::try_new(Vec::new(), batch.schema(), Some(props))?;
    w.write(batch)?;
    Ok(w.into_inner()?)
}

/// Files with fewer rows than this are written uncompressed. Their column
/// chunks hold at most a kilobyte or so, which compression barely shrinks,
/// while every compressed column chunk costs a compressor context: zstd's
/// runs CPUID on creation, which traps to the hypervisor on a virtual
/// machine (about 17 µs per column chunk on the one BENCHMARKS.md
/// describes). A time-series sweep's chunks (32 cells) write summary and
/// design-matrix files of a few dozen rows beside every time-series file:
/// compressed, they made about 5 % of its run time.
pub const SMALL_FILE_ROWS: usize = 128;

/// `props` for a file of `rows` rows: uncompressed below [`SMALL_FILE_ROWS`].
fn for_rows(props: WriterProperties, rows: usize) -> WriterProperties {
    if rows < SMALL_FILE_ROWS {
        props
            .into_builder()
            .set_compression(parquet::basic::Compression::UNCOMPRESSED)
            .build()
    } else {
        props
    }
}

/// A Parquet error while encoding `path`, with the path.
fn in_file(e: OutputError, path: &Path) -> OutputError {
    match e {
        OutputError::Parquet(source) => OutputError::ParquetFile {
            path: path.to_path_buf(),
            source,
        },
        e => e,
    }
}

/// Encodes one batch of a table partition; one of fewer than
/// [`SMALL_FILE_ROWS`] rows uncompressed.
fn encode_part(
    rel_dir: PathBuf,
    file_name: &str,
    batch: &RecordBatch,
    props: WriterProperties,
) -> Result<EncodedFile> {
    let path = rel_dir.join(file_name);
    let props = for_rows(props, batch.num_rows());
    let data = encode_parquet(batch, props).map_err(|e| in_file(e, &path))?;
    Ok(EncodedFile {
        path,
        rows: batch.num_rows() as u64,
        data,
    })
}

/// Writes encoded files under `root`, each atomically (temporary name,
/// fsync, rename; directories created), after removing temporaries of the
/// same names a crash left ([`super::atomic::write_files`]). Returns what
/// was written.
pub fn write_encoded(root: &Path, files: &[EncodedFile]) -> Result<Vec<FileInfo>> {
    write_encoded_with(root, files, Stale::Remove)
}

/// [`write_encoded`] for a sweep shard's chunk: the shard removed its
/// stale temporaries when it started ([`super::remove_temporaries`]).
pub fn write_chunk_files(root: &Path, files: &[EncodedFile]) -> Result<Vec<FileInfo>> {
    write_chunk_files_to(&Store::Local(root.to_path_buf()), files)
}

/// [`write_chunk_files`] into any [`Store`] (on S3: conditional creates).
pub fn write_chunk_files_to(store: &Store, files: &[EncodedFile]) -> Result<Vec<FileInfo>> {
    let bytes = store.put_files(&file_list(files))?;
    Ok(file_infos(files, bytes))
}

fn write_encoded_with(root: &Path, files: &[EncodedFile], stale: Stale) -> Result<Vec<FileInfo>> {
    let bytes = write_files_with(root, &file_list(files), stale)?;
    Ok(file_infos(files, bytes))
}

/// `(path, bytes)` of each file, for the writers.
fn file_list(files: &[EncodedFile]) -> Vec<(PathBuf, &[u8])> {
    files
        .iter()
        .map(|f| (f.path.clone(), f.data.as_slice()))
        .collect()
}

/// What was written: each file with its size as the writer reported it.
fn file_infos(files: &[EncodedFile], bytes: Vec<u64>) -> Vec<FileInfo> {
    files
        .iter()
        .zip(bytes)
        .map(|(f, bytes)| FileInfo {
            path: f.path.clone(),
            rows: f.rows,
            bytes,
        })
        .collect()
}

/// Encodes the summary of `rows`, one file per partition, in memory (no
/// IO): the CPU part of [`write_partitioned_summary`], for worker threads.
pub fn encode_partitioned_summary(
    axes: &AxisColumns,
    rows: &[SummaryRow],
    file_name: &str,
    c: Compression,
) -> Result<Vec<EncodedFile>> {
    let kinds = axes.kinds_for(rows.iter().map(|r| r.axes))?;
    let keys = partition_keys(axes, rows.iter().map(|r| r.axes))?;
    let mut files = Vec::new();
    for (values, idx) in divide_by_partition(&keys) {
        let part: Vec<SummaryRow> = idx.iter().map(|&i| rows[i]).collect();
        let batch = summary_batch_with(axes, &kinds, &part)?;
        let rel = Path::new(SUMMARY_TABLE).join(partition_path(&axes.partition_keys(&values)));
        let props = summary_writer_properties(&batch.schema(), c);
        files.push(encode_part(rel, file_name, &batch, props)?);
    }
    Ok(files)
}

/// Writes the summary of `rows`, one file per partition:
/// `<root>/summary/<k=v>/…/<file_name>`. Partition columns are not stored
/// in the files (Hive style: they live in the directory names). Column
/// kinds are `axes.kinds` or inferred once over all `rows`, so every
/// partition's file has the same schema. No rows, no files. Returns the
/// files written.
pub fn write_partitioned_summary(
    root: &Path,
    axes: &AxisColumns,
    rows: &[SummaryRow],
    file_name: &str,
    c: Compression,
) -> Result<Vec<FileInfo>> {
    write_encoded(root, &encode_partitioned_summary(axes, rows, file_name, c)?)
}

/// Encodes the time series of `cells`, one file per partition, in memory
/// (no IO): the CPU part of [`write_partitioned_timeseries`], for worker
/// threads. The columns and rows are those of [`super::timeseries_batch`];
/// the files are written from the recorded columns through Parquet's
/// column writers (see `tsfile`). Partitions left without rows get no file.
pub fn encode_partitioned_timeseries(
    axes: &AxisColumns,
    cells: &[(CellId, &[ParamValue], &StepColumns)],
    every_s: Option<f64>,
    file_name: &str,
    c: Compression,
) -> Result<Vec<EncodedFile>> {
    check_every(every_s)?;
    let kinds = axes.kinds_for(cells.iter().map(|c| c.1))?;
    let keys = partition_keys(axes, cells.iter().map(|c| c.1))?;
    let decimated = decimate_cells(cells, every_s);
    let mut files = Vec::new();
    for (values, idx) in divide_by_partition(&keys) {
        let part: Vec<(CellId, &[ParamValue], &StepColumns)> = idx
            .iter()
            .map(|&i| {
                let (id, params, steps) = cells[i];
                (id, params, decimated.get(i).unwrap_or(steps))
            })
            .collect();
        let rows: usize = part.iter().map(|c| c.2.len()).sum();
        if rows == 0 {
            continue;
        }
        let rel = Path::new(TIMESERIES_TABLE).join(partition_path(&axes.partition_keys(&values)));
        let path = rel.join(file_name);
        let props = for_rows(
            writer_properties_for(&timeseries_schema(axes, &kinds), c),
            rows,
        );
        let (data, rows) =
            encode_timeseries(axes, &kinds, &part, props).map_err(|e| in_file(e, &path))?;
        files.push(EncodedFile {
            path,
            rows: rows as u64,
            data,
        });
    }
    Ok(files)
}

/// Writes the time series of `cells`, one file per partition:
/// `<root>/timeseries/<k=v>/…/<file_name>`, decimated by `every_s` (see
/// [`super::timeseries_batch`]). Partitions left without rows get no file.
/// Returns the files written.
pub fn write_partitioned_timeseries(
    root: &Path,
    axes: &AxisColumns,
    cells: &[(CellId, &[ParamValue], &StepColumns)],
    every_s: Option<f64>,
    file_name: &str,
    c: Compression,
) -> Result<Vec<FileInfo>> {
    write_encoded(
        root,
        &encode_partitioned_timeseries(axes, cells, every_s, file_name, c)?,
    )
}

/// Encodes a design-matrix batch (from [`super::cells_batch`]) as
/// `cells/<file_name>`, in memory.
pub fn encode_cells(batch: &RecordBatch, file_name: &str, c: Compression) -> Result<EncodedFile> {
    let props = writer_properties_for(&batch.schema(), c);
    encode_part(PathBuf::from(super::CELLS_TABLE), file_name, batch, props)
}

/// Writes a design-matrix batch (from [`super::cells_batch`]) to
/// `<root>/cells/<file_name>`.
pub fn write_cells(
    root: &Path,
    batch: &RecordBatch,
    file_name: &str,
    c: Compression,
) -> Result<FileInfo> {
    let f = encode_cells(batch, file_name, c)?;
    let mut written = write_encoded(root, std::slice::from_ref(&f))?;
    // `write_encoded` returns one FileInfo per file given: exactly one.
    written.pop().ok_or_else(|| OutputError::Table {
        path: f.path,
        message: "not written".to_string(),
    })
}

fn partition_keys<'a>(
    axes: &AxisColumns,
    rows: impl Iterator<Item = &'a [ParamValue]>,
) -> Result<Vec<Vec<ParamValue>>> {
    rows.enumerate()
        .map(|(row, v)| {
            super::columns::check_width(row, axes.names.len(), v.len())?;
            Ok(axes.partition_values(v))
        })
        .collect()
}

/// Decoded `(key, value)` pairs of a file's Hive partition directories.
pub type HivePartition = Vec<(String, String)>;

/// Every `.parquet` file under `dir` (temporaries skipped), with the
/// decoded Hive partition `(key, value)` pairs of its directories, sorted by path.
pub(crate) fn table_files(dir: &Path) -> Result<Vec<(PathBuf, HivePartition)>> {
    let mut files = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), Vec::new())];
    while let Some((d, parts)) = stack.pop() {
        for entry in fs::read_dir(&d).map_err(io_err(&d))? {
            let entry = entry.map_err(io_err(&d))?;
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') {
                continue;
            }
            if entry.file_type().map_err(io_err(&path))?.is_dir() {
                let mut p: Vec<(String, String)> = parts.clone();
                if let Some((k, v)) = name.split_once('=') {
                    p.push((decode_partition_value(k), decode_partition_value(v)));
                }
                stack.push((path, p));
            } else if name.ends_with(".parquet") {
                files.push((path, parts.clone()));
            }
        }
    }
    files.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(files)
}

/// Opens a Parquet file for reading batch by batch; errors name the file.
pub(crate) fn open_parquet(path: &Path) -> Result<ParquetRecordBatchReader> {
    let pq = |source| OutputError::ParquetFile {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io_err(path))?;
    ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(pq)?
        .build()
        .map_err(pq)
}

/// Reads every Parquet file under `<root>/<table>` (recursively, in path
/// order), adding the Hive partition columns from the directory names as
/// `Utf8` columns after the stored ones, and returns the batches (one or
/// more per file; their schemas agree when the partition keys do). A
/// missing table reads as no batches. For tests and small tables: it holds
/// everything in memory ([`table_parts`] and [`read_part`] read a file at
/// a time).
pub fn read_table(root: &Path, table: &str) -> Result<Vec<RecordBatch>> {
    let mut out = Vec::new();
    for (path, parts) in table_parts(root, table)? {
        out.extend(read_part(&path, &parts)?);
    }
    Ok(out)
}

/// The Parquet files under `<root>/<table>` in path order, each with its
/// Hive partition (key, value) pairs; none for a missing table.
pub fn table_parts(root: &Path, table: &str) -> Result<Vec<(PathBuf, HivePartition)>> {
    let dir = root.join(table);
    if !dir.exists() {
        return Ok(Vec::new());
    }
    table_files(&dir)
}

/// The batches of one file of [`table_parts`], with its partition columns.
pub fn read_part(path: &Path, parts: &[(String, String)]) -> Result<Vec<RecordBatch>> {
    let mut out = Vec::new();
    for batch in open_parquet(path)? {
        out.push(with_partition_columns(path, batch?, parts)?);
    }
    Ok(out)
}

/// The first value of the `UInt64` column `column` of a Parquet file
/// (`None` without rows): one row of that column is decoded.
pub fn first_u64(path: &Path, column: &str) -> Result<Option<u64>> {
    let pq = |source| OutputError::ParquetFile {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io_err(path))?;
    let b = ParquetRecordBatchReaderBuilder::try_new(file).map_err(pq)?;
    let schema = b.parquet_schema();
    let idx = (0..schema.num_columns())
        .find(|&i| schema.column(i).name() == column)
        .ok_or_else(|| OutputError::Table {
            path: path.to_path_buf(),
            message: format!("no column '{column}'"),
        })?;
    let mask = parquet::arrow::ProjectionMask::leaves(schema, [idx]);
    let mut reader = b
        .with_projection(mask)
        .with_batch_size(1)
        .with_limit(1)
        .build()
        .map_err(pq)?;
    let Some(batch) = reader.next() else {
        return Ok(None);
    };
    let batch = batch?;
    Ok(batch
        .column(0)
        .as_any()
        .downcast_ref::<arrow_array::UInt64Array>()
        .filter(|a| arrow_array::Array::len(*a) > 0)
        .map(|a| a.value(0)))
}

fn with_partition_columns(
    path: &Path,
    batch: RecordBatch,
    parts: &[(String, String)],
) -> Result<RecordBatch> {
    if parts.is_empty() {
        return Ok(batch);
    }
    let n = batch.num_rows();
    let schema = batch.schema();
    let mut fields: Vec<Field> = schema.fields().iter().map(|f| f.as_ref().clone()).collect();
    let mut cols: Vec<ArrayRef> = batch.columns().to_vec();
    for (k, v) in parts {
        if schema.column_with_name(k).is_some() {
            return Err(OutputError::Table {
                path: path.to_path_buf(),
                message: format!("partition column `{k}` is also stored in the file"),
            });
        }
        fields.push(Field::new(k, DataType::Utf8, false));
        cols.push(Arc::new(StringArray::from_iter_values(
            std::iter::repeat_n(v.as_str(), n),
        )));
    }
    Ok(RecordBatch::try_new(Arc::new(Schema::new(fields)), cols)?)
}
