//! Full-precision dumps for comparing two builds byte for byte.
//!
//! - `cargo run --release --example dump -- trips`: the 360 trips of
//!   `prof compare` (the 36 cells of `sweeps/paper-2021.toml` × both
//!   variants × every heating strategy), one line each: the trip's label
//!   and its whole summary as JSON (shortest round-trip floats, so equal
//!   text means equal bits).
//! - `cargo run --release --example dump -- parquet DIR`: every value of
//!   every Parquet file under `DIR`, one line per row and column
//!   (`file-relative-dir cell_id column value`), sorted, so that the dumps
//!   of two runs can be diffed; a column the other build lacks shows as
//!   lines of its own.

use arrow_array::cast::AsArray;
use arrow_array::types::{Float32Type, Float64Type, Int32Type, Int64Type, UInt32Type, UInt64Type};
use arrow_array::{Array, ArrayRef};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::path::{Path, PathBuf};

#[path = "common/trip_set.rs"]
mod trip_set;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("trips") => trips(),
        Some("parquet") => parquet(Path::new(args.get(1).expect("DIR"))),
        _ => panic!("usage: dump trips | dump parquet DIR"),
    }
}

fn trips() {
    trip_set::for_each_trip(|label, s| {
        println!(
            "{label}\t{}",
            serde_json::to_string(s).expect("summary serializes")
        );
    });
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("directory reads")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|e| e == "parquet") {
            out.push(p);
        }
    }
}

fn value(a: &ArrayRef, i: usize) -> String {
    if a.is_null(i) {
        return "null".into();
    }
    match a.data_type() {
        DataType::Float64 => format!("{:?}", a.as_primitive::<Float64Type>().value(i)),
        DataType::Float32 => format!("{:?}", a.as_primitive::<Float32Type>().value(i)),
        DataType::Int64 => a.as_primitive::<Int64Type>().value(i).to_string(),
        DataType::Int32 => a.as_primitive::<Int32Type>().value(i).to_string(),
        DataType::UInt64 => a.as_primitive::<UInt64Type>().value(i).to_string(),
        DataType::UInt32 => a.as_primitive::<UInt32Type>().value(i).to_string(),
        DataType::Boolean => a.as_boolean().value(i).to_string(),
        DataType::Utf8 => a.as_string::<i32>().value(i).to_string(),
        DataType::Dictionary(_, _) => {
            let d = a.as_any_dictionary();
            let k = d.normalized_keys()[i];
            value(d.values(), k)
        }
        other => format!("<{other}>"),
    }
}

fn parquet(dir: &Path) {
    let mut paths = Vec::new();
    files(dir, &mut paths);
    let mut lines = Vec::new();
    for p in paths {
        let rel = p
            .parent()
            .and_then(|d| d.strip_prefix(dir).ok())
            .map(|d| d.display().to_string())
            .unwrap_or_default();
        let f = std::fs::File::open(&p).expect("file opens");
        let reader = ParquetRecordBatchReaderBuilder::try_new(f)
            .expect("parquet")
            .build()
            .expect("reader");
        for batch in reader {
            let batch = batch.expect("batch");
            let schema = batch.schema();
            let id_col = schema.index_of("cell_id").ok();
            let ts = schema.index_of("time_s").ok();
            for i in 0..batch.num_rows() {
                let id = id_col.map_or(String::new(), |c| value(batch.column(c), i));
                let t = ts.map_or(String::new(), |c| value(batch.column(c), i));
                for (c, f) in schema.fields().iter().enumerate() {
                    lines.push(format!(
                        "{rel} {id} {t} {} {}",
                        f.name(),
                        value(batch.column(c), i)
                    ));
                }
            }
        }
    }
    lines.sort();
    for l in lines {
        println!("{l}");
    }
}
