//! The S3 backend of [`super::Store`] (cargo feature `s3`), on the
//! `object_store` crate, driven by a current-thread Tokio runtime.
//!
//! Commit protocol (README, "Object stores"):
//!
//! - a part file is one `PUT` with `If-None-Match: *` ([`PutMode::Create`]):
//!   S3 makes an object visible only once its upload is whole, so no key
//!   ever holds a partial file, and an existing key is never overwritten.
//!   A key that exists already is fetched and compared: the same bytes
//!   (the answer to an earlier attempt of this very request was lost, or a
//!   chunk is rerun after a crash; part files are deterministic) count as
//!   written, other bytes are [`OutputError::Conflict`];
//! - a manifest is replaced by compare-and-swap ([`PutMode::Update`],
//!   `If-Match` on the ETag this process last read or wrote), created with
//!   `If-None-Match: *`; a lost race is [`OutputError::Conflict`], unless
//!   the object now holds exactly the bytes being written (a retry of our
//!   own write whose answer was lost);
//! - transient failures (HTTP 5xx, 429, timeouts, connection resets) are
//!   retried by `object_store` for the requests it may repeat, and every
//!   operation is retried here [`ATTEMPTS`] times in all with exponential
//!   backoff, the conditional writes included (their preconditions make a
//!   repeat safe); then the last error is reported, naming the key.
//!
//! Configuration: the standard AWS variables (`AWS_ACCESS_KEY_ID`,
//! `AWS_SECRET_ACCESS_KEY`, `AWS_SESSION_TOKEN`, `AWS_REGION`,
//! `AWS_ENDPOINT_URL`, `AWS_ALLOW_HTTP`, web identity, container and
//! instance credentials, as `object_store` reads them) and, for what the
//! environment leaves unset, the profile `AWS_PROFILE` (default `default`)
//! of `~/.aws/credentials` and `~/.aws/config` ([`profile_settings`]).

use super::store::{join_key, key_of};
use super::{OutputError, Result};
use futures_util::{StreamExt, TryStreamExt};
use object_store::aws::{AmazonS3Builder, AmazonS3ConfigKey};
use object_store::path::Path as Key;
use object_store::{
    BackoffConfig, ObjectStore, ObjectStoreExt, PutMode, PutOptions, PutPayload, RetryConfig,
    UpdateVersion,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Attempts per operation (the first and the retries) before an error is
/// reported.
pub const ATTEMPTS: u32 = 8;

/// Part files uploaded at the same time.
const CONCURRENT_PUTS: usize = 8;

/// An S3 prefix and the connection to its bucket.
#[derive(Clone)]
pub struct S3Store {
    store: Arc<dyn ObjectStore>,
    bucket: String,
    prefix: String,
    rt: Arc<tokio::runtime::Runtime>,
    /// ETag (and version) of every manifest last read or written, by key.
    versions: Arc<Mutex<HashMap<String, UpdateVersion>>>,
    requests: Arc<AtomicU64>,
    /// First retry delay (shortened in tests).
    backoff: Duration,
}

impl std::fmt::Debug for S3Store {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "S3Store({})", self.url())
    }
}

impl S3Store {
    /// Connects to `bucket` from the AWS environment and profile.
    pub fn from_env(bucket: &str, prefix: &str) -> Result<S3Store> {
        let url = format!("s3://{bucket}/{prefix}");
        let fail = |message: String| OutputError::Store {
            location: url.clone(),
            message,
        };
        let mut b = AmazonS3Builder::from_env().with_bucket_name(bucket);
        for (key, value) in profile_settings(|k| std::env::var(k).ok()) {
            let k: AmazonS3ConfigKey = key.parse().map_err(|e| fail(format!("{e}")))?;
            b = b.with_config(k, value);
        }
        // Client options (timeouts: 30 s a request, 5 s to connect, by
        // default; `AWS_ALLOW_HTTP`) come from the environment as well.
        let s3 = b
            .with_retry(RetryConfig {
                backoff: BackoffConfig {
                    init_backoff: Duration::from_millis(100),
                    max_backoff: Duration::from_secs(10),
                    base: 2.0,
                },
                max_retries: 6,
                retry_timeout: Duration::from_secs(120),
            })
            .build()
            .map_err(|e| fail(e.to_string()))?;
        Self::with_store(Arc::new(s3), bucket, prefix)
    }

    /// An S3 store over any [`ObjectStore`] (the tests use the in-memory one).
    pub fn with_store(store: Arc<dyn ObjectStore>, bucket: &str, prefix: &str) -> Result<S3Store> {
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(|source| OutputError::Io {
                path: PathBuf::from(format!("s3://{bucket}/{prefix}")),
                source,
            })?;
        Ok(S3Store {
            store,
            bucket: bucket.to_string(),
            prefix: prefix.to_string(),
            rt: Arc::new(rt),
            versions: Arc::default(),
            requests: Arc::default(),
            backoff: Duration::from_millis(200),
        })
    }

    /// `s3://bucket/prefix`.
    pub fn url(&self) -> String {
        if self.prefix.is_empty() {
            format!("s3://{}", self.bucket)
        } else {
            format!("s3://{}/{}", self.bucket, self.prefix)
        }
    }

    /// The store of `name` under this prefix.
    pub fn join(&self, name: &str) -> S3Store {
        S3Store {
            prefix: join_key(&self.prefix, name),
            ..self.clone()
        }
    }

    /// Requests sent (attempts of evsweep's operations; `object_store`'s
    /// own retries of a request are not counted).
    pub fn requests(&self) -> u64 {
        self.requests.load(Ordering::Relaxed)
    }

    fn key(&self, rel: &str) -> Key {
        Key::from(join_key(&self.prefix, rel))
    }

    fn err(&self, rel: &str, e: impl std::fmt::Display) -> OutputError {
        OutputError::Store {
            location: format!("{}/{rel}", self.url()),
            message: e.to_string(),
        }
    }

    /// Runs `op` until it succeeds, fails for good, or [`ATTEMPTS`] are used.
    async fn retry<T, F, Fut>(&self, mut op: F) -> object_store::Result<T>
    where
        F: FnMut() -> Fut,
        Fut: std::future::Future<Output = object_store::Result<T>>,
    {
        let mut delay = self.backoff;
        for attempt in 1.. {
            self.requests.fetch_add(1, Ordering::Relaxed);
            match op().await {
                Err(e) if attempt < ATTEMPTS && transient(&e) => {
                    tokio::time::sleep(delay).await;
                    delay = (delay * 2).min(Duration::from_secs(10));
                }
                Err(e) if transient(&e) => {
                    let text = e.to_string();
                    let text = text.strip_prefix("Generic S3 error: ").unwrap_or(&text);
                    return Err(object_store::Error::Generic {
                        store: "S3",
                        source: format!("{text} (gave up after {attempt} attempts)").into(),
                    });
                }
                r => return r,
            }
        }
        unreachable!("the loop returns by the last attempt")
    }

    /// Reads `rel` and remembers its version; `None` if it does not exist.
    pub fn read(&self, rel: &str) -> Result<Option<Vec<u8>>> {
        let key = self.key(rel);
        match self.fetch(rel)? {
            Some((bytes, v)) => {
                self.remember(&key, v);
                Ok(Some(bytes))
            }
            None => {
                self.forget(&key);
                Ok(None)
            }
        }
    }

    /// The bytes and version of `rel`, remembering nothing.
    fn fetch(&self, rel: &str) -> Result<Option<(Vec<u8>, UpdateVersion)>> {
        let key = self.key(rel);
        let got = self.rt.block_on(self.retry(|| async {
            let r = self.store.get(&key).await?;
            let v = UpdateVersion {
                e_tag: r.meta.e_tag.clone(),
                version: r.meta.version.clone(),
            };
            Ok((r.bytes().await?, v))
        }));
        match got {
            Ok((bytes, v)) => Ok(Some((bytes.to_vec(), v))),
            Err(object_store::Error::NotFound { .. }) => Ok(None),
            Err(e) => Err(self.err(rel, e)),
        }
    }

    fn remember(&self, key: &Key, v: UpdateVersion) {
        let mut m = self.versions.lock().unwrap_or_else(|e| e.into_inner());
        m.insert(key.to_string(), v);
    }

    fn forget(&self, key: &Key) {
        let mut m = self.versions.lock().unwrap_or_else(|e| e.into_inner());
        m.remove(key.as_ref());
    }

    /// Replaces `rel` by compare-and-swap against the version last seen
    /// (creates it when none was seen); see the module docs.
    pub fn write_swap(&self, rel: &str, bytes: &[u8]) -> Result<()> {
        let key = self.key(rel);
        let seen = {
            let m = self.versions.lock().unwrap_or_else(|e| e.into_inner());
            m.get(key.as_ref()).cloned()
        };
        let mode = match seen {
            Some(v) => PutMode::Update(v),
            None => PutMode::Create,
        };
        let payload = PutPayload::from(bytes.to_vec());
        let put = self.rt.block_on(self.retry(|| {
            let opts = PutOptions::from(mode.clone());
            self.store.put_opts(&key, payload.clone(), opts)
        }));
        match put {
            Ok(r) => {
                self.remember(&key, r.into());
                Ok(())
            }
            Err(
                object_store::Error::Precondition { .. }
                | object_store::Error::AlreadyExists { .. },
            ) => {
                // Ours after all (an answer lost in transit), or another
                // writer's: then the version seen stays the stale one, and
                // every later swap of this process fails too.
                if let Some((there, v)) = self.fetch(rel)? {
                    if there == bytes {
                        self.remember(&key, v);
                        return Ok(());
                    }
                }
                Err(OutputError::Conflict {
                    location: format!("{}/{rel}", self.url()),
                    message: "changed by another writer since this run read it: is another evsweep writing the same shard into this prefix? (stop it, then run with --resume)".to_string(),
                })
            }
            Err(e) => Err(self.err(rel, e)),
        }
    }

    /// Creates every file of `files`, [`CONCURRENT_PUTS`] at a time; see
    /// the module docs. Returns their sizes.
    pub fn put_new(&self, files: &[(PathBuf, &[u8])]) -> Result<Vec<u64>> {
        self.rt.block_on(
            futures_util::stream::iter(files.iter().map(|(rel, bytes)| self.put_one(rel, bytes)))
                .buffered(CONCURRENT_PUTS)
                .try_collect(),
        )
    }

    /// Creates one part file; see [`S3Store::put_new`].
    async fn put_one(&self, rel: &Path, bytes: &[u8]) -> Result<u64> {
        let rel = key_of(rel);
        let key = self.key(&rel);
        let payload = PutPayload::from(bytes.to_vec());
        let put = self
            .retry(|| {
                let opts = PutOptions::from(PutMode::Create);
                self.store.put_opts(&key, payload.clone(), opts)
            })
            .await;
        match put {
            Ok(_) => Ok(bytes.len() as u64),
            Err(
                object_store::Error::AlreadyExists { .. }
                | object_store::Error::Precondition { .. },
            ) => {
                let there = self
                    .retry(|| async { self.store.get(&key).await?.bytes().await })
                    .await
                    .map_err(|e| self.err(&rel, e))?;
                if there.as_ref() == bytes {
                    return Ok(bytes.len() as u64);
                }
                Err(OutputError::Conflict {
                    location: format!("{}/{rel}", self.url()),
                    message: format!(
                        "exists with other content ({} bytes, this run's has {}): another writer of the same part? (a part file is never overwritten in an object store)",
                        there.len(),
                        bytes.len()
                    ),
                })
            }
            Err(e) => Err(self.err(&rel, e)),
        }
    }

    /// Every object under `dir` with its size, relative to the prefix,
    /// sorted; dot files skipped.
    pub fn list(&self, dir: &str) -> Result<Vec<(PathBuf, u64)>> {
        let base = join_key(&self.prefix, dir);
        let key = (!base.is_empty()).then(|| Key::from(base.as_str()));
        let metas = self
            .rt
            .block_on(self.retry(|| self.store.list(key.as_ref()).try_collect::<Vec<_>>()))
            .map_err(|e| self.err(dir, e))?;
        let strip = |k: &str| -> Option<String> {
            match self.prefix.is_empty() {
                true => Some(k.to_string()),
                false => k
                    .strip_prefix(self.prefix.as_str())
                    .and_then(|r| r.strip_prefix('/'))
                    .map(str::to_string),
            }
        };
        let mut out: Vec<(PathBuf, u64)> = metas
            .into_iter()
            .filter_map(|m| strip(m.location.as_ref()).map(|r| (r, m.size)))
            .filter(|(r, _)| !r.split('/').any(|p| p.starts_with('.')))
            .map(|(r, size)| (PathBuf::from(r), size))
            .collect();
        out.sort();
        Ok(out)
    }

    /// Names of the objects directly under the prefix.
    pub fn top_names(&self) -> Result<Vec<String>> {
        let key = (!self.prefix.is_empty()).then(|| Key::from(self.prefix.as_str()));
        let listed = self
            .rt
            .block_on(self.retry(|| self.store.list_with_delimiter(key.as_ref())))
            .map_err(|e| self.err("", e))?;
        let mut names: Vec<String> = listed
            .objects
            .into_iter()
            .filter_map(|m| m.location.filename().map(str::to_string))
            .collect();
        names.sort();
        Ok(names)
    }

    /// Removes `rel` (a missing object is no error on S3).
    pub fn delete(&self, rel: &Path) -> Result<()> {
        let rel = key_of(rel);
        let key = self.key(&rel);
        match self.rt.block_on(self.retry(|| self.store.delete(&key))) {
            Ok(()) | Err(object_store::Error::NotFound { .. }) => {
                // Gone: a later write of the key creates it afresh.
                self.forget(&key);
                Ok(())
            }
            Err(e) => Err(self.err(&rel, e)),
        }
    }

    /// Whether the object `rel` of `size` bytes ends in a Parquet footer
    /// that parses: the last 8 bytes, then the footer they announce.
    pub fn check_parquet(&self, rel: &Path, size: u64) -> std::result::Result<(), String> {
        use parquet::file::metadata::{FooterTail, ParquetMetaDataReader};
        let key = self.key(&key_of(rel));
        let range = |a: u64, b: u64| {
            self.rt
                .block_on(self.retry(|| self.store.get_range(&key, a..b)))
                .map_err(|e| e.to_string())
        };
        if size < 12 {
            return Err(format!("{size} bytes: too short for a Parquet file"));
        }
        let tail = range(size - 8, size)?;
        let tail = FooterTail::try_from(tail.as_ref()).map_err(|e| e.to_string())?;
        let len = tail.metadata_length() as u64;
        if len + 8 > size {
            return Err(format!("footer of {len} bytes in a file of {size}"));
        }
        let meta = range(size - 8 - len, size - 8)?;
        let meta = ParquetMetaDataReader::decode_metadata(&meta).map_err(|e| e.to_string())?;
        let rows = meta.file_metadata().num_rows();
        if rows < 0 {
            return Err(format!("negative row count {rows} in the footer"));
        }
        Ok(())
    }

    /// Downloads every object under the prefix (but those under the
    /// top-level folders `skip`) into `dest`, keeping the key layout; an
    /// object deleted meanwhile is skipped.
    pub fn mirror_to(&self, dest: &Path, skip: &[&str]) -> Result<u64> {
        let mut n = 0;
        for (rel, _) in self.list("")? {
            let top = rel
                .components()
                .next()
                .map(|c| c.as_os_str().to_string_lossy());
            if top.is_some_and(|t| skip.contains(&t.as_ref())) {
                continue;
            }
            let r = key_of(&rel);
            // Read (and its version remembered), so that a reader's
            // results written back replace by compare-and-swap.
            let Some(bytes) = self.read(&r)? else {
                continue;
            };
            let path = dest.join(&rel);
            let dir = path.parent().unwrap_or(dest);
            let name = path
                .file_name()
                .and_then(|f| f.to_str())
                .unwrap_or_default();
            super::write_atomic(dir, name, &bytes)?;
            n += 1;
        }
        Ok(n)
    }
}

/// Whether an `object_store` error may go away on a retry: failures of
/// the transport or the server (`Generic`, which `object_store` reports
/// after its own retries), not answers about the object.
fn transient(e: &object_store::Error) -> bool {
    matches!(e, object_store::Error::Generic { .. })
}

/// Settings from the AWS profile (`AWS_PROFILE`, default `default`) for
/// what the environment (`env`) does not set: keys and session token from
/// the credentials file (`AWS_SHARED_CREDENTIALS_FILE`, default
/// `~/.aws/credentials`), region and `endpoint_url` from the config file
/// (`AWS_CONFIG_FILE`, default `~/.aws/config`, section `[profile NAME]`,
/// or `[default]`). As `(object_store key, value)`.
pub fn profile_settings(env: impl Fn(&str) -> Option<String>) -> Vec<(String, String)> {
    let profile = env("AWS_PROFILE").unwrap_or_else(|| "default".to_string());
    let home = env("HOME").unwrap_or_default();
    let file = |var: &str, name: &str| {
        env(var)
            .map(PathBuf::from)
            .unwrap_or_else(|| Path::new(&home).join(".aws").join(name))
    };
    let read = |p: PathBuf| std::fs::read_to_string(p).unwrap_or_default();
    let creds = ini_section(
        &read(file("AWS_SHARED_CREDENTIALS_FILE", "credentials")),
        &profile,
    );
    let config_section = match profile.as_str() {
        "default" => "default".to_string(),
        p => format!("profile {p}"),
    };
    let config = ini_section(&read(file("AWS_CONFIG_FILE", "config")), &config_section);
    let mut out = Vec::new();
    let wanted = [
        (
            &creds,
            "aws_access_key_id",
            "AWS_ACCESS_KEY_ID",
            "aws_access_key_id",
        ),
        (
            &creds,
            "aws_secret_access_key",
            "AWS_SECRET_ACCESS_KEY",
            "aws_secret_access_key",
        ),
        (
            &creds,
            "aws_session_token",
            "AWS_SESSION_TOKEN",
            "aws_session_token",
        ),
        (&config, "region", "AWS_REGION", "aws_region"),
        (&config, "endpoint_url", "AWS_ENDPOINT_URL", "aws_endpoint"),
    ];
    for (section, field, var, key) in wanted {
        if env(var).is_none() && !(var == "AWS_REGION" && env("AWS_DEFAULT_REGION").is_some()) {
            if let Some(v) = section.get(field) {
                out.push((key.to_string(), v.clone()));
            }
        }
    }
    out
}

/// The `key = value` pairs of section `[name]` of an INI text.
fn ini_section(text: &str, name: &str) -> HashMap<String, String> {
    let mut out = HashMap::new();
    let mut inside = false;
    for line in text.lines().map(str::trim) {
        if let Some(s) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            inside = s.trim() == name;
        } else if inside && !line.starts_with('#') && !line.starts_with(';') {
            if let Some((k, v)) = line.split_once('=') {
                out.insert(k.trim().to_string(), v.trim().to_string());
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use object_store::memory::InMemory;

    fn store() -> S3Store {
        let mut s = S3Store::with_store(Arc::new(InMemory::new()), "b", "p").unwrap();
        s.backoff = Duration::from_millis(1);
        s
    }

    #[test]
    fn parts_are_created_once_and_identical_repeats_accepted() {
        let s = store();
        let files = [
            (
                PathBuf::from("summary/v=a/part-0of1-000000.parquet"),
                b"abc".as_slice(),
            ),
            (
                PathBuf::from("cells/part-0of1-000000.parquet"),
                b"de".as_slice(),
            ),
        ];
        assert_eq!(s.put_new(&files).unwrap(), vec![3, 2]);
        // The same bytes again (a lost answer, a rerun chunk): accepted.
        assert_eq!(s.put_new(&files).unwrap(), vec![3, 2]);
        // Other bytes under the same key: a second writer, refused.
        let other = [(
            PathBuf::from("cells/part-0of1-000000.parquet"),
            b"xy".as_slice(),
        )];
        let e = s.put_new(&other).unwrap_err();
        assert!(matches!(e, OutputError::Conflict { .. }), "{e}");
        assert!(
            e.to_string()
                .contains("s3://b/p/cells/part-0of1-000000.parquet"),
            "{e}"
        );
        assert_eq!(
            s.list("").unwrap(),
            vec![
                (PathBuf::from("cells/part-0of1-000000.parquet"), 2),
                (PathBuf::from("summary/v=a/part-0of1-000000.parquet"), 3)
            ]
        );
        assert_eq!(s.list("summary").unwrap().len(), 1);
        assert_eq!(s.list("nothing").unwrap().len(), 0);
    }

    #[test]
    fn manifests_swap_only_from_the_version_seen() {
        let a = store();
        // A second process: same bucket, its own memory of versions.
        let b = S3Store {
            versions: Arc::default(),
            ..a.clone()
        };
        a.write_swap("manifest.json", b"1").unwrap();
        a.write_swap("manifest.json", b"2").unwrap();
        // b never read it: its create fails, a's content stays.
        let e = b.write_swap("manifest.json", b"3").unwrap_err();
        assert!(matches!(e, OutputError::Conflict { .. }), "{e}");
        assert_eq!(
            a.read("manifest.json").unwrap().as_deref(),
            Some(b"2".as_slice())
        );
        // b reads, writes; then a's next swap fails (its version is stale).
        assert_eq!(
            b.read("manifest.json").unwrap().as_deref(),
            Some(b"2".as_slice())
        );
        b.write_swap("manifest.json", b"4").unwrap();
        assert!(a.write_swap("manifest.json", b"5").is_err());
        // Writing what is there already counts as done (a lost answer).
        a.write_swap("manifest.json", b"4").unwrap();
        // Deleted (a --force over another spec): the next write creates it.
        a.delete(Path::new("manifest.json")).unwrap();
        a.write_swap("manifest.json", b"6").unwrap();
        assert_eq!(
            a.read("manifest.json").unwrap().as_deref(),
            Some(b"6".as_slice())
        );
        assert_eq!(a.top_names().unwrap(), vec!["manifest.json".to_string()]);
        assert!(a.requests() > 0);
    }

    #[test]
    fn footers_are_checked_from_two_ranges() {
        let s = store();
        let dir = tempfile::tempdir().unwrap();
        let batch =
            crate::output::cells_batch(&[], &[(crate::sweep::CellId(1), 0, vec![])]).unwrap();
        let f = crate::output::write_cells(
            dir.path(),
            &batch,
            "x.parquet",
            crate::output::Compression::Zstd,
        )
        .unwrap();
        let bytes = std::fs::read(dir.path().join("cells/x.parquet")).unwrap();
        assert_eq!(f.bytes, bytes.len() as u64);
        let n = bytes.len() as u64;
        s.put_new(&[(PathBuf::from("a.parquet"), bytes.as_slice())])
            .unwrap();
        s.put_new(&[(PathBuf::from("cut.parquet"), &bytes[..bytes.len() - 1])])
            .unwrap();
        assert_eq!(s.check_parquet(Path::new("a.parquet"), n), Ok(()));
        assert!(s.check_parquet(Path::new("cut.parquet"), n - 1).is_err());
        let copy = tempfile::tempdir().unwrap();
        assert_eq!(s.mirror_to(copy.path(), &["cut.parquet"]).unwrap(), 1);
        assert_eq!(std::fs::read(copy.path().join("a.parquet")).unwrap(), bytes);
    }

    #[test]
    fn the_profile_fills_only_what_the_environment_leaves_unset() {
        let dir = tempfile::tempdir().unwrap();
        let aws = dir.path().join(".aws");
        std::fs::create_dir(&aws).unwrap();
        std::fs::write(
            aws.join("credentials"),
            "[default]\naws_access_key_id = D\n[dev]\naws_access_key_id = K\naws_secret_access_key = S\n",
        )
        .unwrap();
        std::fs::write(
            aws.join("config"),
            "[profile dev]\nregion = eu-west-1\nendpoint_url = http://127.0.0.1:9\n",
        )
        .unwrap();
        let home = dir.path().to_string_lossy().to_string();
        let env = |vars: &'static [(&'static str, &'static str)]| {
            let home = home.clone();
            move |k: &str| match k {
                "HOME" => Some(home.clone()),
                _ => vars
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string()),
            }
        };
        let mut got = profile_settings(env(&[("AWS_PROFILE", "dev"), ("AWS_REGION", "us-east-1")]));
        got.sort();
        let want: Vec<(String, String)> = [
            ("aws_access_key_id", "K"),
            ("aws_endpoint", "http://127.0.0.1:9"),
            ("aws_secret_access_key", "S"),
        ]
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
        assert_eq!(got, want);
        let got = profile_settings(env(&[]));
        assert_eq!(
            got,
            vec![("aws_access_key_id".to_string(), "D".to_string())]
        );
    }
}
