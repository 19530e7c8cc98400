//! Where the year simulation gets a trip's result: a [`TripCache`] is
//! handed each trip leg's exact inputs ([`TripKey`]) and a closure that
//! simulates it, and returns the leg's result ([`Leg`]), simulated or
//! looked up. [`NoCache`] always simulates; the vehicle's memo
//! ([`super::memo::TripMemo`]) keeps what its scenarios simulated. A cache
//! must be pure: the year is bit-identical with any cache.

use crate::sim::summary::TripSummary;

/// What a simulated trip (or part) books into the year.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Driven {
    /// SoC at arrival.
    pub end_soc: f64,
    /// Battery temperature at arrival, °C.
    pub end_battery_c: f64,
    /// Distance driven, km.
    pub distance_km: f64,
    /// Mean ambient of the trip, °C.
    pub mean_ambient_c: f64,
    /// Steps (seconds) of the route.
    pub steps: f64,
}

impl Driven {
    /// The part of a trip's summary the year books, with its route's steps.
    pub fn of(sm: &TripSummary, steps: usize) -> Self {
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
pub type TripKey = [u64; 7];

/// What a trip (up to the next fast stop) gives: the part driven and the
/// distance it covered; `None` when the SoC is too low to set off.
pub type Leg = Option<(Driven, f64)>;

/// A source of trip legs for the year simulation.
pub trait TripCache {
    /// The leg of `key`: looked up, or simulated by `run` (and perhaps kept).
    fn leg(&mut self, key: TripKey, run: impl FnOnce() -> Leg) -> Leg;
}

/// No cache: every leg simulated.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoCache;

impl TripCache for NoCache {
    fn leg(&mut self, _key: TripKey, run: impl FnOnce() -> Leg) -> Leg {
        run()
    }
}
