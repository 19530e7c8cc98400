//! Per-step records (MODEL.md §12) and the recorder the step loop writes to.
//!
//! The loop is generic over [`Recorder`]; with [`NoRecord`] the record is
//! never built, so summary-only runs pay nothing for the time series.

use crate::model::drive::DriveRecord;

/// Everything the time series holds about one step (SI units, °C).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepRecord {
    /// Time since departure at the end of the step, s.
    pub time_s: f64,
    /// Target speed at the end of the step, m/s.
    pub target_speed_mps: f64,
    /// Actual speed at the end of the step, m/s.
    pub speed_mps: f64,
    /// Acceleration over the step, m/s².
    pub accel_mps2: f64,
    /// Position along the route at the end of the step, m.
    pub position_m: f64,
    /// Elevation of the profile at the end of the step, m (relative to the base altitude).
    pub elevation_m: f64,
    /// Secant grade over the step (sin α).
    pub grade_frac: f64,
    /// Ambient temperature at mid-step, °C.
    pub ambient_c: f64,
    /// Tire temperature at the start of the step, °C.
    pub tire_c: f64,
    /// Rolling-resistance coefficient.
    pub c_r: f64,
    /// Air drag, N.
    pub f_air_n: f64,
    /// Rolling resistance, N.
    pub f_roll_n: f64,
    /// Gravity along the road, N.
    pub f_grade_n: f64,
    /// Inertia, N.
    pub f_inertia_n: f64,
    /// Wheel power, W (> 0 drives).
    pub wheel_power_w: f64,
    /// Inverter DC power for the drive, W.
    pub drive_dc_w: f64,
    /// Accessory power, W.
    pub accessory_w: f64,
    /// Battery heating (en-route heater) and cooling power on the DC bus, W.
    pub heater_w: f64,
    /// Battery power, W (> 0 discharges).
    pub battery_w: f64,
    /// Friction brake power, W (≥ 0).
    pub brake_friction_w: f64,
    /// The drive's own columns (motor, battery, fuel cell, engine).
    pub drive: DriveRecord,
}

/// Receives the step records of a trip.
pub trait Recorder {
    /// False for recorders that ignore records: the loop then skips building them.
    const ACTIVE: bool;
    /// Called once per simulated step.
    fn record(&mut self, r: &StepRecord);
}

/// Records nothing (summary-only runs).
#[derive(Debug, Default, Clone, Copy)]
pub struct NoRecord;

impl Recorder for NoRecord {
    const ACTIVE: bool = false;
    #[inline(always)]
    fn record(&mut self, _r: &StepRecord) {}
}

impl Recorder for Vec<StepRecord> {
    const ACTIVE: bool = true;
    #[inline]
    fn record(&mut self, r: &StepRecord) {
        self.push(*r);
    }
}
