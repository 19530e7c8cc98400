//! A sampled vehicle's scenario-independent draws (MODEL.md §15.7: its own
//! seeded stream, common to all scenarios): user group, charger draws,
//! terrain and every day's trips under the rules of §15.3.

use super::{ClassYear, World};
use crate::charging::domain::calendar::DayType;
use crate::charging::domain::mobility::{
    draw_day, draw_tour, draw_truck_day, PlannedTrip, UserGroup,
};
use crate::model::terrain::ElevationProfile;
use crate::rng::{StableHasher, Xoshiro256};
use std::sync::Arc;

/// A trip of the year's plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trip {
    /// Day index.
    pub day: u32,
    /// The drawn trip (unscaled distance and duration).
    pub planned: PlannedTrip,
    /// Uniform draw deciding whether a public charger is found at its destination.
    pub u_public: f64,
}

/// The scenario-independent draws of one sampled vehicle (§15.7: its own
/// stream; scenarios share them).
#[derive(Debug, Clone)]
pub struct Draws {
    /// Index of the vehicle within its class.
    pub index: u64,
    /// User group.
    pub group: UserGroup,
    /// Draws for the home charger (share, then socket vs wallbox).
    pub u_home: [f64; 2],
    /// Draw for the workplace charger.
    pub u_work: f64,
    /// The terrain: `None` flat, else the hilly profile.
    pub profile: Arc<ElevationProfile>,
    /// Whether the terrain is hilly.
    pub hilly: bool,
    /// Every trip of the year, in order.
    pub trips: Vec<Trip>,
    /// Days whose draws all broke a rule.
    pub fallback_days: u32,
    /// Σ drawn distances, km (before `k_class`).
    pub unscaled_km: f64,
}

/// The stream of vehicle `index` of a class and year.
pub fn vehicle_rng(seed: u64, class: &str, year: f64, index: u64) -> Xoshiro256 {
    let mut h = StableHasher::new();
    h.write_u64(seed);
    h.write_str("charging-vehicle");
    h.write_str(class);
    h.write_f64(year);
    h.write_u64(index);
    Xoshiro256::seed_from_u64(h.finish())
}

/// Draws vehicle `index` of `cy` (its days under the rules of §15.3,
/// checked before `k_class` scales them: why, at
/// `pipeline::inputs::scale_factors`).
pub fn draw_vehicle(w: &World, cy: &ClassYear, index: u64) -> Draws {
    draw_with(w, cy, index, true)
}

/// The unscaled annual distance of vehicle `index` of `cy`, km (for
/// `k_class`): its draws without building its terrain.
pub fn unscaled_km(w: &World, cy: &ClassYear, index: u64) -> f64 {
    draw_with(w, cy, index, false).unscaled_km
}

/// The draws of vehicle `index`; the hilly profile is built only with
/// `terrain` (its seed is drawn either way, so the stream is the same).
fn draw_with(w: &World, cy: &ClassYear, index: u64, terrain: bool) -> Draws {
    let mut rng = vehicle_rng(w.seed, &cy.class, cy.technology_year, index);
    let u = rng.next_f64();
    let mut acc = 0.0;
    let mut group = cy.users.last().map_or(UserGroup::Free, |g| g.0);
    for &(g, s) in &cy.users {
        acc += s;
        if u < acc {
            group = g;
            break;
        }
    }
    if cy.big_truck {
        group = UserGroup::Depot;
    }
    let u_home = [rng.next_f64(), rng.next_f64()];
    let u_work = rng.next_f64();
    let hilly = rng.next_f64() < cy.hilly_share;
    let terrain_seed = rng.next_u64();
    let profile = if hilly && terrain {
        // A 20 km closed loop of the §3 hills, repeated: every trip starts at its beginning.
        Arc::new(
            ElevationProfile::hilly(20_000.0, 0.03, terrain_seed)
                .unwrap_or_else(|_| ElevationProfile::flat()),
        )
    } else {
        Arc::new(ElevationProfile::flat())
    };
    let mut trips = Vec::new();
    let mut day_trips = Vec::new();
    let mut fallback_days = 0;
    let daily_truck_m = cy.annual_km * 1e3 / 250.0;
    for day in 0..w.timeline.days {
        let dt = w.timeline.day_type(day);
        let workday = dt == DayType::Weekday;
        match group {
            UserGroup::Depot if !workday => day_trips.clear(),
            UserGroup::Depot if cy.big_truck => {
                draw_truck_day(&mut rng, daily_truck_m, &mut day_trips)
            }
            UserGroup::Depot => draw_tour(&w.tables, &mut rng, &mut day_trips),
            g => {
                if !draw_day(&w.tables, &mut rng, g, dt, &mut day_trips) {
                    fallback_days += 1;
                }
            }
        }
        for p in &day_trips {
            trips.push(Trip {
                day: day as u32,
                planned: *p,
                u_public: rng.next_f64(),
            });
        }
    }
    let unscaled_km = trips.iter().map(|t| t.planned.distance_m).sum::<f64>() / 1e3;
    Draws {
        index,
        group,
        u_home,
        u_work,
        profile,
        hilly,
        trips,
        fallback_days,
        unscaled_km,
    }
}
