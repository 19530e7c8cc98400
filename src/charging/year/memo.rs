//! A sampled vehicle's memo (MODEL.md §15.7: a vehicle's scenarios share
//! its draws): its draws, drawn once, and each trip leg it has simulated,
//! keyed by the leg's exact inputs. `immediate`, `balanced` and `smart`
//! deliver the same energy per stay in whole nWh
//! ([`crate::charging::domain::charge::add_energy_evenly`]), so they reach
//! every trip in the same state and two of them look all their trips up.
//! A pure cache: a year's results are bit-identical with it, without it,
//! and in any order of scenarios (tested in `pipeline::inputs`).

use super::cache::{Leg, TripCache, TripKey};
use super::draws::{draw_vehicle, Draws};
use super::sim::simulate_year_with;
use super::{ClassYear, World, YearResult};
use crate::charging::spec::Scenario;
use std::collections::HashMap;

/// The trip legs a vehicle's scenarios have simulated, by their inputs.
#[derive(Debug, Default)]
pub struct TripMemo {
    trips: HashMap<TripKey, Leg>,
    /// Trip legs looked up.
    pub hits: u64,
    /// Trip legs simulated.
    pub misses: u64,
}

impl TripCache for TripMemo {
    fn leg(&mut self, key: TripKey, run: impl FnOnce() -> Leg) -> Leg {
        if let Some(x) = self.trips.get(&key) {
            self.hits += 1;
            return *x;
        }
        self.misses += 1;
        let x = run();
        self.trips.insert(key, x);
        x
    }
}

/// One sampled vehicle's draws and the trips it has simulated, shared by
/// its scenarios. Scenarios that reach a trip in the same state at the same
/// time (`immediate`, `balanced` and `smart` do, trip for trip: they deliver
/// the same energy per stay) look the trip up instead of simulating it
/// again. A pure cache keyed by every input of the trip: a year's results
/// are bit-identical with it, without it, and in any order of scenarios.
#[derive(Debug, Default)]
pub struct VehicleMemo {
    /// The vehicle (position `v` of the run) the memo belongs to.
    vehicle: Option<u64>,
    draws: Option<Draws>,
    /// The vehicle's trip legs, with the counts of hits and misses.
    pub trips: TripMemo,
}

impl VehicleMemo {
    /// [`super::simulate_year`] of vehicle `v` (index `index` of `cy`)
    /// under scenario `sc` with distance scale `k`: its draws drawn once,
    /// its trips looked up. A memo of another vehicle is cleared first.
    pub fn year(
        &mut self,
        w: &World,
        cy: &ClassYear,
        (v, index): (u64, u64),
        sc: &Scenario,
        k: f64,
    ) -> YearResult {
        if self.vehicle != Some(v) {
            self.vehicle = Some(v);
            self.trips.trips.clear();
            self.draws = None;
        }
        let d = self.draws.get_or_insert_with(|| draw_vehicle(w, cy, index));
        simulate_year_with(w, cy, d, sc, k, &mut self.trips)
    }

    /// The draws of the vehicle of the last [`VehicleMemo::year`].
    pub fn draws(&self) -> &Draws {
        self.draws.as_ref().expect("VehicleMemo::year first")
    }
}
