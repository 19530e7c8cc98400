//! `manifest.json` (and `manifest.<k>of<n>.json` per shard of a sharded
//! run): what a sweep directory holds and how far each shard got. Every
//! manifest is read through [`Manifest::read_file`] (which checks
//! `schema_version`) and written through [`Manifest::write_file`] (the
//! atomic writer).

use super::{OutputError, Result, Store};
use crate::rng::StableHasher;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

/// Version of the output layout and schemas; bumped when a reader of the
/// old layout would misread the new one. 2: `chunks_done` maps each chunk
/// to its [`ChunkRecord`] (was a list of chunk numbers), and a shard can be
/// `interrupted`. 3: a spec that names no variant runs `extended` (it ran
/// `paper2021`), so a folder of 2 is not resumed: its cells of an unnamed
/// variant ran another model under the same ids.
pub const SCHEMA_VERSION: u32 = 3;

/// File name of the manifest in a sweep root.
pub const MANIFEST_FILE: &str = "manifest.json";

/// The manifest of a sweep directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// evsweep version that wrote it.
    pub evsweep_version: String,
    /// Layout version, [`SCHEMA_VERSION`] when written by this build.
    pub schema_version: u32,
    /// Sweep name.
    pub name: String,
    /// The spec as given (TOML text).
    pub spec_text: String,
    /// [`spec_hash`] of `spec_text`: `--resume` refuses a different spec.
    pub spec_hash: String,
    /// The resolved spec, as the caller serialises it.
    pub resolved: serde_json::Value,
    /// Cells in the whole grid (all shards).
    pub cell_count: u64,
    /// Progress by shard, keyed `"k/n"`.
    pub shards: BTreeMap<String, ShardStatus>,
}

/// Where a shard stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShardState {
    /// Started and not finished (or interrupted: then `--resume`).
    Running,
    /// Every chunk done.
    Complete,
    /// Stopped on an error (not a failed cell: those are recorded per cell).
    Failed,
    /// Stopped by SIGINT or SIGTERM between chunks (then `--resume`).
    Interrupted,
}

/// What a done chunk wrote: enough for `--resume` to notice a file that is
/// missing, truncated or grown, and to take its cells out of the counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ChunkRecord {
    /// Files the chunk wrote (every table, every partition).
    pub files: u32,
    /// Their bytes in all.
    pub bytes: u64,
    /// Cells of the chunk.
    pub cells: u64,
    /// Of those, cells that failed.
    pub failed: u64,
}

/// Progress of one shard.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardStatus {
    /// Running, complete or failed.
    pub status: ShardState,
    /// Chunks whose files are all written under their final names, and
    /// what each wrote. Changed only through [`ShardStatus::record`] and
    /// [`ShardStatus::forget`], which keep the two counts below in step.
    pub chunks_done: BTreeMap<u64, ChunkRecord>,
    /// Cells in the done chunks (failed ones included).
    pub cells_done: u64,
    /// Of those, cells that failed.
    pub cells_failed: u64,
    /// Start, RFC 3339 UTC.
    pub started_at: String,
    /// End, RFC 3339 UTC; `None` while running.
    pub finished_at: Option<String>,
    /// Where the time went.
    pub timings: Timings,
}

impl ShardStatus {
    /// A shard starting now, nothing done.
    pub fn started(now: SystemTime) -> Self {
        Self {
            status: ShardState::Running,
            chunks_done: BTreeMap::new(),
            cells_done: 0,
            cells_failed: 0,
            started_at: rfc3339_utc(now),
            finished_at: None,
            timings: Timings::default(),
        }
    }

    /// Records chunk `chunk` as done.
    pub fn record(&mut self, chunk: u64, r: ChunkRecord) {
        self.forget(chunk);
        self.chunks_done.insert(chunk, r);
        self.cells_done += r.cells;
        self.cells_failed += r.failed;
    }

    /// Takes chunk `chunk` out of the done ones (its files are to be
    /// written again).
    pub fn forget(&mut self, chunk: u64) {
        if let Some(r) = self.chunks_done.remove(&chunk) {
            self.cells_done -= r.cells;
            self.cells_failed -= r.failed;
        }
    }
}

/// Wall-clock seconds spent per phase of a shard (summed over threads for
/// the parallel phases, so they can exceed `total_s`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Timings {
    /// Grid expansion, s.
    pub expand_s: f64,
    /// Simulation, s.
    pub simulate_s: f64,
    /// Building Arrow batches and Parquet encoding, s.
    pub encode_s: f64,
    /// File writes, fsyncs and renames, s.
    pub io_s: f64,
    /// The whole shard, s.
    pub total_s: f64,
}

impl Manifest {
    /// A manifest for a new sweep, no shard started.
    pub fn new(name: &str, spec_text: &str, resolved: serde_json::Value, cell_count: u64) -> Self {
        Self {
            evsweep_version: env!("CARGO_PKG_VERSION").to_string(),
            schema_version: SCHEMA_VERSION,
            name: name.to_string(),
            spec_text: spec_text.to_string(),
            spec_hash: spec_hash(spec_text),
            resolved,
            cell_count,
            shards: BTreeMap::new(),
        }
    }

    /// The key of shard `k` of `n` in [`Manifest::shards`]: `"k/n"`.
    pub fn shard_key(k: u32, n: u32) -> String {
        format!("{k}/{n}")
    }

    /// Reads `<root>/manifest.json`; see [`Manifest::read_file`].
    pub fn read(root: &Path) -> Result<Option<Manifest>> {
        Self::read_file(root, MANIFEST_FILE)
    }

    /// Reads the manifest `<root>/<file>`; `None` if there is none. Fails,
    /// naming the file, on a manifest that is not JSON of this shape or
    /// whose [`SCHEMA_VERSION`] is not this build's.
    pub fn read_file(root: &Path, file: &str) -> Result<Option<Manifest>> {
        Self::read_from(&Store::Local(root.to_path_buf()), file)
    }

    /// [`Manifest::read_file`] from a [`Store`] (on S3 its ETag is
    /// remembered for the next [`Manifest::write_to`]).
    pub fn read_from(store: &Store, file: &str) -> Result<Option<Manifest>> {
        let Some(text) = store.read(file)? else {
            return Ok(None);
        };
        Self::parse(&store.path_of(file), &text).map(Some)
    }

    /// Parses a manifest's bytes; errors name `path`.
    fn parse(path: &Path, text: &[u8]) -> Result<Manifest> {
        let json_err = |source| OutputError::Json {
            path: path.to_path_buf(),
            source,
        };
        let value: serde_json::Value = serde_json::from_slice(text).map_err(json_err)?;
        // Check the version before the shape, so another layout gets the
        // clear error rather than a missing-field one.
        if let Some(v) = value.get("schema_version").and_then(|v| v.as_u64()) {
            if v != u64::from(SCHEMA_VERSION) {
                return Err(OutputError::SchemaVersion {
                    path: path.to_path_buf(),
                    found: u32::try_from(v).unwrap_or(u32::MAX),
                    supported: SCHEMA_VERSION,
                });
            }
        }
        serde_json::from_value(value).map_err(json_err)
    }

    /// Writes `<root>/manifest.json`; see [`Manifest::write_file`].
    pub fn write_atomic(&self, root: &Path) -> Result<()> {
        self.write_file(root, MANIFEST_FILE)
    }

    /// Writes the manifest `<root>/<file>` atomically (temporary file,
    /// fsync, rename), creating `root`. Whole-file replacement: shards
    /// running in parallel into one root each write their own file
    /// ([`manifest_file`]).
    pub fn write_file(&self, root: &Path, file: &str) -> Result<()> {
        self.write_to(&Store::Local(root.to_path_buf()), file)
    }

    /// [`Manifest::write_file`] into a [`Store`]: on S3 by compare-and-swap
    /// against the version last read or written ([`Store::write_manifest`]).
    pub fn write_to(&self, store: &Store, file: &str) -> Result<()> {
        let mut text = serde_json::to_vec_pretty(self).map_err(|source| OutputError::Json {
            path: store.path_of(file),
            source,
        })?;
        text.push(b'\n');
        store.write_manifest(file, &text)
    }
}

/// The manifest file of shard `k` of `n`: `manifest.json` for a single
/// shard; with several shards each writes its own (`manifest.1of4.json`),
/// so shards on a shared filesystem never overwrite each other's progress.
pub fn manifest_file(k: u64, n: u64) -> String {
    if n == 1 {
        MANIFEST_FILE.to_string()
    } else {
        format!("manifest.{k}of{n}.json")
    }
}

/// Whether `name` is a manifest file name ([`manifest_file`]'s scheme).
pub fn is_manifest_file(name: &str) -> bool {
    name == MANIFEST_FILE
        || name
            .strip_prefix("manifest.")
            .and_then(|r| r.strip_suffix(".json"))
            .and_then(|r| r.split_once("of"))
            .is_some_and(|(k, n)| {
                !k.is_empty()
                    && !n.is_empty()
                    && k.bytes().all(|b| b.is_ascii_digit())
                    && n.bytes().all(|b| b.is_ascii_digit())
            })
}

/// Identifies a spec text: 16 hex digits of the stable FNV-1a/SplitMix64
/// hash of its bytes (not cryptographic; it tells specs apart, it does not
/// resist forgery).
pub fn spec_hash(spec_text: &str) -> String {
    let mut h = StableHasher::new();
    h.write_str(spec_text);
    format!("{:016x}", h.finish())
}

/// Formats `t` as RFC 3339 in UTC to the second, e.g. `2021-03-28T01:00:00Z`.
pub fn rfc3339_utc(t: SystemTime) -> String {
    let secs: i64 = match t.duration_since(UNIX_EPOCH) {
        Ok(d) => i64::try_from(d.as_secs()).unwrap_or(i64::MAX),
        // Before 1970: negative seconds, rounded down to a whole second.
        Err(e) => {
            let d = e.duration();
            let s = i64::try_from(d.as_secs()).unwrap_or(i64::MAX);
            -s - i64::from(d.subsec_nanos() > 0)
        }
    };
    let days = secs.div_euclid(86_400);
    let sod = secs.rem_euclid(86_400);
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        sod / 3600,
        sod / 60 % 60,
        sod % 60
    )
}

/// Proleptic Gregorian date of a day count since 1970-01-01 (H. Hinnant,
/// "chrono-Compatible Low-Level Date Algorithms", `civil_from_days`).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097); // [0, 146096]
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365; // [0, 399]
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100); // [0, 365]
    let mp = (5 * doy + 2) / 153; // [0, 11]
    let d = doy - (153 * mp + 2) / 5 + 1; // [1, 31]
    let m = if mp < 10 { mp + 3 } else { mp - 9 }; // [1, 12]
    let y = yoe + era * 400 + i64::from(m <= 2);
    // d ∈ [1, 31] and m ∈ [1, 12] by construction: the casts are exact.
    (y, m as u32, d as u32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn rfc3339_known_instants() {
        let at = |s: u64| rfc3339_utc(UNIX_EPOCH + Duration::from_secs(s));
        assert_eq!(at(0), "1970-01-01T00:00:00Z");
        assert_eq!(at(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(at(1_616_893_200), "2021-03-28T01:00:00Z");
        assert_eq!(at(4_107_542_399), "2100-02-28T23:59:59Z");
        assert_eq!(at(1_709_251_199), "2024-02-29T23:59:59Z");
        assert_eq!(
            rfc3339_utc(UNIX_EPOCH - Duration::from_secs(1)),
            "1969-12-31T23:59:59Z"
        );
        assert_eq!(
            rfc3339_utc(UNIX_EPOCH - Duration::from_millis(500)),
            "1969-12-31T23:59:59Z"
        );
    }

    #[test]
    fn manifest_names() {
        assert_eq!(manifest_file(0, 1), "manifest.json");
        assert_eq!(manifest_file(1, 4), "manifest.1of4.json");
        for ok in [
            "manifest.json",
            "manifest.1of4.json",
            "manifest.10of12.json",
        ] {
            assert!(is_manifest_file(ok), "{ok}");
        }
        for bad in [
            "manifest.jsonx",
            "manifest.of4.json",
            "manifest.xofy.json",
            ".manifest.json.tmp-1",
        ] {
            assert!(!is_manifest_file(bad), "{bad}");
        }
    }

    #[test]
    fn shard_counts_follow_the_chunk_records() {
        let mut s = ShardStatus::started(UNIX_EPOCH);
        let r = |cells, failed| ChunkRecord {
            files: 3,
            bytes: 100,
            cells,
            failed,
        };
        s.record(0, r(4, 1));
        s.record(1, r(2, 0));
        s.record(1, r(2, 2)); // recorded again: replaces
        assert_eq!((s.cells_done, s.cells_failed), (6, 3));
        s.forget(0);
        s.forget(7);
        assert_eq!((s.cells_done, s.cells_failed), (2, 2));
        assert_eq!(s.chunks_done.keys().copied().collect::<Vec<_>>(), vec![1]);
    }

    #[test]
    fn spec_hash_is_stable_and_discriminating() {
        assert_eq!(spec_hash("a"), spec_hash("a"));
        assert_ne!(spec_hash("a"), spec_hash("b"));
        assert_eq!(spec_hash("").len(), 16);
    }
}
