//! The Gregorian calendar of the projection year: month lengths, leap
//! years, weekdays (pure).
//!
//! The climate module's calendar is fixed to its reference year 2021; a
//! fleet projects a year of its own (2030 by default), whose weekdays differ.

/// Whether `year` is a Gregorian leap year.
pub fn is_leap(year: i32) -> bool {
    (year % 4 == 0 && year % 100 != 0) || year % 400 == 0
}

/// Days of `month` (1–12) in `year`.
pub fn days_in_month(year: i32, month: u32) -> u32 {
    match month {
        2 if is_leap(year) => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    }
}

/// Days in `year`: 365 or 366.
pub fn days_in_year(year: i32) -> u32 {
    if is_leap(year) {
        366
    } else {
        365
    }
}

/// Weekday of a date, 0 = Monday … 6 = Sunday (Sakamoto's method for the
/// Gregorian calendar).
pub fn weekday(year: i32, month: u32, day: u32) -> u32 {
    const T: [i32; 12] = [0, 3, 2, 5, 0, 3, 5, 1, 4, 6, 2, 4];
    let m = month.clamp(1, 12);
    let y = if m < 3 { year - 1 } else { year };
    // rem_euclid keeps years before 1 AD in range; the result is 0 = Sunday.
    let sunday0 = (y + y.div_euclid(4) - y.div_euclid(100)
        + y.div_euclid(400)
        + T[m as usize - 1]
        + day as i32)
        .rem_euclid(7);
    // 0..7 fits u32; shift to 0 = Monday.
    (sunday0 as u32 + 6) % 7
}

/// The date and hour of day of `hour_of_year` (0-based, 0 = 1 January
/// 00:00–01:00) in `year`: (month 1–12, day 1–31, hour 0–23). An hour past
/// the year's end stays in 31 December's last day.
pub fn date_of_hour(year: i32, hour_of_year: u32) -> (u32, u32, u32) {
    let mut day = hour_of_year / 24;
    for month in 1..=12 {
        let n = days_in_month(year, month);
        if day < n || month == 12 {
            return (month, (day + 1).min(n), hour_of_year % 24);
        }
        day -= n;
    }
    unreachable!("the loop returns in December")
}

/// English month name of `month` (1–12).
pub fn month_name(month: u32) -> &'static str {
    const NAMES: [&str; 12] = [
        "January",
        "February",
        "March",
        "April",
        "May",
        "June",
        "July",
        "August",
        "September",
        "October",
        "November",
        "December",
    ];
    NAMES[(month.clamp(1, 12) - 1) as usize]
}

/// Whether a weekday (0 = Monday) is Saturday or Sunday.
pub fn is_weekend(weekday: u32) -> bool {
    weekday >= 5
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hours_map_to_dates() {
        // Hour 18 = 1 January 18:00; 59 days after 1 January is 1 March in
        // a common year and 29 February in a leap year; 8759 = 31 Dec 23:00.
        assert_eq!(date_of_hour(2030, 18), (1, 1, 18));
        assert_eq!(date_of_hour(2030, 59 * 24), (3, 1, 0));
        assert_eq!(date_of_hour(2028, 59 * 24 + 7), (2, 29, 7));
        assert_eq!(date_of_hour(2030, 8759), (12, 31, 23));
        assert_eq!(month_name(10), "October");
    }

    #[test]
    fn known_weekdays() {
        assert_eq!(weekday(2021, 1, 1), 4); // Friday, as climate::calendar
        assert_eq!(weekday(2030, 1, 1), 1); // Tuesday
        assert_eq!(weekday(2024, 2, 29), 3); // Thursday
        assert_eq!(weekday(2000, 1, 1), 5); // Saturday
        assert_eq!(weekday(2030, 12, 31), 1); // Tuesday (365 days = 52 weeks + 1)
    }

    #[test]
    fn month_lengths() {
        assert_eq!((1..=12).map(|m| days_in_month(2030, m)).sum::<u32>(), 365);
        assert_eq!((1..=12).map(|m| days_in_month(2028, m)).sum::<u32>(), 366);
        assert!(!is_leap(1900) && is_leap(2000) && !is_leap(2030) && is_leap(2028));
        assert_eq!(days_in_year(2030), 365);
    }
}
