//! `smart` charging (MODEL.md §15.4): vehicles in a seeded order each
//! place the energy of their home/work/depot stays into the slots of the
//! stay with the lowest (signal + fleet demand placed so far), within the
//! station's power: valley filling, solved exactly per stay. Rounds of one
//! day make the result deterministic and independent of threads. It
//! assumes perfect foresight of the departure (**Decision**: an upper
//! bound on what smart charging achieves). Pure.

use super::calendar::SLOT_S;
use super::charge::Location;
use super::charge::{SlotPiece, NWH_PER_KWH, PPB};

/// A home/work/depot stay whose energy `smart` places later (§15.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexStay {
    /// Plug-in, `t`.
    pub t_in: f64,
    /// Plug-out, `t`.
    pub t_out: f64,
    /// Wall energy to place, kWh.
    pub wall_kwh: f64,
    /// Wall power limit, kW.
    pub kw: f64,
    /// Location.
    pub location: Location,
    /// Day index of the plug-in (the placement round).
    pub day: u32,
}

/// MW per kWh delivered in one 15-minute slot, per represented vehicle.
const MW_PER_SLOT_KWH: f64 = 4.0 / 1000.0;

/// A stay to place, with its vehicle's position in the run (which result
/// it belongs to; its seeded order and weight are the vehicle's, looked
/// up, not held per stay).
#[derive(Debug, Clone, Copy)]
pub struct ToPlace {
    /// The vehicle's position in the run.
    pub vehicle: u32,
    /// The stay.
    pub stay: FlexStay,
}

/// Places every stay; `level` (MW per slot: the signal plus the fleet's
/// inflexible demand) is raised by what is placed. Vehicle `v` places in
/// its seeded order `order[v]` (smaller first within a day) and stands for
/// `represents[v]` vehicles of the stock. Each piece is handed to `sink`
/// with its vehicle ([`ToPlace::vehicle`]), in placement order.
pub fn place_all(
    mut stays: Vec<ToPlace>,
    order: &[u64],
    represents: &[f64],
    level: &mut [f64],
    mut sink: impl FnMut(usize, SlotPiece),
) {
    // A vehicle's stays start at distinct times, so no two keys are equal
    // and the unstable sort (no buffer) gives the one order.
    stays.sort_unstable_by(|a, b| {
        let (va, vb) = (a.vehicle as usize, b.vehicle as usize);
        (a.stay.day, order[va], a.vehicle)
            .cmp(&(b.stay.day, order[vb], b.vehicle))
            .then(a.stay.t_in.total_cmp(&b.stay.t_in))
    });
    let mut caps = Vec::new();
    let mut out = Vec::new();
    for p in &stays {
        let v = p.vehicle as usize;
        out.clear();
        place_one(&p.stay, represents[v], level, &mut caps, &mut out);
        for &x in &out {
            sink(v, x);
        }
    }
}

/// Valley filling of one stay: the level λ with
/// Σ clamp((λ − L_s)/c, 0, cap_s) = E, c = MW per kWh of this vehicle.
fn place_one(
    s: &FlexStay,
    represents: f64,
    level: &mut [f64],
    caps: &mut Vec<(usize, f64)>,
    out: &mut Vec<SlotPiece>,
) {
    let c = MW_PER_SLOT_KWH * represents;
    caps.clear();
    let first = (s.t_in / SLOT_S).floor() as usize;
    let mut slot = first;
    while slot < level.len() {
        let a = (slot as f64 * SLOT_S).max(s.t_in);
        let b = ((slot + 1) as f64 * SLOT_S).min(s.t_out);
        if b <= a {
            break;
        }
        caps.push((slot, s.kw * (b - a) / 3600.0));
        slot += 1;
    }
    let total_cap: f64 = caps.iter().map(|x| x.1).sum();
    if caps.is_empty() || s.wall_kwh <= 0.0 {
        return;
    }
    let e = s.wall_kwh.min(total_cap);
    let lambda = water_level(caps, level, c, e);
    let full_slot_kwh = s.kw * SLOT_S / 3600.0;
    for &(slot, cap) in caps.iter() {
        let x = ((lambda - level[slot]) / c).clamp(0.0, cap);
        if x <= 0.0 {
            continue;
        }
        level[slot] += x * c;
        out.push(SlotPiece {
            slot: slot as u32,
            loc: s.location.index() as u8,
            nwh: (x * NWH_PER_KWH).round() as u64,
            plugged: 0,
            charging: (x / full_slot_kwh * PPB).round() as u64,
        });
    }
}

/// The water level: walks the sorted breakpoints of the piecewise-linear
/// filled energy f(λ) and interpolates where it reaches `e`.
fn water_level(caps: &[(usize, f64)], level: &[f64], c: f64, e: f64) -> f64 {
    let mut pts: Vec<(f64, f64)> = Vec::with_capacity(2 * caps.len());
    for &(slot, cap) in caps {
        // At L the slot starts filling (+1/c slope), at L + c·cap it is full.
        pts.push((level[slot], 1.0 / c));
        pts.push((level[slot] + c * cap, -1.0 / c));
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.total_cmp(&a.1)));
    let (mut filled, mut slope, mut at) = (0.0, 0.0, pts[0].0);
    for &(x, ds) in &pts {
        let next = filled + slope * (x - at);
        if next >= e && slope > 0.0 {
            return at + (e - filled) / slope;
        }
        filled = next;
        at = x;
        slope += ds;
    }
    at
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stay(t_in: f64, t_out: f64, kwh: f64, kw: f64) -> FlexStay {
        FlexStay {
            t_in,
            t_out,
            wall_kwh: kwh,
            kw,
            location: Location::Home,
            day: 0,
        }
    }

    #[test]
    fn fills_the_valley_first_and_delivers_the_energy() {
        // Four slots with levels 10, 4, 6, 10 MW; one vehicle standing for
        // 1000 (c = 4 MW per kWh); 2 kWh at 11 kW (2.75 kWh per slot).
        let mut level = vec![10.0, 4.0, 6.0, 10.0];
        let p = ToPlace {
            vehicle: 0,
            stay: stay(0.0, 3600.0, 2.0, 11.0),
        };
        let mut out = Vec::new();
        place_all(vec![p], &[0], &[1000.0], &mut level, |v, x| {
            assert_eq!(v, 0);
            out.push(x)
        });
        let kwh: f64 = out.iter().map(|x| x.nwh as f64 / NWH_PER_KWH).sum();
        assert!((kwh - 2.0).abs() < 1e-9);
        // 8 MW fill: slot 1 from 4 to λ, slot 2 from 6 to λ: (λ−4 + λ−6)/4 = 2 → λ = 9.
        assert!((level[1] - 9.0).abs() < 1e-9 && (level[2] - 9.0).abs() < 1e-9);
        assert_eq!((level[0], level[3]), (10.0, 10.0));
    }

    #[test]
    fn station_power_caps_each_slot() {
        let mut level = vec![0.0, 100.0];
        let p = ToPlace {
            vehicle: 0,
            stay: stay(0.0, 1800.0, 3.0, 4.0),
        };
        let mut out = Vec::new();
        place_all(vec![p], &[0], &[1.0], &mut level, |v, x| {
            assert_eq!(v, 0);
            out.push(x)
        });
        // 1 kWh fits in slot 0 at 4 kW; the remaining 2 kWh go to slot 1 (cap 1 kWh): all it takes.
        let by_slot: Vec<f64> = out.iter().map(|x| x.nwh as f64 / NWH_PER_KWH).collect();
        assert!((by_slot[0] - 1.0).abs() < 1e-9);
        assert!((by_slot[1] - 1.0).abs() < 1e-9);
    }
}
