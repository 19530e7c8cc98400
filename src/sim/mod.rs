//! One trip: the backward-facing step loop of MODEL.md §1, the trace-miss
//! handling, the battery heating strategies and the summary.
//!
//! Pure: no IO, no threads. [`config`] turns names into the inputs here.
//!
//! Sign conventions (as in [`crate::model`]): wheel power > 0 drives; motor
//! torque > 0 motors; battery power > 0 discharges.

pub mod config;
pub mod record;
pub mod summary;

use crate::climate::{Climate, Daylight};
use crate::cycles::Cycle;
use crate::model::accessories::{Accessories, AccessoryPower};
use crate::model::forces::{
    air_density_kgpm3, drag_force_n, grade_force_n, inertia_force_n, rolling_force_n,
};
use crate::model::terrain::ElevationProfile;
use crate::model::tire::{rolling_coefficient, weather_tire_step_c, Surface};
use crate::model::vehicle::Vehicle;
use record::{NoRecord, Recorder, StepRecord};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use summary::{TripStatus, TripSummary};

/// Model variant (MODEL.md, introduction).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// The 2021 model as specified (default).
    #[default]
    Paper2021,
    /// Every extension on: cabin climate, battery thermal management, weather-driven tire temperature.
    Extended,
}

impl Variant {
    /// Name as in specs.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Paper2021 => "paper2021",
            Variant::Extended => "extended",
        }
    }
}

/// Extension switches (each also settable on its own).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Extensions {
    /// Cabin heating/cooling model replaces the air-conditioning line (MODEL.md §8).
    pub cabin_climate: bool,
    /// Pack cooling above the threshold at a COP (MODEL.md §7).
    pub battery_thermal_management: bool,
    /// State-based tire temperature that follows the weather (MODEL.md §2).
    pub weather_tire_temperature: bool,
}

/// Battery heating strategy (MODEL.md §7, **Decision**).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum HeatingStrategy {
    /// Never heat.
    None,
    /// Raise the battery by min(15 K, T0 − T) at departure, drawn from the battery.
    Preheat,
    /// A resistive heater from departure until the battery reaches T0.
    EnRoute,
    /// Below T0: the cheaper of preheat and en route; otherwise none (default).
    #[default]
    Auto,
    /// The least stored energy among none, preheat by 1, 2, … K and en route.
    Optimal,
}

impl HeatingStrategy {
    /// Name as in specs.
    pub fn name(self) -> &'static str {
        match self {
            HeatingStrategy::None => "none",
            HeatingStrategy::Preheat => "preheat",
            HeatingStrategy::EnRoute => "en_route",
            HeatingStrategy::Auto => "auto",
            HeatingStrategy::Optimal => "optimal",
        }
    }
}

/// Vehicle-independent conditions of a trip, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Conditions {
    /// Road surface.
    pub surface: Surface,
    /// Base altitude, m.
    pub base_altitude_m: f64,
    /// Constant head wind, m/s.
    pub head_wind_mps: f64,
    /// Ideal-gas temperature correction of air density.
    pub air_density_uses_temperature: bool,
    /// Heating strategy.
    pub heating: HeatingStrategy,
    /// SoC at departure.
    pub start_soc: f64,
    /// Extensions.
    pub extensions: Extensions,
    /// Accessories on (off on the type-approval bench).
    pub accessories_on: bool,
    /// Tires warm from the start (type-approval bench).
    pub warm_tires: bool,
    /// Battery temperature at departure, °C (default: ambient at departure).
    pub battery_start_c: Option<f64>,
}

/// Where ambient temperature and daylight come from.
#[derive(Debug, Clone, Copy)]
pub enum Ambient<'a> {
    /// From a climate at a departure instant.
    Climate {
        /// The climate.
        climate: &'a Climate,
        /// Departure, seconds since 2021-01-01 00:00 local standard time.
        departure_std_s: f64,
        /// Daylight rule.
        daylight: &'a Daylight,
    },
    /// A constant temperature (test bench).
    Fixed {
        /// Ambient temperature, °C.
        ambient_c: f64,
        /// Day or night throughout.
        daylight: bool,
    },
}

/// Everything of a trip that does not depend on the vehicle, precomputed
/// once: the target trace at the step, ambient temperature and daylight at
/// each step's mid-time, and the elevation profile.
#[derive(Debug, Clone)]
pub struct Route {
    /// Name of the cycle.
    pub cycle_name: String,
    /// Step, s.
    pub dt_s: f64,
    /// Target speed at the step boundaries, m/s (`n + 1` values).
    pub target_mps: Vec<f64>,
    /// Ambient temperature at each step's mid-time, °C (`n` values).
    pub ambient_c: Vec<f64>,
    /// Daylight at each step's mid-time (`n` values).
    pub daylight: Vec<bool>,
    /// Ambient temperature at departure, °C.
    pub departure_ambient_c: f64,
    /// Departure instant, seconds since 2021-01-01 00:00 local standard time (NaN on the bench).
    pub departure_std_s: f64,
    /// Elevation profile along the road.
    pub profile: Arc<ElevationProfile>,
    /// Distance of the cycle, m.
    pub nominal_distance_m: f64,
}

impl Route {
    /// Builds the route of `cycle` at step `dt_s` (a finer step interpolates the cycle linearly).
    pub fn new(
        cycle: &Cycle,
        dt_s: f64,
        profile: Arc<ElevationProfile>,
        ambient: Ambient<'_>,
    ) -> Self {
        let n = (cycle.duration_s() / dt_s).round() as usize;
        let target_mps: Vec<f64> = if dt_s == 1.0 {
            cycle.speed_mps[..=n.min(cycle.speed_mps.len().saturating_sub(1))].to_vec()
        } else {
            (0..=n).map(|k| cycle.speed_at(k as f64 * dt_s)).collect()
        };
        let n = target_mps.len().saturating_sub(1);
        let (ambient_c, daylight, departure_ambient_c, departure_std_s) = match ambient {
            Ambient::Climate {
                climate,
                departure_std_s,
                daylight,
            } => (
                climate.ambient_series(departure_std_s, dt_s, n),
                climate.daylight_series(departure_std_s, dt_s, n, daylight),
                climate.ambient_c(departure_std_s),
                departure_std_s,
            ),
            Ambient::Fixed {
                ambient_c,
                daylight,
            } => (vec![ambient_c; n], vec![daylight; n], ambient_c, f64::NAN),
        };
        Self {
            cycle_name: cycle.name.clone(),
            dt_s,
            target_mps,
            ambient_c,
            daylight,
            departure_ambient_c,
            departure_std_s,
            profile,
            nominal_distance_m: cycle.distance_m(),
        }
    }

    /// Number of steps.
    pub fn steps(&self) -> usize {
        self.ambient_c.len()
    }
}

/// The heating that one simulation applies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Heat {
    /// No heating.
    None,
    /// Preheat by this many kelvin at departure.
    Preheat(f64),
    /// En-route heater until T0.
    EnRoute,
}

impl Heat {
    fn name(self) -> &'static str {
        match self {
            Heat::None => "none",
            Heat::Preheat(_) => "preheat",
            Heat::EnRoute => "en_route",
        }
    }
}

/// Result of driving one step at a given acceleration.
#[derive(Debug, Clone, Copy, Default)]
struct DriveStep {
    a: f64,
    v1: f64,
    v_avg: f64,
    ds: f64,
    h1: f64,
    sin_a: f64,
    f_air: f64,
    f_roll: f64,
    f_grade: f64,
    f_in: f64,
    p_wheel: f64,
    omega: f64,
    torque: f64,
    p_el: f64,
    p_dc: f64,
    friction_w: f64,
    feasible: bool,
}

/// Constants of one simulation, derived once from vehicle and conditions.
struct Plant<'a> {
    v: &'a Vehicle,
    route: &'a Route,
    dt: f64,
    m: f64,
    m_frot: f64,
    c_warm: f64,
    rho_flat: Option<f64>,
    base_alt: f64,
    wind: f64,
    rho_temp: bool,
    flat: bool,
}

impl Plant<'_> {
    /// Drives one step from speed `v0` at position `s0` (elevation `h0`) with
    /// acceleration `a`. `p_other_w`: other DC loads; `charge_allow_w`: the
    /// most the battery may take (positive).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn drive(
        &self,
        v0: f64,
        a: f64,
        s0: f64,
        h0: f64,
        c_r: f64,
        ambient_c: f64,
        p_other_w: f64,
        charge_allow_w: f64,
    ) -> DriveStep {
        let dt = self.dt;
        let v1 = (v0 + a * dt).max(0.0);
        let a = (v1 - v0) / dt;
        let v_avg = 0.5 * (v0 + v1);
        let ds = v_avg * dt;
        let (h1, sin_a) = if self.flat || ds <= 0.0 {
            (h0, 0.0)
        } else {
            let h1 = self.route.profile.elevation_m(s0 + ds);
            (h1, ((h1 - h0) / ds).clamp(-1.0, 1.0))
        };
        let cos_a = (1.0 - sin_a * sin_a).sqrt();
        let rho = match self.rho_flat {
            Some(r) => r,
            None => air_density_kgpm3(self.base_alt + 0.5 * (h0 + h1), ambient_c, self.rho_temp),
        };
        let v = self.v;
        let f_air = drag_force_n(v.drag_coefficient, v.frontal_area_m2, rho, v_avg, self.wind);
        let f_roll = if v_avg > 0.0 {
            rolling_force_n(c_r, self.m, cos_a)
        } else {
            0.0
        };
        let f_grade = grade_force_n(self.m, sin_a);
        let f_in = inertia_force_n(self.m, v.rotating_mass_factor, a);
        let p_wheel = (f_air + f_roll + f_grade + f_in) * v_avg;
        let omega = v.driveline.motor_speed_radps(v_avg);
        let mut s = DriveStep {
            a,
            v1,
            v_avg,
            ds,
            h1,
            sin_a,
            f_air,
            f_roll,
            f_grade,
            f_in,
            p_wheel,
            omega,
            feasible: true,
            ..Default::default()
        };
        if p_wheel > 0.0 {
            let torque = v.driveline.shaft_power_w(p_wheel) / omega;
            let p_el = v.motor.electrical_power_w(torque, omega);
            let p_dc = v.inverter.dc_power_w(p_el);
            s.torque = torque;
            s.p_el = p_el;
            s.p_dc = p_dc;
            s.feasible = omega <= v.motor.max_speed_radps()
                && torque <= v.motor.max_torque_nm(omega)
                && p_dc <= v.inverter.peak_power_w
                && p_dc + p_other_w <= v.battery.max_discharge_w;
        } else if p_wheel < 0.0 {
            // Recuperation first, within the generator's torque limit ...
            let mut torque =
                (v.driveline.shaft_power_w(p_wheel) / omega).max(-v.motor.max_torque_nm(omega));
            let mut p_el = v.motor.electrical_power_w(torque, omega);
            if p_el >= 0.0 {
                // Slow, light braking: the losses would exceed the braking
                // power, so the generator stays off (MODEL.md §1).
                torque = 0.0;
                p_el = 0.0;
            }
            let mut p_dc = v.inverter.dc_power_w(p_el);
            // ... and within the inverter's peak and the battery's charge limit
            // (net of the other loads, which regeneration feeds first).
            let p_dc_min = -(v.inverter.peak_power_w.min(charge_allow_w + p_other_w));
            if p_dc < p_dc_min {
                if p_dc_min >= 0.0 {
                    torque = 0.0;
                    p_el = 0.0;
                    p_dc = 0.0;
                } else {
                    // P_dc(T) is continuous with P_dc(0) = 0 > p_dc_min: bisect on torque.
                    let (mut lo, mut hi) = (torque, 0.0);
                    for _ in 0..48 {
                        let mid = 0.5 * (lo + hi);
                        let pdc = v
                            .inverter
                            .dc_power_w(v.motor.electrical_power_w(mid, omega));
                        if pdc < p_dc_min {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    torque = hi;
                    p_el = v.motor.electrical_power_w(torque, omega);
                    p_dc = v.inverter.dc_power_w(p_el);
                    if p_el >= 0.0 {
                        torque = 0.0;
                        p_el = 0.0;
                        p_dc = 0.0;
                    }
                }
            }
            s.torque = torque;
            s.p_el = p_el;
            s.p_dc = p_dc;
            // Friction brakes take the rest: wheel power minus what the generator absorbed.
            s.friction_w = -(p_wheel - torque * omega / v.driveline.efficiency);
        }
        s
    }
}

/// Simulates the trip once with the heating `heat`.
pub fn simulate<R: Recorder>(
    v: &Vehicle,
    route: &Route,
    c: &Conditions,
    heat: Heat,
    rec: &mut R,
) -> TripSummary {
    let dt = route.dt_s;
    let b = &v.battery;
    let flat = route.profile.length_m() == 0.0
        && route.profile.elevation_m(0.0) == 0.0
        && route.profile.net_rise_m() == 0.0;
    let plant = Plant {
        v,
        route,
        dt,
        m: v.mass_kg,
        m_frot: v.mass_kg * v.rotating_mass_factor,
        c_warm: v.tire.c_warm(c.surface),
        rho_flat: if flat && !c.air_density_uses_temperature {
            Some(air_density_kgpm3(c.base_altitude_m, 15.0, false))
        } else {
            None
        },
        base_alt: c.base_altitude_m,
        wind: c.head_wind_mps,
        rho_temp: c.air_density_uses_temperature,
        flat,
    };
    let accessories = if c.accessories_on {
        // Ratings were validated when the vehicle was built.
        Accessories::new(
            &v.accessories,
            c.extensions.cabin_climate.then_some(&v.cabin),
        )
        .unwrap_or_else(|_| Accessories::off())
    } else {
        Accessories::off()
    };
    let t0_c = b.voltage.t0_c;
    let e_min = b.soc_min * b.rated_j;
    let e_max = b.soc_max * b.rated_j;
    let mut e = c.start_soc * b.rated_j;
    let t_dep = route.departure_ambient_c;
    let mut t_batt = c.battery_start_c.unwrap_or(t_dep);
    let tire0 = if c.warm_tires { v.tire.t_end_c } else { t_dep };
    let mut t_tire = tire0;
    let tire_decay = (-dt / v.tire.tau_s).exp();

    // Accumulators, J (or J of stored energy).
    let mut acc = Acc::default();
    let mut preheat_k = 0.0;
    if let Heat::Preheat(dk) = heat {
        let q = b.preheat_energy_j(dk);
        // Drawn from the battery before departure at its (cold) voltage.
        let debit = b.stored_debit_j(q, 1.0, b.voltage.voltage(1.0 - e / b.rated_j, t_batt));
        e -= debit;
        acc.heat_stored += debit;
        acc.heating_dc += q;
        acc.dis_dc += q;
        acc.dis_stored += debit;
        t_batt += dk;
        preheat_k = dk;
    }
    let start_soc = e / b.rated_j;
    let start_batt_c = t_batt;
    let mut heater_on = matches!(heat, Heat::EnRoute) && t_batt < t0_c;
    let mut max_t_batt = t_batt;

    let n = route.steps();
    let mut vel = route.target_mps[0];
    let mut s_pos = 0.0;
    let mut h0 = route.profile.elevation_m(0.0);
    let mut status = TripStatus::Completed;
    let mut steps = 0u64;
    let mut aux_sum = AccessoryPower::default();

    for k in 0..n {
        let amb = route.ambient_c[k];
        let aux = accessories.power(amb, route.daylight[k]);
        let aux_w = aux.total_w();
        let heater_w = if heater_on { b.heater_w } else { 0.0 };
        let p_other = aux_w + heater_w;
        let c_r = rolling_coefficient(plant.c_warm, v.tire.k_cold, t_tire, v.tire.t_ref_c);
        let volt = b.voltage.voltage(1.0 - e / b.rated_j, t_batt);
        let charge_allow = b
            .max_charge_w
            .min(((e_max - e) * volt / (b.eta_charge * dt)).max(0.0));
        let target = route.target_mps[k + 1];
        let a_dem = (target - vel) / dt;
        let mut st = plant.drive(vel, a_dem, s_pos, h0, c_r, amb, p_other, charge_allow);
        if !st.feasible {
            // Trace miss: accelerate at the limit (the largest feasible a).
            acc.miss_steps += 1;
            let resist = drag_force_n(
                v.drag_coefficient,
                v.frontal_area_m2,
                plant.rho_flat.unwrap_or(1.2),
                vel,
                plant.wind,
            ) + rolling_force_n(c_r, plant.m, 1.0);
            let a_zero = -(resist + grade_force_n(plant.m, st.sin_a)) / plant.m_frot;
            let mut lo = a_zero.max(-vel / dt).min(a_dem);
            let mut lo_step = plant.drive(vel, lo, s_pos, h0, c_r, amb, p_other, charge_allow);
            if !lo_step.feasible {
                lo = -vel / dt;
                lo_step = plant.drive(vel, lo, s_pos, h0, c_r, amb, p_other, charge_allow);
            }
            if !lo_step.feasible {
                // Not even coasting to a stop is possible: the battery cannot
                // meet the demand (e.g. its loads exceed its power limit).
                status = TripStatus::BatteryEmpty;
                break;
            }
            let mut hi = a_dem;
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                let m = plant.drive(vel, mid, s_pos, h0, c_r, amb, p_other, charge_allow);
                if m.feasible {
                    lo = mid;
                    lo_step = m;
                } else {
                    hi = mid;
                }
            }
            st = lo_step;
        }
        let mut p_batt = st.p_dc + p_other;
        // Battery thermal model, explicit over the step from the start state.
        let cap = b.heat_capacity_jpk;
        let q_in = b.heat_w(p_batt) + heater_w - b.conductance_wpk * (t_batt - amb);
        let mut t_next = t_batt + q_in * dt / cap;
        let mut cool_w = 0.0;
        if c.extensions.battery_thermal_management && t_next > b.cooling_threshold_c {
            let removed_w = (t_next - b.cooling_threshold_c) * cap / dt;
            t_next = b.cooling_threshold_c;
            cool_w = removed_w / b.cooling_cop;
            p_batt += cool_w;
        }
        let debit = b.stored_debit_j(p_batt, dt, volt);
        if e - debit < e_min {
            status = TripStatus::BatteryEmpty;
            break;
        }
        e -= debit;
        steps += 1;

        // Attribution: the step as it would have been without regeneration.
        let p_trac_pos = st.p_dc.max(0.0);
        let p_thermal = heater_w + cool_w;
        let p_norec = p_trac_pos + aux_w + p_thermal;
        let d_norec = if p_norec > 0.0 {
            b.stored_debit_j(p_norec, dt, volt)
        } else {
            0.0
        };
        acc.recuperated += d_norec - debit;
        if p_norec > 0.0 {
            let per_w = d_norec / p_norec;
            acc.aux_stored += aux_w * per_w;
            acc.heat_stored += p_thermal * per_w;
            if p_trac_pos > 0.0 {
                let trac = p_trac_pos * per_w;
                let pa = (st.f_air * st.v_avg).max(0.0);
                let pr = (st.f_roll * st.v_avg).max(0.0);
                let pg = (st.f_grade * st.v_avg).max(0.0);
                let pi = (st.f_in * st.v_avg).max(0.0);
                let sum = pa + pr + pg + pi;
                if sum > 0.0 {
                    let f = trac / sum;
                    acc.trac_air += pa * f;
                    acc.trac_roll += pr * f;
                    acc.trac_grade += pg * f;
                    acc.trac_inertia += pi * f;
                }
            }
        }
        if p_batt >= 0.0 {
            acc.dis_dc += p_batt * dt;
            acc.dis_stored += debit;
        } else {
            acc.into_battery += -debit;
        }
        acc.drive_dc += st.p_dc * dt;
        acc.pos_wheel += st.p_wheel.max(0.0) * dt;
        acc.neg_wheel += (-st.p_wheel).max(0.0) * dt;
        acc.w_air += st.f_air * st.v_avg * dt;
        acc.w_roll += st.f_roll * st.v_avg * dt;
        acc.w_grade += st.f_grade * st.v_avg * dt;
        acc.w_inertia += st.f_in * st.v_avg * dt;
        acc.friction += st.friction_w * dt;
        acc.heating_dc += heater_w * dt;
        acc.cooling_dc += cool_w * dt;
        acc.ambient += amb;
        acc.target_dist += 0.5 * (route.target_mps[k] + target) * dt;
        acc.shortfall = acc.shortfall.max(target - st.v1);
        aux_sum.air_conditioning_w += aux.air_conditioning_w;
        aux_sum.seat_heating_w += aux.seat_heating_w;
        aux_sum.instruments_w += aux.instruments_w;
        aux_sum.lighting_w += aux.lighting_w;
        aux_sum.servo_steering_w += aux.servo_steering_w;
        aux_sum.cabin_heating_w += aux.cabin_heating_w;
        aux_sum.blower_w += aux.blower_w;

        if R::ACTIVE {
            rec.record(&StepRecord {
                time_s: (k + 1) as f64 * dt,
                target_speed_mps: target,
                speed_mps: st.v1,
                accel_mps2: st.a,
                position_m: s_pos + st.ds,
                elevation_m: st.h1,
                grade_frac: st.sin_a,
                ambient_c: amb,
                tire_c: t_tire,
                battery_c: t_batt,
                c_r,
                f_air_n: st.f_air,
                f_roll_n: st.f_roll,
                f_grade_n: st.f_grade,
                f_inertia_n: st.f_in,
                wheel_power_w: st.p_wheel,
                motor_speed_radps: st.omega,
                motor_torque_nm: st.torque,
                motor_efficiency: v.motor.efficiency(st.torque, st.omega),
                motor_electrical_w: st.p_el,
                drive_dc_w: st.p_dc,
                accessory_w: aux_w,
                heater_w: p_thermal,
                battery_w: p_batt,
                voltage_norm: volt,
                soc: e / b.rated_j,
                brake_friction_w: st.friction_w,
            });
        }

        // Advance the state.
        t_batt = t_next;
        max_t_batt = max_t_batt.max(t_batt);
        heater_on = heater_on && t_batt < t0_c;
        t_tire = if c.warm_tires {
            t_tire
        } else if c.extensions.weather_tire_temperature {
            weather_tire_step_c(
                t_tire,
                amb,
                v.tire.running_rise_k,
                st.v_avg > 0.0,
                tire_decay,
            )
        } else {
            // Closed form in time since departure, as in the source; the
            // recurrence T_{k+1} = T_end + (T_k − T_end)·e^{−dt/t0} is exact.
            v.tire.t_end_c + (t_tire - v.tire.t_end_c) * tire_decay
        };
        vel = st.v1;
        s_pos += st.ds;
        h0 = st.h1;
    }

    let kwh = 1.0 / 3.6e6;
    let net_kwh = (c.start_soc * b.rated_j - e) * kwh;
    let dist_m = s_pos;
    let without = acc.trac_air
        + acc.trac_roll
        + acc.trac_grade
        + acc.trac_inertia
        + acc.aux_stored
        + acc.heat_stored;
    let share = |x: f64| if without > 0.0 { x / without } else { 0.0 };
    let credited_total = without - acc.recuperated;
    let gi = acc.trac_grade + acc.trac_inertia;
    let credit = |x: f64| {
        if gi > 0.0 {
            x - acc.recuperated * x / gi
        } else {
            x
        }
    };
    let share_c = |x: f64| {
        if credited_total > 0.0 {
            x / credited_total
        } else {
            0.0
        }
    };
    let duration_s = steps as f64 * dt;
    let consumption = if dist_m > 0.0 {
        net_kwh / (dist_m / 1e5)
    } else {
        0.0
    };
    TripSummary {
        status,
        steps,
        dt_s: dt,
        distance_km: dist_m / 1e3,
        target_distance_km: acc.target_dist / 1e3,
        duration_s,
        mass_kg: v.mass_kg,
        battery_energy_kwh: net_kwh,
        consumption_kwh_per_100km: consumption,
        range_km: if consumption > 0.0 {
            b.usable_j() * kwh / consumption * 100.0
        } else {
            f64::INFINITY
        },
        usable_capacity_kwh: b.usable_j() * kwh,
        start_soc,
        end_soc: e / b.rated_j,
        recuperated_kwh: acc.recuperated * kwh,
        energy_into_battery_kwh: acc.into_battery * kwh,
        recuperation_factor: if acc.neg_wheel > 0.0 {
            acc.recuperated / acc.neg_wheel
        } else {
            0.0
        },
        energy_without_recuperation_kwh: without * kwh,
        battery_efficiency: if acc.dis_stored > 0.0 {
            acc.dis_dc / acc.dis_stored
        } else {
            0.0
        },
        traction_kwh: (acc.trac_air + acc.trac_roll + acc.trac_grade + acc.trac_inertia
            - acc.recuperated)
            * kwh,
        accessories_kwh: acc.aux_stored * kwh,
        heating_kwh: acc.heat_stored * kwh,
        share_air: share(acc.trac_air),
        share_rolling: share(acc.trac_roll),
        share_gravity: share(acc.trac_grade),
        share_inertia: share(acc.trac_inertia),
        share_accessories: share(acc.aux_stored),
        share_heating: share(acc.heat_stored),
        share_air_credited: share_c(acc.trac_air),
        share_rolling_credited: share_c(acc.trac_roll),
        share_gravity_credited: share_c(credit(acc.trac_grade)),
        share_inertia_credited: share_c(credit(acc.trac_inertia)),
        share_accessories_credited: share_c(acc.aux_stored),
        share_heating_credited: share_c(acc.heat_stored),
        air_conditioning_dc_kwh: aux_sum.air_conditioning_w * dt * kwh,
        seat_heating_dc_kwh: aux_sum.seat_heating_w * dt * kwh,
        instruments_dc_kwh: aux_sum.instruments_w * dt * kwh,
        lighting_dc_kwh: aux_sum.lighting_w * dt * kwh,
        servo_steering_dc_kwh: aux_sum.servo_steering_w * dt * kwh,
        cabin_heating_dc_kwh: (aux_sum.cabin_heating_w + aux_sum.blower_w) * dt * kwh,
        accessories_dc_kwh: aux_sum.total_w() * dt * kwh,
        heating_strategy: heat.name(),
        preheat_k,
        heating_dc_kwh: acc.heating_dc * kwh,
        cooling_dc_kwh: acc.cooling_dc * kwh,
        max_speed_shortfall_kmh: acc.shortfall.max(0.0) * 3.6,
        distance_lost_km: (acc.target_dist - dist_m) / 1e3,
        trace_miss_steps: acc.miss_steps,
        mean_ambient_c: if steps > 0 {
            acc.ambient / steps as f64
        } else {
            route.departure_ambient_c
        },
        start_battery_c: start_batt_c,
        max_battery_c: max_t_batt,
        positive_wheel_kwh: acc.pos_wheel * kwh,
        negative_wheel_kwh: acc.neg_wheel * kwh,
        work_air_kwh: acc.w_air * kwh,
        work_rolling_kwh: acc.w_roll * kwh,
        work_gravity_kwh: acc.w_grade * kwh,
        work_inertia_kwh: acc.w_inertia * kwh,
        brake_friction_kwh: acc.friction * kwh,
        drive_dc_kwh: acc.drive_dc * kwh,
    }
}

#[derive(Debug, Default)]
struct Acc {
    trac_air: f64,
    trac_roll: f64,
    trac_grade: f64,
    trac_inertia: f64,
    aux_stored: f64,
    heat_stored: f64,
    recuperated: f64,
    into_battery: f64,
    dis_dc: f64,
    dis_stored: f64,
    drive_dc: f64,
    pos_wheel: f64,
    neg_wheel: f64,
    w_air: f64,
    w_roll: f64,
    w_grade: f64,
    w_inertia: f64,
    friction: f64,
    heating_dc: f64,
    cooling_dc: f64,
    ambient: f64,
    target_dist: f64,
    shortfall: f64,
    miss_steps: u64,
}

/// The heating candidates a strategy compares, given the battery's
/// temperature at departure.
pub fn heating_candidates(strategy: HeatingStrategy, t_batt_c: f64, v: &Vehicle) -> Vec<Heat> {
    let t0 = v.battery.voltage.t0_c;
    let max_k = v.battery.max_preheat_k.min(t0 - t_batt_c);
    if max_k.is_nan() || max_k <= 0.0 {
        // At or above T0 heating brings nothing (f1, f2 saturate).
        return vec![Heat::None];
    }
    match strategy {
        HeatingStrategy::None => vec![Heat::None],
        HeatingStrategy::Preheat => vec![Heat::Preheat(max_k)],
        HeatingStrategy::EnRoute => vec![Heat::EnRoute],
        HeatingStrategy::Auto => vec![Heat::Preheat(max_k), Heat::EnRoute],
        HeatingStrategy::Optimal => {
            let mut c = vec![Heat::None];
            let mut k = 1.0;
            while k < max_k {
                c.push(Heat::Preheat(k));
                k += 1.0;
            }
            c.push(Heat::Preheat(max_k));
            c.push(Heat::EnRoute);
            c
        }
    }
}

/// Runs the trip with the conditions' heating strategy: simulates every
/// candidate, keeps the one that consumes the least stored energy (a
/// completed trip beats one that ran empty), and records only that one.
pub fn run_trip<R: Recorder>(
    v: &Vehicle,
    route: &Route,
    c: &Conditions,
    rec: &mut R,
) -> TripSummary {
    let t_batt = c.battery_start_c.unwrap_or(route.departure_ambient_c);
    let candidates = heating_candidates(c.heating, t_batt, v);
    if candidates.len() == 1 {
        return simulate(v, route, c, candidates[0], rec);
    }
    let mut best: Option<(Heat, TripSummary)> = None;
    for h in candidates {
        let s = simulate(v, route, c, h, &mut NoRecord);
        let better = match &best {
            None => true,
            Some((_, b)) => {
                (s.status != TripStatus::Completed, s.battery_energy_kwh)
                    < (b.status != TripStatus::Completed, b.battery_energy_kwh)
            }
        };
        if better {
            best = Some((h, s));
        }
    }
    // `candidates` has at least two entries, so `best` is set; the fallback
    // is lazy (an eager `unwrap_or` argument would simulate a third time).
    let (h, s) =
        best.unwrap_or_else(|| (Heat::None, simulate(v, route, c, Heat::None, &mut NoRecord)));
    if R::ACTIVE {
        simulate(v, route, c, h, rec)
    } else {
        s
    }
}
