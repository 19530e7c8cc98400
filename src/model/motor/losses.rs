//! The motor's loss coefficients set directly (`[motor.losses]`, MODEL.md
//! §5, §14.2, §16.2), and the loss model they define.

use super::LossModel;
use crate::model::ParamError;
use serde::{Deserialize, Serialize};

/// Motor loss coefficients given directly (`[motor.losses]`), for
/// `P_loss = k_c·T² + k_i·ω + k_w·ω³ + C_0` (MODEL.md §5, §14.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorLosses {
    /// Copper-loss coefficient k_c, W/(N·m)².
    pub k_c_w_per_nm2: f64,
    /// Iron-loss coefficient k_i, W·s (W per rad/s).
    pub k_i_w_s: f64,
    /// Windage-loss coefficient k_w, W·s³.
    pub k_w_w_s3: f64,
    /// Constant loss C_0 while energised, W.
    pub c_0_w: f64,
    /// The speed-only losses (k_i, k_w) are in the coast-down road load, so
    /// the motor drops them: `P_el = T·ω + k_c·T² + C_0` (MODEL.md §14.1,
    /// **Decision** `spin_losses_in_road_load`).
    pub spin_losses_in_road_load: bool,
    /// Energised increment of the no-load loss, linear in speed (PWM
    /// harmonics, iron loss under current; MODEL.md §16.2), W·s: applied
    /// while energised whether or not the spin losses are in the road load
    /// (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energised_w_s: Option<f64>,
    /// Field weakening (MODEL.md §16.2): onset speed, rpm (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field_weakening_onset_rpm: Option<f64>,
    /// Field weakening: torque-equivalent T_fw of the d-axis current,
    /// N·m; its copper loss is `k_c·(T_fw·(1 − ω_fw/ω))²` above the onset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field_weakening_torque_nm: Option<f64>,
    /// AWD: the one equivalent machine split into two equal halves, the
    /// secondary engaged where that loses less (MODEL.md §16.2; default
    /// false). Only with `spin_losses_in_road_load`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub awd_split: bool,
}

impl MotorLosses {
    /// The `modern2022` coefficients (MODEL.md §14.2, **Decision**): copper
    /// loss 8 % of P_pk at peak torque, no-load loss 2 % of P_pk at ω_max
    /// (half linear, half cubic), constant 0.1 % of P_pk.
    pub fn modern2022(
        peak_power_w: f64,
        peak_torque_nm: f64,
        max_speed_radps: f64,
        spin_losses_in_road_load: bool,
    ) -> Self {
        Self {
            k_c_w_per_nm2: 0.08 * peak_power_w / (peak_torque_nm * peak_torque_nm),
            k_i_w_s: 0.01 * peak_power_w / max_speed_radps,
            k_w_w_s3: 0.01 * peak_power_w / (max_speed_radps * max_speed_radps * max_speed_radps),
            c_0_w: 0.001 * peak_power_w,
            spin_losses_in_road_load,
            energised_w_s: None,
            field_weakening_onset_rpm: None,
            field_weakening_torque_nm: None,
            awd_split: false,
        }
    }

    /// The loss model these coefficients define (the speed-only terms
    /// dropped when they are in the road load). Every coefficient must be
    /// finite and ≥ 0.
    pub fn loss_model(&self) -> Result<LossModel, ParamError> {
        for (name, v) in [
            ("k_c_w_per_nm2", self.k_c_w_per_nm2),
            ("k_i_w_s", self.k_i_w_s),
            ("k_w_w_s3", self.k_w_w_s3),
            ("c_0_w", self.c_0_w),
            ("energised_w_s", self.energised_w_s.unwrap_or(0.0)),
            (
                "field_weakening_torque_nm",
                self.field_weakening_torque_nm.unwrap_or(0.0),
            ),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ParamError::new(
                    format!("motor.losses.{name}"),
                    v,
                    "finite, >= 0",
                ));
            }
        }
        let spin = if self.spin_losses_in_road_load {
            0.0
        } else {
            1.0
        };
        let fw_onset_radps = match self.field_weakening_onset_rpm {
            None => f64::INFINITY,
            Some(n) if n.is_finite() && n > 0.0 => n * std::f64::consts::PI / 30.0,
            Some(n) => {
                return Err(ParamError::new(
                    "motor.losses.field_weakening_onset_rpm",
                    n,
                    "> 0 rpm",
                ))
            }
        };
        if self.awd_split && !self.spin_losses_in_road_load {
            return Err(ParamError::new(
                "motor.losses.awd_split",
                true,
                "only with spin_losses_in_road_load = true (the secondary's drag is in F0–F2)",
            ));
        }
        let k_i = self.k_i_w_s * spin;
        Ok(LossModel {
            k_c: self.k_c_w_per_nm2,
            k_i: match self.energised_w_s {
                Some(k_e) => k_i + k_e,
                None => k_i,
            },
            k_w: self.k_w_w_s3 * spin,
            c_0: self.c_0_w,
            fw_onset_radps,
            fw_torque_nm: self.field_weakening_torque_nm.unwrap_or(0.0),
            awd_split: self.awd_split,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const RPM: f64 = std::f64::consts::PI / 30.0;

    fn eta(l: &LossModel, t: f64, w: f64) -> f64 {
        t * w / (t * w + l.loss_w(t, w))
    }

    /// MODEL.md §14.5, the motor.
    #[test]
    fn modern_motor_reference_checks() {
        let (p, w_max) = (150e3, 15_000.0 * RPM);
        let t_pk = p / (5000.0 * RPM);
        assert_relative_eq!(t_pk, 286.48, epsilon = 5e-3);
        let c = MotorLosses::modern2022(p, t_pk, w_max, false);
        assert_relative_eq!(c.k_c_w_per_nm2, 0.146216, epsilon = 5e-7);
        assert_relative_eq!(c.k_i_w_s, 0.954930, epsilon = 5e-7);
        assert_relative_eq!(c.k_w_w_s3, 3.87018e-7, max_relative = 2e-6);
        assert_relative_eq!(c.c_0_w, 150.0, epsilon = 1e-9);
        let whole = c.loss_model().unwrap();
        let spin = MotorLosses {
            spin_losses_in_road_load: true,
            ..c
        }
        .loss_model()
        .unwrap();
        assert_relative_eq!(eta(&whole, 100.0, 5000.0 * RPM), 0.9602, epsilon = 5e-5);
        assert_relative_eq!(eta(&spin, 100.0, 5000.0 * RPM), 0.9701, epsilon = 5e-5);
        assert_relative_eq!(eta(&whole, 20.0, 1000.0 * RPM), 0.8715, epsilon = 5e-5);
        assert_relative_eq!(eta(&spin, 20.0, 1000.0 * RPM), 0.9095, epsilon = 5e-5);
        let bad = MotorLosses { c_0_w: -1.0, ..c }.loss_model().unwrap_err();
        assert_eq!(bad.field, "motor.losses.c_0_w");
    }
}
