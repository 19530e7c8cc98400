//! `evsweep run` and `expand` end to end: the paper sweep read back, and
//! determinism across threads and shards (crashes: `faults_cli`).

use crate::common::{evsweep, root};
use arrow_array::{cast::AsArray, Array, RecordBatch};
use arrow_schema::DataType;
use evsweep::output::read_table;
use std::collections::BTreeMap;
use std::path::Path;

/// One column value as text (exact: floats by their bits' shortest repr).
fn cell_text(col: &dyn Array, i: usize) -> String {
    if col.is_null(i) {
        return "null".into();
    }
    match col.data_type() {
        DataType::Float64 => format!(
            "{:?}",
            col.as_primitive::<arrow_array::types::Float64Type>()
                .value(i)
        ),
        DataType::Float32 => format!(
            "{:?}",
            col.as_primitive::<arrow_array::types::Float32Type>()
                .value(i)
        ),
        DataType::UInt64 => col
            .as_primitive::<arrow_array::types::UInt64Type>()
            .value(i)
            .to_string(),
        DataType::UInt32 => col
            .as_primitive::<arrow_array::types::UInt32Type>()
            .value(i)
            .to_string(),
        DataType::Int64 => col
            .as_primitive::<arrow_array::types::Int64Type>()
            .value(i)
            .to_string(),
        DataType::Boolean => col.as_boolean().value(i).to_string(),
        DataType::Utf8 => col.as_string::<i32>().value(i).to_string(),
        DataType::Dictionary(_, _) => {
            let d = col.as_dictionary::<arrow_array::types::Int32Type>();
            let k = d.keys().value(i) as usize;
            d.values().as_string::<i32>().value(k).to_string()
        }
        other => panic!("unexpected column type {other:?}"),
    }
}

/// A table as rows keyed by cell id (and step), each row `column=value` sorted by column.
pub fn rows(root: &Path, table: &str) -> BTreeMap<String, Vec<String>> {
    let mut out = BTreeMap::new();
    for b in read_table(root, table).unwrap() {
        add_rows(&b, &mut out);
    }
    out
}

fn add_rows(b: &RecordBatch, out: &mut BTreeMap<String, Vec<String>>) {
    let schema = b.schema();
    let id = schema.index_of("cell_id").unwrap();
    let step = schema.index_of("step").ok();
    for i in 0..b.num_rows() {
        let mut key = cell_text(b.column(id).as_ref(), i);
        if let Some(s) = step {
            key = format!("{key}/{:08}", cell_text(b.column(s).as_ref(), i));
        }
        let mut row: Vec<String> = schema
            .fields()
            .iter()
            .enumerate()
            .map(|(c, f)| format!("{}={}", f.name(), cell_text(b.column(c).as_ref(), i)))
            .collect();
        row.sort();
        assert!(
            out.insert(key.clone(), row).is_none(),
            "duplicate row {key}"
        );
    }
}

/// Runs the binary in `dir`; panics with its stderr unless it succeeds.
pub fn run_ok(dir: &Path, args: &[&str]) -> std::process::Output {
    let out = evsweep(dir, args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn paper_sweep_reads_back_with_units_and_partitions() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let spec = root().join("sweeps/paper-2021.toml");
    let run = run_ok(
        &root(),
        &[
            "run",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
    );
    // The 2021 model has no cabin heating: one line names the cold cells,
    // winter (January, 0.9 °C) and transition (October, 9.4 °C, DWD
    // normals) below 10 °C, summer (July, 18.3 °C) not: 2 × 12 of 36.
    let err = String::from_utf8_lossy(&run.stderr);
    let notes: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("without cabin heating"))
        .collect();
    assert_eq!(notes.len(), 1, "{err}");
    assert!(notes[0].contains("24 of 36 cells"), "{}", notes[0]);
    let sweep = out.join("paper-2021");
    let summary = read_table(&sweep, "summary").unwrap();
    let n: usize = summary.iter().map(|b| b.num_rows()).sum();
    assert_eq!(n, 36);
    // Time-series rows = the sum of the trips' steps.
    let mut steps = 0u64;
    for b in &summary {
        let s = b
            .column(b.schema().index_of("steps").unwrap())
            .as_primitive::<arrow_array::types::UInt64Type>()
            .clone();
        steps += s.values().iter().sum::<u64>();
        let st = b.schema().index_of("cell_status").unwrap();
        // Every row names the model it was computed with (the spec's
        // variant, the presets' component set).
        let mv = b.schema().index_of("model_variant").unwrap();
        let cs = b.schema().index_of("component_set").unwrap();
        for i in 0..b.num_rows() {
            assert_eq!(cell_text(b.column(st).as_ref(), i), "ok");
            assert_eq!(cell_text(b.column(mv).as_ref(), i), "paper2021");
            assert_eq!(cell_text(b.column(cs).as_ref(), i), "paper2021");
        }
    }
    let ts: usize = read_table(&sweep, "timeseries")
        .unwrap()
        .iter()
        .map(|b| b.num_rows())
        .sum();
    assert_eq!(ts as u64, steps);
    // 2 × 3 × 3 × 2 trips: each driver's duration × 2 vehicles × 3 seasons × 2 terrains.
    assert_eq!(steps, 12 * (7080 + 5400 + 6286));
    // Partition directories as specified: vehicle=…/season=….
    for v in ["small_car", "small_truck"] {
        for s in ["summer", "transition", "winter"] {
            for table in ["summary", "timeseries"] {
                let d = sweep
                    .join(table)
                    .join(format!("vehicle={v}"))
                    .join(format!("season={s}"));
                assert!(d.is_dir(), "{}", d.display());
            }
        }
    }
    // Schema with units.
    let schema = summary[0].schema();
    for name in [
        "battery_energy_kwh",
        "consumption_kwh_per_100km",
        "range_km",
        "distance_km",
        "mean_ambient_c",
        "driver",
        "terrain",
        "vehicle",
        "season",
    ] {
        assert!(schema.index_of(name).is_ok(), "{name} missing");
    }
    let tsb = &read_table(&sweep, "timeseries").unwrap()[0];
    for name in [
        "speed_kmh",
        "battery_kw",
        "soc",
        "time_s",
        "f_air_n",
        "tire_c",
    ] {
        assert!(tsb.schema().index_of(name).is_ok(), "{name} missing");
    }
    assert_eq!(
        tsb.schema()
            .field_with_name("speed_kmh")
            .unwrap()
            .data_type(),
        &DataType::Float32
    );
    // The design matrix has one row per cell and every axis.
    let cells = rows(&sweep, "cells");
    assert_eq!(cells.len(), 36);
    assert!(cells
        .values()
        .next()
        .unwrap()
        .iter()
        .any(|c| c.starts_with("variant=")));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sweep.join("manifest.json")).unwrap())
            .unwrap();
    assert_eq!(manifest["cell_count"], 36);
    assert_eq!(manifest["shards"]["0/1"]["status"], "complete");
    assert_eq!(manifest["shards"]["0/1"]["cells_done"], 36);
}

#[test]
fn results_do_not_depend_on_threads_or_shards() {
    let dir = tempfile::tempdir().unwrap();
    let spec = root().join("tests/data/small-sweep.toml");
    let spec = spec.to_str().unwrap();
    let o = |name: &str| dir.path().join(name).display().to_string();
    run_ok(
        &root(),
        &[
            "run",
            spec,
            "--out",
            &o("t1"),
            "--threads",
            "1",
            "--quiet",
            "--chunk-cells",
            "5",
        ],
    );
    run_ok(
        &root(),
        &[
            "run",
            spec,
            "--out",
            &o("t2"),
            "--threads",
            "2",
            "--quiet",
            "--chunk-cells",
            "5",
        ],
    );
    // The three shards run at the same time into one root, as array jobs
    // on a shared filesystem do.
    let shards: Vec<std::process::Child> = (0..3)
        .map(|k| {
            std::process::Command::new(env!("CARGO_BIN_EXE_evsweep"))
                .args([
                    "run",
                    spec,
                    "--out",
                    &o("sh"),
                    "--shard",
                    &format!("{k}/3"),
                    "--quiet",
                    "--chunk-cells",
                    "5",
                    "--threads",
                    "1",
                ])
                .current_dir(root())
                .env("RUST_BACKTRACE", "0")
                .stderr(std::process::Stdio::piped())
                .spawn()
                .expect("binary starts")
        })
        .collect();
    for child in shards {
        let out = child.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    for table in ["summary", "timeseries", "cells"] {
        let a = rows(&dir.path().join("t1/small"), table);
        let b = rows(&dir.path().join("t2/small"), table);
        let c = rows(&dir.path().join("sh/small"), table);
        assert!(!a.is_empty());
        assert_eq!(a, b, "{table}: 1 vs 2 threads");
        assert_eq!(a, c, "{table}: single run vs union of 3 shards");
    }
    assert_eq!(rows(&dir.path().join("t1/small"), "summary").len(), 48);
    // `totals` sums exactly: the same figures, to the last digit, from one
    // run's files and from three shards' (other files, another order).
    for table in ["summary", "timeseries"] {
        let t = |d: &str| {
            let p = dir.path().join(d).join("small");
            crate::common::json(&evsweep(
                &root(),
                &["totals", p.to_str().unwrap(), "--table", table],
            ))["sums"]
                .clone()
        };
        let (one, sharded) = (t("t1"), t("sh"));
        assert!(one.as_object().is_some_and(|m| m.len() > 5), "{one}");
        assert_eq!(one, sharded, "{table}");
    }
    // Each shard keeps its own manifest.
    for k in 0..3 {
        assert!(dir
            .path()
            .join(format!("sh/small/manifest.{k}of3.json"))
            .exists());
    }
}

#[test]
fn bad_specs_exit_2_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir_all(d.join("cycles")).unwrap();
    let ok =
        "name = \"t\"\n[axes]\nvehicle = [\"small_car\", \"small_truck\"]\nseason = [\"summer\"]\n";
    let cases: Vec<(&str, String, &str)> = vec![
        ("syntax", "name = \"t\"\n[axes\nvehicle = 1\n".into(), "syntax.toml:2"),
        ("unknown-axis", format!("{ok}colour = [\"red\"]\n"), "colour"),
        ("unknown-path", format!("{ok}\"vehicle.motor.max_eficiency\" = [0.9]\n"), "vehicle.motor.max_efficiency"),
        ("wrong-type", format!("{ok}driver = [3]\n"), "driver"),
        ("empty-axis", format!("{ok}driver = []\n"), "empty"),
        ("step-zero", format!("{ok}\"vehicle.battery.capacity_kwh\" = {{ from = 40, to = 100, step = 0 }}\n"), "step"),
        ("step-sign", format!("{ok}\"vehicle.battery.capacity_kwh\" = {{ from = 40, to = 100, step = -10 }}\n"), "sign"),
        ("zip", format!("{ok}[[zip]]\n\"vehicle.mass.payload_kg\" = [0, 100]\n\"vehicle.battery.capacity_kwh\" = [40, 60, 80]\n"), "unequal"),
        ("partition", format!("{ok}[output]\npartition_by = [\"climate\"]\n"), "climate"),
        ("range-value", format!("{ok}\"vehicle.battery.capacity_kwh\" = [-5.0]\n"), "capacity_kwh"),
        ("efficiency", format!("{ok}\"vehicle.inverter.efficiency\" = [1.2]\n"), "inverter.efficiency"),
        ("cycle-file", format!("{ok}cycle = [\"missing.csv\"]\n"), "missing.csv"),
        ("preset", "name = \"t\"\n[axes]\nvehicle = [\"big_bus\"]\n".into(), "big_bus"),
        ("too-many", format!("{ok}\"vehicle.mass.payload_kg\" = {{ from = 0, to = 1000, step = 1 }}\n"), "max-cells"),
        ("duplicate", format!("{ok}[[zip]]\nseason = [\"winter\"]\nclimate = [\"madrid\"]\n"), "season"),
        ("top-level", format!("colour = 1\n{ok}"), "colour"),
        ("start-soc", format!("{ok}start_soc = [1.5]\n"), "start_soc"),
    ];
    for (name, text, needle) in &cases {
        let path = d.join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = evsweep(
            d,
            &[
                "run",
                path.to_str().unwrap(),
                "--max-cells",
                "1000",
                "--quiet",
            ],
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(needle),
            "{name}: expected '{needle}' in: {err}"
        );
        assert!(
            err.contains(&format!("{name}.toml")),
            "{name}: the message names the file: {err}"
        );
        // A bad spec never starts a run.
        assert!(!d.join("output/t").exists(), "{name} created output");
    }
    // An existing output of another spec is refused (exit 2) unless --force.
    let a = d.join("a.toml");
    std::fs::write(&a, ok).unwrap();
    let b = d.join("b.toml");
    std::fs::write(&b, ok.replace("[\"summer\"]", "[\"winter\"]")).unwrap();
    run_ok(d, &["run", a.to_str().unwrap(), "--quiet"]);
    let out = evsweep(d, &["run", b.to_str().unwrap(), "--quiet"]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    run_ok(d, &["run", b.to_str().unwrap(), "--quiet", "--force"]);
    let summary = rows(&d.join("output/t"), "summary");
    assert_eq!(summary.len(), 2);
    assert!(summary
        .values()
        .all(|r| r.iter().any(|c| c == "season=winter")));
    // --resume with nothing to resume, and a bad shard.
    let out = evsweep(
        d,
        &[
            "run",
            a.to_str().unwrap(),
            "--out",
            "elsewhere",
            "--resume",
            "--quiet",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    let out = evsweep(
        d,
        &["run", a.to_str().unwrap(), "--shard", "3/3", "--quiet"],
    );
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn output_roots_of_unknown_schemes_exit_2_naming_the_allowed_ones() {
    let dir = tempfile::tempdir().unwrap();
    let spec = root().join("sweeps/paper-2021.toml");
    let spec = spec.to_str().unwrap();
    let out = evsweep(dir.path(), &["run", spec, "--out", "gs://b/x", "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("unsupported scheme `gs://`") && err.contains("s3://bucket/prefix"),
        "{err}"
    );
    // A file:// root is a local directory, as a plain path.
    let url = format!("file://{}", dir.path().join("o").display());
    let out = evsweep(dir.path(), &["run", spec, "--out", &url, "--quiet"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.path().join("o/paper-2021/manifest.json").is_file());
    // No file was written anywhere else.
    let entries = std::fs::read_dir(dir.path()).unwrap().count();
    assert_eq!(entries, 1);
}

#[test]
fn expand_shows_the_grid_without_running() {
    let out = evsweep(
        &root(),
        &["expand", "sweeps/technology.toml", "--first", "3"],
    );
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("3,240") || text.contains("3240"), "{text}");
}

#[test]
fn sweep_time_series_are_the_trips_records() {
    // Three trips of different lengths (aggressive 6286 s, passive 7080 s,
    // standard 5400 s), one cell per chunk on one thread: record buffers are
    // reused from cell to cell, a longer trip's for a shorter one. Every
    // step, and every 7 s (decimated as recorded).
    for every in [1u64, 7] {
        time_series_match_records(every);
    }
}

fn time_series_match_records(every: u64) {
    use evsweep::output::STEP_COLUMNS;
    use evsweep::run::{run, RunOptions};
    use evsweep::sim::record::StepRecord;
    use evsweep::sim::run_trip;
    use evsweep::sweep::{load_spec, Resolver};
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        r#"
name = "ts-records"
[base]
vehicle = "small_truck"
season = "winter"
terrain = "hilly"
heating = "auto"
[axes]
driver = ["aggressive", "passive", "standard"]
[output]
timeseries = {{ every_s = {every} }}
"#
    );
    let plan = load_spec(&text, "ts-records.toml", &root(), 1_000).unwrap();
    let opts = RunOptions {
        out: dir.path().to_path_buf(),
        threads: Some(1),
        shard: (0, 1),
        resume: false,
        force: true,
        chunk_cells: Some(1),
        stop: None,
    };
    let report = run(&plan, &opts, &|_| {}).unwrap();
    assert_eq!(report.failed, 0);
    let batches = read_table(&dir.path().join("ts-records"), "timeseries").unwrap();
    let resolver = Resolver::new(&plan);
    let mut rows = 0;
    for i in 0..plan.grid.len() {
        let cell = plan.grid.cell(i);
        let trip = resolver.resolve(&cell).unwrap();
        let mut records: Vec<StepRecord> = Vec::new();
        run_trip(&trip.vehicle, &trip.route, &trip.conditions, &mut records);
        // Steps k with time (k + 1)·1 s a multiple of `every`.
        let records: Vec<(usize, StepRecord)> = records
            .into_iter()
            .enumerate()
            .filter(|(k, _)| (k + 1) as u64 % every == 0)
            .collect();
        // This cell's rows, in step order.
        let id = cell.id.to_string();
        let mut got: Vec<(u32, f64, Vec<f32>)> = Vec::new();
        for b in &batches {
            let ids = b.column(b.schema().index_of("cell_id").unwrap());
            let step = b
                .column(b.schema().index_of("step").unwrap())
                .as_primitive::<arrow_array::types::UInt32Type>();
            let time = b
                .column(b.schema().index_of("time_s").unwrap())
                .as_primitive::<arrow_array::types::Float64Type>();
            let cols: Vec<_> = STEP_COLUMNS
                .iter()
                .map(|n| {
                    b.column(b.schema().index_of(n).unwrap())
                        .as_primitive::<arrow_array::types::Float32Type>()
                })
                .collect();
            for r in 0..b.num_rows() {
                if cell_text(ids.as_ref(), r) == id {
                    let v = cols.iter().map(|c| c.value(r)).collect();
                    got.push((step.value(r), time.value(r), v));
                }
            }
        }
        assert_eq!(got.len(), records.len(), "cell {i}");
        for ((step, time, v), (k, rec)) in got.iter().zip(&records) {
            assert_eq!((*step as usize, *time), (*k, rec.time_s), "cell {i}");
            // The paper cells are BEVs: motor and battery columns of their own.
            let (m, b) = (rec.drive.traction().unwrap(), rec.drive.battery().unwrap());
            let want = [
                ("speed_kmh", rec.speed_mps * 3.6),
                ("target_speed_kmh", rec.target_speed_mps * 3.6),
                ("accel_mps2", rec.accel_mps2),
                ("elevation_m", rec.elevation_m),
                ("tire_c", rec.tire_c),
                ("f_air_n", rec.f_air_n),
                ("motor_torque_nm", m.motor_torque_nm),
                ("battery_kw", rec.battery_w * 1e-3),
                ("heater_kw", rec.heater_w * 1e-3),
                ("soc", b.soc),
                ("brake_friction_kw", rec.brake_friction_w * 1e-3),
            ];
            for (name, x) in want {
                let c = STEP_COLUMNS.iter().position(|n| *n == name).unwrap();
                assert_eq!(v[c], x as f32, "cell {i} step {k} {name}");
            }
        }
        rows += got.len();
    }
    assert_eq!(rows as u64, report.timeseries_rows);
    let e = every as usize;
    assert_eq!(rows, 6286 / e + 7080 / e + 5400 / e);
}
