//! `evsweep sensitivity --target-ci`: a sampled sweep as a
//! [`gsa::adaptive::Study`], grown by extension rounds ([`super::extend`])
//! until every S1 and ST interval of the target outputs is narrower than
//! the target, or until the budget of cells. Does IO (runs the rounds).
//!
//! The history starts below the N the sweep holds: the indices at N/2,
//! N/4 … (down to 4) are those of the first base samples, exactly what a
//! study stopped there would have given, so a study run at its converged N
//! from the start still shows how it got there.

use super::extend::{extends, run_round, RoundOptions, RoundReport};
use super::{estimate, read, Analysis, Measures, Options, Outputs, SensitivityError};
use super::{DEFAULT_OUTPUTS, MANIFEST_FILE};
use crate::gsa::adaptive::{self, Convergence, Study, Widest};

/// Smallest N of the history (or the sweep's N, when smaller).
const HISTORY_FROM_N: u64 = 4;

/// What to converge to.
#[derive(Debug, Clone)]
pub struct TargetOptions<'a> {
    /// Every interval narrower than this.
    pub ci: f64,
    /// Outputs whose intervals count; empty: [`DEFAULT_OUTPUTS`] among
    /// those analysed.
    pub outputs: Vec<String>,
    /// The study's cells may not pass this (all grid cells, all rounds).
    pub max_cells: u64,
    /// How the rounds run.
    pub round: RoundOptions<'a>,
}

/// Where an interval is.
#[derive(Debug, Clone, PartialEq)]
pub struct Where {
    /// Values of the `by` axes.
    pub group: Vec<String>,
    /// Summary column.
    pub output: String,
    /// Parameter (or group of parameters).
    pub parameter: String,
    /// `s1` or `st`.
    pub index: &'static str,
}

/// The loop's result.
#[derive(Debug, Clone)]
pub struct History {
    /// The steps and why it stopped.
    pub convergence: Convergence<Where>,
    /// The indices at the N reached.
    pub analysis: Analysis,
    /// The outputs whose intervals counted.
    pub targets: Vec<String>,
    /// The target and budget.
    pub ci: f64,
    /// The budget of cells.
    pub max_cells: u64,
    /// The rounds run now.
    pub rounds: Vec<RoundReport>,
}

struct SweepStudy<'a> {
    outputs: Outputs,
    opts: &'a Options,
    target: &'a TargetOptions<'a>,
    targets: Vec<String>,
    last: Option<Analysis>,
    rounds: Vec<RoundReport>,
    log: &'a dyn Fn(&str),
}

impl Study for SweepStudy<'_> {
    type At = Where;
    type Error = SensitivityError;

    fn cells(&self, n: u64) -> u64 {
        self.outputs.cells(n)
    }

    fn extend_to(&mut self, n: u64) -> Result<(), SensitivityError> {
        let o = &self.outputs;
        (self.log)(&format!(
            "extending to N = {n}: {} new cells",
            o.cells(n) - o.cells(o.n)
        ));
        let r = run_round(&o.sweep, &o.name, &o.spec_text, n, self.target.round)?;
        (self.log)(&format!(
            "  {}: {} cells ({} simulated now) in {:.1} s",
            r.root.display(),
            r.cells,
            r.simulated,
            r.seconds
        ));
        self.rounds.push(r);
        self.outputs = read(&o.sweep, self.opts)?;
        if self.outputs.n != n {
            return Err(SensitivityError::Incomplete {
                sweep: self.outputs.sweep.clone(),
                message: format!(
                    "after the round to N = {n} the complete design reaches N = {} only",
                    self.outputs.n
                ),
            });
        }
        Ok(())
    }

    fn widest(&mut self, n: u64) -> Result<Widest<Where>, SensitivityError> {
        let a = estimate(&self.outputs, n, self.opts.bootstrap)?;
        let mut w: Option<Widest<Where>> = None;
        for r in a.rows.iter().filter(|r| self.targets.contains(&r.output)) {
            let Measures::Sobol { s1, st } = r.measures else {
                continue;
            };
            for (index, e) in [("s1", s1), ("st", st)] {
                let width = e.hi - e.lo;
                if w.as_ref().is_none_or(|w| width > w.width) {
                    w = Some(Widest {
                        width,
                        at: Where {
                            group: r.group.clone(),
                            output: r.output.clone(),
                            parameter: r.parameter.clone(),
                            index,
                        },
                    });
                }
            }
        }
        self.last = Some(a);
        w.ok_or_else(|| SensitivityError::Input {
            sweep: self.outputs.sweep.clone(),
            message: "no Sobol' index of the target outputs".into(),
        })
    }
}

/// Converges the study in `sweep` (see the module docs); `log` gets a line
/// per round.
pub fn converge(
    sweep: &std::path::Path,
    opts: &Options,
    target: &TargetOptions,
    log: &dyn Fn(&str),
) -> Result<History, SensitivityError> {
    let input = |message: String| SensitivityError::Input {
        sweep: sweep.to_path_buf(),
        message,
    };
    let outputs = read(sweep, opts)?;
    if !extends(&outputs.sample) {
        return Err(input(format!(
            "--target-ci needs a design that keeps its points when N doubles (method = \"sobol\" or \"random\" with indices = true; this one is {})",
            outputs.sample.design.method.name()
        )));
    }
    let targets: Vec<String> = if target.outputs.is_empty() {
        let d: Vec<String> = outputs
            .outputs
            .iter()
            .filter(|o| DEFAULT_OUTPUTS.contains(&o.as_str()))
            .cloned()
            .collect();
        if d.is_empty() {
            outputs.outputs.clone()
        } else {
            d
        }
    } else {
        target.outputs.clone()
    };
    if let Some(o) = targets.iter().find(|o| !outputs.outputs.contains(o)) {
        return Err(input(format!("target output {o} is not analysed")));
    }
    let have = outputs.n;
    if outputs.cells(have) > target.max_cells {
        return Err(input(format!(
            "--max-cells {}: the study already has {} cells ({} in {MANIFEST_FILE} and its rounds)",
            target.max_cells,
            outputs.cells(have),
            sweep.display()
        )));
    }
    let mut study = SweepStudy {
        outputs,
        opts,
        target,
        targets,
        last: None,
        rounds: Vec::new(),
        log,
    };
    let mut c = adaptive::converge(
        &mut study,
        HISTORY_FROM_N.min(have),
        have,
        adaptive::Target {
            ci: target.ci,
            max_cells: target.max_cells,
        },
    )?;
    let analysis = study
        .last
        .take()
        .ok_or_else(|| input("nothing estimated".into()))?;
    // In the history, "extended" is beyond the sweep's own N: reached by
    // extension rounds, of this run or of an earlier one.
    let own_n = study.outputs.sample.design.n;
    for s in &mut c.history {
        s.extended = s.n > own_n;
    }
    Ok(History {
        convergence: c,
        analysis,
        targets: study.targets,
        ci: target.ci,
        max_cells: target.max_cells,
        rounds: study.rounds,
    })
}
