//! Extension rounds: the rows a doubling of N adds to a sampled sweep, run
//! through the sweep engine as a sweep of their own. Does IO.
//!
//! The round that takes a sweep `name` from N/2 to N base samples is the
//! sweep's own spec (the text its manifest holds) with `[sample] n = N`,
//! `from_n = N/2` and the name `name-nN`; it goes to
//! `<sweep>/extension/name-nN/`, and its spec is also written beside it
//! (`<sweep>/extension/name-nN.toml`) so that it can be run by hand,
//! in shards or with `--resume`, like any sweep. Its cells are the design
//! rows N/2·(k+2) … N·(k+2) − 1 and nothing else; each cell's id is the one
//! the whole design at N gives it (an id hashes the seed and the resolved
//! parameters, design row included), so a sweep run at N from the start
//! has the same cells under the same ids.

use super::SensitivityError;
use crate::output::{is_manifest_file, spec_hash, Manifest, ShardState};
use crate::run::{self, ProgressFn, RunOptions, StopFlag};
use crate::sweep::sample::{parse_spec_text, SampleSpec};
use crate::sweep::{load_spec, Plan};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Folder of a sweep's extension rounds.
pub const EXTENSION_DIR: &str = "extension";

/// Largest N a study may reach (a bound on the doublings).
const MAX_N: u64 = 1 << 40;

/// Name of the round that reaches `n`.
pub fn round_name(base: &str, n: u64) -> String {
    format!("{base}-n{n}")
}

/// Output folder of the round that reaches `n`.
pub fn round_root(sweep: &Path, base: &str, n: u64) -> PathBuf {
    sweep.join(EXTENSION_DIR).join(round_name(base, n))
}

/// Whether a design of this method keeps its first rows when N doubles
/// (Sobol' and random; not LHS, whose strata depend on N, nor Morris).
pub fn extends(sample: &SampleSpec) -> bool {
    use crate::gsa::Method;
    matches!(sample.design.method, Method::Sobol | Method::Random) && sample.design.indices
}

#[derive(Deserialize)]
struct Locate {
    name: Spanned<String>,
    sample: LocateSample,
}

#[derive(Deserialize)]
struct LocateSample {
    n: Spanned<toml::Value>,
}

/// The spec of the round that extends `base_text`'s design to `n` base
/// samples (from `n / 2`): the same text with `n`, `from_n` and the name
/// replaced where the parser found them.
pub fn round_spec_text(base_text: &str, base_name: &str, n: u64) -> Result<String, String> {
    let at: Locate = toml::from_str(base_text).map_err(|e| e.to_string())?;
    let (n_span, name_span) = (at.sample.n.span(), at.name.span());
    let name = round_name(base_name, n);
    let quoted = toml::Value::String(name.clone()).to_string();
    // `[sample]` as a table takes the new key on a line of its own; an
    // inline `sample = { … }` after a comma. The result is checked below.
    for sep in ["\n", ", "] {
        let mut edits = [
            (n_span.clone(), format!("{n}{sep}from_n = {}", n / 2)),
            (name_span.clone(), quoted.clone()),
        ];
        edits.sort_by_key(|(span, _)| std::cmp::Reverse(span.start));
        let mut text = base_text.to_string();
        for (span, with) in &edits {
            text.replace_range(span.clone(), with);
        }
        let ok = parse_spec_text(&text, &name).ok().is_some_and(|s| {
            s.name == name
                && s.sample
                    .as_ref()
                    .is_some_and(|x| x.design.n == n && x.from_n == n / 2)
        });
        if ok {
            return Ok(text);
        }
    }
    Err(format!(
        "cannot write the spec of the round to N = {n}: the `[sample] n` of the recorded spec could not be replaced"
    ))
}

/// Where a round stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoundState {
    /// No manifest of this round.
    Missing,
    /// Its manifest (one shard, `manifest.json`) is of this round's spec
    /// and not complete: `--resume` finishes it.
    Partial,
    /// Every shard of it is complete and covers every cell.
    Complete,
    /// A manifest of another spec (a round of the sweep before its spec
    /// changed): not read; running the round refuses to replace it.
    Stale,
}

/// Reads the round's manifests (every shard's) in `root`, which must be
/// of the spec `text`.
pub fn round_state(root: &Path, text: &str) -> Result<RoundState, SensitivityError> {
    let Ok(entries) = std::fs::read_dir(root) else {
        return Ok(RoundState::Missing);
    };
    let hash = spec_hash(text);
    let mut files: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| is_manifest_file(n))
        .collect();
    files.sort();
    if files.is_empty() {
        return Ok(RoundState::Missing);
    }
    let (mut done, mut all_complete, mut cells) = (0u64, true, 0u64);
    for f in &files {
        let Some(m) = Manifest::read_file(root, f)? else {
            continue;
        };
        if m.spec_hash != hash {
            return Ok(RoundState::Stale);
        }
        cells = m.cell_count;
        for s in m.shards.values() {
            done += s.cells_done;
            all_complete &= s.status == ShardState::Complete;
        }
    }
    Ok(if all_complete && done == cells && cells > 0 {
        RoundState::Complete
    } else {
        RoundState::Partial
    })
}

/// The N of every complete round, in order (2N₀, 4N₀, …), stopping at the
/// first that is not complete.
pub fn complete_rounds(
    sweep: &Path,
    name: &str,
    text: &str,
    sample: &SampleSpec,
) -> Result<Vec<u64>, SensitivityError> {
    let mut out = Vec::new();
    if !extends(sample) || !sweep.join(EXTENSION_DIR).is_dir() {
        return Ok(out);
    }
    let mut n = sample.design.n * 2;
    while n <= MAX_N {
        let Ok(t) = round_spec_text(text, name, n) else {
            break;
        };
        if round_state(&round_root(sweep, name, n), &t)? != RoundState::Complete {
            break;
        }
        out.push(n);
        n *= 2;
    }
    Ok(out)
}

/// How the loop runs a round.
#[derive(Debug, Clone, Copy, Default)]
pub struct RoundOptions<'a> {
    /// Worker threads (`None`: all cores).
    pub threads: Option<usize>,
    /// Stop between chunks when this is set.
    pub stop: Option<&'a StopFlag>,
    /// Called after every chunk of a round with its cells done and in all.
    pub progress: Option<ProgressFn<'a>>,
}

/// What a round did.
#[derive(Debug, Clone)]
pub struct RoundReport {
    /// The round's folder.
    pub root: PathBuf,
    /// Its cells.
    pub cells: u64,
    /// Cells simulated now (fewer when it resumed).
    pub simulated: u64,
    /// Seconds it took.
    pub seconds: f64,
}

/// Runs (or resumes) the round of sweep `name` (spec `text`) that reaches
/// `n`, through the sweep engine.
pub fn run_round(
    sweep: &Path,
    name: &str,
    text: &str,
    n: u64,
    opts: RoundOptions<'_>,
) -> Result<RoundReport, SensitivityError> {
    let started = std::time::Instant::now();
    let round = round_spec_text(text, name, n).map_err(|message| SensitivityError::Input {
        sweep: sweep.to_path_buf(),
        message,
    })?;
    let rname = round_name(name, n);
    let root = round_root(sweep, name, n);
    let dir = sweep.join(EXTENSION_DIR);
    let spec_file = dir.join(format!("{rname}.toml"));
    crate::output::write_atomic(&dir, &format!("{rname}.toml"), round.as_bytes())?;
    // Relative paths in a spec are the working directory's (as `evsweep run`).
    let plan: Plan = load_spec(
        &round,
        &spec_file.display().to_string(),
        Path::new("."),
        u64::MAX,
    )
    .map_err(|e| SensitivityError::Round {
        sweep: sweep.to_path_buf(),
        message: format!("the round to N = {n}: {e}"),
    })?;
    let state = round_state(&root, &round)?;
    if state == RoundState::Stale {
        return Err(SensitivityError::Input {
            sweep: sweep.to_path_buf(),
            message: format!(
                "{} holds a round of another spec (the sweep's spec changed since): remove it to run the round to N = {n} again",
                root.display()
            ),
        });
    }
    let ropts = RunOptions {
        out: dir.clone(),
        threads: opts.threads,
        shard: (0, 1),
        resume: state == RoundState::Partial,
        force: false,
        chunk_cells: None,
        stop: opts.stop,
    };
    let progress = |p: run::Progress| {
        if let Some(f) = opts.progress {
            (f.0)(p.done, p.total);
        }
    };
    let report = run::run(&plan, &ropts, &progress).map_err(|e| SensitivityError::Round {
        sweep: sweep.to_path_buf(),
        message: format!("the round to N = {n} ({}): {e}", root.display()),
    })?;
    if report.failed > 0 {
        return Err(SensitivityError::Incomplete {
            sweep: sweep.to_path_buf(),
            message: format!(
                "the round to N = {n}: {} of {} cells failed (their errors are in {}/summary)",
                report.failed,
                report.cells,
                root.display()
            ),
        });
    }
    Ok(RoundReport {
        root,
        cells: report.cells,
        simulated: report.simulated,
        seconds: started.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: &str = "name = \"s\"\nseed = 3\n[sample]\nmethod = \"sobol\"\nn = 4 # base\nindices = true\n[sample.parameters]\nhead_wind_mps = { uniform = [-2.0, 2.0] }\n";

    #[test]
    fn a_round_spec_changes_n_from_n_and_the_name_only() {
        let t = round_spec_text(SPEC, "s", 8).unwrap();
        assert_eq!(
            t,
            SPEC.replace("n = 4 # base", "n = 8\nfrom_n = 4 # base")
                .replace("\"s\"", "\"s-n8\"")
        );
        let s = parse_spec_text(&t, "t").unwrap();
        assert_eq!((s.seed, s.sample.unwrap().from_n), (3, 4));
        // An inline sample table takes the key after a comma.
        let inline = "name = \"s\"\nsample = { n = 4, indices = true, parameters = { head_wind_mps = { uniform = [0, 1] } } }\n";
        let t = round_spec_text(inline, "s", 8).unwrap();
        assert!(t.contains("n = 8, from_n = 4, indices"), "{t}");
    }

    /// The round's grid is the design's tail: the rows of base samples
    /// N/2 … N − 1, each with the sample_row the whole design gives it,
    /// and the same cell ids as the design at N run whole.
    #[test]
    fn a_round_holds_the_new_rows_under_the_whole_designs_ids() {
        let whole = SPEC.replace("n = 4", "n = 8");
        let load = |t: &str| load_spec(t, "t", Path::new("."), u64::MAX).unwrap();
        let (full, round) = (load(&whole), load(&round_spec_text(SPEC, "s", 8).unwrap()));
        // k = 1: three rows per base sample; the round holds rows 12 … 23.
        assert_eq!((full.grid.len(), round.grid.len()), (24, 12));
        for i in 0..12 {
            let (a, b) = (full.grid.cell(12 + i), round.grid.cell(i));
            assert_eq!(a.id, b.id, "row {}", 12 + i);
            assert_eq!(a.axes, b.axes);
        }
    }
}
