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
    let mut acc: BTreeMap<String, ExactSum> = BTreeMap::new();
    let files = table_files(&dir)?;
    let mut rows = 0u64;
    for (path, _) in &files {
        for batch in open_parquet(path)? {
            let batch = batch?;
            rows += batch.num_rows() as u64;
            let schema = batch.schema();
            for (field, col) in schema.fields().iter().zip(batch.columns()) {
                if is_summed(col.data_type()) {
                    add_column(acc.entry(field.name().clone()).or_default(), col.as_ref());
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

/// Whether `totals` sums a column of this type (the numeric ones).
fn is_summed(t: &DataType) -> bool {
    use DataType::*;
    matches!(
        t,
        Int8 | Int16 | Int32 | Int64 | UInt8 | UInt16 | UInt32 | UInt64 | Float32 | Float64
    )
}

/// Adds a numeric column's non-null values to `s`, value by value, so that
/// no partial sum is rounded: the total is then the same however the rows
/// are split into files and batches (sharded or not) and in whatever order.
fn add_column(s: &mut ExactSum, col: &dyn Array) {
    fn each<T: ArrowNumericType>(s: &mut ExactSum, col: &dyn Array, f: impl Fn(T::Native) -> f64) {
        for v in col.as_primitive::<T>().iter().flatten() {
            s.add(f(v));
        }
    }
    match col.data_type() {
        DataType::Int8 => each::<Int8Type>(s, col, f64::from),
        DataType::Int16 => each::<Int16Type>(s, col, f64::from),
        DataType::Int32 => each::<Int32Type>(s, col, f64::from),
        DataType::UInt8 => each::<UInt8Type>(s, col, f64::from),
        DataType::UInt16 => each::<UInt16Type>(s, col, f64::from),
        DataType::UInt32 => each::<UInt32Type>(s, col, f64::from),
        DataType::Float32 => each::<Float32Type>(s, col, f64::from),
        DataType::Float64 => each::<Float64Type>(s, col, |v| v),
        // 64-bit integers: summed exactly in i128, rounded once at the end.
        DataType::Int64 => {
            for v in col.as_primitive::<Int64Type>().iter().flatten() {
                s.int += i128::from(v);
            }
        }
        DataType::UInt64 => {
            for v in col.as_primitive::<UInt64Type>().iter().flatten() {
                s.int += i128::from(v);
            }
        }
        _ => {}
    }
}

/// The exact sum of floats, rounded once (Shewchuk's non-overlapping
/// partials, as Python's `math.fsum`): independent of the order of the
/// terms, which a compensated sum is not. Integers of 64 bits go to an
/// exact `i128`; non-finite terms to a plain sum (NaN or ±∞ wins).
#[derive(Debug, Default, Clone)]
struct ExactSum {
    partials: Vec<f64>,
    int: i128,
    special: f64,
}

impl ExactSum {
    fn add(&mut self, mut x: f64) {
        if !x.is_finite() {
            self.special += x;
            return;
        }
        let mut i = 0;
        for j in 0..self.partials.len() {
            let mut y = self.partials[j];
            if x.abs() < y.abs() {
                std::mem::swap(&mut x, &mut y);
            }
            let hi = x + y;
            let lo = y - (hi - x);
            if lo != 0.0 {
                self.partials[i] = lo;
                i += 1;
            }
            x = hi;
        }
        self.partials.truncate(i);
        self.partials.push(x);
    }

    fn total(mut self) -> f64 {
        if self.int != 0 {
            // Exact up to 2^53; beyond that the one rounding of i128 → f64.
            self.add(self.int as f64);
        }
        if self.special != 0.0 || self.special.is_nan() {
            return self.special;
        }
        // Add the partials from the largest down, stopping at the first
        // inexact step; then correct the round-half-even case.
        let p = &self.partials;
        let Some(mut n) = p.len().checked_sub(1) else {
            return 0.0;
        };
        let mut hi = p[n];
        let mut lo = 0.0;
        while n > 0 {
            let x = hi;
            n -= 1;
            let y = p[n];
            hi = x + y;
            lo = y - (hi - x);
            if lo != 0.0 {
                break;
            }
        }
        if n > 0 && ((lo < 0.0 && p[n - 1] < 0.0) || (lo > 0.0 && p[n - 1] > 0.0)) {
            let y = lo * 2.0;
            let x = hi + y;
            if y == x - hi {
                hi = x;
            }
        }
        hi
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
    fn exact_sum_keeps_small_terms_in_any_order() {
        let sum = |xs: &[f64]| {
            let mut s = ExactSum::default();
            for &x in xs {
                s.add(x);
            }
            s.total()
        };
        // 1e16 + 1 is not representable: a plain sum gives 0 or 1.
        assert_eq!(sum(&[1e16, 1.0, -1e16, 1.0]), 2.0);
        assert_eq!(sum(&[1.0, 1e16, 1.0, -1e16]), 2.0);
        // 0.1 + 0.2 + 0.3, exactly rounded: 0.6 (a plain left-to-right sum
        // gives 0.6000000000000001).
        assert_eq!(sum(&[0.1, 0.2, 0.3]), 0.6);
        // Every rotation of these terms gives the same bits.
        let xs: Vec<f64> = (1..200)
            .map(|i| (i as f64).sqrt() * 1e-3 + 1.0 / i as f64)
            .collect();
        let want = sum(&xs).to_bits();
        for r in 1..xs.len() {
            let mut ys = xs.clone();
            ys.rotate_left(r);
            assert_eq!(sum(&ys).to_bits(), want, "rotation {r}");
        }
        assert!(sum(&[1.0, f64::NAN]).is_nan());
        assert_eq!(sum(&[1.0, f64::INFINITY]), f64::INFINITY);
        assert_eq!(sum(&[]), 0.0);
    }
}
