//! Component sets (MODEL.md §14.2): `paper2021` keeps §4–§8 as printed,
//! `modern2022` sets the components of a current battery-electric car from
//! literature and public test data. Here: the set's names and figures, the
//! regeneration rule and the
//! rotating-mass rule of §14.1. Every figure is a **Decision** of MODEL.md
//! §14 (the ranges are there); none is taken from, or moved toward,
//! measured consumption.

use super::{ParamError, G_MPS2};
use serde::{Deserialize, Serialize};

/// A named set of component defaults.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ComponentSet {
    /// The 2021 model's components (§4–§8), applied whole (default).
    #[default]
    Paper2021,
    /// Modern BEV components of MODEL.md §14.2.
    Modern2022,
    /// `modern2022` with the low-load losses of MODEL.md §16.2 from
    /// published measurements (see [`super::modern2022b`]).
    Modern2022b,
}

impl ComponentSet {
    /// Name as in vehicle files and specs.
    pub fn name(self) -> &'static str {
        match self {
            ComponentSet::Paper2021 => "paper2021",
            ComponentSet::Modern2022 => "modern2022",
            ComponentSet::Modern2022b => "modern2022b",
        }
    }

    /// Whether the set takes the §14.2 modern values (`modern2022` and the
    /// sets built on it).
    pub fn is_modern(self) -> bool {
        self != ComponentSet::Paper2021
    }
}

/// `modern2022` driveline (single-speed reducer and differential), whole.
pub const MODERN_DRIVELINE_EFFICIENCY: f64 = 0.97;
/// `modern2022` mesh efficiency, when the spin losses are in the road load.
pub const MODERN_MESH_EFFICIENCY: f64 = 0.985;
/// `modern2022` inverter efficiency, both ways.
pub const MODERN_INVERTER_EFFICIENCY: f64 = 0.97;
/// `modern2022` battery discharge and charge efficiency (round trip 0.970).
pub const MODERN_BATTERY_EFFICIENCY: f64 = 0.985;
/// `modern2022` Level 2 charger, wall → battery terminals.
pub const MODERN_CHARGER_EFFICIENCY: f64 = 0.90;
/// `paper2021` charger, wall → battery terminals (MODEL.md §13.5, **Decision**).
pub const PAPER_CHARGER_EFFICIENCY: f64 = 0.95;
/// `modern2022` auxiliary base load with climate control off, kW.
pub const MODERN_BASE_LOAD_KW: f64 = 0.25;

/// The `modern2022` regeneration rule (MODEL.md §14.2, **Decision**): the
/// generator takes the braking force in full at and above `full_kmh`,
/// linearly less down to none at and below `zero_kmh`, and never more than
/// `max_decel_g·m·g`; the rest goes to the friction brakes. (The §5
/// generator envelope and the §7 charge limit apply on top, in the loop.)
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegenRule {
    /// Full regeneration at and above this speed, km/h (10).
    pub full_kmh: f64,
    /// No regeneration at and below this speed, km/h (3).
    pub zero_kmh: f64,
    /// Largest regenerative braking force, in units of m·g (0.25).
    pub max_decel_g: f64,
}

impl RegenRule {
    /// The `modern2022` rule.
    pub const MODERN2022: RegenRule = RegenRule {
        full_kmh: 10.0,
        zero_kmh: 3.0,
        max_decel_g: 0.25,
    };

    /// Checks the rule; `prefix` names the section.
    pub fn check(&self, prefix: &str) -> Result<(), ParamError> {
        if !(self.zero_kmh.is_finite() && self.zero_kmh >= 0.0) {
            return Err(ParamError::new(
                format!("{prefix}.zero_kmh"),
                self.zero_kmh,
                ">= 0 km/h",
            ));
        }
        if !(self.full_kmh.is_finite() && self.full_kmh > self.zero_kmh) {
            return Err(ParamError::new(
                format!("{prefix}.full_kmh"),
                self.full_kmh,
                format!("> zero_kmh = {}", self.zero_kmh),
            ));
        }
        if !(self.max_decel_g > 0.0 && self.max_decel_g <= 2.0) {
            return Err(ParamError::new(
                format!("{prefix}.max_decel_g"),
                self.max_decel_g,
                "0 < x <= 2",
            ));
        }
        Ok(())
    }

    /// Share of the braking force the generator may take at `speed_mps`.
    #[inline]
    pub fn fraction(&self, speed_mps: f64) -> f64 {
        ((speed_mps * 3.6 - self.zero_kmh) / (self.full_kmh - self.zero_kmh)).clamp(0.0, 1.0)
    }

    /// The regenerative share of a braking wheel force `f_brake_n` (< 0) at
    /// `speed_mps` for mass `mass_kg`, N (≤ 0).
    #[inline]
    pub fn regen_force_n(&self, f_brake_n: f64, speed_mps: f64, mass_kg: f64) -> f64 {
        (f_brake_n * self.fraction(speed_mps)).max(-self.max_decel_g * mass_kg * G_MPS2)
    }
}

/// The regenerative part of a braking wheel force, N: the whole force
/// (`paper2021`, `rule` none: the generator's limits decide) or the
/// [`RegenRule`]'s share. The step loop's one regeneration function.
#[inline(always)]
pub fn regen_force_n(
    rule: Option<&RegenRule>,
    f_brake_n: f64,
    speed_mps: f64,
    mass_kg: f64,
) -> f64 {
    match rule {
        None => f_brake_n,
        Some(r) => r.regen_force_n(f_brake_n, speed_mps, mass_kg),
    }
}

/// Rotating-mass factor of MODEL.md §14.1 (**Decision**, `modern2022`):
/// `1 + 0.0075·(axles turning) + 0.013·(motors turning)`.
pub fn rotating_mass_factor(axles_turning: u32, motors_turning: u32) -> f64 {
    1.0 + 0.0075 * f64::from(axles_turning) + 0.013 * f64::from(motors_turning)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn regeneration_rule() {
        let r = RegenRule::MODERN2022;
        r.check("regeneration").unwrap();
        // 50 % at 6.5 km/h (MODEL.md §14.5); full at 10, none at 3.
        assert_relative_eq!(r.fraction(6.5 / 3.6), 0.5, epsilon = 1e-12);
        assert_eq!(r.fraction(10.0 / 3.6), 1.0);
        assert_eq!(r.fraction(2.0 / 3.6), 0.0);
        // Capped at 0.25·m·g: 1000 kg → −2452.5 N.
        assert_relative_eq!(
            r.regen_force_n(-5000.0, 20.0, 1000.0),
            -2452.5,
            epsilon = 1e-9
        );
        assert_eq!(r.regen_force_n(-1000.0, 20.0, 1000.0), -1000.0);
        assert_eq!(regen_force_n(None, -5000.0, 1.0, 1000.0), -5000.0);
        let bad = RegenRule { full_kmh: 2.0, ..r }
            .check("regeneration")
            .unwrap_err();
        assert_eq!(bad.field, "regeneration.full_kmh");
    }

    #[test]
    fn rotating_mass_factors() {
        // MODEL.md §14.5: 2WD on a 2WD dyno, AWD (and the road AWD), 2WD road.
        assert_relative_eq!(rotating_mass_factor(1, 1), 1.0205, epsilon = 1e-12);
        assert_relative_eq!(rotating_mass_factor(2, 2), 1.041, epsilon = 1e-12);
        assert_relative_eq!(rotating_mass_factor(2, 1), 1.028, epsilon = 1e-12);
    }
}
