//! Sweeps: the spec (TOML), its validation, grid expansion, stable cell
//! ids, sharding, and the resolution of a cell into simulation inputs.
//!
//! - [`load_spec`] parses and validates a spec into a [`Plan`]; nothing
//!   runs on a bad spec. It reads the files the spec names (vehicle files,
//!   cycles, climates, profiles) to check them.
//! - [`Grid`] expands the plan lazily: [`Grid::len`] and [`Grid::cell`] are
//!   O(axes), pure, and allocate only the cell; [`Grid::shard`] splits it.
//! - [`Resolver`] turns a [`Cell`] into a `ResolvedTrip`, caching vehicles
//!   and routes that cells share; it is `Sync` and knows nothing of threads.
//!
//! A cell's id is `cell_id(seed, grid.params(cell))`: a hash of its
//! resolved parameters, not of its position, so it survives reordering of
//! the axes and sharding.

pub mod cell;
mod error;
mod grid;
mod idhash;
mod idle;
mod paths;
mod plan;
mod resolve;
pub mod sample;
#[cfg(test)]
mod sample_tests;
mod spec;
#[cfg(test)]
mod tests;

pub use cell::{cell_id, CellId, ParamValue};
pub use error::{chain as error_chain, line_col, CellError, Location, ShardError, SpecError};
pub use grid::{parse_shard, Cell, Grid};
pub use idle::{cold_cells_without_cabin, idle_axes};
pub use paths::{ROUTE_FIELDS, TRIP_FIELDS, VEHICLE_FIELDS};
pub use plan::{expand_report, load_spec, Plan, FULL_CHECK_MAX_CELLS};
pub use resolve::Resolver;
pub use spec::{
    is_directory_name, Axis, Compression, OutputSpec, SweepSpec, TimeseriesMode, DEFAULT_SEED,
};
