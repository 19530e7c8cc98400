//! The CNG drive's stepped gearbox and its stateless shift rule
//! (MODEL.md §13.4).
//!
//! The gearbox replaces the main stage of the §4 driveline: engine speed
//! `ω_e = (v/r)·i_gear·i_final`; the driveline efficiency stays the §4
//! product. Shift rule (**Decision** of MODEL.md §13.4, stateless): the
//! highest gear with `n_low ≤ n_e ≤ n_max` whose demanded engine torque is
//! at most `0.95·T_full(n_e)`; gear 1 is allowed below n_low; below the
//! speed at which gear 1 turns the engine at idle the clutch slips, the
//! engine runs at idle and the slip loss `T·(ω_idle − ω_in)` is part of its
//! brake power. Where no gear meets the demand the drive takes the gear
//! with the largest wheel power at full load ([`Gearbox::max_wheel_power_w`]),
//! which §1's trace-miss search uses as the limit.
//!
//! Pure: no IO, no state.

use super::engine::{Engine, RADPS_PER_RPM};
use super::ParamError;
use serde::{Deserialize, Serialize};

/// The most gears a gearbox may have: one summary column per gear
/// (`gear_1_time_s` … `gear_12_time_s`), as many as the big truck's AMT.
pub const MAX_GEARS: usize = 12;

/// Gearbox parameters as in the vehicle file's `[cng.gearbox]` section.
///
/// Defaults: the big truck's 12-speed AMT with VECTO's generic group-5
/// ratios and axle 2.64 (MODEL.md §13.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearboxParams {
    /// Gear ratios from gear 1 up, strictly decreasing, dimensionless
    /// (default VECTO group 5: 14.93 … 1.00).
    pub gear_ratios: Vec<f64>,
    /// Final drive (axle) ratio, dimensionless (default 2.64, VECTO group 5).
    pub final_drive_ratio: f64,
    /// n_low, the lowest engine speed the shift rule uses in gears above 1,
    /// rpm (default 900; **Decision** of MODEL.md §13.4: cars 1300, small truck 1100).
    pub min_shift_speed_rpm: f64,
    /// The share of full-load torque a gear may ask for under the shift
    /// rule, fraction (default 0.95, **Decision** of MODEL.md §13.4).
    pub max_torque_frac: f64,
}

impl Default for GearboxParams {
    /// The big truck's AMT (MODEL.md §13.4).
    fn default() -> Self {
        Self {
            gear_ratios: vec![
                14.93, 11.64, 9.02, 7.04, 5.64, 4.40, 3.39, 2.65, 2.05, 1.60, 1.28, 1.00,
            ],
            final_drive_ratio: 2.64,
            min_shift_speed_rpm: 900.0,
            max_torque_frac: 0.95,
        }
    }
}

/// The validated gearbox.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gearbox {
    /// Total ratio (gear × final drive) of each gear, index 0 = gear 1;
    /// only the first `gears` entries are used.
    ratios: [f64; MAX_GEARS],
    /// Number of gears.
    pub gears: usize,
    /// n_low, rad/s.
    pub min_shift_speed_radps: f64,
    /// Torque share of the shift rule.
    pub max_torque_frac: f64,
}

/// A gear and the speeds it gives at one vehicle speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Engaged {
    /// Gear number, 1 = first.
    pub gear: u8,
    /// Gearbox input speed ω_in = (v/r)·i, rad/s.
    pub input_radps: f64,
    /// Engine speed, rad/s: ω_in, or idle while the clutch slips.
    pub engine_radps: f64,
}

/// What the shift rule chose ([`Gearbox::shift`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shift {
    /// The gear.
    pub engaged: Engaged,
    /// It meets the shift rule (its torque within `max_torque_frac·T_full`).
    pub by_rule: bool,
    /// Where no gear meets the rule, the largest traction shaft power over
    /// the gears at full load, W (the one this gear gives); NaN otherwise.
    pub max_traction_w: f64,
}

impl Engaged {
    /// Engine torque, Nm, for traction shaft power `traction_w` (at the
    /// gearbox input) plus `aux_w` for the auxiliaries at the engine: the
    /// clutch passes the input torque `traction_w/ω_in` at the engine speed.
    #[inline]
    pub fn engine_torque_nm(&self, traction_w: f64, aux_w: f64) -> f64 {
        traction_w / self.input_radps + aux_w / self.engine_radps
    }

    /// The largest traction shaft power, W, at full load with `aux_w` for the auxiliaries.
    #[inline]
    pub fn max_traction_w(&self, engine: &Engine, aux_w: f64) -> f64 {
        (engine.full_load_torque_nm(self.engine_radps) - aux_w / self.engine_radps)
            * self.input_radps
    }
}

impl Gearbox {
    /// Validates the parameters (`engine` for the speed checks).
    pub fn new(p: &GearboxParams, engine: &Engine) -> Result<Self, ParamError> {
        let r = &p.gear_ratios;
        if r.is_empty() || r.len() > MAX_GEARS {
            return Err(ParamError::new(
                "gearbox.gear_ratios",
                format!("{} ratios", r.len()),
                format!("1 to {MAX_GEARS} ratios, strictly decreasing, > 0"),
            ));
        }
        let decreasing = r.windows(2).all(|w| w[1] < w[0]);
        if !decreasing || !r.iter().all(|&x| x.is_finite() && x > 0.0) {
            return Err(ParamError::new(
                "gearbox.gear_ratios",
                format!("{r:?}"),
                "ratios > 0, strictly decreasing from gear 1 up",
            ));
        }
        if !(p.final_drive_ratio.is_finite() && p.final_drive_ratio > 0.0) {
            return Err(ParamError::new(
                "gearbox.final_drive_ratio",
                p.final_drive_ratio,
                "> 0",
            ));
        }
        let n_low = p.min_shift_speed_rpm * RADPS_PER_RPM;
        if !(n_low > engine.idle_speed_radps && n_low < engine.max_speed_radps) {
            return Err(ParamError::new(
                "gearbox.min_shift_speed_rpm",
                p.min_shift_speed_rpm,
                format!(
                    "engine.idle_speed_rpm < x < engine.max_speed_rpm ({:.0} < x < {:.0} rpm)",
                    engine.idle_speed_radps / RADPS_PER_RPM,
                    engine.max_speed_radps / RADPS_PER_RPM
                ),
            ));
        }
        if !(p.max_torque_frac > 0.0 && p.max_torque_frac <= 1.0) {
            return Err(ParamError::new(
                "gearbox.max_torque_frac",
                p.max_torque_frac,
                "0 < x <= 1",
            ));
        }
        let mut ratios = [0.0; MAX_GEARS];
        for (t, g) in ratios.iter_mut().zip(r) {
            *t = g * p.final_drive_ratio;
        }
        Ok(Self {
            ratios,
            gears: r.len(),
            min_shift_speed_radps: n_low,
            max_torque_frac: p.max_torque_frac,
        })
    }

    /// Total ratio (gear × final drive) of `gear` (1-based).
    pub fn total_ratio(&self, gear: u8) -> f64 {
        self.ratios[usize::from(gear) - 1]
    }

    /// Gear `index` (0-based) at wheel speed `wheel_radps`, or `None` where
    /// it would turn the engine above n_max, or (above gear 1) below n_low.
    /// Gear 1 below idle slips its clutch.
    #[inline]
    fn engage(&self, engine: &Engine, index: usize, wheel_radps: f64) -> Option<Engaged> {
        let w_in = wheel_radps * self.ratios[index];
        if w_in > engine.max_speed_radps || (index > 0 && w_in < self.min_shift_speed_radps) {
            return None;
        }
        Some(Engaged {
            gear: index as u8 + 1,
            input_radps: w_in,
            engine_radps: w_in.max(engine.idle_speed_radps),
        })
    }

    /// The shift rule at wheel speed `wheel_radps` (> 0) for traction shaft
    /// power `traction_w` (≥ 0, at the gearbox input) and auxiliary shaft
    /// power `aux_w`: the highest gear with the demanded torque within
    /// `max_torque_frac·T_full`; else, the gear with the largest traction
    /// power at full load; `None` where every gear would exceed n_max.
    #[inline]
    pub fn select(
        &self,
        engine: &Engine,
        wheel_radps: f64,
        traction_w: f64,
        aux_w: f64,
    ) -> Option<Engaged> {
        self.shift(engine, wheel_radps, traction_w, aux_w)
            .map(|s| s.engaged)
    }

    /// [`Gearbox::select`] with what the search learnt on the way: whether
    /// the gear meets the shift rule and, where no gear does, the largest
    /// traction power over the gears (which every gear was evaluated for,
    /// so it costs nothing extra). From the top gear down, so that a cruise
    /// costs one or two gears' evaluations.
    #[inline]
    pub fn shift(
        &self,
        engine: &Engine,
        wheel_radps: f64,
        traction_w: f64,
        aux_w: f64,
    ) -> Option<Shift> {
        let mut best: Option<(Engaged, f64)> = None;
        for index in (0..self.gears).rev() {
            let Some(g) = self.engage(engine, index, wheel_radps) else {
                continue;
            };
            let t_full = engine.full_load_torque_nm(g.engine_radps);
            if g.engine_torque_nm(traction_w, aux_w) <= self.max_torque_frac * t_full {
                return Some(Shift {
                    engaged: g,
                    by_rule: true,
                    max_traction_w: f64::NAN,
                });
            }
            let p = g.max_traction_w(engine, aux_w);
            if best.is_none_or(|(_, b)| p > b) {
                best = Some((g, p));
            }
        }
        best.map(|(g, p)| Shift {
            engaged: g,
            by_rule: false,
            max_traction_w: p.max(0.0),
        })
    }

    /// The largest traction shaft power over the gears at wheel speed
    /// `wheel_radps`, W, at full load with `aux_w` for the auxiliaries
    /// (0 where no gear may turn; never negative).
    #[inline]
    pub fn max_traction_w(&self, engine: &Engine, wheel_radps: f64, aux_w: f64) -> f64 {
        let mut best = 0.0_f64;
        for index in 0..self.gears {
            if let Some(g) = self.engage(engine, index, wheel_radps) {
                best = best.max(g.max_traction_w(engine, aux_w));
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::engine::EngineParams;
    use approx::assert_relative_eq;

    fn truck() -> (Engine, Gearbox) {
        let e = Engine::new(&EngineParams::default()).unwrap();
        let g = Gearbox::new(&GearboxParams::default(), &e).unwrap();
        (e, g)
    }

    const R: f64 = 0.49;

    /// MODEL.md §13.4: 85 km/h in 12th turns the engine at 1215 rpm;
    /// gear 1 reaches idle at 2.81 km/h.
    #[test]
    fn speeds_of_the_truck_box() {
        let (e, g) = truck();
        let w = 85.0 / 3.6 / R;
        assert!((w * g.total_ratio(12) / RADPS_PER_RPM - 1214.8).abs() < 0.05);
        let v_idle_kmh = e.idle_speed_radps / g.total_ratio(1) * R * 3.6;
        assert!((v_idle_kmh - 2.81).abs() < 0.005, "{v_idle_kmh}");
    }

    /// Cruise at light load picks the top gear; a steep demand downshifts.
    #[test]
    fn shift_rule() {
        let (e, g) = truck();
        let w = 85.0 / 3.6 / R;
        let top = g.select(&e, w, 85_040.0, 0.0).unwrap();
        assert_eq!(top.gear, 12);
        assert_eq!(top.input_radps, top.engine_radps);
        // 300 kW at 85 km/h: 12th gives 2358 Nm > 0.95·2000: down to 10th
        // (1.60: 1943.8 rpm > n_max), so 11th (1.28: 1555 rpm, 1842 Nm ≤ 1900)
        let down = g.select(&e, w, 300e3, 0.0).unwrap();
        assert_eq!(down.gear, 11);
        let t = down.engine_torque_nm(300e3, 0.0);
        assert!(t <= 0.95 * e.full_load_torque_nm(down.engine_radps));
        // the next higher gear would not do
        let t12 = top.engine_torque_nm(300e3, 0.0);
        assert!(t12 > 0.95 * e.full_load_torque_nm(top.engine_radps));
    }

    /// Below gear 1's idle speed the clutch slips: the engine idles and its
    /// brake power exceeds the shaft power by the slip loss.
    #[test]
    fn clutch_slip_at_launch() {
        let (e, g) = truck();
        let w = 1.0 / 3.6 / R; // 1 km/h
        let s = g.select(&e, w, 5e3, 0.0).unwrap();
        assert_eq!(s.gear, 1);
        assert_eq!(s.engine_radps, e.idle_speed_radps);
        assert!(s.input_radps < s.engine_radps);
        let brake = s.engine_torque_nm(5e3, 0.0) * s.engine_radps;
        assert_relative_eq!(
            brake - 5e3,
            s.engine_torque_nm(5e3, 0.0) * (e.idle_speed_radps - s.input_radps),
            epsilon = 1e-9
        );
    }

    /// The largest traction power over the gears is what the selected gear
    /// can deliver at full load when no gear meets the demand.
    #[test]
    fn max_power_and_fallback_gear() {
        let (e, g) = truck();
        let w = 60.0 / 3.6 / R;
        let p_max = g.max_traction_w(&e, w, 2e3);
        // at 60 km/h some gear turns the engine into the constant-power band
        assert_relative_eq!(p_max, 338e3 - 2e3, epsilon = 1e-6);
        let s = g.select(&e, w, p_max, 2e3).unwrap();
        assert_relative_eq!(s.max_traction_w(&e, 2e3), p_max, epsilon = 1e-6);
        let t = s.engine_torque_nm(p_max, 2e3);
        assert!(t <= e.full_load_torque_nm(s.engine_radps) * (1.0 + 1e-12));
        // too fast for any gear: nothing may turn
        let w_fast = 140.0 / 3.6 / R;
        assert_eq!(g.max_traction_w(&e, w_fast, 0.0), 0.0);
        assert_eq!(g.select(&e, w_fast, 1e3, 0.0), None);
    }

    #[test]
    fn rejects_bad_values() {
        let e = Engine::new(&EngineParams::default()).unwrap();
        let cases: [(Vec<f64>, &str); 4] = [
            (vec![], "1 to 12 ratios, strictly decreasing, > 0"),
            (
                vec![3.0, 3.0, 1.0],
                "ratios > 0, strictly decreasing from gear 1 up",
            ),
            (
                vec![1.0, 2.0],
                "ratios > 0, strictly decreasing from gear 1 up",
            ),
            (
                vec![2.0, -1.0],
                "ratios > 0, strictly decreasing from gear 1 up",
            ),
        ];
        for (ratios, allowed) in cases {
            let p = GearboxParams {
                gear_ratios: ratios,
                ..GearboxParams::default()
            };
            let err = Gearbox::new(&p, &e).unwrap_err();
            assert_eq!(err.field, "gearbox.gear_ratios");
            assert_eq!(err.allowed, allowed);
        }
        let p = GearboxParams {
            min_shift_speed_rpm: 500.0,
            ..GearboxParams::default()
        };
        let err = Gearbox::new(&p, &e).unwrap_err();
        assert_eq!(err.field, "gearbox.min_shift_speed_rpm");
        assert_eq!(
            err.allowed,
            "engine.idle_speed_rpm < x < engine.max_speed_rpm (600 < x < 1900 rpm)"
        );
    }
}
