//! Ambient temperature and daylight at an instant (MODEL.md §9).
//!
//! Ambient temperature = interpolated monthly mean + a diurnal course:
//! minimum (mean − range/2) at sunrise, maximum (mean + range/2) at 14:30
//! local standard time, a half-cosine rise between them and a half-cosine
//! fall from the maximum to the next day's sunrise. Mean and range are both
//! interpolated to the instant itself, so the course is continuous.

use std::f64::consts::PI;

use super::calendar::{
    day_index, day_of_year_of_index, month_middle_s, wrap_year, DAY_S, HOUR_S, YEAR_S,
};
use super::sun::{noaa_sun_times, SunKind, SunTimes};
use super::{Climate, Daylight};

/// Local standard hour of the daily maximum (MODEL.md §9: 14:30 standard
/// time, i.e. 15:30 on the clock under daylight saving).
pub(crate) const MAX_STD_H: f64 = 14.5;

/// Shortest rise or fall of the diurnal course, hours. **Decision:** the
/// minimum is kept at least this far from both neighbouring maxima, so the
/// two half-cosines never degenerate (matters only where sunrise would come
/// within 1 h of 14:30, which no inhabited latitude with a sane UTC offset
/// reaches on a Normal day).
const MIN_LEG_H: f64 = 1.0;

/// Local standard hour of the diurnal minimum of a day.
///
/// **Decision** (polar night and midnight sun): the minimum goes to solar
/// midnight (solar noon − 12 h). That is the limit of sunrise as the day
/// length tends to 24 h, so the transition into the midnight sun is smooth;
/// the transition into polar night moves the minimum by a few hours from
/// one day to the next, which keeps the course continuous because every
/// leg starts and ends at mean ∓ range/2 whatever its length.
pub(crate) fn minimum_std_h(sun: &SunTimes) -> f64 {
    let h = match sun.kind {
        SunKind::Normal => sun.sunrise_h,
        SunKind::PolarNight | SunKind::MidnightSun => sun.solar_noon_h() - 12.0,
    };
    h.clamp(MAX_STD_H - 24.0 + MIN_LEG_H, MAX_STD_H - MIN_LEG_H)
}

/// Linear interpolation of twelve monthly values, each placed at its month's
/// middle instant, wrapping December ↔ January across the year boundary
/// (MODEL.md §9).
pub(crate) fn interpolate_monthly(values: &[f64; 12], t_std_s: f64) -> f64 {
    let t = wrap_year(t_std_s);
    let first = month_middle_s(0);
    let last = month_middle_s(11);
    let (t_a, v_a, t_b, v_b) = if t < first {
        (last - YEAR_S, values[11], first, values[0])
    } else if t >= last {
        (last, values[11], first + YEAR_S, values[0])
    } else {
        // t lies in [middle(m), middle(m+1)) for exactly one m in 0..11.
        let m = (0..11).rev().find(|&m| month_middle_s(m) <= t).unwrap_or(0);
        (
            month_middle_s(m),
            values[m],
            month_middle_s(m + 1),
            values[m + 1],
        )
    };
    v_a + (v_b - v_a) * (t - t_a) / (t_b - t_a)
}

/// Sun times memoised per day index. Consecutive days go to distinct slots
/// (index mod 3), so a monotone series computes each day's sun times once.
pub(crate) struct SunCache<'a> {
    climate: &'a Climate,
    slots: [Option<(i64, SunTimes)>; 3],
    /// Number of NOAA evaluations so far (for tests of the once-per-day rule).
    pub(crate) computed: usize,
}

impl<'a> SunCache<'a> {
    pub(crate) fn new(climate: &'a Climate) -> Self {
        SunCache {
            climate,
            slots: [None; 3],
            computed: 0,
        }
    }

    /// Sun times of day index `day` (0 = 1 January 2021).
    pub(crate) fn get(&mut self, day: i64) -> SunTimes {
        // rem_euclid(3) is in 0..3.
        let slot = day.rem_euclid(3) as usize;
        if let Some((d, sun)) = self.slots[slot] {
            if d == day {
                return sun;
            }
        }
        let c = self.climate;
        let sun = noaa_sun_times(
            c.latitude_deg,
            c.longitude_deg,
            c.utc_offset_h,
            day_of_year_of_index(day),
        );
        self.computed += 1;
        self.slots[slot] = Some((day, sun));
        sun
    }

    /// Instant of the diurnal minimum of day index `day`, std seconds.
    fn minimum_s(&mut self, day: i64) -> f64 {
        day as f64 * DAY_S + minimum_std_h(&self.get(day)) * HOUR_S
    }
}

/// Diurnal shape in [−1, 1] at `t_std_s`: −1 at the minimum, +1 at 14:30.
fn diurnal_shape(t_std_s: f64, cache: &mut SunCache<'_>) -> f64 {
    let d = day_index(t_std_s);
    let max_s = |day: i64| day as f64 * DAY_S + MAX_STD_H * HOUR_S;
    let min_today = cache.minimum_s(d);
    // minimum_std_h keeps min(d) strictly between max(d−1) and max(d), so
    // each leg below has a positive length.
    if t_std_s < min_today {
        // Still on the fall from yesterday's maximum.
        let a = max_s(d - 1);
        (PI * (t_std_s - a) / (min_today - a)).cos()
    } else if t_std_s < max_s(d) {
        let b = max_s(d);
        -(PI * (t_std_s - min_today) / (b - min_today)).cos()
    } else {
        let a = max_s(d);
        let min_tomorrow = cache.minimum_s(d + 1);
        if t_std_s < min_tomorrow {
            (PI * (t_std_s - a) / (min_tomorrow - a)).cos()
        } else {
            // Tomorrow's minimum falls before midnight (a negative standard
            // hour, e.g. solar midnight east of the zone meridian): already
            // on tomorrow's rise.
            let b = max_s(d + 1);
            -(PI * (t_std_s - min_tomorrow) / (b - min_tomorrow)).cos()
        }
    }
}

/// Ambient temperature, °C, with a shared sun-time cache.
pub(crate) fn ambient_with(climate: &Climate, t_std_s: f64, cache: &mut SunCache<'_>) -> f64 {
    let mean = interpolate_monthly(&climate.monthly_mean_c, t_std_s);
    let amplitude = 0.5 * interpolate_monthly(&climate.monthly_range_k, t_std_s);
    mean + amplitude * diurnal_shape(t_std_s, cache)
}

/// Daylight by the NOAA sun (sunrise ≤ t < sunset) with a shared cache.
/// The day before and after are checked too, because sun times expressed
/// in local standard hours may fall before 0 or after 24.
pub(crate) fn solar_daylight_with(t_std_s: f64, cache: &mut SunCache<'_>) -> bool {
    let d = day_index(t_std_s);
    (d - 1..=d + 1).any(|day| {
        let sun = cache.get(day);
        let base = day as f64 * DAY_S;
        let rise = base + sun.sunrise_h * HOUR_S;
        let set = base + sun.sunset_h * HOUR_S;
        rise <= t_std_s && t_std_s < set
    })
}

/// Daylight for any [`Daylight`] rule with a shared cache.
pub(crate) fn daylight_with(
    climate: &Climate,
    t_std_s: f64,
    daylight: &Daylight,
    cache: &mut SunCache<'_>,
) -> bool {
    match *daylight {
        Daylight::Solar => solar_daylight_with(t_std_s, cache),
        Daylight::Fixed {
            sunrise_clock_h,
            sunset_clock_h,
        } => {
            let clock = climate.std_s_to_clock_h(t_std_s);
            if sunrise_clock_h <= sunset_clock_h {
                sunrise_clock_h <= clock && clock < sunset_clock_h
            } else {
                // Window across midnight, e.g. 22:00–04:00.
                clock >= sunrise_clock_h || clock < sunset_clock_h
            }
        }
    }
}
