//! `evsweep charging` end to end (MODEL.md §15.8): energy closure per
//! vehicle-year, the demand table against the vehicles' wall energy, the
//! strategies' properties, byte-identical output at 1 and 4 threads, and
//! bad input.

use crate::common::{evsweep, root};
use arrow_array::{
    Array, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray,
    TimestampMillisecondArray, UInt64Array,
};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The worked example's spec, with its relative paths made absolute.
pub(crate) fn spec(dir: &Path, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(root().join("charging/germany-2030.toml")).unwrap();
    let r = root();
    let text = text
        .replace("\"../fleets/", &format!("\"{}/fleets/", r.display()))
        .replace("\"../data/", &format!("\"{}/data/", r.display()));
    let p = dir.join("spec.toml");
    std::fs::write(&p, format!("{text}\n{extra}")).unwrap();
    p
}

/// Every file under `dir`, sorted.
pub(crate) fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Every batch of a table with its Hive partition values.
fn table(root: &Path, name: &str) -> Vec<(BTreeMap<String, String>, RecordBatch)> {
    let mut out = Vec::new();
    for p in files(&root.join(name)) {
        if p.extension().is_none_or(|e| e != "parquet") {
            continue;
        }
        let keys: BTreeMap<String, String> = p
            .strip_prefix(root.join(name))
            .unwrap()
            .components()
            .filter_map(|c| {
                c.as_os_str()
                    .to_str()?
                    .split_once('=')
                    .map(|(k, v)| (k.to_string(), v.to_string()))
            })
            .collect();
        let f = std::fs::File::open(&p).unwrap();
        for b in ParquetRecordBatchReaderBuilder::try_new(f)
            .unwrap()
            .build()
            .unwrap()
        {
            out.push((keys.clone(), b.unwrap()));
        }
    }
    out
}

/// Column `name` of `b` as a `T` (a test fails where it is missing).
fn typed<'a, T: 'static>(b: &'a RecordBatch, name: &str) -> &'a T {
    b.column_by_name(name)
        .and_then(|c| c.as_any().downcast_ref::<T>())
        .unwrap_or_else(|| panic!("no column {name} of the expected type"))
}

fn ts<'a>(b: &'a RecordBatch, name: &str) -> &'a TimestampMillisecondArray {
    typed(b, name)
}

fn col<'a>(b: &'a RecordBatch, name: &str) -> &'a Float64Array {
    typed(b, name)
}

fn run(dir: &Path, spec: &Path, threads: &str, out: &str) -> PathBuf {
    let o = evsweep(
        dir,
        &[
            "charging",
            spec.to_str().unwrap(),
            "--out",
            out,
            "--threads",
            threads,
            "--vehicles-per-class",
            "3",
        ],
    );
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    dir.join(out).join("charging/germany-2030")
}

#[test]
fn charging_closes_energy_matches_demand_and_orders_strategies() {
    let tmp = tempfile::tempdir().unwrap();
    let s = spec(tmp.path(), "");
    let a = run(tmp.path(), &s, "1", "one");
    let b = run(tmp.path(), &s, "4", "four");

    // Byte-identical at 1 and 4 threads, summary.json included (the
    // manifest aside: it holds start times and timings).
    let (fa, fb) = (files(&a), files(&b));
    assert_eq!(fa.len(), fb.len());
    let mut parquet_files = 0;
    for (x, y) in fa.iter().zip(&fb) {
        assert_eq!(x.strip_prefix(&a).unwrap(), y.strip_prefix(&b).unwrap());
        if x.extension().is_some_and(|e| e == "parquet") || x.ends_with("summary.json") {
            assert_eq!(
                std::fs::read(x).unwrap(),
                std::fs::read(y).unwrap(),
                "{}",
                x.display()
            );
            parquet_files += 1;
        }
    }
    assert!(parquet_files > 20, "{parquet_files}");

    // Per vehicle-year: stored charged − driving debit = SoC change ×
    // capacity; `wall_kwh` is every kWh from the wall: its locations add up
    // to it, and so do what charged the battery and the preconditioning.
    let mut wall_by: BTreeMap<(String, String), f64> = BTreeMap::new();
    let mut overrides = 0u64;
    // Per (strategy, vehicle_id): wall kWh, represents_vehicles.
    let mut by_id: BTreeMap<(String, u64), (f64, f64)> = BTreeMap::new();
    let mut preconditioned = 0.0;
    for (keys, v) in table(&a, "vehicles") {
        let (st, dr, s0, s1, cap) = (
            col(&v, "stored_charged_kwh"),
            col(&v, "driving_kwh"),
            col(&v, "start_soc"),
            col(&v, "end_soc"),
            col(&v, "capacity_kwh"),
        );
        let (wall, pre, rep, km) = (
            col(&v, "wall_kwh"),
            col(&v, "precondition_wall_kwh"),
            col(&v, "represents_vehicles"),
            col(&v, "km"),
        );
        let class = typed::<StringArray>(&v, "class");
        let unmet = col(&v, "unmet_km");
        let charge = col(&v, "charge_wall_kwh");
        let locs: Vec<&Float64Array> = ["home", "workplace", "public", "depot", "fast"]
            .iter()
            .map(|l| col(&v, &format!("wall_{l}_kwh")))
            .collect();
        let id = typed::<UInt64Array>(&v, "vehicle_id");
        let ov = typed::<UInt64Array>(&v, "window_overrides");
        for i in 0..v.num_rows() {
            let lhs = st.value(i) - dr.value(i);
            let rhs = (s1.value(i) - s0.value(i)) * cap.value(i);
            assert!(
                (lhs - rhs).abs() <= 1e-9 * st.value(i).max(1.0),
                "{keys:?} row {i}: {lhs} vs {rhs}"
            );
            assert!(
                dr.value(i) > 0.0 && km.value(i) > 1000.0,
                "{keys:?} row {i}"
            );
            assert_eq!(unmet.value(i), 0.0, "{keys:?} row {i}: unmet km");
            let w = wall.value(i);
            let by_loc: f64 = locs.iter().map(|c| c.value(i)).sum();
            assert!(
                (by_loc - w).abs() <= 1e-9 * w,
                "{keys:?} row {i}: {by_loc} vs {w}"
            );
            let parts = charge.value(i) + pre.value(i);
            assert!(
                (parts - w).abs() <= 1e-9 * w,
                "{keys:?} row {i}: {parts} vs {w}"
            );
            preconditioned += pre.value(i);
            *wall_by
                .entry((keys["strategy"].clone(), class.value(i).to_string()))
                .or_default() += w * rep.value(i);
            overrides += ov.value(i);
            by_id.insert((keys["strategy"].clone(), id.value(i)), (w, rep.value(i)));
        }
    }
    assert_eq!(wall_by.len(), 8, "{wall_by:?}");
    // `immediate`, `balanced` and `smart` deliver each stay's energy in the
    // same whole nWh: the same wall energy per vehicle-year, to the bit.
    for class in ["car", "light_truck"] {
        let of = |s: &str| wall_by[&(s.to_string(), class.to_string())];
        assert_eq!(of("balanced"), of("immediate"), "{class}");
        assert_eq!(of("smart"), of("immediate"), "{class}");
    }

    // The worked spec preheats on the plug: the identity below includes it.
    assert!(preconditioned > 0.0);

    // Sessions join their vehicle by one key, carry its weight, and add up
    // to its wall energy; `window`'s home sessions say which were overridden.
    let mut session_wall: BTreeMap<(String, u64), f64> = BTreeMap::new();
    let mut overridden_home_kwh = 0.0;
    let mut overridden_sessions = 0u64;
    for (keys, s) in table(&a, "sessions") {
        let id = typed::<UInt64Array>(&s, "vehicle_id");
        let (wall, rep) = (col(&s, "wall_kwh"), col(&s, "represents_vehicles"));
        let pre = col(&s, "precondition_kwh");
        let loc = typed::<StringArray>(&s, "location");
        let ov = typed::<BooleanArray>(&s, "window_override");
        let (local, utc, off) = (
            ts(&s, "plug_in_local"),
            ts(&s, "plug_in_utc"),
            typed::<Int64Array>(&s, "plug_in_utc_offset_min"),
        );
        for i in 0..s.num_rows() {
            let key = (keys["strategy"].clone(), id.value(i));
            assert_eq!(by_id[&key].1, rep.value(i), "{key:?}");
            assert!(pre.value(i) <= wall.value(i));
            assert_eq!(local.value(i) - utc.value(i), off.value(i) * 60_000);
            *session_wall.entry(key).or_default() += wall.value(i);
            if ov.value(i) {
                assert_eq!(keys["strategy"], "window");
                assert_eq!(loc.value(i), "home");
                overridden_home_kwh += wall.value(i) * rep.value(i);
                overridden_sessions += 1;
            }
        }
    }
    assert_eq!(overridden_sessions, overrides);
    for (key, &(w, _)) in &by_id {
        let s = session_wall.get(key).copied().unwrap_or(0.0);
        assert!((s - w).abs() <= 1e-9 * w.max(1.0), "{key:?}: {s} vs {w}");
    }

    // The demand table sums to Σ wall_kwh × represents_vehicles.
    let mut demand_by: BTreeMap<(String, String), f64> = BTreeMap::new();
    let mut home_outside_window = 0.0;
    for (keys, d) in table(&a, "demand") {
        assert!(
            d.column_by_name("signal_mw").is_none(),
            "the signal has its own table"
        );
        let (t_utc, off) = (
            ts(&d, "time_utc"),
            typed::<Int64Array>(&d, "utc_offset_min"),
        );
        let mw = col(&d, "demand_mw");
        let loc = typed::<StringArray>(&d, "location");
        let t = typed::<TimestampMillisecondArray>(&d, "local_time");
        let e = demand_by
            .entry((keys["strategy"].clone(), keys["class"].clone()))
            .or_default();
        for i in 0..d.num_rows() {
            *e += mw.value(i) * 0.25 * 1000.0;
            assert_eq!(t.value(i) - t_utc.value(i), off.value(i) * 60_000);
            let h = (t.value(i) / 1000).rem_euclid(86_400) as f64 / 3600.0;
            if keys["strategy"] == "window" && loc.value(i) == "home" && (6.0..22.0).contains(&h) {
                // MW over a 15-min slot, × 1000 × 0.25 h → kWh.
                home_outside_window += mw.value(i) * 250.0;
            }
        }
    }
    // The signal once per slot, in a table of its own.
    let sig = table(&a, "signal");
    assert_eq!(
        sig.iter().map(|(_, b)| b.num_rows()).sum::<usize>(),
        366 * 96
    );
    for (k, wall) in &wall_by {
        let d = demand_by[k];
        assert!(
            (d - wall).abs() <= 1e-9 * wall,
            "{k:?}: demand {d} kWh vs wall {wall} kWh"
        );
    }
    // `window` charges at home outside the window only in the stays it
    // overrode (charging or preconditioning): the energy at home outside
    // the window is at most theirs, and nothing without an override. The
    // worked spec's sample has overrides (this is checked, not skipped).
    assert!(overrides > 0);
    assert!(
        home_outside_window <= overridden_home_kwh * (1.0 + 1e-9),
        "{home_outside_window} kWh outside the window, {overridden_home_kwh} kWh overridden"
    );

    // Strategies on the same vehicles: immediate, balanced and smart drive
    // the same trips, so their annual energy agrees (to the rounding of the
    // slot split); the peak of immediate is at least that of balanced;
    // smart's max(signal + fleet) is the lowest.
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    let mut fleet: BTreeMap<String, (f64, f64, f64)> = BTreeMap::new();
    for sc in summary["scenarios"].as_array().unwrap() {
        let strategy = sc["axes"]["strategy"].as_str().unwrap().to_string();
        // g(n) over the vehicles' own chargers: never above 1 (but for the
        // slots' energy rounded to whole nWh), and a car
        // that charges at home immediately draws the full wallbox power in
        // some whole slot of its year (g(1) = 1); divided by a fast stop's
        // 150 kW it would be about 0.1.
        for c in sc["classes"].as_array().unwrap() {
            for g in c["coincidence"].as_array().unwrap() {
                if let Some(x) = g[1].as_f64() {
                    assert!(x > 0.0 && x <= 1.0 + 1e-9, "{strategy} {}: {g}", c["class"]);
                }
            }
            if strategy == "immediate" && c["class"] != "fleet" {
                let g1 = c["coincidence"][0][1].as_f64().unwrap();
                assert!(g1 > 0.9, "{} g(1) = {g1}", c["class"]);
            }
        }
        let f = sc["classes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["class"] == "fleet")
            .unwrap();
        fleet.insert(
            strategy,
            (
                f["twh_per_year"].as_f64().unwrap(),
                f["peak_mw"].as_f64().unwrap(),
                f["peak_over_signal_mw"].as_f64().unwrap(),
            ),
        );
    }
    let (im, ba, sm, wi) = (
        fleet["immediate"],
        fleet["balanced"],
        fleet["smart"],
        fleet["window"],
    );
    assert!(
        (ba.0 - im.0).abs() <= 1e-6 * im.0 && (sm.0 - im.0).abs() <= 1e-6 * im.0,
        "{fleet:?}"
    );
    assert!(im.1 >= ba.1, "{fleet:?}");
    for other in [im, ba, wi] {
        assert!(sm.2 <= other.2 + 1e-9, "{fleet:?}");
    }
}

#[test]
fn bad_charging_input_exits_2_naming_file_line_and_field() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &str); 7] = [
        // A heater the class's drive cannot have (MODEL.md §16.1).
        ("car = \"heat_pump\"", "car = \"coolant\"", "car"),
        // Above the vehicles' SoC window (soc_max 0.95): exit 2 naming both.
        ("charge_to = 0.95", "charge_to = 1.0", "charge_to"),
        (
            "vehicles_per_class = 1000",
            "vehicles_per_class = 0",
            "vehicles_per_class",
        ),
        ("worker = 0.6", "worker = 0.7", "car"),
        ("home_kw = 11.0", "home_kw = -11.0", "home_kw"),
        (
            "window_h = [22.0, 6.0]",
            "window_h = [22.0, 26.0]",
            "window_h",
        ),
        (
            "strategy = [\"immediate\"",
            "strategy = [\"fastest\"",
            "strategy",
        ),
    ];
    for (from, to, field) in cases {
        let s = spec(tmp.path(), "");
        let text = std::fs::read_to_string(&s).unwrap();
        assert!(text.contains(from), "{from}");
        std::fs::write(&s, text.replace(from, to)).unwrap();
        let o = evsweep(tmp.path(), &["charging", s.to_str().unwrap(), "--out", "x"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{field}: {err}");
        assert!(
            err.contains("spec.toml:") && err.contains(&format!(": {field}:")),
            "{field}: {err}"
        );
        if field == "charge_to" {
            assert!(
                err.contains("1 is above") && err.contains("soc_max = 0.95"),
                "{err}"
            );
        }
        assert!(
            !tmp.path().join("x").exists(),
            "nothing written on bad input"
        );
    }
    // A weather CSV with a gap, and a signal that does not cover the year.
    let w =
        std::fs::read_to_string(root().join("data/weather/era5_germany_2016_hourly.csv")).unwrap();
    let lines: Vec<&str> = w.lines().collect();
    let gap: Vec<&str> = lines
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != 100)
        .map(|(_, l)| *l)
        .collect();
    std::fs::write(tmp.path().join("gap.csv"), gap.join("\n")).unwrap();
    let s = spec(tmp.path(), "");
    let text = std::fs::read_to_string(&s).unwrap();
    let with_gap = text.replace(
        &format!(
            "{}/data/weather/era5_germany_2016_hourly.csv",
            root().display()
        ),
        "gap.csv",
    );
    std::fs::write(&s, with_gap).unwrap();
    let o = evsweep(tmp.path(), &["charging", s.to_str().unwrap(), "--out", "x"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("gap.csv:101: date: a gap"), "{err}");
    let g =
        std::fs::read_to_string(root().join("data/grid/smard_germany_2016_hourly.csv")).unwrap();
    let short: Vec<&str> = g.lines().take(5000).collect();
    std::fs::write(tmp.path().join("short.csv"), short.join("\n")).unwrap();
    let s = spec(tmp.path(), "");
    let text = std::fs::read_to_string(&s).unwrap();
    std::fs::write(
        &s,
        text.replace(
            &format!(
                "{}/data/grid/smard_germany_2016_hourly.csv",
                root().display()
            ),
            "short.csv",
        ),
    )
    .unwrap();
    let o = evsweep(tmp.path(), &["charging", s.to_str().unwrap(), "--out", "x"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("short.csv:1: time_utc: the signal does not cover"),
        "{err}"
    );
}

/// The library's progress callback (the CLI's bar): after every chunk, the
/// vehicle-years done rise to the shard's total, 2 classes × 1 vehicle × 4
/// strategies of the worked example.
#[test]
fn progress_counts_up_to_every_vehicle_year() {
    use evsweep::charging::Options;
    use evsweep::run::ProgressFn;
    use std::sync::Mutex;
    let dir = tempfile::tempdir().unwrap();
    let spec = spec(dir.path(), "");
    let seen = Mutex::new(Vec::new());
    let log = |done, total| seen.lock().unwrap().push((done, total));
    let opts = Options {
        out: dir.path().join("out"),
        threads: Some(1),
        vehicles_per_class: Some(1),
        progress: Some(ProgressFn(&log)),
        ..Options::default()
    };
    evsweep::charging::run(&spec, &opts).unwrap();
    let seen = seen.lock().unwrap();
    assert!(!seen.is_empty());
    assert!(
        seen.windows(2).all(|w| w[0].0 < w[1].0 && w[0].1 == w[1].1),
        "{seen:?}"
    );
    assert_eq!(*seen.last().unwrap(), (8, 8), "{seen:?}");
}

#[test]
fn the_specs_heater_heats_its_class() {
    // The worked example's cars with a heat pump (its [heater]) against the
    // same cars with a PTC heater: less energy from the wall per km for the
    // heat pump (MODEL.md §16.1: never more than the PTC).
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(spec(tmp.path(), "")).unwrap();
    assert!(text.contains("car = \"heat_pump\""));
    let hp = tmp.path().join("hp.toml");
    std::fs::write(&hp, &text).unwrap();
    let ptc = tmp.path().join("ptc.toml");
    std::fs::write(&ptc, text.replace("car = \"heat_pump\"", "car = \"ptc\"")).unwrap();
    let wall = |out: &Path| -> (f64, f64) {
        let (mut w, mut km) = (0.0, 0.0);
        for (_, v) in table(out, "vehicles") {
            let class = typed::<StringArray>(&v, "class");
            for i in 0..v.num_rows() {
                if class.value(i) == "car" {
                    w += col(&v, "wall_kwh").value(i);
                    km += col(&v, "km").value(i);
                }
            }
        }
        (w, km)
    };
    let (w_hp, km_hp) = wall(&run(tmp.path(), &hp, "2", "hp"));
    let (w_ptc, km_ptc) = wall(&run(tmp.path(), &ptc, "2", "ptc"));
    // The same trips (but for where a different battery state changes a
    // charging stop), less wall energy per km.
    assert!((km_hp / km_ptc - 1.0).abs() < 1e-3, "{km_hp} {km_ptc}");
    assert!(
        w_hp / km_hp < w_ptc / km_ptc,
        "heat pump {w_hp} kWh against PTC {w_ptc} kWh"
    );
}
