//! Permanent-magnet motor: torque envelope and efficiency field (MODEL.md §5).
//!
//! Pure: no IO. The caller reads an efficiency-map CSV (if the vehicle names
//! one) and hands its text to [`MotorMap::from_csv_str`].
//!
//! Sign conventions (those of [`crate::model`]): shaft torque > 0 motors,
//! < 0 generates; electrical power > 0 is drawn from the inverter, < 0 is fed
//! back to it. Shaft speed ω is never negative (the vehicle does not reverse).
//!
//! Flow: [`MotorParams`] (the data sheet, as in the vehicle TOML) is checked
//! and turned into a [`Motor`] once by [`Motor::new`]; the step loop then only
//! calls [`Motor::max_torque_nm`] and [`Motor::electrical_power_w`], which
//! neither allocate nor fail.

mod losses;

pub use losses::MotorLosses;
use nalgebra::{Matrix4, Matrix4x2};
use serde::{Deserialize, Serialize};

use super::ParamError;

/// rpm → rad/s.
const RPM_TO_RADPS: f64 = std::f64::consts::PI / 30.0;
/// rad/s → rpm.
const RADPS_TO_RPM: f64 = 30.0 / std::f64::consts::PI;

/// The base-efficiency point lies at this fraction of the maximum-efficiency
/// point's torque and of its speed (MODEL.md §5).
const BASE_POINT_FRACTION: f64 = 0.1;

/// Relative slack when checking that the maximum-efficiency point lies inside
/// the torque envelope. Data sheets print the point rounded: the small truck's
/// 305.6 Nm at 5000 rpm sits on its power hyperbola, whose exact value there
/// is 160 kW / 523.6 rad/s = 305.58 Nm. Rounding to four significant digits
/// is off by at most 5e-4 relative; 1e-3 leaves margin for that and nothing
/// more.
const ENVELOPE_ROUNDING_TOLERANCE: f64 = 1e-3;

/// The header a motor-map CSV must start with.
const MAP_HEADER: [&str; 3] = ["speed_rpm", "torque_nm", "efficiency"];

/// Data-sheet parameters of a permanent-magnet motor, as in the vehicle TOML
/// `[motor]` section (MODEL.md §5). Unchecked: [`Motor::new`] validates.
///
/// There is no `Default`: a motor is one of the named presets
/// ([`MotorParams::small_car`], [`MotorParams::small_truck`]) or given in
/// full.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorParams {
    /// Rated (continuous) mechanical power, kW. Car 80, truck 160. Checked
    /// only (no thermal derating is modelled).
    pub rated_power_kw: f64,
    /// Peak mechanical power, kW; bounds the torque above the corner speed
    /// (`T_max = P_peak/ω`), motoring and generating. Car 108, truck 160.
    pub peak_power_kw: f64,
    /// Nominal (corner) speed, rpm: end of the constant-torque range on the
    /// data sheet. Car and truck 4000. Checked only; the envelope follows from
    /// peak torque and peak power.
    pub corner_speed_rpm: f64,
    /// Maximum shaft speed, rpm; no torque beyond it. Car and truck 9000.
    pub max_speed_rpm: f64,
    /// Rated (continuous) torque, Nm. Car 191, truck 382. Checked only.
    pub rated_torque_nm: f64,
    /// Peak torque, Nm; the torque limit below the corner speed. Car 258,
    /// truck 516.
    pub peak_torque_nm: f64,
    /// Maximum efficiency (fraction, 0 < x <= 1) of the efficiency field.
    /// Car and truck 0.935.
    pub max_efficiency: f64,
    /// Speed of the maximum-efficiency point, rpm. Car 5300, truck 5000.
    pub max_efficiency_speed_rpm: f64,
    /// Torque of the maximum-efficiency point, Nm. Car 144.1, truck 305.6.
    pub max_efficiency_torque_nm: f64,
    /// Efficiency (fraction) at 10 % of the maximum-efficiency point's speed
    /// and 10 % of its torque. Car and truck 0.58.
    pub base_efficiency: f64,
    /// Optional measured efficiency map CSV (path relative to the vehicle
    /// file); loaded by the caller, not here. Default: none (the loss model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub efficiency_map_file: Option<String>,
    /// Optional loss coefficients set directly (MODEL.md §14.2, the
    /// `modern2022` component set) instead of fitted to the efficiency
    /// figures above, which then only describe the field. Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub losses: Option<MotorLosses>,
}

impl MotorParams {
    /// The small car's motor (MODEL.md §5 table).
    pub fn small_car() -> Self {
        Self {
            rated_power_kw: 80.0,
            peak_power_kw: 108.0,
            corner_speed_rpm: 4000.0,
            max_speed_rpm: 9000.0,
            rated_torque_nm: 191.0,
            peak_torque_nm: 258.0,
            max_efficiency: 0.935,
            max_efficiency_speed_rpm: 5300.0,
            max_efficiency_torque_nm: 144.1,
            base_efficiency: 0.58,
            efficiency_map_file: None,
            losses: None,
        }
    }

    /// The small truck's motor (MODEL.md §5 table). Its peak torque and peak
    /// power are inconsistent with its corner speed (516 Nm at 4000 rpm would
    /// be 216 kW): the power limit binds from 2961 rpm. The formula stands.
    pub fn small_truck() -> Self {
        Self {
            rated_power_kw: 160.0,
            peak_power_kw: 160.0,
            corner_speed_rpm: 4000.0,
            max_speed_rpm: 9000.0,
            rated_torque_nm: 382.0,
            peak_torque_nm: 516.0,
            max_efficiency: 0.935,
            max_efficiency_speed_rpm: 5000.0,
            max_efficiency_torque_nm: 305.6,
            base_efficiency: 0.58,
            efficiency_map_file: None,
            losses: None,
        }
    }
}

/// `motor.<field>` must be finite and > 0.
fn check_positive(field: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            format!("motor.{field}"),
            value,
            "finite, > 0",
        ))
    }
}

/// `motor.<field>` must be an efficiency, 0 < x <= 1.
fn check_efficiency(field: &str, value: f64) -> Result<(), ParamError> {
    // Written so that NaN fails too.
    if value > 0.0 && value <= 1.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            format!("motor.{field}"),
            value,
            "0 < x <= 1",
        ))
    }
}

/// Loss model of the efficiency field (MODEL.md §5, **Decision**):
/// `P_loss(T, ω) = k_c·T² + k_i·ω + k_w·ω³ + C_0` (copper, iron, windage,
/// constant losses), T = |torque| in Nm, ω in rad/s, P_loss in W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossModel {
    /// Copper-loss coefficient, W/(Nm)².
    pub k_c: f64,
    /// Iron-loss coefficient, W/(rad/s).
    pub k_i: f64,
    /// Windage-loss coefficient, W/(rad/s)³.
    pub k_w: f64,
    /// Constant losses, W.
    pub c_0: f64,
    /// Field weakening (MODEL.md §16.2, `modern2022b`): above this speed,
    /// rad/s, a d-axis current flows whose copper loss is
    /// `k_c·(T_fw·(1 − ω_fw/ω))²` (∞: none, every other set).
    pub fw_onset_radps: f64,
    /// T_fw: the torque-equivalent of the d-axis current far above the
    /// onset, N·m.
    pub fw_torque_nm: f64,
    /// AWD split into two equal machines (MODEL.md §16.2, `modern2022b`):
    /// the secondary is engaged where that loses less. Disengaged, the
    /// primary alone carries T at twice the copper-loss coefficient and the
    /// secondary's energised loss (half of `k_i·ω + C_0` and of the
    /// field-weakening loss) is saved: `loss + min(0, k_c·T² − ½·(k_i·ω +
    /// C_0 + P_fw))`. Only where the speed-only losses are in the road
    /// load (`k_i` is then the energised increment alone).
    pub awd_split: bool,
}

impl LossModel {
    /// Fits the four coefficients to the data sheet's two efficiency figures.
    ///
    /// With output power `P = T·ω` the efficiency is `η = P/(P + L)`,
    /// `L = P_loss(T, ω)`. Conditions, at the maximum-efficiency point
    /// (T*, ω*) and the base point (s·T*, s·ω*), s = 0.1:
    ///
    /// 1. `η(T*, ω*) = η_max` ⇔ `L(T*, ω*) = L* := T*·ω*·(1/η_max − 1)`;
    /// 2. `∂η/∂T = ω·(L − T·∂L/∂T)/(P + L)² = 0` ⇔ `L = T·∂L/∂T = 2·k_c·T²`;
    /// 3. `∂η/∂ω = T·(L − ω·∂L/∂ω)/(P + L)² = 0` ⇔
    ///    `L = ω·∂L/∂ω = k_i·ω + 3·k_w·ω³`;
    /// 4. `η(s·T*, s·ω*) = η_base` ⇔ `L(s·T*, s·ω*) = L_b := s²·T*·ω*·(1/η_base − 1)`.
    ///
    /// All four are linear in the coefficients. To keep the system well
    /// conditioned (T*² ≈ 10⁴ but ω*³ ≈ 10⁸) it is solved for the loss
    /// components at the maximum point, `a = k_c·T*²`, `b = k_i·ω*`,
    /// `c = k_w·ω*³`, `d = C_0` (all in W):
    ///
    /// ```text
    /// [  1    1    1   1 ] [a]   [ L* ]
    /// [ -1    1    1   1 ] [b] = [ 0  ]     (2): a+b+c+d = 2a
    /// [  1    0   -2   1 ] [c]   [ 0  ]     (3): a+b+c+d = b+3c
    /// [  s²   s    s³  1 ] [d]   [ L_b]
    /// ```
    ///
    /// (by hand, for s = 0.1: `a = L*/2`, `c = (L_b + 0.395·L*)/1.701`, `b = L* − 3c`,
    /// `d = 2c − L*/2`), then `k_c = a/T*²`, `k_i = b/ω*`, `k_w = c/ω*³`.
    ///
    /// With every coefficient ≥ 0, `L/P = k_c·T/ω + k_i/T + k_w·ω²/T + C_0/(T·ω)`
    /// is a sum of exponentials of linear functions of (ln T, ln ω), hence
    /// convex there: the stationary point is the field's global maximum.
    /// A negative coefficient would mean negative losses somewhere, so it is
    /// an error. All four stay ≥ 0 only for `0.03025·L* <= L_b <= 0.172·L*`
    /// (s = 0.1; `C_0` reaches 0 at the lower edge, `k_i` at the upper), i.e.
    /// base efficiencies 0.4554 … 0.8262 for η_max = 0.935; the error names
    /// `motor.base_efficiency` and the band for the given maximum.
    pub fn fit(p: &MotorParams) -> Result<LossModel, ParamError> {
        check_positive("max_efficiency_torque_nm", p.max_efficiency_torque_nm)?;
        check_positive("max_efficiency_speed_rpm", p.max_efficiency_speed_rpm)?;
        check_efficiency("max_efficiency", p.max_efficiency)?;
        check_efficiency("base_efficiency", p.base_efficiency)?;

        let t = p.max_efficiency_torque_nm;
        let w = p.max_efficiency_speed_rpm * RPM_TO_RADPS;
        let s = BASE_POINT_FRACTION;
        let p_max = t * w;
        if !(p_max.is_finite() && (t * t).is_finite() && (w * w * w).is_finite()) {
            return Err(ParamError::new(
                "motor.max_efficiency_torque_nm",
                t,
                format!("a point whose power T·ω (here {p_max} W at {w} rad/s) is finite"),
            ));
        }
        // Output power at the base point, W.
        let p_base = s * s * p_max;
        let l_max = p_max * (1.0 / p.max_efficiency - 1.0);
        let l_base = p_base * (1.0 / p.base_efficiency - 1.0);

        #[rustfmt::skip]
        let system = Matrix4::new(
             1.0, 1.0,  1.0,       1.0,
            -1.0, 1.0,  1.0,       1.0,
             1.0, 0.0, -2.0,       1.0,
             s * s, s,  s * s * s, 1.0,
        );
        // Two right-hand sides: the L* part and the response to a unit L_b.
        // The components are `z = col0 + L_b·col1`; keeping them apart lets
        // the error path say which base efficiencies would have worked.
        #[rustfmt::skip]
        let rhs = Matrix4x2::new(
            l_max, 0.0,
            0.0,   0.0,
            0.0,   0.0,
            0.0,   1.0,
        );
        // det = 2·(3s − s³ − 2) = −2·(1 − s)²·(s + 2): singular only for
        // s = 1 (base point = maximum point), so with s = 0.1 (det = −3.402)
        // this cannot fail; it stays an error, not a panic, in case the
        // base-point fraction ever becomes a parameter.
        let sol = system.lu().solve(&rhs).ok_or_else(|| {
            ParamError::new(
                "motor.base_efficiency",
                p.base_efficiency,
                "a base point that makes the loss-model fit solvable (singular system)",
            )
        })?;
        let z: [f64; 4] = std::array::from_fn(|i| sol[(i, 0)] + l_base * sol[(i, 1)]);
        let model = LossModel {
            k_c: z[0] / (t * t),
            k_i: z[1] / w,
            k_w: z[2] / (w * w * w),
            c_0: z[3],
            fw_onset_radps: f64::INFINITY,
            fw_torque_nm: 0.0,
            awd_split: false,
        };
        let coefficients = [model.k_c, model.k_i, model.k_w, model.c_0];
        if coefficients.iter().all(|k| k.is_finite() && *k >= 0.0) {
            return Ok(model);
        }

        // Band of L_b for which every component z_i = p_i + L_b·q_i >= 0.
        let mut l_lo = 0.0_f64;
        let mut l_hi = f64::INFINITY;
        let mut feasible = true;
        for i in 0..4 {
            let (pi, qi) = (sol[(i, 0)], sol[(i, 1)]);
            if qi > 0.0 {
                l_lo = l_lo.max(-pi / qi);
            } else if qi < 0.0 {
                l_hi = l_hi.min(pi / -qi);
            } else if pi < 0.0 {
                feasible = false;
            }
        }
        // η_base = P_base/(P_base + L_b) falls as L_b grows.
        let eta_hi = p_base / (p_base + l_lo);
        let eta_lo = p_base / (p_base + l_hi);
        let found = format!(
            "k_c = {} W/Nm², k_i = {} W/(rad/s), k_w = {} W/(rad/s)³, C_0 = {} W",
            model.k_c, model.k_i, model.k_w, model.c_0
        );
        if !feasible || l_lo > l_hi || eta_lo >= p.max_efficiency {
            return Err(ParamError::new(
                "motor.max_efficiency",
                p.max_efficiency,
                format!(
                    "a maximum that leaves losses to fit (< 1): no base efficiency \
                     below it gives non-negative loss coefficients; got {found}"
                ),
            ));
        }
        Err(ParamError::new(
            "motor.base_efficiency",
            p.base_efficiency,
            format!(
                "{eta_lo:.4} <= x <= {eta_hi:.4} for max_efficiency = {} at {} Nm, {} rpm \
                 (outside, a loss coefficient is negative: {found})",
                p.max_efficiency, t, p.max_efficiency_speed_rpm
            ),
        ))
    }

    /// Loss power, W, at torque magnitude `torque_nm_abs` (Nm, >= 0) and
    /// shaft speed `omega_radps` (rad/s, >= 0).
    #[inline]
    pub fn loss_w(&self, torque_nm_abs: f64, omega_radps: f64) -> f64 {
        let (t, w) = (torque_nm_abs, omega_radps);
        let l = self.k_c * t * t + self.k_i * w + self.k_w * w * w * w + self.c_0;
        let fw = if w > self.fw_onset_radps {
            self.field_weakening_w(w)
        } else {
            return if self.awd_split {
                l + self.awd_saving_w(t, w, 0.0)
            } else {
                l
            };
        };
        if self.awd_split {
            l + fw + self.awd_saving_w(t, w, fw)
        } else {
            l + fw
        }
    }

    /// The AWD split's change of the loss (≤ 0) at torque `t`, speed `w`
    /// and field-weakening loss `fw` (see [`LossModel::awd_split`]).
    #[inline]
    pub fn awd_saving_w(&self, t: f64, w: f64, fw: f64) -> f64 {
        (self.k_c * t * t - 0.5 * (self.k_i * w + self.c_0 + fw)).min(0.0)
    }

    /// Whether the AWD split runs the primary alone at `t`, `w` (the
    /// secondary disengaged).
    #[inline]
    pub fn awd_disengaged(&self, t: f64, w: f64) -> bool {
        let fw = if w > self.fw_onset_radps {
            self.field_weakening_w(w)
        } else {
            0.0
        };
        self.awd_split && self.awd_saving_w(t, w, fw) < 0.0
    }

    /// The field-weakening copper loss at `omega_radps` above the onset, W:
    /// `k_c·(T_fw·(1 − ω_fw/ω))²`.
    #[inline]
    pub fn field_weakening_w(&self, omega_radps: f64) -> f64 {
        let x = self.fw_torque_nm * (1.0 - self.fw_onset_radps / omega_radps);
        self.k_c * x * x
    }

    /// `d/dω` of [`LossModel::field_weakening_w`] (0 at and below the onset).
    #[inline]
    pub fn field_weakening_slope(&self, omega_radps: f64) -> f64 {
        if omega_radps > self.fw_onset_radps {
            let r = self.fw_onset_radps / omega_radps;
            2.0 * self.k_c * self.fw_torque_nm * self.fw_torque_nm * (1.0 - r) * r / omega_radps
        } else {
            0.0
        }
    }
}

/// A measured efficiency map: efficiency over a rectangular grid of shaft
/// speed (rpm) × torque magnitude (Nm), bilinearly interpolated, clamped to
/// the grid's edges outside it. The same map serves motoring and generating.
///
/// Invariants (established by [`MotorMap::from_csv_str`]): both axes strictly
/// increasing with at least 2 values; every efficiency in (0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct MotorMap {
    /// Grid speeds, rpm, strictly increasing, >= 2 values.
    speeds_rpm: Vec<f64>,
    /// Grid torques, Nm, strictly increasing, >= 2 values.
    torques_nm: Vec<f64>,
    /// Efficiencies, speed-major: `[i_speed * torques_nm.len() + i_torque]`.
    efficiency: Vec<f64>,
}

/// Why a motor-map CSV was rejected: `file:line: field: message`, as every
/// input file ([`crate::csv`]); a grid that is incomplete or too small is
/// reported at the header's line, field `rows`.
pub type MotorMapError = crate::csv::CsvError;

/// One parsed CSV row: speed, torque, efficiency, line number.
struct MapRow {
    speed_rpm: f64,
    torque_nm: f64,
    efficiency: f64,
    line: usize,
}

/// Sorted distinct values of one column.
fn axis_values(rows: &[MapRow], value: impl Fn(&MapRow) -> f64) -> Vec<f64> {
    let mut axis: Vec<f64> = rows.iter().map(value).collect();
    axis.sort_by(f64::total_cmp);
    // `==` merges -0 and 0, which `total_cmp` keeps apart.
    axis.dedup();
    axis
}

/// Index of `x` in a sorted axis that contains it.
fn axis_index(axis: &[f64], x: f64) -> usize {
    axis.partition_point(|&a| a < x)
}

/// Interval `i` (so that `axis[i] <= x <= axis[i + 1]`) and fraction within it
/// for `x` clamped to the axis. `axis` has >= 2 strictly increasing values.
#[inline]
fn bracket(axis: &[f64], x: f64) -> (usize, f64) {
    let last = axis.len() - 1;
    let x = x.clamp(axis[0], axis[last]);
    let i = axis
        .partition_point(|&a| a <= x)
        .saturating_sub(1)
        .min(last - 1);
    (i, (x - axis[i]) / (axis[i + 1] - axis[i]))
}

impl MotorMap {
    /// Parses a map CSV: header `speed_rpm,torque_nm,efficiency`, then one
    /// row per grid point, in any order; every speed × every torque exactly
    /// once. Speeds and torques finite and >= 0 (torque is a magnitude: the
    /// map serves both modes), efficiencies in (0, 1]. Blank lines and
    /// surrounding spaces are ignored. `source_name` (e.g. the file path)
    /// only labels errors.
    pub fn from_csv_str(text: &str, source_name: &str) -> Result<MotorMap, MotorMapError> {
        let csv = crate::csv::Csv::with_header(text, source_name, &MAP_HEADER)?;
        let mut rows = Vec::with_capacity(csv.len());
        for row in csv.rows() {
            rows.push(MapRow {
                speed_rpm: row.number_in(0, |v| v >= 0.0, "finite, >= 0")?,
                torque_nm: row.number_in(1, |v| v >= 0.0, "finite, >= 0")?,
                efficiency: row.number_in(2, |v| v > 0.0 && v <= 1.0, "0 < x <= 1")?,
                line: row.line(),
            });
        }

        let speeds_rpm = axis_values(&rows, |r| r.speed_rpm);
        let torques_nm = axis_values(&rows, |r| r.torque_nm);
        for (axis, values) in [("speed_rpm", &speeds_rpm), ("torque_nm", &torques_nm)] {
            if values.len() < 2 {
                return Err(csv.file_error(format!(
                    "{} distinct {axis} value(s); at least 2 needed for bilinear interpolation \
                     (a grid of at least 2 speeds × 2 torques)",
                    values.len()
                )));
            }
        }

        let n_torques = torques_nm.len();
        let n_points = speeds_rpm.len() * n_torques;
        let mut efficiency = vec![f64::NAN; n_points];
        // 0 = not yet seen; real line numbers start at 1.
        let mut line_of = vec![0_usize; n_points];
        for row in &rows {
            // Both axes were built from these very rows, so each index is in
            // range and names the row's own value.
            let k = axis_index(&speeds_rpm, row.speed_rpm) * n_torques
                + axis_index(&torques_nm, row.torque_nm);
            if line_of[k] != 0 {
                return Err(csv.error(
                    row.line,
                    "row",
                    format!(
                        "point speed_rpm = {}, torque_nm = {} already given on line {}; each \
                         grid point exactly once",
                        row.speed_rpm, row.torque_nm, line_of[k]
                    ),
                ));
            }
            line_of[k] = row.line;
            efficiency[k] = row.efficiency;
        }
        if let Some(k) = line_of.iter().position(|&l| l == 0) {
            return Err(csv.file_error(format!(
                "grid not rectangular: no point at speed_rpm = {}, torque_nm = {}; every speed \
                 needs every torque",
                speeds_rpm[k / n_torques],
                torques_nm[k % n_torques]
            )));
        }

        Ok(MotorMap {
            speeds_rpm,
            torques_nm,
            efficiency,
        })
    }

    /// Grid speeds, rpm, strictly increasing.
    pub fn speeds_rpm(&self) -> &[f64] {
        &self.speeds_rpm
    }

    /// Grid torques, Nm, strictly increasing.
    pub fn torques_nm(&self) -> &[f64] {
        &self.torques_nm
    }

    /// Efficiency (fraction, in (0, 1]) at torque magnitude `torque_nm_abs`
    /// (Nm) and `speed_rpm`: bilinear in the enclosing grid cell, each input
    /// clamped to its axis first (so the edge values hold outside the grid).
    #[inline]
    pub fn efficiency(&self, torque_nm_abs: f64, speed_rpm: f64) -> f64 {
        let (i, fs) = bracket(&self.speeds_rpm, speed_rpm);
        let (j, ft) = bracket(&self.torques_nm, torque_nm_abs);
        let row = self.torques_nm.len();
        let e = &self.efficiency;
        let low = e[i * row + j] + (e[i * row + j + 1] - e[i * row + j]) * ft;
        let high = e[(i + 1) * row + j] + (e[(i + 1) * row + j + 1] - e[(i + 1) * row + j]) * ft;
        low + (high - low) * fs
    }
}

/// Which efficiency field a [`Motor`] uses.
#[derive(Debug, Clone, PartialEq)]
pub enum Efficiency {
    /// The fitted loss model (the default, MODEL.md §5 **Decision**).
    LossModel(LossModel),
    /// A measured map that replaces the loss model.
    Map(MotorMap),
}

/// The validated motor, ready for the step loop (no allocation, no errors in
/// the hot path). Immutable; the motor has no state.
#[derive(Debug, Clone, PartialEq)]
pub struct Motor {
    params: MotorParams,
    efficiency: Efficiency,
    /// Peak torque, Nm.
    peak_torque_nm: f64,
    /// Peak power, W.
    peak_power_w: f64,
    /// Maximum speed, rad/s.
    max_speed_radps: f64,
}

impl Motor {
    /// Validates the params and builds the motor.
    ///
    /// Each bad value gives a [`ParamError`] with field path
    /// `motor.<field>`, the value and the allowed range: powers, torques and
    /// speeds finite and > 0; peak >= rated (power and torque); corner speed
    /// < maximum speed; efficiencies in (0, 1]; base efficiency < maximum
    /// efficiency; the maximum-efficiency point inside the torque envelope
    /// (ω* <= maximum speed, T* <= T_max(ω*), the latter with 0.1 % slack for
    /// the data sheet's rounding). Then fits the loss model
    /// ([`LossModel::fit`]), or uses `map` when given.
    ///
    /// **Decision:** params that name an `efficiency_map_file` but come
    /// without `map` are an error (the caller forgot to load it), rather than
    /// falling back silently to the loss model.
    pub fn new(p: &MotorParams, map: Option<MotorMap>) -> Result<Motor, ParamError> {
        for (field, value) in [
            ("rated_power_kw", p.rated_power_kw),
            ("peak_power_kw", p.peak_power_kw),
            ("corner_speed_rpm", p.corner_speed_rpm),
            ("max_speed_rpm", p.max_speed_rpm),
            ("rated_torque_nm", p.rated_torque_nm),
            ("peak_torque_nm", p.peak_torque_nm),
            ("max_efficiency_speed_rpm", p.max_efficiency_speed_rpm),
            ("max_efficiency_torque_nm", p.max_efficiency_torque_nm),
        ] {
            check_positive(field, value)?;
        }
        if p.peak_power_kw < p.rated_power_kw {
            return Err(ParamError::new(
                "motor.peak_power_kw",
                p.peak_power_kw,
                format!(">= rated_power_kw = {}", p.rated_power_kw),
            ));
        }
        if p.peak_torque_nm < p.rated_torque_nm {
            return Err(ParamError::new(
                "motor.peak_torque_nm",
                p.peak_torque_nm,
                format!(">= rated_torque_nm = {}", p.rated_torque_nm),
            ));
        }
        if p.corner_speed_rpm >= p.max_speed_rpm {
            return Err(ParamError::new(
                "motor.corner_speed_rpm",
                p.corner_speed_rpm,
                format!("< max_speed_rpm = {}", p.max_speed_rpm),
            ));
        }
        check_efficiency("max_efficiency", p.max_efficiency)?;
        check_efficiency("base_efficiency", p.base_efficiency)?;
        if p.base_efficiency >= p.max_efficiency {
            return Err(ParamError::new(
                "motor.base_efficiency",
                p.base_efficiency,
                format!("< max_efficiency = {}", p.max_efficiency),
            ));
        }
        if p.max_efficiency_speed_rpm > p.max_speed_rpm {
            return Err(ParamError::new(
                "motor.max_efficiency_speed_rpm",
                p.max_efficiency_speed_rpm,
                format!("<= max_speed_rpm = {}", p.max_speed_rpm),
            ));
        }

        let peak_torque_nm = p.peak_torque_nm;
        let peak_power_w = p.peak_power_kw * 1e3;
        let max_speed_radps = p.max_speed_rpm * RPM_TO_RADPS;
        let omega_star = p.max_efficiency_speed_rpm * RPM_TO_RADPS;
        let envelope_nm = peak_torque_nm.min(peak_power_w / omega_star);
        if p.max_efficiency_torque_nm > envelope_nm * (1.0 + ENVELOPE_ROUNDING_TOLERANCE) {
            return Err(ParamError::new(
                "motor.max_efficiency_torque_nm",
                p.max_efficiency_torque_nm,
                format!(
                    "<= T_max({} rpm) = min(peak_torque_nm, peak_power_kw/ω) = {envelope_nm:.2} Nm \
                     (+0.1 % for rounding)",
                    p.max_efficiency_speed_rpm
                ),
            ));
        }

        let efficiency = match (map, &p.efficiency_map_file) {
            (Some(map), _) => Efficiency::Map(map),
            (None, Some(file)) => {
                return Err(ParamError::new(
                    "motor.efficiency_map_file",
                    file,
                    "a map the caller has loaded and passed to Motor::new",
                ))
            }
            (None, None) => Efficiency::LossModel(match &p.losses {
                Some(l) => l.loss_model()?,
                None => LossModel::fit(p)?,
            }),
        };

        Ok(Motor {
            params: p.clone(),
            efficiency,
            peak_torque_nm,
            peak_power_w,
            max_speed_radps,
        })
    }

    /// The data sheet this motor was built from.
    pub fn params(&self) -> &MotorParams {
        &self.params
    }

    /// The efficiency field in use (fitted loss model or measured map).
    pub fn efficiency_model(&self) -> &Efficiency {
        &self.efficiency
    }

    /// Maximum shaft speed, rad/s.
    #[inline]
    pub fn max_speed_radps(&self) -> f64 {
        self.max_speed_radps
    }

    /// Torque limit, Nm, at shaft speed `omega_radps` (>= 0):
    /// `T_max(ω) = min(T_peak, P_peak/ω)` for 0 <= ω <= ω_max, 0 beyond ω_max.
    /// The same limit holds in generator mode (for |torque|).
    #[inline]
    pub fn max_torque_nm(&self, omega_radps: f64) -> f64 {
        if omega_radps > self.max_speed_radps {
            0.0
        } else {
            // At ω = 0 the quotient is +inf and the peak torque wins.
            self.peak_torque_nm.min(self.peak_power_w / omega_radps)
        }
    }

    /// Electrical power, W, for shaft torque `torque_nm` (signed: > 0
    /// motoring, < 0 generating) at `omega_radps` >= 0.
    ///
    /// Loss model: `P_el = T·ω + P_loss(|T|, ω)` in both modes (generating,
    /// the losses reduce what comes back, and may exceed it); zero torque
    /// gives 0 (de-energised). Map: motoring `P_el = T·ω/η`, generating
    /// `P_el = T·ω·η`. The caller keeps the torque within
    /// [`Motor::max_torque_nm`].
    #[inline]
    pub fn electrical_power_w(&self, torque_nm: f64, omega_radps: f64) -> f64 {
        let p_shaft = torque_nm * omega_radps;
        match &self.efficiency {
            Efficiency::LossModel(losses) => {
                if torque_nm == 0.0 {
                    0.0
                } else {
                    p_shaft + losses.loss_w(torque_nm.abs(), omega_radps)
                }
            }
            Efficiency::Map(map) => {
                let eta = map.efficiency(torque_nm.abs(), omega_radps * RADPS_TO_RPM);
                if torque_nm >= 0.0 {
                    p_shaft / eta
                } else {
                    p_shaft * eta
                }
            }
        }
    }

    /// Efficiency for reporting (fraction): motoring `T·ω/P_el`, generating
    /// `P_el/(T·ω)`; 0 where undefined (zero torque or speed, or generating
    /// where the losses exceed |T·ω| so that nothing comes back).
    #[inline]
    pub fn efficiency(&self, torque_nm: f64, omega_radps: f64) -> f64 {
        let p_shaft = torque_nm * omega_radps;
        let p_el = self.electrical_power_w(torque_nm, omega_radps);
        if torque_nm > 0.0 && p_el > 0.0 {
            p_shaft / p_el
        } else if torque_nm < 0.0 && p_el < 0.0 {
            // p_el < 0 implies p_shaft < p_el < 0, so no division by zero.
            p_el / p_shaft
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::{assert_abs_diff_eq, assert_relative_eq};
    use proptest::prelude::*;

    fn car() -> Motor {
        Motor::new(&MotorParams::small_car(), None).expect("car preset is valid")
    }

    fn truck() -> Motor {
        Motor::new(&MotorParams::small_truck(), None).expect("truck preset is valid")
    }

    fn rpm(speed_rpm: f64) -> f64 {
        speed_rpm * RPM_TO_RADPS
    }

    /// Efficiency straight from the loss model: η = Tω/(Tω + L).
    fn eta(m: &LossModel, torque_nm: f64, omega_radps: f64) -> f64 {
        let p = torque_nm * omega_radps;
        p / (p + m.loss_w(torque_nm, omega_radps))
    }

    /// The fitting points of a preset: (T*, ω*, η_max, η_base).
    fn fitting_points(p: &MotorParams) -> (f64, f64, f64, f64) {
        (
            p.max_efficiency_torque_nm,
            rpm(p.max_efficiency_speed_rpm),
            p.max_efficiency,
            p.base_efficiency,
        )
    }

    fn presets() -> [MotorParams; 2] {
        [MotorParams::small_car(), MotorParams::small_truck()]
    }

    #[test]
    fn fit_matches_hand_solved_closed_form() {
        // Elimination by hand (see LossModel::fit): a = L*/2,
        // c = (L_b + 0.395 L*)/1.701, b = L* - 3c, d = 2c - L*/2.
        for p in presets() {
            let (t, w, eta_max, eta_base) = fitting_points(&p);
            let l_max = t * w * (1.0 / eta_max - 1.0);
            let l_base = 0.01 * t * w * (1.0 / eta_base - 1.0);
            let c = (l_base + 0.395 * l_max) / 1.701;
            let m = LossModel::fit(&p).unwrap();
            assert_relative_eq!(m.k_c, l_max / 2.0 / (t * t), max_relative = 1e-12);
            assert_relative_eq!(m.k_i, (l_max - 3.0 * c) / w, max_relative = 1e-12);
            assert_relative_eq!(m.k_w, c / (w * w * w), max_relative = 1e-12);
            assert_relative_eq!(m.c_0, 2.0 * c - l_max / 2.0, max_relative = 1e-12);
        }
    }

    #[test]
    fn fitted_coefficients_of_presets_are_physical() {
        let car = LossModel::fit(&MotorParams::small_car()).unwrap();
        assert_relative_eq!(car.k_c, 0.133_878_937, max_relative = 1e-8);
        assert_relative_eq!(car.k_i, 1.198_505_354, max_relative = 1e-8);
        assert_relative_eq!(car.k_w, 9.543_245_386e-6, max_relative = 1e-8);
        assert_relative_eq!(car.c_0, 483.198_171_8, max_relative = 1e-8);
        let truck = LossModel::fit(&MotorParams::small_truck()).unwrap();
        assert_relative_eq!(truck.k_c, 0.059_554_835, max_relative = 1e-8);
        assert_relative_eq!(truck.k_i, 2.541_729_605, max_relative = 1e-8);
        assert_relative_eq!(truck.k_w, 2.274_035_240e-5, max_relative = 1e-8);
        assert_relative_eq!(truck.c_0, 966.737_992_0, max_relative = 1e-8);
    }

    #[test]
    fn model_reproduces_its_fitting_points() {
        for p in presets() {
            let (t, w, eta_max, eta_base) = fitting_points(&p);
            let m = LossModel::fit(&p).unwrap();
            assert_abs_diff_eq!(eta(&m, t, w), 0.935, epsilon = 1e-9);
            assert_abs_diff_eq!(eta(&m, 0.1 * t, 0.1 * w), 0.58, epsilon = 1e-9);
            assert_abs_diff_eq!(eta(&m, t, w), eta_max, epsilon = 1e-9);
            assert_abs_diff_eq!(eta(&m, 0.1 * t, 0.1 * w), eta_base, epsilon = 1e-9);
            // The same through the motor's reporting path.
            let motor = Motor::new(&p, None).unwrap();
            assert_abs_diff_eq!(motor.efficiency(t, w), 0.935, epsilon = 1e-9);
            assert_abs_diff_eq!(motor.efficiency(0.1 * t, 0.1 * w), 0.58, epsilon = 1e-9);
        }
    }

    #[test]
    fn efficiency_gradient_vanishes_at_maximum() {
        // Central differences with a relative step h; derivatives scaled to
        // dη/d(ln x) so both axes compare. Truncation error ~ h² ≈ 1e-8.
        let h = 1e-4;
        for p in presets() {
            let (t, w, _, _) = fitting_points(&p);
            let m = LossModel::fit(&p).unwrap();
            let d_t = |t: f64, w: f64| {
                (eta(&m, t * (1.0 + h), w) - eta(&m, t * (1.0 - h), w)) / (2.0 * h)
            };
            let d_w = |t: f64, w: f64| {
                (eta(&m, t, w * (1.0 + h)) - eta(&m, t, w * (1.0 - h))) / (2.0 * h)
            };
            assert_abs_diff_eq!(d_t(t, w), 0.0, epsilon = 1e-7);
            assert_abs_diff_eq!(d_w(t, w), 0.0, epsilon = 1e-7);
            // The check can see a gradient: 20 % off the point it is ~1e-2.
            assert!(d_t(1.2 * t, w).abs() > 1e-3);
            assert!(d_w(t, 1.2 * w).abs() > 1e-3);
        }
        let car = LossModel::fit(&MotorParams::small_car()).unwrap();
        let (t, w) = (144.1, rpm(5300.0));
        let d_t =
            (eta(&car, 1.2 * t * (1.0 + h), w) - eta(&car, 1.2 * t * (1.0 - h), w)) / (2.0 * h);
        assert_abs_diff_eq!(d_t, -0.011_118, epsilon = 1e-5);
    }

    #[test]
    fn efficiency_is_lower_around_the_maximum() {
        for p in presets() {
            let (t, w, eta_max, _) = fitting_points(&p);
            let m = LossModel::fit(&p).unwrap();
            for r in [0.02, 0.1, 0.5] {
                for k in 0..24 {
                    let phi = f64::from(k) * std::f64::consts::TAU / 24.0;
                    let (tk, wk) = (t * (1.0 + r * phi.cos()), w * (1.0 + r * phi.sin()));
                    let e = eta(&m, tk, wk);
                    assert!(
                        e < eta_max - 1e-6,
                        "η({tk}, {wk}) = {e} not below {eta_max}"
                    );
                }
            }
        }
    }

    #[test]
    fn maximum_is_global_over_the_envelope() {
        for p in presets() {
            let motor = Motor::new(&p, None).unwrap();
            for i in 1..=90 {
                let w = motor.max_speed_radps() * f64::from(i) / 90.0;
                for j in 1..=50 {
                    let t = motor.max_torque_nm(w) * f64::from(j) / 50.0;
                    assert!(motor.efficiency(t, w) <= p.max_efficiency + 1e-12);
                    assert!(motor.efficiency(-t, w) <= p.max_efficiency + 1e-12);
                }
            }
        }
    }

    #[test]
    fn car_torque_envelope() {
        let m = car();
        assert_relative_eq!(m.max_speed_radps(), 9000.0 * std::f64::consts::PI / 30.0);
        assert_abs_diff_eq!(m.max_torque_nm(0.0), 258.0);
        assert_abs_diff_eq!(m.max_torque_nm(rpm(2000.0)), 258.0);
        assert_relative_eq!(m.max_torque_nm(rpm(6000.0)), 108_000.0 / rpm(6000.0));
        assert_abs_diff_eq!(m.max_torque_nm(rpm(6000.0)), 171.887, epsilon = 1e-3);
        assert_abs_diff_eq!(m.max_torque_nm(rpm(9000.0)), 114.592, epsilon = 1e-3);
        assert_eq!(m.max_torque_nm(rpm(9000.01)), 0.0);
        assert_eq!(m.max_torque_nm(rpm(12_000.0)), 0.0);
    }

    #[test]
    fn truck_power_limit_binds_from_2961_rpm() {
        let m = truck();
        let corner_radps = 160_000.0 / 516.0;
        assert_abs_diff_eq!(corner_radps / RPM_TO_RADPS, 2961.02, epsilon = 0.01);
        assert_abs_diff_eq!(m.max_torque_nm(rpm(2960.0)), 516.0);
        assert_relative_eq!(m.max_torque_nm(corner_radps), 516.0, max_relative = 1e-12);
        assert_relative_eq!(m.max_torque_nm(rpm(2962.0)), 160_000.0 / rpm(2962.0));
        assert!(m.max_torque_nm(rpm(2962.0)) < 516.0);
        // At 4000 rpm (the data sheet's corner) the power limit, not 516 Nm.
        assert_abs_diff_eq!(m.max_torque_nm(rpm(4000.0)), 381.97, epsilon = 0.01);
    }

    #[test]
    fn truck_maximum_point_sits_on_the_power_limit_within_rounding() {
        // 305.6 Nm printed; the envelope at 5000 rpm is 305.577 Nm.
        let exact = 160_000.0 / rpm(5000.0);
        assert_abs_diff_eq!(exact, 305.577, epsilon = 1e-3);
        assert!(MotorParams::small_truck().max_efficiency_torque_nm > exact);
        assert!(Motor::new(&MotorParams::small_truck(), None).is_ok());
        // Beyond the 0.1 % slack it is rejected.
        let mut p = MotorParams::small_truck();
        p.max_efficiency_torque_nm = 306.0;
        let e = Motor::new(&p, None).unwrap_err();
        assert_eq!(e.field, "motor.max_efficiency_torque_nm");
        assert!(e.allowed.contains("305.58 Nm"), "{e}");
    }

    #[test]
    fn generator_mode_returns_less_than_shaft_power() {
        let m = car();
        let w = rpm(3000.0);
        let Efficiency::LossModel(losses) = m.efficiency_model() else {
            panic!("preset uses the loss model");
        };
        let p_el = m.electrical_power_w(-100.0, w);
        assert_relative_eq!(
            p_el,
            -100.0 * w + losses.loss_w(100.0, w),
            max_relative = 1e-15
        );
        assert_abs_diff_eq!(p_el, -28_921.517, epsilon = 1e-3);
        assert!(p_el > -100.0 * w);
        assert_abs_diff_eq!(
            m.efficiency(-100.0, w),
            p_el / (-100.0 * w),
            epsilon = 1e-15
        );
        // Motoring at the same point costs shaft power plus the same losses.
        assert_relative_eq!(
            m.electrical_power_w(100.0, w),
            100.0 * w + losses.loss_w(100.0, w),
            max_relative = 1e-15
        );
    }

    #[test]
    fn light_slow_braking_draws_power_and_reports_zero_efficiency() {
        // -5 Nm at 500 rpm: |Tω| = 261.8 W < losses 550.6 W.
        let m = car();
        let p_el = m.electrical_power_w(-5.0, rpm(500.0));
        assert_abs_diff_eq!(p_el, 288.869, epsilon = 1e-3);
        assert_eq!(m.efficiency(-5.0, rpm(500.0)), 0.0);
    }

    #[test]
    fn zero_torque_is_de_energised() {
        let map = MotorMap::from_csv_str(GRID, "grid.csv").unwrap();
        for m in [
            car(),
            truck(),
            Motor::new(&MotorParams::small_car(), Some(map)).unwrap(),
        ] {
            for w in [0.0, rpm(1000.0), rpm(9000.0)] {
                assert_eq!(m.electrical_power_w(0.0, w), 0.0);
                assert_eq!(m.electrical_power_w(-0.0, w), 0.0);
                assert_eq!(m.efficiency(0.0, w), 0.0);
            }
        }
        // Standstill with torque: losses only, nothing delivered.
        let c = car();
        assert_abs_diff_eq!(
            c.electrical_power_w(100.0, 0.0),
            0.133_878_937 * 1e4 + 483.198_172,
            epsilon = 1e-3
        );
        assert_eq!(c.efficiency(100.0, 0.0), 0.0);
    }

    /// Speeds 0/1000/3000 rpm × torques 0/100 Nm, rows shuffled, with
    /// padding and a blank line.
    const GRID: &str = "speed_rpm, torque_nm, efficiency\n\
                        1000,100,0.9\n\
                        0,0,0.5\n\
                        \n\
                        3000 , 0 , 0.8\n\
                        0,100,0.7\n\
                        3000,100,0.95\n\
                        1000,0,0.6\n";

    #[test]
    fn map_parses_grid() {
        let map = MotorMap::from_csv_str(GRID, "grid.csv").unwrap();
        assert_eq!(map.speeds_rpm(), [0.0, 1000.0, 3000.0]);
        assert_eq!(map.torques_nm(), [0.0, 100.0]);
    }

    #[test]
    fn map_interpolates_bilinearly() {
        let map = MotorMap::from_csv_str(GRID, "grid.csv").unwrap();
        // Grid points exactly.
        assert_abs_diff_eq!(map.efficiency(100.0, 1000.0), 0.9, epsilon = 1e-15);
        assert_abs_diff_eq!(map.efficiency(0.0, 3000.0), 0.8, epsilon = 1e-15);
        // (25 Nm, 500 rpm): 0.5 + 0.25·0.2 = 0.55 and 0.6 + 0.25·0.3 = 0.675,
        // halfway: 0.6125.
        assert_abs_diff_eq!(map.efficiency(25.0, 500.0), 0.6125, epsilon = 1e-15);
        // (50 Nm, 2000 rpm): 0.75 and 0.875, halfway: 0.8125.
        assert_abs_diff_eq!(map.efficiency(50.0, 2000.0), 0.8125, epsilon = 1e-15);
        // Clamped: above both axes, the corner; beyond the speeds at 50 Nm,
        // the 3000 rpm edge (0.8 + 0.5·0.15).
        assert_abs_diff_eq!(map.efficiency(500.0, 10_000.0), 0.95, epsilon = 1e-15);
        assert_abs_diff_eq!(map.efficiency(50.0, 4000.0), 0.875, epsilon = 1e-15);
        assert_abs_diff_eq!(map.efficiency(50.0, -10.0), 0.6, epsilon = 1e-15);
    }

    #[test]
    fn motor_with_map_uses_it_in_both_modes() {
        let map = MotorMap::from_csv_str(GRID, "grid.csv").unwrap();
        let m = Motor::new(&MotorParams::small_car(), Some(map)).unwrap();
        let w = rpm(2000.0);
        assert_relative_eq!(
            m.electrical_power_w(50.0, w),
            50.0 * w / 0.8125,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            m.electrical_power_w(-50.0, w),
            -50.0 * w * 0.8125,
            max_relative = 1e-14
        );
        assert_relative_eq!(m.efficiency(50.0, w), 0.8125, max_relative = 1e-14);
        assert_relative_eq!(m.efficiency(-50.0, w), 0.8125, max_relative = 1e-14);
        assert_eq!(m.efficiency(50.0, 0.0), 0.0);
        // A map given with a file name is fine too (the caller loaded it).
        let mut p = MotorParams::small_car();
        p.efficiency_map_file = Some("maps/car.csv".into());
        let map = MotorMap::from_csv_str(GRID, "maps/car.csv").unwrap();
        assert!(matches!(
            Motor::new(&p, Some(map)).unwrap().efficiency_model(),
            Efficiency::Map(_)
        ));
    }

    #[test]
    fn map_errors_name_source_line_and_field() {
        let err = |text: &str| {
            MotorMap::from_csv_str(text, "m.csv")
                .unwrap_err()
                .to_string()
        };
        let h = "speed_rpm,torque_nm,efficiency\n";

        assert_eq!(err(""), "m.csv:1: header: the file is empty");
        assert_eq!(err("\n  \n"), "m.csv:1: header: the file is empty");
        assert_eq!(
            err("\nspeed,torque_nm,efficiency\n0,0,0.5\n"),
            "m.csv:2: header: `speed,torque_nm,efficiency` is not allowed; expected \
             `speed_rpm,torque_nm,efficiency`"
        );
        assert!(err("speed_rpm,torque_nm\n").starts_with("m.csv:1: header:"));
        assert!(err(&format!("{h}0,0,0.5\n0,1\n")).starts_with("m.csv:3: row: 2 field(s)"));
        assert!(err(&format!("{h}0,0,0.5,1\n")).starts_with("m.csv:2: row: 4 field(s)"));
        assert_eq!(
            err(&format!("{h}0,x,0.5\n")),
            "m.csv:2: torque_nm: `x` is not a number (allowed: finite, >= 0)"
        );
        assert!(err(&format!("{h}0,0,\n")).starts_with("m.csv:2: efficiency: `` is not"));
        for (text, want) in [
            (
                "0,0,0.5\n0,10,1.2\n",
                "m.csv:3: efficiency: 1.2 is not allowed (allowed: 0 < x <= 1)",
            ),
            (
                "0,0,0\n",
                "m.csv:2: efficiency: 0 is not allowed (allowed: 0 < x <= 1)",
            ),
            (
                "0,0,NaN\n",
                "m.csv:2: efficiency: `NaN` is not a finite number (allowed: 0 < x <= 1)",
            ),
            (
                "-1,0,0.5\n",
                "m.csv:2: speed_rpm: -1 is not allowed (allowed: finite, >= 0)",
            ),
            (
                "inf,0,0.5\n",
                "m.csv:2: speed_rpm: `inf` is not a finite number (allowed: finite, >= 0)",
            ),
            (
                "0,-5,0.5\n",
                "m.csv:2: torque_nm: -5 is not allowed (allowed: finite, >= 0)",
            ),
        ] {
            assert_eq!(err(&format!("{h}{text}")), want);
        }
        assert_eq!(
            err(&format!("{h}0,0,0.5\n0,1,0.5\n1,0,0.5\n1,1,0.5\n0,1,0.6\n")),
            "m.csv:6: row: point speed_rpm = 0, torque_nm = 1 already given on line 3; each \
             grid point exactly once"
        );
        assert_eq!(
            err(&format!("{h}0,0,0.5\n0,1,0.5\n1,0,0.5\n")),
            "m.csv:1: rows: grid not rectangular: no point at speed_rpm = 1, torque_nm = 1; \
             every speed needs every torque"
        );
        assert!(err(&format!("{h}0,0,0.5\n0,1,0.5\n"))
            .starts_with("m.csv:1: rows: 1 distinct speed_rpm"));
        assert!(err(&format!("{h}0,0,0.5\n1,0,0.5\n"))
            .starts_with("m.csv:1: rows: 1 distinct torque_nm"));
        assert!(err(h).starts_with("m.csv:1: rows: 0 distinct speed_rpm"));
    }

    #[test]
    fn validation_rejects_each_bad_value_with_its_field() {
        type Case = (&'static str, fn(&mut MotorParams));
        let cases: [Case; 23] = [
            ("rated_power_kw", |p| p.rated_power_kw = 0.0),
            ("rated_power_kw", |p| p.rated_power_kw = f64::NAN),
            ("peak_power_kw", |p| p.peak_power_kw = -1.0),
            ("peak_power_kw", |p| p.peak_power_kw = 70.0),
            ("corner_speed_rpm", |p| p.corner_speed_rpm = f64::NAN),
            ("corner_speed_rpm", |p| p.corner_speed_rpm = 9000.0),
            ("max_speed_rpm", |p| p.max_speed_rpm = f64::INFINITY),
            ("rated_torque_nm", |p| p.rated_torque_nm = 0.0),
            ("peak_torque_nm", |p| p.peak_torque_nm = -5.0),
            ("peak_torque_nm", |p| p.peak_torque_nm = 190.0),
            ("max_efficiency_speed_rpm", |p| {
                p.max_efficiency_speed_rpm = 0.0
            }),
            ("max_efficiency_speed_rpm", |p| {
                p.max_efficiency_speed_rpm = 9500.0
            }),
            ("max_efficiency_torque_nm", |p| {
                p.max_efficiency_torque_nm = f64::NAN
            }),
            ("max_efficiency_torque_nm", |p| {
                p.max_efficiency_torque_nm = 200.0
            }),
            ("max_efficiency", |p| p.max_efficiency = 0.0),
            ("max_efficiency", |p| p.max_efficiency = 1.01),
            ("max_efficiency", |p| p.max_efficiency = 1.0),
            ("base_efficiency", |p| p.base_efficiency = 0.0),
            ("base_efficiency", |p| p.base_efficiency = f64::NAN),
            ("base_efficiency", |p| p.base_efficiency = 0.935),
            ("base_efficiency", |p| p.base_efficiency = 0.9),
            ("base_efficiency", |p| p.base_efficiency = 0.3),
            ("efficiency_map_file", |p| {
                p.efficiency_map_file = Some("car.csv".into())
            }),
        ];
        for (field, spoil) in cases {
            let mut p = MotorParams::small_car();
            spoil(&mut p);
            let e = Motor::new(&p, None).unwrap_err();
            assert_eq!(e.field, format!("motor.{field}"), "{e}");
            assert!(
                e.to_string().starts_with(&format!("motor.{field} = ")),
                "{e}"
            );
            assert!(!e.allowed.is_empty());
        }
    }

    #[test]
    fn validation_messages_state_the_allowed_range() {
        let with = |spoil: fn(&mut MotorParams)| {
            let mut p = MotorParams::small_car();
            spoil(&mut p);
            Motor::new(&p, None).unwrap_err().to_string()
        };
        assert_eq!(
            with(|p| p.peak_power_kw = 70.0),
            "motor.peak_power_kw = 70 is not allowed (allowed: >= rated_power_kw = 80)"
        );
        assert_eq!(
            with(|p| p.corner_speed_rpm = 9000.0),
            "motor.corner_speed_rpm = 9000 is not allowed (allowed: < max_speed_rpm = 9000)"
        );
        assert_eq!(
            with(|p| p.max_efficiency = 1.01),
            "motor.max_efficiency = 1.01 is not allowed (allowed: 0 < x <= 1)"
        );
        assert!(with(|p| p.max_efficiency_torque_nm = 200.0).contains("194.59 Nm"));
        // Outside the band where every loss coefficient stays >= 0.
        let e = with(|p| p.base_efficiency = 0.9);
        assert!(e.contains("0.4554 <= x <= 0.8262"), "{e}");
        assert!(with(|p| p.base_efficiency = 0.3).contains("0.4554 <= x <= 0.8262"));
    }

    #[test]
    fn fit_band_edges_give_a_zero_coefficient() {
        // The band's edges are where C_0 (upper) or k_i (lower) reaches 0.
        let (lo, hi) = (0.455_431_076_473_454_1, 0.826_245_443_499_392_8);
        let mut p = MotorParams::small_car();
        p.base_efficiency = hi;
        let m = LossModel::fit(&p).unwrap();
        assert_abs_diff_eq!(m.c_0, 0.0, epsilon = 1e-9);
        p.base_efficiency = lo;
        let m = LossModel::fit(&p).unwrap();
        assert_abs_diff_eq!(m.k_i, 0.0, epsilon = 1e-9);
    }

    #[test]
    fn params_round_trip_through_toml() {
        for p in presets() {
            let text = toml::to_string(&p).unwrap();
            assert!(!text.contains("efficiency_map_file"));
            assert_eq!(toml::from_str::<MotorParams>(&text).unwrap(), p);
        }
        let mut p = MotorParams::small_truck();
        p.efficiency_map_file = Some("maps/truck.csv".into());
        assert_eq!(
            toml::from_str::<MotorParams>(&toml::to_string(&p).unwrap()).unwrap(),
            p
        );

        let text = toml::to_string(&MotorParams::small_car()).unwrap();
        let unknown = format!("{text}max_power_kw = 100.0\n");
        let e = toml::from_str::<MotorParams>(&unknown).unwrap_err();
        assert!(e.to_string().contains("max_power_kw"), "{e}");
        let missing = text.replace("base_efficiency = 0.58\n", "");
        assert!(toml::from_str::<MotorParams>(&missing).is_err());
    }

    #[test]
    fn params_accessor_returns_the_data_sheet() {
        assert_eq!(car().params(), &MotorParams::small_car());
        assert_eq!(truck().params(), &MotorParams::small_truck());
    }

    proptest! {
        #[test]
        fn losses_are_positive_inside_the_envelope(
            is_truck in any::<bool>(),
            speed_frac in 1e-6_f64..=1.0,
            torque_frac in 1e-6_f64..=1.0,
        ) {
            let m = if is_truck { truck() } else { car() };
            let w = speed_frac * m.max_speed_radps();
            let t = torque_frac * m.max_torque_nm(w);
            prop_assert!(m.electrical_power_w(t, w) > t * w);
            prop_assert!(m.electrical_power_w(-t, w) > -t * w);
        }

        #[test]
        fn map_stays_within_its_grid_values(t in -100.0_f64..500.0, s in -1000.0_f64..10_000.0) {
            let map = MotorMap::from_csv_str(GRID, "grid.csv").unwrap();
            let e = map.efficiency(t.abs(), s);
            prop_assert!((0.5..=0.95).contains(&e), "η({t}, {s}) = {e}");
        }
    }
}
