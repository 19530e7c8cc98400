use evsweep::climate::Season;
use evsweep::cycles::Driver;
use evsweep::sim::config::{TerrainKind, TripConfig};
use evsweep::sim::record::NoRecord;
use evsweep::sim::{run_trip, HeatingStrategy};
fn main() {
    let c = TripConfig {
        vehicle: "small_car".into(),
        driver: Driver::Passive,
        season: Season::Winter,
        terrain: TerrainKind::Flat,
        heating: HeatingStrategy::Preheat,
        ..TripConfig::default()
    };
    let t = c.resolve(std::path::Path::new("."), None).unwrap();
    let mut e = 0.0;
    let t0 = std::time::Instant::now();
    for _ in 0..3000 {
        e += run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord).battery_energy_kwh;
    }
    println!("{e} {:?}/trip", t0.elapsed() / 3000);
}
