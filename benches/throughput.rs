//! Throughput benchmarks (`cargo bench`; run with RUST_BACKTRACE=0).
//! Counters print simulated vehicle-seconds per second ("item/s").

use divan::counter::ItemsCount;
use divan::Bencher;
use evsweep::climate::Season;
use evsweep::cycles::Driver;
use evsweep::sim::config::{ResolvedTrip, TerrainKind, TripConfig};
use evsweep::sim::record::NoRecord;
use evsweep::sim::{run_trip, HeatingStrategy};
use std::path::Path;

fn main() {
    divan::main();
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
    c.resolve(Path::new(env!("CARGO_MANIFEST_DIR")), None)
        .expect("bench trip resolves")
}

const DRIVERS: [Driver; 3] = [Driver::Passive, Driver::Standard, Driver::Aggressive];

/// One trip, fixed heating strategy (preheat).
#[divan::bench(args = DRIVERS, consts = [false, true])]
fn trip_fixed_heating<const TRUCK: bool>(bencher: Bencher, driver: Driver) {
    let t = trip(
        if TRUCK { "small_truck" } else { "small_car" },
        driver,
        HeatingStrategy::Preheat,
    );
    bencher
        .counter(ItemsCount::new(t.route.steps()))
        .bench(|| run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord));
}

/// One trip, heating = auto (two candidates).
#[divan::bench(args = DRIVERS, consts = [false, true])]
fn trip_auto_heating<const TRUCK: bool>(bencher: Bencher, driver: Driver) {
    let t = trip(
        if TRUCK { "small_truck" } else { "small_car" },
        driver,
        HeatingStrategy::Auto,
    );
    bencher
        .counter(ItemsCount::new(t.route.steps()))
        .bench(|| run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord));
}
