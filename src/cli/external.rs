//! `evsweep fleet …` runs the separate `evsweep-fleet` binary, the way git
//! and cargo run their external subcommands: the fleet projection is the
//! only part that reads Parquet back with Polars, and keeping it in its own
//! crate (`crates/evsweep-fleet`) keeps Polars out of the core build.
//!
//! The binary is looked for next to the running `evsweep` first (both land
//! in the same `target/<profile>/` folder, and `cargo install` puts both in
//! the same `bin/`), then on `PATH`.

use super::CliError;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The fleet projection's binary name (without the platform's `.exe`).
pub const FLEET_BINARY: &str = "evsweep-fleet";

/// How to build or install the fleet binary: the message of a missing one.
pub fn fleet_build_hint(searched: &str) -> String {
    format!(
        "`evsweep fleet` runs the separate {FLEET_BINARY} binary (the fleet projection, \
         which brings in Polars), and there is none {searched}.\n\
         Build it next to evsweep with\n    \
         cargo build --release -p {FLEET_BINARY}     (then `cargo run --release -- fleet …` finds it)\n\
         or install it with\n    \
         cargo install --path crates/{FLEET_BINARY}"
    )
}

/// Where an external binary `name` is: next to `exe`, else in a `PATH`
/// directory. `None` when neither has it.
pub fn find_binary(name: &str, exe: Option<&Path>, path: Option<&OsString>) -> Option<PathBuf> {
    let file = format!("{name}{}", std::env::consts::EXE_SUFFIX);
    let beside = exe.and_then(Path::parent).map(|d| d.join(&file));
    let on_path = path
        .into_iter()
        .flat_map(std::env::split_paths)
        .map(|d| d.join(&file));
    beside.into_iter().chain(on_path).find(|p| p.is_file())
}

/// Runs `evsweep-fleet ARGS…` in place of this process (on Unix, `exec`:
/// its output, signals and exit code are the command's own). A missing
/// binary is bad input, exit code 2, with the command that builds it.
pub fn run_fleet(args: Vec<OsString>) -> Result<(), CliError> {
    let exe = std::env::current_exe().ok();
    let path = std::env::var_os("PATH");
    let Some(bin) = find_binary(FLEET_BINARY, exe.as_deref(), path.as_ref()) else {
        let beside = exe
            .as_deref()
            .and_then(Path::parent)
            .map_or_else(String::new, |d| format!("in {} nor ", d.display()));
        return Err(CliError::input(fleet_build_hint(&format!(
            "{beside}on PATH"
        ))));
    };
    let mut cmd = Command::new(&bin);
    cmd.args(args);
    let failed =
        |e: std::io::Error| CliError::runtime(format!("cannot run {}: {e}", bin.display()));
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        // `exec` returns only when it failed.
        Err(failed(cmd.exec()))
    }
    #[cfg(not(unix))]
    {
        let status = cmd.status().map_err(failed)?;
        match status.code() {
            Some(0) => Ok(()),
            code => std::process::exit(code.unwrap_or(1)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_binary_beside_the_executable_wins_over_path() {
        let beside = tempfile::tempdir().unwrap();
        let on_path = tempfile::tempdir().unwrap();
        let file = format!("tool{}", std::env::consts::EXE_SUFFIX);
        std::fs::write(on_path.path().join(&file), "").unwrap();
        let exe = beside.path().join("evsweep");
        let path = std::env::join_paths([on_path.path()]).unwrap();
        // Only on PATH: found there.
        assert_eq!(
            find_binary("tool", Some(&exe), Some(&path)),
            Some(on_path.path().join(&file))
        );
        // Beside the executable too: that one.
        std::fs::write(beside.path().join(&file), "").unwrap();
        assert_eq!(
            find_binary("tool", Some(&exe), Some(&path)),
            Some(beside.path().join(&file))
        );
        // Neither: none, and a directory of that name does not count.
        assert_eq!(find_binary("other", Some(&exe), Some(&path)), None);
        std::fs::create_dir(beside.path().join("dir")).unwrap();
        assert_eq!(find_binary("dir", Some(&exe), None), None);
    }

    #[test]
    fn the_hint_names_both_ways_to_get_the_binary() {
        let h = fleet_build_hint("on PATH");
        assert!(h.contains("cargo build --release -p evsweep-fleet"), "{h}");
        assert!(
            h.contains("cargo install --path crates/evsweep-fleet"),
            "{h}"
        );
        assert!(h.contains("none on PATH"), "{h}");
    }
}
