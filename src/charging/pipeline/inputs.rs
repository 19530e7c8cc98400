//! A charging run: reads and checks every input before anything is
//! simulated, samples the vehicles, simulates this shard's vehicle-years
//! chunk by chunk on a rayon pool ([`super::shards`]: the sweep engine's
//! manifest, resume and atomic writes), and, unsharded or with `--merge`,
//! reduces every shard's parts to the fleet tables and the summary
//! ([`super::reduce`], where `smart` charging is placed).

use super::calendar::{Timeline, SLOT_S};
use super::demand::DemandSummary;
use super::hourly::{Column, Hourly};
use super::mobility::{MobilityTables, UserGroup, BUILTIN};
use super::reduce::{check_shards, reduce};
use super::shards::{run_shard, ShardReport};
use super::spec::{line_of, parse_group, ChargingSpec, FleetFile, Scenario, Strategy};
use super::trace::Traces;
use super::write;
use super::year::{unscaled_km, ClassYear, World};
use super::ChargingError;
use crate::climate::Climate;
use crate::fleet::SeasonEnergy;
use crate::output::spec_hash;
use crate::rng::StableHasher;
use crate::run::StopFlag;
use crate::sim::config::{vehicle_from_table, vehicle_toml, TripConfig};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// `k_class` outside this range earns a warning (§15.3).
const K_RANGE: (f64, f64) = (0.6, 1.6);

/// Options of a run.
#[derive(Debug, Clone)]
pub struct Options {
    /// Output root: the run writes `<out>/charging/<name>/`.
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
    pub stop: Option<&'static StopFlag>,
    /// Called after each chunk with the vehicle-years done and in all of
    /// this shard (resumed chunks counted as done).
    pub progress: Option<Progress>,
}

/// A progress callback: `(done, total)` vehicle-years of the shard.
#[derive(Clone)]
pub struct Progress(pub std::sync::Arc<dyn Fn(u64, u64) + Send + Sync>);

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Progress(..)")
    }
}

impl Default for Options {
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

/// A scenario's axis values and the summaries of each class and the fleet.
pub type ScenarioSummary = (Vec<(String, String)>, Vec<DemandSummary>);

/// What a run did.
#[derive(Debug, Clone)]
pub struct Report {
    /// The output folder.
    pub root: PathBuf,
    /// Vehicle-years of the whole run (vehicles × scenarios).
    pub vehicle_years: u64,
    /// This shard's simulation: its vehicle-years, those simulated now
    /// and the chunks repaired on resume (`None` for `--merge`).
    pub shard: Option<ShardReport>,
    /// Wall-clock seconds of this invocation.
    pub seconds: f64,
    /// Per scenario: its axis values and the summaries of each class and
    /// the fleet (empty for a shard of several: `--merge` reduces them).
    pub scenarios: Vec<ScenarioSummary>,
    /// Warnings (e.g. `k_class` out of range).
    pub warnings: Vec<String>,
    /// `k_class` of each class.
    pub k_class: Vec<(String, f64)>,
    /// The season-based projection's grid energy of each class and the
    /// fleet (`evsweep fleet`'s computation over the same fleet file,
    /// its cells simulated under this run's model variant).
    pub season_based: Option<Vec<SeasonEnergy>>,
    /// The model variant of the run (and of the season-based cells).
    pub variant: crate::sim::Variant,
}

/// The season-based grid energy of the run's classes (§15.5): the fleet
/// file projected as `evsweep fleet` projects it, its cells simulated
/// through the library under the run's model variant, so that the ratio
/// compares the methods (behaviour in a weather year against seasons and
/// fixed cycles), not two vehicle models.
fn season_based(inp: &Inputs) -> Result<Vec<SeasonEnergy>, String> {
    let name = inp.fleet_path.display().to_string();
    let fleet = crate::fleet::parse_fleet(&inp.fleet_text, &name).map_err(|e| e.to_string())?;
    let dir = inp.fleet_path.parent().unwrap_or(Path::new("."));
    crate::fleet::season_grid_energy(&fleet, &inp.spec.classes, inp.spec.variant, dir)
        .map_err(|e| e.to_string())
}

fn read(path: &Path) -> Result<String, ChargingError> {
    std::fs::read_to_string(path).map_err(|source| ChargingError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// The checked inputs of a run.
pub(super) struct Inputs {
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

/// Runs the spec at `spec_path`: shard `opts.shard` of it and, when that
/// is the whole run, the reduce step; with `opts.merge` only the reduce
/// step over the complete shards in the output folder.
pub fn run(spec_path: &Path, opts: &Options) -> Result<Report, ChargingError> {
    let inputs = prepare(spec_path, opts)?;
    let root = opts.out.join("charging").join(&inputs.spec.name);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| ChargingError::Model {
            class: "-".into(),
            message: format!("thread pool: {e}"),
        })?;
    let started = Instant::now();
    let (k_class, warnings) = pool.install(|| scale_factors(&inputs));
    let shard = if opts.merge {
        check_shards(&root, &spec_hash(&inputs.spec_text))?;
        None
    } else {
        if !opts.resume && crate::run::shard::manifest_names(&root)?.is_empty() {
            // An output of a build before runs had manifests.
            write::clear(&root)?;
        }
        Some(pool.install(|| run_shard(&inputs, &k_class, opts, &root))?)
    };
    let mut warnings = warnings;
    let mut season = None;
    let scenarios = if opts.merge || opts.shard.1 == 1 {
        let mut s = pool.install(|| reduce(&inputs, &root))?;
        match pool.install(|| season_based(&inputs)) {
            Ok(e) => {
                for (_, classes) in &mut s {
                    for c in classes.iter_mut() {
                        if let Some(x) = e.iter().find(|x| x.class == c.class) {
                            c.set_season_based(x.grid_twh_per_year);
                        }
                    }
                }
                season = Some(e);
            }
            Err(e) => warnings.push(format!("no season-based comparison: {e}")),
        }
        s
    } else {
        Vec::new()
    };
    let k_named: Vec<(String, f64)> = class_names(&inputs)
        .into_iter()
        .zip(k_class.iter().copied())
        .collect();
    let report = Report {
        root: root.clone(),
        vehicle_years: inputs.counts.iter().sum::<u64>() * inputs.scenarios.len() as u64,
        shard,
        seconds: started.elapsed().as_secs_f64(),
        scenarios,
        warnings,
        k_class: k_named,
        season_based: season,
        variant: inputs.spec.variant,
    };
    if !report.scenarios.is_empty() {
        write::summary_json(&root, &inputs.spec, &report)?;
    }
    Ok(report)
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
pub(super) fn prepare(spec_path: &Path, opts: &Options) -> Result<Inputs, ChargingError> {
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
            let (to, top) = (sc.stations.charge_to, cy.vehicle.battery.soc_max);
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
    s: &super::spec::SignalSpec,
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
pub(super) fn scale_factors(inp: &Inputs) -> (Vec<f64>, Vec<String>) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The worked example's inputs with `n` vehicles per class.
    fn worked_example(n: u64) -> Inputs {
        let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("charging/germany-2030.toml");
        let opts = Options {
            vehicles_per_class: Some(n),
            ..Options::default()
        };
        prepare(&spec, &opts).unwrap()
    }

    #[test]
    fn the_trip_memo_changes_nothing_and_serves_the_strategies_of_equal_energy() {
        use crate::charging::memo::VehicleMemo;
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
            misses.push(memo.misses);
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
        assert!(memo.hits >= 2 * years[0].totals.trips, "{}", memo.hits);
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
        use crate::charging::memo::VehicleMemo;
        let inp = worked_example(1);
        let (w, cy) = (&inp.world, &inp.class_years[0]);
        let mut all_day = inp.scenarios[2].clone();
        assert_eq!(all_day.strategy, Strategy::Window);
        all_day.stations.window_h = [0.0, 24.0];
        for i in 0..4 {
            let mut memo = VehicleMemo::default();
            let im = memo.year(w, cy, (i, i), &inp.scenarios[0], 1.3);
            let simulated = memo.misses;
            let wi = memo.year(w, cy, (i, i), &all_day, 1.3);
            assert_eq!(memo.misses, simulated, "vehicle {i}");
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
