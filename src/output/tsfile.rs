//! The time-series table written through Parquet's column writers (pure, no
//! IO).
//!
//! The same file as [`super::timeseries_batch`] encoded by the Arrow writer
//! would be — the same schema (with the Arrow schema in the metadata, so
//! Arrow readers get the dictionary and unsigned types back), values,
//! encodings, statistics and row groups of [`ROW_GROUP_ROWS`] — but written
//! from the recorded columns directly: no batch to copy every cell into,
//! and, for the numeric columns (plain column writers), none of the
//! per-value index the Arrow writer builds and gathers through for columns
//! without nulls: on the `f32` columns about 30 % less encoding time
//! (BENCHMARKS.md). The string columns, one value per cell, go through the
//! Arrow column writers, whose dictionary cache hashes each cell's value
//! once (the plain writer would hash every row). Page boundaries may fall
//! elsewhere, so the bytes differ from the Arrow writer's.

use super::batch::{timeseries_schema, StepColumns, STEP_COLUMNS};
use super::columns::{check_width, kind_mismatch, AxisColumns, ColumnKind};
use super::props::ROW_GROUP_ROWS;
use super::{OutputError, Result};
use crate::sweep::cell::{CellId, ParamValue};
use arrow_array::types::Int32Type as ArrowInt32;
use arrow_array::{ArrayRef, DictionaryArray, Int32Array, StringArray};
use arrow_schema::Field;
use parquet::arrow::arrow_writer::{compute_leaves, ArrowColumnWriter, ArrowRowGroupWriterFactory};
use parquet::arrow::{add_encoded_arrow_schema_to_metadata, ArrowSchemaConverter};
use parquet::data_type::{
    BoolType, DataType as ParquetType, DoubleType, FloatType, Int32Type, Int64Type,
};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::{
    SerializedColumnWriter, SerializedFileWriter, SerializedRowGroupWriter,
};
use std::ops::Range;
use std::sync::Arc;

/// One cell's value of a stored axis column, as Parquet stores it.
#[derive(Clone)]
enum Scalar {
    Str(Arc<str>),
    Int(i64),
    Float(f64),
    Bool(bool),
}

/// `v` as a value of a `kind` column (integers widen to floats, as in
/// [`super::columns::ColumnBuilder::push_n`]); `column` and `row` name it
/// in the error.
fn scalar(kind: ColumnKind, v: &ParamValue, column: &str, row: usize) -> Result<Scalar> {
    Ok(match (kind, v) {
        (ColumnKind::Str, ParamValue::Str(s)) => Scalar::Str(Arc::clone(s)),
        (ColumnKind::Int, ParamValue::Int(i)) => Scalar::Int(*i),
        (ColumnKind::Float, ParamValue::Int(i)) => Scalar::Float(*i as f64),
        (ColumnKind::Float, ParamValue::Float(x)) => Scalar::Float(*x),
        (ColumnKind::Bool, ParamValue::Bool(b)) => Scalar::Bool(*b),
        (kind, v) => return Err(kind_mismatch(kind, v, column, row)),
    })
}

/// Writing past the schema's last column: a bug, reported as an error.
fn too_many_columns() -> OutputError {
    OutputError::Table {
        path: std::path::PathBuf::from(super::TIMESERIES_TABLE),
        message: "more columns written than the schema has".to_string(),
    }
}

/// The next column of row group `rg` (the schema has one for every column
/// written, so running out is a bug, reported as an error).
fn next_column<'a>(
    rg: &'a mut SerializedRowGroupWriter<'_, Vec<u8>>,
) -> Result<SerializedColumnWriter<'a>> {
    rg.next_column()?.ok_or_else(too_many_columns)
}

/// Writes a `Dictionary(Int32, Utf8)` column of one value per cell (`text`
/// of its index) over `parts` with the Arrow column writer `aw` (this
/// column's) into `rg`.
fn write_strings<'t>(
    aw: Option<ArrowColumnWriter>,
    field: &Field,
    parts: &[(usize, Range<usize>)],
    text: impl Fn(usize) -> &'t str,
    rg: &mut SerializedRowGroupWriter<'_, Vec<u8>>,
) -> Result<()> {
    let mut aw = aw.ok_or_else(too_many_columns)?;
    for (ci, r) in parts {
        let keys = Int32Array::from(vec![0; r.len()]);
        let values: ArrayRef = Arc::new(StringArray::from(vec![text(*ci)]));
        let array: ArrayRef = Arc::new(DictionaryArray::<ArrowInt32>::try_new(keys, values)?);
        for leaf in compute_leaves(field, &array)? {
            aw.write(&leaf)?;
        }
    }
    aw.close()?.append_to_row_group(rg)?;
    Ok(())
}

/// Writes `values` to the column writer `col` as Parquet type `T`.
fn write<T: ParquetType>(col: &mut SerializedColumnWriter<'_>, values: &[T::T]) -> Result<()> {
    col.typed::<T>().write_batch(values, None, None)?;
    Ok(())
}

/// The time series of `cells` (every recorded step; see
/// [`super::timeseries_schema`] for the columns) as one Parquet file under
/// `props` (which gain the encoded Arrow schema). Column kinds are `kinds`,
/// one per axis of `axes`. Returns the file and its rows.
pub(crate) fn encode_timeseries(
    axes: &AxisColumns,
    kinds: &[ColumnKind],
    cells: &[(CellId, &[ParamValue], &StepColumns)],
    mut props: WriterProperties,
) -> Result<(Vec<u8>, usize)> {
    let stored = axes.stored();
    // Everything checked before anything is written.
    let mut ids = Vec::with_capacity(cells.len());
    // Per stored axis, each cell's value.
    let mut scalars: Vec<Vec<Scalar>> = vec![Vec::with_capacity(cells.len()); stored.len()];
    for (ci, (id, params, steps)) in cells.iter().enumerate() {
        check_width(ci, axes.names.len(), params.len())?;
        if steps.steps_seen() > u32::MAX as u64 + 1 {
            return Err(OutputError::Overflow {
                what: "steps of one trip",
                value: steps.steps_seen(),
            });
        }
        ids.push(id.to_string());
        for (values, &i) in scalars.iter_mut().zip(&stored) {
            values.push(scalar(kinds[i], &params[i], &axes.names[i], ci)?);
        }
    }
    let schema = timeseries_schema(axes, kinds);
    add_encoded_arrow_schema_to_metadata(&schema, &mut props);
    let descr = ArrowSchemaConverter::new()
        .with_coerce_types(props.coerce_types())
        .convert(&schema)?;
    let mut w = SerializedFileWriter::new(Vec::new(), descr.root_schema_ptr(), Arc::new(props))?;
    // The string columns (one value per cell) go through the Arrow column
    // writers, whose dictionary cache hashes each cell's value once, not
    // once a row.
    let factory = ArrowRowGroupWriterFactory::try_new(&w, Arc::clone(&schema))?;
    let fields = schema.fields();

    // Each cell's rows in the file, and the row groups.
    let mut starts = Vec::with_capacity(cells.len() + 1);
    let mut rows = 0;
    for c in cells {
        starts.push(rows);
        rows += c.2.len();
    }
    starts.push(rows);
    let mut group = 0;
    while group < rows {
        let end = (group + ROW_GROUP_ROWS).min(rows);
        // The part of each cell within [group, end).
        let parts: Vec<(usize, Range<usize>)> = (0..cells.len())
            .filter_map(|ci| {
                let (a, b) = (starts[ci].max(group), starts[ci + 1].min(end));
                (a < b).then(|| (ci, a - starts[ci]..b - starts[ci]))
            })
            .collect();
        let mut arrow_writers = factory
            .create_column_writers(w.flushed_row_groups().len())?
            .into_iter();
        let mut rg = w.next_row_group()?;
        // cell_id, then the stored axes: one value per cell, repeated.
        let aw = arrow_writers.next();
        write_strings(aw, &fields[0], &parts, |ci| &ids[ci], &mut rg)?;
        for (a, values) in scalars.iter().enumerate() {
            let aw = arrow_writers.next();
            if let Some(Scalar::Str(_)) = values.first() {
                let text = |ci: usize| match &values[ci] {
                    Scalar::Str(t) => &**t,
                    _ => "",
                };
                write_strings(aw, &fields[1 + a], &parts, text, &mut rg)?;
                continue;
            }
            let mut col = next_column(&mut rg)?;
            for (ci, r) in &parts {
                let n = r.len();
                match &values[*ci] {
                    Scalar::Str(_) => unreachable!("a string column is written above"),
                    Scalar::Int(i) => write::<Int64Type>(&mut col, &vec![*i; n])?,
                    Scalar::Float(x) => write::<DoubleType>(&mut col, &vec![*x; n])?,
                    Scalar::Bool(b) => write::<BoolType>(&mut col, &vec![*b; n])?,
                }
            }
            col.close()?;
        }
        // step (UInt32, stored as INT32 bits), time_s, the step columns.
        let mut col = next_column(&mut rg)?;
        for (ci, r) in &parts {
            let s: Vec<i32> = cells[*ci].2.step()[r.clone()]
                .iter()
                .map(|&k| k as i32)
                .collect();
            write::<Int32Type>(&mut col, &s)?;
        }
        col.close()?;
        let mut col = next_column(&mut rg)?;
        for (ci, r) in &parts {
            write::<DoubleType>(&mut col, &cells[*ci].2.time_s()[r.clone()])?;
        }
        col.close()?;
        for c in 0..STEP_COLUMNS.len() {
            let mut col = next_column(&mut rg)?;
            for (ci, r) in &parts {
                write::<FloatType>(&mut col, &cells[*ci].2.column(c)[r.clone()])?;
            }
            col.close()?;
        }
        rg.close()?;
        group = end;
    }
    Ok((w.into_inner()?, rows))
}
