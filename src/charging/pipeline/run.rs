//! A charging run: reads and checks every input before anything is
//! simulated ([`super::inputs`]), computes `k_class`, simulates this
//! shard's vehicle-years chunk by chunk on a rayon pool ([`super::shards`]:
//! the sweep engine's manifest, resume and atomic writes), and, unsharded
//! or with `--merge`, reduces every shard's parts to the fleet tables and
//! the summary ([`super::reduce`], where `smart` charging is placed).

use super::inputs::{class_names, prepare, scale_factors, Inputs, Options};
use super::reduce::{check_shards, reduce};
use super::report::Report;
use super::shards::run_shard;
use crate::charging::ChargingError;
use crate::fleet::SeasonEnergy;
use crate::output::{spec_hash, Store};
use std::path::Path;
use std::time::Instant;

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

/// Runs the spec at `spec_path`: shard `opts.shard` of it and, when that
/// is the whole run, the reduce step; with `opts.merge` only the reduce
/// step over the complete shards in the output folder.
pub fn run(spec_path: &Path, opts: &Options) -> Result<Report, ChargingError> {
    let mut inputs = prepare(spec_path, opts)?;
    let merged;
    let mut opts = opts;
    if opts.merge && opts.vehicles_per_class.is_none() {
        // The merge takes the shards' own sample size (issue 26): their
        // manifests record `--vehicles-per-class` beside the spec's text.
        let store = Store::open_path(&opts.out)?
            .join("charging")
            .join(&inputs.spec.name);
        if let Some(n) = shards_vehicles_per_class(&store)? {
            let mut m = opts.clone();
            m.vehicles_per_class = Some(n);
            merged = m;
            opts = &merged;
            inputs = prepare(spec_path, opts)?;
        }
    }
    // An S3 `--out` (`Store::open_path`): the shards write there; the
    // reduce step runs on a local copy, its tables uploaded after.
    let store = Store::open_path(&opts.out)?
        .join("charging")
        .join(&inputs.spec.name);
    let mut copy = None;
    let mut root = store.display_path();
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
        root = store.local_root(&mut copy, &["sessions"])?;
        check_shards(&root, &spec_hash(&inputs.spec_text))?;
        None
    } else {
        let old = crate::run::shard::manifest_names_in(&store)?.is_empty();
        if let Some(dir) = store.as_local().filter(|_| !opts.resume && old) {
            // An output of a build before runs had manifests.
            super::store::clear(dir)?;
        }
        Some(pool.install(|| run_shard(&inputs, &k_class, opts, &store))?)
    };
    let mut warnings = warnings;
    let mut season = None;
    let scenarios = if opts.merge || opts.shard.1 == 1 {
        root = store.local_root(&mut copy, &["sessions"])?;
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
    // A peak whose standard error exceeds it says nothing (issue 26; 5
    // vehicles per class: 273 GW ± 437 GW): said per scenario and class.
    for (key, classes) in &scenarios {
        for c in classes.iter().filter(|c| c.peak_se_mw > c.peak_mw) {
            let at: Vec<String> = key.iter().map(|(k, v)| format!("{k}={v}")).collect();
            warnings.push(format!(
                "{} {}: the peak's standard error ({:.0} MW) exceeds the peak ({:.0} MW): \
                 too few vehicles for a peak, raise --vehicles-per-class",
                at.join(", "),
                c.class,
                c.peak_se_mw,
                c.peak_mw
            ));
        }
    }
    let k_named: Vec<(String, f64)> = class_names(&inputs)
        .into_iter()
        .zip(k_class.iter().copied())
        .collect();
    let report = Report {
        root: store.display_path(),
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
        super::store::summary_json(&root, &inputs.spec, &report)?;
    }
    if let Some(c) = &copy {
        // The tables first, the summary (the mark of a finished run) last.
        for name in super::store::REDUCED.iter().rev() {
            c.upload(name)?;
        }
    }
    Ok(report)
}

/// The `--vehicles-per-class` the shards in `store` ran with, read from
/// the line `prepare` appends to the spec text their manifests hold;
/// `None` when no manifest names one (the spec's own count).
fn shards_vehicles_per_class(store: &Store) -> Result<Option<u64>, ChargingError> {
    const MARK: &str = "# evsweep charging --vehicles-per-class ";
    for name in crate::run::shard::manifest_names_in(store)? {
        let Some(bytes) = store.read(&name)? else {
            continue;
        };
        let Ok(m) = serde_json::from_slice::<serde_json::Value>(&bytes) else {
            continue;
        };
        let text = m.get("spec_text").and_then(|t| t.as_str()).unwrap_or("");
        if let Some(n) = text
            .lines()
            .rev()
            .find_map(|l| l.strip_prefix(MARK))
            .and_then(|n| n.trim().parse().ok())
        {
            return Ok(Some(n));
        }
    }
    Ok(None)
}
