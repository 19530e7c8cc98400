//! The reduce step: from every shard's `vehicles/` and `partials/` parts
//! to the fleet tables `demand/` and `demand_hourly/` and the summary.
//! An unsharded run does it at its end; a sharded one with `evsweep
//! charging SPEC --merge` once every shard is complete. Both read the
//! same parts and follow the run's vehicle order `v`, never the order the
//! shards or threads produced them in, so the tables and the summary are
//! byte-identical however the vehicles were split:
//!
//! - the demand sums are integers (nWh per slot), added chunk by chunk;
//! - the statistics that need each vehicle's profile (coincidence groups
//!   of consecutive vehicles, the 20 batches) add the profiles in `v`,
//!   streamed a part at a time (memory does not grow with the fleet but
//!   for `smart`'s stays; its placed pieces beyond a bound wait in scratch
//!   files, [`super::placements`]);
//! - `smart` charging is placed here, against the signal and the whole
//!   fleet's inflexible demand (MODEL.md §15.4): the shards only record
//!   each vehicle's flexible stays, and the placement, vehicles in their
//!   seeded order in rounds of one day, runs once over all of them.

use super::inputs::{class_names, offsets, smart_order, Inputs};
use super::partial::{for_each_profile, read_stays, read_sums, read_vehicles};
use super::placements::{self, Placements};
use super::report::ScenarioSummary;
use super::store;
use crate::charging::domain::charge::{Location, SlotPiece, LOCATIONS};
use crate::charging::domain::demand::{
    summarize, vehicle_kw, ClassDemand, DemandSummary, ProfileStats, Sums,
};
use crate::charging::domain::smart::place_all;
use crate::charging::spec::{Scenario, Strategy};
use crate::charging::ChargingError;
use crate::output::{self, Manifest};
use crate::run::shard::manifest_names;
use std::path::Path;

/// Checks that `root` holds every shard of one sharding of this spec,
/// each complete; returns the number of shards.
pub fn check_shards(root: &Path, spec_hash: &str) -> Result<u64, ChargingError> {
    let fail = |message: String| ChargingError::Shards {
        root: root.to_path_buf(),
        message,
    };
    let names = manifest_names(root)?;
    if names.is_empty() {
        return Err(fail(
            "no shard manifest here: run the shards (evsweep charging SPEC --shard k/n) first"
                .into(),
        ));
    }
    let mut n_seen: Option<u64> = None;
    let mut found = Vec::new();
    for name in &names {
        let m = Manifest::read_file(root, name)?.ok_or_else(|| fail(format!("{name} vanished")))?;
        if m.spec_hash != spec_hash {
            return Err(fail(format!(
                "{name} is of another spec ('{}', or another --vehicles-per-class)",
                m.name
            )));
        }
        for (key, status) in &m.shards {
            let (k, n) = key
                .split_once('/')
                .and_then(|(k, n)| Some((k.parse::<u64>().ok()?, n.parse::<u64>().ok()?)))
                .ok_or_else(|| fail(format!("{name}: shard key '{key}'")))?;
            if n_seen.is_some_and(|x| x != n) {
                return Err(fail(format!(
                    "holds shards of {} and of {n}: one sharding only (remove the other's manifests and parts)",
                    n_seen.unwrap_or(0)
                )));
            }
            n_seen = Some(n);
            if status.status != output::ShardState::Complete {
                return Err(fail(format!(
                    "shard {k}/{n} is not complete ({:?}): run it (with --resume) first",
                    status.status
                )));
            }
            found.push(k);
        }
    }
    let n = n_seen.unwrap_or(0);
    found.sort_unstable();
    found.dedup();
    let missing: Vec<String> = (0..n)
        .filter(|k| !found.contains(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(fail(format!(
            "shards {} have not run here",
            missing.join(", ")
        )));
    }
    Ok(n)
}

/// Builds and writes the fleet tables of every scenario from the parts
/// under `root`; returns each scenario's summaries.
pub fn reduce(inp: &Inputs, root: &Path) -> Result<Vec<ScenarioSummary>, ChargingError> {
    let mut out = Vec::new();
    for sc in &inp.scenarios {
        out.push((sc.axis_values.clone(), reduce_scenario(inp, sc, root)?));
    }
    if let Some(s) = &inp.signal {
        output::write_encoded(root, &store::signal(s, &inp.world.timeline)?)?;
    }
    Ok(out)
}

fn reduce_scenario(
    inp: &Inputs,
    sc: &Scenario,
    root: &Path,
) -> Result<Vec<DemandSummary>, ChargingError> {
    let w = &inp.world;
    let slots = w.timeline.slots();
    let classes = class_names(inp);
    let offsets = offsets(&inp.counts);
    let total = inp.counts.iter().sum::<u64>() as usize;
    let fail = |message: String| ChargingError::Shards {
        root: root.to_path_buf(),
        message,
    };
    let scenario_name = || {
        sc.axis_values
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    // Every vehicle once, by `v`: its class-year, index and own charger.
    type Vehicle = (usize, u64, (Location, f64));
    let mut by_v: Vec<Option<Vehicle>> = vec![None; total];
    for key in read_vehicles(root, sc)? {
        let cyi = inp
            .class_years
            .iter()
            .position(|cy| cy.class == key.class && cy.technology_year == key.technology_year)
            .filter(|&c| key.index < inp.counts[c])
            .ok_or_else(|| {
                fail(format!(
                    "vehicles/: {} {} #{} is not a vehicle of this run",
                    key.class, key.technology_year, key.index
                ))
            })?;
        let v = (offsets[cyi] + key.index) as usize;
        if by_v[v].replace((cyi, key.index, key.own_charger)).is_some() {
            return Err(fail(format!(
                "vehicles/: {} {} #{} appears twice ({}): parts of another sharding are left here",
                key.class,
                key.technology_year,
                key.index,
                scenario_name()
            )));
        }
    }
    let missing = by_v.iter().filter(|x| x.is_none()).count();
    if missing > 0 {
        return Err(fail(format!(
            "vehicles/ lacks {missing} of {total} vehicles of {}: run every shard first",
            scenario_name()
        )));
    }
    let by_v: Vec<Vehicle> = by_v.into_iter().flatten().collect();

    let mut sums: Vec<Sums> = inp.class_years.iter().map(|_| Sums::new(slots)).collect();
    read_sums(root, sc, &mut sums)?;
    // `smart`'s placed pieces (their sums are added as they are placed),
    // read back per vehicle with its profile: at most
    // `placements::IN_MEMORY` of them held, the rest in scratch runs.
    let mut placed = Placements::new(placements::IN_MEMORY);
    if sc.strategy == Strategy::Smart {
        // The level: the signal plus the fleet's inflexible demand (every class).
        let signal = inp.signal.as_ref().expect("checked: smart has a signal");
        let mut level = signal.clone();
        for (cy, s) in inp.class_years.iter().zip(&sums) {
            let d = ClassDemand::from_sums(&[(s, cy.represents)], slots);
            for (a, b) in level.iter_mut().zip(d.total()) {
                *a += b;
            }
        }
        // Every stay, flat (48 bytes each); each vehicle's seeded order and
        // weight once.
        let stays = read_stays(root, sc, total)?;
        let (order, represents): (Vec<u64>, Vec<f64>) = by_v
            .iter()
            .map(|&(cyi, i, _)| {
                let cy = &inp.class_years[cyi];
                let order = smart_order(w.seed, &cy.class, cy.technology_year, i);
                (order, cy.represents)
            })
            .unzip();
        let mut failed = None;
        place_all(stays, &order, &represents, &mut level, |v, p| {
            sums[by_v[v].0].add(std::slice::from_ref(&p));
            if failed.is_none() {
                failed = placed.push(v as u32, p.slot, p.loc, p.nwh).err();
            }
        });
        if let Some(e) = failed {
            return Err(e.into());
        }
    }
    placed.finish();
    let mut stats: Vec<ProfileStats> = classes.iter().map(|_| ProfileStats::new(slots)).collect();
    let (mut kw, mut own, mut all) = (Vec::new(), Vec::new(), Vec::new());
    let mut e = Vec::new();
    // Each vehicle's profile in `v` order, a part at a time.
    for_each_profile(root, sc, total, |v, profile| {
        let (cyi, _, (own_loc, own_kw)) = by_v[v];
        let cy = &inp.class_years[cyi];
        e.clear();
        placed.take(v as u32, &mut e)?;
        all.clear();
        all.extend(profile.iter().chain(&e).map(|&(slot, loc, nwh)| SlotPiece {
            slot,
            loc,
            nwh,
            plugged: 0,
            charging: 0,
        }));
        if !e.is_empty() {
            all.sort_by_key(|p| p.slot);
        }
        vehicle_kw(&all, None, &mut kw);
        vehicle_kw(&all, Some(own_loc), &mut own);
        stats[cy.class_index].add(&kw, &own, own_kw, cy.represents);
        Ok(())
    })?;

    // Demand per class, and the fleet.
    let mut summaries = Vec::new();
    let mut files = Vec::new();
    let mut fleet_total = vec![0.0; slots];
    let mut fleet_loc = vec![vec![0.0; slots]; LOCATIONS.len()];
    for (ci, name) in classes.iter().enumerate() {
        let years: Vec<(&Sums, f64)> = inp
            .class_years
            .iter()
            .zip(&sums)
            .filter(|(cy, _)| cy.class_index == ci)
            .map(|(cy, s)| (s, cy.represents))
            .collect();
        let d = ClassDemand::from_sums(&years, slots);
        let total = d.total();
        files.extend(store::demand(sc, name, &d, &w.timeline)?);
        summaries.push(summarize(
            name,
            &d.mw,
            &total,
            &w.timeline,
            &w.weather,
            inp.signal.as_deref(),
            Some(&stats[ci]),
        ));
        for (a, b) in fleet_total.iter_mut().zip(&total) {
            *a += b;
        }
        for (l, v) in fleet_loc.iter_mut().zip(&d.mw) {
            for (a, b) in l.iter_mut().zip(v) {
                *a += b;
            }
        }
    }
    output::write_encoded(root, &files)?;
    summaries.push(summarize(
        "fleet",
        &fleet_loc,
        &fleet_total,
        &w.timeline,
        &w.weather,
        inp.signal.as_deref(),
        None,
    ));
    Ok(summaries)
}
