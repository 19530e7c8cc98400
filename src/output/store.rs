//! Where an output lives: a local directory (plain path or `file://`), or
//! an S3 prefix (`s3://bucket/prefix`, with the cargo feature `s3`).
//!
//! [`Store`] is the one handle the sweep engine writes and reads a sweep
//! directory through. Each operation keeps the guarantees of its backend's
//! commit protocol (README, "Crash consistency and faults" and "Object
//! stores"):
//!
//! | operation | local directory | S3 |
//! |---|---|---|
//! | [`Store::put_files`] | atomic writer: temporary, fsync, rename | one conditional `PUT` per file (`If-None-Match: *`) |
//! | [`Store::write_manifest`] | atomic writer | compare-and-swap: `If-Match` on the ETag last read or written |
//! | [`Store::read`] | read the file | `GET`, remembering the ETag |
//! | [`Store::list`] | walk the directory | `LIST` the prefix |
//!
//! A part file already present under its key is accepted when its bytes
//! are those being written (a retried request whose answer was lost, or a
//! chunk rerun after a crash: part files are deterministic) and refused
//! otherwise ([`OutputError::Conflict`]).

use super::atomic::{write_atomic, write_files_with, Stale};
use super::{io_err, OutputError, Result};
use std::path::{Path, PathBuf};

/// A parsed `--out` (or reader) location.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// A directory on a local (or mounted) file system.
    Local(PathBuf),
    /// An S3 bucket and a key prefix (no leading or trailing `/`; may be empty).
    S3 {
        /// The bucket.
        bucket: String,
        /// Key prefix under which the output goes.
        prefix: String,
    },
}

/// How to build evsweep with S3 support, for the error without it.
pub const S3_BUILD_HINT: &str = "this evsweep was built without S3 support; build it with the `s3` feature: cargo install --path . --features s3 (or cargo run --release --features s3 -- …)";

impl Location {
    /// Parses `s3://bucket/prefix`, `file:///abs/path` or a plain path.
    /// Any other `scheme://` is refused, naming the schemes allowed.
    pub fn parse(s: &str) -> std::result::Result<Location, String> {
        if let Some(rest) = s.strip_prefix("s3://") {
            let (bucket, prefix) = rest.split_once('/').unwrap_or((rest, ""));
            if bucket.is_empty() {
                return Err(format!("`{s}`: no bucket; expected s3://BUCKET/PREFIX"));
            }
            let prefix = prefix.trim_matches('/');
            if prefix.split('/').any(|p| p == "." || p == "..") {
                return Err(format!(
                    "`{s}`: `.` and `..` are not allowed in an S3 prefix"
                ));
            }
            return Ok(Location::S3 {
                bucket: bucket.to_string(),
                prefix: prefix.to_string(),
            });
        }
        if let Some(path) = s.strip_prefix("file://") {
            if !path.starts_with('/') {
                return Err(format!(
                    "`{s}`: a file:// URL takes an absolute path (file:///abs/path); or give a plain path"
                ));
            }
            return Ok(Location::Local(PathBuf::from(path)));
        }
        if let Some((scheme, _)) = s.split_once("://") {
            if !scheme.is_empty() && scheme.bytes().all(|b| b.is_ascii_alphanumeric()) {
                return Err(format!(
                    "`{s}`: unsupported scheme `{scheme}://`; allowed: a path, file:///path, s3://bucket/prefix"
                ));
            }
        }
        Ok(Location::Local(PathBuf::from(s)))
    }

    /// Whether this is an S3 location.
    pub fn is_s3(&self) -> bool {
        matches!(self, Location::S3 { .. })
    }

    /// The location of `name` under this one.
    pub fn join(&self, name: &str) -> Location {
        match self {
            Location::Local(p) => Location::Local(p.join(name)),
            Location::S3 { bucket, prefix } => Location::S3 {
                bucket: bucket.clone(),
                prefix: join_key(prefix, name),
            },
        }
    }
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Location::Local(p) => write!(f, "{}", p.display()),
            Location::S3 { bucket, prefix } if prefix.is_empty() => write!(f, "s3://{bucket}"),
            Location::S3 { bucket, prefix } => write!(f, "s3://{bucket}/{prefix}"),
        }
    }
}

/// `a/b` from a key prefix and a relative key (either may be empty).
pub(crate) fn join_key(prefix: &str, rel: &str) -> String {
    match (prefix.is_empty(), rel.is_empty()) {
        (true, _) => rel.to_string(),
        (_, true) => prefix.to_string(),
        _ => format!("{prefix}/{rel}"),
    }
}

/// A relative path as an object key part (`/`-separated).
#[cfg(any(feature = "s3", test))]
pub(crate) fn key_of(rel: &Path) -> String {
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// A sweep directory (or any output root) to write and read through.
#[derive(Debug, Clone)]
pub enum Store {
    /// A local directory.
    Local(PathBuf),
    /// An S3 prefix.
    #[cfg(feature = "s3")]
    S3(super::s3::S3Store),
}

impl Store {
    /// Opens `loc`: a local directory as it is (nothing is created yet);
    /// an S3 prefix with credentials, region and endpoint from the AWS
    /// environment. Without the `s3` feature an S3 location is refused
    /// with [`S3_BUILD_HINT`].
    pub fn open(loc: &Location) -> Result<Store> {
        match loc {
            Location::Local(p) => Ok(Store::Local(p.clone())),
            #[cfg(feature = "s3")]
            Location::S3 { bucket, prefix } => {
                Ok(Store::S3(super::s3::S3Store::from_env(bucket, prefix)?))
            }
            #[cfg(not(feature = "s3"))]
            Location::S3 { .. } => Err(OutputError::Store {
                location: loc.to_string(),
                message: S3_BUILD_HINT.to_string(),
            }),
        }
    }

    /// [`Store::open`] of a path that may hold a URL (`s3://…`, `file://…`),
    /// for options kept as paths.
    pub fn open_path(p: &Path) -> Result<Store> {
        let text = p.to_string_lossy();
        match text.contains("://") {
            false => Ok(Store::Local(p.to_path_buf())),
            true => Store::open(
                &Location::parse(&text).map_err(|message| OutputError::Store {
                    location: text.to_string(),
                    message,
                })?,
            ),
        }
    }

    /// The local folder to read and write this store's files in: the
    /// directory itself, or for an object store a [`LocalCopy`] (but the
    /// top-level folders `skip`), made into `copy` on the first call.
    pub fn local_root(&self, copy: &mut Option<LocalCopy>, skip: &[&str]) -> Result<PathBuf> {
        if let Some(dir) = self.as_local() {
            return Ok(dir.to_path_buf());
        }
        if copy.is_none() {
            *copy = Some(LocalCopy::of(self, skip)?);
        }
        Ok(copy.as_ref().map(|c| c.path.clone()).unwrap_or_default())
    }

    /// Removes the files `names` and every file under the folders `names`
    /// (missing ones are no error).
    pub fn remove_all(&self, names: &[&str]) -> Result<()> {
        for name in names {
            self.delete(Path::new(name))?;
            for (rel, _) in self.list(name)? {
                self.delete(&rel)?;
            }
        }
        Ok(())
    }

    /// The store of `name` under this one (same connection).
    pub fn join(&self, name: &str) -> Store {
        match self {
            Store::Local(p) => Store::Local(p.join(name)),
            #[cfg(feature = "s3")]
            Store::S3(s) => Store::S3(s.join(name)),
        }
    }

    /// The directory, for a local store.
    pub fn as_local(&self) -> Option<&Path> {
        match self {
            Store::Local(p) => Some(p),
            #[cfg(feature = "s3")]
            Store::S3(_) => None,
        }
    }

    /// The root as a path for messages: the directory, or `s3://bucket/prefix`.
    pub fn display_path(&self) -> PathBuf {
        match self {
            Store::Local(p) => p.clone(),
            #[cfg(feature = "s3")]
            Store::S3(s) => PathBuf::from(s.url()),
        }
    }

    /// `rel` under the root, for messages.
    pub fn path_of(&self, rel: impl AsRef<Path>) -> PathBuf {
        self.display_path().join(rel)
    }

    /// The bytes of `rel`; `None` if there is none.
    pub fn read(&self, rel: &str) -> Result<Option<Vec<u8>>> {
        match self {
            Store::Local(root) => {
                let path = root.join(rel);
                match std::fs::read(&path) {
                    Ok(b) => Ok(Some(b)),
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
                    Err(source) => Err(OutputError::Io { path, source }),
                }
            }
            #[cfg(feature = "s3")]
            Store::S3(s) => s.read(rel),
        }
    }

    /// Writes a manifest (or any small file that is replaced as a whole)
    /// under `rel`: atomically on a file system; by compare-and-swap on S3,
    /// so that a writer that did not read the current version fails
    /// ([`OutputError::Conflict`]) instead of overwriting it.
    pub fn write_manifest(&self, rel: &str, bytes: &[u8]) -> Result<()> {
        match self {
            Store::Local(root) => write_atomic(root, rel, bytes).map(|_| ()),
            #[cfg(feature = "s3")]
            Store::S3(s) => s.write_swap(rel, bytes),
        }
    }

    /// Writes the part files `files` (`(path under the root, bytes)`),
    /// each complete under its final name or not at all; returns their
    /// sizes. Locally stale temporaries are left to the shard's start
    /// ([`Stale::Keep`]).
    pub fn put_files(&self, files: &[(PathBuf, &[u8])]) -> Result<Vec<u64>> {
        match self {
            Store::Local(root) => write_files_with(root, files, Stale::Keep),
            #[cfg(feature = "s3")]
            Store::S3(s) => s.put_new(files),
        }
    }

    /// Every file under `dir` (relative to the root; `""` for all), with
    /// its size, paths relative to the root, sorted; temporaries and other
    /// dot files are skipped. A missing `dir` has none.
    pub fn list(&self, dir: &str) -> Result<Vec<(PathBuf, u64)>> {
        match self {
            Store::Local(root) => list_local(root, dir),
            #[cfg(feature = "s3")]
            Store::S3(s) => s.list(dir),
        }
    }

    /// The names of the files directly in the root (not in subfolders).
    pub fn top_names(&self) -> Result<Vec<String>> {
        match self {
            Store::Local(root) => {
                let entries = match std::fs::read_dir(root) {
                    Ok(e) => e,
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
                    Err(e) => return Err(io_err(root)(e)),
                };
                let mut names: Vec<String> = entries
                    .flatten()
                    .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
                    .filter_map(|e| e.file_name().to_str().map(str::to_string))
                    .collect();
                names.sort();
                Ok(names)
            }
            #[cfg(feature = "s3")]
            Store::S3(s) => s.top_names(),
        }
    }

    /// Removes `rel` (a missing one is no error).
    pub fn delete(&self, rel: &Path) -> Result<()> {
        match self {
            Store::Local(root) => {
                let p = root.join(rel);
                match std::fs::remove_file(&p) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io_err(&p)(e)),
                    _ => Ok(()),
                }
            }
            #[cfg(feature = "s3")]
            Store::S3(s) => s.delete(rel),
        }
    }

    /// Whether `rel` (of `bytes` bytes) is a whole Parquet file: its
    /// footer parses. On S3 only the footer is fetched (two ranged `GET`s).
    pub fn check_parquet(&self, rel: &Path, bytes: u64) -> std::result::Result<(), String> {
        match self {
            Store::Local(root) => {
                // The size is on disk already: the footer is found from the end.
                let _ = bytes;
                super::check_parquet(&root.join(rel))
            }
            #[cfg(feature = "s3")]
            Store::S3(s) => s.check_parquet(rel, bytes),
        }
    }

    /// Copies every file under the root, except under the folders `skip`,
    /// into the local directory `dest` ([`LocalCopy`]). Returns the number
    /// of files. A local store is not copied: use it where it is
    /// ([`Store::as_local`]).
    pub fn mirror_to(&self, dest: &Path, skip: &[&str]) -> Result<u64> {
        match self {
            Store::Local(root) => {
                let _ = (dest, skip);
                Err(OutputError::Store {
                    location: root.display().to_string(),
                    message: "a local folder is read where it is, not copied".to_string(),
                })
            }
            #[cfg(feature = "s3")]
            Store::S3(s) => s.mirror_to(dest, skip),
        }
    }

    /// Requests sent so far through this store's connection (0 locally).
    pub fn requests(&self) -> u64 {
        match self {
            Store::Local(_) => 0,
            #[cfg(feature = "s3")]
            Store::S3(s) => s.requests(),
        }
    }
}

/// A local copy of an object-store prefix for code that reads and writes
/// files (the readers, `evsweep charging`'s reduce step): made by
/// [`LocalCopy::of`] in a temporary folder, written back file by file with
/// [`LocalCopy::upload`], removed when dropped.
#[derive(Debug)]
pub struct LocalCopy {
    /// The local folder holding the copy.
    pub path: PathBuf,
    store: Store,
    temp: PathBuf,
}

impl LocalCopy {
    /// Copies `store` but its top-level folders `skip` into a new
    /// temporary folder (named after the prefix's last part).
    pub fn of(store: &Store, skip: &[&str]) -> Result<LocalCopy> {
        static COPIES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = COPIES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let temp = std::env::temp_dir().join(format!("evsweep-copy-{}-{n}", std::process::id()));
        let shown = store.display_path();
        let name = shown
            .file_name()
            .map_or("root".into(), |f| f.to_os_string());
        let copy = LocalCopy {
            path: temp.join(name),
            store: store.clone(),
            temp,
        };
        std::fs::create_dir_all(&copy.path).map_err(io_err(&copy.path))?;
        store.mirror_to(&copy.path, skip)?;
        Ok(copy)
    }

    /// Uploads every file under `<path>/<sub>` (or the file `sub`) to the
    /// same keys of the store, each replaced by [`Store::write_manifest`]
    /// (compare-and-swap on S3). Returns the number of files.
    pub fn upload(&self, sub: &str) -> Result<u64> {
        let local = Store::Local(self.path.clone());
        let files = match self.path.join(sub).is_file() {
            true => vec![PathBuf::from(sub)],
            false => local.list(sub)?.into_iter().map(|(p, _)| p).collect(),
        };
        for rel in &files {
            let path = self.path.join(rel);
            let bytes = std::fs::read(&path).map_err(io_err(&path))?;
            let key = rel.to_string_lossy().replace('\\', "/");
            self.store.write_manifest(&key, &bytes)?;
        }
        Ok(files.len() as u64)
    }
}

impl Drop for LocalCopy {
    fn drop(&mut self) {
        // Best effort: a leftover copy in the temporary folder harms nothing.
        let _ = std::fs::remove_dir_all(&self.temp);
    }
}

/// [`Store::list`] of a local directory.
fn list_local(root: &Path, dir: &str) -> Result<Vec<(PathBuf, u64)>> {
    let mut out = Vec::new();
    let mut stack = vec![root.join(dir)];
    while let Some(d) = stack.pop() {
        let entries = match std::fs::read_dir(&d) {
            Ok(e) => e,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => return Err(io_err(&d)(e)),
        };
        for entry in entries {
            let entry = entry.map_err(io_err(&d))?;
            let path = entry.path();
            if entry.file_name().to_string_lossy().starts_with('.') {
                continue;
            }
            let meta = entry.metadata().map_err(io_err(&path))?;
            if meta.is_dir() {
                stack.push(path);
            } else {
                let rel = path.strip_prefix(root).unwrap_or(&path).to_path_buf();
                out.push((rel, meta.len()));
            }
        }
    }
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_parse_with_their_errors() {
        assert_eq!(
            Location::parse("s3://b/x/y/").unwrap(),
            Location::S3 {
                bucket: "b".into(),
                prefix: "x/y".into()
            }
        );
        assert_eq!(
            Location::parse("s3://b").unwrap(),
            Location::S3 {
                bucket: "b".into(),
                prefix: String::new()
            }
        );
        assert_eq!(
            Location::parse("file:///tmp/o").unwrap(),
            Location::Local("/tmp/o".into())
        );
        assert_eq!(
            Location::parse("output").unwrap(),
            Location::Local("output".into())
        );
        assert!(Location::parse("s3:///x")
            .unwrap_err()
            .contains("no bucket"));
        assert!(Location::parse("file://rel")
            .unwrap_err()
            .contains("absolute"));
        let e = Location::parse("gs://b/x").unwrap_err();
        assert!(
            e.contains("gs://") && e.contains("s3://bucket/prefix"),
            "{e}"
        );
        assert!(Location::parse("s3://b/a/../c").is_err());
        let l = Location::parse("s3://b/p").unwrap().join("paper-2021");
        assert_eq!(l.to_string(), "s3://b/p/paper-2021");
        assert_eq!(
            Location::parse("s3://b").unwrap().join("x").to_string(),
            "s3://b/x"
        );
    }

    #[test]
    fn keys_join_with_slashes() {
        assert_eq!(join_key("", "a"), "a");
        assert_eq!(join_key("p", ""), "p");
        assert_eq!(join_key("p/q", "a/b"), "p/q/a/b");
        assert_eq!(
            key_of(Path::new("summary/vehicle=x/part.parquet")),
            "summary/vehicle=x/part.parquet"
        );
    }

    #[cfg(not(feature = "s3"))]
    #[test]
    fn s3_without_the_feature_says_how_to_build_it() {
        let e = Store::open(&Location::parse("s3://b/x").unwrap()).unwrap_err();
        assert!(e.to_string().contains("--features s3"), "{e}");
    }

    #[test]
    fn a_local_store_lists_skips_dot_files_and_deletes() {
        let dir = tempfile::tempdir().unwrap();
        let s = Store::Local(dir.path().to_path_buf());
        s.put_files(&[
            (PathBuf::from("t/a=1/x.parquet"), b"12".as_slice()),
            (PathBuf::from("t/y.parquet"), b"345".as_slice()),
        ])
        .unwrap();
        std::fs::write(dir.path().join("t/.y.parquet.tmp-1"), b"").unwrap();
        s.write_manifest("m.json", b"{}").unwrap();
        let l = s.list("t").unwrap();
        assert_eq!(
            l,
            vec![
                (PathBuf::from("t/a=1/x.parquet"), 2),
                (PathBuf::from("t/y.parquet"), 3)
            ]
        );
        assert_eq!(s.top_names().unwrap(), vec!["m.json".to_string()]);
        assert_eq!(s.read("m.json").unwrap().as_deref(), Some(b"{}".as_slice()));
        assert_eq!(s.read("none").unwrap(), None);
        s.delete(Path::new("t/y.parquet")).unwrap();
        s.delete(Path::new("t/y.parquet")).unwrap();
        assert_eq!(s.list("t").unwrap().len(), 1);
        assert_eq!(s.requests(), 0);
    }
}
