//! Profiling and result-comparison driver for the step loop.
//!
//! - `cargo run --release --example prof [-- N [auto]]`: runs the winter
//!   passive small-car trip N times (default 3000) with a fixed heating
//!   strategy (preheat) or `auto`, and prints the time per trip. Made for
//!   `perf record -g` and `valgrind --tool=callgrind` (use a small N there).
//! - `cargo run --release --example prof -- compare`: prints, for the 36 cells
//!   of `sweeps/paper-2021.toml` × both variants × every heating strategy,
//!   the battery energy and a few other summary values with full precision,
//!   one line per trip, so that two builds can be diffed (see BENCHMARKS.md).

use evsweep::climate::Season;
use evsweep::cycles::Driver;
use evsweep::sim::config::{TerrainKind, TripConfig};
use evsweep::sim::record::NoRecord;
use evsweep::sim::{run_trip, HeatingStrategy, Variant};
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("compare") {
        compare();
        return;
    }
    let n: u32 = args.first().and_then(|a| a.parse().ok()).unwrap_or(3000);
    let heating = if args.get(1).map(String::as_str) == Some("auto") {
        HeatingStrategy::Auto
    } else {
        HeatingStrategy::Preheat
    };
    let c = TripConfig {
        vehicle: "small_car".into(),
        driver: Driver::Passive,
        season: Season::Winter,
        terrain: TerrainKind::Flat,
        heating,
        ..TripConfig::default()
    };
    let t = c.resolve(Path::new("."), None).expect("prof trip resolves");
    let mut e = 0.0;
    let t0 = std::time::Instant::now();
    for _ in 0..n {
        e += run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord).battery_energy_kwh;
    }
    println!("{e} {:?}/trip", t0.elapsed() / n.max(1));
}

fn compare() {
    let heatings = [
        HeatingStrategy::Auto,
        HeatingStrategy::None,
        HeatingStrategy::Preheat,
        HeatingStrategy::EnRoute,
        HeatingStrategy::Optimal,
    ];
    for variant in [Variant::Paper2021, Variant::Extended] {
        for vehicle in ["small_car", "small_truck"] {
            for driver in [Driver::Passive, Driver::Standard, Driver::Aggressive] {
                for season in Season::ALL {
                    for terrain in [TerrainKind::Flat, TerrainKind::Hilly] {
                        for heating in heatings {
                            let c = TripConfig {
                                vehicle: vehicle.into(),
                                driver,
                                season,
                                terrain,
                                heating,
                                variant,
                                ..TripConfig::default()
                            };
                            let t = c.resolve(Path::new("."), None).expect("cell resolves");
                            let s = run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord);
                            println!(
                                "{} {vehicle} {driver:?} {season:?} {terrain:?} {} {:?} {} {:e} {:e} {:e} {:e} {:e} {}",
                                variant.name(),
                                heating.name(),
                                s.status,
                                s.heating_strategy,
                                s.battery_energy_kwh,
                                s.recuperated_kwh,
                                s.distance_km,
                                s.max_battery_c,
                                s.share_air,
                                s.trace_miss_steps,
                            );
                        }
                    }
                }
            }
        }
    }
}
