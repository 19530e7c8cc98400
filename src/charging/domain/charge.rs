//! Charging within a stay (MODEL.md §15.4): AC strategies, DC fast
//! charging with its taper, and the split of wall energy into 15-minute
//! slots. Pure.

use super::calendar::SLOT_S;

/// Where a session charges (the demand table's `location`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Location {
    /// Home charger (wallbox or household socket).
    Home,
    /// Workplace charger.
    Workplace,
    /// Public AC at a stop.
    Public,
    /// Depot charger of vans and trucks.
    Depot,
    /// Fast DC en route.
    Fast,
}

/// Every location, in the order of the demand arrays.
pub const LOCATIONS: [Location; 5] = [
    Location::Home,
    Location::Workplace,
    Location::Public,
    Location::Depot,
    Location::Fast,
];

impl Location {
    /// Name as in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Location::Home => "home",
            Location::Workplace => "workplace",
            Location::Public => "public",
            Location::Depot => "depot",
            Location::Fast => "fast",
        }
    }
    /// Index in [`LOCATIONS`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Fixed-point energy unit of the demand arrays: 1 nWh = 1e-12 kWh.
/// Integer sums make the fleet demand independent of summation order
/// (threads, shards) while keeping the rounding below 1e-11 of a year.
pub const NWH_PER_KWH: f64 = 1e12;
/// Fixed-point unit of vehicle counts per slot: 1e-9 vehicle.
pub const PPB: f64 = 1e9;

/// One slot's share of a session, in fixed point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SlotPiece {
    /// Slot index of the year.
    pub slot: u32,
    /// Location index ([`Location::index`]).
    pub loc: u8,
    /// Wall energy, nWh.
    pub nwh: u64,
    /// Fraction of the slot plugged in, 1e-9.
    pub plugged: u64,
    /// Fraction of the slot charging, 1e-9.
    pub charging: u64,
}

/// A stay's wall energy in whole nWh: what the strategies distribute.
pub fn to_nwh(kwh: f64) -> u64 {
    (kwh * NWH_PER_KWH).round().max(0.0) as u64
}

/// Adds `total_nwh` at constant power over `[t0, t1)` to `out`, split at
/// slot boundaries: each piece gets the difference of the rounded
/// cumulative share `total · (b − t0)/(t1 − t0)` at its ends, so the pieces
/// add up to `total_nwh` exactly however the interval is split. Strategies
/// that deliver a stay's energy at different powers thus deliver the same
/// energy to the bit, and the battery leaves with the same state (MODEL.md
/// §15.4: the strategy moves the energy in time, not its amount). The
/// interval must lie inside the year (stays do: the year loop ends them at
/// its end). Returns the energy added, kWh.
pub fn add_energy_evenly(
    out: &mut Vec<SlotPiece>,
    loc: Location,
    t0: f64,
    t1: f64,
    total_nwh: u64,
    slots: usize,
) -> f64 {
    let end = slots as f64 * SLOT_S;
    debug_assert!(t1 <= end, "{t1} > {end}");
    let (t0, t1) = (t0.max(0.0), t1.min(end));
    if t1 <= t0 {
        return 0.0;
    }
    let span = t1 - t0;
    let mut s = (t0 / SLOT_S) as usize;
    let (mut a, mut done) = (t0, 0u64);
    while a < t1 && s < slots {
        let b = ((s + 1) as f64 * SLOT_S).min(t1);
        let frac = ((b - a) / SLOT_S * PPB).round() as u64;
        let upto = if b >= t1 {
            total_nwh
        } else {
            ((total_nwh as f64 * ((b - t0) / span)).round() as u64).clamp(done, total_nwh)
        };
        out.push(SlotPiece {
            slot: s as u32,
            loc: loc.index() as u8,
            nwh: upto - done,
            plugged: frac,
            charging: if total_nwh > 0 { frac } else { 0 },
        });
        done = upto;
        a = b;
        s += 1;
    }
    done as f64 / NWH_PER_KWH
}

/// Adds a constant wall power `kw` over `[t0, t1)` to `out`, split at slot
/// boundaries (slots past `slots` are dropped). Returns the wall energy
/// added, kWh, as the sum of the fixed-point pieces.
pub fn add_power(
    out: &mut Vec<SlotPiece>,
    loc: Location,
    t0: f64,
    t1: f64,
    kw: f64,
    slots: usize,
) -> f64 {
    add_profile(
        out,
        loc,
        t0,
        t1,
        slots,
        |a, b| kw * (b - a) / 3600.0,
        kw > 0.0,
    )
}

/// Adds plugged time over `[t0, t1)` without energy.
pub fn add_plugged(out: &mut Vec<SlotPiece>, loc: Location, t0: f64, t1: f64, slots: usize) {
    add_profile(out, loc, t0, t1, slots, |_, _| 0.0, false);
}

/// Adds an energy profile over `[t0, t1)`: `energy(a, b)` kWh between
/// `a` and `b`; `charging` marks the time as charging.
pub fn add_profile(
    out: &mut Vec<SlotPiece>,
    loc: Location,
    t0: f64,
    t1: f64,
    slots: usize,
    energy: impl Fn(f64, f64) -> f64,
    charging: bool,
) -> f64 {
    let end = slots as f64 * SLOT_S;
    let (t0, t1) = (t0.max(0.0), t1.min(end));
    let mut kwh = 0.0;
    if t1 <= t0 {
        return kwh;
    }
    let mut s = (t0 / SLOT_S).floor() as usize;
    let mut a = t0;
    while a < t1 && s < slots {
        let b = ((s + 1) as f64 * SLOT_S).min(t1);
        let frac = ((b - a) / SLOT_S * PPB).round() as u64;
        let nwh = to_nwh(energy(a, b));
        kwh += nwh as f64 / NWH_PER_KWH;
        out.push(SlotPiece {
            slot: s as u32,
            loc: loc.index() as u8,
            nwh,
            plugged: frac,
            charging: if charging { frac } else { 0 },
        });
        a = b;
        s += 1;
    }
    kwh
}

/// The intervals of `[t0, t1)` whose local clock lies in a daily window
/// `[from_h, to_h)` (wrapping midnight where `from_h > to_h`); `local`
/// maps `t` to local clock seconds since the year's first midnight.
pub fn window_intervals(
    t0: f64,
    t1: f64,
    from_h: f64,
    to_h: f64,
    local: impl Fn(f64) -> f64,
) -> Vec<(f64, f64)> {
    // Walk in 15-minute slots (the windows are in whole or half hours in
    // practice; a slot is in the window by its start), merging neighbours.
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut a = t0;
    while a < t1 {
        let b = ((a / SLOT_S).floor() + 1.0) * SLOT_S;
        let b = b.min(t1);
        let h = local(a).rem_euclid(86_400.0) / 3600.0;
        let inside = if from_h <= to_h {
            from_h <= h && h < to_h
        } else {
            h >= from_h || h < to_h
        };
        if inside {
            match out.last_mut() {
                Some(last) if last.1 == a => last.1 = b,
                _ => out.push((a, b)),
            }
        }
        a = b;
    }
    out
}

/// DC fast charging from `soc0` to `to_soc` (0.8): full wall power `kw`
/// up to SoC 0.6, then falling linearly in SoC to 0.3 of it at 0.8
/// (**Decision**, §15.4). `k_per_h` = kw·η_charger·η_ch / rated kWh is the
/// SoC rate at full power. Returns the time it takes, s, and the wall
/// power at time τ after the start as a closure-friendly description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FastCharge {
    /// Wall power at full rate, kW.
    pub kw: f64,
    /// Time at full power, s.
    pub full_s: f64,
    /// Relative power at the start of the taper (1 at SoC 0.6).
    pub x0: f64,
    /// Decay rate of the taper, 1/s.
    pub decay_per_s: f64,
    /// Duration of the taper, s.
    pub taper_s: f64,
}

impl FastCharge {
    /// The session from `soc0` (below 0.8) to 0.8.
    pub fn new(soc0: f64, kw: f64, k_per_h: f64) -> Self {
        let k = k_per_h / 3600.0;
        let full_s = ((0.6 - soc0).max(0.0)) / k;
        let x0 = 1.0 - 3.5 * (soc0.max(0.6) - 0.6);
        let decay = 3.5 * k;
        let taper_s = if x0 > 0.3 {
            (x0 / 0.3).ln() / decay
        } else {
            0.0
        };
        Self {
            kw,
            full_s,
            x0,
            decay_per_s: decay,
            taper_s,
        }
    }

    /// Total duration, s.
    pub fn duration_s(&self) -> f64 {
        self.full_s + self.taper_s
    }

    /// Wall energy between `a` and `b` seconds after the start, kWh.
    pub fn energy_kwh(&self, a: f64, b: f64) -> f64 {
        // Full power part.
        let full = (b.min(self.full_s) - a.min(self.full_s)).max(0.0) * self.kw / 3600.0;
        // Taper: P = kw·x0·e^(−d·τ), τ from the taper's start.
        let (ta, tb) = ((a - self.full_s).max(0.0), (b - self.full_s).max(0.0));
        let (ta, tb) = (ta.min(self.taper_s), tb.min(self.taper_s));
        let taper = if tb > ta {
            self.kw * self.x0 / self.decay_per_s
                * ((-self.decay_per_s * ta).exp() - (-self.decay_per_s * tb).exp())
                / 3600.0
        } else {
            0.0
        };
        full + taper
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_splits_into_slots_and_sums() {
        let mut out = Vec::new();
        // 11 kW from 00:10 to 01:00: 50 min = 9.1667 kWh over 4 slots.
        let kwh = add_power(&mut out, Location::Home, 600.0, 3600.0, 11.0, 96);
        assert_eq!(out.len(), 4);
        assert!((kwh - 11.0 * 50.0 / 60.0).abs() < 1e-9);
        assert_eq!(out[0].plugged, (PPB / 3.0).round() as u64);
        assert_eq!(out[1].plugged, PPB as u64);
        // Beyond the year: dropped.
        let mut past = Vec::new();
        assert_eq!(add_power(&mut past, Location::Home, 0.0, 1e9, 1.0, 2), 0.5);
    }

    #[test]
    fn even_energy_adds_up_to_its_total_however_split() {
        // 20.123456789 kWh from 00:07 over 1 h 50 min (8 pieces), and the
        // same energy over 9 h 59 min: both exactly 20 123 456 789 000 nWh.
        let total = to_nwh(20.123_456_789);
        assert_eq!(total, 20_123_456_789_000);
        for (t0, t1) in [(420.0, 420.0 + 6600.0), (420.0, 420.0 + 35_940.0)] {
            let mut out = Vec::new();
            let kwh = add_energy_evenly(&mut out, Location::Home, t0, t1, total, 96);
            assert_eq!(out.iter().map(|p| p.nwh).sum::<u64>(), total);
            assert_eq!(kwh, total as f64 / NWH_PER_KWH);
            // Constant power: a full slot holds 900/span of the total (±1 nWh).
            let full = total as f64 * SLOT_S / (t1 - t0);
            assert!((out[1].nwh as f64 - full).abs() <= 1.0, "{out:?}");
            assert_eq!(out[1].plugged, PPB as u64);
            assert_eq!(out[0].slot, 0);
        }
    }

    #[test]
    fn fast_taper_closes_on_the_energy_to_80_percent() {
        // 60 kWh, 90 kW wall at η 0.9·0.95: SoC rate k = 90·0.855/60 per h.
        let (kw, rated) = (90.0, 60.0);
        let k = kw * 0.855 / rated;
        let f = FastCharge::new(0.2, kw, k);
        let wall = f.energy_kwh(0.0, f.duration_s());
        let stored = wall * 0.855;
        assert!((stored - 0.6 * rated).abs() < 1e-9, "{stored}");
        // Power at the end of the taper is 0.3 of full.
        let eps = 1e-3;
        let p_end = f.energy_kwh(f.duration_s() - eps, f.duration_s()) * 3600.0 / eps;
        assert!((p_end / kw - 0.3).abs() < 1e-4, "{p_end}");
        // From 0.7 only the taper.
        let g = FastCharge::new(0.7, kw, k);
        assert_eq!(g.full_s, 0.0);
        assert!((g.energy_kwh(0.0, g.duration_s()) * 0.855 - 0.1 * rated).abs() < 1e-9);
    }

    #[test]
    fn windows_wrap_midnight() {
        let iv = window_intervals(20.0 * 3600.0, 32.0 * 3600.0, 22.0, 6.0, |t| t);
        assert_eq!(iv, vec![(22.0 * 3600.0, 30.0 * 3600.0)]);
        let day = window_intervals(0.0, 86_400.0, 9.0, 17.0, |t| t);
        assert_eq!(day, vec![(9.0 * 3600.0, 17.0 * 3600.0)]);
    }
}
