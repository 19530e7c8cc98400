//! The PEM fuel-cell system and hydrogen tank of the FCEV (MODEL.md §13.3):
//! parameters, the system-efficiency curve, idle, start-up, ramp, the
//! SoC-sustaining energy management and the end-of-trip charge-balance
//! correction, each a pure function. [`crate::model::drive::fcev`] composes them
//! with the electric drive and the buffer battery.
//!
//! Powers are the FC system's net DC output `P_fc` (after balance of plant,
//! DOE's definition) and the hydrogen power `P_H2` at its lower heating
//! value; `x = P_fc/P_fc,r` is the load fraction.

use super::ParamError;
use serde::{Deserialize, Serialize};

/// Lower heating value of hydrogen, MJ/kg (DOE storage targets: 33.3 kWh/kg;
/// MODEL.md §13.3 keeps the MJ figure).
pub const LHV_H2_MJ_PER_KG: f64 = 119.96;

/// Fuel-cell parameters as in the vehicle file's `[drive.fuel_cell]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FuelCellParams {
    /// Net rated power P_fc,r, kW (**Decision**: 0.8 × motor rated for
    /// cars, 0.6 × for trucks: 64 / 96 / 96 / 300 kW).
    pub rated_power_kw: f64,
    /// Peak system efficiency η_pk (0.60, DOE HFTO 80 kW system 2015).
    pub eta_peak: f64,
    /// Load fraction of the peak, x_pk (0.25, **Decision**).
    pub x_peak: f64,
    /// Efficiency at rated power η_r (0.50, **Decision**: ANL's rule).
    pub eta_rated: f64,
    /// Curve: `quadratic` (from η_pk, x_pk, η_r; default), `anl50`
    /// (η_pk 0.596 at x_pk 0.40, η_r 0.508), `fastsim` (FASTSim's table), or
    /// a CSV path `load_frac,efficiency` (linear interpolation).
    pub curve: String,
    /// Smallest load fraction the FC runs at, x_min (0.05, **Decision**).
    pub min_load_frac: f64,
    /// Idle hydrogen flow of the reference system, g/h (4.39: ANL's 2016
    /// Mirai, 114.6 kW stack), scaled by rated power.
    pub idle_h2_g_per_h: f64,
    /// Rated power of that reference, kW (114.6).
    pub idle_reference_power_kw: f64,
    /// DC/DC converter efficiency (0.97, **Decision**, as VECTO).
    pub dcdc_efficiency: f64,
    /// Start-up hydrogen energy from −20 °C and from +20 °C, MJ, of the
    /// 80 kW reference (7.5, 1.0: DOE's table), scaled by rated power.
    pub startup_energy_cold_mj: f64,
    /// See `startup_energy_cold_mj` (1.0).
    pub startup_energy_warm_mj: f64,
    /// Time to 50 % power from −20 °C and +20 °C, s (20, 10).
    pub startup_half_power_cold_s: f64,
    /// See `startup_half_power_cold_s` (10).
    pub startup_half_power_warm_s: f64,
    /// Rated power of the start-up reference, kW (80).
    pub startup_reference_power_kw: f64,
    /// Ramp: `fastsim` (P_fc,r per 6 s, FASTSim's `fc_sec_to_peak_pwr`;
    /// default) or `doe` (10 → 90 % in 1 s).
    pub ramp: String,
    /// Minimum on time after leaving idle, s (30, FASTSim's `min_fc_time_on`).
    pub min_on_time_s: f64,
    /// Buffer SoC target (and start SoC) of the energy management (0.6).
    pub soc_target: f64,
    /// SoC feedback gain K_soc (2.0).
    pub k_soc: f64,
    /// Below `soc_target` minus this, the FC does not idle (0.05).
    pub soc_low_band: f64,
    /// Stack gross power per net power (1.15, carculator-truck's own
    /// consumption): reported.
    pub stack_gross_factor: f64,
    /// FC system mass per rated kW, kg/kW (cars 1/0.65 = DOE's 0.65 kW/kg
    /// target; trucks 2.42, carculator-truck).
    pub system_mass_kg_per_kw: f64,
}

/// Hydrogen tank as in the vehicle file's `[drive.hydrogen]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydrogenParams {
    /// Usable hydrogen at nominal pressure, kg.
    pub usable_kg: f64,
    /// Nominal pressure, bar (700 or 350; reported).
    pub pressure_bar: f64,
    /// Tank system mass without hydrogen per kg of usable hydrogen, kg/kg
    /// (700 bar: 20.0, carculator's 0.6 kg/kWh; 350 bar: 17.2, **Decision**).
    pub tank_kg_per_kg: f64,
    /// Lower heating value, MJ/kg (119.96).
    pub lhv_mj_per_kg: f64,
}

/// Why a curve CSV was rejected (`file:line: field …`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FcCurveError {
    /// A malformed curve file (header, a field).
    #[error(transparent)]
    Csv(#[from] crate::csv::CsvError),
    /// Too few rows, or load fractions not ascending from 0 to 1.
    #[error("{source_name}: {message}")]
    Table {
        /// The file.
        source_name: String,
        /// What is wrong.
        message: String,
    },
}

/// The system-efficiency curve.
#[derive(Debug, Clone, PartialEq)]
pub enum FcCurve {
    /// `P_H2 = P_fc,r·(a0 + a1·x + a2·x²)`.
    Quadratic {
        /// a0, a1, a2.
        a: [f64; 3],
    },
    /// η(x) by linear interpolation in a table (ascending x from 0 to 1).
    Table {
        /// Load fractions.
        x: Vec<f64>,
        /// Efficiencies.
        eta: Vec<f64>,
    },
}

/// The closed-form fit of MODEL.md §13.3 to (η_pk at x_pk, η_r at 1):
/// `a2 = (1/η_r − 1/η_pk)/(1 − x_pk)²`, `a0 = a2·x_pk²`,
/// `a1 = 1/η_pk − 2·a2·x_pk` (so η has its maximum at x_pk).
pub fn quadratic_coefficients(eta_pk: f64, x_pk: f64, eta_r: f64) -> [f64; 3] {
    let a2 = (1.0 / eta_r - 1.0 / eta_pk) / ((1.0 - x_pk) * (1.0 - x_pk));
    [a2 * x_pk * x_pk, 1.0 / eta_pk - 2.0 * a2 * x_pk, a2]
}

/// FASTSim's FC efficiency map (load fraction, efficiency), MODEL.md §13.3.
pub const FASTSIM_TABLE: [(f64, f64); 12] = [
    (0.0, 0.10),
    (0.005, 0.30),
    (0.015, 0.36),
    (0.04, 0.45),
    (0.06, 0.50),
    (0.10, 0.56),
    (0.14, 0.58),
    (0.20, 0.60),
    (0.40, 0.58),
    (0.60, 0.57),
    (0.80, 0.55),
    (1.00, 0.54),
];

impl FcCurve {
    /// The table curve of `rows` (checked: at least 2, x ascending from 0
    /// to 1, η in (0, 1)).
    pub fn table(rows: &[(f64, f64)], source_name: &str) -> Result<Self, FcCurveError> {
        let bad = |message: String| FcCurveError::Table {
            source_name: source_name.to_owned(),
            message,
        };
        if rows.len() < 2 {
            return Err(bad(format!("{} row(s); at least 2 needed", rows.len())));
        }
        if rows[0].0 != 0.0 || rows[rows.len() - 1].0 != 1.0 {
            return Err(bad("load_frac must run from 0 to 1".into()));
        }
        if rows.windows(2).any(|w| w[1].0 <= w[0].0) {
            return Err(bad("load_frac must be strictly ascending".into()));
        }
        Ok(FcCurve::Table {
            x: rows.iter().map(|r| r.0).collect(),
            eta: rows.iter().map(|r| r.1).collect(),
        })
    }

    /// Parses a curve CSV `load_frac,efficiency` (blank lines ignored).
    pub fn from_csv_str(text: &str, source_name: &str) -> Result<Self, FcCurveError> {
        let csv = crate::csv::Csv::with_header(text, source_name, &["load_frac", "efficiency"])?;
        let mut rows = Vec::with_capacity(csv.len());
        for row in csv.rows() {
            let x = row.number_in(0, |v| (0.0..=1.0).contains(&v), "0 <= x <= 1")?;
            let eta = row.number_in(1, |v| v > 0.0 && v < 1.0, "0 < x < 1")?;
            rows.push((x, eta));
        }
        // The table's own checks (rows, 0 to 1, ascending) as a file error.
        Self::table(&rows, source_name).map_err(|e| match e {
            FcCurveError::Table { message, .. } => csv.file_error(message).into(),
            other => other,
        })
    }

    /// System efficiency at load fraction `x` (x_min ≤ x ≤ 1).
    #[inline]
    pub fn efficiency(&self, x: f64) -> f64 {
        match self {
            FcCurve::Quadratic { a } => x / (a[0] + a[1] * x + a[2] * x * x),
            FcCurve::Table { x: xs, eta } => {
                let i = xs.partition_point(|&v| v <= x).clamp(1, xs.len() - 1);
                let f = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
                eta[i - 1] + f * (eta[i] - eta[i - 1])
            }
        }
    }

    /// Hydrogen power per rated power at load fraction `x`, `P_H2/P_fc,r`.
    #[inline]
    pub fn h2_per_rated(&self, x: f64) -> f64 {
        match self {
            FcCurve::Quadratic { a } => a[0] + a[1] * x + a[2] * x * x,
            FcCurve::Table { .. } => x / self.efficiency(x),
        }
    }
}

/// The ramp named `name`: seconds from 0 to rated power.
fn ramp_s(name: &str) -> Option<f64> {
    match name {
        "fastsim" => Some(6.0),
        // 10 → 90 % in 1 s: 0.8·P_r per second.
        "doe" => Some(1.0 / 0.8),
        _ => None,
    }
}

/// The validated fuel-cell system and tank.
#[derive(Debug, Clone, PartialEq)]
pub struct FuelCell {
    /// Net rated power, W.
    pub rated_w: f64,
    /// The efficiency curve.
    pub curve: FcCurve,
    /// x_min.
    pub min_load_frac: f64,
    /// Idle hydrogen flow, kg/s.
    pub idle_kgps: f64,
    /// DC/DC efficiency.
    pub dcdc_efficiency: f64,
    /// Start-up hydrogen energy at −20 °C and +20 °C, J (scaled).
    pub startup_j: [f64; 2],
    /// Time limited to half power at −20 °C and +20 °C, s.
    pub startup_half_s: [f64; 2],
    /// Seconds from 0 to rated power.
    pub ramp_s: f64,
    /// Minimum on time, s.
    pub min_on_time_s: f64,
    /// SoC target, gain and low band.
    pub soc_target: f64,
    /// K_soc.
    pub k_soc: f64,
    /// Low band below the target.
    pub soc_low_band: f64,
    /// Stack gross power per net power.
    pub stack_gross_factor: f64,
    /// FC system mass, kg.
    pub system_mass_kg: f64,
    /// Usable hydrogen, kg.
    pub h2_usable_kg: f64,
    /// Tank system mass with the usable hydrogen, kg.
    pub tank_mass_kg: f64,
    /// LHV, J/kg.
    pub lhv_jpkg: f64,
    /// The curve's peak efficiency (the reference cost of a DC watt, and η̄
    /// of a trip on which the FC never ran).
    pub eta_ref: f64,
}

/// `fuel_cell.<field>` (or `hydrogen.<field>`) must lie in an open range.
fn check(field: &str, v: f64, ok: bool, allowed: &str) -> Result<(), ParamError> {
    if ok && v.is_finite() {
        Ok(())
    } else {
        Err(ParamError::new(field, v, allowed))
    }
}

/// Linear interpolation of `ys` over −20 … +20 °C at `t_c`, clamped.
pub fn by_ambient(ys: [f64; 2], t_c: f64) -> f64 {
    let f = ((t_c + 20.0) / 40.0).clamp(0.0, 1.0);
    ys[0] + f * (ys[1] - ys[0])
}

impl FuelCell {
    /// Validates `p` and `h`; `curve_csv` is the text of a curve file when
    /// `p.curve` names one (the caller reads it), with its name.
    pub fn new(
        p: &FuelCellParams,
        h: &HydrogenParams,
        curve_csv: Option<(&str, &str)>,
    ) -> Result<Self, CurveOrParam> {
        check(
            "fuel_cell.rated_power_kw",
            p.rated_power_kw,
            p.rated_power_kw > 0.0,
            "> 0 kW",
        )?;
        for (name, v) in [
            ("fuel_cell.eta_peak", p.eta_peak),
            ("fuel_cell.eta_rated", p.eta_rated),
            ("fuel_cell.dcdc_efficiency", p.dcdc_efficiency),
        ] {
            check(name, v, v > 0.0 && v < 1.0, "0 < x < 1")?;
        }
        check(
            "fuel_cell.x_peak",
            p.x_peak,
            p.x_peak > 0.0 && p.x_peak < 1.0,
            "0 < x < 1",
        )?;
        check(
            "fuel_cell.eta_rated",
            p.eta_rated,
            p.eta_rated <= p.eta_peak,
            "<= eta_peak (the peak is the curve's maximum)",
        )?;
        check(
            "fuel_cell.min_load_frac",
            p.min_load_frac,
            p.min_load_frac > 0.0 && p.min_load_frac < 0.5,
            "0 < x < 0.5 (below the start-up's half power)",
        )?;
        for (name, v) in [
            ("fuel_cell.idle_h2_g_per_h", p.idle_h2_g_per_h),
            ("fuel_cell.startup_energy_cold_mj", p.startup_energy_cold_mj),
            ("fuel_cell.startup_energy_warm_mj", p.startup_energy_warm_mj),
            (
                "fuel_cell.startup_half_power_cold_s",
                p.startup_half_power_cold_s,
            ),
            (
                "fuel_cell.startup_half_power_warm_s",
                p.startup_half_power_warm_s,
            ),
            ("fuel_cell.min_on_time_s", p.min_on_time_s),
            ("fuel_cell.k_soc", p.k_soc),
            ("fuel_cell.soc_low_band", p.soc_low_band),
        ] {
            check(name, v, v >= 0.0, ">= 0")?;
        }
        for (name, v) in [
            (
                "fuel_cell.idle_reference_power_kw",
                p.idle_reference_power_kw,
            ),
            (
                "fuel_cell.startup_reference_power_kw",
                p.startup_reference_power_kw,
            ),
            ("fuel_cell.system_mass_kg_per_kw", p.system_mass_kg_per_kw),
        ] {
            check(name, v, v > 0.0, "> 0")?;
        }
        check(
            "fuel_cell.stack_gross_factor",
            p.stack_gross_factor,
            p.stack_gross_factor >= 1.0,
            ">= 1",
        )?;
        check(
            "fuel_cell.soc_target",
            p.soc_target,
            p.soc_target > 0.0 && p.soc_target < 1.0,
            "0 < x < 1 (within the buffer's window)",
        )?;
        check(
            "hydrogen.usable_kg",
            h.usable_kg,
            h.usable_kg > 0.0,
            "> 0 kg (an FCEV needs hydrogen)",
        )?;
        check(
            "hydrogen.pressure_bar",
            h.pressure_bar,
            h.pressure_bar > 0.0,
            "> 0 bar",
        )?;
        check(
            "hydrogen.tank_kg_per_kg",
            h.tank_kg_per_kg,
            h.tank_kg_per_kg >= 0.0,
            ">= 0 kg/kg",
        )?;
        check(
            "hydrogen.lhv_mj_per_kg",
            h.lhv_mj_per_kg,
            h.lhv_mj_per_kg > 0.0,
            "> 0 MJ/kg",
        )?;
        let ramp = ramp_s(&p.ramp)
            .ok_or_else(|| ParamError::new("fuel_cell.ramp", &p.ramp, "fastsim or doe"))?;
        let curve = match p.curve.as_str() {
            "quadratic" => FcCurve::Quadratic {
                a: quadratic_coefficients(p.eta_peak, p.x_peak, p.eta_rated),
            },
            "anl50" => FcCurve::Quadratic {
                a: quadratic_coefficients(0.596, 0.40, 0.508),
            },
            "fastsim" => FcCurve::table(&FASTSIM_TABLE, "fastsim")?,
            name if name.ends_with(".csv") => match curve_csv {
                Some((text, source)) => FcCurve::from_csv_str(text, source)?,
                None => {
                    return Err(ParamError::new(
                        "fuel_cell.curve",
                        name,
                        "a readable CSV file load_frac,efficiency",
                    )
                    .into())
                }
            },
            other => {
                return Err(ParamError::new(
                    "fuel_cell.curve",
                    other,
                    "quadratic, anl50, fastsim or a .csv file (load_frac,efficiency)",
                )
                .into())
            }
        };
        let rated_w = p.rated_power_kw * 1e3;
        let lhv_jpkg = h.lhv_mj_per_kg * 1e6;
        let scale = p.rated_power_kw / p.startup_reference_power_kw;
        let eta_ref = match &curve {
            FcCurve::Quadratic { .. } => curve.efficiency(match p.curve.as_str() {
                "anl50" => 0.40,
                _ => p.x_peak,
            }),
            FcCurve::Table { eta, .. } => eta.iter().copied().fold(0.0, f64::max),
        };
        Ok(Self {
            rated_w,
            curve,
            min_load_frac: p.min_load_frac,
            idle_kgps: p.idle_h2_g_per_h * 1e-3 / 3600.0 * p.rated_power_kw
                / p.idle_reference_power_kw,
            dcdc_efficiency: p.dcdc_efficiency,
            startup_j: [
                p.startup_energy_cold_mj * 1e6 * scale,
                p.startup_energy_warm_mj * 1e6 * scale,
            ],
            startup_half_s: [p.startup_half_power_cold_s, p.startup_half_power_warm_s],
            ramp_s: ramp,
            min_on_time_s: p.min_on_time_s,
            soc_target: p.soc_target,
            k_soc: p.k_soc,
            soc_low_band: p.soc_low_band,
            stack_gross_factor: p.stack_gross_factor,
            system_mass_kg: p.rated_power_kw * p.system_mass_kg_per_kw,
            h2_usable_kg: h.usable_kg,
            tank_mass_kg: h.usable_kg * (h.tank_kg_per_kg + 1.0),
            lhv_jpkg,
            eta_ref,
        })
    }

    /// Start-up hydrogen at ambient `t_c`, kg: `interp(T; −20 °C → 7.5 MJ,
    /// +20 °C → 1.0 MJ)·P_fc,r/80 kW` at the LHV (clamped outside).
    pub fn startup_h2_kg(&self, t_c: f64) -> f64 {
        by_ambient(self.startup_j, t_c) / self.lhv_jpkg
    }

    /// How long after departure the output is limited to half the rated
    /// power, s, at ambient `t_c`.
    pub fn startup_half_power_s(&self, t_c: f64) -> f64 {
        by_ambient(self.startup_half_s, t_c)
    }

    /// The largest output this step, W: the ramp from the previous output
    /// `p_prev_w` (from idle the FC may go to x_min·P_r at once), and half
    /// the rated power during start-up.
    #[inline]
    pub fn available_w(&self, p_prev_w: f64, dt_s: f64, starting: bool) -> f64 {
        let ramp = self.rated_w * dt_s / self.ramp_s;
        let cap = self
            .rated_w
            .min(p_prev_w.max(self.min_load_frac * self.rated_w) + ramp);
        if starting {
            cap.min(0.5 * self.rated_w)
        } else {
            cap
        }
    }

    /// Hydrogen power at net output `p_fc_w`, W (0 at idle: see
    /// [`FuelCell::idle_kgps`]).
    #[inline]
    pub fn h2_power_w(&self, p_fc_w: f64) -> f64 {
        if p_fc_w > 0.0 {
            self.rated_w * self.curve.h2_per_rated(p_fc_w / self.rated_w)
        } else {
            0.0
        }
    }

    /// The charge-balance correction (MODEL.md §13.3, **Decision**: linear,
    /// as SAE J1711 and Regulation (EU) 2017/1151 Sub-Annex 8 App. 7): the
    /// hydrogen, kg, that the buffer's net change `delta_j` (stored energy
    /// at start − at end, nominal) is worth at the trip's mean FC
    /// efficiency `eta_fc`: `ΔE·κ/(η̄_fc·η_dcdc·LHV)`, κ = η_dis for ΔE > 0,
    /// 1/η_ch for ΔE < 0.
    pub fn charge_balance_kg(&self, delta_j: f64, eta_fc: f64, eta_dis: f64, eta_ch: f64) -> f64 {
        let kappa = if delta_j > 0.0 { eta_dis } else { 1.0 / eta_ch };
        delta_j * kappa / (eta_fc * self.dcdc_efficiency * self.lhv_jpkg)
    }
}

/// The buffer's size by MODEL.md §13.3 (**Decision**): FC plus buffer cover
/// the inverter's peak DC power, `E_buf = (P_inv,peak − η_dcdc·P_fc,r)/c_buf`
/// rounded to 0.1 kWh.
pub fn buffer_kwh(inverter_peak_kw: f64, fc_rated_kw: f64, dcdc: f64, c_rate_per_h: f64) -> f64 {
    ((inverter_peak_kw - dcdc * fc_rated_kw) / c_rate_per_h * 10.0).round() / 10.0
}

/// A fuel-cell parameter or its curve file was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurveOrParam {
    /// A parameter out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The curve file.
    #[error(transparent)]
    Curve(#[from] FcCurveError),
}

/// What the energy management decides for one step (MODEL.md §13.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FcDecision {
    /// FC net output, W (0 = idle).
    pub p_fc_w: f64,
    /// Buffer DC power, W (> 0 discharges).
    pub p_batt_w: f64,
}

/// The buffer's limits on one step: what it may give and take (both
/// positive), W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BufferLimits {
    /// Discharge limit, W.
    pub max_discharge_w: f64,
    /// Charge allowance (limit and room in the window), W.
    pub charge_allow_w: f64,
}

impl FuelCell {
    /// The SoC-sustaining load following of MODEL.md §13.3 (**Decision**)
    /// for bus demand `p_dem_w` (< 0 regenerating) at buffer SoC `soc`:
    /// 1. `P_cmd = P_dem/η_dcdc + K_soc·(SoC_t − SoC)·P_fc,r`;
    /// 2. at most `cap_w` ([`FuelCell::available_w`]: ramp, start-up);
    /// 3. below x_min·P_fc,r: idle, unless SoC < SoC_t − band or the
    ///    minimum on time runs (`must_run`), then x_min·P_fc,r;
    /// 4. the buffer takes the rest, within `lim`: where it cannot absorb
    ///    the FC's surplus the output is lowered to match (or idles); where
    ///    it cannot give what is missing the output rises within `cap_w`
    ///    (**Decision**: the FC covers what the buffer cannot, so that a
    ///    feasible step is served).
    #[inline]
    pub fn decide(
        &self,
        p_dem_w: f64,
        soc: f64,
        cap_w: f64,
        must_run: bool,
        lim: &BufferLimits,
    ) -> FcDecision {
        let eta = self.dcdc_efficiency;
        let p_min = self.min_load_frac * self.rated_w;
        let p_cmd =
            (p_dem_w / eta + self.k_soc * (self.soc_target - soc) * self.rated_w).min(cap_w);
        let mut p_fc = if p_cmd >= p_min {
            p_cmd
        } else if must_run || soc < self.soc_target - self.soc_low_band {
            p_min
        } else {
            0.0
        };
        let mut p_batt = p_dem_w - eta * p_fc;
        if p_batt < -lim.charge_allow_w {
            // The buffer cannot take the surplus: lower the FC (or idle).
            p_fc = (p_dem_w + lim.charge_allow_w) / eta;
            if p_fc < p_min {
                p_fc = 0.0;
            }
            p_batt = p_dem_w - eta * p_fc;
        } else if p_batt > lim.max_discharge_w {
            // The buffer cannot give the rest: raise the FC within its cap.
            p_fc = ((p_dem_w - lim.max_discharge_w) / eta).clamp(p_min, cap_w);
            p_batt = p_dem_w - eta * p_fc;
        }
        FcDecision {
            p_fc_w: p_fc,
            p_batt_w: p_batt,
        }
    }
}

#[cfg(test)]
mod tests;
