//! The fleet projection's pure part (MODEL.md §11, §13.5): the fleet spec
//! ([`FleetSpec`], TOML under `fleets/`), the projection of
//! per-km rates onto stock, months and hours ([`compute`]), and the
//! season-based energy of a fleet simulated without a sweep on disk
//! ([`season_grid_energy`], for `evsweep charging`). The `evsweep-fleet`
//! crate (`crates/evsweep-fleet`, the only Polars user) reads a finished
//! sweep's summaries into these rates and writes the fleet tables; the core
//! builds without it.

pub mod compute;
mod simulate;
mod spec;

pub use compute::{EmissionRow, FleetTotals, HourRow, MonthRow};
pub use simulate::{season_grid_energy, SeasonEnergy};
pub use spec::{
    data_sheet_bench, parse_fleet, season_names, Charging, FleetSpec, MonthMap, TypeApproval,
    VehicleClass, BEV, DRIVES, SUM_TOLERANCE, TERRAINS, TYPE_APPROVAL_CYCLES,
};

use crate::sweep::Location;

/// A fleet file that cannot be used: every error the core's fleet code
/// raises is bad input (exit code 2). Reading sweeps and writing the
/// projection's tables is the fleet crate's (crates/evsweep-fleet), and so
/// are the errors of those steps.
#[derive(Debug, thiserror::Error)]
pub enum FleetError {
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
}
