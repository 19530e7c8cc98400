//! What a charging run reports: the report of one invocation and each
//! scenario's summaries (written as `summary.json` by [`super::store`]).

use crate::charging::domain::demand::DemandSummary;
use crate::fleet::SeasonEnergy;
use crate::run::Repaired;
use std::path::PathBuf;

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

/// What a shard did.
#[derive(Debug, Clone)]
pub struct ShardReport {
    /// Vehicle-years of the shard (all scenarios).
    pub cells: u64,
    /// Of those, simulated in this invocation (resumed chunks excluded).
    pub simulated: u64,
    /// Done chunks `--resume` found damaged and ran again.
    pub repaired: Vec<Repaired>,
}
