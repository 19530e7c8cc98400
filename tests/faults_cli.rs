//! Crash consistency by fault injection, and the faults a cluster user
//! meets: a full disk, an unwritable output, a second run of the same
//! shard, damaged manifests and part files, SIGINT and SIGTERM.
//!
//! The crash points come from the binary's fault hook (`EVSWEEP_FAULT_AT`,
//! see `evsweep::output::fault`): `log` lists every write, fsync, rename
//! and directory fsync of a run; `N` aborts the process at the N-th;
//! `N:SIGTERM` raises a real signal there. Nothing here waits on a clock.

use crate::common::root;
use crate::sweep_cli::rows;
use evsweep::output::{check_parquet, fault::FAULT_ENV, read_table};
use std::collections::BTreeMap;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const TABLES: [&str; 3] = ["summary", "timeseries", "cells"];

fn spec() -> String {
    root()
        .join("tests/data/fault-sweep.toml")
        .display()
        .to_string()
}

/// `evsweep run` of the fault sweep into `out`, one thread, chunks of one
/// cell, with `extra` arguments and `env` variables.
fn run(out: &Path, extra: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_evsweep"));
    c.args(["run", &spec(), "--out"])
        .arg(out)
        .args(["--quiet", "--threads", "1", "--chunk-cells", "1"])
        .args(extra)
        .current_dir(root())
        .env("RUST_BACKTRACE", "0")
        .env_remove(FAULT_ENV);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_ok(o: &Output, what: &str) {
    assert!(o.status.success(), "{what}: {:?}\n{}", o.status, stderr(o));
}

/// The fault points a run passes, in order: `(op, path)`, the path from
/// the sweep directory on (`/fault/…`) with the temporary files' pids masked.
fn points(log: &str) -> Vec<(String, String)> {
    log.lines()
        .filter_map(|l| l.strip_prefix("evsweep-fault-point "))
        .map(|l| {
            let mut f = l.splitn(3, ' ');
            let (_, op, path) = (f.next(), f.next().unwrap(), f.next().unwrap());
            let path = path.trim_end_matches(": injected");
            let path = &path[path.find("/fault").unwrap_or(0)..];
            (op.to_string(), mask_pid(path))
        })
        .collect()
}

fn mask_pid(path: &str) -> String {
    match path.find(".tmp-") {
        Some(i) => {
            let end = path[i + 5..]
                .find(|c: char| !c.is_ascii_digit())
                .map_or(path.len(), |j| i + 5 + j);
            format!("{}.tmp-PID{}", &path[..i], &path[end..])
        }
        None => path.to_string(),
    }
}

/// Every file under `dir`, relative, with its bytes.
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

fn copy_tree(from: &Path, to: &Path, keep: impl Fn(&Path) -> bool) {
    for (rel, bytes) in tree(from) {
        if keep(&rel) {
            let p = to.join(&rel);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, bytes).unwrap();
        }
    }
}

/// A dataset's tables as rows (see `sweep_cli::rows`).
type Tables = Vec<BTreeMap<String, Vec<String>>>;

fn tables(out: &Path) -> Tables {
    TABLES.iter().map(|t| rows(&out.join("fault"), t)).collect()
}

/// The dataset under `<out>/fault` equals `want`'s table by table, row by
/// row; every file under a final name is whole; no temporary is left.
fn assert_same_dataset(out: &Path, want: &Path, what: &str) {
    assert_same_tables(out, &tables(want), what)
}

fn assert_same_tables(out: &Path, want: &Tables, what: &str) {
    for ((t, a), b) in TABLES.iter().zip(tables(out)).zip(want) {
        assert!(!b.is_empty(), "{t}");
        assert_eq!(&a, b, "{what}: table {t}");
    }
    for (rel, _) in tree(out) {
        let name = rel.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            !name.contains(".tmp-"),
            "{what}: temporary {}",
            rel.display()
        );
        if name.ends_with(".parquet") {
            check_parquet(&out.join(&rel)).unwrap_or_else(|e| panic!("{what}: {e}"));
        }
    }
}

/// A clean run of both shards, each with its fault points logged.
fn clean_two_shards(out: &Path) -> [Vec<(String, String)>; 2] {
    [0, 1].map(|k| {
        let o = run(out, &["--shard", &format!("{k}/2")], &[(FAULT_ENV, "log")]);
        assert_ok(&o, "clean shard");
        points(&stderr(&o))
    })
}

/// A scratch directory in memory where there is one: the walk simulates
/// process crashes, which the page cache survives, so its hundreds of
/// fsyncs need not reach a disk.
fn scratch() -> tempfile::TempDir {
    match Path::new("/dev/shm").is_dir() {
        true => tempfile::tempdir_in("/dev/shm").unwrap(),
        false => tempfile::tempdir().unwrap(),
    }
}

/// Crashes shard `k/2` at each of its points `log` in turn (the other
/// shard done), resumes, and compares with `want`. Returns the points'
/// operations, how many were in manifest updates, and how many crashes
/// came before the first manifest.
fn walk_shard(
    dir: &Path,
    clean: &Path,
    want: &Tables,
    k: usize,
    log: &[(String, String)],
) -> (Vec<String>, usize, usize) {
    let (mut ops, mut in_manifest, mut fresh_starts) = (Vec::new(), 0, 0);
    let other = format!("{}of2", 1 - k);
    let shard = format!("{k}/2");
    for (i, (op, path)) in log.iter().enumerate() {
        let n = i + 1;
        let out = dir.join(format!("walk-{k}-{n}"));
        // The other shard is done; this one crashes at point n.
        copy_tree(clean, &out, |rel| rel.to_string_lossy().contains(&other));
        let o = run(&out, &["--shard", &shard], &[(FAULT_ENV, &n.to_string())]);
        assert_eq!(
            o.status.signal(),
            Some(libc::SIGABRT),
            "shard {shard} point {n} ({op} {path}): {:?}\n{}",
            o.status,
            stderr(&o)
        );
        assert_eq!(
            points(&stderr(&o)).last(),
            Some(&(op.clone(), path.clone())),
            "the run stopped at point {n} of the clean run's list"
        );
        let r = run(&out, &["--shard", &shard, "--resume"], &[]);
        if r.status.code() == Some(2) && stderr(&r).contains("no manifest of this shard") {
            // Crashed before its first manifest: nothing to resume,
            // nothing of this shard's under a final name; start it.
            fresh_starts += 1;
            assert!(!tree(&out)
                .keys()
                .any(|p| p.to_string_lossy().contains(&format!("{k}of2"))
                    && !p.to_string_lossy().contains(".tmp-")
                    && !p.to_string_lossy().ends_with(".lock")));
            assert_ok(&run(&out, &["--shard", &shard], &[]), "fresh start");
        } else {
            assert_ok(&r, &format!("resume after point {n} ({op} {path})"));
        }
        assert_same_tables(
            &out,
            want,
            &format!("shard {shard}, point {n}: {op} {path}"),
        );
        let m: serde_json::Value = serde_json::from_slice(
            &std::fs::read(out.join(format!("fault/manifest.{k}of2.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(m["shards"][&shard]["status"], "complete");
        assert_eq!(m["shards"][&shard]["cells_done"], 4);
        ops.push(op.clone());
        in_manifest += usize::from(path.contains("manifest"));
        std::fs::remove_dir_all(&out).unwrap();
    }
    (ops, in_manifest, fresh_starts)
}

#[test]
fn crash_at_every_write_point_then_resume_gives_the_same_dataset() {
    let dir = scratch();
    let clean = dir.path().join("clean");
    let logs = clean_two_shards(&clean);
    // The unsharded run is the same dataset (the shard test's invariant).
    let whole = dir.path().join("whole");
    assert_ok(&run(&whole, &[], &[]), "unsharded");
    assert_same_dataset(&clean, &whole, "2 shards vs 1");
    let want = tables(&clean);

    // The two shards' points are walked side by side (one thread each),
    // as their processes would run on two machines.
    let walked: Vec<(Vec<String>, usize, usize)> = std::thread::scope(|scope| {
        let handles: Vec<_> = logs
            .iter()
            .enumerate()
            .map(|(k, log)| {
                let (dir, clean, want) = (dir.path(), &clean, &want);
                scope.spawn(move || walk_shard(dir, clean, want, k, log))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut covered: BTreeMap<&str, usize> = BTreeMap::new();
    let (mut in_manifest, mut fresh_starts) = (0, 0);
    for (ops, m, f) in &walked {
        for op in ops {
            *covered
                .entry(match op.as_str() {
                    "write" => "write",
                    "fsync" => "fsync",
                    "rename" => "rename",
                    _ => "sync_dir",
                })
                .or_default() += 1;
        }
        in_manifest += m;
        fresh_starts += f;
    }
    let total: usize = covered.values().sum();
    eprintln!(
        "fault walk: {total} points covered ({covered:?}), {in_manifest} of them in manifest updates, {fresh_starts} before the first manifest"
    );
    // Every point of both shards, not a sample. A shard writes its opening
    // manifest, 4 chunks of 3 files (summary, time series, design matrix)
    // each followed by a manifest update, and its closing manifest; every
    // file passes 4 points (write, fsync, rename, directory fsync), 3 of
    // which name a manifest's own path.
    assert_eq!(total, logs[0].len() + logs[1].len());
    assert_eq!(total, 2 * (4 + 4 * (3 * 4 + 4) + 4));
    assert_eq!(in_manifest, 2 * (1 + 4 + 1) * 3);
    assert!(
        fresh_starts >= 2,
        "the first manifest's points are walked too"
    );
}

#[test]
fn full_disk_fails_naming_the_file_and_resume_completes() {
    let dir = tempfile::tempdir().unwrap();
    let clean = dir.path().join("clean");
    assert_ok(&run(&clean, &[], &[]), "clean");
    let out = dir.path().join("full");
    // A file-size limit of 48 kB: the manifests and summaries fit, a
    // cell's time series (about 1000 steps of 27 columns) does not.
    let mut c = Command::new(env!("CARGO_BIN_EXE_evsweep"));
    c.args(["run", &spec(), "--out"])
        .arg(&out)
        .args(["--quiet", "--threads", "1", "--chunk-cells", "1"])
        .current_dir(root())
        .env_remove(FAULT_ENV);
    use std::os::unix::process::CommandExt;
    // SAFETY: setrlimit is async-signal-safe and touches only the child.
    unsafe {
        c.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: 48 * 1024,
                rlim_max: 48 * 1024,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let o = c.output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("fault/timeseries/vehicle=small_car/part-0of1-000000.parquet")
            && err.contains("File too large"),
        "{err}"
    );
    assert_eq!(err.matches("error:").count(), 1, "{err}");
    // Nothing incomplete under a final name, no temporary left.
    for (rel, _) in tree(&out) {
        let name = rel.to_string_lossy().into_owned();
        assert!(!name.contains(".tmp-"), "{name}");
        if name.ends_with(".parquet") {
            check_parquet(&out.join(&rel)).unwrap();
        }
    }
    assert!(read_table(&out.join("fault"), "timeseries")
        .unwrap()
        .is_empty());
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("fault/manifest.json")).unwrap()).unwrap();
    assert_eq!(m["shards"]["0/1"]["status"], "failed");
    // Space is back: --resume completes to the uninterrupted dataset.
    assert_ok(&run(&out, &["--resume"], &[]), "resume");
    assert_same_dataset(&out, &clean, "after a full disk");
}

/// A directory this process cannot write: read-only by its mode, or, for
/// a privileged user who writes anyway, sysfs (read-only to everyone).
fn read_only_dir(dir: &Path) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let ro = dir.join("ro");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    if std::fs::write(ro.join("probe"), b"").is_ok() {
        return PathBuf::from("/sys");
    }
    ro
}

#[test]
fn unwritable_output_is_bad_input_before_any_cell_runs() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"").unwrap();
    let ro = read_only_dir(dir.path());
    for out in [file.clone(), file.join("below"), ro.clone()] {
        // With the fault log on, a written file would show as a point.
        let o = run(&out, &[], &[(FAULT_ENV, "log")]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", out.display());
        assert!(err.contains(&*out.to_string_lossy()), "{err}");
        assert!(err.contains("output directory"), "{err}");
        assert!(points(&err).is_empty(), "nothing written: {err}");
        assert_eq!(err.lines().count(), 1, "one line: {err}");
    }
    assert_eq!(std::fs::read(&file).unwrap(), b"");
}

#[cfg(target_os = "linux")]
#[test]
fn a_second_run_of_the_same_shard_is_refused_naming_the_first() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // The first run stops itself (SIGSTOP) in the middle of its first
    // chunk: certainly running, holding its lock.
    let mut first = Command::new(env!("CARGO_BIN_EXE_evsweep"))
        .args(["run", &spec(), "--out"])
        .arg(&out)
        .args(["--quiet", "--threads", "1", "--chunk-cells", "1"])
        .current_dir(root())
        .env(FAULT_ENV, "6:SIGSTOP")
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let pid = first.id();
    let stopped = || {
        std::fs::read_to_string(format!("/proc/{pid}/stat"))
            .ok()
            .and_then(|s| {
                s.rsplit(')')
                    .next()
                    .map(|r| r.trim_start().starts_with('T'))
            })
            .unwrap_or(false)
    };
    // Bounded: a run that ends or never stops fails here instead of hanging.
    let t0 = std::time::Instant::now();
    while !stopped() {
        if let Some(status) = first.try_wait().unwrap() {
            panic!("the first run ended ({status:?}) before its fault stopped it");
        }
        if t0.elapsed() > std::time::Duration::from_secs(300) {
            let _ = first.kill();
            panic!("the first run did not stop itself within 300 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let second = run(&out, &[], &[]);
    let err = stderr(&second);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert!(err.contains(&format!("pid {pid}")), "{err}");
    assert!(err.contains("another evsweep"), "{err}");
    // SAFETY: kill(2) on our own child.
    unsafe {
        libc::kill(pid as i32, libc::SIGCONT);
    }
    let o = first.wait_with_output().unwrap();
    assert!(o.status.success(), "{:?}", o.status);
    let clean = dir.path().join("clean");
    assert_ok(&run(&clean, &[], &[]), "clean");
    assert_same_dataset(&out, &clean, "first run after the refusal");
    // A --resume of a finished shard is refused too while it runs; once
    // it has ended the lock is free again.
    assert_ok(&run(&out, &["--resume"], &[]), "lock released");
}

#[test]
fn damaged_manifest_and_part_files_on_resume() {
    let dir = tempfile::tempdir().unwrap();
    let clean = dir.path().join("clean");
    assert_ok(&run(&clean, &[], &[]), "clean");
    let sweep = |out: &Path| out.join("fault");

    // A truncated manifest: --resume names it and refuses.
    let out = dir.path().join("m");
    copy_tree(&clean, &out, |_| true);
    let m = sweep(&out).join("manifest.json");
    let text = std::fs::read(&m).unwrap();
    std::fs::write(&m, &text[..text.len() / 2]).unwrap();
    let o = run(&out, &["--resume"], &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&*m.to_string_lossy()) && err.contains("damaged"),
        "{err}"
    );
    assert!(err.contains("without --resume"), "{err}");
    // Without --resume the shard starts over and replaces it.
    assert_ok(&run(&out, &[], &[]), "fresh run over a damaged manifest");
    assert_same_dataset(&out, &clean, "after a damaged manifest");

    // A truncated, a grown and a missing part file: exactly their chunks
    // are rerun, and the user is told which file.
    let out = dir.path().join("p");
    copy_tree(&clean, &out, |_| true);
    let ts = sweep(&out).join("timeseries/vehicle=small_truck/part-0of1-000005.parquet");
    let data = std::fs::read(&ts).unwrap();
    std::fs::write(&ts, &data[..data.len() - 100]).unwrap();
    let sum = sweep(&out).join("summary/vehicle=small_car/part-0of1-000002.parquet");
    let mut grown = std::fs::read(&sum).unwrap();
    grown.extend_from_slice(b"garbage");
    std::fs::write(&sum, grown).unwrap();
    let cells = sweep(&out).join("cells/part-0of1-000007.parquet");
    std::fs::remove_file(&cells).unwrap();
    let before = tree(&out);
    let o = run(&out, &["--resume"], &[(FAULT_ENV, "log")]);
    assert_ok(&o, "resume over damaged parts");
    let err = stderr(&o);
    assert!(
        err.contains(&*ts.to_string_lossy()) && err.contains("chunk 5 was run again"),
        "{err}"
    );
    assert!(
        err.contains(&*sum.to_string_lossy()) && err.contains("chunk 2 was run again"),
        "{err}"
    );
    assert!(
        err.contains("chunk 7 has 2 files, the manifest recorded 3"),
        "{err}"
    );
    assert_same_dataset(&out, &clean, "after damaged parts");
    // Only those three chunks were written again (3 files each), and the
    // manifest after each and at the start and end.
    let written: Vec<String> = points(&err)
        .into_iter()
        .filter(|(op, p)| op == "rename" && p.ends_with(".parquet"))
        .map(|(_, p)| p)
        .collect();
    assert_eq!(written.len(), 9, "{written:?}");
    for c in ["000002", "000005", "000007"] {
        assert_eq!(
            written.iter().filter(|p| p.contains(c)).count(),
            3,
            "{written:?}"
        );
    }
    let after = tree(&out);
    for (rel, bytes) in &before {
        if rel.extension().is_some_and(|e| e == "parquet")
            && !["000002", "000005", "000007"]
                .iter()
                .any(|c| rel.to_string_lossy().contains(c))
        {
            assert_eq!(after.get(rel), Some(bytes), "{} untouched", rel.display());
        }
    }
}

#[test]
fn sigint_and_sigterm_stop_between_chunks_and_resume_completes() {
    let dir = tempfile::tempdir().unwrap();
    let clean = dir.path().join("clean");
    assert_ok(&run(&clean, &[], &[]), "clean");
    // Point 6 falls in chunk 0's files (points 1-4 are the opening manifest).
    for (signal, code) in [("SIGINT", 130), ("SIGTERM", 143)] {
        let out = dir.path().join(signal);
        let o = run(&out, &[], &[(FAULT_ENV, &format!("6:{signal}"))]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(code), "{err}");
        assert!(err.contains(&format!("interrupted by {signal}")), "{err}");
        assert!(err.contains("--resume"), "{err}");
        let m: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("fault/manifest.json")).unwrap())
                .unwrap();
        let shard = &m["shards"]["0/1"];
        assert_eq!(shard["status"], "interrupted");
        // The chunk in progress was finished; no other was started.
        let done: Vec<&String> = shard["chunks_done"].as_object().unwrap().keys().collect();
        assert_eq!(done, ["0"], "{shard}");
        assert!(err.contains("1 of 8 chunks"), "{err}");
        // Chunk 0 (one cell) is in every table, nothing else.
        assert_eq!(rows(&out.join("fault"), "summary").len(), 1);
        assert_eq!(rows(&out.join("fault"), "cells").len(), 1);
        assert!(!rows(&out.join("fault"), "timeseries").is_empty());
        assert_ok(&run(&out, &["--resume"], &[]), "resume");
        assert_same_dataset(&out, &clean, signal);
    }
}
