//! Row counts and column sums of a written table, read back with the
//! arrow-rs Parquet reader one batch at a time (memory stays flat however
//! large the table). `evsweep totals` prints them so that other readers
//! (DuckDB, Polars) can be checked against the Rust side.

use super::write::{open_parquet, table_files};
use super::{OutputError, Result};
use arrow_array::cast::AsArray;
use arrow_array::types::{
    Float32Type, Float64Type, Int16Type, Int32Type, Int64Type, Int8Type, UInt16Type, UInt32Type,
    UInt64Type, UInt8Type,
};
use arrow_array::{Array, ArrowNumericType};
use arrow_schema::DataType;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// What [`table_totals`] found in a table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableTotals {
    /// Table directory name (`summary`, `timeseries`, `cells`).
    pub table: String,
    /// Parquet files read.
    pub files: usize,
    /// Rows over all files.
    pub rows: u64,
    /// Per numeric stored column (integer or float; partition columns,
    /// which live in directory names, are strings and left out): the sum of
    /// its non-null values, accumulated with Neumaier compensation so the
    /// result does not depend on the file order beyond the last bits.
    pub sums: BTreeMap<String, f64>,
}

/// Counts rows and sums every numeric column of `<root>/<table>`. A missing
/// table is an error naming its path.
pub fn table_totals(root: &Path, table: &str) -> Result<TableTotals> {
    let dir = root.join(table);
    if !dir.is_dir() {
        return Err(OutputError::Table {
            path: dir,
            message: "no such table (expected a directory of Parquet files)".into(),
        });
    }
    let mut acc: BTreeMap<String, Neumaier> = BTreeMap::new();
    let files = table_files(&dir)?;
    let mut rows = 0u64;
    for (path, _) in &files {
        for batch in open_parquet(path)? {
            let batch = batch?;
            rows += batch.num_rows() as u64;
            let schema = batch.schema();
            for (field, col) in schema.fields().iter().zip(batch.columns()) {
                if let Some(s) = column_sum(col.as_ref()) {
                    acc.entry(field.name().clone()).or_default().add(s);
                }
            }
        }
    }
    Ok(TableTotals {
        table: table.to_string(),
        files: files.len(),
        rows,
        sums: acc.into_iter().map(|(k, v)| (k, v.total())).collect(),
    })
}

/// Sum of a numeric column's non-null values; `None` for other types.
fn column_sum(col: &dyn Array) -> Option<f64> {
    fn sum<T: ArrowNumericType>(col: &dyn Array) -> f64
    where
        T::Native: Into<f64>,
    {
        let mut s = Neumaier::default();
        for v in col.as_primitive::<T>().iter().flatten() {
            s.add(v.into());
        }
        s.total()
    }
    Some(match col.data_type() {
        DataType::Int8 => sum::<Int8Type>(col),
        DataType::Int16 => sum::<Int16Type>(col),
        DataType::Int32 => sum::<Int32Type>(col),
        DataType::UInt8 => sum::<UInt8Type>(col),
        DataType::UInt16 => sum::<UInt16Type>(col),
        DataType::UInt32 => sum::<UInt32Type>(col),
        DataType::Float32 => sum::<Float32Type>(col),
        DataType::Float64 => sum::<Float64Type>(col),
        // 64-bit integers do not convert to f64 losslessly; sums of
        // counts this large are exact enough as f64.
        DataType::Int64 => col
            .as_primitive::<Int64Type>()
            .iter()
            .flatten()
            .map(|v| v as f64)
            .sum(),
        DataType::UInt64 => col
            .as_primitive::<UInt64Type>()
            .iter()
            .flatten()
            .map(|v| v as f64)
            .sum(),
        _ => return None,
    })
}

/// Neumaier's compensated sum.
#[derive(Debug, Default, Clone, Copy)]
struct Neumaier {
    sum: f64,
    c: f64,
}

impl Neumaier {
    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.c += (self.sum - t) + x;
        } else {
            self.c += (x - t) + self.sum;
        }
        self.sum = t;
    }
    fn total(self) -> f64 {
        self.sum + self.c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::{Float32Array, Int32Array, RecordBatch, StringArray};
    use arrow_schema::{Field, Schema};
    use std::sync::Arc;

    #[test]
    fn sums_numeric_columns_over_partitions() {
        let dir = tempfile::tempdir().unwrap();
        let schema = Arc::new(Schema::new(vec![
            Field::new("n", DataType::Int32, false),
            Field::new("x_kwh", DataType::Float32, true),
            Field::new("name", DataType::Utf8, false),
        ]));
        for (part, ns, xs) in [
            ("season=summer", vec![1, 2], vec![Some(0.5f32), None]),
            ("season=winter", vec![3], vec![Some(2.25)]),
        ] {
            let names: Vec<&str> = ns.iter().map(|_| "a").collect();
            let batch = RecordBatch::try_new(
                schema.clone(),
                vec![
                    Arc::new(Int32Array::from(ns)),
                    Arc::new(Float32Array::from(xs)),
                    Arc::new(StringArray::from(names)),
                ],
            )
            .unwrap();
            crate::output::write_parquet_atomic(
                &dir.path().join("summary").join(part),
                "part-0.parquet",
                &batch,
                crate::output::writer_properties(crate::output::Compression::Zstd),
            )
            .unwrap();
        }
        let t = table_totals(dir.path(), "summary").unwrap();
        assert_eq!(t.files, 2);
        assert_eq!(t.rows, 3);
        assert_eq!(t.sums.len(), 2, "strings are not summed: {:?}", t.sums);
        assert_eq!(t.sums["n"], 6.0);
        assert_eq!(t.sums["x_kwh"], 2.75);
        let missing = table_totals(dir.path(), "timeseries").unwrap_err();
        assert!(missing.to_string().contains("timeseries"), "{missing}");
    }

    #[test]
    fn compensated_sum_keeps_small_terms() {
        let mut s = Neumaier::default();
        for x in [1e16, 1.0, -1e16, 1.0] {
            s.add(x);
        }
        assert_eq!(s.total(), 2.0);
    }
}
