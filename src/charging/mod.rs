//! The fleet's charging demand from simulated vehicle-years (MODEL.md §15).
//!
//! A charging spec names a fleet (classes, stock, annual distance), a
//! weather year, the mobility tables, user groups, stations, a signal and
//! scenario axes. Each sampled vehicle draws its year from its own seeded
//! stream (common to all scenarios: §15.7); every trip runs through the
//! vehicle model ([`crate::sim::run_trip`]) at its own hours of the weather
//! year with the battery carried from trip to trip; every parking stop may
//! charge by the scenario's strategy. The demand is summed in fixed point
//! per class, location and 15-minute slot and scaled to the stock.
//!
//! Three layers, each depending only on those before it:
//!
//! - [`domain`]: the pure pieces (timeline, input tables, the survey's
//!   trips, traces, sessions and slots, valley filling, demand figures);
//! - [`year`]: one vehicle-year ([`year::simulate_year`], the memo that
//!   a vehicle's scenarios share);
//! - [`pipeline`]: the run (inputs read and checked, one shard's chunks on
//!   the sweep engine's manifest, resume and atomic writes, the reduce step
//!   where `smart` is placed over the whole fleet, the tables' store).
//!
//! [`spec`] is the charging spec all three read.

pub mod domain;
pub mod pipeline;
pub mod spec;
pub mod year;

pub use pipeline::{check_shards, run, Options, Report, ScenarioSummary, ShardReport};

use std::path::PathBuf;

/// Errors of a charging run.
#[derive(Debug, thiserror::Error)]
pub enum ChargingError {
    /// Bad input: a file, its line, the field and what is allowed.
    #[error("{source_name}:{line}: {field}: {message}")]
    Input {
        /// The file (or table) concerned.
        source_name: String,
        /// 1-based line.
        line: usize,
        /// The field or column.
        field: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// A file could not be read.
    #[error("{}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A vehicle or climate could not be built.
    #[error("class {class}: {message}")]
    Model {
        /// The class.
        class: String,
        /// The cause, as text.
        message: String,
    },
    /// Writing the output failed.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// The sweep engine's shard machinery refused or stopped the run
    /// (another spec's output, nothing to resume, a lock, a signal).
    #[error(transparent)]
    Run(#[from] crate::run::RunError),
    /// The output folder's shards cannot be merged (bad input).
    #[error("{}: {message}", root.display())]
    Shards {
        /// The run's folder.
        root: PathBuf,
        /// What is missing or wrong.
        message: String,
    },
}

impl From<crate::csv::CsvError> for ChargingError {
    fn from(e: crate::csv::CsvError) -> Self {
        Self::Input {
            source_name: e.source_name,
            line: e.line,
            field: e.field,
            message: e.message,
        }
    }
}

impl ChargingError {
    /// A bad-input error.
    pub fn input(source: &str, line: usize, field: &str, message: impl Into<String>) -> Self {
        Self::Input {
            source_name: source.to_string(),
            line,
            field: field.to_string(),
            message: message.into(),
        }
    }

    /// Whether the error is bad input (exit 2) rather than a runtime failure.
    pub fn is_input_error(&self) -> bool {
        match self {
            Self::Input { .. } | Self::Read { .. } | Self::Model { .. } | Self::Shards { .. } => {
                true
            }
            Self::Run(e) => e.is_input_error(),
            Self::Output(_) => false,
        }
    }

    /// The exit code: 2 bad input, 128 + signal when interrupted, else 1.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Run(e) => e.exit_code(),
            e if e.is_input_error() => 2,
            _ => 1,
        }
    }
}
