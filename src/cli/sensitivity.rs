//! `evsweep sensitivity`: Sobol' indices (or Morris measures) of a finished
//! sampled sweep, printed sorted by total index and written to
//! `<sweep>/sensitivity/indices.parquet`; with `--target-ci` (or
//! `[sample] target_ci`), the sweep is first doubled by extension rounds
//! until its intervals are that narrow, and the history is printed and
//! written to `<sweep>/sensitivity/convergence.parquet`.

use super::{CliError, Session};
use crate::gsa::adaptive::Stop;
use crate::gsa::Bootstrap;
use crate::sensitivity::extend::RoundOptions;
use crate::sensitivity::{
    analyze, converge, sample_of, write, write_history, Analysis, History, IndexRow, Measures,
    Options, SensitivityError, TargetOptions,
};
use clap::Args;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

/// Arguments of `evsweep sensitivity`.
#[derive(Debug, Args)]
pub struct SensitivityArgs {
    /// The sweep's output folder, e.g. output/sensitivity (or
    /// s3://bucket/prefix/sensitivity, with the `s3` feature).
    dir: PathBuf,
    /// A summary column to analyse (repeatable; default:
    /// consumption_kwh_per_100km, range_km and the GHG columns present).
    #[arg(long = "output", value_name = "COLUMN")]
    outputs: Vec<String>,
    /// A grid axis to group by (repeatable; default and required: every grid axis).
    #[arg(long = "by", value_name = "AXIS")]
    by: Vec<String>,
    /// Bootstrap replicates of the confidence intervals.
    #[arg(long, default_value_t = 1000)]
    resamples: usize,
    /// Confidence level of the intervals, in (0, 1).
    #[arg(long, default_value_t = 0.95)]
    confidence: f64,
    /// Seed of the bootstrap resampling.
    #[arg(long, default_value_t = 2021)]
    seed: u64,
    /// Double N (simulating only the new cells) until every S1 and ST
    /// interval of the target outputs (the --output columns, or
    /// consumption_kwh_per_100km and range_km) is narrower than this
    /// (default: the spec's `[sample] target_ci`, if any).
    #[arg(long, value_name = "WIDTH")]
    target_ci: Option<f64>,
    /// With a target: never grow the study beyond this many cells, all grid
    /// cells and rounds together (default: the spec's `[sample] max_cells`, else 10000000).
    #[arg(long, value_name = "N")]
    max_cells: Option<u64>,
    /// Worker threads of the extension rounds (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Print nothing on success (the tables are still written).
    #[arg(long, short)]
    quiet: bool,
}

/// The budget when neither the command line nor the spec gives one.
const DEFAULT_MAX_CELLS: u64 = 10_000_000;

/// Runs `evsweep sensitivity`: a folder that is not a sampled sweep, or a
/// bad option, is exit code 2; an incomplete design or an IO failure is 1.
/// An `s3://` folder is read from a local copy of its summaries, cells and
/// manifests, and the tables written go back to its `sensitivity/`.
pub fn run(mut args: SensitivityArgs, session: &Session<'_>) -> Result<(), CliError> {
    let dir = super::remote::ReadDir::open(&args.dir, &["timeseries", "figures", "fleet"])?;
    if !dir.is_remote() {
        return run_local(args, session);
    }
    let spec_target = sample_of(&dir.path).ok().flatten().and_then(|s| s.target);
    if args.target_ci.is_some() || spec_target.is_some() {
        return Err(CliError::input(format!(
            "{}: extension rounds (--target-ci, or the spec's [sample] target_ci) run new sweeps, \
             which go to local folders only; copy the sweep to a local folder and run there",
            args.dir.display()
        )));
    }
    let remote = std::mem::replace(&mut args.dir, dir.path.clone());
    let quiet = args.quiet;
    run_local(args, session)?;
    let n = dir.upload("sensitivity")?;
    if !quiet {
        eprintln!(
            "evsweep: uploaded {n} files to {}/sensitivity/",
            remote.display()
        );
    }
    Ok(())
}

/// [`run`] on a local folder.
fn run_local(args: SensitivityArgs, session: &Session<'_>) -> Result<(), CliError> {
    if args.dir.is_file() {
        // A spec given where its output belongs: say which command comes first.
        let name = std::fs::read_to_string(&args.dir)
            .ok()
            .and_then(|t| t.parse::<toml::Table>().ok())
            .and_then(|t| t.get("name").and_then(|n| n.as_str()).map(str::to_string))
            .unwrap_or_else(|| "NAME".into());
        let spec = args.dir.display();
        return Err(CliError::input(format!(
            "{spec} is a file, not a sweep's output folder: run the sampled sweep first \
             (evsweep run {spec}), then evsweep sensitivity output/{name}"
        )));
    }
    if !(args.confidence > 0.0 && args.confidence < 1.0) {
        return Err(CliError::input(format!(
            "--confidence {}: expected a level strictly between 0 and 1",
            args.confidence
        )));
    }
    if args.resamples == 0 {
        return Err(CliError::input("--resamples 0: expected at least 1"));
    }
    let opts = Options {
        outputs: args.outputs,
        by: args.by,
        bootstrap: Bootstrap {
            resamples: args.resamples,
            confidence: args.confidence,
            seed: args.seed,
        },
    };
    let fail = |e: SensitivityError| {
        if e.is_input_error() {
            CliError::input(e)
        } else {
            CliError::runtime(super::chain(&e))
        }
    };
    if args.threads == Some(0) {
        return Err(CliError::input("--threads must be at least 1"));
    }
    let spec_target = match sample_of(&args.dir) {
        Ok(s) => s.and_then(|s| s.target),
        // The analysis names the problem.
        Err(_) => None,
    };
    let ci = args.target_ci.or(spec_target.map(|t| t.ci));
    if let Some(ci) = ci {
        if !(ci > 0.0 && ci < 1.0) {
            return Err(CliError::input(format!(
                "--target-ci {ci}: expected an interval width strictly between 0 and 1"
            )));
        }
    }
    let (analysis, files, history) = match ci {
        None => {
            let a = analyze(&args.dir, &opts).map_err(fail)?;
            let files = write(&a).map_err(fail)?;
            (a, files, None)
        }
        Some(ci) => {
            let target = TargetOptions {
                ci,
                outputs: opts.outputs.clone(),
                max_cells: args
                    .max_cells
                    .or(spec_target.and_then(|t| t.max_cells))
                    .unwrap_or(DEFAULT_MAX_CELLS),
                round: RoundOptions {
                    threads: args.threads,
                    stop: Some(session.stop),
                    progress: session.progress,
                },
            };
            let quiet = args.quiet;
            let log = |line: &str| {
                if !quiet {
                    eprintln!("evsweep: {line}");
                }
            };
            let h = converge(&args.dir, &opts, &target, &log).map_err(fail)?;
            let files = write_history(&h).map_err(fail)?;
            (h.analysis.clone(), files, Some(h))
        }
    };
    // Said even with --quiet: what the tables leave out or cannot support.
    for c in &analysis.constant {
        eprintln!("evsweep: note: {c} is constant over the sample: no indices (skipped)");
    }
    for w in analysis.warnings() {
        eprintln!("evsweep: warning: {w}");
    }
    if let Some(h) = history
        .as_ref()
        .filter(|h| h.convergence.stop != Stop::Converged)
    {
        // Said even with --quiet: the target was not met.
        eprintln!("evsweep: {}", outcome(h));
    }
    if !args.quiet {
        let mut text = report(&analysis, opts.bootstrap.confidence);
        if let Some(h) = &history {
            text.push('\n');
            text.push_str(&history_report(h, &analysis.by));
        }
        for f in files {
            let _ = writeln!(text, "wrote {}", f.display());
        }
        // A closed pipe (`| head`) ends quietly: the tables are written.
        let mut out = std::io::stdout().lock();
        if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
            if e.kind() != std::io::ErrorKind::BrokenPipe {
                return Err(CliError::runtime(format!("stdout: {e}")));
            }
        }
    }
    Ok(())
}

/// The printed tables: per group and output, parameters by total index
/// (Morris: by μ*), largest first.
pub fn report(a: &Analysis, confidence: f64) -> String {
    let mut s = String::new();
    let d = &a.sample.design;
    // Writing into a String cannot fail.
    let _ = writeln!(
        s,
        "{}: {} design, N = {}, k = {}{}, {:.0} % bootstrap intervals",
        a.sweep.display(),
        d.method.name(),
        a.n,
        d.k,
        if a.sample.groups.is_empty() {
            String::new()
        } else {
            format!(" in {} groups", a.sample.groups.len())
        },
        confidence * 100.0
    );
    let mut i = 0;
    while i < a.rows.len() {
        let first = &a.rows[i];
        let mut j = i;
        while j < a.rows.len() && a.rows[j].group == first.group && a.rows[j].output == first.output
        {
            j += 1;
        }
        let mut block: Vec<&IndexRow> = a.rows[i..j].iter().collect();
        block.sort_by(|x, y| y.measures.rank().total_cmp(&x.measures.rank()));
        let group: Vec<String> =
            a.by.iter()
                .zip(&first.group)
                .map(|(k, v)| format!("{k}={v}"))
                .collect();
        let _ = writeln!(
            s,
            "\n{}{}",
            if group.is_empty() {
                String::new()
            } else {
                format!("{} · ", group.join(", "))
            },
            first.output
        );
        let width = block
            .iter()
            .map(|r| r.parameter.chars().count())
            .max()
            .unwrap_or(0)
            .max(9);
        match first.measures {
            Measures::Sobol { .. } => {
                let _ = writeln!(
                    s,
                    "  {:width$}  {:>7}  {:>17}  {:>7}  {:>17}",
                    "parameter", "S1", "interval", "ST", "interval"
                );
            }
            Measures::Morris(_) => {
                let _ = writeln!(
                    s,
                    "  {:width$}  {:>10}  {:>23}  {:>10}  {:>10}",
                    "parameter", "mu*", "interval", "mu", "sigma"
                );
            }
        }
        for r in block {
            match r.measures {
                Measures::Sobol { s1, st } => {
                    let _ = writeln!(
                        s,
                        "  {:width$}  {:>7.4}  [{:>7.4}, {:>7.4}]  {:>7.4}  [{:>7.4}, {:>7.4}]",
                        r.parameter, s1.value, s1.lo, s1.hi, st.value, st.lo, st.hi
                    );
                }
                Measures::Morris(m) => {
                    let _ = writeln!(
                        s,
                        "  {:width$}  {:>10.4}  [{:>10.4}, {:>10.4}]  {:>10.4}  {:>10.4}",
                        r.parameter, m.mu_star.value, m.mu_star.lo, m.mu_star.hi, m.mu, m.sigma
                    );
                }
            }
        }
        i = j;
    }
    s
}

/// Where an interval is, for a reader: `ST of p (output, {axis=value})`.
fn describe(w: &crate::sensitivity::Where, by: &[String]) -> String {
    let cell: Vec<String> = by
        .iter()
        .zip(&w.group)
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    format!(
        "{} of {} ({}{})",
        w.index.to_uppercase(),
        w.parameter,
        w.output,
        if cell.is_empty() {
            String::new()
        } else {
            format!(", {}", cell.join(", "))
        }
    )
}

/// The closing sentence: converged, or stopped by the budget.
fn outcome(h: &History) -> String {
    let c = &h.convergence;
    let Some(last) = c.history.last() else {
        return "no estimate".into();
    };
    let by = &h.analysis.by;
    match c.stop {
        Stop::Converged => format!(
            "converged at N = {} ({} cells): every S1 and ST interval of {} is narrower than {} (the widest, {:.4}, is {})",
            last.n,
            last.cells,
            h.targets.join(", "),
            h.ci,
            last.widest.width,
            describe(&last.widest.at, by)
        ),
        Stop::Budget { next_cells } => format!(
            "NOT converged: the budget stopped it at N = {} ({} cells), before the target {}: the widest interval is {:.4} ({}); N = {} would need {} cells, more than --max-cells {} (its width predicts N = {})",
            last.n,
            last.cells,
            h.ci,
            last.widest.width,
            describe(&last.widest.at, by),
            2 * last.n,
            next_cells,
            h.max_cells,
            last.predicted_n
        ),
    }
}

/// The printed convergence history.
pub fn history_report(h: &History, by: &[String]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "convergence to intervals narrower than {} ({}):",
        h.ci,
        h.targets.join(", ")
    );
    let _ = writeln!(
        s,
        "  {:>8}  {:>11}  {:>7}  {:>11}  {:<9}  widest at",
        "N", "cells", "widest", "predicted N", "source"
    );
    for st in &h.convergence.history {
        let _ = writeln!(
            s,
            "  {:>8}  {:>11}  {:>7.4}  {:>11}  {:<9}  {}",
            st.n,
            st.cells,
            st.widest.width,
            st.predicted_n,
            if st.extended { "rounds" } else { "sweep" },
            describe(&st.widest.at, by)
        );
    }
    let _ = writeln!(s, "{}", outcome(h));
    s
}
