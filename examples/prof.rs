//! Profiling and result-comparison driver for the step loop.
//!
//! - `cargo run --release --example prof [-- N [auto|preheat] [VEHICLE]
//!   [DRIVER] [flat|hilly]]`: runs the winter trip (default the passive
//!   small car, flat)
//!   N times (default 3000) with a fixed heating strategy (preheat) or
//!   `auto`, and prints the time per trip. Made for
//!   `perf record -g` and `valgrind --tool=callgrind` (use a small N there).
//! - `cargo run --release --example prof -- time [REPS]`: times each benchmark
//!   trip (both vehicles × three drivers, winter, flat; preheat and auto)
//!   REPS times (default 200) and prints the minimum and median time per
//!   trip and the simulated vehicle-seconds per second at the minimum. The
//!   minimum is the figure least disturbed by other load on the machine.
//! - `cargo run --release --example prof -- compare`: prints, for the 36 cells
//!   of `sweeps/paper-2021.toml` × both variants × every heating strategy,
//!   the battery energy and a few other summary values with full precision,
//!   one line per trip, so that two builds can be diffed (see BENCHMARKS.md).

use evsweep::climate::Season;
use evsweep::cycles::Driver;
use evsweep::sim::config::{ResolvedTrip, TerrainKind, TripConfig};
use evsweep::sim::record::NoRecord;
use evsweep::sim::{run_trip, HeatingStrategy};
use std::path::Path;

#[path = "common/trip_set.rs"]
mod trip_set;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("compare") {
        compare();
        return;
    }
    if args.first().map(String::as_str) == Some("time") {
        time(args.get(1).and_then(|a| a.parse().ok()).unwrap_or(200));
        return;
    }
    let n: u32 = args.first().and_then(|a| a.parse().ok()).unwrap_or(3000);
    let heating = match args.get(1).map(String::as_str) {
        None | Some("preheat") => HeatingStrategy::Preheat,
        Some("auto") => HeatingStrategy::Auto,
        Some(other) => panic!("heating {other:?}: preheat or auto"),
    };
    let vehicle = args.get(2).map_or("small_car", String::as_str);
    let driver = match args.get(3).map(String::as_str) {
        None | Some("passive") => Driver::Passive,
        Some("standard") => Driver::Standard,
        Some("aggressive") => Driver::Aggressive,
        Some(other) => panic!("driver {other:?}: passive, standard or aggressive"),
    };
    let terrain = match args.get(4).map(String::as_str) {
        None | Some("flat") => TerrainKind::Flat,
        Some("hilly") => TerrainKind::Hilly,
        Some(other) => panic!("terrain {other:?}: flat or hilly"),
    };
    let t = winter_trip(vehicle, driver, terrain, heating);
    let mut e = 0.0;
    let t0 = std::time::Instant::now();
    for _ in 0..n {
        e += run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord).battery_energy_kwh;
    }
    println!("{e} {:?}/trip", t0.elapsed() / n.max(1));
}

/// The winter trip of `vehicle` with `driver` on `terrain` (the
/// benchmarks' trips on flat roads).
fn winter_trip(
    vehicle: &str,
    driver: Driver,
    terrain: TerrainKind,
    heating: HeatingStrategy,
) -> ResolvedTrip {
    let c = TripConfig {
        vehicle: vehicle.into(),
        driver,
        season: Season::Winter,
        terrain,
        heating,
        ..TripConfig::default()
    };
    c.resolve(Path::new("."), None).expect("prof trip resolves")
}

fn compare() {
    trip_set::for_each_trip(|label, s| {
        println!(
            "{label} {:?} {} {:e} {:e} {:e} {:e} {:e} {}",
            s.status,
            s.heating_strategy,
            s.battery_energy_kwh,
            s.recuperated_kwh,
            s.distance_km,
            s.max_battery_c,
            s.share_air,
            s.trace_miss_steps,
        );
    });
}

fn time(reps: usize) {
    let mut fixed_total = 0.0;
    let mut auto_total = 0.0;
    for vehicle in ["small_car", "small_truck"] {
        for driver in [Driver::Passive, Driver::Standard, Driver::Aggressive] {
            let mut mins = [0.0; 2];
            for (i, heating) in [HeatingStrategy::Preheat, HeatingStrategy::Auto]
                .into_iter()
                .enumerate()
            {
                let t = winter_trip(vehicle, driver, TerrainKind::Flat, heating);
                let mut times: Vec<f64> = (0..reps)
                    .map(|_| {
                        let t0 = std::time::Instant::now();
                        let s = run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord);
                        std::hint::black_box(s);
                        t0.elapsed().as_secs_f64()
                    })
                    .collect();
                times.sort_by(f64::total_cmp);
                let (min, med) = (times[0], times[times.len() / 2]);
                mins[i] = min;
                println!(
                    "{vehicle:<11} {driver:<10?} {:<7} steps {:>5}  min {:>7.1} us  median {:>7.1} us  {:>6.1} M veh-s/s",
                    heating.name(),
                    t.route.steps(),
                    min * 1e6,
                    med * 1e6,
                    t.route.steps() as f64 / min / 1e6
                );
            }
            fixed_total += mins[0];
            auto_total += mins[1];
            println!("{:>40} auto/fixed {:.2}", "", mins[1] / mins[0]);
        }
    }
    println!(
        "sum of minima: fixed {:.1} us, auto {:.1} us, ratio {:.2}",
        fixed_total * 1e6,
        auto_total * 1e6,
        auto_total / fixed_total
    );
}
