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

mod cells;
mod error;
mod write;

pub use error::ProjectionError;

#[cfg(test)]
mod tests;

// The pure part lives in the core (`evsweep::fleet`), so that `evsweep
// charging` can project without Polars; this crate adds the Polars reader.
pub use evsweep::calendar::{days_in_month, days_in_year, is_leap, is_weekend, weekday};
pub use evsweep::fleet::{
    compute, parse_fleet, season_grid_energy, season_names, Charging, EmissionRow, FleetError,
    FleetSpec, FleetTotals, HourRow, MonthMap, MonthRow, SeasonEnergy, TypeApproval, VehicleClass,
    BEV, DRIVES, SUM_TOLERANCE, TERRAINS, TYPE_APPROVAL_CYCLES,
};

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
        let (m, d, h) =
            evsweep::calendar::date_of_hour(i64::from(self.year), self.peak_hour_of_year);
        write!(
            f,
            "grid demand: mean {:.0} MW, peak {:.0} MW on {} {} {} at {:02}:00–{:02}:00 \
             (local standard time; hour {} of {}); tables in {}",
            self.mean_grid_mw,
            self.peak_grid_mw,
            d,
            evsweep::calendar::month_name(m),
            self.year,
            h,
            h + 1,
            self.peak_hour_of_year,
            self.hours,
            self.out_dir.display()
        )
    }
}

/// Loads a fleet spec file and validates it.
pub fn load_fleet(path: &Path) -> Result<FleetSpec, ProjectionError> {
    read_fleet(path).map(|(_, spec)| spec)
}

/// The fleet file's text and its checked spec.
fn read_fleet(path: &Path) -> Result<(String, FleetSpec), ProjectionError> {
    let text = std::fs::read_to_string(path).map_err(|source| ProjectionError::ReadFleet {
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
pub fn run_fleet_command(paths: FleetPaths<'_>) -> Result<FleetReport, ProjectionError> {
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
