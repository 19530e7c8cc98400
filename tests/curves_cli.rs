//! `evsweep curves` through the binary: the exported curves carry the
//! model's numbers (MODEL.md §5, §7), and bad input exits 2.

use crate::common::{evsweep, root};
use std::collections::HashMap;
use std::path::Path;

/// A CSV file as (header, rows of fields).
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).expect("curve file exists");
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

fn num(s: &str) -> f64 {
    s.parse().expect("a number")
}

fn export(vehicle: &str, out: &Path) {
    let o = evsweep(
        &root(),
        &["curves", vehicle, "--out", out.to_str().unwrap()],
    );
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn motor_curves_reproduce_the_data_sheet() {
    let dir = tempfile::tempdir().unwrap();
    // (vehicle, max-efficiency point rpm and Nm, peak torque Nm, peak power kW)
    for (vehicle, n_star, t_star, t_peak, p_peak) in [
        ("small_car", 5300.0, 144.1, 258.0_f64, 108.0),
        ("small_truck", 5000.0, 305.6, 516.0, 160.0),
    ] {
        let out = dir.path().join(vehicle);
        export(vehicle, &out);

        let (h, rows) = csv(&out.join("motor_points.csv"));
        assert_eq!(h, ["point", "speed_rpm", "torque_nm", "efficiency"]);
        let points: HashMap<&str, [f64; 3]> = rows
            .iter()
            .map(|r| (r[0].as_str(), [num(&r[1]), num(&r[2]), num(&r[3])]))
            .collect();
        let [n, t, eta] = points["max_efficiency"];
        assert_eq!((n, t), (n_star, t_star), "{vehicle}");
        assert!((eta - 0.935).abs() < 1e-12, "{vehicle}: {eta}");
        let [n, t, eta] = points["base_efficiency"];
        assert!((n - 0.1 * n_star).abs() < 1e-9 && (t - 0.1 * t_star).abs() < 1e-9);
        assert!((eta - 0.58).abs() < 1e-12, "{vehicle}: {eta}");

        // The grid stays inside the envelope, and the fitted field has its
        // global maximum at the data sheet's point: nothing on the grid beats it.
        let (h, rows) = csv(&out.join("motor_efficiency.csv"));
        assert_eq!(h, ["speed_rpm", "torque_nm", "efficiency"]);
        let omega = |rpm: f64| rpm * std::f64::consts::PI / 30.0;
        let mut best = 0.0_f64;
        let mut generating = 0;
        for r in &rows {
            let (n, t, eta) = (num(&r[0]), num(&r[1]), num(&r[2]));
            let limit = t_peak.min(p_peak * 1e3 / omega(n));
            assert!(t.abs() <= limit * (1.0 + 1e-9), "{vehicle}: {n} rpm {t} Nm");
            assert!((0.0..=0.935 + 1e-12).contains(&eta), "{vehicle}: {eta}");
            best = best.max(eta);
            generating += usize::from(t < 0.0);
        }
        assert!(best > 0.93, "{vehicle}: best grid efficiency {best}");
        assert!(generating > rows.len() / 3, "{vehicle}: generator quadrant");

        // Envelope: full torque from standstill, field weakening ∝ 1/ω up to
        // 9000 rpm, and the power limit binding from P_peak/T_peak.
        let (h, rows) = csv(&out.join("motor_envelope.csv"));
        assert_eq!(h, ["speed_rpm", "max_torque_nm", "max_power_kw"]);
        let env: Vec<[f64; 3]> = rows
            .iter()
            .map(|r| [num(&r[0]), num(&r[1]), num(&r[2])])
            .collect();
        assert_eq!(env[0], [0.0, t_peak, 0.0]);
        let last = env[env.len() - 1];
        assert_eq!(last[0], 9000.0);
        assert!((last[1] - p_peak * 1e3 / omega(9000.0)).abs() < 1e-9);
        assert!((last[2] - p_peak).abs() < 1e-9);
        let corner = p_peak * 1e3 / t_peak / omega(1.0);
        assert!(
            env.iter()
                .any(|q| (q[0] - corner).abs() < 1e-9 && (q[1] - t_peak).abs() < 1e-9),
            "{vehicle}: corner at {corner} rpm"
        );
    }
    // MODEL.md §5: the truck's power limit binds from 2961 rpm.
    let meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("small_truck/curves.json")).unwrap(),
    )
    .unwrap();
    let from = meta["motor_power_limit_from_rpm"].as_f64().unwrap();
    assert!((from - 2961.0).abs() < 0.5, "{from}");
    assert_eq!(meta["soc_min"].as_f64(), Some(0.05));
}

#[test]
fn battery_voltage_hits_the_model_sanity_values() {
    let dir = tempfile::tempdir().unwrap();
    export("small_car", dir.path());
    let (h, rows) = csv(&dir.path().join("battery_voltage.csv"));
    assert_eq!(h, ["temperature_c", "discharged_frac", "voltage_norm"]);
    // 5 default temperatures × 201 discharged fractions.
    assert_eq!(rows.len(), 5 * 201);
    let v: HashMap<(i64, i64), f64> = rows
        .iter()
        .map(|r| {
            let key = (num(&r[0]) as i64, (num(&r[1]) * 1000.0).round() as i64);
            (key, num(&r[2]))
        })
        .collect();
    let temps: Vec<i64> = {
        let mut t: Vec<i64> = v.keys().map(|k| k.0).collect();
        t.sort();
        t.dedup();
        t
    };
    assert_eq!(temps, [-20, -10, 0, 10, 20]);
    // MODEL.md §7 sanity values.
    for ((t, c), want, tol) in [
        ((20, 500), 0.960, 1e-3),
        ((0, 500), 0.915, 1e-3),
        ((-20, 950), 0.06, 1e-3),
    ] {
        let got = v[&(t, c)];
        assert!((got - want).abs() < tol, "v({c}/1000; {t} °C) = {got}");
    }
    // Colder is lower everywhere inside the window (f1 falls with T below T0).
    for c in (50..=950).step_by(5) {
        for pair in temps.windows(2) {
            assert!(v[&(pair[0], c)] < v[&(pair[1], c)], "c = {c}/1000");
        }
    }
}

#[test]
fn curves_bad_input_exits_2_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let car = |extra: &[&'static str]| {
        let mut a = vec!["curves", "small_car", "--out", out];
        a.extend_from_slice(extra);
        a
    };
    for (args, names) in [
        (
            vec!["curves", "big_bus", "--out", out],
            "unknown vehicle 'big_bus'",
        ),
        (car(&["--speed-points", "0"]), "--speed-points"),
        (car(&["--temperatures-c", "-20,nan"]), "--temperatures-c"),
        (car(&["--temperatures-c", "-20,warm"]), "--temperatures-c"),
        (vec!["curves", "missing.toml", "--out", out], "missing.toml"),
    ] {
        let o = evsweep(&root(), &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(names), "{args:?}: {err}");
    }
    // Nothing was written on bad input.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// Regression: `0,258,0` in the envelope's first rows made readers that infer
/// types from the first rows (Polars) take `speed_rpm` for an integer column
/// and fail on the corner speed `3997.37…` further down.
#[test]
fn curve_numbers_are_written_as_floats() {
    let dir = tempfile::tempdir().unwrap();
    export("small_car", dir.path());
    for file in [
        "motor_efficiency.csv",
        "motor_envelope.csv",
        "motor_points.csv",
        "battery_voltage.csv",
    ] {
        let (_, rows) = csv(&dir.path().join(file));
        for field in rows.iter().flatten().filter(|f| f.parse::<f64>().is_ok()) {
            assert!(field.contains(['.', 'e']), "{file}: {field}");
        }
    }
}
