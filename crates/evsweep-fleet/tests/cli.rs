//! The evsweep-fleet binary on its own (the projection end to end is
//! tested through `evsweep fleet` in the workspace root's tests/fleet_cli.rs,
//! which needs this binary built: `cargo test --workspace` does both).

use std::process::Command;

fn fleet(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_evsweep-fleet"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("binary runs")
}

#[test]
fn usage_and_version_are_those_of_evsweep_fleet() {
    let help = fleet(&["--help"]);
    assert!(help.status.success());
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(
        text.contains("Usage: evsweep fleet [OPTIONS] --from <FROM> <FLEET>"),
        "{text}"
    );
    assert!(text.contains("evsweep fleet fleets/germany-2030.toml --from output/fleet-germany"));
    let version = fleet(&["--version"]);
    let v = String::from_utf8_lossy(&version.stdout);
    assert!(
        v.starts_with(&format!("evsweep-fleet {}", env!("CARGO_PKG_VERSION"))),
        "{v}"
    );
}

#[test]
fn a_missing_fleet_file_or_argument_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nothing.toml");
    let out = fleet(&[
        missing.to_str().unwrap(),
        "--from",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("cannot read fleet file {}", missing.display())),
        "{err}"
    );
    // No --from: clap's usage error, also 2.
    assert_eq!(fleet(&[missing.to_str().unwrap()]).status.code(), Some(2));
}
