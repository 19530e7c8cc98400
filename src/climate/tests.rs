//! Unit and property tests of the climate module.

use super::ambient::{minimum_std_h, SunCache, MAX_STD_H};
use super::calendar::{day_index, DAY_S, HOUR_S, YEAR_S};
use super::*;
use approx::assert_abs_diff_eq;
use proptest::prelude::*;

/// A climate at a given place with constant monthly values.
fn flat(lat: f64, lon: f64, utc: f64, mean: f64, range: f64) -> Climate {
    Climate {
        name: "flat".into(),
        latitude_deg: lat,
        longitude_deg: lon,
        utc_offset_h: utc,
        dst: DstRule::Eu,
        monthly_mean_c: [mean; 12],
        monthly_range_k: [range; 12],
    }
}

fn germany() -> Climate {
    Climate::preset("germany").unwrap()
}

/// Day of year of a 2021 date.
fn doy(month: u32, day: u32) -> u32 {
    calendar::first_day_of_month(month) + day - 1
}

fn hm(h: f64, m: f64) -> f64 {
    h + m / 60.0
}

// ---- NOAA check values (CLIMATE.md) ----

#[test]
fn noaa_berlin_solstices() {
    // UTC offset 0, so local standard hours are UTC hours.
    let berlin = flat(52.52, 13.405, 0.0, 0.0, 0.0);
    let two_min = 2.0 / 60.0;
    let june = berlin.sun_times(doy(6, 21));
    assert_eq!(june.kind, SunKind::Normal);
    assert_abs_diff_eq!(june.sunrise_h, hm(2.0, 43.0), epsilon = two_min);
    assert_abs_diff_eq!(june.sunset_h, hm(19.0, 33.0), epsilon = two_min);
    let dec = berlin.sun_times(doy(12, 21));
    assert_abs_diff_eq!(dec.sunrise_h, hm(7.0, 15.0), epsilon = two_min);
    assert_abs_diff_eq!(dec.sunset_h, hm(14.0, 54.0), epsilon = two_min);
}

#[test]
fn noaa_berlin_local_offset_shifts_by_one_hour() {
    let utc = flat(52.52, 13.405, 0.0, 0.0, 0.0).sun_times(doy(6, 21));
    let cet = flat(52.52, 13.405, 1.0, 0.0, 0.0).sun_times(doy(6, 21));
    // γ moves by 1 h of the year between the two; well under a second.
    assert_abs_diff_eq!(cet.sunrise_h - utc.sunrise_h, 1.0, epsilon = 1e-3);
}

#[test]
fn noaa_helsinki_day_lengths() {
    let helsinki = Climate::preset("helsinki").unwrap();
    assert_abs_diff_eq!(
        helsinki.sun_times(doy(6, 21)).day_length_h(),
        18.9,
        epsilon = 0.1
    );
    assert_abs_diff_eq!(
        helsinki.sun_times(doy(12, 21)).day_length_h(),
        5.8,
        epsilon = 0.1
    );
}

#[test]
fn polar_night_and_midnight_sun() {
    // Longyearbyen, 78.22 N.
    let svalbard = flat(78.22, 15.65, 1.0, -5.0, 4.0);
    let june = svalbard.sun_times(doy(6, 21));
    assert_eq!(june.kind, SunKind::MidnightSun);
    assert_abs_diff_eq!(june.day_length_h(), 24.0, epsilon = 1e-12);
    let dec = svalbard.sun_times(doy(12, 21));
    assert_eq!(dec.kind, SunKind::PolarNight);
    assert_abs_diff_eq!(dec.day_length_h(), 0.0, epsilon = 1e-12);
    let june_noon = june.solar_noon_h() * HOUR_S + f64::from(doy(6, 21) - 1) * DAY_S;
    assert!(svalbard.is_daylight(june_noon - 11.0 * HOUR_S));
    let dec_noon = f64::from(doy(12, 21) - 1) * DAY_S + dec.solar_noon_h() * HOUR_S;
    assert!(!svalbard.is_daylight(dec_noon));
    // Minimum at solar midnight in both cases.
    assert_abs_diff_eq!(minimum_std_h(&june), june.solar_noon_h() - 12.0);
    let at_min = f64::from(doy(12, 21) - 1) * DAY_S + minimum_std_h(&dec) * HOUR_S;
    assert_abs_diff_eq!(svalbard.ambient_c(at_min), -7.0, epsilon = 1e-9);
}

#[test]
fn poles_stay_finite() {
    for lat in [-90.0, 90.0] {
        let pole = flat(lat, 0.0, 0.0, -20.0, 2.0);
        for d in [1, 80, 172, 355] {
            let sun = pole.sun_times(d);
            assert!(sun.sunrise_h.is_finite() && sun.sunset_h.is_finite());
            assert_ne!(sun.kind, SunKind::Normal);
        }
        let t = f64::from(doy(6, 21)) * DAY_S;
        assert!((-21.0..=-19.0).contains(&pole.ambient_c(t)));
    }
}

// ---- Calendar and daylight saving ----

#[test]
fn dst_boundaries_2021() {
    let de = germany();
    // 28 March 01:00 UTC = 02:00 CET (std); 31 October 01:00 UTC = 02:00 CET.
    let start = f64::from(doy(3, 28) - 1) * DAY_S + 2.0 * HOUR_S;
    let end = f64::from(doy(10, 31) - 1) * DAY_S + 2.0 * HOUR_S;
    assert!(!de.is_dst(start - 1.0));
    assert!(de.is_dst(start));
    assert!(de.is_dst(end - 1.0));
    assert!(!de.is_dst(end));
    // Clock reading around the changes.
    assert_abs_diff_eq!(
        de.std_s_to_clock_h(start - 1.0),
        2.0 - 1.0 / 3600.0,
        epsilon = 1e-9
    );
    assert_abs_diff_eq!(de.std_s_to_clock_h(start), 3.0);
    assert_abs_diff_eq!(
        de.std_s_to_clock_h(end - 1.0),
        3.0 - 1.0 / 3600.0,
        epsilon = 1e-9
    );
    assert_abs_diff_eq!(de.std_s_to_clock_h(end), 2.0);
    // Helsinki (UTC+2) changes at 03:00 EET.
    let fi = Climate::preset("helsinki").unwrap();
    assert!(!fi.is_dst(start + HOUR_S - 1.0));
    assert!(fi.is_dst(start + HOUR_S));
    // No DST rule, no DST.
    let mut none = germany();
    none.dst = DstRule::None;
    assert!(!none.is_dst(f64::from(doy(7, 1)) * DAY_S));
}

#[test]
fn clock_to_std_at_the_changes() {
    let de = germany();
    let day = |m, d| f64::from(doy(m, d) - 1) * DAY_S;
    // Before the spring change: clock = std.
    assert_eq!(
        de.clock_to_std_s(3, 28, 1.5).unwrap(),
        day(3, 28) + 1.5 * HOUR_S
    );
    // After it: clock 03:30 CEST = 02:30 CET.
    assert_eq!(
        de.clock_to_std_s(3, 28, 3.5).unwrap(),
        day(3, 28) + 2.5 * HOUR_S
    );
    // Skipped hour 02:30 is read as standard time (= 03:30 on the clock).
    let gap = de.clock_to_std_s(3, 28, 2.5).unwrap();
    assert_eq!(gap, day(3, 28) + 2.5 * HOUR_S);
    assert_abs_diff_eq!(de.std_s_to_clock_h(gap), 3.5);
    // Repeated hour 02:30 on 31 October: its first (DST) occurrence.
    assert_eq!(
        de.clock_to_std_s(10, 31, 2.5).unwrap(),
        day(10, 31) + 1.5 * HOUR_S
    );
    assert_eq!(
        de.clock_to_std_s(10, 31, 3.5).unwrap(),
        day(10, 31) + 3.5 * HOUR_S
    );
    // Summer: std = clock − 1 h; winter: std = clock.
    assert_eq!(
        de.clock_to_std_s(7, 15, 14.5).unwrap(),
        day(7, 15) + 13.5 * HOUR_S
    );
    assert_eq!(
        de.clock_to_std_s(1, 15, 7.0).unwrap(),
        day(1, 15) + 7.0 * HOUR_S
    );
}

#[test]
fn clock_to_std_validates() {
    let de = germany();
    let field = |r: Result<f64, ClimateError>| match r {
        Err(ClimateError::InvalidTime { field, .. }) => field,
        other => panic!("expected InvalidTime, got {other:?}"),
    };
    assert_eq!(field(de.clock_to_std_s(0, 1, 0.0)), "month");
    assert_eq!(field(de.clock_to_std_s(13, 1, 0.0)), "month");
    assert_eq!(field(de.clock_to_std_s(2, 29, 0.0)), "day");
    assert_eq!(field(de.clock_to_std_s(4, 31, 0.0)), "day");
    assert_eq!(field(de.clock_to_std_s(4, 0, 0.0)), "day");
    assert_eq!(field(de.clock_to_std_s(4, 1, 24.0)), "clock_h");
    assert_eq!(field(de.clock_to_std_s(4, 1, -0.1)), "clock_h");
    assert_eq!(field(de.clock_to_std_s(4, 1, f64::NAN)), "clock_h");
    assert!(de.clock_to_std_s(12, 31, 23.99).is_ok());
}

#[test]
fn seasons() {
    assert_eq!(Season::Summer.departure(), (7, 15, 14.5));
    assert_eq!(Season::Transition.departure(), (10, 15, 10.5));
    assert_eq!(Season::Winter.departure(), (1, 15, 7.0));
    for s in Season::ALL {
        assert_eq!(s.to_string().parse::<Season>().unwrap(), s);
    }
    let err = "spring".parse::<Season>().unwrap_err();
    assert_eq!(
        err,
        ClimateError::UnknownSeason {
            name: "spring".into()
        }
    );
    assert!(err.to_string().contains("summer, transition, winter"));
    #[derive(Deserialize)]
    struct S {
        season: Season,
    }
    let s: S = toml::from_str("season = \"transition\"").unwrap();
    assert_eq!(s.season, Season::Transition);
    let de = germany();
    // Summer departure 14:30 CEST = 13:30 CET.
    let t = de.departure_std_s(Season::Summer);
    assert_eq!(t, de.clock_to_std_s(7, 15, 14.5).unwrap());
    assert_abs_diff_eq!(de.std_s_to_clock_h(t), 14.5);
}

// ---- Ambient temperature ----

#[test]
fn monthly_means_at_month_middles() {
    let de = germany();
    for m in 0..12 {
        let t = calendar::month_middle_s(m);
        assert_abs_diff_eq!(de.mean_c_at(t), de.monthly_mean_c[m], epsilon = 1e-12);
        assert_abs_diff_eq!(de.range_k_at(t), de.monthly_range_k[m], epsilon = 1e-12);
    }
    // 1 January 00:00 lies 15.5 days after mid-December and 15.5 days
    // before mid-January: the average of the two.
    assert_abs_diff_eq!(de.mean_c_at(0.0), (1.8 + 0.9) / 2.0, epsilon = 1e-12);
    assert_abs_diff_eq!(de.mean_c_at(YEAR_S), (1.8 + 0.9) / 2.0, epsilon = 1e-12);
    assert_abs_diff_eq!(
        de.mean_c_at(-1.0),
        de.mean_c_at(YEAR_S - 1.0),
        epsilon = 1e-12
    );
}

#[test]
fn maximum_at_1430_and_minimum_at_sunrise() {
    let de = germany();
    for m in 0..12 {
        let mid = calendar::month_middle_s(m);
        let d = day_index(mid);
        let t_max = d as f64 * DAY_S + MAX_STD_H * HOUR_S;
        let expected = de.mean_c_at(t_max) + 0.5 * de.range_k_at(t_max);
        assert_abs_diff_eq!(de.ambient_c(t_max), expected, epsilon = 1e-9);
        // Close to the monthly figures themselves: 14:30 lies 2.5 h (31-day
        // months) or 14.5 h (30-day months, February) after the middle
        // instant; the steepest slope (Sep → Oct, −0.14 K/day) moves it 0.11 K.
        let monthly = de.monthly_mean_c[m] + 0.5 * de.monthly_range_k[m];
        assert_abs_diff_eq!(de.ambient_c(t_max), monthly, epsilon = 0.15);
        let sunrise = de.sun_times(d as u32 + 1);
        let t_min = d as f64 * DAY_S + sunrise.sunrise_h * HOUR_S;
        let expected = de.mean_c_at(t_min) - 0.5 * de.range_k_at(t_min);
        assert_abs_diff_eq!(de.ambient_c(t_min), expected, epsilon = 1e-9);
    }
    // Constant climate: exactly mean ± range/2.
    let c = flat(49.95, 11.58, 1.0, 10.0, 8.0);
    let d = 100;
    let sun = c.sun_times(d as u32 + 1);
    assert_abs_diff_eq!(
        c.ambient_c(d as f64 * DAY_S + 14.5 * HOUR_S),
        14.0,
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(
        c.ambient_c(d as f64 * DAY_S + sun.sunrise_h * HOUR_S),
        6.0,
        epsilon = 1e-12
    );
    // 14:30 standard is 15:30 on the clock in summer.
    let t = c.clock_to_std_s(7, 15, 15.5).unwrap();
    assert_abs_diff_eq!(c.ambient_c(t), 14.0, epsilon = 1e-12);
}

/// Largest step between consecutive seconds over [t0, t0 + span).
fn max_jump(c: &Climate, t0: f64, span_s: usize) -> f64 {
    let v = c.ambient_series(t0, 1.0, span_s);
    v.windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn continuous_across_midnight_sunrise_and_new_year() {
    let de = germany();
    // Two whole January days (two midnights, sunrises and maxima).
    assert!(max_jump(&de, 14.0 * DAY_S - 3600.0, 2 * 86_400) < 0.01);
    // Summer, short nights.
    assert!(max_jump(&de, f64::from(doy(6, 20)) * DAY_S, 2 * 86_400) < 0.01);
    // A trip across 31 December → 1 January (and past the year).
    assert!(max_jump(&de, YEAR_S - 6.0 * HOUR_S, 12 * 3600) < 0.01);
    assert_abs_diff_eq!(
        de.ambient_c(YEAR_S + 5.0),
        de.ambient_c(5.0),
        epsilon = 1e-9
    );
    // The DST change does not touch the std-time course.
    let start = f64::from(doy(3, 28) - 1) * DAY_S + 2.0 * HOUR_S;
    assert!(max_jump(&de, start - 60.0, 120) < 0.01);
    // Polar transitions (Svalbard, 78 N) in autumn and spring.
    let sv = flat(78.22, 15.65, 1.0, -5.0, 6.0);
    assert!(max_jump(&sv, f64::from(doy(10, 24)) * DAY_S, 6 * 86_400) < 0.01);
    assert!(max_jump(&sv, f64::from(doy(4, 16)) * DAY_S, 6 * 86_400) < 0.01);
}

#[test]
fn daily_average_follows_the_half_cosine_asymmetry() {
    let c = flat(49.95, 11.58, 1.0, 10.0, 8.0);
    let amplitude = 4.0;
    let d: i64 = 100;
    let rise = |day: i64| c.sun_times(day as u32 + 1).sunrise_h;
    // Sunrise to sunrise: a full rise and a full fall, each averaging 0.
    let t0 = d as f64 * DAY_S + rise(d) * HOUR_S;
    let t1 = (d + 1) as f64 * DAY_S + rise(d + 1) * HOUR_S;
    let n = (t1 - t0).round() as usize;
    let dt = (t1 - t0) / n as f64;
    let avg: f64 = c.ambient_series(t0, dt, n).iter().sum::<f64>() / n as f64;
    assert_abs_diff_eq!(avg, 10.0, epsilon = 1e-6);
    // Midnight to midnight: the fall legs around the day's two midnights
    // have lengths L1 = 24 − 14.5 + sunrise(d) and L2 = 9.5 + sunrise(d+1),
    // so the day keeps A/(24π)·(L2 sin(9.5π/L2) − L1 sin(9.5π/L1)).
    let l1 = 24.0 - MAX_STD_H + rise(d);
    let l2 = 24.0 - MAX_STD_H + rise(d + 1);
    let tail = 24.0 - MAX_STD_H;
    let pi = std::f64::consts::PI;
    let expected = 10.0
        + amplitude / (24.0 * pi) * (l2 * (tail * pi / l2).sin() - l1 * (tail * pi / l1).sin());
    let v = c.ambient_series(d as f64 * DAY_S, 1.0, 86_400);
    let avg = v.iter().sum::<f64>() / v.len() as f64;
    assert_abs_diff_eq!(avg, expected, epsilon = 1e-6);
    assert!((avg - 10.0).abs() < 0.05, "asymmetry stays small: {avg}");
    // Germany, 16 July (the month's middle): the day's mean is 18.3 °C
    // up to the interpolation kink and the sunrise drift (few hundredths).
    let de = germany();
    let v = de.ambient_series(f64::from(doy(7, 16) - 1) * DAY_S, 1.0, 86_400);
    let avg = v.iter().sum::<f64>() / v.len() as f64;
    assert_abs_diff_eq!(avg, 18.3, epsilon = 0.05);
}

#[test]
fn reference_winter_trip_of_model_section_8() {
    let de = germany();
    let t0 = de.clock_to_std_s(1, 15, 7.0).unwrap();
    assert_eq!(t0, de.departure_std_s(Season::Winter));
    let n = 6540;
    let temps = de.ambient_series(t0, 1.0, n);
    let mean = temps.iter().sum::<f64>() / n as f64;
    println!("mean ambient over the 6540 s winter reference trip: {mean:.4} °C");
    assert_abs_diff_eq!(mean, -1.29, epsilon = 1.0);
    let fixed = Daylight::Fixed {
        sunrise_clock_h: 8.0,
        sunset_clock_h: 16.5,
    };
    let day = de.daylight_series(t0, 1.0, n, &fixed);
    let day_h = day.iter().filter(|&&b| b).count() as f64 / 3600.0;
    let night_h = day.iter().filter(|&&b| !b).count() as f64 / 3600.0;
    assert_abs_diff_eq!(night_h, 1.00, epsilon = 1e-12);
    assert_abs_diff_eq!(day_h, 0.8167, epsilon = 1e-4);
    // NOAA's Bayreuth sunrise on 15 January is minutes after 08:00 CET.
    let sun = de.sun_times(15);
    assert!((8.0..8.25).contains(&sun.sunrise_h), "{}", sun.sunrise_h);
}

#[test]
fn fixed_daylight_compares_clock_time() {
    let de = germany();
    let fixed = Daylight::Fixed {
        sunrise_clock_h: 8.0,
        sunset_clock_h: 16.5,
    };
    // In July 08:00 on the clock is 07:00 std.
    let t = de.clock_to_std_s(7, 15, 8.0).unwrap();
    assert!(de.is_daylight_with(t, &fixed));
    assert!(!de.is_daylight_with(t - 1.0, &fixed));
    let t = de.clock_to_std_s(7, 15, 16.5).unwrap();
    assert!(!de.is_daylight_with(t, &fixed));
    assert!(de.is_daylight_with(t - 1.0, &fixed));
    // Window across midnight.
    let night_shift = Daylight::Fixed {
        sunrise_clock_h: 22.0,
        sunset_clock_h: 4.0,
    };
    assert!(de.is_daylight_with(de.clock_to_std_s(1, 2, 23.0).unwrap(), &night_shift));
    assert!(de.is_daylight_with(de.clock_to_std_s(1, 2, 1.0).unwrap(), &night_shift));
    assert!(!de.is_daylight_with(de.clock_to_std_s(1, 2, 12.0).unwrap(), &night_shift));
}

#[test]
fn solar_daylight_matches_noaa_times() {
    let de = germany();
    let d = doy(1, 15);
    let sun = de.sun_times(d);
    let base = f64::from(d - 1) * DAY_S;
    let rise = base + sun.sunrise_h * HOUR_S;
    let set = base + sun.sunset_h * HOUR_S;
    assert!(!de.is_daylight(rise - 1.0));
    assert!(de.is_daylight(rise));
    assert!(de.is_daylight(set - 1.0));
    assert!(!de.is_daylight(set));
    assert!(de.is_daylight_with(rise, &Daylight::Solar));
}

#[test]
fn series_computes_sun_times_once_per_day() {
    let de = germany();
    let mut cache = SunCache::new(&de);
    let t0 = 10.0 * DAY_S + 0.3;
    for k in 0..(3 * 86_400) {
        let t = t0 + k as f64;
        ambient::ambient_with(&de, t, &mut cache);
        ambient::daylight_with(&de, t, &Daylight::Solar, &mut cache);
    }
    // Days 9..=14 at most: the 3 days spanned plus one on each side.
    assert!(cache.computed <= 6, "{} NOAA evaluations", cache.computed);
}

// ---- Presets and parsing ----

#[test]
fn presets_parse_and_validate() {
    assert_eq!(Climate::preset_names(), &["germany", "madrid", "helsinki"]);
    for &name in Climate::preset_names() {
        let c = Climate::preset(name).unwrap();
        assert_eq!(c.name, name);
        c.validate().unwrap();
        assert_eq!(c.dst, DstRule::Eu);
    }
    let de = germany();
    assert_eq!(
        (de.latitude_deg, de.longitude_deg, de.utc_offset_h),
        (49.95, 11.58, 1.0)
    );
    assert_eq!(de.monthly_mean_c[0], 0.9);
    assert_eq!(de.monthly_mean_c[6], 18.3);
    assert_eq!(
        de.monthly_range_k,
        [4.5, 5.5, 7.0, 9.0, 10.0, 10.0, 10.0, 9.5, 8.5, 6.5, 4.5, 4.0]
    );
    let madrid = Climate::preset("madrid").unwrap();
    assert_eq!(madrid.longitude_deg, -3.68);
    // Range = AEMET mean max − mean min, e.g. July 32.1 − 19.0.
    assert_abs_diff_eq!(madrid.monthly_range_k[6], 32.1 - 19.0, epsilon = 1e-9);
    assert_abs_diff_eq!(madrid.monthly_range_k[0], 9.8 - 2.7, epsilon = 1e-9);
    let helsinki = Climate::preset("helsinki").unwrap();
    assert_eq!(helsinki.utc_offset_h, 2.0);
    assert_eq!(helsinki.monthly_mean_c[1], -4.7);
    assert_eq!(helsinki.monthly_range_k[0], 5.0);
    assert_eq!(helsinki.monthly_range_k[6], 8.5);
}

#[test]
fn unknown_preset_lists_known_names() {
    let err = Climate::preset("mars").unwrap_err();
    match &err {
        ClimateError::UnknownPreset { name, known } => {
            assert_eq!(name, "mars");
            assert_eq!(known, "germany, madrid, helsinki");
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("germany, madrid, helsinki"));
}

const GOOD: &str = r#"name = "test"
source = "hand-made"
latitude_deg = 50.0
longitude_deg = 10.0
utc_offset_h = 1.0
dst = "none"
monthly_mean_c = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
monthly_range_k = [5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5]
"#;

#[test]
fn good_file_parses() {
    let c = Climate::from_toml_str(GOOD, "good.toml").unwrap();
    assert_eq!(c.dst, DstRule::None);
    assert_eq!(c.monthly_mean_c[11], 12.0);
    assert!(!c.is_dst(f64::from(doy(7, 1)) * DAY_S));
}

#[test]
fn syntax_error_has_position() {
    let text = GOOD.replace("utc_offset_h = 1.0", "utc_offset_h = = 1.0");
    match Climate::from_toml_str(&text, "bad.toml").unwrap_err() {
        ClimateError::Parse {
            origin,
            line,
            column,
            ..
        } => {
            assert_eq!(origin, "bad.toml");
            assert_eq!(line, 5);
            assert!(column > 1, "column {column}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_field_is_named() {
    let text = format!("{GOOD}altitude_m = 340\n");
    let err = Climate::from_toml_str(&text, "bad.toml").unwrap_err();
    match &err {
        ClimateError::UnknownField {
            field,
            allowed,
            line,
            ..
        } => {
            assert_eq!(field, "altitude_m");
            assert!(allowed.contains("latitude_deg"));
            assert_eq!(*line, 9);
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("altitude_m"));
}

#[test]
fn missing_or_mistyped_field_is_a_parse_error_naming_it() {
    let text = GOOD.replace("source = \"hand-made\"\n", "");
    match Climate::from_toml_str(&text, "bad.toml").unwrap_err() {
        ClimateError::Parse { message, .. } => assert!(message.contains("source"), "{message}"),
        other => panic!("{other:?}"),
    }
    let text = GOOD.replace("dst = \"none\"", "dst = \"us\"");
    match Climate::from_toml_str(&text, "bad.toml").unwrap_err() {
        ClimateError::Parse { line, .. } => assert_eq!(line, 6),
        other => panic!("{other:?}"),
    }
}

fn invalid_field(text: &str) -> (String, String, String) {
    match Climate::from_toml_str(text, "bad.toml").unwrap_err() {
        ClimateError::InvalidField {
            field,
            value,
            allowed,
            origin,
        } => {
            assert_eq!(origin, "bad.toml");
            (field, value, allowed)
        }
        other => panic!("expected InvalidField, got {other:?}"),
    }
}

#[test]
fn out_of_range_values_are_named() {
    let (field, value, allowed) =
        invalid_field(&GOOD.replace("latitude_deg = 50.0", "latitude_deg = 95.0"));
    assert_eq!((field.as_str(), value.as_str()), ("latitude_deg", "95"));
    assert_eq!(allowed, "-90 to 90");
    let (field, ..) = invalid_field(&GOOD.replace("longitude_deg = 10.0", "longitude_deg = 181"));
    assert_eq!(field, "longitude_deg");
    let (field, value, allowed) = invalid_field(&GOOD.replace(
        "[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]",
        "[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]",
    ));
    assert_eq!(
        (field.as_str(), value.as_str()),
        ("monthly_mean_c", "11 values")
    );
    assert!(allowed.contains("12"));
    let (field, value, _) = invalid_field(&GOOD.replace(
        "[5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5]",
        "[5, 5, 5, -1, 5, 5, 5, 5, 5, 5, 5, 5]",
    ));
    assert_eq!(
        (field.as_str(), value.as_str()),
        ("monthly_range_k[3]", "-1")
    );
    let (field, value, _) = invalid_field(&GOOD.replace("[1, 2, 3,", "[nan, 2, 3,"));
    assert_eq!(
        (field.as_str(), value.as_str()),
        ("monthly_mean_c[0]", "NaN")
    );
    let (field, ..) = invalid_field(&GOOD.replace("\"hand-made\"", "\"  \""));
    assert_eq!(field, "source");
    let (field, ..) = invalid_field(&GOOD.replace("utc_offset_h = 1.0", "utc_offset_h = 15"));
    assert_eq!(field, "utc_offset_h");
}

// ---- Series equal the pointwise functions ----

proptest! {
    #[test]
    fn series_equal_pointwise(
        t0 in -2.0 * DAY_S..(YEAR_S + 2.0 * DAY_S),
        dt in 0.1f64..900.0,
        n in 0usize..200,
        which in 0usize..3,
    ) {
        let c = Climate::preset(Climate::preset_names()[which]).unwrap();
        let temps = c.ambient_series(t0, dt, n);
        let fixed = Daylight::Fixed { sunrise_clock_h: 8.0, sunset_clock_h: 16.5 };
        let solar = c.daylight_series(t0, dt, n, &Daylight::Solar);
        let fixed_series = c.daylight_series(t0, dt, n, &fixed);
        prop_assert_eq!(temps.len(), n);
        for k in 0..n {
            let t = t0 + (k as f64 + 0.5) * dt;
            prop_assert_eq!(temps[k], c.ambient_c(t));
            prop_assert_eq!(solar[k], c.is_daylight(t));
            prop_assert_eq!(fixed_series[k], c.is_daylight_with(t, &fixed));
        }
    }

    #[test]
    fn ambient_stays_within_mean_plus_minus_half_range(
        t in -DAY_S..(YEAR_S + DAY_S),
        lat in -90.0f64..90.0,
        lon in -180.0f64..180.0,
    ) {
        let mut c = germany();
        c.latitude_deg = lat;
        c.longitude_deg = lon;
        let half = 0.5 * c.range_k_at(t);
        let v = c.ambient_c(t);
        prop_assert!(v.is_finite());
        prop_assert!((v - c.mean_c_at(t)).abs() <= half + 1e-9);
    }

    #[test]
    fn clock_round_trip(month in 1u32..=12, day in 1u32..=31, clock_h in 0.0f64..24.0) {
        let de = germany();
        prop_assume!(day <= calendar::days_in_month(month));
        // The skipped spring hour has no clock reading of its own.
        prop_assume!(!(month == 3 && day == 28 && (2.0..3.0).contains(&clock_h)));
        let t = de.clock_to_std_s(month, day, clock_h).unwrap();
        prop_assert!((de.std_s_to_clock_h(t) - clock_h).abs() < 1e-9);
        // Same calendar day, except that a late DST clock time stays on it.
        let d = day_index(t + if de.is_dst(t) { HOUR_S } else { 0.0 });
        prop_assert_eq!(d, i64::from(doy(month, day)) - 1);
    }
}
