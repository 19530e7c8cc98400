//! The CNG engine (MODEL.md §13.4): a Willans line in mean-effective-pressure
//! form with a speed-dependent friction mep, its slope fitted to the peak
//! brake efficiency, and a full-load curve.
//!
//! Fuel power `P_fuel = (T·ω + p_me0(n)·V_d·ω/(4π))/e` (4-stroke,
//! displacement `V_d`): the brake power plus the friction and pumping power,
//! over the Willans slope `e`. Zero brake torque gives the idle fuel; there
//! is no separate idle model. Signs: brake torque > 0 drives the shaft.
//!
//! Pure: no IO, no state.

use super::ParamError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// rad/s per rpm.
pub const RADPS_PER_RPM: f64 = PI / 30.0;

/// Engine parameters as in the vehicle file's `[drive.engine]` section (CNG).
///
/// Defaults are the big truck's IVECO/FPT Cursor 13 NG (S-Way NP 460,
/// MODEL.md §13.4); the other classes' presets are in `vehicles/`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineParams {
    /// Displacement V_d, l (default 12.9, FPT Cursor 13 NG).
    pub displacement_l: f64,
    /// Maximum torque T_max, Nm (default 2000, FPT: 1100–1600 rpm).
    pub max_torque_nm: f64,
    /// Rated power P_max, kW (default 338 = 460 PS, FPT).
    pub max_power_kw: f64,
    /// Idle speed n_idle, rpm (default 600, FPT).
    pub idle_speed_rpm: f64,
    /// n_T1, the lower end of the full-torque band, rpm (default 1100, FPT).
    pub full_torque_from_rpm: f64,
    /// Maximum speed n_max, rpm (default 1900, FPT's rated speed): no torque above.
    pub max_speed_rpm: f64,
    /// Full-load torque at idle as a fraction of T_max, rising linearly to 1
    /// at n_T1 (default 0.5, a **Decision** of MODEL.md §13.4 after VECTO's
    /// generic diesel, 56 % at 600 rpm).
    pub idle_torque_frac: f64,
    /// Peak brake efficiency η_b,max at T_max and n_T (default 0.37, a
    /// **Decision** of MODEL.md §13.4; sweep 0.36–0.41; car and small-truck
    /// presets 0.36, the peak of FASTSim's SI map).
    pub max_brake_efficiency: f64,
    /// Constant part of the friction mep p_me0, bar (default 1.2, a
    /// **Decision** of MODEL.md §13.4: within 10 % of VECTO's generic 12.7 l
    /// diesel map's intercepts, 1.24–1.75 bar).
    pub friction_mep_bar: f64,
    /// Speed-squared part of p_me0 at n_max, bar (default 0.4, same Decision):
    /// `p_me0(n) = friction_mep_bar + friction_mep_speed_bar·(n/n_max)²`.
    pub friction_mep_speed_bar: f64,
}

impl Default for EngineParams {
    /// The big truck's Cursor 13 NG (MODEL.md §13.4).
    fn default() -> Self {
        Self {
            displacement_l: 12.9,
            max_torque_nm: 2000.0,
            max_power_kw: 338.0,
            idle_speed_rpm: 600.0,
            full_torque_from_rpm: 1100.0,
            max_speed_rpm: 1900.0,
            idle_torque_frac: 0.5,
            max_brake_efficiency: 0.37,
            friction_mep_bar: 1.2,
            friction_mep_speed_bar: 0.4,
        }
    }
}

/// The validated engine, SI units inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Engine {
    /// V_d/(4π), m³ per radian: mep × this = torque.
    vd_per_4pi_m3: f64,
    /// T_max, Nm.
    pub max_torque_nm: f64,
    /// P_max, W.
    pub max_power_w: f64,
    /// ω_idle, rad/s.
    pub idle_speed_radps: f64,
    /// n_idle, rpm (as given).
    pub idle_speed_rpm: f64,
    /// n_max, rpm (as given).
    pub max_speed_rpm: f64,
    /// ω_T1, rad/s.
    pub full_torque_from_radps: f64,
    /// ω_max, rad/s.
    pub max_speed_radps: f64,
    /// ω_P = P_max/T_max, rad/s: constant power above.
    pub power_corner_radps: f64,
    /// ω_T = (ω_T1 + ω_P)/2, rad/s: where the efficiency peaks.
    pub best_speed_radps: f64,
    /// Full-load fraction at idle.
    idle_frac: f64,
    /// Slope of the ramp `(1 − idle_frac)/(ω_T1 − ω_idle)`, s/rad.
    ramp_per_radps: f64,
    /// p_me0's constant part, Pa.
    p0_pa: f64,
    /// p_me0's speed-squared part divided by ω_max², Pa·s²/rad².
    p2_pa_per_radps2: f64,
    /// The Willans slope e (brake power / fuel power at the margin).
    pub slope: f64,
    /// η_b,max.
    pub max_brake_efficiency: f64,
}

fn positive(field: &str, v: f64, unit: &str) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            format!("engine.{field}"),
            v,
            format!("> 0 {unit}"),
        ))
    }
}

impl Engine {
    /// Validates the parameters and fits the Willans slope (MODEL.md §13.4):
    /// `e = η_b,max·(p_me,max + p_me0(n_T))/p_me,max`, `p_me,max = 4π·T_max/V_d`.
    pub fn new(p: &EngineParams) -> Result<Self, ParamError> {
        positive("displacement_l", p.displacement_l, "l")?;
        positive("max_torque_nm", p.max_torque_nm, "Nm")?;
        positive("max_power_kw", p.max_power_kw, "kW")?;
        positive("idle_speed_rpm", p.idle_speed_rpm, "rpm")?;
        if !(p.full_torque_from_rpm.is_finite() && p.idle_speed_rpm < p.full_torque_from_rpm) {
            return Err(ParamError::new(
                "engine.idle_speed_rpm",
                p.idle_speed_rpm,
                format!(
                    "0 < x < full_torque_from_rpm ({} rpm)",
                    p.full_torque_from_rpm
                ),
            ));
        }
        let w_t1 = p.full_torque_from_rpm * RADPS_PER_RPM;
        let w_max = p.max_speed_rpm * RADPS_PER_RPM;
        let w_p = p.max_power_kw * 1e3 / p.max_torque_nm;
        if !(p.max_speed_rpm.is_finite() && w_max > w_t1) {
            return Err(ParamError::new(
                "engine.max_speed_rpm",
                p.max_speed_rpm,
                format!("> full_torque_from_rpm ({} rpm)", p.full_torque_from_rpm),
            ));
        }
        // The full-torque band must exist and the rated power be reached by
        // n_max, or the efficiency's peak (the middle of the band) is undefined.
        let (p_lo, p_hi) = (p.max_torque_nm * w_t1 / 1e3, p.max_torque_nm * w_max / 1e3);
        if !(w_p > w_t1 && w_p <= w_max) {
            return Err(ParamError::new(
                "engine.max_power_kw",
                p.max_power_kw,
                format!(
                    "max_torque_nm·ω between full_torque_from_rpm and max_speed_rpm: {p_lo:.1} < x <= {p_hi:.1} kW"
                ),
            ));
        }
        if !(p.idle_torque_frac > 0.0 && p.idle_torque_frac <= 1.0) {
            return Err(ParamError::new(
                "engine.idle_torque_frac",
                p.idle_torque_frac,
                "0 < x <= 1",
            ));
        }
        if !(p.max_brake_efficiency > 0.0 && p.max_brake_efficiency < 0.6) {
            return Err(ParamError::new(
                "engine.max_brake_efficiency",
                p.max_brake_efficiency,
                "0 < x < 0.6",
            ));
        }
        for (name, v) in [
            ("friction_mep_bar", p.friction_mep_bar),
            ("friction_mep_speed_bar", p.friction_mep_speed_bar),
        ] {
            if !(v.is_finite() && (0.0..=20.0).contains(&v)) {
                return Err(ParamError::new(
                    format!("engine.{name}"),
                    v,
                    "0 <= x <= 20 bar",
                ));
            }
        }
        let vd_m3 = p.displacement_l * 1e-3;
        let w_idle = p.idle_speed_rpm * RADPS_PER_RPM;
        let mut engine = Self {
            vd_per_4pi_m3: vd_m3 / (4.0 * PI),
            max_torque_nm: p.max_torque_nm,
            max_power_w: p.max_power_kw * 1e3,
            idle_speed_radps: w_idle,
            idle_speed_rpm: p.idle_speed_rpm,
            max_speed_rpm: p.max_speed_rpm,
            full_torque_from_radps: w_t1,
            max_speed_radps: w_max,
            power_corner_radps: w_p,
            best_speed_radps: 0.5 * (w_t1 + w_p),
            idle_frac: p.idle_torque_frac,
            ramp_per_radps: (1.0 - p.idle_torque_frac) / (w_t1 - w_idle),
            p0_pa: p.friction_mep_bar * 1e5,
            p2_pa_per_radps2: p.friction_mep_speed_bar * 1e5 / (w_max * w_max),
            slope: 1.0,
            max_brake_efficiency: p.max_brake_efficiency,
        };
        let pme_max = p.max_torque_nm / engine.vd_per_4pi_m3;
        let pme0 = engine.friction_mep_pa(engine.best_speed_radps);
        engine.slope = p.max_brake_efficiency * (pme_max + pme0) / pme_max;
        Ok(engine)
    }

    /// Friction and pumping mep p_me0 at engine speed `w` (rad/s), Pa.
    #[inline]
    pub fn friction_mep_pa(&self, w: f64) -> f64 {
        self.p0_pa + self.p2_pa_per_radps2 * w * w
    }

    /// Friction and pumping power `p_me0·V_d·ω/(4π)` at `w` (rad/s), W.
    #[inline]
    pub fn friction_power_w(&self, w: f64) -> f64 {
        self.friction_mep_pa(w) * self.vd_per_4pi_m3 * w
    }

    /// Fuel power (LHV) for brake power `brake_w` at engine speed `w`, W:
    /// the Willans line `(P_brake + P_friction)/e`.
    #[inline]
    pub fn fuel_power_w(&self, brake_w: f64, w: f64) -> f64 {
        (brake_w + self.friction_power_w(w)) / self.slope
    }

    /// Brake efficiency at torque `torque_nm` and speed `w`: brake power / fuel power.
    pub fn brake_efficiency(&self, torque_nm: f64, w: f64) -> f64 {
        let brake = torque_nm * w;
        brake / self.fuel_power_w(brake, w)
    }

    /// Brake mep for torque `torque_nm`, Pa: `4π·T/V_d`.
    pub fn brake_mep_pa(&self, torque_nm: f64) -> f64 {
        torque_nm / self.vd_per_4pi_m3
    }

    /// Full-load torque at engine speed `w` (rad/s), Nm:
    /// `min(T_max·r(n), P_max/ω)` for n_idle ≤ n ≤ n_max, 0 outside, with
    /// `r = f + (1 − f)·(n − n_idle)/(n_T1 − n_idle)` below n_T1 (f = the
    /// idle fraction, 0.5) and 1 above (MODEL.md §13.4).
    #[inline]
    pub fn full_load_torque_nm(&self, w: f64) -> f64 {
        if !(w >= self.idle_speed_radps && w <= self.max_speed_radps) {
            return 0.0;
        }
        let r = (self.idle_frac + self.ramp_per_radps * (w - self.idle_speed_radps)).min(1.0);
        (self.max_torque_nm * r).min(self.max_power_w / w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn truck() -> Engine {
        Engine::new(&EngineParams::default()).unwrap()
    }

    /// MODEL.md §13.8: e = 0.3967, n_T = 1357 rpm, η_b = 0.37 at 2000 Nm and n_T.
    #[test]
    fn willans_slope_and_peak_efficiency() {
        let e = truck();
        assert!((e.slope - 0.3967).abs() < 0.5e-4, "e = {}", e.slope);
        assert!((e.best_speed_radps / RADPS_PER_RPM - 1357.0).abs() < 0.5);
        // n_P = 338 kW / 2000 Nm = 169 rad/s = 1613.8 rpm (constant power from 1614 rpm)
        assert!((e.power_corner_radps / RADPS_PER_RPM - 1614.0).abs() < 0.5);
        assert_relative_eq!(
            e.brake_efficiency(2000.0, e.best_speed_radps),
            0.37,
            epsilon = 1e-12
        );
        // At constant torque the Willans line's efficiency falls with speed
        // (p_me0 rises): η_b,max at n_T is the fitting point, not the field's
        // maximum, which lies at n_T1: 0.3967·19.483/(19.483 + 1.3352) = 0.3712.
        let at = |rpm: f64| e.brake_efficiency(2000.0, rpm * RADPS_PER_RPM);
        assert!(at(1300.0) > 0.37 && at(1400.0) < 0.37);
        assert!((at(1100.0) - 0.3712).abs() < 0.5e-4, "{}", at(1100.0));
    }

    /// MODEL.md §13.8: idle at 600 rpm, 8.00 kW friction, 1.452 kg/h at 50.0 MJ/kg.
    #[test]
    fn idle_fuel_from_zero_torque() {
        let e = truck();
        let w = 600.0 * RADPS_PER_RPM;
        // p_me0 = 1.2 + 0.4·(600/1900)² = 1.23989 bar; × 12.9 l × 62.83 rad/s / 4π
        assert!((e.friction_power_w(w) / 1e3 - 8.00).abs() < 0.005);
        let kg_per_h = e.fuel_power_w(0.0, w) / 50.0e6 * 3600.0;
        assert!((kg_per_h - 1.452).abs() < 0.0005, "{kg_per_h}");
        assert_eq!(e.brake_efficiency(0.0, w), 0.0);
    }

    /// MODEL.md §13.8 full-load points.
    #[test]
    fn full_load_curve() {
        let e = truck();
        let t = |rpm: f64| e.full_load_torque_nm(rpm * RADPS_PER_RPM);
        assert_relative_eq!(t(600.0), 1000.0, epsilon = 1e-9);
        assert_relative_eq!(t(850.0), 1500.0, epsilon = 1e-9);
        assert_relative_eq!(t(1100.0), 2000.0, epsilon = 1e-9);
        assert_relative_eq!(t(1500.0), 2000.0, epsilon = 1e-9);
        // constant power from 1613.8 rpm
        for rpm in [1620.0, 1750.0, 1900.0] {
            assert_relative_eq!(t(rpm) * rpm * RADPS_PER_RPM, 338e3, epsilon = 1e-6);
        }
        assert_relative_eq!(t(1610.0), 2000.0, epsilon = 1e-9);
        assert_eq!(t(1900.1), 0.0);
        assert_eq!(t(599.9), 0.0);
    }

    /// The optional presets' slopes (MODEL.md §13.4 table): 0.3880, 0.3875, 0.3925.
    #[test]
    fn preset_slopes() {
        for (vd, t, p, n_idle, n_t1, n_max, slope) in [
            (1.5, 200.0, 96.0, 800.0, 1500.0, 6000.0, 0.3880),
            (2.0, 270.0, 125.0, 800.0, 1500.0, 6000.0, 0.3875),
            (3.0, 350.0, 96.0, 750.0, 1250.0, 3500.0, 0.3925),
        ] {
            let e = Engine::new(&EngineParams {
                displacement_l: vd,
                max_torque_nm: t,
                max_power_kw: p,
                idle_speed_rpm: n_idle,
                full_torque_from_rpm: n_t1,
                max_speed_rpm: n_max,
                max_brake_efficiency: 0.36,
                ..EngineParams::default()
            })
            .unwrap();
            assert!((e.slope - slope).abs() < 0.5e-4, "{vd} l: e = {}", e.slope);
        }
    }

    /// The Willans line is linear in brake power with slope 1/e.
    #[test]
    fn fuel_linear_in_brake_power() {
        let e = truck();
        let w = 1200.0 * RADPS_PER_RPM;
        let f0 = e.fuel_power_w(0.0, w);
        let f1 = e.fuel_power_w(100e3, w);
        assert_relative_eq!((f1 - f0) / 100e3, 1.0 / e.slope, epsilon = 1e-12);
        assert_relative_eq!(e.brake_mep_pa(2000.0) / 1e5, 19.483, epsilon = 5e-4);
    }

    #[test]
    fn rejects_bad_values() {
        type Edit = fn(&mut EngineParams);
        let cases: [(Edit, &str, &str); 6] = [
            (|p| p.max_torque_nm = 0.0, "engine.max_torque_nm", "> 0 Nm"),
            (|p| p.max_torque_nm = -5.0, "engine.max_torque_nm", "> 0 Nm"),
            (
                |p| p.idle_speed_rpm = 1100.0,
                "engine.idle_speed_rpm",
                "0 < x < full_torque_from_rpm (1100 rpm)",
            ),
            (
                |p| p.max_brake_efficiency = 0.6,
                "engine.max_brake_efficiency",
                "0 < x < 0.6",
            ),
            (
                |p| p.max_brake_efficiency = 0.0,
                "engine.max_brake_efficiency",
                "0 < x < 0.6",
            ),
            (
                |p| p.max_power_kw = 500.0,
                "engine.max_power_kw",
                "max_torque_nm·ω between full_torque_from_rpm and max_speed_rpm: 230.4 < x <= 397.9 kW",
            ),
        ];
        for (edit, field, allowed) in cases {
            let mut p = EngineParams::default();
            edit(&mut p);
            let err = Engine::new(&p).unwrap_err();
            assert_eq!((err.field.as_str(), err.allowed.as_str()), (field, allowed));
        }
    }
}
