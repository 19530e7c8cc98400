//! Fleet and grid-demand projection over a finished sweep.
//!
//! A fleet spec ([`FleetSpec`], TOML under `fleets/`) says how many vehicles
//! of each class and technology year there are, how far they drive, how
//! their kilometres split over driver types and terrains, which sweep
//! season (or month) stands for each calendar month, the charging losses
//! and when charging happens. [`run_fleet_command`] joins it with the
//! summary of a real-world sweep and of a type-approval sweep (the bench
//! cells of the same vehicles and technology years) and writes four
//! tables under `<sweep>/fleet/<fleet>/`, and `fleet.toml`, a copy of the
//! fleet spec they were made from:
//!
//! - `annual.parquet`, one row per class, then `total`: `class`, `vehicle`
//!   (null for the total), `stock`, `annual_km_per_vehicle`, `vehicle_km`,
//!   `battery_twh_per_year`, `grid_twh_per_year`,
//!   `consumption_kwh_per_100km` (battery side), `grid_kwh_per_100km`,
//!   `type_approval_kwh_per_100km` (battery side),
//!   `type_approval_grid_kwh_per_100km`,
//!   `type_approval_battery_twh_per_year`, `type_approval_grid_twh_per_year`,
//!   `gap_frac` ((real − type approval) / type approval),
//!   `energy_share_frac` (the class's share of the fleet's energy),
//!   `charging_efficiency_frac`;
//! - `monthly.parquet`, one row per class and calendar month: `class`,
//!   `vehicle`, `month` (1–12), `days`, `sweep_value` (the season or month
//!   used), `vehicle_km`, `battery_gwh`, `grid_gwh`,
//!   `consumption_kwh_per_100km`;
//! - `hourly.parquet`, one row per hour of the year: `hour_of_year`
//!   (0-based), `month`, `day_of_year` (1-based), `weekday` (0 = Monday),
//!   `hour` (0–23), `grid_demand_mw` (the mean over the hour, so its sum
//!   over the year is the grid-side energy in MWh);
//! - `emissions.parquet`, one row per class and drive of its fleet mix
//!   (`[[class]] drives = { bev = …, fcev = …, cng = … }`, default all
//!   `bev`): `class`, `vehicle`, `drive`, `share`, `stock`, `vehicle_km`,
//!   `ttw_mt_co2e_per_year`, `wtt_mt_co2e_per_year`,
//!   `wtw_mt_co2e_per_year`, `wtw_g_per_km` (MODEL.md §13.5, from the
//!   cells' `ghg_*_g_per_km`); `annual.parquet` carries each class's and
//!   the fleet's TTW and WTW Mt CO₂e/a too. The energy figures count the
//!   battery-electric part of each class.
//!
//! Energies: "battery side" is the stored energy the sweep reports
//! (`consumption_kwh_per_100km`, MODEL.md §12); "grid side" is battery side
//! divided by the charging efficiency (charger × battery charging). Hours
//! are local standard time: every day has 24 hours (daylight saving is not
//! applied), so a year has 8760 (8784) rows. Weekends are Saturday and
//! Sunday; public holidays count as weekdays.
//!
//! Layers: [`spec`](FleetSpec) and the computation are pure; `cells` reads
//! the sweep summaries with Polars (lazy Hive-partitioned scan), `write`
//! writes the tables with the crate's arrow-rs Parquet writer
//! ([`evsweep::output::encode_parquet`], then [`evsweep::output::write_encoded`]:
//! temporary name, fsync, rename).

#![warn(missing_docs)]

mod calendar;
mod cells;
mod compute;
mod spec;
mod write;

#[cfg(test)]
mod tests;

pub use calendar::{days_in_month, days_in_year, is_leap, is_weekend, weekday};
pub use compute::{EmissionRow, FleetTotals, HourRow, MonthRow};
pub use spec::{
    parse_fleet, season_names, Charging, FleetSpec, MonthMap, TypeApproval, VehicleClass, BEV,
    DRIVES, SUM_TOLERANCE, TERRAINS, TYPE_APPROVAL_CYCLES,
};

use evsweep::output::OutputError;
use evsweep::sweep::Location;
use std::fmt;
use std::path::{Path, PathBuf};

/// Directory under a sweep root that holds fleet projections.
pub const FLEET_DIR: &str = "fleet";
/// File name of the annual table.
pub const ANNUAL_FILE: &str = "annual.parquet";
/// File name of the monthly table.
pub const MONTHLY_FILE: &str = "monthly.parquet";
/// File name of the hourly table.
pub const HOURLY_FILE: &str = "hourly.parquet";
/// File name of the greenhouse-gas table (by class and drive).
pub const EMISSIONS_FILE: &str = "emissions.parquet";
/// File name of the copy of the fleet spec the tables were made from.
pub const SPEC_FILE: &str = "fleet.toml";

/// Why a fleet projection failed. [`FleetError::is_input_error`] tells bad
/// input (exit code 2) from runtime failures (exit code 1).
#[derive(Debug, thiserror::Error)]
pub enum FleetError {
    /// The fleet file cannot be read.
    #[error("cannot read fleet file {}: {source}", path.display())]
    ReadFleet {
        /// The fleet file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// TOML syntax, a missing or unknown key, or a value of the wrong type.
    #[error("{at}: {message}")]
    Toml {
        /// Where.
        at: Location,
        /// The TOML parser's or deserializer's message.
        message: String,
    },
    /// A value out of its allowed range or set.
    #[error("{at}: `{field}`: {message}")]
    Spec {
        /// Where the value is written.
        at: Location,
        /// The field, e.g. `charging.weekday` or `class[1].annual_km`.
        field: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// The sweep folder does not exist or has no summary table.
    #[error("{}: no sweep summary here (expected {}/summary/<k=v>/…/part-*.parquet, as `evsweep run` writes it)", path.display(), path.display())]
    NoSummary {
        /// The sweep folder.
        path: PathBuf,
    },
    /// A file in the summary tree that is not a finished Parquet part.
    #[error("{}: not a summary part file; a leftover temporary means the sweep was interrupted (finish it with `evsweep run SPEC --resume`)", path.display())]
    StrayFile {
        /// The file.
        path: PathBuf,
    },
    /// The summary lacks a column the projection needs.
    #[error("{}: the summary has no column `{column}` (written by another evsweep version?)", sweep.display())]
    MissingColumn {
        /// The sweep folder.
        sweep: PathBuf,
        /// The column.
        column: String,
    },
    /// The sweep has no cell for a combination the fleet needs.
    #[error("{}: the sweep lacks the cell {combination} that the fleet needs{reason}; add it to the sweep, or drop it from the fleet", sweep.display())]
    MissingCell {
        /// The sweep folder.
        sweep: PathBuf,
        /// The combination, `vehicle=small_truck technology_year=2030 …`.
        combination: String,
        /// Why, where a parameter that is not an axis of the sweep has
        /// another value in every cell (` (every cell of the sweep has …)`),
        /// else empty.
        reason: String,
    },
    /// The cell the fleet needs failed in the sweep.
    #[error("{}: cell {cell_id} ({combination}) failed in the sweep, and the fleet needs it: {error}", sweep.display())]
    FailedCell {
        /// The sweep folder.
        sweep: PathBuf,
        /// The combination.
        combination: String,
        /// The cell's id.
        cell_id: String,
        /// The cell's error message.
        error: String,
    },
    /// More than one cell matches a combination: the sweep varies other
    /// parameters too, and the fleet cannot choose.
    #[error("{}: {count} cells match {combination}; the sweep also varies {}, which the fleet does not fix (give the fleet a sweep with one cell per combination)", sweep.display(), .other_axes.join(", "))]
    AmbiguousCell {
        /// The sweep folder.
        sweep: PathBuf,
        /// The combination.
        combination: String,
        /// Matching cells.
        count: usize,
        /// The sweep's other axis columns.
        other_axes: Vec<String>,
    },
    /// Polars failed to scan or read the summary.
    #[error("{}: reading the summary: {source}", sweep.display())]
    Polars {
        /// The sweep folder.
        sweep: PathBuf,
        /// The Polars error.
        source: polars::error::PolarsError,
    },
    /// Reading a sweep's manifest or writing a table failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Building an output batch failed.
    #[error("building the {table} table: {source}")]
    Arrow {
        /// The table.
        table: &'static str,
        /// The Arrow error.
        source: arrow_schema::ArrowError,
    },
}

impl FleetError {
    /// Whether this is bad input (the fleet file, or a sweep that does not
    /// fit the fleet): exit code 2. Otherwise a runtime failure: exit code 1.
    pub fn is_input_error(&self) -> bool {
        match self {
            FleetError::ReadFleet { .. }
            | FleetError::Toml { .. }
            | FleetError::Spec { .. }
            | FleetError::NoSummary { .. }
            | FleetError::StrayFile { .. }
            | FleetError::MissingColumn { .. }
            | FleetError::MissingCell { .. }
            | FleetError::FailedCell { .. }
            | FleetError::AmbiguousCell { .. } => true,
            FleetError::Polars { .. } | FleetError::Output(_) | FleetError::Arrow { .. } => false,
        }
    }
}

/// What a projection produced, for printing.
#[derive(Debug, Clone, PartialEq)]
pub struct FleetReport {
    /// The fleet's name.
    pub fleet: String,
    /// The projection year.
    pub year: i32,
    /// The real-world sweep folder read.
    pub sweep: PathBuf,
    /// The type-approval sweep folder read.
    pub type_approval_sweep: PathBuf,
    /// The folder the tables were written to.
    pub out_dir: PathBuf,
    /// Per class, in the fleet's order.
    pub classes: Vec<FleetTotals>,
    /// The whole fleet.
    pub total: FleetTotals,
    /// Hours in the year (rows of `hourly.parquet`).
    pub hours: usize,
    /// Highest hourly grid demand, MW.
    pub peak_grid_mw: f64,
    /// Hour of the year (0-based) of the peak.
    pub peak_hour_of_year: u32,
    /// Mean grid demand over the year, MW.
    pub mean_grid_mw: f64,
}

impl fmt::Display for FleetReport {
    /// A few lines for people: the totals and one line per class.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "fleet {} ({}), from {}",
            self.fleet,
            self.year,
            self.sweep.display()
        )?;
        writeln!(
            f,
            "{:<16} {:>12} {:>9} {:>9} {:>7} {:>10} {:>10} {:>7}",
            "class", "stock", "battery", "grid", "share", "real", "type-appr.", "gap"
        )?;
        writeln!(
            f,
            "{:<16} {:>12} {:>9} {:>9} {:>7} {:>10} {:>10} {:>7}",
            "", "", "TWh/a", "TWh/a", "", "kWh/100km", "kWh/100km", ""
        )?;
        for c in self.classes.iter().chain(std::iter::once(&self.total)) {
            writeln!(
                f,
                "{:<16} {:>12} {:>9.3} {:>9.3} {:>6.1}% {:>10.2} {:>10.2} {:>6.1}%",
                c.class,
                c.stock,
                c.battery_twh,
                c.grid_twh,
                100.0 * c.energy_share_frac,
                c.consumption_kwh_per_100km,
                c.type_approval_kwh_per_100km,
                100.0 * c.gap_frac
            )?;
        }
        write!(
            f,
            "grid demand: mean {:.0} MW, peak {:.0} MW at hour {} of {}; tables in {}",
            self.mean_grid_mw,
            self.peak_grid_mw,
            self.peak_hour_of_year,
            self.hours,
            self.out_dir.display()
        )
    }
}

/// Loads a fleet spec file and validates it.
pub fn load_fleet(path: &Path) -> Result<FleetSpec, FleetError> {
    read_fleet(path).map(|(_, spec)| spec)
}

/// The fleet file's text and its checked spec.
fn read_fleet(path: &Path) -> Result<(String, FleetSpec), FleetError> {
    let text = std::fs::read_to_string(path).map_err(|source| FleetError::ReadFleet {
        path: path.to_path_buf(),
        source,
    })?;
    let spec = parse_fleet(&text, &path.display().to_string())?;
    Ok((text, spec))
}

/// The type-approval sweep folder: `explicit` when given (the command
/// line's `--type-approval`), else the folder the fleet names in
/// `type_approval.sweep`, taken relative to the folder that holds the
/// real-world sweep `from` (normally `output/`; an absolute path stays).
pub fn type_approval_dir(spec: &FleetSpec, from: &Path, explicit: Option<&Path>) -> PathBuf {
    match explicit {
        Some(p) => p.to_path_buf(),
        None => from
            .parent()
            .unwrap_or_else(|| Path::new(""))
            .join(&spec.type_approval.sweep),
    }
}

/// Where a projection reads and writes.
#[derive(Debug, Clone, Copy)]
pub struct FleetPaths<'a> {
    /// The fleet spec (TOML).
    pub fleet: &'a Path,
    /// The real-world sweep's output folder, `output/<sweep>`.
    pub from: &'a Path,
    /// The type-approval sweep's output folder; `None`: the one the fleet
    /// names ([`type_approval_dir`]).
    pub type_approval: Option<&'a Path>,
    /// Where the tables go; `None`: `<from>/fleet/<fleet name>/`.
    pub out: Option<&'a Path>,
}

/// `evsweep fleet FLEET --from output/<sweep>`: projects the fleet over
/// the real-world sweep and the type-approval sweep and writes
/// `annual.parquet`, `monthly.parquet`, `emissions.parquet`, `hourly.parquet` and a copy of the
/// fleet spec (`fleet.toml`) into the output folder.
///
/// Nothing is written unless every cell the fleet needs is there and ok.
/// All four tables are encoded in memory first and then each written
/// under a temporary name and renamed, so a file under its final name is
/// always complete; `fleet.toml` is written last, after the tables.
pub fn run_fleet_command(paths: FleetPaths<'_>) -> Result<FleetReport, FleetError> {
    let (text, spec) = read_fleet(paths.fleet)?;
    let ta_dir = type_approval_dir(&spec, paths.from, paths.type_approval);
    let rates = cells::fleet_rates(&spec, paths.from, &ta_dir)?;
    let projection = compute::project(&spec, &rates);
    let out_dir = match paths.out {
        Some(o) => o.to_path_buf(),
        None => paths.from.join(FLEET_DIR).join(&spec.name),
    };
    write::write_tables(&out_dir, &spec, &projection, &text)?;
    let (peak_hour_of_year, peak_grid_mw) = projection.peak();
    let hours = projection.hourly.len();
    let mean_grid_mw = if hours == 0 {
        0.0
    } else {
        projection.total.grid_twh * 1e6 / hours as f64
    };
    Ok(FleetReport {
        fleet: spec.name.clone(),
        year: spec.year,
        sweep: paths.from.to_path_buf(),
        type_approval_sweep: ta_dir,
        out_dir,
        classes: projection.classes,
        total: projection.total,
        hours,
        peak_grid_mw,
        peak_hour_of_year,
        mean_grid_mw,
    })
}
