//! Readers of a sweep folder given as a URL (`evsweep sensitivity DIR`,
//! `evsweep fleet --from DIR`): a local folder is read where it is; an S3
//! prefix is copied into a temporary local folder first (the readers and
//! Polars read files, [`LocalCopy`]), and what the reader writes back
//! beside the data (`sensitivity/`, `fleet/`) is uploaded to the prefix
//! afterwards.

use super::sweep::{open_out, parse_out};
use super::CliError;
use crate::output::{LocalCopy, Location, OutputError};
use std::path::{Path, PathBuf};

/// A sweep folder, readable as a local directory.
#[derive(Debug)]
pub struct ReadDir {
    /// The local folder to read (the folder itself, or the copy).
    pub path: PathBuf,
    /// The copy of an S3 prefix.
    copy: Option<LocalCopy>,
}

fn runtime(e: OutputError) -> CliError {
    CliError::runtime(super::chain(&e))
}

impl ReadDir {
    /// Opens `dir` (a path, `file://` or `s3://` URL): an S3 prefix is
    /// copied, but for its top-level folders `skip` (e.g. `timeseries`,
    /// which a reader of summaries never opens). Bad URLs are bad input,
    /// and so is an empty prefix.
    pub fn open(dir: &Path, skip: &[&str]) -> Result<ReadDir, CliError> {
        let text = dir.to_string_lossy();
        let loc = parse_out(&text).map_err(CliError::input)?;
        if let Location::Local(path) = loc {
            return Ok(ReadDir { path, copy: None });
        }
        let copy = LocalCopy::of(&open_out(&loc)?, skip).map_err(runtime)?;
        let empty = std::fs::read_dir(&copy.path).map_or(true, |mut d| d.next().is_none());
        if empty {
            return Err(CliError::input(format!(
                "{text}: no objects under this prefix"
            )));
        }
        Ok(ReadDir {
            path: copy.path.clone(),
            copy: Some(copy),
        })
    }

    /// Whether the folder is a copy of an object-store prefix.
    pub fn is_remote(&self) -> bool {
        self.copy.is_some()
    }

    /// Uploads every file under `<path>/<sub>` to the same keys under the
    /// prefix ([`LocalCopy::upload`]); nothing for a local folder. Returns
    /// the number of files.
    pub fn upload(&self, sub: &str) -> Result<u64, CliError> {
        match &self.copy {
            Some(c) => c.upload(sub).map_err(runtime),
            None => Ok(0),
        }
    }
}
