//! A sampled vehicle's memo (MODEL.md §15.7: a vehicle's scenarios share
//! its draws): its draws, drawn once, and each trip leg it has simulated,
//! keyed by the leg's exact inputs. `immediate`, `balanced` and `smart`
//! deliver the same energy per stay in whole nWh
//! ([`super::charge::add_energy_evenly`]), so they reach every trip in the
//! same state and two of them look all their trips up. A pure cache: a
//! year's results are bit-identical with it, without it, and in any order
//! of scenarios (tested in `run.rs`).

use super::spec::Scenario;
use super::year::{draw_vehicle, year_with, ClassYear, Draws, World, YearResult};
use crate::sim::summary::TripSummary;
use std::collections::HashMap;

/// What a simulated trip (or part) books into the year.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Driven {
    pub(super) end_soc: f64,
    pub(super) end_battery_c: f64,
    pub(super) distance_km: f64,
    pub(super) mean_ambient_c: f64,
    /// Steps (seconds) of the route.
    pub(super) steps: f64,
}

impl Driven {
    pub(super) fn of(sm: &TripSummary, steps: usize) -> Self {
        Self {
            end_soc: sm.end_soc,
            end_battery_c: sm.end_battery_c,
            distance_km: sm.distance_km,
            mean_ambient_c: sm.mean_ambient_c,
            steps: steps as f64,
        }
    }
}

/// A trip's inputs beyond the vehicle and its draws, bit for bit:
/// departure, distance left, base trace, SoC, battery temperature, heating
/// and the reserve SoC (where a trip ends short of it).
pub(super) type TripKey = [u64; 7];

/// What a trip (up to the next fast stop) gives: the part driven and the
/// distance it covered; `None` when the SoC is too low to set off.
pub(super) type Leg = Option<(Driven, f64)>;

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
    trips: HashMap<TripKey, Leg>,
    /// Trip legs looked up.
    pub hits: u64,
    /// Trip legs simulated.
    pub misses: u64,
}

impl VehicleMemo {
    /// [`super::year::simulate_year`] of vehicle `v` (index `index` of
    /// `cy`) under scenario `sc` with distance scale `k`: its draws drawn
    /// once, its trips looked up. A memo of another vehicle is cleared
    /// first.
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
            self.trips.clear();
            self.draws = None;
        }
        let d = self.draws.get_or_insert_with(|| draw_vehicle(w, cy, index));
        let mut lookup = Lookup {
            trips: Some(&mut self.trips),
            hits: 0,
            misses: 0,
        };
        let r = year_with(w, cy, d, sc, k, &mut lookup);
        self.hits += lookup.hits;
        self.misses += lookup.misses;
        r
    }

    /// The draws of the vehicle of the last [`VehicleMemo::year`].
    pub fn draws(&self) -> &Draws {
        self.draws.as_ref().expect("VehicleMemo::year first")
    }
}

/// The trips of a year's simulation: looked up in a vehicle's memo, or
/// (`trips: None`) always simulated.
#[derive(Default)]
pub(super) struct Lookup<'a> {
    trips: Option<&'a mut HashMap<TripKey, Leg>>,
    hits: u64,
    misses: u64,
}

impl Lookup<'_> {
    /// The trip of `key`, simulated by `run` unless the memo has it.
    pub(super) fn get(&mut self, key: TripKey, run: impl FnOnce() -> Leg) -> Leg {
        let Some(map) = self.trips.as_deref_mut() else {
            return run();
        };
        if let Some(x) = map.get(&key) {
            self.hits += 1;
            return *x;
        }
        self.misses += 1;
        let x = run();
        map.insert(key, x);
        x
    }
}
