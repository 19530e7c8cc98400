//! `evsweep charging`: the fleet's charging demand from simulated
//! vehicle-years (docs/MODEL.md §15).

use super::sweep::ShardArgs;
use super::{CliError, Session};
use crate::charging::{self, Options, Report};
use crate::output::Location;
use crate::run::ProgressFn;
use crate::sweep::parse_shard;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments of `evsweep charging`.
#[derive(Debug, Args)]
pub struct ChargingArgs {
    /// The charging spec (TOML), e.g. charging/germany-2030.toml.
    spec: PathBuf,
    /// Output root: a path, file:///path or s3://bucket/prefix (with the
    /// `s3` feature); the run goes to OUT/charging/<name>/.
    #[arg(long, default_value = "output", value_parser = super::sweep::parse_out)]
    out: Location,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Sampled vehicles per class (overrides the spec's vehicles_per_class).
    #[arg(long)]
    vehicles_per_class: Option<u64>,
    // --shard k/n (then --merge once every shard is complete), --resume, --force.
    #[command(flatten)]
    shards: ShardArgs,
    /// Simulate nothing: reduce the complete shards in the output folder to
    /// the demand tables and the summary.
    #[arg(long, conflicts_with_all = ["resume", "shard"])]
    merge: bool,
    /// No summary table, only the output path.
    #[arg(long, short)]
    quiet: bool,
}

/// Runs `evsweep charging`.
pub fn run(a: ChargingArgs, session: &Session<'_>) -> Result<(), CliError> {
    let shard = parse_shard(&a.shards.shard).map_err(CliError::input)?;
    if a.threads == Some(0) {
        return Err(CliError::input("--threads must be at least 1"));
    }
    // A bar on a terminal, nothing otherwise (the end line says what ran).
    let bar = (!a.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} vehicle-years  {per_sec}  ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    });
    let draw = |done, total| {
        if let Some(b) = &bar {
            b.set_length(total);
            b.set_position(done);
        }
        if let Some(p) = session.progress {
            (p.0)(done, total);
        }
    };
    let opts = Options {
        out: match a.out {
            Location::Local(p) => p,
            url => PathBuf::from(url.to_string()),
        },
        threads: a.threads,
        vehicles_per_class: a.vehicles_per_class,
        shard,
        resume: a.shards.resume,
        force: a.shards.force,
        merge: a.merge,
        stop: Some(session.stop),
        progress: (bar.is_some() || session.progress.is_some()).then_some(ProgressFn(&draw)),
    };
    let report = charging::run(&a.spec, &opts);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report = report.map_err(|e| CliError {
        code: e.exit_code(),
        message: super::chain(&e),
    })?;
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(s) = &report.shard {
        for r in &s.repaired {
            eprintln!(
                "evsweep: {}: {}; chunk {} was run again",
                r.path.display(),
                r.reason,
                r.chunk
            );
        }
    }
    if !a.quiet && !report.scenarios.is_empty() {
        print!("{}", table(&report));
    }
    match &report.shard {
        Some(s) if report.scenarios.is_empty() => println!(
            "shard {}/{}: {} vehicle-years ({} simulated now) in {:.1} s into {}/; once every shard is complete: evsweep charging SPEC --out … --merge",
            shard.0,
            shard.1,
            s.cells,
            s.simulated,
            report.seconds,
            report.root.display()
        ),
        _ => println!(
            "{} vehicle-years in {:.1} s into {}/ (vehicles, sessions, demand, demand_hourly, summary.json)",
            report.vehicle_years,
            report.seconds,
            report.root.display()
        ),
    }
    Ok(())
}

/// The summary as a table, one block per scenario.
fn table(r: &Report) -> String {
    let mut s = String::new();
    let ks: Vec<String> = r
        .k_class
        .iter()
        .map(|(c, k)| format!("{c} {k:.3}"))
        .collect();
    s.push_str(&format!("k_class: {}\n", ks.join(", ")));
    for (axes, classes) in &r.scenarios {
        let name: Vec<String> = axes.iter().map(|(k, v)| format!("{k}={v}")).collect();
        s.push_str(&format!(
            "\n== {}\n",
            if name.is_empty() {
                "scenario".into()
            } else {
                name.join(" ")
            }
        ));
        s.push_str("class          TWh/a   home  work  publ  depot fast   peak MW  at (UTC)              +signal MW  MWh/K<15°C  g(1)  g(10) g(100) g(1000)  peak SE MW  season TWh/a  ratio\n");
        for c in classes {
            let share = |i: usize| c.share_by_location.get(i).map_or(0.0, |x| x.1);
            let g = |i: usize| {
                c.coincidence
                    .get(i)
                    .and_then(|x| x.1)
                    .map_or("   -  ".to_string(), |v| format!("{v:6.3}"))
            };
            let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.1}"));
            s.push_str(&format!(
                "{:<12} {:7.3}  {:5.2} {:5.2} {:5.2} {:5.2} {:5.2} {:9.1}  {:<21} {:>10} {:>11} {} {} {} {}  {:>10}  {:>12} {:>6}\n",
                c.class,
                c.twh_per_year,
                share(0),
                share(1),
                share(2),
                share(3),
                share(4),
                c.peak_mw,
                c.peak_time_utc,
                opt(c.peak_over_signal_mw),
                opt(c.mwh_per_k_below_15c),
                g(0),
                g(1),
                g(2),
                g(3),
                if c.peak_se_mw.is_nan() { "-".into() } else { format!("{:.1}", c.peak_se_mw) },
                c.season_based_twh_per_year.map_or("-".into(), |x| format!("{x:.3}")),
                c.ratio_to_season_based.map_or("-".into(), |x| format!("{x:.3}")),
            ));
        }
    }
    s.push_str("\nNLL 2030 split for comparison (an outcome, never an input): home 0.41, workplace 0.27, public 0.32.\n");
    s.push_str("smart charging assumes perfect foresight of departures: an upper bound.\n");
    s.push_str(&format!("season TWh/a: evsweep fleet's season-based projection of the same fleet file (its cells simulated under variant {}); ratio = TWh/a / season TWh/a.\n", r.variant.name()));
    s
}
