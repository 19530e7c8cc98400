//! Calibration of one vehicle to its own measured bench results (MODEL.md
//! §16.3): `aux_kw` first, then `traction_scale`, by nested monotone root
//! finding to 1e-6 relative, with the conditioning angle and the bounds
//! reported. A user's fit of one vehicle; it never changes a default.

use super::bench::Bench;
use super::config::{vehicle_from_table, ConfigError, TripConfig};
use super::record::NoRecord;
use super::run_trip;
use crate::model::calibration::{CalibrationParams, AUX_KW_BOUNDS, TRACTION_SCALE_BOUNDS};
use crate::model::vehicle::VehicleSpec;
use crate::model::ParamError;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// Relative tolerance of the fit on each measured value.
pub const REL_TOL: f64 = 1e-6;
/// Below this conditioning angle (degrees) the two scales are hard to tell
/// apart and `calibrate` warns.
pub const MIN_ANGLE_DEG: f64 = 10.0;

/// The warm bench whose procedure drives `cycle` (MODEL.md §14.4:
/// [`Bench::procedure_cycles`]; `udds`, `hwfet`, `us06`: `epa`; `sc03`:
/// `epa_sc03`).
pub fn bench_of(cycle: &str) -> Result<Bench, ParamError> {
    [Bench::Epa, Bench::EpaSc03]
        .into_iter()
        .find(|b| b.procedure_cycles().contains(&cycle))
        .ok_or_else(|| {
            ParamError::new(
                "--measured",
                cycle,
                "cycles udds, hwfet, us06, sc03 (the warm benches of MODEL.md §14.4)",
            )
        })
}

/// The plausible range of a measured bench result, Wh/km AC: below the
/// lightest car on the city cycle (about 80 Wh/km in the EPA list) by a
/// factor of 8, above a loaded heavy truck (about 1500) by a factor of 3.
/// Outside it the value is almost surely in another unit.
pub const MEASURED_WH_PER_KM: (f64, f64) = (10.0, 5000.0);

/// Parses `--measured udds=W,hwfet=W` (Wh/km AC): every cycle known, every
/// value positive and within [`MEASURED_WH_PER_KM`], no cycle twice, one
/// or two results.
pub fn parse_measured(text: &str) -> Result<Vec<(String, f64)>, ParamError> {
    let mut out: Vec<(String, f64)> = Vec::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (cycle, value) = part.split_once('=').ok_or_else(|| {
            ParamError::new(
                "--measured",
                part,
                "CYCLE=WH_PER_KM, e.g. udds=150.2,hwfet=160.4",
            )
        })?;
        let cycle = cycle.trim().to_string();
        bench_of(&cycle)?;
        let w: f64 = value.trim().parse().map_err(|_| {
            ParamError::new(
                format!("--measured {cycle}"),
                value,
                "a number of Wh/km > 0",
            )
        })?;
        if !(w.is_finite() && w > 0.0) {
            return Err(ParamError::new(
                format!("--measured {cycle}"),
                w,
                "> 0 Wh/km",
            ));
        }
        if !(MEASURED_WH_PER_KM.0..=MEASURED_WH_PER_KM.1).contains(&w) {
            return Err(ParamError::new(
                format!("--measured {cycle}"),
                w,
                format!(
                    "{} … {} Wh/km at the wall (a value in kWh/km or kWh/100 km? 0.15 kWh/km and 15 kWh/100 km are 150 Wh/km)",
                    MEASURED_WH_PER_KM.0, MEASURED_WH_PER_KM.1
                ),
            ));
        }
        if out.iter().any(|(c, _)| *c == cycle) {
            return Err(ParamError::new("--measured", cycle, "each cycle once"));
        }
        out.push((cycle, w));
    }
    if out.is_empty() || out.len() > 2 {
        return Err(ParamError::new(
            "--measured",
            text,
            "one or two results (no more scales than results: aux_kw, then traction_scale)",
        ));
    }
    Ok(out)
}

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The calibration table (scales and record).
    pub calibration: CalibrationParams,
    /// Warnings for the user (a fit at a bound, a poor conditioning).
    pub warnings: Vec<String>,
}

/// The vehicle `spec` with calibration `(aux_kw, traction_scale)` on the
/// bench of `cycle`: its wall-side Wh/km.
fn bench_wh_per_km(
    spec: &VehicleSpec,
    dir: &Path,
    cycle: &str,
    aux_kw: f64,
    scale: f64,
) -> Result<f64, ConfigError> {
    let mut s = spec.clone();
    s.calibration = Some(CalibrationParams::scales(aux_kw, scale));
    let table = toml::Table::try_from(&s).map_err(|e| ConfigError::VehicleToml {
        source_name: spec.name.clone(),
        message: e.to_string(),
    })?;
    let cfg = TripConfig {
        cycle: Some(cycle.to_string()),
        bench: bench_of(cycle)?,
        ..TripConfig::default()
    };
    let v = vehicle_from_table(table, &spec.name, dir, cfg.technology_year)?;
    let v = cfg.bench_vehicle(v)?;
    let t = cfg.resolve(dir, Some(Arc::new(v)))?;
    Ok(run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord).ac_wh_per_km)
}

/// The x in `[lo, hi]` where the monotone `f` (either direction) meets
/// `target` to `REL_TOL` relative, by regula falsi with the Illinois
/// correction (bisection where it stalls); `(x, hit_bound)` — the nearer
/// bound where the target is out of reach.
fn solve<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (lo, hi): (f64, f64),
    target: f64,
) -> Result<(f64, bool), E> {
    let (mut a, mut b) = (lo, hi);
    let (mut fa, mut fb) = (f(a)? - target, f(b)? - target);
    if fa.signum() == fb.signum() {
        // Out of reach: the bound whose value is nearer.
        return Ok(if fa.abs() <= fb.abs() {
            (a, true)
        } else {
            (b, true)
        });
    }
    let tol = REL_TOL * target.abs();
    let mut side = 0;
    for i in 0..200 {
        let mut x = (a * fb - b * fa) / (fb - fa);
        if !(x > a.min(b) && x < a.max(b)) || i % 8 == 7 {
            x = 0.5 * (a + b);
        }
        let fx = f(x)? - target;
        if fx.abs() <= tol {
            return Ok((x, false));
        }
        if fx.signum() == fb.signum() {
            (b, fb) = (x, fx);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            (a, fa) = (x, fx);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    Ok((0.5 * (a + b), false))
}

/// Fits `spec` (a complete vehicle; `dir` resolves its files) to
/// `measured` (Wh/km AC by cycle): `aux_kw` on the first result, then
/// `traction_scale` on the second (MODEL.md §16.3).
pub fn calibrate(
    spec: &VehicleSpec,
    dir: &Path,
    measured: &[(String, f64)],
) -> Result<Fit, ConfigError> {
    let (c1, m1) = (&measured[0].0, measured[0].1);
    let aux_for = |scale: f64| {
        solve(
            |aux| bench_wh_per_km(spec, dir, c1, aux, scale),
            AUX_KW_BOUNDS,
            m1,
        )
    };
    let (aux, scale, aux_bound, scale_bound) = match measured.get(1) {
        None => {
            let (aux, b) = aux_for(1.0)?;
            (aux, 1.0, b, false)
        }
        Some((c2, m2)) => {
            let mut inner_bound = false;
            let (scale, sb) = solve(
                |scale| {
                    let (aux, b) = aux_for(scale)?;
                    inner_bound = b;
                    bench_wh_per_km(spec, dir, c2, aux, scale)
                },
                TRACTION_SCALE_BOUNDS,
                *m2,
            )?;
            let (aux, ab) = aux_for(scale)?;
            (aux, scale, ab || inner_bound, sb)
        }
    };
    let mut cal = CalibrationParams::scales(aux, scale);
    let mut warnings = Vec::new();
    if aux_bound {
        cal.at_bound.push("aux_kw".into());
    }
    if scale_bound {
        cal.at_bound.push("traction_scale".into());
    }
    for name in &cal.at_bound {
        warnings.push(format!(
            "{name} ended at its bound: the measured values are out of reach of a plausible fit (MODEL.md §16.3)"
        ));
    }
    let mut predicted = BTreeMap::new();
    let mut residuals = BTreeMap::new();
    let mut cols = Vec::new();
    for (cycle, m) in measured {
        let e = bench_wh_per_km(spec, dir, cycle, aux, scale)?;
        predicted.insert(cycle.clone(), e);
        residuals.insert(cycle.clone(), (e - m) / m);
        cal.measured_wh_per_km.insert(cycle.clone(), *m);
        // The two columns, relative to the measurement: ∂E/∂aux and ∂E/∂s.
        // (Steps taken inward from a bound, so that the vehicle stays valid.)
        let h_aux = if aux + 0.01 <= AUX_KW_BOUNDS.1 {
            0.01
        } else {
            -0.01
        };
        let h_s = if scale + 0.001 <= TRACTION_SCALE_BOUNDS.1 {
            0.001
        } else {
            -0.001
        };
        let d_aux = (bench_wh_per_km(spec, dir, cycle, aux + h_aux, scale)? - e) / h_aux / m;
        let d_s = (bench_wh_per_km(spec, dir, cycle, aux, scale + h_s)? - e) / h_s / m;
        cols.push((d_aux, d_s));
    }
    if cols.len() == 2 {
        let dot = cols[0].0 * cols[0].1 + cols[1].0 * cols[1].1;
        let na = cols[0].0.hypot(cols[1].0);
        let ns = cols[0].1.hypot(cols[1].1);
        let angle = (dot.abs() / (na * ns)).clamp(0.0, 1.0).acos().to_degrees();
        cal.conditioning_angle_deg = Some(angle);
        if angle < MIN_ANGLE_DEG {
            warnings.push(format!(
                "the two scales are poorly conditioned on these cycles: {angle:.1}° between their columns (< {MIN_ANGLE_DEG}°)"
            ));
        }
    }
    cal.predicted_wh_per_km = predicted;
    cal.residuals = residuals;
    cal.component_set = Some(spec.component_set.unwrap_or_default().name().to_string());
    cal.fitted_by = Some(format!("evsweep {}", env!("EVSWEEP_VERSION")));
    Ok(Fit {
        calibration: cal,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::datasheet::DataSheetFile;

    #[test]
    fn each_measured_cycle_names_its_bench() {
        for (cycle, bench) in [
            ("udds", Bench::Epa),
            ("hwfet", Bench::Epa),
            ("us06", Bench::Epa),
            ("sc03", Bench::EpaSc03),
        ] {
            assert_eq!(bench_of(cycle).unwrap(), bench, "{cycle}");
        }
        for bad in ["wltc", "nedc", "3*udds"] {
            assert_eq!(bench_of(bad).unwrap_err().field, "--measured", "{bad}");
        }
    }

    /// The Ioniq 5 of the catalogue, derived from its data sheet.
    fn ioniq() -> (VehicleSpec, std::path::PathBuf) {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("vehicles/catalog");
        let text = std::fs::read_to_string(dir.join("hyundai_ioniq5_rwd_lr_2022.toml")).unwrap();
        let table: toml::Table = text.parse().unwrap();
        (
            DataSheetFile::from_table(table)
                .unwrap()
                .derive()
                .unwrap()
                .spec,
            dir,
        )
    }

    #[test]
    fn recovers_known_scales() {
        // MODEL.md §16.5: a vehicle built with aux 0.3 kW and scale 1.05
        // reproduces its own bench results; calibrating on them recovers
        // both scales to 1e-6.
        let (spec, dir) = ioniq();
        let udds = bench_wh_per_km(&spec, &dir, "udds", 0.3, 1.05).unwrap();
        let hwfet = bench_wh_per_km(&spec, &dir, "hwfet", 0.3, 1.05).unwrap();
        let m = vec![("udds".to_string(), udds), ("hwfet".to_string(), hwfet)];
        let fit = calibrate(&spec, &dir, &m).unwrap();
        let c = &fit.calibration;
        assert!((c.aux_kw - 0.3).abs() < 1e-6 * 0.3 * 50.0, "{}", c.aux_kw);
        assert!(
            (c.traction_scale - 1.05).abs() < 1e-6 * 50.0,
            "{}",
            c.traction_scale
        );
        for r in c.residuals.values() {
            assert!(r.abs() <= REL_TOL, "{r}");
        }
        assert!(c.at_bound.is_empty());
        assert!(c.conditioning_angle_deg.unwrap() > 0.0);
        // One result: aux alone, the scale stays 1.
        let fit1 = calibrate(&spec, &dir, &m[..1]).unwrap();
        assert_eq!(fit1.calibration.traction_scale, 1.0);
        assert!(fit1.calibration.residuals["udds"].abs() <= REL_TOL);
    }

    #[test]
    fn out_of_reach_returns_the_bound() {
        // A measured value below the lowest reachable (aux −0.2 kW): the
        // bound, reported.
        let (spec, dir) = ioniq();
        let low = bench_wh_per_km(&spec, &dir, "udds", -0.2, 1.0).unwrap();
        let fit = calibrate(&spec, &dir, &[("udds".into(), 0.5 * low)]).unwrap();
        assert_eq!(fit.calibration.aux_kw, AUX_KW_BOUNDS.0);
        assert_eq!(fit.calibration.at_bound, vec!["aux_kw".to_string()]);
        assert!(!fit.warnings.is_empty());
        // Above the highest reachable (aux +1.5 kW) with both scales: both at
        // their upper bounds, the record still a valid vehicle.
        let high = bench_wh_per_km(&spec, &dir, "udds", 1.5, 1.25).unwrap();
        let hw = bench_wh_per_km(&spec, &dir, "hwfet", 1.5, 1.25).unwrap();
        let m = [
            ("udds".to_string(), 2.0 * high),
            ("hwfet".to_string(), 2.0 * hw),
        ];
        let fit = calibrate(&spec, &dir, &m).unwrap();
        assert_eq!(fit.calibration.aux_kw, AUX_KW_BOUNDS.1);
        assert!(fit.calibration.at_bound.contains(&"aux_kw".to_string()));
        fit.calibration.validate().unwrap();
    }

    #[test]
    fn bad_measurements_name_the_field() {
        assert!(parse_measured("udds=150,hwfet=160").is_ok());
        assert_eq!(parse_measured("nedc=150").unwrap_err().field, "--measured");
        assert_eq!(
            parse_measured("udds=-1").unwrap_err().field,
            "--measured udds"
        );
        assert_eq!(
            parse_measured("udds=0").unwrap_err().field,
            "--measured udds"
        );
        // Another unit (kWh/km, kWh/100 km × 100): outside 10 … 5000 Wh/km.
        assert!(parse_measured("udds=0.11").is_err());
        assert!(parse_measured("udds=9.9").is_err() && parse_measured("udds=10").is_ok());
        assert!(parse_measured("hwfet=5000").is_ok() && parse_measured("hwfet=5001").is_err());
        // More scales than results is impossible; more results than scales too.
        assert!(parse_measured("udds=150,hwfet=160,us06=200").is_err());
        assert!(parse_measured("udds=150,udds=160").is_err());
        assert!(parse_measured("").is_err());
    }
}
