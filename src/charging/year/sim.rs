//! One vehicle-year (MODEL.md §15.1–§15.4): its scenario-independent
//! draws (user group, chargers, terrain, every day's trips), then, per
//! scenario, every trip simulated by the vehicle model at its own hours of
//! the weather year with the battery state carried from trip to trip,
//! parking, charging and en-route fast stops. Pure.

use super::calendar::{Timeline, DAY_S, SLOT_S};
use super::charge::{
    add_energy_evenly, add_plugged, add_profile, to_nwh, window_intervals, FastCharge, Location,
    SlotPiece, NWH_PER_KWH,
};
use super::hourly::Hourly;
use super::memo::{Driven, Lookup};
use super::mobility::{
    draw_day, draw_tour, draw_truck_day, MobilityTables, Place, PlannedTrip, UserGroup,
};
use super::spec::{Scenario, Strategy};
use super::trace::Traces;
use crate::climate::Climate;
use crate::model::terrain::ElevationProfile;
use crate::model::tire::Surface;
use crate::model::vehicle::Vehicle;
use crate::rng::{StableHasher, Xoshiro256};
use crate::sim::record::{NoRecord, StepRecord};
use crate::sim::summary::TripStatus;
use crate::sim::{run_trip, Conditions, Extensions, HeatingStrategy, Route};
use std::sync::Arc;

/// SoC at the first departure of the year (§15.2).
const START_SOC: f64 = 0.8;
/// DC fast charging stops at this SoC (§15.4).
const FAST_TO_SOC: f64 = 0.8;
/// Parked pack time constant without a conductance, s (**Decision** 8 h, §15.2).
const TAU_PARK_DEFAULT_S: f64 = 8.0 * 3600.0;
/// Public AC needs a stop of at least this long, s.
const PUBLIC_MIN_STAY_S: f64 = 30.0 * 60.0;
/// Consumption assumed for the `window` feasibility check until the first
/// trip of the year has been driven, kWh stored per km (**Decision**: a
/// conservative figure that errs toward charging).
const FIRST_ESTIMATE_KWH_PER_KM: f64 = 0.5;
/// Fast stops within one trip before the rest counts as unmet.
const MAX_FAST_STOPS: usize = 20;

/// What every vehicle of a class and technology year shares.
#[derive(Debug, Clone)]
pub struct ClassYear {
    /// Class name of the fleet.
    pub class: String,
    /// Index of the class in the run.
    pub class_index: usize,
    /// Technology year.
    pub technology_year: f64,
    /// The vehicle.
    pub vehicle: Arc<Vehicle>,
    /// Big trucks tour from a depot with their own day (§15.3).
    pub big_truck: bool,
    /// User-group shares `(group, share)`.
    pub users: Vec<(UserGroup, f64)>,
    /// Share of hilly terrain.
    pub hilly_share: f64,
    /// Vehicles of the stock each sampled one stands for.
    pub represents: f64,
    /// Annual distance of the fleet file, km.
    pub annual_km: f64,
    /// Greenhouse-gas factors of the trips (the default set at the technology year).
    pub ghg: crate::ghg::GhgParams,
}

/// The run-wide inputs of a vehicle-year.
#[derive(Debug, Clone)]
pub struct World {
    /// Timeline of the weather year.
    pub timeline: Timeline,
    /// Hourly ambient temperature, °C.
    pub weather: Hourly,
    /// Zone and sun.
    pub climate: Climate,
    /// Mobility tables.
    pub tables: MobilityTables,
    /// Trip traces.
    pub traces: Traces,
    /// Extensions of the model variant.
    pub extensions: Extensions,
    /// Heating strategy of the trips.
    pub heating: HeatingStrategy,
    /// Wall → battery terminals.
    pub charger_efficiency: f64,
    /// Spec seed.
    pub seed: u64,
}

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
/// checked before `k_class` scales them: why, at `run::scale_factors`).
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
        let workday = dt == super::calendar::DayType::Weekday;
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

/// One plugged stay (the `sessions/` row).
#[derive(Debug, Clone, PartialEq)]
pub struct Session {
    /// Location.
    pub location: Location,
    /// Station power, kW.
    pub station_kw: f64,
    /// Plug-in, `t`.
    pub plug_in_t: f64,
    /// Plug-out, `t`.
    pub plug_out_t: f64,
    /// SoC at plug-in and plug-out.
    pub soc_in: f64,
    /// SoC at plug-out.
    pub soc_out: f64,
    /// Wall energy, kWh: charging and, where the vehicle preconditioned
    /// on the plug before leaving, [`Session::precondition_kwh`].
    pub wall_kwh: f64,
    /// Of `wall_kwh`, the preconditioning heat drawn before departure, kWh.
    pub precondition_kwh: f64,
    /// Whether `window` charged (or preconditioned) this home stay outside
    /// its window because the next day needed it (counted in
    /// [`YearTotals::window_overrides`]).
    pub window_override: bool,
}

/// A home/work/depot stay whose energy `smart` places later (§15.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexStay {
    /// Plug-in, `t`.
    pub t_in: f64,
    /// Plug-out, `t`.
    pub t_out: f64,
    /// Wall energy to place, kWh.
    pub wall_kwh: f64,
    /// Wall power limit, kW.
    pub kw: f64,
    /// Location.
    pub location: Location,
    /// Day index of the plug-in (the placement round).
    pub day: u32,
}

/// Everything one vehicle-year reports (the `vehicles/` row and more).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct YearTotals {
    /// Trips driven.
    pub trips: u64,
    /// Distance driven, km.
    pub km: f64,
    /// Stored energy debited by driving (preheating from the battery included), kWh.
    pub driving_kwh: f64,
    /// Stored energy charged, kWh.
    pub stored_charged_kwh: f64,
    /// Every kWh drawn from the wall, by location ([`Location::index`]):
    /// charging and preconditioning. Σ = the vehicle-year's wall energy,
    /// which the demand table sums to.
    pub wall_kwh: [f64; 5],
    /// Of the wall energy, what charged the battery, kWh
    /// (`stored_charged_kwh` / (η_charger·η_ch)).
    pub charge_wall_kwh: f64,
    /// Of the wall energy, the preconditioning heat drawn on the plug
    /// before departure, kWh (`charge_wall_kwh` + this = Σ `wall_kwh`).
    pub precondition_wall_kwh: f64,
    /// Fast stops, their wall energy and minutes.
    pub fast_stops: u64,
    /// Wall energy of the fast stops, kWh.
    pub fast_kwh: f64,
    /// Minutes of the fast stops.
    pub fast_minutes: f64,
    /// Lowest SoC of the year.
    pub min_soc: f64,
    /// SoC at the first departure and at the year's end.
    pub start_soc: f64,
    /// SoC at the end of the year.
    pub end_soc: f64,
    /// Minutes trips departed after their drawn time.
    pub shifted_minutes: f64,
    /// `window` home stays that charged or preconditioned outside the
    /// window (the next day needed it).
    pub window_overrides: u64,
    /// Distance that could not be driven, km.
    pub unmet_km: f64,
    /// Σ over trips of their mean ambient, for the mean, °C.
    pub ambient_sum_c: f64,
    /// Largest wall power used, kW (for the coincidence factor).
    pub max_station_kw: f64,
}

/// A simulated vehicle-year of one scenario.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct YearResult {
    /// Totals.
    pub totals: YearTotals,
    /// Sessions.
    pub sessions: Vec<Session>,
    /// Slot pieces of every session but `smart`'s flexible ones.
    pub pieces: Vec<SlotPiece>,
    /// `smart`'s stays to place.
    pub flexible: Vec<FlexStay>,
    /// Home and workplace charger powers, kW (0 without).
    pub home_kw: f64,
    /// Workplace charger power, kW.
    pub work_kw: f64,
    /// Depot charger power of a `depot` user, kW (0 for the others).
    pub depot_kw: f64,
}

/// The state that goes from trip to trip.
struct State {
    soc: f64,
    t_batt: f64,
    kwh_per_km: f64,
}

/// Simulates the year of `d` under scenario `sc` with distance scale `k`.
pub fn simulate_year(w: &World, cy: &ClassYear, d: &Draws, sc: &Scenario, k: f64) -> YearResult {
    year_with(w, cy, d, sc, k, &mut Lookup::default())
}

pub(super) fn year_with(
    w: &World,
    cy: &ClassYear,
    d: &Draws,
    sc: &Scenario,
    k: f64,
    memo: &mut Lookup<'_>,
) -> YearResult {
    let v = &cy.vehicle;
    let b = &v.battery;
    let st = &sc.stations;
    let eta = w.charger_efficiency * b.eta_charge;
    let tl = &w.timeline;
    let end = tl.end_s();
    // `charge_to` lies inside the vehicle's SoC window (checked when the
    // run's inputs are read: `run::prepare`): every kWh booked reaches the
    // battery, none is cut off by the window's top.
    debug_assert!(
        st.charge_to <= b.soc_max,
        "{} > {}",
        st.charge_to,
        b.soc_max
    );
    let home_kw = if d.u_home[0] < st.home_share && d.group != UserGroup::Depot {
        if d.u_home[1] < st.home_low_share {
            st.home_low_kw
        } else {
            st.home_kw
        }
    } else {
        0.0
    };
    let work_kw = if d.group == UserGroup::Worker && d.u_work < st.work_share {
        st.work_kw
    } else {
        0.0
    };
    let mut r = YearResult {
        home_kw,
        work_kw,
        ..YearResult::default()
    };
    let depot_kw = if cy.big_truck {
        st.depot_big_truck_kw
    } else {
        st.depot_kw
    };
    if d.group == UserGroup::Depot {
        r.depot_kw = depot_kw;
    }
    // The §7 charge limit on the wall side.
    let limit_kw = b.max_charge_w / 1e3 / eta;
    let mut s = State {
        soc: START_SOC,
        t_batt: f64::NAN,
        kwh_per_km: FIRST_ESTIMATE_KWH_PER_KM,
    };
    r.totals.start_soc = START_SOC;
    r.totals.min_soc = START_SOC;
    let base = if d.group == UserGroup::Depot {
        Place::Depot
    } else {
        Place::Home
    };
    let mut place = base;
    let mut arrived = 0.0;
    let mut free_from = 0.0;
    let mut shift_day = u32::MAX;
    let mut shift = 0.0;
    let mut trace = Vec::new();
    for (i, trip) in d.trips.iter().enumerate() {
        let planned = tl.t_of_local(trip.day as usize, trip.planned.dep_s);
        if trip.day != shift_day {
            shift_day = trip.day;
            shift = 0.0;
        }
        let dep = (planned + shift).max(free_from);
        if dep >= end {
            break;
        }
        shift = dep - planned;
        r.totals.shifted_minutes += shift / 60.0;
        let next_home_km = if sc.strategy == Strategy::Window {
            d.trips[i..]
                .iter()
                .take_while(|t| t.planned.dest != base)
                .chain(d.trips[i..].iter().find(|t| t.planned.dest == base))
                .map(|t| t.planned.distance_m * k / 1e3)
                .sum::<f64>()
        } else {
            0.0
        };
        let kw = StayKw {
            home: r.home_kw,
            work: r.work_kw,
            depot: depot_kw,
            limit: limit_kw,
            eta,
        };
        // The first trip of the year starts at SoC 0.8 (§15.2): the time
        // before it is not simulated (a stay there would charge every
        // vehicle of the fleet from the year's first instant at once).
        let plugged = if i == 0 {
            None
        } else {
            stay(
                w,
                cy,
                sc,
                &mut s,
                &mut r,
                place,
                arrived,
                dep,
                Some(trip),
                kw,
                next_home_km,
            )
        };
        if s.t_batt.is_nan() {
            // The first trip of the year starts at ambient (§15.2).
            s.t_batt = w.weather.at(dep);
        }
        // Preconditioning on the plug (§15.4) was drawn in the stay: the
        // trip starts with the preheated pack and heats nothing itself.
        let mut heating = w.heating;
        if w.heating == HeatingStrategy::Preheat && plugged.is_some() {
            heating = HeatingStrategy::None;
        }
        let distance_m = trip.planned.distance_m * k;
        let mean_kmh = trip.planned.distance_m / trip.planned.duration_s.max(1.0) * 3.6;
        let arrival = drive(
            w,
            cy,
            d,
            sc,
            &mut s,
            &mut r,
            dep,
            distance_m,
            Traces::pick(mean_kmh),
            heating,
            &mut trace,
            memo,
        );
        r.totals.trips += 1;
        place = trip.planned.dest;
        arrived = arrival.min(end);
        free_from = arrival + 15.0 * 60.0;
    }
    // The last stay runs to the end of the year (a vehicle that never
    // departs keeps its start state).
    let kw = StayKw {
        home: r.home_kw,
        work: r.work_kw,
        depot: depot_kw,
        limit: limit_kw,
        eta,
    };
    if r.totals.trips > 0 {
        stay(
            w, cy, sc, &mut s, &mut r, place, arrived, end, None, kw, 0.0,
        );
    }
    r.totals.end_soc = s.soc;
    r.totals.stored_charged_kwh = r.totals.charge_wall_kwh * eta;
    r
}

/// Whether every 15-minute slot that `[t0, t1)` touches starts inside the
/// daily local window `window_h` (the test [`window_intervals`] makes).
fn inside_window(t0: f64, t1: f64, window_h: [f64; 2], tl: &Timeline) -> bool {
    let iv = window_intervals(t0, t1, window_h[0], window_h[1], |t| tl.local_s(t));
    iv.iter().map(|(a, e)| e - a).sum::<f64>() >= t1 - t0
}

/// Station powers of a vehicle, kW, and its charging efficiency.
#[derive(Debug, Clone, Copy)]
struct StayKw {
    home: f64,
    work: f64,
    depot: f64,
    limit: f64,
    eta: f64,
}

/// Parks from `t_a` to `t_d` at `place`: the pack relaxes toward ambient
/// and, where a station is found and the rules plug in, charges by the
/// scenario's strategy. Returns the location plugged in at, if any.
#[allow(clippy::too_many_arguments)]
fn stay(
    w: &World,
    cy: &ClassYear,
    sc: &Scenario,
    s: &mut State,
    r: &mut YearResult,
    place: Place,
    t_a: f64,
    t_d: f64,
    next: Option<&Trip>,
    kw: StayKw,
    next_km: f64,
) -> Option<Location> {
    let b = &cy.vehicle.battery;
    let tl = &w.timeline;
    let slots = tl.slots();
    let st = &sc.stations;
    if t_d <= t_a {
        return None;
    }
    // Parked pack: dT/dt = −(T − T_amb)/τ per slot with the slot's mean
    // ambient (linear between the hours, so the mid-slot value).
    if !s.t_batt.is_nan() {
        let tau = if b.conductance_wpk > 0.0 {
            b.heat_capacity_jpk / b.conductance_wpk
        } else {
            TAU_PARK_DEFAULT_S
        };
        let mut a = t_a;
        while a < t_d {
            let bnd = ((a / SLOT_S).floor() + 1.0) * SLOT_S;
            let e = bnd.min(t_d);
            let amb = w.weather.at(0.5 * (a + e));
            s.t_batt = amb + (s.t_batt - amb) * (-(e - a) / tau).exp();
            a = e;
        }
    }
    let (loc, station_kw, threshold) = match place {
        Place::Home if kw.home > 0.0 => (Location::Home, kw.home, st.plug_in_below_soc.home),
        Place::Workplace if kw.work > 0.0 => {
            (Location::Workplace, kw.work, st.plug_in_below_soc.workplace)
        }
        Place::Depot => (Location::Depot, kw.depot, st.plug_in_below_soc.depot),
        p if p.public_eligible()
            && t_d - t_a >= PUBLIC_MIN_STAY_S
            && next_public_draw(next) < st.public_share =>
        {
            (Location::Public, st.public_kw, st.plug_in_below_soc.public)
        }
        _ => return None,
    };
    if s.soc >= threshold {
        return None;
    }
    let rated_kwh = b.rated_j / 3.6e6;
    let p = station_kw.min(kw.limit);
    let need_wall = ((st.charge_to - s.soc).max(0.0) * rated_kwh) / kw.eta;
    // Preconditioning (§15.4): with `preheat`, the departure heat of a
    // plugged-in vehicle comes from the wall, in the slot before it leaves
    // or longer where the station's power needs it (a 3.7 kW socket takes
    // 32 min for 2 kWh). The stay charges before that, so the wall never
    // draws more than the station gives; a stay too short for the whole
    // heat preheats what it can.
    let (pre_kwh, pre_dk) = match next {
        Some(_) if w.heating == HeatingStrategy::Preheat => {
            let dk = b.max_preheat_k.min(b.voltage.t0_c - s.t_batt);
            if dk > 0.0 {
                let wall = b.heat_capacity_jpk * dk / 3.6e6 / w.charger_efficiency;
                let most = station_kw * (t_d - t_a) / 3600.0;
                (wall.min(most), dk * (most / wall).min(1.0))
            } else {
                (0.0, 0.0)
            }
        }
        _ => (0.0, 0.0),
    };
    let pre_s = if pre_kwh > 0.0 {
        (pre_kwh / station_kw * 3600.0).max(SLOT_S).min(t_d - t_a)
    } else {
        0.0
    };
    // The charge ends where the preheating begins.
    let t_d_stay = t_d;
    let t_d = t_d - pre_s;
    let stay_h = (t_d - t_a) / 3600.0;
    let strategy = if loc == Location::Public {
        Strategy::Immediate
    } else {
        sc.strategy
    };
    let soc_in = s.soc;
    let mut wall = 0.0;
    let mut overridden = false;
    // The stay's energy in whole nWh: `immediate`, `balanced` and `smart`
    // deliver exactly this, so the battery leaves with the same state
    // whichever of them charges (and the trips that follow are the same).
    let stay_nwh = to_nwh(need_wall.min(p * stay_h));
    // Full power from plug-in until the energy is in or the stay ends.
    let immediate = |r: &mut YearResult| -> f64 {
        let e = stay_nwh as f64 / NWH_PER_KWH;
        let t_end = (t_a + e / p * 3600.0).min(t_d);
        let wall = add_energy_evenly(&mut r.pieces, loc, t_a, t_end, stay_nwh, slots);
        add_plugged(&mut r.pieces, loc, t_end, t_d, slots);
        wall
    };
    match strategy {
        Strategy::Immediate => wall = immediate(r),
        Strategy::Balanced => {
            wall = add_energy_evenly(&mut r.pieces, loc, t_a, t_d, stay_nwh, slots);
        }
        Strategy::Window if loc == Location::Home => {
            let iv = window_intervals(t_a, t_d, st.window_h[0], st.window_h[1], |t| tl.local_s(t));
            let window_h: f64 = iv.iter().map(|(a, e)| e - a).sum::<f64>() / 3600.0;
            let e_win = need_wall.min(p * window_h);
            let soc_after = s.soc + e_win * kw.eta / rated_kwh;
            let need_next = next_km * s.kwh_per_km / rated_kwh;
            if next.is_some()
                && soc_after - need_next < st.reserve_soc
                && e_win < need_wall
                && window_h < stay_h
            {
                // The next day's trips would not be feasible: the window is
                // ignored for this stay (counted; a window that holds the
                // whole stay has nothing to ignore).
                r.totals.window_overrides += 1;
                overridden = true;
                wall = immediate(r);
            } else {
                // Full power from the window's start, in whole nWh: where
                // the window holds the stay's energy it delivers exactly
                // `stay_nwh`, as `immediate` does, so the battery leaves
                // in the same state and the trips that follow are
                // `immediate`'s (looked up in the memo).
                let total_nwh = if e_win >= need_wall {
                    stay_nwh
                } else {
                    to_nwh(e_win)
                };
                let (mut taken, mut done_nwh) = (0.0, 0u64);
                let mut at = t_a;
                let last = iv.len().saturating_sub(1);
                for (j, (a, e)) in iv.into_iter().enumerate() {
                    add_plugged(&mut r.pieces, loc, at, a, slots);
                    let take = (e_win - taken).min(p * (e - a) / 3600.0);
                    taken += take;
                    let t_end = a + take / p * 3600.0;
                    // The last interval, or all of it taken (to below half
                    // a nWh of float rounding): the stay's total.
                    let upto = if j == last || e_win - taken < 0.5 / NWH_PER_KWH {
                        total_nwh
                    } else {
                        to_nwh(taken).min(total_nwh)
                    };
                    wall += add_energy_evenly(&mut r.pieces, loc, a, t_end, upto - done_nwh, slots);
                    done_nwh = upto;
                    add_plugged(&mut r.pieces, loc, t_end, e, slots);
                    at = e;
                }
                add_plugged(&mut r.pieces, loc, at, t_d, slots);
            }
        }
        // `window` acts at home only.
        Strategy::Window => wall = immediate(r),
        Strategy::Smart => {
            // Energy as `immediate` delivers it; its timing is placed later
            // against the signal (plugged time counted now).
            // Stays lie inside the year (the loop clips them at its end).
            wall = stay_nwh as f64 / NWH_PER_KWH;
            if wall > 0.0 {
                r.flexible.push(FlexStay {
                    t_in: t_a,
                    t_out: t_d,
                    wall_kwh: wall,
                    kw: p,
                    location: loc,
                    day: (t_a / DAY_S) as u32,
                });
            }
            add_plugged(&mut r.pieces, loc, t_a, t_d, slots);
        }
    }
    if wall > 0.0 {
        r.totals.max_station_kw = r.totals.max_station_kw.max(p);
    }
    r.totals.wall_kwh[loc.index()] += wall;
    r.totals.charge_wall_kwh += wall;
    s.soc = (s.soc + wall * kw.eta / rated_kwh).min(b.soc_max);
    let mut pre = 0.0;
    if pre_kwh > 0.0 {
        pre = add_profile(
            &mut r.pieces,
            loc,
            t_d,
            t_d_stay,
            slots,
            |a, e| pre_kwh * (e - a) / pre_s,
            true,
        );
        // Drawn from the wall like any charge: in the location's wall
        // energy and the session (the demand table holds it there too).
        r.totals.precondition_wall_kwh += pre;
        r.totals.wall_kwh[loc.index()] += pre;
        s.t_batt += pre_dk;
        // `window` at home: heat drawn outside the window is an override
        // like a charge outside it.
        if strategy == Strategy::Window
            && loc == Location::Home
            && !overridden
            && !inside_window(t_d, t_d_stay, st.window_h, tl)
        {
            overridden = true;
            r.totals.window_overrides += 1;
        }
    }
    r.sessions.push(Session {
        location: loc,
        station_kw,
        plug_in_t: t_a,
        plug_out_t: t_d_stay,
        soc_in,
        soc_out: s.soc,
        wall_kwh: wall + pre,
        precondition_kwh: pre,
        window_override: overridden,
    });
    Some(loc)
}

/// The public-charger draw of the stop a trip leaves from (the previous
/// trip's destination): the next trip carries it.
fn next_public_draw(next: Option<&Trip>) -> f64 {
    next.map_or(1.0, |t| t.u_public)
}

/// Drives one trip of `distance_m` from `dep` on base trace `base`, with
/// fast stops where the SoC would fall below the reserve. Returns the
/// arrival `t`.
#[allow(clippy::too_many_arguments)]
fn drive(
    w: &World,
    cy: &ClassYear,
    d: &Draws,
    sc: &Scenario,
    s: &mut State,
    r: &mut YearResult,
    dep: f64,
    distance_m: f64,
    base: usize,
    heating: HeatingStrategy,
    trace: &mut Vec<f64>,
    memo: &mut Lookup<'_>,
) -> f64 {
    let v = &cy.vehicle;
    let b = &v.battery;
    let rated_kwh = b.rated_j / 3.6e6;
    let eta = w.charger_efficiency * b.eta_charge;
    let reserve = sc.stations.reserve_soc;
    let slots = w.timeline.slots();
    let mut t = dep;
    let mut left = distance_m;
    let mut heating = heating;
    for stop in 0..=MAX_FAST_STOPS {
        if left <= 0.5 {
            break;
        }
        // Too low to leave: charge first.
        let mut sum = None;
        if s.soc > reserve {
            let key = [
                t.to_bits(),
                left.to_bits(),
                base as u64,
                s.soc.to_bits(),
                s.t_batt.to_bits(),
                heating as u64,
                reserve.to_bits(),
            ];
            let c = conditions(w, cy, s, heating);
            sum = memo.get(key, || {
                w.traces.build(base, left, trace);
                let route = route_for(w, d, t, trace);
                let full = run_trip(v, &route, &c, &mut NoRecord);
                if full.status == TripStatus::Completed && full.end_soc >= reserve {
                    return Some((Driven::of(&full, route.steps()), left));
                }
                // Where does the SoC first fall below the reserve?
                let mut rec: Vec<StepRecord> = Vec::with_capacity(route.steps());
                run_trip(v, &route, &c, &mut rec);
                let k = rec
                    .iter()
                    .position(|x| x.soc < reserve)
                    .unwrap_or(rec.len().saturating_sub(1));
                (k > 0).then(|| {
                    let mut cut: Vec<f64> = trace[..=k].to_vec();
                    let mut vv = *cut.last().unwrap_or(&0.0);
                    while vv > 0.0 {
                        vv = (vv - 1.5).max(0.0);
                        cut.push(vv);
                    }
                    let route_a = route_for(w, d, t, &cut);
                    let part = run_trip(v, &route_a, &c, &mut NoRecord);
                    (Driven::of(&part, route_a.steps()), part.distance_km * 1e3)
                })
            });
        }
        if let Some((sm, covered)) = sum {
            record_trip(s, r, &sm, rated_kwh);
            t += sm.steps;
            left = (left - covered).max(0.0);
            heating = HeatingStrategy::None;
            if left <= 0.5 {
                break;
            }
        }
        if stop == MAX_FAST_STOPS || s.soc >= FAST_TO_SOC {
            break;
        }
        // Fast stop: DC to 0.8 (§15.4).
        let kw = sc.stations.fast_kw.min(b.max_charge_w / 1e3 / eta);
        let f = FastCharge::new(s.soc, kw, kw * eta / rated_kwh);
        let soc_in = s.soc;
        let wall = add_profile(
            &mut r.pieces,
            Location::Fast,
            t,
            t + f.duration_s(),
            slots,
            |a, e| f.energy_kwh(a - t, e - t),
            true,
        );
        r.totals.wall_kwh[Location::Fast.index()] += wall;
        r.totals.charge_wall_kwh += wall;
        r.totals.fast_stops += 1;
        r.totals.fast_kwh += wall;
        r.totals.fast_minutes += f.duration_s() / 60.0;
        r.totals.max_station_kw = r.totals.max_station_kw.max(kw);
        s.soc = (s.soc + wall * eta / rated_kwh).min(b.soc_max);
        r.sessions.push(Session {
            location: Location::Fast,
            station_kw: sc.stations.fast_kw,
            plug_in_t: t,
            plug_out_t: t + f.duration_s(),
            soc_in,
            soc_out: s.soc,
            wall_kwh: wall,
            precondition_kwh: 0.0,
            window_override: false,
        });
        t += f.duration_s();
    }
    if left > 0.5 {
        r.totals.unmet_km += left / 1e3;
    }
    t
}

/// Books a driven trip (or part) into the state and totals.
fn record_trip(s: &mut State, r: &mut YearResult, sm: &Driven, rated_kwh: f64) {
    let debit = (s.soc - sm.end_soc) * rated_kwh;
    r.totals.driving_kwh += debit;
    r.totals.km += sm.distance_km;
    r.totals.ambient_sum_c += sm.mean_ambient_c;
    if sm.distance_km > 0.5 {
        s.kwh_per_km = (debit / sm.distance_km).max(0.0);
    }
    s.soc = sm.end_soc;
    s.t_batt = sm.end_battery_c;
    r.totals.min_soc = r.totals.min_soc.min(s.soc);
}

/// The route of a trace departing at `t`: ambient from the weather year at
/// each step's mid-time, daylight from the climate's sun times.
fn route_for(w: &World, d: &Draws, t: f64, trace: &[f64]) -> Route {
    let n = trace.len().saturating_sub(1);
    let mid = |k: usize| t + k as f64 + 0.5;
    let ambient_c: Vec<f64> = (0..n).map(|k| w.weather.at(mid(k))).collect();
    let mut day = usize::MAX;
    let mut sun = (0.0, 0.0);
    let daylight: Vec<bool> = (0..n)
        .map(|k| {
            let tm = mid(k);
            // `floor` by truncation (the same for every quotient: both give
            // 0 below 1) and the remainder by one subtraction where it lands
            // in [0, DAY_S): `tm` and `dd · DAY_S` are multiples of tm's
            // ulp, so their difference, smaller than `tm`, is exact, as
            // `rem_euclid` is. Bit for bit the same, without libm calls.
            let dd = (tm / DAY_S) as usize;
            if dd != day {
                day = dd;
                let st = w.climate.sun_times(w.timeline.day_of_year(dd).min(365));
                sun = (st.sunrise_h, st.sunset_h);
            }
            let mut r = tm - dd as f64 * DAY_S;
            if !(0.0..DAY_S).contains(&r) {
                r = tm.rem_euclid(DAY_S);
            }
            let h = r / 3600.0;
            sun.0 <= h && h < sun.1
        })
        .collect();
    let nominal: f64 = trace.windows(2).map(|p| 0.5 * (p[0] + p[1])).sum();
    Route {
        cycle_name: "charging_trip".into(),
        dt_s: 1.0,
        target_mps: trace.to_vec(),
        ambient_c,
        daylight,
        departure_ambient_c: w.weather.at(t),
        departure_std_s: t.rem_euclid(365.0 * DAY_S),
        profile: d.profile.clone(),
        nominal_distance_m: nominal,
        key_off: Vec::new(),
    }
}

fn conditions(w: &World, cy: &ClassYear, s: &State, heating: HeatingStrategy) -> Conditions {
    Conditions {
        surface: Surface::Asphalt,
        base_altitude_m: 400.0,
        head_wind_mps: 0.0,
        air_density_uses_temperature: false,
        heating,
        start_soc: s.soc,
        extensions: w.extensions,
        accessories_on: true,
        warm_tires: false,
        battery_start_c: Some(s.t_batt),
        air_density_kgpm3: None,
        cabin_start: crate::model::cabin::CabinStart::Ambient,
        cold_tyre_factor: None,
        ghg: cy.ghg,
    }
}

#[cfg(test)]
#[path = "year_tests.rs"]
mod tests;
