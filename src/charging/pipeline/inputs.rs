//! The checked inputs of a charging run: the spec, its scenarios, the
//! weather year, the mobility tables, the signal, the class-years with
//! their vehicles and stock, all read and checked before a vehicle is
//! simulated (bad input: exit 2 with file, line and field); `k_class`
//! (§15.3) and the seeded order of `smart`.

use crate::charging::domain::calendar::{Timeline, SLOT_S};
use crate::charging::domain::hourly::{Column, Hourly};
use crate::charging::domain::mobility::{MobilityTables, UserGroup, BUILTIN};
use crate::charging::domain::trace::Traces;
use crate::charging::spec::{line_of, parse_group, ChargingSpec, FleetFile, Scenario, Strategy};
use crate::charging::year::{unscaled_km, ClassYear, World};
use crate::charging::ChargingError;
use crate::climate::Climate;
use crate::model::vehicle::DriveKind;
use crate::rng::StableHasher;
use crate::run::{ProgressFn, StopFlag};
use crate::sim::config::{vehicle_from_table, vehicle_toml, TripConfig};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// `k_class` outside this range earns a warning (§15.3).
const K_RANGE: (f64, f64) = (0.6, 1.6);

/// Options of a run.
#[derive(Debug, Clone)]
pub struct Options<'a> {
    /// Output root: the run writes `<out>/charging/<name>/` (a path, or an
    /// `s3://bucket/prefix` URL held as one: `Store::open_path`).
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Overrides the spec's `vehicles_per_class`.
    pub vehicles_per_class: Option<u64>,
    /// This process runs shard `k` of `n` (`(0, 1)`: the whole run).
    pub shard: (u64, u64),
    /// Continue an interrupted run of the same spec and shard.
    pub resume: bool,
    /// Replace an existing output of a different spec.
    pub force: bool,
    /// Simulate nothing: reduce the complete shards in the output folder
    /// to the fleet tables and the summary.
    pub merge: bool,
    /// Stop between chunks when this is set.
    pub stop: Option<&'a StopFlag>,
    /// Called after each chunk with the vehicle-years done and in all of
    /// this shard (resumed chunks counted as done).
    pub progress: Option<ProgressFn<'a>>,
}

impl Default for Options<'_> {
    fn default() -> Self {
        Self {
            out: PathBuf::from("output"),
            threads: None,
            vehicles_per_class: None,
            shard: (0, 1),
            resume: false,
            force: false,
            merge: false,
            stop: None,
            progress: None,
        }
    }
}

fn read(path: &Path) -> Result<String, ChargingError> {
    std::fs::read_to_string(path).map_err(|source| ChargingError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// The checked inputs of a run.
pub(crate) struct Inputs {
    pub spec: ChargingSpec,
    /// The spec's text, with the `--vehicles-per-class` override: the
    /// manifests tell runs apart by its hash.
    pub spec_text: String,
    pub scenarios: Vec<Scenario>,
    pub world: World,
    pub class_years: Vec<ClassYear>,
    /// Per class-year: how many vehicles.
    pub counts: Vec<u64>,
    pub signal: Option<Vec<f64>>,
    /// The fleet file (for the season-based comparison).
    pub fleet_path: PathBuf,
    pub fleet_text: String,
}

/// The position of the first vehicle of each class-year in the run.
pub fn offsets(counts: &[u64]) -> Vec<u64> {
    counts
        .iter()
        .scan(0, |acc, &c| {
            let o = *acc;
            *acc += c;
            Some(o)
        })
        .collect()
}

/// The classes of the run, in order.
pub(super) fn class_names(inp: &Inputs) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for cy in &inp.class_years {
        if names.last() != Some(&cy.class) {
            names.push(cy.class.clone());
        }
    }
    names
}

/// Reads and checks everything before a vehicle is simulated.
pub(crate) fn prepare(spec_path: &Path, opts: &Options) -> Result<Inputs, ChargingError> {
    let text = read(spec_path)?;
    let src = spec_path.display().to_string();
    let mut spec = ChargingSpec::parse(&text, &src)?;
    let mut spec_text = text.clone();
    if let Some(n) = opts.vehicles_per_class {
        if n == 0 {
            return Err(ChargingError::input(
                "--vehicles-per-class",
                1,
                "vehicles_per_class",
                "0: allowed: 1 or more",
            ));
        }
        spec.vehicles_per_class = n;
        spec_text.push_str(&format!("\n# evsweep charging --vehicles-per-class {n}\n"));
    }
    let dir = spec_path.parent().unwrap_or(Path::new("."));
    let scenarios = spec.scenarios(&text, &src)?;
    let err = |key: &str, msg: String| ChargingError::input(&src, line_of(&text, key), key, msg);

    let climate = Climate::preset(&spec.climate).map_err(|e| err("climate", e.to_string()))?;
    let mut holidays = Vec::new();
    let probe = Timeline::new(spec.year, climate.utc_offset_h, climate.dst, vec![]);
    for h in &spec.holidays {
        let day = h
            .split('-')
            .map(str::parse::<u32>)
            .collect::<Result<Vec<_>, _>>()
            .ok()
            .filter(|p| p.len() == 3 && i64::from(p[0]) == spec.year)
            .and_then(|p| probe.day_index(p[1], p[2]))
            .ok_or_else(|| {
                err(
                    "holidays",
                    format!("'{h}': allowed: dates YYYY-MM-DD of {}", spec.year),
                )
            })?;
        holidays.push(day);
    }
    let timeline = Timeline::new(spec.year, climate.utc_offset_h, climate.dst, holidays);

    let weather_path = dir.join(&spec.weather);
    let (weather, _) = Hourly::from_csv(
        &read(&weather_path)?,
        &weather_path.display().to_string(),
        &timeline,
        Column::Temperature,
    )?;
    if !weather.covers(0.0, timeline.end_s()) {
        return Err(err(
            "weather",
            format!(
                "{} does not cover the year {} (local time) hour by hour",
                weather_path.display(),
                spec.year
            ),
        ));
    }
    let signal = match &spec.signal {
        None => None,
        Some(s) => Some(read_signal(dir, s, &timeline)?),
    };
    if signal.is_none() && scenarios.iter().any(|s| s.strategy == Strategy::Smart) {
        return Err(err("strategy", "`smart` needs a [signal]".into()));
    }

    let tables = match &spec.mobility {
        None => MobilityTables::builtin()?,
        Some(m) => {
            let mdir = dir.join(m);
            let files = BUILTIN.map(|(name, _)| {
                let p = mdir.join(name);
                (p.display().to_string(), p)
            });
            let mut loaded = Vec::new();
            for (name, p) in files {
                loaded.push((name, read(&p)?));
            }
            let arr: [(String, String); 4] = loaded
                .try_into()
                .map_err(|_| err("mobility", "four tables".into()))?;
            MobilityTables::parse(arr)?
        }
    };
    let traces = Traces::new().map_err(|e| err("mobility", e.to_string()))?;
    let cfg = TripConfig {
        variant: spec.variant,
        ..TripConfig::default()
    };

    let fleet_path = dir.join(&spec.fleet);
    let fleet_text = read(&fleet_path)?;
    let fleet = FleetFile::parse(&fleet_text, &fleet_path.display().to_string())?;
    let charger_efficiency = spec
        .charger_efficiency
        .or(fleet
            .charging
            .as_ref()
            .and_then(|c| c.charger_efficiency_frac))
        .unwrap_or(0.95);
    let terrain = if spec.terrain.is_empty() {
        &fleet.terrains
    } else {
        &spec.terrain
    };
    let hilly_share = terrain.get("hilly").copied().unwrap_or(0.0);
    for c in &spec.classes {
        if !fleet.classes.iter().any(|f| &f.name == c) {
            let known: Vec<&str> = fleet.classes.iter().map(|f| f.name.as_str()).collect();
            return Err(err(
                "classes",
                format!(
                    "class '{c}' is not in {} (it has: {})",
                    fleet_path.display(),
                    known.join(", ")
                ),
            ));
        }
    }
    let fleet_dir = fleet_path.parent().unwrap_or(Path::new("."));
    let mut class_years = Vec::new();
    let mut counts = Vec::new();
    for (ci, fc) in fleet
        .classes
        .iter()
        .filter(|f| spec.classes.is_empty() || spec.classes.contains(&f.name))
        .enumerate()
    {
        let users: Vec<(UserGroup, f64)> = match spec.users.get(&fc.name) {
            Some(u) => u.iter().filter_map(|(g, &s)| parse_group(g).map(|g| (g, s))).collect(),
            None if fc.vehicle == "big_truck" => vec![(UserGroup::Depot, 1.0)],
            None => {
                return Err(err("users", format!("class '{}' needs its user-group shares: [users.{}] worker = …, free = … (or depot = 1.0)", fc.name, fc.name)))
            }
        };
        let total: u64 = fc.stock.values().sum();
        if total == 0 {
            return Err(err("fleet", format!("class '{}' has no stock", fc.name)));
        }
        let years: Vec<(f64, u64)> = fc
            .stock
            .iter()
            .map(|(y, &n)| (y.parse::<f64>().unwrap_or(0.0), n))
            .collect();
        let n = split(spec.vehicles_per_class, &years);
        for (&(year, stock), &ny) in years.iter().zip(&n) {
            if ny == 0 {
                continue;
            }
            let model = |m: String| ChargingError::Model {
                class: fc.name.clone(),
                message: m,
            };
            let (mut table, vdir) =
                vehicle_toml(&fc.vehicle, fleet_dir).map_err(|e| model(e.to_string()))?;
            if let Some(h) = spec.heater.get(&fc.name) {
                // The spec's heater for the class (MODEL.md §16.1): in the
                // vehicle's [cabin], or a data sheet's `heater`.
                let section = if table.contains_key("datasheet") {
                    "datasheet"
                } else {
                    "cabin"
                };
                match table.get_mut(section).and_then(|t| t.as_table_mut()) {
                    Some(t) => {
                        t.insert("heater".into(), toml::Value::String(h.name().into()));
                    }
                    None => {
                        return Err(model(format!(
                            "the vehicle has no [{section}] for the spec's heater"
                        )))
                    }
                }
            }
            let v = vehicle_from_table(table, &fc.vehicle, &vdir, year)
                .map_err(|e| model(e.to_string()))?;
            if v.drive.kind() != DriveKind::Bev {
                return Err(model(format!(
                    "drive = {}: the charging model charges battery-electric vehicles (drive = bev)",
                    v.drive.kind().name()
                )));
            }
            let ghg = TripConfig {
                technology_year: year,
                ..TripConfig::default()
            }
            .ghg_params(crate::ghg::Carrier::Electricity)
            .map_err(|e| model(e.to_string()))?;
            class_years.push(ClassYear {
                class: fc.name.clone(),
                class_index: ci,
                technology_year: year,
                vehicle: Arc::new(v),
                big_truck: fc.vehicle == "big_truck",
                users: users.clone(),
                hilly_share,
                represents: stock as f64 / ny as f64,
                annual_km: fc.annual_km,
                ghg,
            });
            counts.push(ny);
        }
    }
    check_charge_to(&scenarios, &class_years, &text, &src)?;
    let world = World {
        timeline,
        weather,
        climate,
        tables,
        traces,
        variant: cfg.variant,
        extensions: cfg.extensions(),
        heating: spec.heating,
        charger_efficiency,
        seed: spec.seed,
    };
    Ok(Inputs {
        spec,
        spec_text,
        scenarios,
        world,
        class_years,
        counts,
        signal,
        fleet_path,
        fleet_text,
    })
}

/// `charge_to` of every scenario inside the SoC window of every class's
/// vehicle: above its `soc_max` the energy booked to reach it would never
/// reach the battery (the SoC stops at the window's top), so it is bad
/// input (exit 2) naming both values.
fn check_charge_to(
    scenarios: &[Scenario],
    class_years: &[ClassYear],
    text: &str,
    src: &str,
) -> Result<(), ChargingError> {
    for sc in scenarios {
        let on_axis = sc
            .axis_values
            .iter()
            .any(|(k, _)| k == "stations.charge_to");
        let key = if on_axis {
            "stations.charge_to"
        } else {
            "charge_to"
        };
        for cy in class_years {
            let (to, top) = (sc.stations.charge_to, cy.battery().soc_max);
            if to > top {
                return Err(ChargingError::input(
                    src,
                    line_of(text, key),
                    "charge_to",
                    format!(
                        "{to} is above the SoC window of class {} (its vehicle's soc_max = {top}); allowed: ≤ {top}",
                        cy.class
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The signal per 15-minute slot, MW: the hour's value (hourly data).
fn read_signal(
    dir: &Path,
    s: &crate::charging::spec::SignalSpec,
    tl: &Timeline,
) -> Result<Vec<f64>, ChargingError> {
    let path = dir.join(&s.file);
    let name = path.display().to_string();
    let text = read(&path)?;
    let hourly = if let Some(col) = &s.column {
        Hourly::from_csv(&text, &name, tl, Column::Named(col))?.0
    } else {
        let r = s.residual.expect("validated: column or residual");
        let (load, table) = Hourly::from_csv(&text, &name, tl, Column::Named("load_mw"))?;
        let time = table.column("time_utc")?;
        let cf = |c: &str| -> Result<Hourly, ChargingError> {
            Hourly::from_table(&table, time, table.column(c)?, tl)
        };
        let (on, off, pv) = (
            cf("wind_onshore_cf")?,
            cf("wind_offshore_cf")?,
            cf("solar_cf")?,
        );
        let values = (0..load.values.len())
            .map(|i| {
                load.values[i]
                    - 1000.0
                        * (r.onshore_gw * on.values[i]
                            + r.offshore_gw * off.values[i]
                            + r.solar_gw * pv.values[i])
            })
            .collect();
        Hourly {
            t0: load.t0,
            values,
        }
    };
    let end = tl.end_s();
    // Hourly values hold for their hour: the last must start at end − 1 h.
    if !(hourly.t0 <= 0.0 && hourly.t_end() + 3600.0 >= end) {
        return Err(ChargingError::input(
            &name,
            1,
            "time_utc",
            format!(
                "the signal does not cover the weather year {} (local time)",
                tl.year
            ),
        ));
    }
    Ok((0..tl.slots())
        .map(|k| {
            let i = ((k as f64 * SLOT_S - hourly.t0) / 3600.0).floor() as usize;
            hourly.values[i.min(hourly.values.len() - 1)]
        })
        .collect())
}

/// Splits `n` vehicles over the technology years in proportion to their
/// stock: largest remainder, then every year with stock gets at least one
/// (taken from the year with the most) where `n` allows.
fn split(n: u64, years: &[(f64, u64)]) -> Vec<u64> {
    let total: u64 = years.iter().map(|y| y.1).sum();
    let exact: Vec<f64> = years
        .iter()
        .map(|y| n as f64 * y.1 as f64 / total as f64)
        .collect();
    let mut out: Vec<u64> = exact.iter().map(|x| x.floor() as u64).collect();
    let mut order: Vec<usize> = (0..years.len()).collect();
    order.sort_by(|&a, &b| {
        (exact[b] - exact[b].floor())
            .total_cmp(&(exact[a] - exact[a].floor()))
            .then(a.cmp(&b))
    });
    let left = n - out.iter().sum::<u64>();
    for &i in order.iter().take(left as usize) {
        out[i] += 1;
    }
    for i in 0..years.len() {
        if out[i] == 0 && years[i].1 > 0 {
            let (j, &most) = out
                .iter()
                .enumerate()
                .max_by_key(|(_, &c)| c)
                .expect("non-empty");
            if most > 1 {
                out[j] -= 1;
                out[i] = 1;
            }
        }
    }
    out
}

/// `k_class` per class (§15.3): annual km / the mean unscaled annual km of
/// the class's sampled vehicles, from one pass over their draws.
///
/// The day rules are checked on the drawn (unscaled) day, before `k_class`
/// scales it, and that order is kept on purpose. The rules pick plausible
/// days out of the survey's independent marginals; the survey's days are
/// real days, which keep the rules at their own distances and durations,
/// and `k_class` is a level correction of the annual distance (the survey's
/// trips are too short for KBA's kilometres), not a property of any day.
/// Checked on the scaled day instead, the rules would reject long trips
/// more often the larger `k` is, which lowers the mean drawn distance and
/// raises `k` again: tried on the worked example (25 cars), `k` climbed to
/// 2.54 in 12 fixed-point steps without settling, the drawn mean falling
/// to 4,843 km a year (6,692 with the rules on the drawn day), so the
/// distance marginal drifts away from the survey's (§15.8). What the rules protect on the driven day, the
/// trip loop keeps: a trip departs at least 15 min after the previous
/// arrival, the rest of the day shifting where a scaled trip runs late
/// (`shifted_minutes`; tested in `year_tests.rs`).
pub(crate) fn scale_factors(inp: &Inputs) -> (Vec<f64>, Vec<String>) {
    let names = class_names(inp);
    let mut km = vec![(0.0, 0u64); names.len()];
    for (cy, &n) in inp.class_years.iter().zip(&inp.counts) {
        let sum: f64 = (0..n)
            .into_par_iter()
            .map(|i| unscaled_km(&inp.world, cy, i))
            .collect::<Vec<f64>>()
            .iter()
            .sum();
        km[cy.class_index].0 += sum;
        km[cy.class_index].1 += n;
    }
    let mut warnings = Vec::new();
    let k: Vec<f64> = inp
        .class_years
        .iter()
        .fold(Vec::new(), |mut acc: Vec<f64>, cy| {
            if acc.len() == cy.class_index {
                let (sum, n) = km[cy.class_index];
                let mean = sum / n as f64;
                let k = if mean > 0.0 { cy.annual_km / mean } else { 1.0 };
                if !(K_RANGE.0..=K_RANGE.1).contains(&k) {
                    warnings.push(format!(
                        "class {}: k_class = {k:.3} (annual {:.0} km over the tables' {mean:.0} km): the tables and the annual distance disagree",
                        cy.class, cy.annual_km
                    ));
                }
                acc.push(k);
            }
            acc
        });
    (k, warnings)
}

/// Seeded order of a vehicle among the `smart` placements.
pub(super) fn smart_order(seed: u64, class: &str, year: f64, index: u64) -> u64 {
    let mut h = StableHasher::new();
    h.write_u64(seed);
    h.write_str("smart-order");
    h.write_str(class);
    h.write_f64(year);
    h.write_u64(index);
    h.finish()
}

/// The worked example's inputs with `n` vehicles per class (for tests).
#[cfg(test)]
pub(crate) fn worked_example(n: u64) -> Inputs {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("charging/germany-2030.toml");
    let opts = Options {
        vehicles_per_class: Some(n),
        ..Options::default()
    };
    prepare(&spec, &opts).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_trip_memo_changes_nothing_and_serves_the_strategies_of_equal_energy() {
        use crate::charging::year::VehicleMemo;
        use crate::charging::year::{draw_vehicle, simulate_year};
        let inp = worked_example(2);
        let names: Vec<&str> = inp.scenarios.iter().map(|s| s.strategy.name()).collect();
        assert_eq!(names, ["immediate", "balanced", "window", "smart"]);
        let (w, cy) = (&inp.world, &inp.class_years[0]);
        let mut memo = VehicleMemo::default();
        let mut misses = Vec::new();
        let mut years = Vec::new();
        for sc in &inp.scenarios {
            let with = memo.year(w, cy, (0, 0), sc, 1.3);
            let d = draw_vehicle(w, cy, 0);
            // Bit for bit what the year gives without the memo.
            assert_eq!(with, simulate_year(w, cy, &d, sc, 1.3), "{:?}", sc.strategy);
            misses.push(memo.trips.misses);
            years.push(with);
        }
        // `balanced` and `smart` deliver `immediate`'s energy per stay: every
        // trip of theirs is found in the memo; `window` charges otherwise
        // and simulates trips of its own.
        assert!(
            misses[0] as f64 > 0.9 * years[0].totals.trips as f64,
            "{misses:?}"
        );
        assert_eq!(misses[1], misses[0]);
        assert!(misses[2] > misses[1]);
        assert_eq!(misses[3], misses[2]);
        assert!(
            memo.trips.hits >= 2 * years[0].totals.trips,
            "{}",
            memo.trips.hits
        );
        // Nothing charges before the first departure, which leaves at SoC
        // 0.8 (§15.2): no fleet-wide plug-in at the year's first instant.
        let d = draw_vehicle(w, cy, 0);
        let first = w
            .timeline
            .t_of_local(d.trips[0].day as usize, d.trips[0].planned.dep_s);
        for y in &years {
            assert_eq!(y.totals.start_soc, 0.8);
            assert!(y.sessions.iter().all(|x| x.plug_in_t > first), "{first}");
            assert!(y
                .pieces
                .iter()
                .all(|p| f64::from(p.slot) >= (first / 900.0).floor()));
        }
        for y in [&years[1], &years[3]] {
            assert_eq!(y.totals.driving_kwh, years[0].totals.driving_kwh);
            assert_eq!(y.totals.wall_kwh, years[0].totals.wall_kwh);
            assert_eq!(y.totals.end_soc, years[0].totals.end_soc);
        }
    }

    #[test]
    fn window_delivers_immediates_nwh_where_its_window_holds_the_stay() {
        // A window of the whole day holds every stay: `window` then
        // delivers each stay's energy in `immediate`'s whole nWh, leaves
        // every stay in its battery state, and looks every trip up.
        use crate::charging::year::VehicleMemo;
        let inp = worked_example(1);
        let (w, cy) = (&inp.world, &inp.class_years[0]);
        let mut all_day = inp.scenarios[2].clone();
        assert_eq!(all_day.strategy, Strategy::Window);
        all_day.stations.window_h = [0.0, 24.0];
        for i in 0..4 {
            let mut memo = VehicleMemo::default();
            let im = memo.year(w, cy, (i, i), &inp.scenarios[0], 1.3);
            let simulated = memo.trips.misses;
            let wi = memo.year(w, cy, (i, i), &all_day, 1.3);
            assert_eq!(memo.trips.misses, simulated, "vehicle {i}");
            assert_eq!(wi.totals.wall_kwh, im.totals.wall_kwh, "vehicle {i}");
            assert_eq!(wi.totals.end_soc, im.totals.end_soc);
            assert_eq!(wi.totals.window_overrides, 0);
        }
    }

    #[test]
    fn vehicles_split_by_stock_and_every_year_keeps_one() {
        assert_eq!(
            split(1000, &[(2020.0, 1_408_681), (2027.0, 13_591_319)]),
            vec![94, 906]
        );
        assert_eq!(split(3, &[(2020.0, 1), (2027.0, 1_000_000)]), vec![1, 2]);
        assert_eq!(split(7, &[(2020.0, 1), (2027.0, 1)]).iter().sum::<u64>(), 7);
    }
}
