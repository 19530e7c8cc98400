//! Two-stage driveline with wheel bearings (MODEL.md §4).

use super::ParamError;
use serde::{Deserialize, Serialize};

/// Driveline parameters as in the vehicle file's `[driveline]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrivelineParams {
    /// Differential ratio, dimensionless (both presets: 2.0).
    pub differential_ratio: f64,
    /// Main gearbox ratio, dimensionless (car 2.5, truck 3.0).
    pub gearbox_ratio: f64,
    /// Wheel-bearing efficiency, fraction (0.98).
    pub bearing_efficiency: f64,
    /// Differential efficiency, fraction (0.92).
    pub differential_efficiency: f64,
    /// Main gearbox efficiency, fraction (0.95).
    pub gearbox_efficiency: f64,
    /// Dynamic wheel radius, m (**Decision**, not in the source: car 0.31, truck 0.36).
    pub wheel_radius_m: f64,
}

/// The validated driveline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Driveline {
    /// Total ratio, motor speed / wheel speed.
    pub total_ratio: f64,
    /// Total efficiency, bearings × differential × gearbox.
    pub efficiency: f64,
    /// Dynamic wheel radius, m.
    pub wheel_radius_m: f64,
}

impl Driveline {
    /// Validates the parameters.
    pub fn new(p: &DrivelineParams) -> Result<Self, ParamError> {
        for (name, v) in [
            ("differential_ratio", p.differential_ratio),
            ("gearbox_ratio", p.gearbox_ratio),
            ("wheel_radius_m", p.wheel_radius_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParamError::new(format!("driveline.{name}"), v, "> 0"));
            }
        }
        for (name, v) in [
            ("bearing_efficiency", p.bearing_efficiency),
            ("differential_efficiency", p.differential_efficiency),
            ("gearbox_efficiency", p.gearbox_efficiency),
        ] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(ParamError::new(
                    format!("driveline.{name}"),
                    v,
                    "0 < x <= 1",
                ));
            }
        }
        Ok(Self {
            total_ratio: p.differential_ratio * p.gearbox_ratio,
            efficiency: p.bearing_efficiency * p.differential_efficiency * p.gearbox_efficiency,
            wheel_radius_m: p.wheel_radius_m,
        })
    }

    /// Motor speed, rad/s, at vehicle speed `speed_mps`: `ω_m = v/r·i`.
    #[inline]
    pub fn motor_speed_radps(&self, speed_mps: f64) -> f64 {
        speed_mps / self.wheel_radius_m * self.total_ratio
    }

    /// Shaft power at the motor for wheel power `p_wheel_w`: motoring divides
    /// by the efficiency, generating multiplies by it.
    #[inline]
    pub fn shaft_power_w(&self, p_wheel_w: f64) -> f64 {
        if p_wheel_w >= 0.0 {
            p_wheel_w / self.efficiency
        } else {
            p_wheel_w * self.efficiency
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn car() -> DrivelineParams {
        DrivelineParams {
            differential_ratio: 2.0,
            gearbox_ratio: 2.5,
            bearing_efficiency: 0.98,
            differential_efficiency: 0.92,
            gearbox_efficiency: 0.95,
            wheel_radius_m: 0.31,
        }
    }

    #[test]
    fn ratio_efficiency_and_speed() {
        let d = Driveline::new(&car()).unwrap();
        assert_relative_eq!(d.total_ratio, 5.0);
        assert_relative_eq!(d.efficiency, 0.85652, epsilon = 1e-12);
        // 50 km/h → 13.889/0.31·5 = 224.0 rad/s = 2139 rpm
        assert_relative_eq!(
            d.motor_speed_radps(50.0 / 3.6),
            50.0 / 3.6 / 0.31 * 5.0,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            d.shaft_power_w(10_000.0),
            10_000.0 / 0.85652,
            epsilon = 1e-9
        );
        assert_relative_eq!(d.shaft_power_w(-10_000.0), -8565.2, epsilon = 1e-9);
    }

    #[test]
    fn rejects_bad_values() {
        let mut p = car();
        p.gearbox_efficiency = 1.2;
        assert_eq!(
            Driveline::new(&p).unwrap_err().field,
            "driveline.gearbox_efficiency"
        );
        let mut p = car();
        p.wheel_radius_m = -0.3;
        assert_eq!(
            Driveline::new(&p).unwrap_err().field,
            "driveline.wheel_radius_m"
        );
    }
}
