//! `component_set = "modern2022b"` (MODEL.md §16.2): `modern2022` (§14.2)
//! with the low-load losses a data sheet cannot show, each from published
//! measurements or a named physical rule: the inverter's losses by current,
//! the motor's energised no-load increment and field-weakening copper loss,
//! the thermal-management loads, and the pack's internal resistance
//! (§16.1 "Cold battery"). Pure: the coefficients, their sources and ranges,
//! and the functions that scale them to one vehicle.
//!
//! None of these figures is taken from, or moved toward, measured
//! consumption. Where no published measurement was read in this work the
//! figure is marked **Decision** with its range.

use super::components::MODERN_BASE_LOAD_KW;
use super::inverter::CurrentLossParams;
use super::motor::MotorLosses;
use super::pack_resistance::ResistanceParams;
use serde::{Deserialize, Serialize};

/// The inverter's power semiconductors (data-sheet field `semiconductor`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Semiconductor {
    /// Silicon IGBT with diode (default for 2022).
    #[default]
    Si,
    /// Silicon-carbide MOSFET.
    Sic,
}

impl Semiconductor {
    /// Name as in data sheets.
    pub fn name(self) -> &'static str {
        match self {
            Semiconductor::Si => "si",
            Semiconductor::Sic => "sic",
        }
    }

    /// The power module whose datasheet gives the coefficients.
    pub fn device(self) -> &'static PowerModule {
        match self {
            Semiconductor::Si => &SI_IGBT_MODULE,
            Semiconductor::Sic => &SIC_MOSFET_MODULE,
        }
    }
}

/// Default DC system voltage, V (MODEL.md §16.2).
pub const DEFAULT_SYSTEM_VOLTAGE_V: f64 = 400.0;

/// Datasheet figures of one six-pack traction power module, at the
/// coolant temperature of [`JUNCTION_TEMPERATURE_C`], linearly interpolated
/// between the datasheet's tabulated temperatures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerModule {
    /// Part and datasheet.
    pub source: &'static str,
    /// Threshold voltage of the forward drop `V = V_0 + r·I` (IGBT and, as
    /// assumed, its diode), V; 0 for a MOSFET.
    pub v0_v: f64,
    /// Slope resistance r (IGBT) or `R_DS(on)` (MOSFET) of one switch, Ω.
    pub r_ohm: f64,
    /// Switching energy `E_on + E_off` per switching cycle at the test
    /// point, J.
    pub e_sw_j: f64,
    /// Test current of `e_sw_j`, A.
    pub e_test_a: f64,
    /// Test voltage of `e_sw_j`, V.
    pub e_test_v: f64,
    /// The module's current rating that `r_ohm` belongs to, A (phase peak).
    pub rating_a: f64,
}

/// Junction temperature the device figures are taken at, °C: the coolant
/// temperature of ORNL's benchmark tests (65 °C, Burress, ORNL APE006
/// 2013); at low load the junctions sit near the coolant. **Decision**
/// (65–150 °C).
pub const JUNCTION_TEMPERATURE_C: f64 = 65.0;

/// Si: Infineon FS820R08A6P2B HybridPACK Drive (750 V EDT2 IGBT), final
/// datasheet V3.1 (2019-10-10), Table 2.2: `V_CE(sat)` 1.10/1.30 V at
/// 450/820 A (25 °C), 1.15/1.50 V (175 °C) → `V_0`, r fitted at each
/// temperature (0.857 V, 0.541 mΩ; 0.724 V, 0.946 mΩ) and interpolated to
/// 65 °C: 0.8214 V, 0.6486 mΩ; `E_on + E_off` 37.0 mJ (25 °C) and 46.5 mJ
/// (150 °C) at 450 A, 400 V → 40.0 mJ at 65 °C; rating `I_CN` = 820 A.
/// The EmCon diode's drop is taken equal to the IGBT's and its recovery
/// energy is not included (datasheet rows not read): range of the |I|
/// term −10 … +30 %.
pub const SI_IGBT_MODULE: PowerModule = PowerModule {
    source: "Infineon FS820R08A6P2B datasheet V3.1 (Si IGBT, 750 V, 820 A)",
    v0_v: 0.821_441,
    r_ohm: 0.648_649e-3,
    e_sw_j: 40.04e-3,
    e_test_a: 450.0,
    e_test_v: 400.0,
    rating_a: 820.0,
};

/// SiC: Infineon FS03MR12A6MA1B HybridPACK Drive CoolSiC (1200 V), datasheet
/// rev. 1.00 (2021-03-23), Table 4: `R_DS(on)` 2.75/4.00 mΩ at 25/125 °C
/// (400 A) → 3.25 mΩ at 65 °C; `E_on + E_off` 37.09/37.80 mJ at 25/125 °C
/// (400 A, 600 V) → 37.374 mJ; rating `I_D nom` = 400 A. Conduction through
/// the channel both ways (synchronous rectification; dead-time diode
/// conduction neglected). A 1200 V part: at 400 V a 750 V part would
/// conduct with less (range of the I² term −50 … +20 %).
pub const SIC_MOSFET_MODULE: PowerModule = PowerModule {
    source: "Infineon FS03MR12A6MA1B datasheet rev. 1.00 (SiC MOSFET, 1200 V, 400 A)",
    v0_v: 0.0,
    r_ohm: 3.25e-3,
    e_sw_j: 37.374e-3,
    e_test_a: 400.0,
    e_test_v: 600.0,
    rating_a: 400.0,
};

/// Switching frequency, Hz: the Si module is "optimized for … switching
/// frequencies in the range of 10 kHz" (FS820R08A6P2B datasheet); the
/// Infineon/Stellantis Si/SiC fusion paper measured inverters at 10 kHz
/// SVM; ORNL ran the 2012 Leaf inverter at 5 kHz. Both devices at 10 kHz
/// (range 5–20 kHz).
pub const SWITCHING_FREQUENCY_HZ: f64 = 10e3;

/// Modulation index × power factor `M·cos φ` that turns the DC current into
/// the phase current, `I_pk = 4·I_dc/(3·M·cos φ)` (power balance of a
/// three-phase bridge, `P = 3/2·(M·V_dc/2)·I_pk·cos φ`). **Decision** 0.8
/// (0.5–1.0: M ≤ 1.15 with space-vector modulation, cos φ 0.7–0.95).
pub const MODULATION_POWER_FACTOR: f64 = 0.8;

/// Gate-drive and isolated-supply power of one module's six switches
/// while switching, W: `6·Q_G·ΔV_GE·f_sw` with Q_G ≈ 1–5 µC, ΔV_GE ≈ 20–23 V
/// at 10 kHz is 1.2–7 W, plus the isolated supplies' own losses.
/// **Decision** 15 W per module rating (5–30 W); the inverter's control
/// board runs whenever the car is on and is in the base load (not counted
/// twice).
pub const GATE_DRIVE_W_PER_MODULE: f64 = 15.0;

/// `I_pk/I_dc = 4/(3·M·cos φ)`.
pub fn phase_peak_per_dc() -> f64 {
    4.0 / (3.0 * MODULATION_POWER_FACTOR)
}

/// The inverter's losses by current for `semiconductor` at DC voltage
/// `v_dc` and DC peak power `peak_dc_w` (MODEL.md §16.2), from the
/// two-level sinusoidal-PWM loss formulas (Graovac & Pürschel, Infineon
/// application note "IGBT power losses calculation using the data-sheet
/// parameters", 2009): over the six switch positions, conduction
/// `6·V_0·I_pk/π + 1.5·r·I_pk²` and switching `6/π·f_sw·E_sw·(I_pk/I_test)·
/// (V_dc/V_test)`, with `I_pk = k·I_dc`, `k = 4/(3·M·cos φ)`:
///
/// - `a = k·6/π·(V_0 + f_sw·E_sw/I_test·V_dc/V_test)`, independent of the
///   rating (paralleled chips share the current);
/// - `b = 1.5·k²·r·I_rating/I_pk,max`: the module resistance scaled to
///   an inverter whose peak phase current `I_pk,max = k·P_peak/V_dc` equals
///   the module rating;
/// - `P_0`: [`GATE_DRIVE_W_PER_MODULE`] × `I_pk,max/I_rating`.
pub fn inverter_losses(
    semiconductor: Semiconductor,
    v_dc: f64,
    peak_dc_w: f64,
) -> CurrentLossParams {
    let d = semiconductor.device();
    let k = phase_peak_per_dc();
    let six_over_pi = 6.0 / std::f64::consts::PI;
    let per_amp_switching = SWITCHING_FREQUENCY_HZ * d.e_sw_j / d.e_test_a * v_dc / d.e_test_v;
    let i_pk_max = k * peak_dc_w / v_dc;
    let modules = i_pk_max / d.rating_a;
    CurrentLossParams {
        standby_w: GATE_DRIVE_W_PER_MODULE * modules,
        linear_v: k * six_over_pi * (d.v0_v + per_amp_switching),
        resistive_ohm: 1.5 * k * k * d.r_ohm / modules,
        dc_voltage_v: v_dc,
    }
}

/// Energised increment of the no-load loss as a share of the §14.2 iron
/// term `k_i·ω` (PWM harmonics in the iron and magnets while the inverter
/// switches; the de-energised spin loss is in F0–F2, §14.1). Boglietti et
/// al. (IEEE Trans. Magn. 27(6), 1991, "Iron losses in magnetic materials
/// with six-step and PWM inverter supply") measured PWM supply raising iron
/// losses over sinusoidal supply by tens of percent (not re-read in this
/// work). **Decision** 0.2 (0.1–0.5).
pub const PWM_IRON_INCREMENT: f64 = 0.2;

/// Characteristic current over maximum current, `x = ψ_PM/(L_d·I_max)`:
/// 1 is the optimum field-weakening design (infinite constant-power speed
/// range; Soong & Miller, IEE Proc. Electr. Power Appl. 141(6), 1994, not
/// re-read in this work). **Decision** 1.0 (0.5–1.0).
pub const FW_CHARACTERISTIC_CURRENT: f64 = 1.0;

/// The motor's loss coefficients (MODEL.md §16.2): §14.2's, plus
///
/// - the energised increment `k_e = PWM_IRON_INCREMENT·k_i` (`k_i =
///   0.01·P_pk/ω_max`), applied whether or not the spin losses are in the
///   road load;
/// - the field-weakening copper loss `k_c·(T_fw·(1 − ω_fw/ω))²` above
///   `ω_fw`: the d-axis current `I_d = I_ch·(1 − ω_fw/ω)` that holds the
///   no-load voltage `ψ_PM·ω` at the limit, with `T_fw = x·T_pk` its
///   torque-equivalent at §14.2's copper-loss scale (copper loss 8 % of
///   P_pk at T_pk ↔ I_max) and the onset where the magnet voltage alone
///   reaches the limit, `ω_fw = ω_b·√(1 + 1/x²)` (at the corner the flux
///   is `√(ψ² + (L·I_max)²)`, a non-salient machine);
/// - with `awd` (two motors, speed-only losses in the road load): §14.3's
///   one equivalent machine split into two equal halves (each P_pk/2,
///   T_pk/2, so each has twice the copper-loss coefficient and half the
///   speed-dependent and constant losses; their two inverters together are
///   the whole one). Engaged at T/2 each, the pair loses exactly what the
///   equivalent machine loses; the secondary's drag is in F0–F2 either
///   way (§14.1), and disengaged it adds only its inverter's standby
///   (kept in `P_0`). The secondary is engaged where that loses less
///   (the loss-minimising torque split of dual-motor drives), i.e. above
///   the torque share `T*/T_pk` with `k_c·T*² = ½·(k_e·ω + C_0 + P_fw)`,
///   about 10 % of T_pk at a third of ω_max: a rule, not a coefficient.
pub fn motor_losses(
    peak_power_w: f64,
    peak_torque_nm: f64,
    max_speed_radps: f64,
    corner_speed_radps: f64,
    spin_losses_in_road_load: bool,
    awd: bool,
) -> MotorLosses {
    let base = MotorLosses::modern2022(
        peak_power_w,
        peak_torque_nm,
        max_speed_radps,
        spin_losses_in_road_load,
    );
    let x = FW_CHARACTERISTIC_CURRENT;
    let onset = corner_speed_radps * (1.0 + 1.0 / (x * x)).sqrt();
    MotorLosses {
        energised_w_s: Some(PWM_IRON_INCREMENT * base.k_i_w_s),
        field_weakening_onset_rpm: Some(onset * 30.0 / std::f64::consts::PI),
        field_weakening_torque_nm: Some(x * peak_torque_nm),
        awd_split: awd && spin_losses_in_road_load,
        ..base
    }
}

/// Thermal-management pumps and fans while the car is on, kW: two 12 V
/// electric coolant pumps (drive unit and pack loops) at part load, and
/// the radiator fan mostly off at 20–25 °C. **Decision** 0.05 kW
/// (0.02–0.15; electric coolant pumps of this class are rated 50–100 W).
pub const THERMAL_MANAGEMENT_KW: f64 = 0.05;

/// The `modern2022b` base load with climate control off, kW: §14.2's
/// 0.25 kW (FASTSim `pwr_aux_base`) plus [`THERMAL_MANAGEMENT_KW`].
pub fn base_load_kw() -> f64 {
    MODERN_BASE_LOAD_KW + THERMAL_MANAGEMENT_KW
}

/// NMC nominal cell voltage, V (MODEL.md §16.1).
pub const CELL_NOMINAL_V: f64 = 3.65;
/// Capacity of the reference cell, Ah: a large-format automotive NMC cell.
/// **Decision** 60 Ah (the loss depends on `R_25·Ah`, not on the size).
pub const CELL_CAPACITY_AH: f64 = 60.0;
/// DC resistance (10 s pulse) of the reference cell at 25 °C, 50 % SoC, Ω.
/// **Decision** 1.0 mΩ at 60 Ah, `R·Ah` = 0.060 Ω·Ah (0.03–0.10 Ω·Ah);
/// no cell datasheet was read in this work.
pub const CELL_R25_OHM: f64 = 1.0e-3;
/// Activation energy of the cell resistance, J/mol. **Decision** 30 kJ/mol
/// (20–50 kJ/mol: electrolyte transport at the low end, charge transfer at
/// the high end); no Arrhenius fit of a named cell was read in this work.
pub const CELL_ACTIVATION_ENERGY_J_PER_MOL: f64 = 30_000.0;
/// Pack specific heat capacity, J/(kg·K): 900 for the 2013 Nissan Leaf
/// module (ORNL `batterysim/equiv-circ-model`, `examples/params.py`,
/// `cp_module = 900`); MODEL.md §16.1 900–1000 (range 800–1100).
pub const PACK_HEAT_CAPACITY_JPKGK: f64 = 900.0;

/// Terminal power of the Level 2 recharge, kW: 240 V × 30 A (SAE J1772
/// Level 2 at the common 32 A EVSE with 30 A continuous). **Decision**
/// (3.3–11 kW). Only its resistive loss enters; the rest of the wall-to-
/// terminal loss is §14.2's charger efficiency.
pub const RECHARGE_POWER_KW: f64 = 7.2;

/// Cells in series and in parallel for `system_voltage_v` and the rated
/// energy `rated_kwh` (MODEL.md §16.1): `n_s = round(V/3.65 V)`,
/// `n_p = max(1, round(E/(n_s·3.65 V·Ah)))`.
pub fn pack_resistance(system_voltage_v: f64, rated_kwh: f64) -> ResistanceParams {
    let n_s = (system_voltage_v / CELL_NOMINAL_V).round().max(1.0);
    let n_p = (rated_kwh * 1e3 / (n_s * CELL_NOMINAL_V * CELL_CAPACITY_AH))
        .round()
        .max(1.0);
    ResistanceParams {
        // In range: V ≤ 2000 V (checked by the data sheet) gives n_s ≤ 548.
        cells_series: n_s as u32,
        cells_parallel: n_p as u32,
        cell_resistance_25c_ohm: CELL_R25_OHM,
        activation_energy_j_per_mol: CELL_ACTIVATION_ENERGY_J_PER_MOL,
        cell_nominal_voltage_v: CELL_NOMINAL_V,
        recharge_power_kw: RECHARGE_POWER_KW,
    }
}

/// Origins of the battery values, as `evsweep vehicle --from-datasheet`
/// prints them: `(dotted path, rule and source)`.
pub fn battery_origins(system_voltage_v: f64) -> Vec<(&'static str, String)> {
    vec![
        (
            "battery.discharge_efficiency",
            "modern2022b (MODEL.md §16.1): 1, the losses are I²R(T)".into(),
        ),
        (
            "battery.charge_efficiency",
            "modern2022b (MODEL.md §16.1): 1, the losses are I²R(T)".into(),
        ),
        (
            "battery.heat_capacity_jpkgk",
            "modern2022b: 2013 Leaf module 900 J/(kg·K) (ORNL batterysim equiv-circ-model; \
             800–1100)"
                .into(),
        ),
        (
            "battery.resistance",
            format!(
                "modern2022b (MODEL.md §16.1): n_s = round({system_voltage_v} V/3.65 V), n_p \
                 from usable/0.9 at {CELL_CAPACITY_AH} Ah"
            ),
        ),
        (
            "battery.resistance.cell_resistance_25c_ohm",
            "modern2022b Decision: 0.060 Ω·Ah at 60 Ah (0.03–0.10 Ω·Ah)".into(),
        ),
        (
            "battery.resistance.activation_energy_j_per_mol",
            "modern2022b Decision: 30 kJ/mol (20–50)".into(),
        ),
        (
            "battery.resistance.recharge_power_kw",
            "modern2022b Decision: Level 2, 240 V × 30 A (3.3–11 kW)".into(),
        ),
    ]
}

/// Origins of the motor's `modern2022b` terms.
pub fn motor_origins() -> Vec<(&'static str, String)> {
    vec![
        (
            "motor.losses.energised_w_s",
            "modern2022b (§16.2): 0.2·k_i, PWM iron increment (Boglietti et al. 1991; Decision \
             0.1–0.5)"
                .into(),
        ),
        (
            "motor.losses.field_weakening_onset_rpm",
            "modern2022b (§16.2): ω_b·√(1 + 1/x²), x = I_ch/I_max = 1 (Soong & Miller 1994; \
             Decision 0.5–1)"
                .into(),
        ),
        (
            "motor.losses.field_weakening_torque_nm",
            "modern2022b (§16.2): x·T_pk".into(),
        ),
        (
            "motor.losses.awd_split",
            "modern2022b (§16.2): AWD as two equal halves, the secondary engaged where that \
             loses less"
                .into(),
        ),
    ]
}

/// Origins of the inverter's `modern2022b` terms; `voltage_given`: the
/// data sheet states `system_voltage_v`.
pub fn inverter_origins(
    semiconductor: Semiconductor,
    voltage_given: bool,
) -> Vec<(&'static str, String)> {
    vec![
        (
            "inverter.current_losses",
            format!(
                "modern2022b (§16.2), semiconductor {}: {}, at 65 °C, f_sw 10 kHz, M·cos φ 0.8 \
                 (Decision 0.5–1), two-level SPWM loss formulas (Graovac & Pürschel 2009), \
                 scaled to the peak phase current",
                semiconductor.name(),
                semiconductor.device().source
            ),
        ),
        (
            "inverter.current_losses.standby_w",
            "modern2022b Decision: gate drive 15 W per module rating (5–30 W)".into(),
        ),
        (
            "inverter.current_losses.linear_v",
            "modern2022b: k·6/π·(V_0 + f_sw·E_sw/I_test·V_dc/V_test), k = 4/(3·M·cos φ)".into(),
        ),
        (
            "inverter.current_losses.resistive_ohm",
            "modern2022b: 1.5·k²·r·I_rating/I_pk,max".into(),
        ),
        (
            "inverter.current_losses.dc_voltage_v",
            if voltage_given {
                "data sheet".into()
            } else {
                "modern2022b default 400 V (§16.2)".into()
            },
        ),
    ]
}

#[cfg(test)]
#[path = "modern2022b_tests.rs"]
mod tests;
