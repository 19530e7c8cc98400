//! The fleet's demand (MODEL.md §15.5): per class, location and 15-minute
//! slot in fixed point (exact sums in any order), scaled to the stock, and
//! the summary figures (energy, peaks, coincidence, the peak's standard
//! error from batches, energy against temperature). Pure.

use super::calendar::{Timeline, SLOT_S};
use super::charge::{Location, SlotPiece, LOCATIONS, NWH_PER_KWH, PPB};
use super::hourly::Hourly;
use serde::Serialize;

/// Batches for the peak's standard error (§15.5).
pub const BATCHES: usize = 20;
/// Group sizes of the coincidence factor.
pub const COINCIDENCE_N: [usize; 4] = [1, 10, 100, 1000];

/// Fixed-point sums of one class and technology year: energy, plugged and
/// charging vehicles per location and slot.
#[derive(Debug, Clone)]
pub struct Sums {
    /// Slots of the year.
    pub slots: usize,
    /// Wall energy, nWh, `[location][slot]` flattened.
    pub nwh: Vec<u64>,
    /// Plugged vehicles, 1e-9, same layout.
    pub plugged: Vec<u64>,
    /// Charging vehicles, 1e-9, same layout.
    pub charging: Vec<u64>,
}

impl Sums {
    /// Zero sums over `slots`.
    pub fn new(slots: usize) -> Self {
        let n = slots * LOCATIONS.len();
        Self {
            slots,
            nwh: vec![0; n],
            plugged: vec![0; n],
            charging: vec![0; n],
        }
    }

    /// Adds the pieces of one vehicle.
    pub fn add(&mut self, pieces: &[SlotPiece]) {
        for p in pieces {
            let i = p.loc as usize * self.slots + p.slot as usize;
            self.nwh[i] += p.nwh;
            self.plugged[i] += p.plugged;
            self.charging[i] += p.charging;
        }
    }
}

/// A vehicle's wall power per slot, kW, sparse (a slot may appear more
/// than once: its entries add up): at every location, or only at `loc`.
pub fn vehicle_kw(pieces: &[SlotPiece], loc: Option<Location>, out: &mut Vec<(u32, f64)>) {
    out.clear();
    out.extend(
        pieces
            .iter()
            .filter(|p| p.nwh > 0 && loc.is_none_or(|l| usize::from(p.loc) == l.index()))
            .map(|p| (p.slot, p.nwh as f64 / NWH_PER_KWH * 3600.0 / SLOT_S)),
    );
}

/// Per-class statistics that need each vehicle's own profile.
#[derive(Debug, Clone)]
pub struct ProfileStats {
    slots: usize,
    /// Batch demand scaled to the fleet, MW.
    batch_mw: Vec<Vec<f64>>,
    /// Vehicles seen.
    seen: usize,
    /// For each group size: the open group's kW at its own chargers, the
    /// sum of those chargers' kW, its vehicles, and the ratios of the
    /// groups closed so far.
    groups: Vec<(Vec<f64>, f64, usize, Vec<f64>)>,
}

impl ProfileStats {
    /// Empty statistics over `slots`.
    pub fn new(slots: usize) -> Self {
        Self {
            slots,
            batch_mw: vec![vec![0.0; slots]; BATCHES],
            seen: 0,
            groups: COINCIDENCE_N
                .iter()
                .map(|_| (vec![0.0; slots], 0.0, 0, Vec::new()))
                .collect(),
        }
    }

    /// Adds the next vehicle of the class (in the run's order): its
    /// sparse kW at every location, its sparse kW at its own charger (home,
    /// or the depot of a `depot` user) and that charger's power (0 without
    /// one: the vehicle then joins no coincidence group), and the vehicles
    /// it stands for.
    pub fn add(&mut self, kw: &[(u32, f64)], own: &[(u32, f64)], own_kw: f64, represents: f64) {
        let batch = self.seen % BATCHES;
        let scale = represents * BATCHES as f64 / 1000.0;
        for &(s, p) in kw {
            self.batch_mw[batch][s as usize] += p * scale;
        }
        self.seen += 1;
        if own_kw <= 0.0 {
            return;
        }
        for (g, &n) in self.groups.iter_mut().zip(&COINCIDENCE_N) {
            for &(s, p) in own {
                g.0[s as usize] += p;
            }
            g.1 += own_kw;
            g.2 += 1;
            if g.2 == n {
                let peak = g.0.iter().cloned().fold(0.0, f64::max);
                if g.1 > 0.0 {
                    g.3.push(peak / g.1);
                }
                g.0.iter_mut().for_each(|x| *x = 0.0);
                g.1 = 0.0;
                g.2 = 0;
            }
        }
    }

    /// The coincidence factor g(n) for each n of [`COINCIDENCE_N`], as the
    /// literature defines it: the peak of the summed charging of n
    /// vehicles at their own chargers (home; the depot for `depot` users)
    /// over the sum of those chargers' power (n × 11 kW for n wallboxes),
    /// in disjoint groups of consecutive vehicles with such a charger in
    /// the run's order, the mean over the complete groups; `None` without
    /// a complete group. Fast, public and workplace charging play no part
    /// (a vehicle's 150 kW fast stop is not its charger).
    pub fn coincidence(&self) -> Vec<(usize, Option<f64>)> {
        self.groups
            .iter()
            .zip(&COINCIDENCE_N)
            .map(|(g, &n)| {
                let v = &g.3;
                (
                    n,
                    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64),
                )
            })
            .collect()
    }

    /// Mean and standard error of the batch peaks, MW (each batch scaled
    /// to the whole fleet).
    pub fn peak_se(&self) -> (f64, f64) {
        let peaks: Vec<f64> = self
            .batch_mw
            .iter()
            .map(|b| b.iter().cloned().fold(0.0, f64::max))
            .collect();
        let n = peaks.len() as f64;
        let mean = peaks.iter().sum::<f64>() / n;
        let var = peaks.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, (var / n).sqrt())
    }

    /// Slots of the year.
    pub fn slots(&self) -> usize {
        self.slots
    }
}

/// A class's demand of one scenario, MW per location and slot.
#[derive(Debug, Clone)]
pub struct ClassDemand {
    /// `[location][slot]`, MW.
    pub mw: Vec<Vec<f64>>,
    /// Plugged vehicles, scaled.
    pub plugged: Vec<Vec<f64>>,
    /// Charging vehicles, scaled.
    pub charging: Vec<Vec<f64>>,
}

impl ClassDemand {
    /// The demand from the fixed-point sums of each technology year with
    /// the vehicles each sampled one stands for.
    pub fn from_sums(years: &[(&Sums, f64)], slots: usize) -> Self {
        let l = LOCATIONS.len();
        let mut d = Self {
            mw: vec![vec![0.0; slots]; l],
            plugged: vec![vec![0.0; slots]; l],
            charging: vec![vec![0.0; slots]; l],
        };
        for &(s, rep) in years {
            for loc in 0..l {
                for k in 0..slots {
                    let i = loc * slots + k;
                    // nWh in a 15-min slot → kW (×4) → MW.
                    d.mw[loc][k] +=
                        s.nwh[i] as f64 / NWH_PER_KWH * (3600.0 / SLOT_S) / 1000.0 * rep;
                    d.plugged[loc][k] += s.plugged[i] as f64 / PPB * rep;
                    d.charging[loc][k] += s.charging[i] as f64 / PPB * rep;
                }
            }
        }
        d
    }

    /// Total over locations, MW per slot.
    pub fn total(&self) -> Vec<f64> {
        let mut t = vec![0.0; self.mw[0].len()];
        for l in &self.mw {
            for (a, b) in t.iter_mut().zip(l) {
                *a += b;
            }
        }
        t
    }
}

/// Summary of one class (or the fleet) in one scenario.
#[derive(Debug, Clone, Serialize)]
pub struct DemandSummary {
    /// Class (or `fleet`).
    pub class: String,
    /// Wall energy, TWh/a.
    pub twh_per_year: f64,
    /// Share of the energy by location (home, workplace, public, depot, fast).
    pub share_by_location: Vec<(String, f64)>,
    /// Peak demand, MW.
    pub peak_mw: f64,
    /// Its time, UTC.
    pub peak_time_utc: String,
    /// max(signal + fleet) − max(signal), MW (where a signal is given).
    pub peak_over_signal_mw: Option<f64>,
    /// Slope of daily energy against daily mean temperature below 15 °C, MWh/K.
    pub mwh_per_k_below_15c: Option<f64>,
    /// Coincidence factor g(n).
    pub coincidence: Vec<(usize, Option<f64>)>,
    /// Mean of the batch peaks and its standard error, MW.
    pub batch_peak_mw: f64,
    /// Standard error of the peak from the batches, MW.
    pub peak_se_mw: f64,
    /// The season-based projection's grid energy of the same class (or
    /// fleet), TWh/a (§15.5; `None` where the fleet file cannot be
    /// projected).
    pub season_based_twh_per_year: Option<f64>,
    /// `twh_per_year` / `season_based_twh_per_year`.
    pub ratio_to_season_based: Option<f64>,
}

impl DemandSummary {
    /// Sets the season-based energy of the same class and the ratio to it.
    pub fn set_season_based(&mut self, twh: f64) {
        self.season_based_twh_per_year = Some(twh);
        self.ratio_to_season_based = (twh > 0.0).then(|| self.twh_per_year / twh);
    }
}

/// The summary of a demand (`total` MW per slot, `by_loc` per location).
pub fn summarize(
    class: &str,
    by_loc: &[Vec<f64>],
    total: &[f64],
    tl: &Timeline,
    weather: &Hourly,
    signal: Option<&[f64]>,
    stats: Option<&ProfileStats>,
) -> DemandSummary {
    let slot_h = SLOT_S / 3600.0;
    let mwh: f64 = total.iter().sum::<f64>() * slot_h;
    let (peak_i, peak) =
        total
            .iter()
            .enumerate()
            .fold((0, f64::MIN), |b, (i, &x)| if x > b.1 { (i, x) } else { b });
    let share = LOCATIONS
        .iter()
        .zip(by_loc)
        .map(|(l, v)| {
            let e = v.iter().sum::<f64>() * slot_h;
            (l.name().to_string(), if mwh > 0.0 { e / mwh } else { 0.0 })
        })
        .collect();
    let over = signal.map(|s| {
        let both = s
            .iter()
            .zip(total)
            .map(|(a, b)| a + b)
            .fold(f64::MIN, f64::max);
        both - s.iter().cloned().fold(f64::MIN, f64::max)
    });
    let (batch_peak, se) = stats.map_or((f64::NAN, f64::NAN), ProfileStats::peak_se);
    DemandSummary {
        class: class.to_string(),
        twh_per_year: mwh / 1e6,
        share_by_location: share,
        peak_mw: peak,
        peak_time_utc: super::calendar::format_utc(tl.unix_s(peak_i as f64 * SLOT_S)),
        peak_over_signal_mw: over,
        mwh_per_k_below_15c: temperature_slope(total, tl, weather),
        coincidence: stats.map(ProfileStats::coincidence).unwrap_or_default(),
        batch_peak_mw: batch_peak,
        peak_se_mw: se,
        season_based_twh_per_year: None,
        ratio_to_season_based: None,
    }
}

/// Least-squares slope of daily energy (MWh, local days) on daily mean
/// ambient over the days below 15 °C.
pub fn temperature_slope(total: &[f64], tl: &Timeline, weather: &Hourly) -> Option<f64> {
    let per_day = 96;
    let (mut n, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for day in 0..tl.days {
        let slots = &total[day * per_day..(day + 1) * per_day];
        let e: f64 = slots.iter().sum::<f64>() * SLOT_S / 3600.0;
        let t: f64 = (0..per_day)
            .map(|k| weather.at((day * per_day + k) as f64 * SLOT_S + SLOT_S / 2.0))
            .sum::<f64>()
            / per_day as f64;
        if t < 15.0 {
            n += 1.0;
            sx += t;
            sy += e;
            sxx += t * t;
            sxy += t * e;
        }
    }
    let den = n * sxx - sx * sx;
    (n >= 3.0 && den > 0.0).then(|| (n * sxy - sx * sy) / den)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_vehicle_at_full_power_once_has_g1_of_one() {
        let mut st = ProfileStats::new(96);
        // 11 kW over two whole slots.
        st.add(&[(4, 11.0), (5, 11.0)], &[(4, 11.0), (5, 11.0)], 11.0, 1.0);
        let g = st.coincidence();
        assert_eq!(g[0], (1, Some(1.0)));
        assert_eq!(g[1], (10, None));
    }

    #[test]
    fn coincidence_does_not_rise_with_n_for_spread_vehicles() {
        let mut st = ProfileStats::new(96);
        for v in 0..100u32 {
            st.add(&[(v % 96, 11.0)], &[(v % 96, 11.0)], 11.0, 1.0);
        }
        let g = st.coincidence();
        let (g1, g10, g100) = (g[0].1.unwrap(), g[1].1.unwrap(), g[2].1.unwrap());
        assert!(g1 >= g10 && g10 >= g100, "{g:?}");
        assert!((g100 - 2.0 / 100.0).abs() < 1e-12, "{g100}");
    }

    #[test]
    fn coincidence_is_over_the_home_charger_not_the_fast_stop() {
        // Ten cars with 11 kW wallboxes, each charging 11 kW at home in its
        // own slot, and each with one 150 kW fast stop in slot 50: at home
        // the ten never coincide, g(10) = 11 / (10 · 11) = 0.1, g(1) = 1.
        // (Divided by the largest power drawn, 150 kW, g(1) would be
        // 0.073 and g(10) = 1500 / 1500 = 1.) A car without a home charger
        // joins no group.
        let mut st = ProfileStats::new(96);
        for v in 0..10u32 {
            st.add(&[(v, 11.0), (50, 150.0)], &[(v, 11.0)], 11.0, 1.0);
            st.add(&[(60, 22.0)], &[], 0.0, 1.0);
        }
        let g = st.coincidence();
        assert_eq!(g[0], (1, Some(1.0)));
        assert!((g[1].1.unwrap() - 0.1).abs() < 1e-12, "{g:?}");
        assert_eq!(g[2], (100, None));
    }
}
