//! A drive's part of the trip summary (MODEL.md §12, §13.6): what the loop
//! hands a drive when the trip has ended ([`TripEnd`]) and what the drive
//! reports of its own stores ([`super::DriveSummary`]) is built of. Each drive computes only
//! what it has; the summary row (`sim::summary`) writes the rest as "no
//! value".

use crate::model::battery::{Battery, BatteryState};
use crate::model::epa;

/// J per kWh.
pub(crate) const J_PER_KWH: f64 = 3.6e6;

/// The end of a trip as the loop hands it to its drive: the drive's state
/// at departure (after preheating) and at the end, and the loop's sums.
#[derive(Debug, Clone, Copy)]
pub struct TripEnd<S> {
    /// The drive's state at departure, after preheating.
    pub start: S,
    /// The drive's state at the end.
    pub end: S,
    /// The SoC the trip was set up with (before preheating).
    pub start_soc: f64,
    /// Distance driven, m.
    pub distance_m: f64,
    /// Step, s.
    pub dt_s: f64,
    /// Carrier energy taken from the stores (departure included), J.
    pub carrier_j: f64,
    /// Stored battery energy debited while discharging (preheating
    /// included), J.
    pub dis_stored_j: f64,
    /// Σ battery DC power over the discharging steps, W (× `dt_s`: J).
    pub dis_dc_w_sum: f64,
    /// DC energy of preheating, J.
    pub preheat_dc_j: f64,
    /// The EPA label cycle the trip drove, if any (MODEL.md §14.4).
    pub label_cycle: Option<epa::LabelCycle>,
}

impl<S> TripEnd<S> {
    /// `x` per 100 km driven (0 for a trip that did not move).
    pub fn per_100km(&self, x: f64) -> f64 {
        if self.distance_m > 0.0 {
            x / (self.distance_m / 1e5)
        } else {
            0.0
        }
    }
}

/// What a drive with a battery reports of it (the BEV's traction battery,
/// the FCEV's buffer).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatteryPart {
    /// Net stored energy taken (preheating included), kWh.
    pub net_kwh: f64,
    /// Usable capacity of the SoC window, kWh.
    pub usable_kwh: f64,
    /// SoC at departure (after preheating) and at the end.
    pub start_soc: f64,
    /// See `start_soc`.
    pub end_soc: f64,
    /// DC energy delivered while discharging / stored energy debited then.
    pub efficiency: f64,
    /// Temperature at departure (after preheating), °C.
    pub start_c: f64,
    /// Highest temperature, °C.
    pub max_c: f64,
    /// Temperature at the end, °C.
    pub end_c: f64,
}

impl BatteryPart {
    /// The part of battery `b` over a trip that went from `start` to `end`.
    pub fn of<S>(b: &Battery, t: &TripEnd<S>, start: &BatteryState, end: &BatteryState) -> Self {
        Self {
            net_kwh: (t.start_soc * b.rated_j - end.stored_j) * (1.0 / J_PER_KWH),
            usable_kwh: b.usable_j() * (1.0 / J_PER_KWH),
            start_soc: start.stored_j / b.rated_j,
            end_soc: end.stored_j / b.rated_j,
            efficiency: if t.dis_stored_j > 0.0 {
                (t.preheat_dc_j + t.dis_dc_w_sum * t.dt_s) / t.dis_stored_j
            } else {
                0.0
            },
            start_c: start.temp_c,
            max_c: end.max_temp_c,
            end_c: end.temp_c,
        }
    }
}

/// The wall-side figures of a drive that charges from the grid (MODEL.md
/// §13.5, §14.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallPart {
    /// AC energy per km to recharge the trip's net stored energy, Wh/km.
    pub ac_wh_per_km: f64,
    /// The same in kWh/100 mi.
    pub ac_kwh_per_100mi: f64,
    /// The same as miles per gallon equivalent.
    pub mpge: f64,
    /// Its label value on a label cycle, 0 elsewhere.
    pub label_mpge: f64,
}
