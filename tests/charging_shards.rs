//! `evsweep charging --shard k/n`, `--merge` and `--resume` (MODEL.md
//! §15.7): two shards and the merge give the unsharded run's demand
//! tables and summary byte for byte and its vehicles and sessions row for
//! row; a run aborted at a write of a chunk, or of the reduce step,
//! resumes to the same bytes; bad shard arguments exit 2.

use crate::charging_cli::{files, spec};
use crate::common::evsweep;
use arrow_array::{
    Array, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray,
    TimestampMillisecondArray, UInt64Array,
};
use evsweep::output::{fault::FAULT_ENV, read_table};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The worked example with two strategies (`smart` is placed in the
/// reduce step, over the whole fleet).
fn small_spec(dir: &Path) -> PathBuf {
    let s = spec(dir, "");
    let text = std::fs::read_to_string(&s).unwrap();
    let from = "strategy = [\"immediate\", \"balanced\", \"window\", \"smart\"]";
    assert!(text.contains(from));
    std::fs::write(
        &s,
        text.replace(from, "strategy = [\"immediate\", \"smart\"]"),
    )
    .unwrap();
    s
}

fn charging(dir: &Path, spec: &Path, out: &str, extra: &[&str], fault: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_evsweep"));
    c.args(["charging", spec.to_str().unwrap(), "--out", out])
        .args(["--vehicles-per-class", "2", "--threads", "2", "--quiet"])
        .args(extra)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "0")
        .env_remove(FAULT_ENV);
    if let Some(f) = fault {
        c.env(FAULT_ENV, f);
    }
    c.output().expect("binary runs")
}

/// The binary with exactly `args` in `dir` (no fault, no backtrace).
fn evsweep_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_evsweep"))
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "0")
        .env_remove(FAULT_ENV)
        .output()
        .expect("binary runs")
}

fn ok(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: {:?}\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every row of a table as text (floats by their bits), sorted: the
/// table's content whatever files hold it.
fn rows(root: &Path, table: &str) -> Vec<String> {
    let mut out = Vec::new();
    for b in read_table(root, table).unwrap() {
        for i in 0..b.num_rows() {
            out.push(row(&b, i));
        }
    }
    out.sort();
    out
}

fn row(b: &RecordBatch, i: usize) -> String {
    let mut s = String::new();
    for (f, c) in b.schema().fields().iter().zip(b.columns()) {
        let any = c.as_any();
        let v = if let Some(x) = any.downcast_ref::<Float64Array>() {
            format!("{:x}", x.value(i).to_bits())
        } else if let Some(x) = any.downcast_ref::<UInt64Array>() {
            x.value(i).to_string()
        } else if let Some(x) = any.downcast_ref::<StringArray>() {
            x.value(i).to_string()
        } else if let Some(x) = any.downcast_ref::<TimestampMillisecondArray>() {
            x.value(i).to_string()
        } else if let Some(x) = any.downcast_ref::<Int64Array>() {
            x.value(i).to_string()
        } else if let Some(x) = any.downcast_ref::<BooleanArray>() {
            x.value(i).to_string()
        } else {
            panic!("column {} of type {}", f.name(), c.data_type())
        };
        s.push_str(&format!("{}={v};", f.name()));
    }
    s
}

/// The run's files that must be byte-identical: every table file and
/// summary.json (manifests hold times, the lock file is empty).
fn data_files(root: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    files(root)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "parquet") || p.ends_with("summary.json"))
        .map(|p| {
            (
                p.strip_prefix(root).unwrap().to_path_buf(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

fn run_dir(tmp: &Path, out: &str) -> PathBuf {
    tmp.join(out).join("charging/germany-2030")
}

#[test]
fn two_shards_and_the_merge_equal_the_unsharded_run() {
    let tmp = tempfile::tempdir().unwrap();
    let s = small_spec(tmp.path());
    ok(&charging(tmp.path(), &s, "one", &[], None), "unsharded");
    ok(
        &charging(tmp.path(), &s, "two", &["--shard", "0/2"], None),
        "shard 0/2",
    );
    // The merge refuses while a shard is missing, naming it.
    let o = charging(tmp.path(), &s, "two", &["--merge"], None);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("1/2"), "{err}");
    assert!(!run_dir(tmp.path(), "two").join("summary.json").exists());
    ok(
        &charging(tmp.path(), &s, "two", &["--shard", "1/2"], None),
        "shard 1/2",
    );
    // The merge reads the shards' own --vehicles-per-class (issue 26):
    // not repeated here, and still the unsharded run's bytes below.
    let merge = evsweep_in(
        tmp.path(),
        &[
            "charging",
            s.to_str().unwrap(),
            "--out",
            "two",
            "--merge",
            "--quiet",
        ],
    );
    ok(&merge, "merge without --vehicles-per-class");
    let (a, b) = (run_dir(tmp.path(), "one"), run_dir(tmp.path(), "two"));

    // The reduce step's tables and the summary: byte for byte.
    let pick = |root: &Path| -> Vec<(PathBuf, Vec<u8>)> {
        data_files(root)
            .into_iter()
            .filter(|(p, _)| {
                p.starts_with("demand")
                    || p.starts_with("demand_hourly")
                    || p.ends_with("summary.json")
            })
            .collect()
    };
    let (fa, fb) = (pick(&a), pick(&b));
    assert_eq!(
        fa.len(),
        2 * 2 * 2 + 1,
        "2 strategies × 2 classes × 2 tables"
    );
    for ((pa, da), (pb, db)) in fa.iter().zip(&fb) {
        assert_eq!(pa, pb);
        assert!(da == db, "{} differs sharded", pa.display());
    }
    // The shards' own tables: the same rows in other part files.
    for t in ["vehicles", "sessions"] {
        let (ra, rb) = (rows(&a, t), rows(&b, t));
        assert!(ra.len() >= 8, "{t}: {}", ra.len());
        assert_eq!(ra, rb, "{t}");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["vehicle_years"], 8);
}

#[test]
fn a_run_aborted_in_a_chunk_or_in_the_reduce_step_resumes_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let s = small_spec(tmp.path());
    // A clean run that logs its fault points.
    let o = charging(tmp.path(), &s, "clean", &[], Some("log"));
    ok(&o, "clean");
    let want = data_files(&run_dir(tmp.path(), "clean"));
    let log = String::from_utf8_lossy(&o.stderr).to_string();
    let points: Vec<(u64, String, String)> = log
        .lines()
        .filter_map(|l| {
            let mut w = l.strip_prefix("evsweep-fault-point ")?.splitn(3, ' ');
            Some((w.next()?.parse().ok()?, w.next()?.into(), w.next()?.into()))
        })
        .collect();
    let at = |op: &str, path: &str| {
        points
            .iter()
            .find(|p| p.1 == op && p.2.contains(path))
            .unwrap_or_else(|| panic!("no {op} of {path} in {points:?}"))
            .0
    };
    // Half-written: a partial table of the second chunk (the `smart`
    // scenario); renamed but not yet synced: a table of the reduce step.
    let cases = [
        ("chunk", at("write", "partials/sums/strategy=smart")),
        ("reduce", at("rename", "demand_hourly/strategy=smart")),
    ];
    for (what, n) in cases {
        let out = format!("crash-{what}");
        let o = charging(tmp.path(), &s, &out, &[], Some(&n.to_string()));
        assert!(
            !o.status.success(),
            "{what}: the fault at point {n} did not stop the run"
        );
        assert!(!run_dir(tmp.path(), &out).join("summary.json").exists());
        ok(&charging(tmp.path(), &s, &out, &["--resume"], None), what);
        let got = data_files(&run_dir(tmp.path(), &out));
        assert_eq!(got.len(), want.len(), "{what}");
        for ((pa, da), (pb, db)) in want.iter().zip(&got) {
            assert_eq!(pa, pb, "{what}");
            assert!(da == db, "{what}: {} differs after resume", pa.display());
        }
    }
}

#[test]
fn bad_shard_arguments_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let s = small_spec(tmp.path());
    for bad in ["2/2", "0/0", "x/2", "1"] {
        let o = evsweep(
            tmp.path(),
            &[
                "charging",
                s.to_str().unwrap(),
                "--out",
                "x",
                "--shard",
                bad,
            ],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad}: {err}");
        assert!(err.contains("shard"), "{bad}: {err}");
    }
    // --merge with nothing to merge, and --merge beside --shard.
    let o = evsweep(
        tmp.path(),
        &["charging", s.to_str().unwrap(), "--out", "x", "--merge"],
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = evsweep(
        tmp.path(),
        &["charging", s.to_str().unwrap(), "--merge", "--shard", "0/2"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(!tmp
        .path()
        .join("x")
        .join("charging")
        .join("germany-2030")
        .join("vehicles")
        .exists());
}

/// A peak whose standard error exceeds it is warned of, once per scenario
/// and class where the summary says so (5 vehicles per class: the cars'
/// peak ± more than itself), on stderr and in `summary.json`.
#[test]
fn a_peak_with_a_larger_standard_error_is_warned_of() {
    let tmp = tempfile::tempdir().unwrap();
    let s = small_spec(tmp.path());
    let o = evsweep_in(
        tmp.path(),
        &[
            "charging",
            s.to_str().unwrap(),
            "--out",
            "se",
            "--vehicles-per-class",
            "5",
            "--threads",
            "2",
            "--quiet",
        ],
    );
    ok(&o, "5 per class");
    let err = String::from_utf8_lossy(&o.stderr);
    let warned = err.lines().filter(|l| l.contains("standard error")).count();
    let summary: serde_json::Value = serde_json::from_slice(
        &std::fs::read(run_dir(tmp.path(), "se").join("summary.json")).unwrap(),
    )
    .unwrap();
    let mut wide = 0;
    for sc in summary["scenarios"].as_array().unwrap() {
        for c in sc["classes"].as_array().unwrap() {
            let (se, peak) = (c["peak_se_mw"].as_f64(), c["peak_mw"].as_f64());
            wide += usize::from(matches!((se, peak), (Some(se), Some(p)) if se > p));
        }
    }
    assert!(wide >= 1, "{summary}");
    assert_eq!(warned, wide, "{err}");
    let in_json = summary["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| w.as_str().is_some_and(|w| w.contains("standard error")))
        .count();
    assert_eq!(in_json, wide);
}
