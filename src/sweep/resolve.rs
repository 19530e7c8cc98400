//! Cell resolution: a cell's parameters → the [`ResolvedTrip`] the step
//! loop runs. Reads the files the spec names (vehicle files, cycle CSVs,
//! profiles, climates) through `sim::config`; caches what cells share.
//!
//! Three caches, each keyed by a [`StableHasher`] hash of only the axis
//! values that matter to it (the base is the same for every cell):
//! the [`TripConfig`] (every non-vehicle axis), the vehicle (`vehicle`,
//! `technology_year`, `conditions` and the `vehicle.*` overrides) and the
//! route ([`ROUTE_FIELDS`]). So a 10,000-cell sweep over vehicle parameters
//! builds each of its few routes once. A full cache starts over (it is
//! cleared and refills with what the next cells use, which follows the
//! grid's order): correct, at most slower, and memory stays bounded however
//! large the grid. The caps keep that bound small next to the rest of a run
//! (a vehicle is ~3 kB and builds in microseconds; a route is ~100 kB and
//! takes a millisecond or more). Failures are cached too, as their message.
//! A 64-bit key collision would merge two cells' inputs; at 2⁻⁶⁴ per pair
//! that is accepted.

use super::cell::ParamValue;
use super::error::{chain, CellError};
use super::grid::{Cell, Grid};
use super::paths::{
    number_at, set_leaf, CERTIFICATION_VEHICLE_FIELDS, GHG_PREFIX, ROUTE_FIELDS, VEHICLE_FIELDS,
    VEHICLE_PREFIX,
};
use super::sample::is_meta_axis;
use super::Plan;
use crate::model::vehicle::Vehicle;
use crate::rng::StableHasher;
use crate::sim::config::{
    vehicle_from_table, vehicle_toml, vehicle_toml_for, ConfigError, ResolvedTrip, TripConfig,
};
use crate::sim::Route;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Cache caps (entries): a few MB of trip configs and vehicles at most
/// (cheap to rebuild), more room for routes (expensive ones).
const TRIP_CACHE_CAP: usize = 1 << 12;
const VEHICLE_CACHE_CAP: usize = 1 << 9;
const ROUTE_CACHE_CAP: usize = 256;

type Built<T> = Result<Arc<T>, Arc<str>>;

/// A bounded map from key to built value or failure message.
#[derive(Debug)]
struct Cache<T> {
    map: Mutex<HashMap<u64, Built<T>>>,
    cap: usize,
}

impl<T> Cache<T> {
    fn new(cap: usize) -> Self {
        Self {
            map: Mutex::new(HashMap::new()),
            cap,
        }
    }

    /// The cached entry, or `build()`'s result, cached (a full cache is
    /// cleared first). The lock is not held while building, so workers
    /// build distinct keys in parallel; two racing on one key both build
    /// it, and one result is kept.
    fn get_or(&self, key: u64, build: impl FnOnce() -> Result<T, String>) -> Built<T> {
        // A poisoned lock only means another worker panicked while holding
        // it; the map itself is always consistent (single insert/get calls).
        if let Some(hit) = self.map.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
            return hit.clone();
        }
        let built: Built<T> = build().map(Arc::new).map_err(Arc::from);
        let mut map = self.map.lock().unwrap_or_else(|e| e.into_inner());
        if map.len() >= self.cap && !map.contains_key(&key) {
            map.clear();
        }
        map.entry(key).or_insert_with(|| built.clone()).clone()
    }

    fn len(&self) -> usize {
        self.map.lock().unwrap_or_else(|e| e.into_inner()).len()
    }
}

/// What an axis contributes to.
#[derive(Debug, Clone)]
struct Role {
    /// `Some(relative path)` for a `vehicle.*` override; `None` for a trip field.
    vehicle_path: Option<String>,
    in_vehicle_key: bool,
    in_route_key: bool,
    /// A design column of a sample (`sample_row`, …): recorded, not simulated.
    design_only: bool,
    /// A sampled factor on the vehicle's own value (`relative = true`).
    relative: bool,
}

/// The shared, immutable part of resolution plus the caches.
pub(crate) struct Core {
    grid: Grid,
    base_dir: PathBuf,
    roles: Vec<Role>,
    /// Base trip fields (and the sweep seed unless the spec sets `seed`).
    base_trip: toml::Table,
    /// Base `vehicle.*` overrides (relative path, value).
    base_vehicle: Vec<(String, toml::Value)>,
    /// Vehicle trees by preset name or path, loaded once.
    vehicle_tables: HashMap<String, Result<(toml::Table, PathBuf), String>>,
    trips: Cache<TripConfig>,
    vehicles: Cache<Vehicle>,
    routes: Cache<Route>,
}

/// Resolves cells to simulation inputs. `Sync`: share one across rayon
/// workers; clones share the caches.
#[derive(Debug, Clone)]
pub struct Resolver {
    core: Arc<Core>,
}

impl std::fmt::Debug for Core {
    /// Sizes only: the caches hold whole routes.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (trips, vehicles, routes) = self.cache_sizes();
        f.debug_struct("Core")
            .field("base_dir", &self.base_dir)
            .field("cached_trips", &trips)
            .field("cached_vehicles", &vehicles)
            .field("cached_routes", &routes)
            .finish_non_exhaustive()
    }
}

impl Core {
    /// Builds the resolver core of a parsed and path-checked spec.
    pub(crate) fn new(spec: &super::SweepSpec, grid: Grid, base_dir: PathBuf) -> Self {
        // On the certification bench the mission sets the payload, so the
        // vehicle depends on the driver and cycle too (only then: other
        // sweeps keep sharing one vehicle across drivers).
        let certification = |v: &ParamValue| matches!(v, ParamValue::Str(s) if **s == *crate::sim::bench::Bench::Certification.name());
        let uses_certification = grid
            .base()
            .iter()
            .any(|(k, v)| &**k == "conditions" && certification(v))
            || grid.axis_names().iter().enumerate().any(|(a, n)| {
                &**n == "conditions" && grid.axis_values(a).iter().any(certification)
            });
        let roles =
            grid.axis_names()
                .iter()
                .map(|n| {
                    let vehicle_path = n.strip_prefix(VEHICLE_PREFIX).map(str::to_string);
                    let is_v = vehicle_path.is_some();
                    Role {
                        in_vehicle_key: is_v
                            || VEHICLE_FIELDS.contains(&&**n)
                            || (uses_certification && CERTIFICATION_VEHICLE_FIELDS.contains(&&**n)),
                        in_route_key: !is_v && ROUTE_FIELDS.contains(&&**n),
                        vehicle_path,
                        design_only: is_meta_axis(n),
                        relative: spec.sample.as_ref().is_some_and(|s| {
                            s.parameters.iter().any(|p| p.relative && p.path == *n)
                        }),
                    }
                })
                .collect();
        let mut base_trip = toml::Table::new();
        let mut base_vehicle = Vec::new();
        for (k, v) in grid.base() {
            match k.strip_prefix(VEHICLE_PREFIX) {
                Some(p) => base_vehicle.push((p.to_string(), v.to_toml())),
                None => insert_trip_value(&mut base_trip, k, v),
            }
        }
        let sets_seed = spec.base.iter().any(|(k, _)| &**k == "seed")
            || grid.axis_names().iter().any(|k| &**k == "seed");
        if !sets_seed {
            // TOML integers are i64; a seed above i64::MAX cannot come from a
            // spec file, and reinterpreting its bits keeps it distinct anyway.
            base_trip.insert("seed".into(), toml::Value::Integer(spec.seed as i64));
        }
        // The vehicles the cells use: the axis's where there is one (then
        // the base's or the default's is no cell's, and a vehicle-path axis
        // must not be checked against it), else the base's or the default.
        let mut names: Vec<String> = Vec::new();
        for (a, n) in grid.axis_names().iter().enumerate() {
            if &**n == "vehicle" {
                for v in grid.axis_values(a) {
                    if let ParamValue::Str(s) = v {
                        names.push(s.to_string());
                    }
                }
            }
        }
        if names.is_empty() {
            names.push(match base_trip.get("vehicle") {
                Some(toml::Value::String(s)) => s.clone(),
                _ => TripConfig::default().vehicle,
            });
        }
        let vehicle_tables = names
            .into_iter()
            .map(|n| {
                let t = vehicle_toml(&n, &base_dir).map_err(|e| chain(&e));
                (n, t)
            })
            .collect();
        Self {
            grid,
            base_dir,
            roles,
            base_trip,
            base_vehicle,
            vehicle_tables,
            trips: Cache::new(TRIP_CACHE_CAP),
            vehicles: Cache::new(VEHICLE_CACHE_CAP),
            routes: Cache::new(ROUTE_CACHE_CAP),
        }
    }

    /// Every vehicle name the spec uses, with its tree.
    pub(crate) fn vehicle_tables(
        &self,
    ) -> impl Iterator<Item = (&String, &Result<(toml::Table, PathBuf), String>)> {
        self.vehicle_tables.iter()
    }

    fn key(&self, cell: &Cell, take: impl Fn(&Role) -> bool) -> u64 {
        let mut h = StableHasher::new();
        for (a, (role, v)) in self.roles.iter().zip(&cell.axes).enumerate() {
            if take(role) {
                h.write_u64(a as u64);
                v.hash_into(&mut h);
            }
        }
        h.finish()
    }

    fn trip(&self, cell: &Cell) -> Built<TripConfig> {
        let key = self.key(cell, |r| r.vehicle_path.is_none() && !r.design_only);
        self.trips.get_or(key, || {
            let mut t = self.base_trip.clone();
            for ((role, name), v) in self
                .roles
                .iter()
                .zip(self.grid.axis_names())
                .zip(&cell.axes)
            {
                if role.vehicle_path.is_none() && !role.design_only {
                    insert_trip_value(&mut t, name, v);
                }
            }
            t.try_into::<TripConfig>()
                .map_err(|e| e.message().trim_end().to_string())
        })
    }

    fn vehicle(&self, cell: &Cell, trip: &TripConfig) -> Built<Vehicle> {
        let key = self.key(cell, |r| r.in_vehicle_key);
        self.vehicles.get_or(key, || {
            let (table, dir) = match (trip.drive, self.vehicle_tables.get(&trip.vehicle)) {
                (None, Some(Ok((t, d)))) => (t.clone(), d.clone()),
                (None, Some(Err(m))) => return Err(m.clone()),
                // Another drive's preset, or a name not loaded at construction.
                (drive, _) => {
                    vehicle_toml_for(&trip.vehicle, drive, &self.base_dir).map_err(|e| chain(&e))?
                }
            };
            // A drive's own parameters (`drive.*`) apply to the cells of
            // that drive.
            let has_section = super::paths::has_drive_section;
            let mut table = table;
            let axis_overrides = self.roles.iter().zip(&cell.axes).filter_map(|(r, v)| {
                r.vehicle_path
                    .as_ref()
                    .map(|p| (p.as_str(), v.to_toml(), r.relative))
            });
            let base = self
                .base_vehicle
                .iter()
                .map(|(p, v)| (p.as_str(), v.clone(), false));
            // Base first, then axes: an axis overrides the base, and a
            // relative sample scales what the vehicle and base give.
            for (p, v, relative) in base.chain(axis_overrides) {
                if !has_section(&table, p) {
                    continue;
                }
                let v = match (relative, v.as_float()) {
                    (true, Some(factor)) => {
                        let own = number_at(&table, p).ok_or_else(|| {
                            format!("{VEHICLE_PREFIX}{p}: relative sample of a parameter the vehicle does not give as a number")
                        })?;
                        toml::Value::Float(own * factor)
                    }
                    _ => v,
                };
                set_leaf(&mut table, p, v).map_err(|m| format!("{VEHICLE_PREFIX}{p}: {m}"))?;
            }
            let v = vehicle_from_table(table, &trip.vehicle, &dir, trip.technology_year).map_err(
                |e| match e {
                    // Vehicle parameter paths are relative to the vehicle
                    // file; a sweep names them `vehicle.<path>`.
                    ConfigError::Param(p) => format!("{VEHICLE_PREFIX}{p}"),
                    other => chain(&other),
                },
            )?;
            trip.bench_vehicle(v).map_err(|e| match e {
                ConfigError::Param(p) => format!("{VEHICLE_PREFIX}{p}"),
                other => chain(&other),
            })
        })
    }

    fn route(&self, cell: &Cell, trip: &TripConfig) -> Built<Route> {
        let key = self.key(cell, |r| r.in_route_key);
        self.routes
            .get_or(key, || trip.route(&self.base_dir).map_err(|e| chain(&e)))
    }

    /// The trip config of `cell` (shared with other cells of the same trip parameters).
    pub(crate) fn config(&self, cell: &Cell) -> Result<Arc<TripConfig>, String> {
        self.trip(cell).map_err(|m| m.to_string())
    }

    pub(crate) fn resolve(&self, cell: &Cell) -> Result<ResolvedTrip, String> {
        let trip = self.trip(cell).map_err(|m| m.to_string())?;
        let vehicle = self.vehicle(cell, &trip).map_err(|m| m.to_string())?;
        let route = self.route(cell, &trip).map_err(|m| m.to_string())?;
        let conditions = trip.conditions_for(&vehicle).map_err(|e| chain(&e))?;
        Ok(ResolvedTrip {
            vehicle,
            route,
            conditions,
        })
    }

    /// Entries in the (trip, vehicle, route) caches.
    pub(crate) fn cache_sizes(&self) -> (usize, usize, usize) {
        (self.trips.len(), self.vehicles.len(), self.routes.len())
    }
}

/// Sets trip field `name` of trip table `t` to `v`; a GHG factor
/// `ghg.<path>` goes into the `ghg` table under its path.
fn insert_trip_value(t: &mut toml::Table, name: &str, v: &ParamValue) {
    match name.strip_prefix(GHG_PREFIX) {
        Some(path) => {
            let ghg = t
                .entry("ghg")
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let toml::Value::Table(g) = ghg {
                g.insert(path.to_string(), v.to_toml());
            }
        }
        None => {
            t.insert(name.to_string(), v.to_toml());
        }
    }
}

impl Resolver {
    /// The resolver of `plan`. It shares the caches that validation filled,
    /// so the vehicles and routes checked at load time are not rebuilt.
    pub fn new(plan: &Plan) -> Self {
        Self {
            core: plan.core.clone(),
        }
    }

    /// Everything the step loop needs for `cell`. Fails only for a
    /// combination that validation did not try (grids above
    /// [`super::FULL_CHECK_MAX_CELLS`]); the message names the cell.
    pub fn resolve(&self, cell: &Cell) -> Result<ResolvedTrip, CellError> {
        self.core
            .resolve(cell)
            .map_err(|m| self.cell_error(cell, &m))
    }

    /// The cell's [`TripConfig`] (every trip field, for output columns).
    pub fn config(&self, cell: &Cell) -> Result<Arc<TripConfig>, CellError> {
        self.core
            .config(cell)
            .map_err(|m| self.cell_error(cell, &m))
    }

    /// Entries currently in the trip, vehicle and route caches.
    pub fn cache_sizes(&self) -> (usize, usize, usize) {
        self.core.cache_sizes()
    }

    fn cell_error(&self, cell: &Cell, message: &str) -> CellError {
        CellError {
            message: format!("cell {}: {message}", self.core.grid.describe(cell)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Cache;

    #[test]
    fn a_full_cache_starts_over_and_stays_bounded() {
        let cache: Cache<u64> = Cache::new(3);
        for key in 0..100u64 {
            assert_eq!(*cache.get_or(key, || Ok(key * 10)).unwrap(), key * 10);
            assert!(cache.len() <= 3);
            // A hit returns the cached value, not a rebuilt one.
            assert_eq!(*cache.get_or(key, || Ok(0)).unwrap(), key * 10);
        }
        assert_eq!(&*cache.get_or(7, || Err("bad".into())).unwrap_err(), "bad");
    }
}
