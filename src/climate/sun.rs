//! Sunrise and sunset from the NOAA "General Solar Position Calculations"
//! (NOAA Global Monitoring Division), as quoted in CLIMATE.md.

use std::f64::consts::PI;

/// Whether the sun rises and sets on a day.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SunKind {
    /// The sun rises and sets.
    Normal,
    /// The sun stays below the horizon all day; `sunrise_h == sunset_h ==`
    /// solar noon (day length 0).
    PolarNight,
    /// The sun stays above the horizon all day; `sunrise_h` is solar noon
    /// − 12 h and `sunset_h` solar noon + 12 h (day length 24 h).
    MidnightSun,
}

/// Sunrise and sunset of one day, in hours of local STANDARD time (no
/// daylight saving) after that day's midnight. Values may fall outside
/// 0..24 where longitude and UTC offset disagree strongly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SunTimes {
    /// Sunrise, local standard hours.
    pub sunrise_h: f64,
    /// Sunset, local standard hours.
    pub sunset_h: f64,
    /// Normal day, polar night or midnight sun.
    pub kind: SunKind,
}

impl SunTimes {
    /// Day length in hours (0 in polar night, 24 under the midnight sun).
    pub fn day_length_h(&self) -> f64 {
        self.sunset_h - self.sunrise_h
    }

    /// Solar noon, local standard hours (midway between sunrise and
    /// sunset, which the NOAA equations place symmetrically).
    pub fn solar_noon_h(&self) -> f64 {
        0.5 * (self.sunrise_h + self.sunset_h)
    }
}

/// Sun times by NOAA for a day of year (1..=365) of the non-leap reference
/// year. **Decision:** the fractional year γ is taken once per day, at local
/// standard noon (CLIMATE.md allows this; the error is well under a minute).
/// Latitude is clamped to ±89.99° so that the hour-angle equation stays
/// finite at the poles.
pub(crate) fn noaa_sun_times(
    latitude_deg: f64,
    longitude_deg: f64,
    utc_offset_h: f64,
    day_of_year: u32,
) -> SunTimes {
    let noon_utc_h = 12.0 - utc_offset_h;
    // NOAA: γ = 2π/365 · (doy − 1 + (hour − 12)/24), hour in UTC.
    let gamma = 2.0 * PI / 365.0 * (f64::from(day_of_year) - 1.0 + (noon_utc_h - 12.0) / 24.0);
    let eqtime_min = 229.18
        * (0.000075 + 0.001868 * gamma.cos()
            - 0.032077 * gamma.sin()
            - 0.014615 * (2.0 * gamma).cos()
            - 0.040849 * (2.0 * gamma).sin());
    let decl = 0.006918 - 0.399912 * gamma.cos() + 0.070257 * gamma.sin()
        - 0.006758 * (2.0 * gamma).cos()
        + 0.000907 * (2.0 * gamma).sin()
        - 0.002697 * (3.0 * gamma).cos()
        + 0.00148 * (3.0 * gamma).sin();
    let lat = latitude_deg.clamp(-89.99, 89.99).to_radians();
    // Zenith 90.833° = refraction + solar disc radius (NOAA).
    let cos_ha = 90.833_f64.to_radians().cos() / (lat.cos() * decl.cos()) - lat.tan() * decl.tan();
    // sunrise/sunset (min UTC) = 720 − 4·(lon ± ha) − eqtime; their midpoint
    // is solar noon.
    let noon_std_h = (720.0 - 4.0 * longitude_deg - eqtime_min) / 60.0 + utc_offset_h;
    let (half_day_h, kind) = if cos_ha > 1.0 {
        (0.0, SunKind::PolarNight)
    } else if cos_ha < -1.0 {
        (12.0, SunKind::MidnightSun)
    } else {
        // 4 min per degree of hour angle.
        (4.0 * cos_ha.acos().to_degrees() / 60.0, SunKind::Normal)
    };
    SunTimes {
        sunrise_h: noon_std_h - half_day_h,
        sunset_h: noon_std_h + half_day_h,
        kind,
    }
}
