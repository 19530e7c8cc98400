//! Sampled sweeps end to end: the design is the same on any number of
//! threads and shards and after `--resume`; `evsweep sensitivity` reads it
//! back; bad input is exit code 2.

use crate::common::{evsweep, root};
use crate::sweep_cli::{rows, run_ok};
use arrow_array::cast::AsArray;
use evsweep::output::read_table;
use std::path::Path;

/// 2 terrains × N·(k+2) = 2 × 4 × 5 = 40 trips of one NEDC each.
const SPEC: &str = r#"name = "gsa"
seed = 5
[base]
cycle = "nedc"
[axes]
terrain = ["flat", "hilly"]
[sample]
method = "sobol"
n = 4
indices = true
[sample.parameters]
"vehicle.mass.payload_kg" = { uniform = [0, 400] }
"vehicle.body.drag_coefficient" = { uniform = [0.9, 1.1], relative = true }
season = { choice = ["summer", "winter"] }
"#;

fn write_spec(dir: &Path, text: &str) -> String {
    let p = dir.join("gsa.toml");
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn run(spec: &str, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "run",
        spec,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--chunk-cells",
        "8",
    ];
    args.extend_from_slice(extra);
    run_ok(&root(), &args);
}

#[test]
fn sampled_design_is_the_same_on_threads_shards_and_resume() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), SPEC);
    let d = |n: &str| dir.path().join(n);
    run(&spec, &d("t1"), &["--threads", "1"]);
    run(&spec, &d("t2"), &["--threads", "2"]);
    run(&spec, &d("sh"), &["--shard", "0/2"]);
    run(&spec, &d("sh"), &["--shard", "1/2"]);
    // Resume: forget chunks 1 and 3 and their files, then finish the run.
    run(&spec, &d("re"), &["--threads", "1"]);
    let manifest = d("re/gsa/manifest.json");
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest).unwrap()).unwrap();
    // chunks_done maps each chunk to its record (manifest schema 2).
    m["shards"]["0/1"]["chunks_done"]
        .as_object_mut()
        .unwrap()
        .retain(|k, _| ["0", "2", "4"].contains(&k.as_str()));
    m["shards"]["0/1"]["status"] = serde_json::json!("running");
    std::fs::write(&manifest, serde_json::to_string(&m).unwrap()).unwrap();
    let mut removed = 0;
    let mut stack = vec![d("re/gsa")];
    while let Some(p) = stack.pop() {
        for e in std::fs::read_dir(&p).unwrap().flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            if e.path().is_dir() {
                stack.push(e.path());
            } else if name.starts_with("part-0of1-000001") || name.starts_with("part-0of1-000003") {
                std::fs::remove_file(e.path()).unwrap();
                removed += 1;
            }
        }
    }
    assert!(removed >= 2, "{removed} files removed");
    run(&spec, &d("re"), &["--resume"]);

    let cells = rows(&d("t1/gsa"), "cells");
    assert_eq!(cells.len(), 40);
    for other in ["t2", "sh", "re"] {
        for table in ["cells", "summary"] {
            assert_eq!(
                rows(&d("t1/gsa"), table),
                rows(&d(&format!("{other}/gsa")), table),
                "{table}: {other}"
            );
        }
    }
    // The design columns are in the cells table: rows 0..20 per terrain, A/AB/B.
    let text: Vec<String> = cells.values().flatten().cloned().collect();
    for want in [
        "sample_matrix=A",
        "sample_matrix=AB",
        "sample_matrix=B",
        "sample_row=19",
        "sample_column=2",
    ] {
        assert!(text.iter().any(|t| t == want), "{want}");
    }

    // Indices: mass depends on the payload alone, so the total index of
    // c_w and of the season is exactly 0 (f_AB(i) = f_A row by row).
    let out = evsweep(
        &root(),
        &[
            "sensitivity",
            d("t1/gsa").to_str().unwrap(),
            "--output",
            "mass_kg",
            "--output",
            "consumption_kwh_per_100km",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("terrain=flat · mass_kg"), "{stdout}");
    assert!(stdout.contains("sobol design, N = 4, k = 3"), "{stdout}");
    let batches = read_table(&d("t1/gsa"), "sensitivity").unwrap();
    let n: usize = batches.iter().map(|b| b.num_rows()).sum();
    assert_eq!(n, 2 * 2 * 3);
    for b in &batches {
        let col = |c: &str| b.column_by_name(c).unwrap().clone();
        let (output, param) = (col("output"), col("parameter"));
        let (st, lo, hi) = (col("st"), col("st_lo"), col("st_hi"));
        for r in 0..b.num_rows() {
            let o = output.as_string::<i32>().value(r);
            let p = param.as_string::<i32>().value(r);
            let f = |a: &arrow_array::ArrayRef| {
                a.as_primitive::<arrow_array::types::Float64Type>().value(r)
            };
            assert!(f(&lo) <= f(&st) && f(&st) <= f(&hi));
            if o == "mass_kg" && p != "vehicle.mass.payload_kg" {
                assert_eq!((f(&st), f(&lo), f(&hi)), (0.0, 0.0, 0.0), "{p}");
            }
            if o == "mass_kg" && p == "vehicle.mass.payload_kg" {
                assert!(f(&st) > 0.5, "{}", f(&st));
            }
        }
    }
    // A grid axis left out of --by, or a column that is not there: exit 2.
    let sweep = d("t1/gsa").display().to_string();
    for args in [vec!["--by", "season"], vec!["--output", "no_such_column"]] {
        let mut a = vec!["sensitivity", sweep.as_str()];
        a.extend(args);
        let out = evsweep(&root(), &a);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn bad_sample_specs_exit_2_and_expand_shows_the_design() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), &SPEC.replace("n = 4", "n = 6"));
    let out = evsweep(
        &root(),
        &["run", &spec, "--out", dir.path().to_str().unwrap()],
    );
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("gsa.toml:9:5: sample.n: 6 is not a power of two"),
        "{e}"
    );
    assert!(
        !dir.path().join("gsa").exists(),
        "a bad spec never starts a run"
    );

    let spec = write_spec(dir.path(), SPEC);
    let out = evsweep(&root(), &["expand", &spec]);
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("sample: sobol n = 4 seed = 5; Saltelli scheme A, B, AB(i): N·(k+2) = 4 × 5 = 20 rows per grid cell"), "{s}");
    assert!(s.contains("grid: 40 cells (2 × 20 sample rows)"), "{s}");
    assert!(s.contains("choice [summer, winter]"), "{s}");
    assert!(
        s.contains("uniform [0.9, 1.1] × the vehicle's value"),
        "{s}"
    );
}

/// A Morris design end to end: the mass of a trip is the payload plus
/// constants, so every elementary effect of the payload is its whole range
/// (400 kg per unit step), μ* = μ = 400 and σ = 0, and c_w's are all 0.
#[test]
fn morris_screening_of_the_mass() {
    let dir = tempfile::tempdir().unwrap();
    let text = SPEC
        .replace(
            "method = \"sobol\"\nn = 4\nindices = true",
            "method = \"morris\"\nn = 3\nlevels = 4",
        )
        .replace("terrain = [\"flat\", \"hilly\"]", "terrain = [\"flat\"]");
    let spec = write_spec(dir.path(), &text);
    run(&spec, dir.path(), &[]);
    let sweep = dir.path().join("gsa").display().to_string();
    let out = evsweep(&root(), &["sensitivity", &sweep, "--output", "mass_kg"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("mu*"));
    let batches = read_table(Path::new(&sweep), "sensitivity").unwrap();
    let b = &batches[0];
    assert_eq!(b.num_rows(), 3);
    let f = |c: &str, r: usize| {
        b.column_by_name(c)
            .unwrap()
            .as_primitive::<arrow_array::types::Float64Type>()
            .value(r)
    };
    let params = b.column_by_name("parameter").unwrap();
    for r in 0..3 {
        let p = params.as_string::<i32>().value(r);
        let (mu, star, sigma) = (f("mu", r), f("mu_star", r), f("sigma", r));
        if p == "vehicle.mass.payload_kg" {
            assert!(
                (mu - 400.0).abs() < 1e-9 && (star - 400.0).abs() < 1e-9,
                "{mu} {star}"
            );
            assert!(sigma < 1e-9, "{sigma}");
        } else {
            assert_eq!((mu, star, sigma), (0.0, 0.0, 0.0), "{p}");
        }
    }
}

/// The f64 column `c` of the one file `<sweep>/sensitivity/<file>`.
fn sensitivity_column(sweep: &Path, file: &str, c: &str) -> Vec<f64> {
    use arrow_array::types::{Float64Type, Int64Type};
    let f = std::fs::File::open(sweep.join("sensitivity").join(file)).unwrap();
    let r = parquet::arrow::arrow_reader::ParquetRecordBatchReader::try_new(f, 1024).unwrap();
    let mut out = Vec::new();
    for b in r {
        let col = b.unwrap().column_by_name(c).unwrap().clone();
        match col.data_type() {
            arrow_schema::DataType::Int64 => out.extend(
                col.as_primitive::<Int64Type>()
                    .values()
                    .iter()
                    .map(|v| *v as f64),
            ),
            _ => out.extend(col.as_primitive::<Float64Type>().values().iter().copied()),
        }
    }
    out
}

/// `--target-ci` on a study at N = 4 runs the rows of N = 8 only (one
/// extension round, stopped by the budget before the target) and ends with
/// the very indices of the same study run at N = 8 from the start: the
/// cells have the same ids, the outputs the same rows, the bootstrap the
/// same seed. Then an analysis without a target reads the round too, and
/// a second `--target-ci` simulates nothing.
#[test]
fn target_ci_extends_the_design_to_the_whole_design_at_2n() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), SPEC);
    let (small, whole) = (dir.path().join("small"), dir.path().join("whole"));
    run(&spec, &small, &[]);
    let spec8 = write_spec(dir.path(), &SPEC.replace("n = 4", "n = 8"));
    run(&spec8, &whole, &[]);
    let (small, whole) = (small.join("gsa"), whole.join("gsa"));
    let common = ["--output", "consumption_kwh_per_100km", "--resamples", "50"];
    let analyse = |sweep: &Path, target: bool| {
        let mut args = vec!["sensitivity", sweep.to_str().unwrap()];
        args.extend(common);
        if target {
            // 2 terrains × 8 × 5 = 80 cells at N = 8; 160 at N = 16 pass the budget.
            args.extend(["--target-ci", "0.001", "--max-cells", "100"]);
        }
        evsweep(&root(), &args)
    };
    let out = analyse(&small, true);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("NOT converged: the budget stopped it at N = 8 (80 cells)"),
        "{stderr}"
    );
    assert!(stderr.contains("N = 16 would need 160 cells, more than --max-cells 100"));
    assert!(
        stderr.contains("extending to N = 8: 40 new cells"),
        "{stderr}"
    );
    assert!(stdout.contains("sobol design, N = 8, k = 3"), "{stdout}");
    // The history: N = 4 (held), N = 8 (extended).
    assert_eq!(
        sensitivity_column(&small, "convergence.parquet", "n"),
        [4.0, 8.0]
    );
    assert_eq!(
        sensitivity_column(&small, "convergence.parquet", "cells"),
        [40.0, 80.0]
    );
    let round = small.join("extension/gsa-n8");
    assert!(small.join("extension/gsa-n8.toml").is_file());

    // The cells: base ∪ round = the whole design's, id for id.
    let mut ids: Vec<String> = rows(&small, "summary").into_keys().collect();
    ids.extend(rows(&round, "summary").into_keys());
    ids.sort();
    let want: Vec<String> = rows(&whole, "summary").into_keys().collect();
    assert_eq!(ids, want);
    assert_eq!(ids.len(), 80);

    assert!(analyse(&whole, false).status.success());
    for c in ["s1", "s1_lo", "s1_hi", "st", "st_lo", "st_hi", "n"] {
        let (a, b) = (
            sensitivity_column(&small, "indices.parquet", c),
            sensitivity_column(&whole, "indices.parquet", c),
        );
        assert_eq!(a, b, "{c}");
        assert_eq!(a.len(), 2 * 3);
    }

    // Without a target: the analysis reads the round (N = 8).
    let out = analyse(&small, false);
    assert!(String::from_utf8_lossy(&out.stdout).contains("N = 8, k = 3"));
    // Again with the target: the round is complete, nothing is simulated.
    let out = analyse(&small, true);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("extending"), "{stderr}");
    assert!(stderr.contains("NOT converged"), "{stderr}");
}

/// `[sample.groups]`: the design swaps whole groups (N·(G+2) rows) and
/// the indices are per group; a parameter in no group is one of its own.
/// The mass depends on the payload alone, so the group holding it has
/// ST > 0.5 and the other group exactly 0.
#[test]
fn grouped_indices_are_per_group() {
    let dir = tempfile::tempdir().unwrap();
    let text = SPEC.replace("terrain = [\"flat\", \"hilly\"]", "terrain = [\"flat\"]")
        + "[sample.groups]\nweather = [\"season\", \"vehicle.body.drag_coefficient\"]\n";
    let spec = write_spec(dir.path(), &text);
    let out = evsweep(&root(), &["expand", &spec]);
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("N·(k+2) = 4 × 4 = 16 rows"), "{s}");
    assert!(s.contains("2 groups"), "{s}");
    run(&spec, dir.path(), &[]);
    let sweep = dir.path().join("gsa");
    let out = evsweep(
        &root(),
        &[
            "sensitivity",
            sweep.to_str().unwrap(),
            "--output",
            "mass_kg",
        ],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    assert!(stdout.contains("k = 3 in 2 groups"), "{stdout}");
    let st = sensitivity_column(&sweep, "indices.parquet", "st");
    // Groups in order of first appearance: the payload, then `weather`.
    assert_eq!(st.len(), 2);
    assert!(st[0] > 0.5, "{st:?}");
    assert_eq!(st[1], 0.0);
    // A member that is not sampled: exit 2, naming the group and the allowed paths.
    let bad = write_spec(
        dir.path(),
        &(SPEC.to_string() + "[sample.groups]\nx = [\"vehicle.mass.driver_kg\"]\n"),
    );
    let out = evsweep(&root(), &["expand", &bad]);
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("sample.groups.\"x\": `vehicle.mass.driver_kg` is not a sampled parameter"),
        "{e}"
    );
}

/// A constant output (a BEV's tank-to-wheel GHG is 0 on every trip) gets
/// a note per group and no rows instead of indices of 0/0; every S1 above
/// 1 and every interval wider than 1 in the table gets one warning line.
#[test]
fn constant_outputs_are_skipped_and_doubtful_indices_warned() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), SPEC);
    run(&spec, dir.path(), &[]);
    let sweep = dir.path().join("gsa");
    let out = evsweep(
        &root(),
        &[
            "sensitivity",
            sweep.to_str().unwrap(),
            "--output",
            "consumption_kwh_per_100km",
            "--output",
            "ghg_ttw_g_per_km",
            "--quiet",
        ],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let notes: Vec<&str> = err.lines().filter(|l| l.contains("is constant")).collect();
    // One per terrain group.
    assert_eq!(notes.len(), 2, "{err}");
    assert!(
        notes.iter().all(|l| l.contains("ghg_ttw_g_per_km")),
        "{err}"
    );
    let batches = read_table(&sweep, "sensitivity").unwrap();
    let mut doubtful = 0;
    let mut rows = 0;
    for b in &batches {
        let col = |c: &str| b.column_by_name(c).unwrap().clone();
        let output = col("output");
        let f = |c: &str, r: usize| {
            col(c)
                .as_primitive::<arrow_array::types::Float64Type>()
                .value(r)
        };
        for r in 0..b.num_rows() {
            rows += 1;
            assert_eq!(
                output.as_string::<i32>().value(r),
                "consumption_kwh_per_100km"
            );
            doubtful += usize::from(f("s1", r) > 1.0);
            doubtful += usize::from(f("s1_hi", r) - f("s1_lo", r) > 1.0);
            doubtful += usize::from(f("st_hi", r) - f("st_lo", r) > 1.0);
        }
    }
    // 2 terrains × 3 parameters of the one varying output.
    assert_eq!(rows, 2 * 3);
    let warnings = err.lines().filter(|l| l.contains("warning:")).count();
    assert_eq!(warnings, doubtful, "{err}");
}
