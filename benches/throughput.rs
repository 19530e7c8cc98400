//! Throughput benchmarks: `RUST_BACKTRACE=0 cargo bench --bench throughput`
//! (BENCHMARKS.md lists what each measures and the latest figures).
//!
//! Inputs are seeded and fixed (the presets, the German climate, specs under
//! `benches/specs/`). Counters: `item/s` is simulated vehicle-seconds per
//! second wherever a benchmark simulates, and time-series rows per second
//! where it only encodes; `B/s` is bytes of Parquet per second.

use divan::counter::{BytesCount, ItemsCount};
use divan::Bencher;
use evsweep::climate::Season;
use evsweep::cycles::Driver;
use evsweep::model::vehicle::DriveKind;
use evsweep::output::{encode_partitioned_timeseries, AxisColumns, Compression, StepColumns};
use evsweep::run::{run, RunOptions};
use evsweep::sim::config::{ResolvedTrip, TerrainKind, TripConfig};
use evsweep::sim::record::NoRecord;
use evsweep::sim::{run_trip, Heat, HeatingStrategy, Stepper};
use evsweep::sweep::{load_spec, CellId, ParamValue, Plan, Resolver};
use std::path::Path;
use std::sync::Arc;

fn main() {
    divan::main();
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn trip(vehicle: &str, driver: Driver, heating: HeatingStrategy) -> ResolvedTrip {
    let c = TripConfig {
        vehicle: vehicle.into(),
        driver,
        season: Season::Winter,
        terrain: TerrainKind::Flat,
        heating,
        ..TripConfig::default()
    };
    c.resolve(root(), None).expect("bench trip resolves")
}

fn vehicle(truck: bool) -> &'static str {
    if truck {
        "small_truck"
    } else {
        "small_car"
    }
}

const DRIVERS: [Driver; 3] = [Driver::Passive, Driver::Standard, Driver::Aggressive];

/// One step of the model (mid-trip, while driving): drive side, motor,
/// inverter, battery voltage, debit, thermal model and attribution.
#[divan::bench(consts = [false, true])]
fn one_step<const TRUCK: bool>(bencher: Bencher) {
    let t = trip(vehicle(TRUCK), Driver::Standard, HeatingStrategy::Preheat);
    let mut s = Stepper::new(&t.vehicle, &t.route, &t.conditions, Heat::Preheat(15.0));
    // 20 min into the WLTC: the medium phase, driving.
    while s.steps() < 1200 && s.step() {}
    bencher
        .counter(ItemsCount::new(1u32))
        .bench(|| divan::black_box(&s).try_step());
}

/// One trip, fixed heating strategy (preheat): winter, flat.
#[divan::bench(args = DRIVERS, consts = [false, true])]
fn trip_fixed_heating<const TRUCK: bool>(bencher: Bencher, driver: Driver) {
    let t = trip(vehicle(TRUCK), driver, HeatingStrategy::Preheat);
    bencher
        .counter(ItemsCount::new(t.route.steps()))
        .bench(|| run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord));
}

/// The winter, flat trip of `driver` in the small car or truck with `drive`
/// (its default heating: `none` for the FCEV's buffer and the CNG).
fn drive_trip(truck: bool, driver: Driver, drive: DriveKind) -> ResolvedTrip {
    let c = TripConfig {
        vehicle: vehicle(truck).into(),
        drive: Some(drive),
        driver,
        season: Season::Winter,
        terrain: TerrainKind::Flat,
        ..TripConfig::default()
    };
    c.resolve(root(), None).expect("bench trip resolves")
}

/// One trip of the fuel-cell drive (MODEL.md §13.3; its heating `none`):
/// winter, flat, the same cycles as the BEV trips above, for the
/// FCEV-to-BEV cost per vehicle-second (goal: within 1.5×).
#[divan::bench(args = DRIVERS, consts = [false, true])]
fn trip_fcev<const TRUCK: bool>(bencher: Bencher, driver: Driver) {
    let t = drive_trip(TRUCK, driver, DriveKind::Fcev);
    bencher
        .counter(ItemsCount::new(t.route.steps()))
        .bench(|| run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord));
}

/// One CNG trip (MODEL.md §13.4) through the same step loop: winter, flat,
/// heating none (no battery); compare with `trip_fixed_heating` per
/// vehicle-second (goal: within 1.5× of the BEV's).
#[divan::bench(args = DRIVERS, consts = [false, true])]
fn trip_cng<const TRUCK: bool>(bencher: Bencher, driver: Driver) {
    let t = drive_trip(TRUCK, driver, DriveKind::Cng);
    bencher
        .counter(ItemsCount::new(t.route.steps()))
        .bench(|| run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord));
}

/// One trip on a route the per-thread memos have not kept (the passive car,
/// 15 January, flat, preheat): eight departure hours in turn, more than the
/// memos hold, so every trip builds its per-step series and tire series, as
/// the first cell on each new route of a sweep does. The trips above run
/// one route again and again, as the cells of a sweep over vehicle
/// parameters do.
#[divan::bench]
fn trip_new_route(bencher: Bencher) {
    let trips: Vec<ResolvedTrip> = (0..8)
        .map(|i| {
            let c = TripConfig {
                vehicle: "small_car".into(),
                driver: Driver::Passive,
                season: Season::Winter,
                terrain: TerrainKind::Flat,
                heating: HeatingStrategy::Preheat,
                month: Some(1),
                day: Some(15),
                departure_h: Some(6.0 + i as f64),
                ..TripConfig::default()
            };
            c.resolve(root(), None).expect("bench trip resolves")
        })
        .collect();
    let mut i = 0;
    bencher
        .counter(ItemsCount::new(trips[0].route.steps()))
        .bench_local(|| {
            let t = &trips[i % trips.len()];
            i += 1;
            run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord)
        });
}

/// One trip, heating = auto (preheat and en route compared): winter, flat.
#[divan::bench(args = DRIVERS, consts = [false, true])]
fn trip_auto_heating<const TRUCK: bool>(bencher: Bencher, driver: Driver) {
    let t = trip(vehicle(TRUCK), driver, HeatingStrategy::Auto);
    bencher
        .counter(ItemsCount::new(t.route.steps()))
        .bench(|| run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord));
}

fn plan(spec: &str) -> Plan {
    let path = root().join("benches/specs").join(spec);
    let text = std::fs::read_to_string(&path).expect("bench spec exists");
    load_spec(&text, &path.display().to_string(), root(), 20_000_000).expect("bench spec is valid")
}

/// Simulated vehicle-seconds of every cell of `plan` (all complete their trips).
fn vehicle_seconds(plan: &Plan) -> u64 {
    let resolver = Resolver::new(plan);
    (0..plan.grid.len())
        .map(|i| {
            let t = resolver.resolve(&plan.grid.cell(i)).expect("cell resolves");
            (t.route.steps() as f64 * t.route.dt_s) as u64
        })
        .sum()
}

fn one_thread(out: &Path) -> RunOptions<'static> {
    RunOptions {
        out: out.to_path_buf(),
        threads: Some(1),
        shard: (0, 1),
        resume: false,
        force: true,
        chunk_cells: None,
        stop: None,
    }
}

/// A summary-only sweep of 10,080 cells (`benches/specs/summary-10k.toml`)
/// through the executor on one thread, into a temporary directory: cell
/// resolution, simulation, Parquet encoding (zstd), atomic writes, manifest.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn summary_sweep(bencher: Bencher) {
    let plan = plan("summary-10k.toml");
    let items = vehicle_seconds(&plan);
    let dir = tempfile::tempdir().expect("temporary directory");
    let opts = one_thread(dir.path());
    bencher
        .counter(ItemsCount::new(items))
        .bench(|| run(&plan, &opts, &|_| {}).expect("sweep runs"));
}

/// A time-series sweep (`benches/specs/timeseries.toml`: 128 cells, one row
/// per cell and step) on one thread: simulation, time-series and summary
/// encoding (zstd Parquet), writes. Counters: vehicle-seconds (= rows: one
/// row per second) and bytes written.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn timeseries_sweep(bencher: Bencher) {
    let plan = plan("timeseries.toml");
    let dir = tempfile::tempdir().expect("temporary directory");
    let opts = one_thread(dir.path());
    // One untimed run for the row and byte counts.
    let report = run(&plan, &opts, &|_| {}).expect("sweep runs");
    bencher
        .counter(ItemsCount::new(report.timeseries_rows))
        .counter(BytesCount::new(report.bytes))
        .bench(|| run(&plan, &opts, &|_| {}).expect("sweep runs"));
}

/// The time-series writer alone: 32 cells' records (one chunk, about
/// 190,000 rows) encoded to zstd Parquet in memory, partitioned by vehicle.
/// Counters: rows and bytes of Parquet produced.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn timeseries_encode(bencher: Bencher) {
    let mut cells: Vec<(CellId, Vec<ParamValue>, StepColumns)> = Vec::new();
    for (i, truck) in [false, true].into_iter().enumerate() {
        for (j, driver) in DRIVERS.into_iter().enumerate() {
            for heating in [HeatingStrategy::Preheat, HeatingStrategy::EnRoute] {
                let t = trip(vehicle(truck), driver, heating);
                let mut rec = StepColumns::default();
                run_trip(&t.vehicle, &t.route, &t.conditions, &mut rec);
                for payload in 0..3 {
                    let id = CellId((i * 100 + j * 10 + payload) as u64 + cells.len() as u64);
                    let axes = vec![
                        ParamValue::Str(Arc::from(vehicle(truck))),
                        ParamValue::Str(Arc::from(heating.name())),
                        ParamValue::Int(payload as i64 * 100),
                    ];
                    cells.push((id, axes, rec.clone()));
                }
            }
        }
    }
    cells.truncate(32);
    let axes = AxisColumns::new(
        vec![
            Arc::from("vehicle"),
            Arc::from("heating"),
            Arc::from("payload"),
        ],
        vec![0],
    );
    let view: Vec<(CellId, &[ParamValue], &StepColumns)> = cells
        .iter()
        .map(|(id, a, r)| (*id, a.as_slice(), r))
        .collect();
    let encode = || {
        encode_partitioned_timeseries(&axes, &view, None, "part.parquet", Compression::Zstd)
            .expect("encodes")
    };
    let files = encode();
    let rows: u64 = files.iter().map(|f| f.rows).sum();
    let bytes: usize = files.iter().map(|f| f.data.len()).sum();
    bencher
        .counter(ItemsCount::new(rows))
        .counter(BytesCount::new(bytes))
        .bench(encode);
}

/// Expanding a grid of 10,000,000 cells (`benches/specs/expand-10m.toml`):
/// validating the spec, then every cell's axis values and stable id.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn expand_grid(bencher: Bencher) {
    let path = root().join("benches/specs/expand-10m.toml");
    let text = std::fs::read_to_string(&path).expect("bench spec exists");
    bencher.counter(ItemsCount::new(10_000_000u64)).bench(|| {
        let plan = load_spec(&text, "expand-10m.toml", root(), 20_000_000).expect("valid");
        let mut x = 0u64;
        for i in 0..plan.grid.len() {
            x ^= plan.grid.cell(i).id.0;
        }
        x
    });
}
