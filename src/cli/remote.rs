//! Readers of a sweep folder given as a URL (`evsweep sensitivity DIR`,
//! `evsweep fleet --from DIR`): a local folder is read where it is; an S3
//! prefix is copied into a temporary local folder first (the readers and
//! Polars read files), and what the reader writes back beside the data
//! (`sensitivity/`, `fleet/`) is uploaded to the prefix afterwards.

use super::sweep::{open_out, parse_out};
use super::CliError;
use crate::output::{Location, Store};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A sweep folder, readable as a local directory.
#[derive(Debug)]
pub struct ReadDir {
    /// The local folder to read (the folder itself, or the copy).
    pub path: PathBuf,
    /// The S3 prefix it was copied from.
    store: Option<Store>,
    /// The temporary folder holding the copy (removed on drop).
    temp: Option<PathBuf>,
}

impl ReadDir {
    /// Opens `dir` (a path, `file://` or `s3://` URL): an S3 prefix is
    /// copied, but for its top-level folders `skip` (e.g. `timeseries`,
    /// which a reader of summaries never opens). Bad URLs are bad input.
    pub fn open(dir: &Path, skip: &[&str]) -> Result<ReadDir, CliError> {
        let text = dir.to_string_lossy();
        let loc = parse_out(&text).map_err(CliError::input)?;
        let Location::S3 { .. } = loc else {
            let Location::Local(path) = loc else {
                unreachable!("checked above")
            };
            return Ok(ReadDir {
                path,
                store: None,
                temp: None,
            });
        };
        let store = open_out(&loc)?;
        static COPIES: AtomicU64 = AtomicU64::new(0);
        let copy = COPIES.fetch_add(1, Ordering::Relaxed);
        let temp = std::env::temp_dir().join(format!("evsweep-read-{}-{copy}", std::process::id()));
        let name = text
            .trim_end_matches('/')
            .rsplit('/')
            .next()
            .unwrap_or("sweep");
        let path = temp.join(name);
        let copied = store
            .mirror_to(&path, skip)
            .map_err(|e| CliError::runtime(super::chain(&e)));
        let me = ReadDir {
            path,
            store: Some(store),
            temp: Some(temp),
        };
        if copied? == 0 {
            return Err(CliError::input(format!(
                "{text}: no objects under this prefix"
            )));
        }
        Ok(me)
    }

    /// Whether the folder is a copy of an object-store prefix.
    pub fn is_remote(&self) -> bool {
        self.store.is_some()
    }

    /// Uploads every file under `<path>/<sub>` to the same keys under the
    /// prefix (replacing each by compare-and-swap); nothing for a local
    /// folder. Returns the number of files.
    pub fn upload(&self, sub: &str) -> Result<u64, CliError> {
        let Some(store) = &self.store else {
            return Ok(0);
        };
        let fail = |e: crate::output::OutputError| CliError::runtime(super::chain(&e));
        let local = Store::Local(self.path.clone());
        let mut n = 0;
        for (rel, _) in local.list(sub).map_err(fail)? {
            let key = rel.to_string_lossy().replace('\\', "/");
            let bytes = std::fs::read(self.path.join(&rel))
                .map_err(|e| CliError::runtime(format!("{}: {e}", rel.display())))?;
            store.write_manifest(&key, &bytes).map_err(fail)?;
            n += 1;
        }
        Ok(n)
    }
}

impl Drop for ReadDir {
    fn drop(&mut self) {
        if let Some(t) = &self.temp {
            // Best effort: a leftover copy in the temporary folder harms nothing.
            let _ = std::fs::remove_dir_all(t);
        }
    }
}
