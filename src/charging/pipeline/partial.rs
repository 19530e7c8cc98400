//! The shards' intermediate results, from which the reduce step
//! ([`super::reduce`]) builds the fleet tables and the summary: what a
//! chunk of vehicle-years contributes, written beside its `vehicles/` and
//! `sessions/` parts under `partials/<table>/<scenario>/` with the same
//! part names, so that `--resume` treats them like any other part file.
//!
//! - `sums`: the chunk's fixed-point demand sums per class-year, location
//!   and slot (nWh, plugged and charging vehicles in 1e-9), non-zero
//!   entries only. Integer sums: adding the chunks in any order, on any
//!   shard, gives the same bits.
//! - `profiles`: each vehicle's charging pieces (slot, location, nWh; pieces with
//!   energy only, in the vehicle's own order), for the statistics that
//!   need each vehicle's profile (coincidence, batch peaks) and for
//!   `smart`'s per-vehicle profile.
//! - `stays` (`smart` only): each vehicle's flexible stays, placed in the
//!   reduce step against the signal and the whole fleet's demand.
//!
//! Vehicles are named by their position `v` in the run (class-years in
//! the spec's order, then vehicle index), the order the reduce step
//! follows whatever shard simulated them.

use super::store::{dir, encode, PARTIALS};
use crate::charging::domain::charge::{Location, SlotPiece, LOCATIONS};
use crate::charging::domain::demand::Sums;
use crate::charging::domain::smart::{FlexStay, ToPlace};
use crate::charging::spec::Scenario;
use crate::charging::ChargingError;
use crate::output::table::{f64s, u64s};
use crate::output::{first_u64, read_part, table_parts, EncodedFile, OutputError};
use arrow_array::{Array, Float64Array, RecordBatch, StringArray, UInt64Array};
use std::collections::BTreeMap;
use std::path::Path;

/// A vehicle's profile: its charging pieces as (slot, location index, nWh).
pub type Profile = Vec<(u32, u8, u64)>;

/// The partial tables of one chunk.
pub struct ChunkPartials<'a> {
    /// Per class-year index present in the chunk: the chunk's sums.
    pub sums: Vec<(usize, Sums)>,
    /// Per vehicle `v`: its pieces.
    pub pieces: Vec<(u64, &'a [SlotPiece])>,
    /// Per vehicle `v`: its flexible stays (`smart`).
    pub stays: Vec<(u64, &'a [FlexStay])>,
}

fn table(name: &str) -> String {
    format!("{PARTIALS}/{name}")
}

/// Encodes a chunk's partial tables as `file` (the chunk's part name).
pub fn encode_chunk(
    sc: &Scenario,
    p: &ChunkPartials,
    file: &str,
) -> Result<Vec<EncodedFile>, ChargingError> {
    let mut out = Vec::new();
    let (mut cy, mut loc, mut slot, mut nwh, mut plugged, mut charging) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for (c, s) in &p.sums {
        for i in 0..s.nwh.len() {
            if s.nwh[i] | s.plugged[i] | s.charging[i] != 0 {
                cy.push(*c as u64);
                loc.push((i / s.slots) as u64);
                slot.push((i % s.slots) as u64);
                nwh.push(s.nwh[i]);
                plugged.push(s.plugged[i]);
                charging.push(s.charging[i]);
            }
        }
    }
    out.push(encode(
        &dir(&table("sums"), sc, None),
        file,
        vec![
            ("class_year", u64s(cy)),
            ("location", u64s(loc)),
            ("slot", u64s(slot)),
            ("nwh", u64s(nwh)),
            ("plugged", u64s(plugged)),
            ("charging", u64s(charging)),
        ],
    )?);
    let (mut v, mut slot, mut loc, mut nwh) = (vec![], vec![], vec![], vec![]);
    for (id, pieces) in &p.pieces {
        for x in pieces.iter().filter(|x| x.nwh > 0) {
            v.push(*id);
            slot.push(u64::from(x.slot));
            loc.push(u64::from(x.loc));
            nwh.push(x.nwh);
        }
    }
    out.push(encode(
        &dir(&table("profiles"), sc, None),
        file,
        vec![
            ("vehicle", u64s(v)),
            ("slot", u64s(slot)),
            ("location", u64s(loc)),
            ("nwh", u64s(nwh)),
        ],
    )?);
    if !p.stays.is_empty() {
        let rows: Vec<(u64, &FlexStay)> = p
            .stays
            .iter()
            .flat_map(|(id, s)| s.iter().map(move |x| (*id, x)))
            .collect();
        let f = |g: fn(&FlexStay) -> f64| f64s(rows.iter().map(move |r| g(r.1)));
        out.push(encode(
            &dir(&table("stays"), sc, None),
            file,
            vec![
                ("vehicle", u64s(rows.iter().map(|r| r.0))),
                ("t_in", f(|s| s.t_in)),
                ("t_out", f(|s| s.t_out)),
                ("wall_kwh", f(|s| s.wall_kwh)),
                ("kw", f(|s| s.kw)),
                (
                    "location",
                    u64s(rows.iter().map(|r| r.1.location.index() as u64)),
                ),
                ("day", u64s(rows.iter().map(|r| u64::from(r.1.day)))),
            ],
        )?);
    }
    Ok(out)
}

fn bad(root: &Path, rel: &Path, message: String) -> ChargingError {
    OutputError::Table {
        path: root.join(rel),
        message,
    }
    .into()
}

/// A column of `b` of type `T`, or an error naming the table.
fn column<'a, T: 'static>(
    b: &'a RecordBatch,
    name: &str,
    root: &Path,
    rel: &Path,
) -> Result<&'a T, ChargingError> {
    b.column_by_name(name)
        .and_then(|c| c.as_any().downcast_ref::<T>())
        .ok_or_else(|| {
            bad(
                root,
                rel,
                format!("no column `{name}` of the expected type"),
            )
        })
}

/// Adds every chunk's `sums` of scenario `sc` into `sums` (by class-year).
pub fn read_sums(root: &Path, sc: &Scenario, sums: &mut [Sums]) -> Result<(), ChargingError> {
    let rel = dir(&table("sums"), sc, None);
    for b in batches(root, &rel)? {
        let b = b?;
        let c = |n| column::<UInt64Array>(&b, n, root, &rel);
        let (cy, loc, slot) = (c("class_year")?, c("location")?, c("slot")?);
        let (nwh, plugged, charging) = (c("nwh")?, c("plugged")?, c("charging")?);
        for r in 0..b.num_rows() {
            let s = sums
                .get_mut(cy.value(r) as usize)
                .filter(|s| (slot.value(r) as usize) < s.slots)
                .filter(|_| (loc.value(r) as usize) < LOCATIONS.len())
                .ok_or_else(|| bad(root, &rel, format!("row {r}: out of range")))?;
            let i = loc.value(r) as usize * s.slots + slot.value(r) as usize;
            s.nwh[i] += nwh.value(r);
            s.plugged[i] += plugged.value(r);
            s.charging[i] += charging.value(r);
        }
    }
    Ok(())
}

/// The batches of a partial table under `root`, read a part at a time (the
/// tables of a large run do not fit in memory at once).
fn batches<'a>(
    root: &'a Path,
    rel: &Path,
) -> Result<impl Iterator<Item = Result<RecordBatch, ChargingError>> + 'a, ChargingError> {
    let parts = table_parts(root, &rel.to_string_lossy())?;
    Ok(parts
        .into_iter()
        .flat_map(|(path, hive)| match read_part(&path, &hive) {
            Ok(v) => v.into_iter().map(Ok).collect::<Vec<_>>(),
            Err(e) => vec![Err(e.into())],
        }))
}

/// Calls `f(v, profile)` for every vehicle `v` of `0..n` in order with its
/// profile of scenario `sc` (empty where it charged nothing), reading one
/// part at a time. Each part holds whole profiles (a chunk's vehicles, in
/// order), so once the parts are taken in the order of their first
/// vehicle, every vehicle below the next part's first is complete: only
/// the parts whose vehicles interleave (a chunk per shard) are held, never
/// the fleet's profiles.
pub fn for_each_profile(
    root: &Path,
    sc: &Scenario,
    n: usize,
    mut f: impl FnMut(usize, &[(u32, u8, u64)]) -> Result<(), ChargingError>,
) -> Result<(), ChargingError> {
    let rel = dir(&table("profiles"), sc, None);
    let mut parts = Vec::new();
    for (path, hive) in table_parts(root, &rel.to_string_lossy())? {
        if let Some(first) = first_u64(&path, "vehicle")? {
            parts.push((first as usize, path, hive));
        }
    }
    parts.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    let mut pending: BTreeMap<usize, Profile> = BTreeMap::new();
    let mut next = 0;
    for i in 0..parts.len() {
        for b in read_part(&parts[i].1, &parts[i].2)? {
            let c = |n| column::<UInt64Array>(&b, n, root, &rel);
            let (v, slot, nwh) = (c("vehicle")?, c("slot")?, c("nwh")?);
            let loc = c("location")?;
            for r in 0..b.num_rows() {
                let vr = v.value(r) as usize;
                if vr >= n || vr < next || loc.value(r) as usize >= LOCATIONS.len() {
                    return Err(bad(
                        root,
                        &rel,
                        format!("row {r}: vehicle {vr} out of range or in two parts, or its location out of range"),
                    ));
                }
                pending.entry(vr).or_default().push((
                    slot.value(r) as u32,
                    loc.value(r) as u8,
                    nwh.value(r),
                ));
            }
        }
        let upto = parts.get(i + 1).map_or(n, |p| p.0.min(n));
        while next < upto {
            f(next, &pending.remove(&next).unwrap_or_default())?;
            next += 1;
        }
    }
    while next < n {
        f(next, &pending.remove(&next).unwrap_or_default())?;
        next += 1;
    }
    Ok(())
}

/// Every vehicle's flexible stays of scenario `sc`, by `v` (`n` vehicles).
pub fn read_stays(root: &Path, sc: &Scenario, n: usize) -> Result<Vec<ToPlace>, ChargingError> {
    let rel = dir(&table("stays"), sc, None);
    let mut out: Vec<ToPlace> = Vec::new();
    for b in batches(root, &rel)? {
        let b = b?;
        let u = |n| column::<UInt64Array>(&b, n, root, &rel);
        let f = |n| column::<Float64Array>(&b, n, root, &rel);
        let (v, loc, day) = (u("vehicle")?, u("location")?, u("day")?);
        let (t_in, t_out, kwh, kw) = (f("t_in")?, f("t_out")?, f("wall_kwh")?, f("kw")?);
        out.reserve_exact(b.num_rows());
        for r in 0..b.num_rows() {
            let location = *LOCATIONS
                .get(loc.value(r) as usize)
                .ok_or_else(|| bad(root, &rel, format!("row {r}: location out of range")))?;
            let vehicle = Some(v.value(r))
                .filter(|&x| x < n as u64)
                .ok_or_else(|| bad(root, &rel, format!("row {r}: vehicle out of range")))?;
            out.push(ToPlace {
                vehicle: vehicle as u32,
                stay: FlexStay {
                    t_in: t_in.value(r),
                    t_out: t_out.value(r),
                    wall_kwh: kwh.value(r),
                    kw: kw.value(r),
                    location,
                    day: day.value(r) as u32,
                },
            });
        }
    }
    Ok(out)
}

/// One vehicle as the `vehicles/` table records it.
pub struct VehicleKey {
    /// Class.
    pub class: String,
    /// Technology year.
    pub technology_year: f64,
    /// Index within its class-year.
    pub index: u64,
    /// Its own charger, where the coincidence factor looks (MODEL.md
    /// §15.5): the depot for a `depot` user, else home; and its power, kW
    /// (0 without one).
    pub own_charger: (Location, f64),
}

/// The vehicles of scenario `sc` in its `vehicles/` table (every shard's).
pub fn read_vehicles(root: &Path, sc: &Scenario) -> Result<Vec<VehicleKey>, ChargingError> {
    let rel = dir("vehicles", sc, None);
    let mut out = Vec::new();
    for b in batches(root, &rel)? {
        let b = b?;
        let class = column::<StringArray>(&b, "class", root, &rel)?;
        let year = column::<Float64Array>(&b, "technology_year", root, &rel)?;
        let index = column::<UInt64Array>(&b, "vehicle_index", root, &rel)?;
        let home = column::<Float64Array>(&b, "home_charger_kw", root, &rel)?;
        let depot = column::<Float64Array>(&b, "depot_charger_kw", root, &rel)?;
        for r in 0..b.num_rows() {
            out.push(VehicleKey {
                class: class.value(r).to_string(),
                technology_year: year.value(r),
                index: index.value(r),
                own_charger: if depot.value(r) > 0.0 {
                    (Location::Depot, depot.value(r))
                } else {
                    (Location::Home, home.value(r))
                },
            });
        }
    }
    Ok(out)
}
