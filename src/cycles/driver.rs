//! Driver types of the 2021 model and their generic trips (MODEL.md §10). Pure.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::{builtin_known, Cycle, CycleError};

/// A driver attitude of the 2021 model; each stands for a generic trip of
/// 1.5–2 h. Serialized in lowercase (`passive`, `standard`, `aggressive`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Driver {
    /// Calm driving: 6 × NEDC (7080 s).
    Passive,
    /// Typical driving: 3 × WLTC class 3b (5400 s).
    Standard,
    /// Brisk driving: 2 × (Artemis urban + rural + motorway 150) (6286 s).
    Aggressive,
}

impl Driver {
    /// All driver types, in the order passive, standard, aggressive.
    pub const ALL: [Driver; 3] = [Driver::Passive, Driver::Standard, Driver::Aggressive];

    /// The lowercase name, as in specs and output.
    pub fn name(&self) -> &'static str {
        match self {
            Driver::Passive => "passive",
            Driver::Standard => "standard",
            Driver::Aggressive => "aggressive",
        }
    }

    /// The trip this driver drives, composed from the built-in cycles with
    /// shared standstill samples (see [`Cycle::concat`]).
    pub fn cycle(&self) -> Cycle {
        match self {
            Driver::Passive => builtin_known("nedc").repeat(6),
            Driver::Standard => builtin_known("wltc_class3b").repeat(3),
            Driver::Aggressive => {
                let parts = [
                    builtin_known("artemis_urban"),
                    builtin_known("artemis_rural"),
                    builtin_known("artemis_motorway150"),
                ];
                Cycle::concat("artemis_urban+artemis_rural+artemis_motorway150", &parts).repeat(2)
            }
        }
    }

    /// A readable description of [`Driver::cycle`].
    pub fn cycle_description(&self) -> &'static str {
        match self {
            Driver::Passive => "6 × NEDC",
            Driver::Standard => "3 × WLTC class 3b",
            Driver::Aggressive => "2 × (Artemis urban + Artemis rural + Artemis motorway 150)",
        }
    }
}

impl fmt::Display for Driver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Driver {
    type Err = CycleError;

    /// Case-insensitive; the error lists the allowed names.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.trim().to_ascii_lowercase();
        Driver::ALL
            .into_iter()
            .find(|d| d.name() == lower)
            .ok_or_else(|| CycleError::UnknownDriver {
                name: s.to_string(),
                allowed: Driver::ALL.map(|d| d.name()).join(", "),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn drivers_compose_their_cycles() {
        let km = |n: &str| Cycle::builtin(n).unwrap().distance_m() / 1000.0;
        let artemis = km("artemis_urban") + km("artemis_rural") + km("artemis_motorway150");
        let cases = [
            (Driver::Passive, 7080.0, 6.0 * km("nedc"), 66.0792, 120.0),
            (Driver::Standard, 5400.0, 3.0 * km("wltc"), 69.7989, 131.3),
            (Driver::Aggressive, 6286.0, 2.0 * artemis, 103.3746, 150.4),
        ];
        for (driver, dur, dist_km, table_km, vmax_kmh) in cases {
            let s = driver.cycle().stats();
            assert_eq!(s.duration_s, dur, "{driver}");
            assert_abs_diff_eq!(s.distance_km, dist_km, epsilon = 1e-9);
            // n × the README figures (6 × 11.0132, 3 × 23.2663,
            // 2 × (4.8698 + 17.2725 + 29.5450)), within 0.01 %.
            assert!(
                ((s.distance_km - table_km) / table_km).abs() < 1e-4,
                "{driver}"
            );
            assert_abs_diff_eq!(s.max_speed_kmh, vmax_kmh, epsilon = 1e-9);
        }
        assert_eq!(Driver::Passive.cycle().name, "6*nedc");
        assert_eq!(Driver::Standard.cycle().name, "3*wltc_class3b");
        assert_eq!(
            Driver::Aggressive.cycle().name,
            "2*(artemis_urban+artemis_rural+artemis_motorway150)"
        );
        // The spec syntax gives the same trace.
        let spec =
            crate::cycles::CycleSpec::parse("2*(artemis_urban+artemis_rural+artemis_motorway150)")
                .unwrap()
                .load(std::path::Path::new("."))
                .unwrap();
        assert_eq!(spec, Driver::Aggressive.cycle());
    }

    #[test]
    fn parse_display_serde() {
        for d in Driver::ALL {
            assert_eq!(d.to_string().parse::<Driver>().unwrap(), d);
            let json = serde_json::to_string(&d).unwrap();
            assert_eq!(json, format!("\"{d}\""));
            assert_eq!(serde_json::from_str::<Driver>(&json).unwrap(), d);
        }
        assert_eq!(
            " Aggressive ".parse::<Driver>().unwrap(),
            Driver::Aggressive
        );
        let err = "sporty".parse::<Driver>().unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown driver 'sporty' (allowed: passive, standard, aggressive)"
        );
        assert_eq!(Driver::Standard.cycle_description(), "3 × WLTC class 3b");
    }
}
