//! Axes that change no cell: a `vehicle.*` axis whose every value builds
//! the same vehicle (a `body.drag_coefficient` axis on a vehicle whose
//! `cw_area_m2` or coast-down overrides it), so that the sweep's rows along
//! it are copies. `evsweep expand` and `evsweep run` warn about them. Reads
//! nothing: the plan's resolver has every vehicle cached. Also the cells
//! that run a cold trip without cabin heating, which `run` notes.

use super::paths::VEHICLE_PREFIX;
use super::{Plan, Resolver};
use std::collections::{BTreeMap, BTreeSet};
use std::hash::{DefaultHasher, Hash, Hasher};

/// Grids above this many cells are not checked (a warning, not a proof).
const MAX_CHECKED_CELLS: u64 = 20_000;

/// One warning per `vehicle.*` axis along which no cell's vehicle changes,
/// naming the axis and the vehicles it leaves unchanged.
pub fn idle_axes(plan: &Plan) -> Vec<String> {
    let grid = &plan.grid;
    if grid.len() > MAX_CHECKED_CELLS || plan.spec.sample.is_some() {
        return Vec::new();
    }
    let r = Resolver::new(plan);
    let Some(neutral) = crate::model::vehicle::VehicleSpec::preset("small_car") else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (a, name) in grid.axis_names().iter().enumerate() {
        let zipped = plan
            .spec
            .axes
            .iter()
            .any(|x| x.name == *name && x.zip_group.is_some());
        if !name.starts_with(VEHICLE_PREFIX) || zipped || grid.axis_values(a).len() < 2 {
            continue;
        }
        // Cells that differ only along axis `a`: the vehicle each builds,
        // and whether any two of them differ.
        let mut groups: BTreeMap<String, (u64, String, bool)> = BTreeMap::new();
        for i in 0..grid.len() {
            let cell = grid.cell(i);
            let (Ok(trip), Ok(config)) = (r.resolve(&cell), r.config(&cell)) else {
                continue;
            };
            let mut others = cell.axes.clone();
            others.remove(a);
            let key = format!("{others:?}");
            // Every field of the built vehicle, hashed (Debug prints each
            // float in full), but the spec it was built from: that holds
            // the overridden value itself.
            let mut v = (*trip.vehicle).clone();
            v.spec = neutral.clone();
            let mut h = DefaultHasher::new();
            format!("{v:?}").hash(&mut h);
            let built = h.finish();
            groups
                .entry(key)
                .and_modify(|g| g.2 |= g.0 != built)
                .or_insert((built, config.vehicle.clone(), false));
        }
        let changed: BTreeSet<&str> = groups
            .values()
            .filter(|g| g.2)
            .map(|g| g.1.as_str())
            .collect();
        let idle: BTreeSet<&str> = groups
            .values()
            .map(|g| g.1.as_str())
            .filter(|v| !changed.contains(v))
            .collect();
        if !idle.is_empty() {
            let vehicles: Vec<&str> = idle.into_iter().collect();
            out.push(format!(
                "axis `{name}` changes no cell of {}: every value builds the same vehicle \
                 (another field overrides it, e.g. body.cw_area_m2 or a coast-down [road_load]), \
                 so its rows are copies",
                vehicles.join(", ")
            ));
        }
    }
    out
}

/// How many of the plan's cells run below 10 °C mean ambient with their
/// accessories on but without the cabin model (the `paper2021` variant or
/// `cabin_climate = false`), as `Some((cold, checked))`; `None` for grids
/// too large to check or sampled designs.
pub fn cold_cells_without_cabin(plan: &Plan) -> Option<(u64, u64)> {
    let grid = &plan.grid;
    // Each check builds the cell's route: bounded below the idle check's.
    if grid.len() > MAX_CHECKED_CELLS / 4 || plan.spec.sample.is_some() {
        return None;
    }
    let r = Resolver::new(plan);
    let (mut cold, mut checked) = (0, 0);
    for i in 0..grid.len() {
        if let Ok(trip) = r.resolve(&grid.cell(i)) {
            checked += 1;
            cold += u64::from(trip.omits_cabin_heating_in_cold());
        }
    }
    Some((cold, checked))
}
