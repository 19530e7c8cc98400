//! Tables built column by column (the charging run's `vehicles/`,
//! `sessions/`, demand and partial tables): typed columns from iterators
//! and their encoding as one Parquet file, every column non-null, zstd.
//! The callers name their columns; the Arrow arrays are built here.

use super::{encode_parquet, writer_properties, Compression, EncodedFile, OutputError};
use arrow_array::{
    ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray,
    TimestampMillisecondArray, UInt64Array,
};
use arrow_schema::{Field, Schema};
use std::path::Path;
use std::sync::Arc;

/// One column of a table.
pub type Column = ArrayRef;

/// A column of f64.
pub fn f64s(v: impl IntoIterator<Item = f64>) -> Column {
    Arc::new(Float64Array::from_iter_values(v))
}

/// A column of u64.
pub fn u64s(v: impl IntoIterator<Item = u64>) -> Column {
    Arc::new(UInt64Array::from_iter_values(v))
}

/// A column of i64.
pub fn i64s(v: impl IntoIterator<Item = i64>) -> Column {
    Arc::new(Int64Array::from_iter_values(v))
}

/// A column of strings.
pub fn strs<'a>(v: impl IntoIterator<Item = &'a str>) -> Column {
    Arc::new(StringArray::from_iter_values(v))
}

/// A column of booleans.
pub fn bools(v: impl IntoIterator<Item = bool>) -> Column {
    Arc::new(BooleanArray::from_iter(v.into_iter().map(Some)))
}

/// UTC instants (Unix seconds) as a millisecond timestamp column: Parquet
/// has no second unit, and its TIMESTAMP_MILLIS is what DuckDB and Polars
/// read as a timestamp.
pub fn utc_seconds(v: impl IntoIterator<Item = i64>) -> Column {
    Arc::new(
        TimestampMillisecondArray::from_iter_values(v.into_iter().map(|s| s * 1000))
            .with_timezone("UTC"),
    )
}

/// Local clock times (seconds of a naive local epoch) likewise, without a zone.
pub fn local_seconds(v: impl IntoIterator<Item = i64>) -> Column {
    Arc::new(TimestampMillisecondArray::from_iter_values(
        v.into_iter().map(|s| s * 1000),
    ))
}

/// Encodes the columns `fields` as the Parquet file `<dir>/<file>`
/// (relative to the run's folder).
pub fn encode_columns(
    dir: &Path,
    file: &str,
    fields: Vec<(&str, Column)>,
) -> Result<EncodedFile, OutputError> {
    let schema = Arc::new(Schema::new(
        fields
            .iter()
            .map(|(n, a)| Field::new(*n, a.data_type().clone(), false))
            .collect::<Vec<_>>(),
    ));
    let batch = RecordBatch::try_new(schema, fields.into_iter().map(|f| f.1).collect())?;
    Ok(EncodedFile {
        path: dir.join(file),
        rows: batch.num_rows() as u64,
        data: encode_parquet(&batch, writer_properties(Compression::Zstd))?,
    })
}
