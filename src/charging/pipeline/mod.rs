//! The charging run's pipeline: its checked inputs ([`inputs`]), one
//! shard's chunks of vehicle-years ([`shards`], their intermediate results
//! in [`partial`]), the reduce step to the fleet tables and the summary
//! ([`reduce`], `smart`'s placed pieces held within a bound by
//! [`placements`]), the tables' encoding ([`store`]), and the run that ties
//! them together ([`run`], reporting a [`Report`]). Dependencies go one
//! way: `run` → `reduce`, `shards` → `partial` → `store` → `report`, and
//! everything → `inputs`.

pub mod inputs;
pub mod partial;
mod placements;
mod reduce;
mod report;
mod run;
pub mod shards;
pub mod store;

pub use inputs::Options;
pub use reduce::check_shards;
pub use report::{Report, ScenarioSummary, ShardReport};
pub use run::run;
