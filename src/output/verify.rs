//! Checking a shard's part files before `--resume` trusts them: which
//! files each chunk has ([`shard_parts`]) and whether a file is a whole
//! Parquet file ([`check_parquet`]). Reads only file sizes and footers, so
//! it costs little however large the tables are.

use super::{Result, Store, CELLS_TABLE, SUMMARY_TABLE, TIMESERIES_TABLE};
use parquet::file::reader::{FileReader, SerializedFileReader};
use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

/// One part file of a shard.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PartFile {
    /// Path under the sweep root.
    pub path: PathBuf,
    /// Size, bytes.
    pub bytes: u64,
}

/// The part files of shard `k/n` under the three tables of `root`, by
/// chunk (from their names, `part-<k>of<n>-<chunk>.parquet`). Temporaries
/// are not part files.
pub fn shard_parts(root: &Path, k: u32, n: u32) -> Result<BTreeMap<u64, Vec<PartFile>>> {
    shard_parts_in(root, &[CELLS_TABLE, SUMMARY_TABLE, TIMESERIES_TABLE], k, n)
}

/// [`shard_parts`] under the given table folders of `root` (each searched
/// recursively), for outputs with other tables (`evsweep charging`).
pub fn shard_parts_in(
    root: &Path,
    tables: &[&str],
    k: u32,
    n: u32,
) -> Result<BTreeMap<u64, Vec<PartFile>>> {
    shard_parts_of(&Store::Local(root.to_path_buf()), tables, k, n)
}

/// [`shard_parts_in`] of any [`Store`] (one listing per table on S3).
pub fn shard_parts_of(
    store: &Store,
    tables: &[&str],
    k: u32,
    n: u32,
) -> Result<BTreeMap<u64, Vec<PartFile>>> {
    let prefix = format!("part-{k}of{n}-");
    let mut out: BTreeMap<u64, Vec<PartFile>> = BTreeMap::new();
    for &table in tables {
        for (path, bytes) in store.list(table)? {
            let chunk = path
                .file_name()
                .and_then(|n| n.to_str())
                .and_then(|n| n.strip_prefix(&prefix))
                .and_then(|n| n.strip_suffix(".parquet"))
                .and_then(|c| c.parse::<u64>().ok());
            if let Some(c) = chunk {
                out.entry(c).or_default().push(PartFile { path, bytes });
            }
        }
    }
    for files in out.values_mut() {
        files.sort_by(|a, b| a.path.cmp(&b.path));
    }
    Ok(out)
}

/// Whether `path` is a whole Parquet file: its footer parses (a truncated
/// file, or one whose tail is overwritten, fails). `Err` says what is wrong.
pub fn check_parquet(path: &Path) -> std::result::Result<(), String> {
    let file = File::open(path).map_err(|e| e.to_string())?;
    let reader = SerializedFileReader::new(file).map_err(|e| e.to_string())?;
    let rows = reader.metadata().file_metadata().num_rows();
    if rows < 0 {
        return Err(format!("negative row count {rows} in the footer"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{cells_batch, write_cells, Compression};
    use crate::sweep::CellId;

    #[test]
    fn parts_by_chunk_and_truncation_found() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path();
        let b = cells_batch(&[], &[(CellId(1), 0, vec![])]).unwrap();
        for (k, n, c) in [(0, 2, 0), (0, 2, 3), (1, 2, 0)] {
            let name = crate::output::part_file_name(k, n, c);
            write_cells(root, &b, &name, Compression::Zstd).unwrap();
        }
        let parts = shard_parts(root, 0, 2).unwrap();
        assert_eq!(parts.keys().copied().collect::<Vec<_>>(), vec![0, 3]);
        let f = &parts[&3][0];
        assert_eq!(f.path, Path::new("cells/part-0of2-000003.parquet"));
        let full = root.join(&f.path);
        assert_eq!(f.bytes, std::fs::metadata(&full).unwrap().len());
        assert_eq!(check_parquet(&full), Ok(()));
        // Cut off the last byte: the footer no longer parses.
        let data = std::fs::read(&full).unwrap();
        std::fs::write(&full, &data[..data.len() - 1]).unwrap();
        assert!(check_parquet(&full).is_err());
        assert!(check_parquet(&root.join("missing.parquet")).is_err());
    }
}
