//! The command line's conventions: `evsweep fleet` runs the separate fleet
//! binary (and says how to build it when it is missing), the completion
//! scripts and man pages generated from the clap definitions parse,
//! `--version` names the commit, `--help` shows examples, and the output
//! for people leads with what they ask first.

use crate::common::{evsweep, root};
use crate::sweep_cli::run_ok;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The fleet binary beside the evsweep under test, where `cargo test
/// --workspace` (the test command) builds it.
fn fleet_binary() -> PathBuf {
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_evsweep"));
    let fleet = exe.with_file_name(format!("evsweep-fleet{}", std::env::consts::EXE_SUFFIX));
    assert!(
        fleet.is_file(),
        "{} is missing: run the tests with `cargo test --workspace` (it builds the fleet binary too)",
        fleet.display()
    );
    fleet
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `program args` and returns its output, or `None` when the program
/// is not installed.
fn tool(program: &str, args: &[&str], dir: &Path) -> Option<Output> {
    Command::new(program)
        .args(args)
        .current_dir(dir)
        .output()
        .ok()
}

#[test]
fn fleet_without_the_fleet_binary_exits_2_and_says_how_to_build_it() {
    // A copy of evsweep alone in a folder, with only that folder on PATH:
    // no evsweep-fleet beside it nor on PATH.
    let dir = tempfile::tempdir().unwrap();
    let lone = dir
        .path()
        .join(format!("evsweep{}", std::env::consts::EXE_SUFFIX));
    std::fs::copy(env!("CARGO_BIN_EXE_evsweep"), &lone).unwrap();
    for args in [
        &[
            "fleet",
            "fleets/germany-2030.toml",
            "--from",
            "output/fleet-germany",
        ][..],
        &["fleet", "--help"][..],
    ] {
        let out = Command::new(&lone)
            .args(args)
            .current_dir(root())
            .env("PATH", dir.path())
            .output()
            .unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("evsweep-fleet"), "{err}");
        assert!(
            err.contains("cargo build --release -p evsweep-fleet"),
            "{err}"
        );
        assert!(
            err.contains("cargo install --path crates/evsweep-fleet"),
            "{err}"
        );
        assert!(
            err.contains(&dir.path().display().to_string()),
            "names where it looked: {err}"
        );
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn fleet_runs_the_fleet_binary_beside_evsweep_with_its_arguments() {
    let fleet = fleet_binary();
    let dir = root();
    // The same binary answers: its own version and usage line.
    let direct = Command::new(&fleet).arg("--version").output().unwrap();
    let via = evsweep(&dir, &["fleet", "--version"]);
    assert!(via.status.success(), "{}", stderr(&via));
    assert_eq!(stdout(&via), stdout(&direct));
    let help = evsweep(&dir, &["fleet", "--help"]);
    assert!(help.status.success(), "{}", stderr(&help));
    assert!(stdout(&help).contains("Usage: evsweep fleet [OPTIONS] --from <FROM> <FLEET>"));
    // Its exit code and message come through: a missing fleet file is bad
    // input (2) and names the file.
    let out = evsweep(&dir, &["fleet", "no-such-fleet.toml", "--from", "output"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("no-such-fleet.toml"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn bash_completion_sources_registers_and_completes_subcommands() {
    let dir = tempfile::tempdir().unwrap();
    let out = evsweep(dir.path(), &["completions", "bash"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let script = dir.path().join("evsweep.bash");
    std::fs::write(&script, &out.stdout).unwrap();
    // Source it, show the registration, then ask for the completions of
    // `evsweep ` and of `evsweep run --`.
    let probe = format!(
        "source '{}' && complete -p evsweep && \
         COMP_WORDS=(evsweep ''); COMP_CWORD=1; _evsweep evsweep '' evsweep; echo \"subcommands: ${{COMPREPLY[*]}}\"; \
         COMP_WORDS=(evsweep run --); COMP_CWORD=2; _evsweep evsweep -- run; echo \"run: ${{COMPREPLY[*]}}\"",
        script.display()
    );
    let Some(bash) = tool("bash", &["-c", &probe], dir.path()) else {
        panic!("bash is needed for this test");
    };
    let text = stdout(&bash);
    assert!(bash.status.success(), "{text}{}", stderr(&bash));
    assert!(
        text.contains("-F _evsweep") && text.contains(" evsweep\n"),
        "{text}"
    );
    let subs = text
        .lines()
        .find(|l| l.starts_with("subcommands:"))
        .unwrap();
    for sub in ["run", "trip", "expand", "fleet", "completions", "man"] {
        assert!(
            subs.split_whitespace().any(|w| w == sub),
            "{sub} not in {subs}"
        );
    }
    let run = text.lines().find(|l| l.starts_with("run:")).unwrap();
    for flag in ["--out", "--resume", "--shard"] {
        assert!(
            run.split_whitespace().any(|w| w == flag),
            "{flag} not in {run}"
        );
    }
}

#[test]
fn zsh_fish_and_powershell_completions_name_every_subcommand() {
    let dir = root();
    for (shell, marker) in [
        ("zsh", "#compdef evsweep"),
        ("fish", "complete -c evsweep"),
        ("powershell", "Register-ArgumentCompleter"),
    ] {
        let out = evsweep(&dir, &["completions", shell]);
        assert!(out.status.success(), "{shell}: {}", stderr(&out));
        let text = stdout(&out);
        assert!(text.contains(marker), "{shell}: no {marker}");
        for word in [
            "run",
            "trip",
            "fleet",
            "totals",
            "vehicle",
            "resume",
            "max-cells",
        ] {
            assert!(text.contains(word), "{shell}: no {word}");
        }
    }
    let bad = evsweep(&dir, &["completions", "tcsh"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn man_pages_render_with_every_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    let mandir = dir.path().join("man1");
    run_ok(dir.path(), &["man", "--out", mandir.to_str().unwrap()]);
    let page = mandir.join("evsweep.1");
    let text = std::fs::read_to_string(&page).unwrap();
    // `evsweep man` prints the same page.
    let printed = evsweep(dir.path(), &["man"]);
    assert_eq!(stdout(&printed), text);
    for sub in [
        "run",
        "trip",
        "expand",
        "cycles",
        "fleet",
        "completions",
        "man",
    ] {
        assert!(
            mandir.join(format!("evsweep-{sub}.1")).is_file(),
            "evsweep-{sub}.1"
        );
    }
    // Formatted by man (or groff) when installed; the roff structure otherwise.
    let page_s = page.to_str().unwrap();
    let formatted = tool("man", &["-l", "-P", "cat", page_s], dir.path())
        .filter(|o| o.status.success())
        .or_else(|| {
            tool("groff", &["-man", "-Tutf8", page_s], dir.path()).filter(|o| o.status.success())
        });
    match formatted {
        Some(o) => {
            let t = stdout(&o);
            for head in [
                "NAME",
                "SYNOPSIS",
                "SUBCOMMANDS",
                "evsweep-run(1)",
                "Examples:",
            ] {
                assert!(t.contains(head), "formatted page lacks {head}: {t}");
            }
            assert!(!t.contains("\\f"), "an unformatted roff escape: {t}");
        }
        None => {
            assert!(text.contains("\n.TH evsweep 1 "), "{text:.200}");
            for head in [
                ".SH NAME",
                ".SH SYNOPSIS",
                ".SH SUBCOMMANDS",
                "evsweep\\-run(1)",
            ] {
                assert!(text.contains(head), "page lacks {head}");
            }
        }
    }
}

#[test]
fn version_names_the_commit_it_was_built_from() {
    let out = evsweep(&root(), &["--version"]);
    assert!(out.status.success());
    let v = stdout(&out);
    let want = format!("evsweep {}", env!("CARGO_PKG_VERSION"));
    assert!(v.starts_with(&want), "{v}");
    let head = tool(
        "git",
        &["log", "-1", "--format=%h %cs", "--abbrev=10"],
        &root(),
    )
    .filter(|o| o.status.success() && root().join(".git").exists());
    match head {
        Some(h) => assert_eq!(v.trim(), format!("{want} ({})", stdout(&h).trim())),
        None => assert_eq!(v.trim(), want),
    }
}

#[test]
fn help_shows_an_example_per_subcommand() {
    let out = evsweep(&root(), &["--help"]);
    let text = stdout(&out);
    assert!(out.status.success());
    assert!(text.contains("Examples:"), "{text}");
    for sub in [
        "run sweeps/paper-2021.toml",
        "trip --vehicle",
        "fleet fleets/",
        "completions bash",
    ] {
        assert!(text.contains(&format!("evsweep {sub}")), "{sub}: {text}");
    }
    let run = stdout(&evsweep(&root(), &["run", "--help"]));
    assert!(
        run.contains("Example: ") && run.contains("evsweep run sweeps/paper-2021.toml"),
        "{run}"
    );
}

#[test]
fn trip_prints_range_and_consumption_first() {
    let out = evsweep(
        &root(),
        &["trip", "--vehicle", "small_car", "--driver", "passive"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let rows: Vec<&str> = text.lines().skip(1).take(2).collect();
    assert!(rows[0].trim_start().starts_with("range "), "{text}");
    assert!(rows[0].contains(" km (usable "), "{text}");
    assert!(rows[1].trim_start().starts_with("consumption "), "{text}");
    assert!(rows[1].ends_with(" kWh/100 km"), "{text}");
    // An FCEV's are its hydrogen's: the tank's range and kg H2/100 km.
    let out = evsweep(
        &root(),
        &[
            "trip",
            "--vehicle",
            "small_car",
            "--drive",
            "fcev",
            "--driver",
            "passive",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let rows: Vec<&str> = text.lines().skip(1).take(2).collect();
    assert!(rows[0].trim_start().starts_with("range "), "{text}");
    assert!(rows[0].ends_with(" kg H2)"), "{text}");
    assert!(rows[1].trim_start().starts_with("consumption "), "{text}");
    assert!(rows[1].contains(" kg H2/100 km = "), "{text}");
}

#[test]
fn run_ends_by_pointing_at_the_output_and_the_next_step() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("tiny.toml");
    std::fs::write(
        &spec,
        "name = \"tiny\"\n[axes]\nvehicle = [\"small_car\"]\n[output]\ntimeseries = false\n",
    )
    .unwrap();
    let out = evsweep(
        &root(),
        &[
            "run",
            spec.to_str().unwrap(),
            "--out",
            dir.path().join("out").to_str().unwrap(),
        ],
    );
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    let sweep = dir.path().join("out").join("tiny");
    let glob = sweep.join("summary").join("**").join("*.parquet");
    assert!(
        err.contains(&format!("→ {} (1 cells", sweep.display())),
        "{err}"
    );
    assert!(
        err.contains(&format!(
            "duckdb -c \"SELECT * FROM read_parquet('{}'",
            glob.display()
        )),
        "{err}"
    );
    assert!(
        err.contains(&format!(
            "evsweep fleet FLEET.toml --from {}",
            sweep.display()
        )),
        "{err}"
    );
    // No notebook is named after this sweep; the paper's has one.
    assert!(!err.contains(".ipynb"), "{err}");
}
