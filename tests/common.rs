//! Helpers shared by the integration tests.

use evsweep::climate::Season;
use evsweep::cycles::Driver;
use evsweep::sim::config::{ResolvedTrip, TerrainKind, TripConfig};
use evsweep::sim::Variant;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The crate root (tests run there, but be explicit).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A trip config for one of the 2021 model's combinations.
pub fn config(
    vehicle: &str,
    driver: Driver,
    season: Season,
    terrain: TerrainKind,
    variant: Variant,
) -> TripConfig {
    TripConfig {
        vehicle: vehicle.into(),
        driver,
        season,
        terrain,
        variant,
        ..TripConfig::default()
    }
}

/// Resolves a config from the crate root.
pub fn resolve(c: &TripConfig) -> ResolvedTrip {
    c.resolve(&root(), None).expect("config resolves")
}

/// Runs the binary with `args` in `dir`.
pub fn evsweep(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_evsweep"))
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("binary runs")
}

/// Every combination of the 2021 study.
pub fn combinations() -> Vec<(&'static str, Driver, Season, TerrainKind)> {
    let mut v = Vec::new();
    for veh in ["small_car", "small_truck"] {
        for d in [Driver::Passive, Driver::Standard, Driver::Aggressive] {
            for s in [Season::Summer, Season::Transition, Season::Winter] {
                for t in [TerrainKind::Flat, TerrainKind::Hilly] {
                    v.push((veh, d, s, t));
                }
            }
        }
    }
    v
}

/// The JSON a successful command printed (panics with its stderr otherwise).
pub fn json(out: &std::process::Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON summary")
}
