//! Per-step records (MODEL.md §12) and the recorder the step loop writes to.
//!
//! The loop is generic over [`Recorder`]; with [`NoRecord`] the record is
//! never built, so summary-only runs pay nothing for the time series.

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
    /// Battery temperature at the start of the step, °C.
    pub battery_c: f64,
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
    /// Motor speed, rad/s.
    pub motor_speed_radps: f64,
    /// Motor torque, N·m (> 0 motoring).
    pub motor_torque_nm: f64,
    /// Motor efficiency (0 where undefined).
    pub motor_efficiency: f64,
    /// Motor electrical power, W.
    pub motor_electrical_w: f64,
    /// Inverter DC power for the drive, W.
    pub drive_dc_w: f64,
    /// Accessory power, W.
    pub accessory_w: f64,
    /// Battery heating (en-route heater) and cooling power on the DC bus, W.
    pub heater_w: f64,
    /// Battery power, W (> 0 discharges).
    pub battery_w: f64,
    /// Normalised battery voltage at the start of the step.
    pub voltage_norm: f64,
    /// State of charge at the end of the step.
    pub soc: f64,
    /// Friction brake power, W (≥ 0).
    pub brake_friction_w: f64,
    /// Fuel-cell net output, W (FCEV; NaN for other drives).
    pub fc_power_w: f64,
    /// Fuel-cell load fraction (FCEV; NaN otherwise).
    pub fc_load_frac: f64,
    /// Fuel-cell system efficiency (0 at idle; FCEV; NaN otherwise).
    pub fc_efficiency: f64,
    /// Hydrogen flow, kg/s (FCEV; NaN otherwise).
    pub h2_flow_kgps: f64,
    /// Engaged gear (CNG; 0 with the clutch open or the engine off; NaN
    /// for other drives).
    pub gear: f64,
    /// Engine speed, rad/s (CNG; NaN otherwise).
    pub engine_speed_radps: f64,
    /// Engine brake torque, N·m (CNG; NaN otherwise).
    pub engine_torque_nm: f64,
    /// Fuel power (LHV), W (CNG; NaN otherwise).
    pub fuel_power_w: f64,
    /// CNG flow, kg/s (CNG; NaN otherwise).
    pub fuel_flow_kgps: f64,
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
