//! The 360-trip set both comparison examples run (`prof compare`, `dump
//! trips`): the 36 cells of `sweeps/paper-2021.toml` × both variants ×
//! every heating strategy, in one fixed order.

use evsweep::climate::Season;
use evsweep::cycles::Driver;
use evsweep::sim::config::{TerrainKind, TripConfig};
use evsweep::sim::record::NoRecord;
use evsweep::sim::summary::TripSummary;
use evsweep::sim::{run_trip, HeatingStrategy, Variant};
use std::path::Path;

/// Runs every trip of the set and hands `each` its label
/// (`variant vehicle driver season terrain heating`) and summary.
pub fn for_each_trip(mut each: impl FnMut(&str, &TripSummary)) {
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
                            let label = format!(
                                "{} {vehicle} {driver:?} {season:?} {terrain:?} {}",
                                variant.name(),
                                heating.name()
                            );
                            each(&label, &s);
                        }
                    }
                }
            }
        }
    }
}
