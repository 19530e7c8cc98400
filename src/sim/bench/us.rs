//! The US dynamometer benches of MODEL.md §14.4 (`epa`, `epa_sc03`,
//! `epa_cold`): what each sets on the vehicle (test mass, what turns on
//! the rolls, the auxiliaries) and on the conditions (cell temperature, the
//! road load's density, warm tires), the cold test's sequence, and where a
//! bench trip's wall-side energy goes.

use super::Bench;
use crate::cycles::CycleSpec;
use crate::model::forces::{
    coastdown_reference_density_kgpm3, ideal_gas_density_kgpm3, COASTDOWN_REF_PRESSURE_PA,
};
use crate::model::vehicle::Vehicle;
use crate::model::ParamError;
use serde::Serialize;

/// Tyre rolling-resistance correction per K (ECE R117 / ISO 28580 for
/// passenger tyres), used for the cold cell's road (MODEL.md §14.4).
pub const TYRE_CORRECTION_PER_K: f64 = 0.008;
/// Reference temperature of the coast-down, °C.
const COASTDOWN_REF_C: f64 = 20.0;
/// Cabin setpoint of the cold test's heater, °C (**Decision** §14.4).
const COLD_CABIN_SETPOINT_C: f64 = 22.0;
/// Cell temperature of the 75 °F test (its 20–30 °C as 25 °C), °C.
pub(super) const EPA_AMBIENT_C: f64 = 25.0;
/// SC03's 95 °F, °C.
pub(super) const SC03_AMBIENT_C: f64 = 35.0;
/// The cold test's 20 °F, °C.
pub(super) const COLD_AMBIENT_C: f64 = -6.7;

impl Bench {
    /// The cycles the bench's procedure drives (MODEL.md §14.4), the first
    /// being the one a trip without a cycle runs: the 25 °C test's city,
    /// highway and US06 cycles, SC03, and the cold test's UDDS (its
    /// charge-depleting sequence is made of UDDS, [`cold_sequence`]). Empty
    /// for the road and the European benches, which drive any cycle.
    pub fn procedure_cycles(self) -> &'static [&'static str] {
        match self {
            Bench::Road | Bench::TypeApproval | Bench::Certification => &[],
            Bench::Epa => &["udds", "hwfet", "us06"],
            Bench::EpaSc03 => &["sc03"],
            Bench::EpaCold { .. } => &["udds"],
        }
    }

    /// Checks that `cycle` is one the bench's procedure drives, or a CSV
    /// trace: a built-in cycle other than the procedure's would carry the
    /// procedure's name without being its result (a bench without a cycle
    /// once ran the road's 3 × WLTC, and the cold test called it "N ×
    /// udds"). A CSV file is the user's own trace in the bench's cell (the
    /// steady 100 km/h of MODEL.md §14.5), named as the file.
    pub fn check_cycle(self, cycle: &CycleSpec) -> Result<(), ParamError> {
        let allowed = self.procedure_cycles();
        let name = cycle.to_string();
        if allowed.is_empty()
            || matches!(cycle, CycleSpec::File(_))
            || allowed.contains(&name.as_str())
        {
            return Ok(());
        }
        Err(ParamError::new(
            "cycle",
            name,
            format!(
                "{} or a CSV file on bench = \"{}\" (MODEL.md §14.4; other built-in cycles run \
                 on the road or the type-approval bench)",
                allowed.join(", "),
                self.name()
            ),
        ))
    }

    /// Whether the §8 Extension cabin model runs (SC03 and cold test).
    pub fn cabin_climate(self) -> bool {
        matches!(self, Bench::EpaSc03 | Bench::EpaCold { .. })
    }

    /// The air density the road load's F2 (or c_w·A) meets on a US bench,
    /// kg/m³: ρ_ref (the dyno applies the target coefficients unscaled,
    /// MODEL.md §14.1); the cold cell's road at −6.7 °C and 98.21 kPa
    /// (**Decision** §14.4).
    pub fn air_density_kgpm3(self) -> f64 {
        match self {
            Bench::EpaCold { .. } => {
                ideal_gas_density_kgpm3(COASTDOWN_REF_PRESSURE_PA, COLD_AMBIENT_C)
            }
            _ => coastdown_reference_density_kgpm3(),
        }
    }

    /// Factor on F0 (the warm rolling resistance) on a US bench: 1, and on
    /// the cold bench `1 + 0.008/K·(20 − (−6.7)) K` = 1.2136 (**Decision**
    /// §14.4).
    pub fn rolling_factor(self) -> f64 {
        match self {
            Bench::EpaCold { .. } => {
                1.0 + TYRE_CORRECTION_PER_K * (COASTDOWN_REF_C - COLD_AMBIENT_C)
            }
            _ => 1.0,
        }
    }

    /// The vehicle as a US bench tests it: mass = test mass (ETW), f_rot of
    /// what turns on the rolls, §8's climate lines off (the cabin model
    /// serves SC03 and the cold test), the base load in place of the other
    /// lines where the vehicle has one, F0 scaled for the cold cell and
    /// the heater's setpoint.
    pub(super) fn us_vehicle(self, mut v: Vehicle) -> Result<Vehicle, ParamError> {
        v.chassis.mass_kg = v.chassis.test_mass_kg;
        v.chassis.rotating_mass_factor = v.chassis.bench_rotating_mass_factor;
        let mut accessories = v.chassis.accessories.clone();
        let mut cabin = v.chassis.cabin.clone();
        let a = &mut accessories;
        a.air_conditioning_kw = 0.0;
        a.seat_heating_kw = 0.0;
        if let Some(base) = a.bench_base_load_kw {
            // The constant base load rides on the servo line (scaled 1.0 at
            // every step); instruments and lighting are in it.
            a.instruments_kw = 0.0;
            a.lighting_kw = 0.0;
            a.servo_steering_kw = base;
        }
        let f = self.rolling_factor();
        for c in &mut v.chassis.tire.c_warm {
            *c *= f;
        }
        if let Bench::EpaCold { .. } = self {
            cabin.heating_setpoint_c = COLD_CABIN_SETPOINT_C;
        }
        v.with_accessories(accessories, cabin)
    }
}

/// The key-off soak after each cycle of the cold test, s (MODEL.md §16.1;
/// 40 CFR 600.116-12(a)(11): 10 min).
pub const COLD_SOAK_S: f64 = 600.0;

/// The cold test's sequence on `route` (one cycle at a fixed cell
/// temperature): `cycles` runs of it, each but the last followed by a
/// [`COLD_SOAK_S`] key-off soak at standstill (MODEL.md §16.1). One cycle
/// is the route itself. The trip ends where the battery's usable energy
/// runs out; the result is the energy per km of the whole sequence.
pub fn cold_sequence(route: &crate::sim::Route, cycles: usize) -> crate::sim::Route {
    if cycles <= 1 {
        return route.clone();
    }
    let n = route.steps();
    let soak = (COLD_SOAK_S / route.dt_s).round() as usize;
    let total = cycles * n + (cycles - 1) * soak;
    let mut r = route.clone();
    r.cycle_name = format!("{cycles}*{}", route.cycle_name);
    r.target_mps = Vec::with_capacity(total + 1);
    r.key_off = Vec::with_capacity(total);
    for i in 0..cycles {
        r.target_mps.extend_from_slice(&route.target_mps[..n]);
        r.key_off.extend(std::iter::repeat_n(false, n));
        if i + 1 < cycles {
            r.target_mps.extend(std::iter::repeat_n(0.0, soak));
            r.key_off.extend(std::iter::repeat_n(true, soak));
        }
    }
    r.target_mps.push(route.target_mps[n]);
    r.ambient_c = vec![route.departure_ambient_c; total];
    r.daylight = vec![route.daylight.first().copied().unwrap_or(true); total];
    r.nominal_distance_m = route.nominal_distance_m * cycles as f64;
    r
}

/// Where a trip's wall-side energy goes, kWh (MODEL.md §14.4): the work at
/// the wheels and the loss of each component, from the step records.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct LossBreakdown {
    /// Positive work at the wheels, kWh.
    pub wheel_positive_kwh: f64,
    /// Driveline losses (both directions), kWh.
    pub driveline_kwh: f64,
    /// Motor losses, kWh.
    pub motor_kwh: f64,
    /// Inverter losses, kWh.
    pub inverter_kwh: f64,
    /// Auxiliaries and heaters (DC), kWh.
    pub auxiliaries_kwh: f64,
    /// Battery losses (stored energy debited − DC energy delivered, net), kWh.
    pub battery_kwh: f64,
    /// Charger losses (wall − stored), kWh.
    pub charger_kwh: f64,
    /// Friction brakes, kWh.
    pub friction_brakes_kwh: f64,
    /// Recuperated at the wheels into the generator (negative wheel work not
    /// taken by the friction brakes), kWh.
    pub regenerated_wheel_kwh: f64,
}

impl LossBreakdown {
    /// From a trip's `records` at step `dt_s`, its net stored energy and
    /// the vehicle's charge and charger efficiencies.
    pub fn from_records(
        records: &[crate::sim::record::StepRecord],
        dt_s: f64,
        net_stored_kwh: f64,
        eta_charge: f64,
        eta_charger: f64,
    ) -> Self {
        let k = dt_s / 3.6e6;
        let mut b = LossBreakdown::default();
        let mut dc = 0.0;
        for r in records {
            // A drive without a motor (CNG) has none of its losses.
            let m = r.drive.traction().copied().unwrap_or_default();
            let shaft = m.motor_torque_nm * m.motor_speed_radps;
            b.wheel_positive_kwh += r.wheel_power_w.max(0.0) * k;
            // Motoring: T·ω − P_wheel; generating: T·ω − T·ω/η_drive, where
            // P_wheel + friction = T·ω/η_drive is the generator's share.
            b.driveline_kwh += (shaft - (r.wheel_power_w + r.brake_friction_w)) * k;
            b.motor_kwh += (m.motor_electrical_w - shaft) * k;
            b.inverter_kwh += (r.drive_dc_w - m.motor_electrical_w) * k;
            b.auxiliaries_kwh += (r.accessory_w + r.heater_w) * k;
            b.friction_brakes_kwh += r.brake_friction_w * k;
            b.regenerated_wheel_kwh += (-(r.wheel_power_w + r.brake_friction_w)).max(0.0) * k;
            dc += r.battery_w * k;
        }
        b.battery_kwh = net_stored_kwh - dc;
        b.charger_kwh = crate::model::epa::wall_energy(net_stored_kwh, eta_charge, eta_charger)
            - net_stored_kwh;
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn cold_cell_factors() {
        // MODEL.md §14.4: ×1.1002 on F2, ×1.2136 on F0.
        let cold = Bench::EpaCold { cycles: None };
        let rho = cold.air_density_kgpm3() / Bench::Epa.air_density_kgpm3();
        assert_relative_eq!(rho, 1.1002, epsilon = 5e-5);
        assert_relative_eq!(cold.rolling_factor(), 1.2136, epsilon = 1e-12);
        assert_eq!(Bench::Epa.rolling_factor(), 1.0);
    }

    #[test]
    fn each_bench_drives_its_procedures_cycles() {
        // MODEL.md §14.4: epa with udds, hwfet, us06; SC03; the cold test's UDDS.
        let spec = |s: &str| CycleSpec::parse(s).unwrap();
        let cold = Bench::EpaCold { cycles: None };
        for (bench, ok, bad) in [
            (Bench::Epa, "hwfet", "sc03"),
            (Bench::EpaSc03, "sc03", "udds"),
            (cold, "udds", "3*udds"),
        ] {
            assert!(bench.check_cycle(&spec(ok)).is_ok(), "{bench:?} {ok}");
            assert!(bench.check_cycle(&spec("file:x.csv")).is_ok(), "{bench:?}");
            let e = bench.check_cycle(&spec(bad)).unwrap_err();
            assert_eq!(e.field, "cycle", "{bench:?}");
        }
        for b in [Bench::Road, Bench::TypeApproval, Bench::Certification] {
            assert!(b.check_cycle(&spec("3*wltc")).is_ok(), "{b:?}");
        }
        assert_eq!(cold.procedure_cycles()[0], "udds");
    }
}
