//! Inverter with constant efficiency in both directions (MODEL.md §6).

use super::ParamError;
use serde::{Deserialize, Serialize};

/// Inverter parameters as in the vehicle file's `[inverter]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InverterParams {
    /// Efficiency in motor and generator mode, fraction (0.96).
    pub efficiency: f64,
    /// Rated power, kW (car 85, truck 165); reported, not a limit.
    pub rated_power_kw: f64,
    /// Peak power, kW (car 106, truck 206): bounds the DC-side power in both directions.
    pub peak_power_kw: f64,
}

/// The validated inverter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inverter {
    /// Efficiency, fraction.
    pub efficiency: f64,
    /// DC-side peak power, W.
    pub peak_power_w: f64,
}

impl Inverter {
    /// Validates the parameters.
    pub fn new(p: &InverterParams) -> Result<Self, ParamError> {
        if !(p.efficiency > 0.0 && p.efficiency <= 1.0) {
            return Err(ParamError::new(
                "inverter.efficiency",
                p.efficiency,
                "0 < x <= 1",
            ));
        }
        if !(p.rated_power_kw.is_finite() && p.rated_power_kw > 0.0) {
            return Err(ParamError::new(
                "inverter.rated_power_kw",
                p.rated_power_kw,
                "> 0",
            ));
        }
        if !(p.peak_power_kw.is_finite() && p.peak_power_kw >= p.rated_power_kw) {
            return Err(ParamError::new(
                "inverter.peak_power_kw",
                p.peak_power_kw,
                format!(">= rated_power_kw ({})", p.rated_power_kw),
            ));
        }
        Ok(Self {
            efficiency: p.efficiency,
            peak_power_w: p.peak_power_kw * 1e3,
        })
    }

    /// DC power for the motor's electrical power `p_el_w`: motoring
    /// `P_el/η`, generating `P_el·η`.
    #[inline]
    pub fn dc_power_w(&self, p_el_w: f64) -> f64 {
        if p_el_w >= 0.0 {
            p_el_w / self.efficiency
        } else {
            p_el_w * self.efficiency
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn both_directions() {
        let inv = Inverter::new(&InverterParams {
            efficiency: 0.96,
            rated_power_kw: 85.0,
            peak_power_kw: 106.0,
        })
        .unwrap();
        assert_relative_eq!(inv.dc_power_w(9600.0), 10_000.0, epsilon = 1e-9);
        assert_relative_eq!(inv.dc_power_w(-10_000.0), -9600.0, epsilon = 1e-9);
        assert_relative_eq!(inv.peak_power_w, 106_000.0);
        let bad = Inverter::new(&InverterParams {
            efficiency: 0.0,
            rated_power_kw: 85.0,
            peak_power_kw: 106.0,
        });
        assert_eq!(bad.unwrap_err().field, "inverter.efficiency");
        let bad = Inverter::new(&InverterParams {
            efficiency: 0.96,
            rated_power_kw: 85.0,
            peak_power_kw: 80.0,
        });
        assert_eq!(bad.unwrap_err().field, "inverter.peak_power_kw");
    }
}
