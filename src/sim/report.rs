//! The trip summary from a finished simulation (MODEL.md §12, §13.6): the
//! road-side and battery fields every drive shares, then the drive's own
//! ([`Summarize`]).

use super::kernel::{Lane, Plant, RouteSums};
use super::summary::TripSummary;
use super::{Conditions, Heat};
use crate::model::battery::BatteryState;
use crate::model::bev::BevDrive;
use crate::model::cng::CngState;
use crate::model::cng_drive::CngDrive;
use crate::model::drive::Drive;
use crate::model::epa;
use crate::model::fcev::{FcevDrive, FcevState};
use crate::sim::summary::{CabinSummary, CngSummary, FcevSummary};
use crate::sim::Route;

/// Cycles of a sequence with key-off soaks begun within the first `steps`
/// steps (the key turned on): 1 for a route without soaks.
fn cycles_started(route: &Route, steps: u64) -> u64 {
    if route.key_off.is_empty() {
        return 1;
    }
    let mut n = 0;
    let mut off = true;
    for &k in &route.key_off[..(steps as usize).min(route.key_off.len())] {
        if off && !k {
            n += 1;
        }
        off = k;
    }
    n
}

/// What the summary needs of a drive besides [`Drive`].
pub(super) trait Summarize: Drive {
    /// The drive's name (`bev`, `fcev`, `cng`).
    const NAME: &'static str;
    /// The drive's battery in state `s` (the BEV's traction battery, the
    /// FCEV's buffer).
    fn battery_state(s: &Self::State) -> BatteryState;
    /// The energy a finished simulation took, J (the heating strategies
    /// keep the candidate that took least).
    fn spent_j(&self, lane: &Lane<Self::State>, c: &Conditions, rated_j: f64) -> f64;
    /// Adds the drive's own fields to `out`.
    fn finish(&self, out: &mut TripSummary, lane: &Lane<Self::State>, c: &Conditions);
}

impl Summarize for BevDrive<'_> {
    const NAME: &'static str = "bev";

    fn battery_state(s: &BatteryState) -> BatteryState {
        *s
    }

    /// The net stored energy.
    fn spent_j(&self, lane: &Lane<BatteryState>, c: &Conditions, rated_j: f64) -> f64 {
        c.start_soc * rated_j - lane.state.stored_j
    }

    fn finish(&self, _: &mut TripSummary, _: &Lane<BatteryState>, _: &Conditions) {}
}

impl Summarize for FcevDrive<'_> {
    const NAME: &'static str = "fcev";

    fn battery_state(s: &FcevState) -> BatteryState {
        s.buffer
    }

    /// The charge-balance-corrected hydrogen at its LHV.
    fn spent_j(&self, lane: &Lane<FcevState>, _: &Conditions, _: f64) -> f64 {
        self.corrected_h2_kg(lane) * self.fc.lhv_jpkg
    }

    fn finish(&self, out: &mut TripSummary, lane: &Lane<FcevState>, _: &Conditions) {
        let s = &lane.state;
        let fc = self.fc;
        let h2 = self.corrected_h2_kg(lane);
        let per_100km = |x: f64| {
            if lane.s_pos > 0.0 {
                x / (lane.s_pos / 1e5)
            } else {
                0.0
            }
        };
        let rated = self.buffer_params.rated_j;
        let h2_kwh_per_100km = per_100km(h2) * fc.lhv_jpkg / 3.6e6;
        // What the vehicle's own stores gave (MODEL.md §13.6): the hydrogen,
        // corrected for the buffer's balance, at its LHV. The buffer's own
        // net energy is `buffer_net_kwh` (and `battery_energy_kwh`).
        out.consumption_kwh_per_100km = h2_kwh_per_100km;
        out.tank_to_wheel_mj_per_km = per_100km(h2) * fc.lhv_jpkg * 1e-6 / 100.0;
        out.range_km = if h2 > 0.0 {
            fc.h2_usable_kg / (h2 / (lane.s_pos / 1e3))
        } else {
            f64::INFINITY
        };
        // No wall-side energy: the FCEV does not charge from the grid (its
        // buffer's balance is in the corrected hydrogen), so the EPA wall
        // figures of MODEL.md §14.4 have no value.
        out.ac_wh_per_km = f64::NAN;
        out.ac_kwh_per_100mi = f64::NAN;
        out.mpge = f64::NAN;
        out.label_mpge = f64::NAN;
        out.fcev = Some(FcevSummary {
            h2_kg: h2,
            h2_kg_uncorrected: s.h2_kg,
            h2_kg_per_100km: per_100km(h2),
            h2_kg_per_100km_uncorrected: per_100km(s.h2_kg),
            h2_kwh_per_100km,
            fc_energy_kwh: s.fc_j / 3.6e6,
            fc_mean_efficiency: self.mean_efficiency(s),
            fc_idle_s: s.idle_s,
            fc_starts: s.starts,
            fc_startup_h2_kg: s.startup_h2_kg,
            buffer_soc_start: lane.start.buffer.stored_j / rated,
            buffer_soc_end: s.buffer.stored_j / rated,
            buffer_throughput_kwh: s.buffer_throughput_j / 3.6e6,
            buffer_net_kwh: (lane.start.buffer.stored_j - s.buffer.stored_j) / 3.6e6,
            h2_usable_kg: fc.h2_usable_kg,
        });
    }
}

impl Summarize for CngDrive<'_> {
    const NAME: &'static str = "cng";

    /// No battery: a state at zero with no temperature.
    fn battery_state(_: &CngState) -> BatteryState {
        BatteryState {
            stored_j: 0.0,
            temp_c: f64::NAN,
            heater_on: false,
            max_temp_c: f64::NAN,
        }
    }

    /// The fuel at its LHV.
    fn spent_j(&self, lane: &Lane<CngState>, _: &Conditions, _: f64) -> f64 {
        lane.state.used_kg * self.cng.lhv_jpkg
    }

    fn finish(&self, out: &mut TripSummary, lane: &Lane<CngState>, _: &Conditions) {
        let s = &lane.state;
        let cng = self.cng;
        let acc = &lane.acc;
        let kwh = 1.0 / 3.6e6;
        let per_100km = |x: f64| {
            if lane.s_pos > 0.0 {
                x / (lane.s_pos / 1e5)
            } else {
                0.0
            }
        };
        let fuel_j = acc.carrier;
        // No battery: the battery fields have no value; the consumption is
        // the CNG at its LHV (MODEL.md §13.6), as the FCEV's is its hydrogen.
        out.battery_energy_kwh = 0.0;
        out.consumption_kwh_per_100km = per_100km(fuel_j * kwh);
        out.usable_capacity_kwh = cng.usable_kg * cng.lhv_jpkg * kwh;
        out.range_km = if s.used_kg > 0.0 {
            cng.usable_kg / (s.used_kg / (lane.s_pos / 1e3))
        } else {
            f64::INFINITY
        };
        for x in [
            &mut out.start_soc,
            &mut out.end_soc,
            &mut out.battery_efficiency,
            &mut out.ac_wh_per_km,
            &mut out.ac_kwh_per_100mi,
            &mut out.mpge,
            &mut out.label_mpge,
        ] {
            *x = f64::NAN;
        }
        // No recuperation: what the loop's attribution leaves over is a
        // rounding of the split (`cost_j_per_w` is the step's own average).
        let trac = acc.trac_air + acc.trac_roll + acc.trac_grade + acc.trac_inertia;
        out.recuperated_kwh = 0.0;
        out.recuperation_factor = 0.0;
        out.traction_kwh = trac * kwh;
        let g = s.gear_s;
        out.cng = Some(CngSummary {
            cng_kg: s.used_kg,
            cng_kg_per_100km: per_100km(s.used_kg),
            fuel_mj_per_100km: per_100km(fuel_j * 1e-6),
            engine_mean_efficiency: crate::model::cng::Cng::mean_efficiency(s, fuel_j),
            engine_brake_kwh: s.brake_j * kwh,
            engine_idle_s: s.idle_s,
            engine_off_s: s.off_s,
            fuel_cutoff_s: s.cutoff_s,
            cng_usable_kg: cng.usable_kg,
            gear_1_time_s: g[0],
            gear_2_time_s: g[1],
            gear_3_time_s: g[2],
            gear_4_time_s: g[3],
            gear_5_time_s: g[4],
            gear_6_time_s: g[5],
            gear_7_time_s: g[6],
            gear_8_time_s: g[7],
            gear_9_time_s: g[8],
            gear_10_time_s: g[9],
            gear_11_time_s: g[10],
            gear_12_time_s: g[11],
        });
    }
}

impl FcevDrive<'_> {
    /// η̄_fc = ΣP_fc·dt/ΣP_H2·dt over the running steps; the curve's peak
    /// where the FC never ran (**Decision**: then the correction values the
    /// buffer at the best the FC could do).
    fn mean_efficiency(&self, s: &FcevState) -> f64 {
        if s.h2_running_j > 0.0 {
            s.fc_j / s.h2_running_j
        } else {
            self.fc.eta_ref
        }
    }

    /// The trip's hydrogen with the charge-balance correction (§13.3).
    fn corrected_h2_kg(&self, lane: &Lane<FcevState>) -> f64 {
        let delta = lane.start.buffer.stored_j - lane.state.buffer.stored_j;
        let b = self.buffer_params;
        lane.state.h2_kg
            + self.fc.charge_balance_kg(
                delta,
                self.mean_efficiency(&lane.state),
                b.eta_discharge,
                b.eta_charge,
            )
    }
}

/// The summary of a finished lane; `sums` over its steps.
pub(super) fn summarize<D: Summarize>(
    p: &Plant<D>,
    lane: &Lane<D::State>,
    sums: &RouteSums,
) -> TripSummary {
    let (v, route, c) = (p.v, p.road.route, p.c);
    let b = &v.battery;
    let dt = p.road.dt;
    let acc = &lane.acc;
    let (end, start) = (D::battery_state(&lane.state), D::battery_state(&lane.start));
    let (steps, status, heat) = (lane.steps, lane.status, lane.heat);
    let preheat_k = match heat {
        Heat::Preheat(k) => k,
        _ => 0.0,
    };
    let e = end.stored_j;
    let (start_soc, start_batt_c, max_t_batt, s_pos) = (
        start.stored_j / b.rated_j,
        start.temp_c,
        end.max_temp_c,
        lane.s_pos,
    );
    debug_assert_eq!(sums.steps, steps);
    let aux_sum = &sums.aux;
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
    let ac_wh_per_km = if dist_m > 0.0 {
        epa::wall_energy(net_kwh * 1e6, b.eta_charge, v.charger_efficiency) / dist_m
    } else {
        0.0
    };
    let mpge = epa::mpge(ac_wh_per_km);
    let consumption = if dist_m > 0.0 {
        net_kwh / (dist_m / 1e5)
    } else {
        0.0
    };
    let mut out = TripSummary {
        drive: D::NAME,
        model_variant: c.variant.name(),
        component_set: v.component_set.name(),
        tank_to_wheel_mj_per_km: if dist_m > 0.0 {
            acc.carrier * 1e-6 / (dist_m / 1e3)
        } else {
            0.0
        },
        share_idle: if acc.carrier > 0.0 {
            acc.idle / acc.carrier
        } else {
            0.0
        },
        fcev: None,
        cng: None,
        status,
        steps,
        dt_s: dt,
        distance_km: dist_m / 1e3,
        target_distance_km: sums.target_dist / 1e3,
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
            acc.recuperated / (acc.neg_wheel * dt)
        } else {
            0.0
        },
        energy_without_recuperation_kwh: without * kwh,
        battery_efficiency: if acc.dis_stored > 0.0 {
            (lane.preheat_j + acc.dis_dc * dt) / acc.dis_stored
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
        air_compressor_dc_kwh: aux_sum.air_compressor_w * dt * kwh,
        cabin_heating_dc_kwh: (aux_sum.cabin_heating_w + aux_sum.blower_w) * dt * kwh,
        accessories_dc_kwh: aux_sum.total_w() * dt * kwh,
        heating_strategy: heat.name(),
        preheat_k,
        heating_dc_kwh: (lane.preheat_j + acc.heating_dc * dt) * kwh,
        cooling_dc_kwh: acc.cooling_dc * dt * kwh,
        max_speed_shortfall_kmh: acc.shortfall.max(0.0) * 3.6,
        distance_lost_km: (sums.target_dist - dist_m) / 1e3,
        trace_miss_steps: acc.miss_steps,
        mean_ambient_c: if steps > 0 {
            sums.ambient / steps as f64
        } else {
            route.departure_ambient_c
        },
        start_battery_c: start_batt_c,
        max_battery_c: max_t_batt,
        end_battery_c: end.temp_c,
        positive_wheel_kwh: acc.pos_wheel * dt * kwh,
        negative_wheel_kwh: acc.neg_wheel * dt * kwh,
        work_air_kwh: acc.w_air * dt * kwh,
        work_rolling_kwh: acc.w_roll * dt * kwh,
        work_gravity_kwh: acc.w_grade * dt * kwh,
        work_inertia_kwh: acc.w_inertia * dt * kwh,
        brake_friction_kwh: acc.friction * dt * kwh,
        drive_dc_kwh: acc.drive_dc * dt * kwh,
        ac_wh_per_km,
        ac_kwh_per_100mi: epa::kwh_per_100mi(ac_wh_per_km),
        mpge,
        label_mpge: match epa::LabelCycle::of_cycle(&route.cycle_name) {
            Some(c) => epa::label_mpge(mpge, c),
            None => 0.0,
        },
        ghg: crate::ghg::GhgSummary::none(),
        cabin: CabinSummary {
            cabin_heat_kwh: sums.cabin.heat_w * dt * kwh,
            heater_dc_kwh: sums.cabin.heater_dc_w * dt * kwh,
            drive_heat_used_kwh: sums.cabin.drive_heat_w * dt * kwh,
            cabin_temperature_end_c: sums.cabin.t_end_c,
            time_to_setpoint_s: sums.cabin.time_to_setpoint_s,
            cold_cycles_run: cycles_started(route, steps),
            cold_ac_wh_per_km_f0_unscaled: f64::NAN,
        },
    };
    p.drive.finish(&mut out, lane, c);
    out
}
