//! The electric traction of every drive with an electric motor (BEV,
//! FCEV): its parameters ([`ElectricParams`], validated with the vehicle)
//! and its step ([`Traction`]: driveline, motor and inverter from the
//! wheel to the DC bus). What feeds the bus is the drive's.

mod drive;
mod traction;

pub use drive::{DcSupply, ElectricDrive};
pub use traction::{Bound, ElectricEval, ElectricOut, Traction, ALL_BOUNDS, DRIVE_BOUNDS};

use crate::model::components::RegenRule;
use crate::model::inverter::Inverter;
use crate::model::motor::Motor;

/// The traction's part of a step record (MODEL.md §12): the motor.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TractionRecord {
    /// Motor speed, rad/s.
    pub motor_speed_radps: f64,
    /// Motor torque, N·m (> 0 motoring).
    pub motor_torque_nm: f64,
    /// Motor efficiency (0 where undefined).
    pub motor_efficiency: f64,
    /// Motor electrical power, W.
    pub motor_electrical_w: f64,
}

/// A battery's part of a step record (MODEL.md §12): the BEV's pack, the
/// FCEV's buffer.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BatteryRecord {
    /// Battery temperature at the start of the step, °C.
    pub battery_c: f64,
    /// Normalised battery voltage at the start of the step.
    pub voltage_norm: f64,
    /// State of charge at the end of the step.
    pub soc: f64,
}

/// The validated electric traction of a vehicle (MODEL.md §5, §6, §14.2, §16.3).
#[derive(Debug, Clone, PartialEq)]
pub struct ElectricParams {
    /// Motor.
    pub motor: Motor,
    /// Inverter.
    pub inverter: Inverter,
    /// Regeneration rule (`None`: the generator's limits only).
    pub regen: Option<RegenRule>,
    /// The calibration's factor on the net DC traction energy (MODEL.md
    /// §16.3; 1 uncalibrated).
    pub traction_scale: f64,
}
