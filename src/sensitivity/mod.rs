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

mod table;

use crate::gsa::{self, Bootstrap, Design, Method};
use crate::output::{read_table, Manifest, OutputError, MANIFEST_FILE, SUMMARY_TABLE};
use crate::sweep::sample::{parse_spec_text, SampleSpec, META_AXES};
use crate::sweep::SpecError;
use arrow_array::{Array, RecordBatch};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use table::{column_f64, column_text};

/// The summary columns analysed when `--output` is not given (those present).
pub const DEFAULT_OUTPUTS: [&str; 2] = ["consumption_kwh_per_100km", "range_km"];

/// Whether a summary column holds a numeric greenhouse-gas result
/// (analysed by default): the g/km and g/tkm fields, not the `ghg_preset`
/// and `ghg_pathway` names beside them.
fn is_ghg_column(name: &str) -> bool {
    name.starts_with("ghg_") && (name.ends_with("_g_per_km") || name.ends_with("_g_per_tkm"))
}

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
    /// Sampled parameter path.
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
    /// The sample as the spec gives it.
    pub sample: SampleSpec,
    /// Axes grouped by.
    pub by: Vec<String>,
    /// Outputs analysed.
    pub outputs: Vec<String>,
    /// One row per group, output and parameter, in that order.
    pub rows: Vec<IndexRow>,
    /// Second-order indices (when the design has the BA matrices).
    pub pairs: Vec<PairRow>,
}

/// Analyses the sweep in `sweep` (see the module docs).
pub fn analyze(sweep: &Path, opts: &Options) -> Result<Analysis, SensitivityError> {
    let input = |message: String| SensitivityError::Input {
        sweep: sweep.to_path_buf(),
        message,
    };
    let manifest =
        Manifest::read(sweep)?.ok_or_else(|| SensitivityError::NoManifest(sweep.into()))?;
    let mpath = sweep.join(MANIFEST_FILE);
    let spec =
        parse_spec_text(&manifest.spec_text, &mpath.display().to_string()).map_err(|source| {
            SensitivityError::Spec {
                path: mpath.clone(),
                source: Box::new(source),
            }
        })?;
    let sample = spec.sample.clone().ok_or_else(|| {
        input("the sweep has no [sample] table: nothing to analyse (see README, Sensitivity analysis)".into())
    })?;
    let d = &sample.design;
    if d.method != Method::Morris && !d.indices {
        return Err(input(format!(
            "the {} design has no Saltelli scheme (indices = false): Sobol' indices need [sample] indices = true",
            d.method.name()
        )));
    }
    let grid_axes: Vec<String> = spec
        .axes
        .iter()
        .filter(|a| !crate::sweep::sample::is_sampled(Some(&sample), &a.name))
        .map(|a| a.name.to_string())
        .collect();
    let by = if opts.by.is_empty() {
        grid_axes.clone()
    } else {
        for b in &opts.by {
            if !grid_axes.contains(b) {
                return Err(input(format!(
                    "--by {b}: not a grid axis of the sweep (grid axes: {})",
                    list_or_none(&grid_axes)
                )));
            }
        }
        if let Some(missing) = grid_axes.iter().find(|a| !opts.by.contains(a)) {
            return Err(input(format!(
                "--by must name every grid axis (each grid cell holds its own design; pooling them would mix designs): `{missing}` is missing (grid axes: {})",
                grid_axes.join(", ")
            )));
        }
        opts.by.clone()
    };

    let batches = read_table(sweep, SUMMARY_TABLE)?;
    if batches.is_empty() {
        return Err(input("no summary table (has the sweep run?)".into()));
    }
    let schema = batches[0].schema();
    let has = |c: &str| schema.column_with_name(c).is_some();
    let outputs: Vec<String> = if opts.outputs.is_empty() {
        let mut o: Vec<String> = DEFAULT_OUTPUTS
            .iter()
            .filter(|c| has(c))
            .map(|c| c.to_string())
            .collect();
        for f in schema.fields() {
            if is_ghg_column(f.name()) && !o.contains(f.name()) {
                o.push(f.name().clone());
            }
        }
        o
    } else {
        for o in &opts.outputs {
            let numeric = schema
                .column_with_name(o)
                .is_some_and(|(_, f)| f.data_type().is_numeric());
            if !numeric {
                return Err(input(format!(
                    "--output {o}: not a numeric column of the summary (e.g. {})",
                    DEFAULT_OUTPUTS.join(", ")
                )));
            }
        }
        opts.outputs.clone()
    };
    if outputs.is_empty() {
        return Err(input(
            "no output column to analyse (give --output COLUMN)".into(),
        ));
    }

    let design = Design::build(d);
    let rows_per_group = design.rows.len();
    // Per group: the outputs by design row (NaN until filled), and failures.
    struct Group {
        y: Vec<Vec<f64>>,
        filled: Vec<bool>,
        failed: Vec<(u64, String)>,
    }
    let mut groups: BTreeMap<Vec<String>, Group> = BTreeMap::new();
    for batch in &batches {
        read_batch(
            sweep,
            batch,
            &by,
            &outputs,
            &design,
            |key, row, status, values| {
                let g = groups.entry(key).or_insert_with(|| Group {
                    y: vec![vec![f64::NAN; rows_per_group]; outputs.len()],
                    filled: vec![false; rows_per_group],
                    failed: Vec::new(),
                });
                if g.filled[row] {
                    return Err(format!("design row {row} appears twice"));
                }
                g.filled[row] = true;
                if status != "ok" {
                    g.failed.push((row as u64, status.to_string()));
                }
                for (o, v) in values.iter().enumerate() {
                    g.y[o][row] = *v;
                }
                Ok(())
            },
        )?;
    }

    let mut rows = Vec::new();
    let mut pairs = Vec::new();
    let names: Vec<String> = sample
        .parameters
        .iter()
        .map(|p| p.path.to_string())
        .collect();
    for (key, g) in &groups {
        let shown = describe_group(&by, key);
        let missing = g.filled.iter().filter(|f| !**f).count();
        if missing > 0 {
            return Err(SensitivityError::Incomplete {
                sweep: sweep.into(),
                message: format!(
                    "{shown}: {missing} of {rows_per_group} design rows have no summary row (is the sweep finished? `evsweep run --resume`)"
                ),
            });
        }
        if let Some((row, status)) = g.failed.first() {
            return Err(SensitivityError::Incomplete {
                sweep: sweep.into(),
                message: format!(
                    "{shown}: {} cells did not finish (design row {row}: cell_status {status}); indices need every row of the design",
                    g.failed.len()
                ),
            });
        }
        for (o, out) in outputs.iter().enumerate() {
            let y = &g.y[o];
            let fail = |e: gsa::EstimateError| SensitivityError::Incomplete {
                sweep: sweep.into(),
                message: format!("{shown}, {out}: {e}"),
            };
            if d.method == Method::Morris {
                let m = gsa::morris_measures(&design, y, opts.bootstrap).map_err(fail)?;
                for (p, m) in names.iter().zip(m) {
                    rows.push(IndexRow {
                        group: key.clone(),
                        output: out.clone(),
                        parameter: p.clone(),
                        measures: Measures::Morris(m),
                    });
                }
            } else {
                let r = gsa::sobol_indices(y, d.k, d.second_order, opts.bootstrap).map_err(fail)?;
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
    }
    Ok(Analysis {
        sweep: sweep.to_path_buf(),
        sample,
        by,
        outputs,
        rows,
        pairs,
    })
}

fn list_or_none(v: &[String]) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

fn describe_group(by: &[String], key: &[String]) -> String {
    if by.is_empty() {
        return "the sample".into();
    }
    let parts: Vec<String> = by
        .iter()
        .zip(key)
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    format!("{{{}}}", parts.join(", "))
}

/// Calls `each(group key, design row, cell_status, outputs)` for every
/// summary row of `batch`, after checking its design columns against the
/// rebuilt design.
fn read_batch(
    sweep: &Path,
    batch: &RecordBatch,
    by: &[String],
    outputs: &[String],
    design: &Design,
    mut each: impl FnMut(Vec<String>, usize, &str, &[f64]) -> Result<(), String>,
) -> Result<(), SensitivityError> {
    let bad = |message: String| SensitivityError::Incomplete {
        sweep: sweep.to_path_buf(),
        message: format!("summary: {message}"),
    };
    let col = |name: &str| -> Result<&dyn Array, SensitivityError> {
        batch
            .column_by_name(name)
            .map(|c| c.as_ref())
            .ok_or_else(|| bad(format!("no column `{name}`")))
    };
    let text = |name: &str| -> Result<Vec<Option<String>>, SensitivityError> {
        column_text(col(name)?)
            .ok_or_else(|| bad(format!("column `{name}` is not text or a number")))
    };
    let num = |name: &str| -> Result<Vec<Option<f64>>, SensitivityError> {
        column_f64(col(name)?).ok_or_else(|| bad(format!("column `{name}` is not numeric")))
    };
    let keys: Vec<Vec<Option<String>>> = by.iter().map(|b| text(b)).collect::<Result<_, _>>()?;
    let status = text("cell_status")?;
    let ys: Vec<Vec<Option<f64>>> = outputs.iter().map(|o| num(o)).collect::<Result<_, _>>()?;
    let meta: Vec<Vec<Option<String>>> = META_AXES
        .iter()
        .map(|m| text(m))
        .collect::<Result<_, _>>()?;
    let mut values = vec![0.0; outputs.len()];
    for r in 0..batch.num_rows() {
        let row_text = meta[0][r].clone().unwrap_or_default();
        let row: usize = row_text
            .parse()
            .ok()
            .filter(|&i: &usize| i < design.rows.len())
            .ok_or_else(|| {
                bad(format!(
                    "sample_row {row_text:?} is not a row of the design ({} rows)",
                    design.rows.len()
                ))
            })?;
        let want = &design.rows[row];
        let recorded = (
            meta[1][r].clone().unwrap_or_default(),
            meta[2][r].clone().unwrap_or_default(),
            meta[3][r].clone().unwrap_or_default(),
        );
        let expected = (
            want.index.to_string(),
            want.role.matrix().to_string(),
            want.role.column().map_or(-1, |c| c as i64).to_string(),
        );
        if recorded != expected {
            return Err(bad(format!(
                "design row {row} is recorded as (sample_index, sample_matrix, sample_column) = {recorded:?}, the spec's design has {expected:?}"
            )));
        }
        let key: Vec<String> = keys
            .iter()
            .map(|k| k[r].clone().unwrap_or_default())
            .collect();
        let s = status[r].as_deref().unwrap_or("");
        for (v, y) in values.iter_mut().zip(&ys) {
            *v = y[r].unwrap_or(f64::NAN);
        }
        each(key, row, s, &values).map_err(&bad)?;
    }
    Ok(())
}

/// Writes `indices.parquet` (and `second_order.parquet`) under
/// `<sweep>/sensitivity/`; returns the files written.
pub fn write(analysis: &Analysis) -> Result<Vec<PathBuf>, SensitivityError> {
    table::write(analysis)
}
