//! The `time_s,speed_kmh` CSV format, and resampling onto the 1 s grid. Pure.

use super::CycleError;

/// The one accepted header.
const HEADER: &str = "time_s,speed_kmh";

/// Parse the CSV text into speeds in km/h at t = 0, 1, 2, … s.
///
/// See [`super::Cycle::from_csv_str`] for the rules.
pub(super) fn parse_1hz_kmh(text: &str, source_name: &str) -> Result<Vec<f64>, CycleError> {
    // A UTF-8 byte-order mark is what spreadsheet programs put in front of
    // an exported CSV; it is not part of the header.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // 1-based line numbers, so that messages point at the line an editor shows.
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty());

    let Some((header_line, header)) = lines.next() else {
        return Err(CycleError::Empty {
            source_name: source_name.to_string(),
        });
    };
    if header != HEADER {
        return Err(CycleError::Header {
            source_name: source_name.to_string(),
            line: header_line,
            found: header.to_string(),
        });
    }

    let mut times_s: Vec<f64> = Vec::new();
    let mut speeds_kmh: Vec<f64> = Vec::new();
    for (line, row) in lines {
        let (time_s, speed_kmh) = parse_row(row, line, source_name)?;
        match times_s.last() {
            None if time_s != 0.0 => {
                return Err(CycleError::TimeStart {
                    source_name: source_name.to_string(),
                    line,
                    time_s,
                })
            }
            Some(&previous_s) if time_s <= previous_s => {
                return Err(CycleError::TimeNotIncreasing {
                    source_name: source_name.to_string(),
                    line,
                    time_s,
                    previous_s,
                })
            }
            _ => {}
        }
        if speed_kmh < 0.0 {
            return Err(CycleError::NegativeSpeed {
                source_name: source_name.to_string(),
                line,
                speed_kmh,
            });
        }
        times_s.push(time_s);
        speeds_kmh.push(speed_kmh);
    }

    let on_grid = times_s.iter().enumerate().all(|(i, &t)| t == i as f64);
    let speeds = if on_grid {
        speeds_kmh
    } else {
        resample_1hz(&times_s, &speeds_kmh)
    };
    if speeds.len() < 2 {
        return Err(CycleError::TooFewSamples {
            source_name: source_name.to_string(),
            count: speeds.len(),
        });
    }
    Ok(speeds)
}

/// Split a data row into its time and speed, both finite numbers.
fn parse_row(row: &str, line: usize, source_name: &str) -> Result<(f64, f64), CycleError> {
    let parse_error = |field: &str, message: String| CycleError::Parse {
        source_name: source_name.to_string(),
        line,
        field: field.to_string(),
        message,
    };
    let fields: Vec<&str> = row.split(',').map(str::trim).collect();
    if fields.len() != 2 {
        return Err(parse_error(
            "row",
            format!(
                "expected 2 fields (time_s,speed_kmh), found {}",
                fields.len()
            ),
        ));
    }
    let number = |field: &str, text: &str| -> Result<f64, CycleError> {
        match text.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            // Rust parses "inf" and "NaN"; neither is a usable sample.
            Ok(_) => Err(parse_error(
                field,
                format!("'{text}' is not a finite number"),
            )),
            Err(_) => Err(parse_error(field, format!("'{text}' is not a number"))),
        }
    };
    Ok((
        number("time_s", fields[0])?,
        number("speed_kmh", fields[1])?,
    ))
}

/// Linear interpolation of `(times_s, values)` at t = 0, 1, …, floor(t_end) s.
///
/// `times_s` starts at 0 and strictly increases (checked by the caller).
fn resample_1hz(times_s: &[f64], values: &[f64]) -> Vec<f64> {
    let Some(&t_end) = times_s.last() else {
        return Vec::new();
    };
    let n = t_end.floor() as usize;
    let mut out = Vec::with_capacity(n + 1);
    // `j` is the start of the segment [t_j, t_{j+1}] that holds t; t only
    // grows, so it never moves back.
    let mut j = 0;
    for k in 0..=n {
        let t = k as f64;
        while j + 2 < times_s.len() && times_s[j + 1] < t {
            j += 1;
        }
        if j + 1 >= times_s.len() {
            // A single sample (t_end = 0): nothing to interpolate.
            out.push(values[j]);
            continue;
        }
        let (t0, t1) = (times_s[j], times_s[j + 1]);
        let frac = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        out.push(values[j] + (values[j + 1] - values[j]) * frac);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::Cycle;
    use super::*;
    use approx::assert_abs_diff_eq;

    fn parse(text: &str) -> Result<Vec<f64>, CycleError> {
        parse_1hz_kmh(text, "cycles/x.csv")
    }

    #[test]
    fn reads_crlf_bom_and_blank_lines() {
        let v = parse("\u{feff}time_s,speed_kmh\r\n0,0\r\n\r\n1, 36\r\n2,0\r\n").unwrap();
        assert_eq!(v, vec![0.0, 36.0, 0.0]);
        let c = Cycle::from_csv_str("time_s,speed_kmh\n0,0\n1,36\n2,0\n", "mine").unwrap();
        assert_eq!(c.name, "mine");
        assert_abs_diff_eq!(c.speed_mps[1], 10.0, epsilon = 1e-12);
        assert_abs_diff_eq!(c.distance_m(), 10.0, epsilon = 1e-12);
    }

    #[test]
    fn wrong_header() {
        let err = parse("time,speed\n0,0\n1,0\n").unwrap_err();
        assert!(
            matches!(err, CycleError::Header { line: 1, ref found, .. } if found == "time,speed")
        );
        assert_eq!(
            err.to_string(),
            "cycles/x.csv line 1: header must be exactly 'time_s,speed_kmh', found 'time,speed'"
        );
        // Right names, wrong order.
        assert!(matches!(
            parse("speed_kmh,time_s\n0,0\n1,0\n"),
            Err(CycleError::Header { .. })
        ));
    }

    #[test]
    fn non_numeric_field_names_line_and_field() {
        let text = "time_s,speed_kmh\n0,0\n1,1\n2,2\n3,3\n4,4\n5,abc\n";
        let err = parse(text).unwrap_err();
        assert!(
            matches!(err, CycleError::Parse { line: 7, ref field, .. } if field == "speed_kmh")
        );
        assert_eq!(
            err.to_string(),
            "cycles/x.csv line 7, field speed_kmh: 'abc' is not a number"
        );
        let err = parse("time_s,speed_kmh\n0,0\nx1,0\n").unwrap_err();
        assert_eq!(
            err.to_string(),
            "cycles/x.csv line 3, field time_s: 'x1' is not a number"
        );
        let err = parse("time_s,speed_kmh\n0,0\n1,inf\n").unwrap_err();
        assert_eq!(
            err.to_string(),
            "cycles/x.csv line 3, field speed_kmh: 'inf' is not a finite number"
        );
        let err = parse("time_s,speed_kmh\n0,0\n1,2,3\n").unwrap_err();
        assert!(matches!(err, CycleError::Parse { line: 3, ref field, .. } if field == "row"));
    }

    #[test]
    fn time_not_increasing() {
        let err = parse("time_s,speed_kmh\n0,0\n1,5\n1,6\n2,0\n").unwrap_err();
        assert!(matches!(err, CycleError::TimeNotIncreasing { line: 4, .. }));
        assert_eq!(
            err.to_string(),
            "cycles/x.csv: time not increasing at line 4 (1 s after 1 s)"
        );
        let err = parse("time_s,speed_kmh\n1,0\n2,0\n").unwrap_err();
        assert!(matches!(err, CycleError::TimeStart { line: 2, time_s, .. } if time_s == 1.0));
    }

    #[test]
    fn negative_speed() {
        let err = parse("time_s,speed_kmh\n0,0\n1,-3\n2,0\n").unwrap_err();
        assert!(
            matches!(err, CycleError::NegativeSpeed { line: 3, speed_kmh, .. } if speed_kmh == -3.0)
        );
        assert_eq!(
            err.to_string(),
            "cycles/x.csv: negative speed at line 3 (-3 km/h)"
        );
    }

    #[test]
    fn empty_and_single_row() {
        assert!(matches!(parse(""), Err(CycleError::Empty { .. })));
        assert!(matches!(parse("\n \r\n"), Err(CycleError::Empty { .. })));
        let err = parse("time_s,speed_kmh\n0,0\n").unwrap_err();
        assert!(matches!(err, CycleError::TooFewSamples { count: 1, .. }));
        assert_eq!(
            err.to_string(),
            "cycles/x.csv: a cycle needs at least 2 samples 1 s apart, found 1"
        );
        assert!(matches!(
            parse("time_s,speed_kmh\n"),
            Err(CycleError::TooFewSamples { count: 0, .. })
        ));
        // Two rows, but shorter than 1 s: one grid sample only.
        assert!(matches!(
            parse("time_s,speed_kmh\n0,0\n0.5,3\n"),
            Err(CycleError::TooFewSamples { count: 1, .. })
        ));
    }

    #[test]
    fn resamples_half_hertz() {
        // 0.5 Hz: every other second is interpolated.
        let v = parse("time_s,speed_kmh\n0,0\n2,36\n4,72\n6,0\n").unwrap();
        assert_eq!(v, vec![0.0, 18.0, 36.0, 54.0, 72.0, 36.0, 0.0]);
        let c = Cycle::from_csv_str("time_s,speed_kmh\n0,0\n2,36\n4,72\n6,0\n", "x").unwrap();
        assert_eq!(c.duration_s(), 6.0);
        // Piecewise linear: the resampled trapezoid equals the original's,
        // (0+10)/2·2 + (10+20)/2·2 + (20+0)/2·2 = 60 m.
        assert_abs_diff_eq!(c.distance_m(), 60.0, epsilon = 1e-9);
    }

    #[test]
    fn resamples_uneven_steps_up_to_last_whole_second() {
        let v = parse("time_s,speed_kmh\n0,0\n1.5,30\n3.5,10\n").unwrap();
        // t = 1: 20; t = 2: 30 − 20·0.25 = 25; t = 3: 30 − 20·0.75 = 15;
        // the 0.5 s after t = 3 is dropped.
        assert_eq!(v.len(), 4);
        for (got, want) in v.iter().zip([0.0, 20.0, 25.0, 15.0]) {
            assert_abs_diff_eq!(*got, want, epsilon = 1e-12);
        }
    }

    #[test]
    fn missing_file_is_io_error_with_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("nope.csv");
        let err = Cycle::from_csv_path(&path).unwrap_err();
        match &err {
            CycleError::Io { path: p, source } => {
                assert_eq!(p, &path);
                assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
            }
            other => panic!("expected Io, got {other:?}"),
        }
        assert!(err.to_string().contains(&path.display().to_string()));
    }

    #[test]
    fn reads_a_file_named_after_its_stem() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("my_trace.csv");
        std::fs::write(&path, "time_s,speed_kmh\n0,0\n1,18\n2,0\n").unwrap();
        let c = Cycle::from_csv_path(&path).unwrap();
        assert_eq!(c.name, "my_trace");
        assert_abs_diff_eq!(c.distance_m(), 5.0, epsilon = 1e-12);
        // Parse errors name the path.
        std::fs::write(&path, "time_s,speed_kmh\n0,0\n1,x\n").unwrap();
        let msg = Cycle::from_csv_path(&path).unwrap_err().to_string();
        assert!(
            msg.starts_with(&format!("{} line 3", path.display())),
            "{msg}"
        );
    }
}
