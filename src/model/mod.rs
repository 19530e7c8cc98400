//! The vehicle physics of MODEL.md, pure: no IO, no threads, no Arrow.
//!
//! Sign conventions, once for the whole model:
//! - wheel power > 0 drives the vehicle, < 0 brakes it;
//! - motor torque > 0 motors, < 0 generates;
//! - battery (DC) power > 0 discharges the battery, < 0 charges it.

pub mod accessories;
pub mod battery;
pub mod cabin;
pub mod calibration;
pub mod chassis;
#[cfg(test)]
mod class_checks;
pub mod components;
pub mod datasheet;
pub mod datasheet_template;
pub mod drive;
pub mod driveline;
pub mod engine;
pub mod epa;
pub mod forces;
pub mod fuelcell;
pub mod gearbox;
pub mod inverter;
pub(crate) mod math;
pub mod modern2022b;
pub mod motor;
pub mod pack_resistance;
pub mod terrain;
pub mod tire;
pub mod vehicle;

use std::fmt;

/// Standard gravity, m/s² (MODEL.md §2).
pub const G_MPS2: f64 = 9.81;

/// A parameter value outside what the model allows.
///
/// Carries the dotted path of the field (`vehicle.motor.max_efficiency`),
/// the offending value and a description of the allowed range.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// Dotted path of the field, e.g. `motor.max_efficiency`.
    pub field: String,
    /// The value that was given, as text.
    pub value: String,
    /// What is allowed, e.g. `0 < x <= 1`.
    pub allowed: String,
}

impl ParamError {
    /// Builds an error for `field` with `value` and the `allowed` range.
    pub fn new(
        field: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is not allowed (allowed: {})",
            self.field, self.value, self.allowed
        )
    }
}

impl std::error::Error for ParamError {}
