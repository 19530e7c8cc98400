//! `evsweep sensitivity`: Sobol' indices or Morris measures of a finished
//! sampled sweep. Does IO: reads `<sweep>/manifest.json` and the summary
//! table, writes `<sweep>/sensitivity/indices.parquet` (and
//! `second_order.parquet` when the design has the BA matrices).
//!
//! The design is rebuilt from the spec text the manifest holds (it is a
//! pure function of the spec), and every summary row is placed by its
//! `sample_row`; the rows' recorded `sample_index`, `sample_matrix` and
//! `sample_column` must match the rebuilt design, so an analysis never
//! runs on outputs in the wrong order. Each combination of the grid axes
//! (every one of them, or the `--by` list, which must then name them all:
//! pooling two grid cells would mix two designs) is analysed on its own.
//!
//! With `--target-ci` ([`converge`]) the sweep grows by extension rounds
//! under `<sweep>/extension/` ([`extend`]) until its intervals are narrow
//! enough; an analysis reads the sweep together with its complete rounds,
//! at the largest N they reach, and `convergence.parquet` records the
//! history beside `indices.parquet`.

mod converge;
pub mod extend;
mod read;
mod table;

use crate::gsa::{self, Bootstrap, Design, Method};
use crate::output::{OutputError, MANIFEST_FILE};
use crate::sweep::sample::SampleSpec;
use crate::sweep::SpecError;
use read::describe_group;
use std::path::{Path, PathBuf};

pub use converge::{converge, History, TargetOptions, Where};
pub use read::{read, sample_of, Outputs};
pub use table::{column_f64, column_text};

/// The summary columns analysed when `--output` is not given (those present).
pub const DEFAULT_OUTPUTS: [&str; 2] = ["consumption_kwh_per_100km", "range_km"];

/// What to analyse.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Summary columns; empty: [`DEFAULT_OUTPUTS`] and the GHG columns present.
    pub outputs: Vec<String>,
    /// Grid axes to group by; empty: every grid axis.
    pub by: Vec<String>,
    /// Bootstrap settings.
    pub bootstrap: Bootstrap,
}

/// Errors of the analysis.
#[derive(Debug, thiserror::Error)]
pub enum SensitivityError {
    /// Reading or writing a file.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// No manifest: not a sweep's output folder.
    #[error("{}: no {MANIFEST_FILE} (not a sweep's output folder)", .0.display())]
    NoManifest(PathBuf),
    /// The spec in the manifest does not parse.
    #[error("{}: the spec it records: {source}", path.display())]
    Spec {
        /// The manifest.
        path: PathBuf,
        /// Why (boxed: a spec error is large).
        source: Box<SpecError>,
    },
    /// A bad option or a sweep that cannot be analysed.
    #[error("{}: {message}", sweep.display())]
    Input {
        /// The sweep folder.
        sweep: PathBuf,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// An extension round could not be set up or run.
    #[error("{}: {message}", sweep.display())]
    Round {
        /// The sweep folder.
        sweep: PathBuf,
        /// What failed.
        message: String,
    },
    /// Outputs that do not make a complete design (failed or missing cells).
    #[error("{}: {message}", sweep.display())]
    Incomplete {
        /// The sweep folder.
        sweep: PathBuf,
        /// Which group and rows.
        message: String,
    },
}

impl SensitivityError {
    /// Whether the error is bad input (exit code 2) rather than a failure.
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            SensitivityError::NoManifest(_)
                | SensitivityError::Spec { .. }
                | SensitivityError::Input { .. }
        )
    }
}

/// The indices of one parameter for one output in one group.
#[derive(Debug, Clone, PartialEq)]
pub struct IndexRow {
    /// Values of the `by` axes, in `Analysis::by` order.
    pub group: Vec<String>,
    /// Summary column.
    pub output: String,
    /// Sampled parameter path (with `[sample.groups]`: the group's name).
    pub parameter: String,
    /// Sobol' S1 and ST, or Morris μ* and σ (see [`Measures`]).
    pub measures: Measures,
}

/// The measures of a row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measures {
    /// Sobol' first-order and total indices.
    Sobol {
        /// First order.
        s1: gsa::Estimate,
        /// Total.
        st: gsa::Estimate,
    },
    /// Morris measures.
    Morris(gsa::MorrisMeasures),
}

impl Measures {
    /// Column names of [`Measures::values`] (`s1`, `s1_lo`, … or `mu`, …).
    pub fn names(&self) -> &'static [&'static str] {
        match self {
            Measures::Sobol { .. } => &["s1", "s1_lo", "s1_hi", "st", "st_lo", "st_hi"],
            Measures::Morris(_) => &["mu", "mu_star", "mu_star_lo", "mu_star_hi", "sigma"],
        }
    }

    /// The measures in [`Measures::names`] order.
    pub fn values(&self) -> Vec<f64> {
        match self {
            Measures::Sobol { s1, st } => vec![s1.value, s1.lo, s1.hi, st.value, st.lo, st.hi],
            Measures::Morris(m) => vec![m.mu, m.mu_star.value, m.mu_star.lo, m.mu_star.hi, m.sigma],
        }
    }

    /// What the table is sorted by: ST, or μ* for Morris.
    pub fn rank(&self) -> f64 {
        match self {
            Measures::Sobol { st, .. } => st.value,
            Measures::Morris(m) => m.mu_star.value,
        }
    }
}

/// A second-order index.
#[derive(Debug, Clone, PartialEq)]
pub struct PairRow {
    /// Values of the `by` axes.
    pub group: Vec<String>,
    /// Summary column.
    pub output: String,
    /// The two parameters.
    pub parameters: (String, String),
    /// S2.
    pub s2: gsa::Estimate,
}

/// The result of [`analyze`].
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The sweep folder.
    pub sweep: PathBuf,
    /// The sample as the spec gives it (`design.n` is the spec's N).
    pub sample: SampleSpec,
    /// Base samples the indices are estimated from.
    pub n: u64,
    /// Axes grouped by.
    pub by: Vec<String>,
    /// Outputs analysed.
    pub outputs: Vec<String>,
    /// One row per group, output and parameter, in that order.
    pub rows: Vec<IndexRow>,
    /// Second-order indices (when the design has the BA matrices).
    pub pairs: Vec<PairRow>,
    /// Outputs that are constant over a group's sample (`{group} · output`),
    /// skipped: their indices are undefined (0/0), not zero.
    pub constant: Vec<String>,
}

impl Analysis {
    /// Lines for people where an estimate means little (issue 26): a first-
    /// order index above 1 (the estimator's sampling error; an index is a
    /// share of variance) and an interval wider than 1 (N too small).
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for r in &self.rows {
            let Measures::Sobol { s1, st } = r.measures else {
                continue;
            };
            let at = || {
                format!(
                    "{} of {}",
                    r.output,
                    read::describe_group(&self.by, &r.group)
                )
            };
            if s1.value > 1.0 {
                out.push(format!(
                    "S1 of {} is {:.3} > 1 ({}): sampling error dominates; raise N",
                    r.parameter,
                    s1.value,
                    at()
                ));
            }
            for (name, e) in [("S1", s1), ("ST", st)] {
                if e.hi - e.lo > 1.0 {
                    out.push(format!(
                        "the {name} interval of {} spans {:.3} > 1 ({}): it says nothing; raise N",
                        r.parameter,
                        e.hi - e.lo,
                        at()
                    ));
                }
            }
        }
        out
    }
}

/// Analyses the sweep in `sweep` (see the module docs) at the N its
/// complete extension rounds reach.
pub fn analyze(sweep: &Path, opts: &Options) -> Result<Analysis, SensitivityError> {
    let o = read(sweep, opts)?;
    estimate(&o, o.n, opts.bootstrap)
}

/// The indices of every group and output estimated from the first `n`
/// base samples of `o` (`n` at most `o.n`; Morris: all of them).
pub fn estimate(o: &Outputs, n: u64, boot: Bootstrap) -> Result<Analysis, SensitivityError> {
    let d = &o.sample.design;
    let mut design_n = d.clone();
    design_n.n = o.n;
    let rows_n = (n.min(o.n) * d.rows_per_sample()) as usize;
    let design = (d.method == Method::Morris).then(|| Design::build(&design_n));
    let names = o.sample.index_names();
    let mut rows = Vec::new();
    let mut pairs = Vec::new();
    let mut constant = Vec::new();
    for (key, ys) in &o.groups {
        let shown = describe_group(&o.by, key);
        for (out, y) in o.outputs.iter().zip(ys) {
            // A constant output (a BEV's tank-to-wheel GHG) has no variance
            // to apportion: skipped with a note, not given indices of 0.
            let used = if design.is_some() {
                &y[..]
            } else {
                &y[..rows_n.min(y.len())]
            };
            if let Some(first) = used.first() {
                if used.iter().all(|v| v.to_bits() == first.to_bits()) {
                    constant.push(format!("{shown} · {out}"));
                    continue;
                }
            }
            let fail = |e: gsa::EstimateError| SensitivityError::Incomplete {
                sweep: o.sweep.clone(),
                message: format!("{shown}, {out}: {e}"),
            };
            if let Some(design) = &design {
                let m = gsa::morris_measures(design, y, boot).map_err(fail)?;
                for (p, m) in names.iter().zip(m) {
                    rows.push(IndexRow {
                        group: key.clone(),
                        output: out.clone(),
                        parameter: p.clone(),
                        measures: Measures::Morris(m),
                    });
                }
                continue;
            }
            let r =
                gsa::sobol_indices(&y[..rows_n], d.blocks(), d.second_order, boot).map_err(fail)?;
            for (i, p) in names.iter().enumerate() {
                rows.push(IndexRow {
                    group: key.clone(),
                    output: out.clone(),
                    parameter: p.clone(),
                    measures: Measures::Sobol {
                        s1: r.s1[i],
                        st: r.st[i],
                    },
                });
            }
            for (i, j, s2) in r.s2 {
                pairs.push(PairRow {
                    group: key.clone(),
                    output: out.clone(),
                    parameters: (names[i].clone(), names[j].clone()),
                    s2,
                });
            }
        }
    }
    Ok(Analysis {
        sweep: o.sweep.clone(),
        sample: o.sample.clone(),
        n: if design.is_some() { o.n } else { n.min(o.n) },
        by: o.by.clone(),
        outputs: o.outputs.clone(),
        rows,
        pairs,
        constant,
    })
}

/// Writes `indices.parquet` (and `second_order.parquet`) under
/// `<sweep>/sensitivity/`; returns the files written.
pub fn write(analysis: &Analysis) -> Result<Vec<PathBuf>, SensitivityError> {
    table::write(analysis)
}

/// Writes the indices at the N reached and, beside them,
/// `convergence.parquet`: one row per N of the history (n, cells,
/// widest_ci with its index, output, parameter and grid cell,
/// predicted_n, extended: whether N is beyond the sweep's own and came
/// from extension rounds, target_ci); returns the files written.
pub fn write_history(h: &History) -> Result<Vec<PathBuf>, SensitivityError> {
    let mut files = table::write(&h.analysis)?;
    files.push(table::write_history(h)?);
    Ok(files)
}
