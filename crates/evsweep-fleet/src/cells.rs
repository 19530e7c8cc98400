//! Reading a sweep's summary back with Polars, and finding the cells a
//! fleet needs in it. Does IO (reads the summary tree and the manifest).
//!
//! The summary is one Hive-partitioned table, `<sweep>/summary/<k=v>/…/
//! part-*.parquet`; Polars scans the directory lazily, with the partition
//! keys as columns, and reads only the columns the fleet needs. The match
//! itself is a hash lookup here rather than a Polars join, so that every
//! cell the fleet needs is checked one by one — present, unique, ok — and
//! a miss is reported with its combination instead of silently dropping
//! rows.
//!
//! A parameter the fleet fixes (`vehicle`, `technology_year`, `season`, …)
//! is either an axis, hence a column, or the same for every cell: its
//! `[base]` value from the sweep's `manifest.json`, else the
//! [`TripConfig`] default. Values are compared as text, numbers in Rust's
//! shortest form (`2030`, `0.95`), so an integer axis matches an integer
//! year whichever type Parquet or the Hive path gave it.

use super::ProjectionError;
use evsweep::fleet::compute::{GhgRate, Rates};
use evsweep::fleet::FleetError;
use evsweep::fleet::{data_sheet_bench, FleetSpec, BEV};
use evsweep::output::{Manifest, MANIFEST_FILE, SUMMARY_COLUMNS, SUMMARY_TABLE};
use evsweep::sim::bench::Bench;
use evsweep::sim::config::TripConfig;
use evsweep::sweep::Location;
use polars::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Summary columns that are neither axes nor trip results.
const FIXED_COLUMNS: [&str; 4] = ["cell_id", "cell_index", "cell_status", "error"];
/// The column the projection is built on.
const CONSUMPTION: &str = "consumption_kwh_per_100km";
/// The `conditions` of real-world and of type-approval cells.
const REAL_WORLD: &str = "real_world";
/// Parameters checked once for the whole sweep when they are not axes;
/// naming them in every missing-cell message would only lengthen it.
const QUIET: [&str; 3] = ["climate", "conditions", "variant"];

/// A number as the lookups compare it: Rust's shortest round-trip form.
fn num(x: f64) -> String {
    format!("{x}")
}

/// A scalar TOML value as the lookups compare it; `None` for tables and arrays.
fn toml_text(v: &toml::Value) -> Option<String> {
    Some(match v {
        toml::Value::String(s) => s.clone(),
        // Exact for every integer below 2^53: years, months, counts.
        toml::Value::Integer(i) => num(*i as f64),
        toml::Value::Float(f) => num(*f),
        toml::Value::Boolean(b) => b.to_string(),
        _ => return None,
    })
}

/// Where a parameter's one value comes from when it is not an axis.
const FROM_BASE: &str = "from its [base]";
const FROM_DEFAULT: &str = "the default";
const FROM_NOWHERE: &str = "neither an axis nor set in its [base]";

/// Every visible file under the summary tree must be a Parquet part:
/// Polars would try to read anything else. Returns the number of parts.
fn check_summary_files(sweep: &Path, dir: &Path) -> Result<usize, ProjectionError> {
    let io = |path: &Path, source| {
        ProjectionError::Output(evsweep::output::OutputError::Io {
            path: path.to_path_buf(),
            source,
        })
    };
    if !dir.is_dir() {
        return Err(ProjectionError::NoSummary {
            path: sweep.to_path_buf(),
        });
    }
    let mut parts = 0;
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).map_err(|e| io(&d, e))? {
            let entry = entry.map_err(|e| io(&d, e))?;
            let path = entry.path();
            if entry.file_type().map_err(|e| io(&path, e))?.is_dir() {
                stack.push(path);
            } else if entry
                .file_name()
                .to_str()
                .is_some_and(|n| n.ends_with(".parquet") && !n.starts_with('.'))
            {
                parts += 1;
            } else {
                return Err(ProjectionError::StrayFile { path });
            }
        }
    }
    if parts == 0 {
        return Err(ProjectionError::NoSummary {
            path: sweep.to_path_buf(),
        });
    }
    Ok(parts)
}

/// The `[base]` table of the sweep's spec, from its manifest; empty when
/// the sweep has no manifest (a table written by other means).
fn manifest_base(sweep: &Path) -> Result<toml::Table, ProjectionError> {
    let Some(m) = Manifest::read(sweep)? else {
        return Ok(toml::Table::new());
    };
    let spec: toml::Table = m.spec_text.parse().map_err(|e: toml::de::Error| {
        let file = sweep.join(MANIFEST_FILE).display().to_string();
        ProjectionError::Fleet(FleetError::Toml {
            at: Location::file(&file),
            message: format!("spec_text: {}", e.message().trim_end()),
        })
    })?;
    Ok(match spec.get("base") {
        Some(toml::Value::Table(t)) => t.clone(),
        _ => toml::Table::new(),
    })
}

/// The trip defaults as a TOML table, by field name.
fn trip_defaults() -> toml::Table {
    // `TripConfig` is plain data with serde derives; should serialising it
    // ever fail, the defaults are unknown and every non-axis parameter is
    // reported as not set, which is an error message, not a wrong result.
    toml::Table::try_from(TripConfig::default()).unwrap_or_default()
}

/// A lookup: every parameter the sweep was read for, with the value the
/// fleet needs, in the order given to [`SweepCells::read`].
pub(crate) type Query<'a> = [(&'a str, String)];

/// A sweep's summary, read for lookups by a fixed set of parameters.
pub(crate) struct SweepCells {
    sweep: PathBuf,
    /// The looked-up parameters that are columns (axes), in lookup order.
    columns: Vec<String>,
    /// The others: the sweep's one value for every cell, and its origin.
    constants: HashMap<String, (Option<String>, &'static str)>,
    /// The sweep's axis columns the fleet does not look up.
    other_axes: Vec<String>,
    /// Row indices by the values of `columns`.
    index: HashMap<Vec<String>, Vec<usize>>,
    cell_id: Vec<Option<String>>,
    status: Vec<Option<String>>,
    error: Vec<Option<String>>,
    /// The result columns read (`consumption_kwh_per_100km` first), by name.
    values: Vec<(&'static str, Vec<Option<f64>>)>,
}

impl SweepCells {
    /// Reads the summary of the sweep in `sweep` for lookups by `params`,
    /// with its `consumption_kwh_per_100km` and the result columns `values`.
    pub(crate) fn read(
        sweep: &Path,
        params: &[&str],
        values: &[&'static str],
    ) -> Result<Self, ProjectionError> {
        let values: Vec<&'static str> = std::iter::once(CONSUMPTION)
            .chain(values.iter().copied())
            .collect();
        let dir = sweep.join(SUMMARY_TABLE);
        check_summary_files(sweep, &dir)?;
        let pl = |source: PolarsError| ProjectionError::Polars {
            sweep: sweep.to_path_buf(),
            message: source.to_string(),
        };
        let args = ScanArgsParquet {
            // Without polars' date features the Hive scan must not try to
            // parse partition values as dates (it panics asking for them).
            hive_options: HiveOptions {
                try_parse_dates: false,
                ..HiveOptions::new_enabled()
            },
            ..Default::default()
        };
        let mut lf = LazyFrame::scan_parquet(PlRefPath::try_from_path(&dir).map_err(pl)?, args)
            .map_err(pl)?;
        let schema = lf.collect_schema().map_err(pl)?;
        for &c in ["cell_id", "cell_status", "error"].iter().chain(&values) {
            if schema.get(c).is_none() {
                return Err(ProjectionError::MissingColumn {
                    sweep: sweep.to_path_buf(),
                    column: c.to_string(),
                });
            }
        }

        let base = manifest_base(sweep)?;
        let defaults = trip_defaults();
        let mut columns = Vec::new();
        let mut constants = HashMap::new();
        let mut exprs = Vec::new();
        for &p in params {
            match schema.get(p) {
                Some(dtype) => {
                    // Numbers to Float64 (one text form for Int64 and
                    // Float64 axes), names (Categorical, String) to String.
                    let to = if dtype.is_primitive_numeric() {
                        DataType::Float64
                    } else {
                        DataType::String
                    };
                    exprs.push(col(p).cast(to).alias(p));
                    columns.push(p.to_string());
                }
                None => {
                    let v = match base.get(p).and_then(toml_text) {
                        Some(v) => (Some(v), FROM_BASE),
                        None => match defaults.get(p).and_then(toml_text) {
                            Some(v) => (Some(v), FROM_DEFAULT),
                            None => (None, FROM_NOWHERE),
                        },
                    };
                    constants.insert(p.to_string(), v);
                }
            }
        }
        for c in ["cell_id", "cell_status", "error"] {
            exprs.push(col(c).cast(DataType::String).alias(c));
        }
        for &c in &values {
            exprs.push(col(c).cast(DataType::Float64).alias(c));
        }
        let other_axes: Vec<String> = schema
            .iter_names()
            .map(|n| n.as_str())
            .filter(|n| {
                !FIXED_COLUMNS.contains(n) && !SUMMARY_COLUMNS.contains(n) && !params.contains(n)
            })
            .map(str::to_string)
            .collect();

        let df = lf.select(exprs).collect().map_err(pl)?;
        let rows = df.height();
        let mut keys: Vec<Vec<String>> = vec![Vec::with_capacity(columns.len()); rows];
        for c in &columns {
            let column = df.column(c).map_err(pl)?;
            if let Ok(ca) = column.f64() {
                for (k, v) in keys.iter_mut().zip(ca.iter()) {
                    k.push(v.map(num).unwrap_or_default());
                }
            } else {
                let ca = column.str().map_err(pl)?;
                for (k, v) in keys.iter_mut().zip(ca.iter()) {
                    k.push(v.unwrap_or_default().to_string());
                }
            }
        }
        let strings = |c: &str| -> Result<Vec<Option<String>>, ProjectionError> {
            Ok(df
                .column(c)
                .map_err(pl)?
                .str()
                .map_err(pl)?
                .iter()
                .map(|v| v.map(str::to_string))
                .collect())
        };
        let mut value_columns = Vec::with_capacity(values.len());
        for &c in &values {
            let v: Vec<Option<f64>> = df
                .column(c)
                .map_err(pl)?
                .f64()
                .map_err(pl)?
                .iter()
                .collect();
            value_columns.push((c, v));
        }
        let mut index: HashMap<Vec<String>, Vec<usize>> = HashMap::new();
        for (i, k) in keys.into_iter().enumerate() {
            index.entry(k).or_default().push(i);
        }
        Ok(Self {
            sweep: sweep.to_path_buf(),
            columns,
            constants,
            other_axes,
            index,
            cell_id: strings("cell_id")?,
            status: strings("cell_status")?,
            error: strings("error")?,
            values: value_columns,
        })
    }

    /// Whether `param` is an axis (a column) of the sweep.
    pub(crate) fn is_column(&self, param: &str) -> bool {
        self.columns.iter().any(|c| c == param)
    }

    /// The battery-side consumption, kWh/100 km, of the one ok cell that
    /// matches `query`.
    pub(crate) fn consumption(&self, query: &Query) -> Result<f64, ProjectionError> {
        Ok(self.lookup(query, &[CONSUMPTION])?[0])
    }

    /// The result columns `want` (each read by [`SweepCells::read`]) of the
    /// one ok cell that matches `query`; each must be finite.
    pub(crate) fn lookup(&self, query: &Query, want: &[&str]) -> Result<Vec<f64>, ProjectionError> {
        let combination = query
            .iter()
            .filter(|(k, _)| self.is_column(k) || !QUIET.contains(k))
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ");
        let missing = |reason: String| ProjectionError::MissingCell {
            sweep: self.sweep.clone(),
            combination: combination.clone(),
            reason,
        };
        // A parameter that is not an axis must have the needed value in
        // every cell, or no cell matches.
        for (k, v) in query {
            if let Some((have, origin)) = self.constants.get(*k) {
                if have.as_ref() != Some(v) {
                    let have = have.as_deref().unwrap_or("(not set)");
                    return Err(missing(format!(
                        " (every cell of the sweep has {k} = {have}, {origin})"
                    )));
                }
            }
        }
        let key: Vec<String> = self
            .columns
            .iter()
            .map(|c| {
                query
                    .iter()
                    .find(|(k, _)| k == c)
                    .map(|(_, v)| v.clone())
                    .unwrap_or_default()
            })
            .collect();
        let rows = self.index.get(&key).map(Vec::as_slice).unwrap_or_default();
        let row = match rows {
            [] => return Err(missing(String::new())),
            [row] => *row,
            _ => {
                return Err(ProjectionError::AmbiguousCell {
                    sweep: self.sweep.clone(),
                    combination,
                    count: rows.len(),
                    other_axes: self.other_axes.clone(),
                })
            }
        };
        let cell_id = self.cell_id[row].clone().unwrap_or_default();
        if self.status[row].as_deref() != Some("ok") {
            return Err(ProjectionError::FailedCell {
                sweep: self.sweep.clone(),
                combination,
                cell_id,
                error: self.error[row]
                    .clone()
                    .unwrap_or_else(|| "(no error message)".into()),
            });
        }
        want.iter()
            .map(|&name| {
                let v = self
                    .values
                    .iter()
                    .find(|(n, _)| *n == name)
                    .and_then(|(_, v)| v[row]);
                match v {
                    Some(c) if c.is_finite() => Ok(c),
                    other => Err(ProjectionError::FailedCell {
                        sweep: self.sweep.clone(),
                        combination: combination.clone(),
                        cell_id: cell_id.clone(),
                        error: format!("{name} is {other:?} in an ok cell"),
                    }),
                }
            })
            .collect()
    }
}

/// The greenhouse-gas columns the projection reads (MODEL.md §13.6).
const TTW: &str = "ghg_ttw_g_per_km";
const WTW: &str = "ghg_wtw_g_per_km";

/// The energy and emission rates of every class, stock entry, drive and
/// month, from the real-world sweep in `from` and the type-approval sweep
/// in `ta_dir`. Fails on the first cell the fleet needs that is missing,
/// ambiguous or failed. Cells of zero stock or zero share are not needed;
/// the battery-side and type-approval energy only of classes with
/// battery-electric vehicles. The `drive` is looked up only when a class
/// has a drive other than `bev` (a sweep of battery-electric cells alone
/// need not name it).
pub(crate) fn fleet_rates(
    spec: &FleetSpec,
    from: &Path,
    ta_dir: &Path,
) -> Result<Rates, ProjectionError> {
    let month_axis = spec.months.axis();
    let by_drive = spec
        .classes
        .iter()
        .any(|c| c.drives.iter().any(|d| d.0 != BEV && d.1 > 0.0));
    let mut params = vec![
        "vehicle",
        "technology_year",
        month_axis,
        "driver",
        "terrain",
        "climate",
        "conditions",
        "variant",
    ];
    if by_drive {
        params.push("drive");
    }
    let real = SweepCells::read(from, &params, &[TTW, WTW])?;
    let ta = SweepCells::read(
        ta_dir,
        &[
            "vehicle",
            "cycle",
            "technology_year",
            "conditions",
            "variant",
        ],
        &[],
    )?;
    let variant = spec.variant.name();

    let mut real_rates = Vec::with_capacity(spec.classes.len());
    let mut ta_rates = Vec::with_capacity(spec.classes.len());
    let mut ghg_rates = Vec::with_capacity(spec.classes.len());
    for class in &spec.classes {
        let mut by_year = Vec::with_capacity(class.stock.len());
        let mut ta_by_year = Vec::with_capacity(class.stock.len());
        let mut ghg_by_year = Vec::with_capacity(class.stock.len());
        for &(year, n) in &class.stock {
            let mut months = [0.0; 12];
            let mut ghg = vec![[GhgRate::default(); 12]; class.drives.len()];
            if n == 0 {
                by_year.push(months);
                ta_by_year.push(0.0);
                ghg_by_year.push(ghg);
                continue;
            }
            let year_text = num(year as f64);
            for (di, (drive, share)) in class.drives.iter().enumerate() {
                if *share <= 0.0 {
                    continue;
                }
                let is_bev = drive == BEV;
                // Months that map onto the same sweep value share its cells.
                let mut per_value: HashMap<String, (f64, GhgRate)> = HashMap::new();
                for m in 0..12 {
                    let value = spec.months.value(m);
                    let rate = match per_value.get(&value) {
                        Some(&r) => r,
                        None => {
                            let mut kwh_per_km = 0.0;
                            let mut g = GhgRate::default();
                            for (driver, sd) in class.drivers.iter().filter(|d| d.1 > 0.0) {
                                for (terrain, st) in class.terrains.iter().filter(|t| t.1 > 0.0) {
                                    let mut q = vec![
                                        ("vehicle", class.vehicle.clone()),
                                        ("technology_year", year_text.clone()),
                                        (month_axis, value.clone()),
                                        ("driver", driver.clone()),
                                        ("terrain", terrain.clone()),
                                        ("climate", spec.climate.clone()),
                                        ("conditions", REAL_WORLD.into()),
                                        ("variant", variant.into()),
                                    ];
                                    if by_drive {
                                        q.push(("drive", drive.clone()));
                                    }
                                    let w = sd * st;
                                    if is_bev {
                                        let v = real.lookup(&q, &[CONSUMPTION, TTW, WTW])?;
                                        kwh_per_km += w * v[0] / 100.0;
                                        g.ttw_g_per_km += w * v[1];
                                        g.wtw_g_per_km += w * v[2];
                                    } else {
                                        let v = real.lookup(&q, &[TTW, WTW])?;
                                        g.ttw_g_per_km += w * v[0];
                                        g.wtw_g_per_km += w * v[1];
                                    }
                                }
                            }
                            per_value.insert(value, (kwh_per_km, g));
                            (kwh_per_km, g)
                        }
                    };
                    if is_bev {
                        months[m] = rate.0;
                    }
                    ghg[di][m] = rate.1;
                }
            }
            by_year.push(months);
            ghg_by_year.push(ghg);
            if class.bev_share() <= 0.0 {
                ta_by_year.push(0.0);
                continue;
            }
            // The bench cell of the same vehicle and technology year: the
            // data-sheet figure of exactly these vehicles (a heavy truck's:
            // its certification bench on a VECTO mission).
            let cycle = &class.type_approval_cycle;
            // Checked when the fleet spec was read.
            let (key, bench) = data_sheet_bench(cycle)
                .unwrap_or(Bench::TypeApproval)
                .spec_field();
            let c = ta.consumption(&[
                ("vehicle", class.vehicle.clone()),
                ("cycle", cycle.clone()),
                ("technology_year", year_text.clone()),
                (key, bench.into()),
                ("variant", variant.into()),
            ])?;
            ta_by_year.push(c / 100.0);
        }
        real_rates.push(by_year);
        ta_rates.push(ta_by_year);
        ghg_rates.push(ghg_by_year);
    }
    Ok(Rates {
        real: real_rates,
        type_approval: ta_rates,
        ghg: ghg_rates,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_name_every_parameter_a_fleet_fixes() {
        let d = trip_defaults();
        let get = |k: &str| d.get(k).and_then(toml_text);
        assert_eq!(get("vehicle").as_deref(), Some("small_car"));
        assert_eq!(get("driver").as_deref(), Some("standard"));
        assert_eq!(get("season").as_deref(), Some("summer"));
        assert_eq!(get("terrain").as_deref(), Some("flat"));
        assert_eq!(get("climate").as_deref(), Some("germany"));
        assert_eq!(get("technology_year").as_deref(), Some("2020"));
        assert_eq!(get("conditions").as_deref(), Some("real_world"));
        assert_eq!(get("variant").as_deref(), Some("extended"));
        assert_eq!(get("month"), None);
    }

    #[test]
    fn numbers_compare_as_text() {
        assert_eq!(num(2030.0), "2030");
        assert_eq!(toml_text(&toml::Value::Integer(2030)).unwrap(), "2030");
        assert_eq!(toml_text(&toml::Value::Float(0.95)).unwrap(), "0.95");
    }
}
