//! `evsweep curves`: the model curves that a sweep does not record, exported
//! from the Rust model itself so that no notebook re-implements the physics.
//!
//! For one vehicle (a preset or a vehicle TOML file) it writes, under `--out`:
//!
//! - `motor_efficiency.csv` `speed_rpm,torque_nm,efficiency`: the motor's
//!   efficiency field (docs/MODEL.md §5) on a regular grid inside the torque
//!   envelope, motoring (torque > 0) and generating (torque < 0); efficiency
//!   0 where it is undefined (generating where the losses exceed |T·ω|);
//! - `motor_envelope.csv` `speed_rpm,max_torque_nm,max_power_kw`: the torque
//!   limit `T_max(ω) = min(T_peak, P_peak/ω)`, with the speed where the power
//!   limit starts to bind as an exact row;
//! - `motor_points.csv` `point,speed_rpm,torque_nm,efficiency`: the field at
//!   the data sheet's maximum-efficiency point and at the base point (10 % of
//!   its speed and torque);
//! - `battery_voltage.csv` `temperature_c,discharged_frac,voltage_norm`: the
//!   normalised cell voltage `v(c;T)` (docs/MODEL.md §7) against the discharged
//!   fraction `c = 1 − SoC` at each requested temperature;
//! - `curves.json`: what the curves were computed from (vehicle, motor data
//!   sheet, SoC window, voltage parameters) and the file names;
//! - where the vehicle has a CNG drive (its CNG `[drive]`, or its preset class's,
//!   docs/MODEL.md §13.4): `engine_efficiency.csv` and `engine_full_load.csv`
//!   (see `engine_curves`).
//!
//! The tables are computed by pure functions ([`efficiency_grid`],
//! [`envelope`], [`voltage_curves`]); only [`run`] does IO.

use super::CliError;
use crate::model::battery::VoltageParams;
use crate::model::motor::Motor;
use crate::model::vehicle::Vehicle;
use crate::output::write_files;
use crate::sim::config::{vehicle_from_table, vehicle_toml};
use clap::Args;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// rpm → rad/s.
const RPM_TO_RADPS: f64 = std::f64::consts::PI / 30.0;

/// The base-efficiency point of the data sheet lies at this fraction of the
/// maximum-efficiency point's speed and torque (docs/MODEL.md §5).
const BASE_POINT_FRACTION: f64 = 0.1;

/// Relative slack when deciding whether a grid torque lies on the envelope:
/// `j·T_peak/M` may differ from `T_peak` by rounding.
const ENVELOPE_SLACK: f64 = 1e-12;

/// The technology year at which the vehicle is built. It sets only the base
/// mass, which none of the exported curves depends on.
const TECHNOLOGY_YEAR: f64 = 2020.0;

/// Arguments of `evsweep curves`.
#[derive(Debug, Args)]
pub struct CurvesArgs {
    /// Vehicle preset (small_car, big_car, small_truck, big_truck) or a path to a vehicle .toml file.
    vehicle: String,
    /// Folder the CSV files and curves.json are written to (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Speeds of the efficiency grid: N steps from 0 to the maximum speed (0 itself left out).
    #[arg(long, value_name = "N", default_value_t = 90)]
    speed_points: u32,
    /// Torques of the efficiency grid: M steps from 0 to the peak torque, in each direction.
    #[arg(long, value_name = "M", default_value_t = 60)]
    torque_points: u32,
    /// Discharged fractions of the voltage curves: K steps from 0 to 1.
    #[arg(long, value_name = "K", default_value_t = 200)]
    discharged_points: u32,
    /// Battery temperatures of the voltage curves, °C, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_values_t = [-20.0, -10.0, 0.0, 10.0, 20.0]
    )]
    temperatures_c: Vec<f64>,
}

/// One point of the efficiency field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EfficiencyPoint {
    /// Shaft speed, rpm.
    pub speed_rpm: f64,
    /// Shaft torque, Nm (> 0 motoring, < 0 generating).
    pub torque_nm: f64,
    /// Efficiency, fraction (0 where undefined, see [`Motor::efficiency`]).
    pub efficiency: f64,
}

/// One point of the torque envelope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvelopePoint {
    /// Shaft speed, rpm.
    pub speed_rpm: f64,
    /// Torque limit, Nm (the same in generator mode).
    pub max_torque_nm: f64,
    /// Mechanical power at the limit, kW.
    pub max_power_kw: f64,
}

/// One point of a voltage curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VoltagePoint {
    /// Battery temperature, °C.
    pub temperature_c: f64,
    /// Discharged fraction `c = 1 − SoC`.
    pub discharged_frac: f64,
    /// Normalised voltage (voltage / rated voltage).
    pub voltage_norm: f64,
}

/// The efficiency field on the grid speeds `i·n_max/n` (i = 1…n) × torques
/// `j·T_peak/m` (j = −m…m), keeping the points with `|T| <= T_max(ω)`.
/// Speed 0 is left out: there the efficiency is undefined.
pub fn efficiency_grid(motor: &Motor, n: u32, m: u32) -> Vec<EfficiencyPoint> {
    let p = motor.params();
    let m = i64::from(m);
    let mut points = Vec::new();
    for i in 1..=n {
        let speed_rpm = f64::from(i) * p.max_speed_rpm / f64::from(n);
        let omega = speed_rpm * RPM_TO_RADPS;
        let limit = motor.max_torque_nm(omega) * (1.0 + ENVELOPE_SLACK);
        for j in -m..=m {
            // j/m is exact enough for a grid: |j| <= m < 2^32.
            let torque_nm = j as f64 * p.peak_torque_nm / m as f64;
            if torque_nm.abs() <= limit {
                points.push(EfficiencyPoint {
                    speed_rpm,
                    torque_nm,
                    efficiency: motor.efficiency(torque_nm, omega),
                });
            }
        }
    }
    points
}

/// The torque envelope at speeds `i·n_max/n` (i = 0…n), plus the speed
/// `P_peak/T_peak` where the power limit starts to bind, when that lies
/// below the maximum speed. Sorted by speed.
pub fn envelope(motor: &Motor, n: u32) -> Vec<EnvelopePoint> {
    let p = motor.params();
    let mut speeds: Vec<f64> = (0..=n)
        .map(|i| f64::from(i) * p.max_speed_rpm / f64::from(n))
        .collect();
    let corner_rpm = p.peak_power_kw * 1e3 / p.peak_torque_nm / RPM_TO_RADPS;
    if corner_rpm < p.max_speed_rpm && !speeds.contains(&corner_rpm) {
        speeds.push(corner_rpm);
        speeds.sort_by(f64::total_cmp);
    }
    speeds
        .into_iter()
        .map(|speed_rpm| {
            let omega = speed_rpm * RPM_TO_RADPS;
            let max_torque_nm = motor.max_torque_nm(omega);
            EnvelopePoint {
                speed_rpm,
                max_torque_nm,
                max_power_kw: max_torque_nm * omega / 1e3,
            }
        })
        .collect()
}

/// The efficiency at the data sheet's maximum-efficiency point and at the
/// base point, named `max_efficiency` and `base_efficiency`.
pub fn reference_points(motor: &Motor) -> [(&'static str, EfficiencyPoint); 2] {
    let p = motor.params();
    let at = |speed_rpm: f64, torque_nm: f64| EfficiencyPoint {
        speed_rpm,
        torque_nm,
        efficiency: motor.efficiency(torque_nm, speed_rpm * RPM_TO_RADPS),
    };
    let s = BASE_POINT_FRACTION;
    [
        (
            "max_efficiency",
            at(p.max_efficiency_speed_rpm, p.max_efficiency_torque_nm),
        ),
        (
            "base_efficiency",
            at(
                s * p.max_efficiency_speed_rpm,
                s * p.max_efficiency_torque_nm,
            ),
        ),
    ]
}

/// The normalised voltage at discharged fractions `k/n` (k = 0…n) for each
/// temperature, temperature by temperature.
pub fn voltage_curves(v: &VoltageParams, temperatures_c: &[f64], n: u32) -> Vec<VoltagePoint> {
    let mut points = Vec::with_capacity(temperatures_c.len() * (n as usize + 1));
    for &temperature_c in temperatures_c {
        for k in 0..=n {
            let discharged_frac = f64::from(k) / f64::from(n);
            points.push(VoltagePoint {
                temperature_c,
                discharged_frac,
                voltage_norm: v.voltage(discharged_frac, temperature_c),
            });
        }
    }
    points
}

/// What `curves.json` records.
#[derive(Debug, Serialize)]
struct Meta<'a> {
    vehicle: &'a str,
    motor: &'a crate::model::motor::MotorParams,
    motor_power_limit_from_rpm: Option<f64>,
    soc_min: f64,
    soc_max: f64,
    voltage: &'a VoltageParams,
    files: [&'static str; 4],
}

const FILES: [&str; 4] = [
    "motor_efficiency.csv",
    "motor_envelope.csv",
    "motor_points.csv",
    "battery_voltage.csv",
];

impl CurvesArgs {
    /// Checks the grid sizes and temperatures (bad input: exit code 2).
    fn validate(&self) -> Result<(), CliError> {
        for (flag, value) in [
            ("--speed-points", self.speed_points),
            ("--torque-points", self.torque_points),
            ("--discharged-points", self.discharged_points),
        ] {
            if !(1..=100_000).contains(&value) {
                return Err(CliError::input(format!(
                    "{flag} {value}: allowed 1 <= N <= 100000"
                )));
            }
        }
        if self.temperatures_c.is_empty() {
            return Err(CliError::input("--temperatures-c: give at least one"));
        }
        if let Some(t) = self
            .temperatures_c
            .iter()
            .find(|t| !(t.is_finite() && (-100.0..=150.0).contains(*t)))
        {
            return Err(CliError::input(format!(
                "--temperatures-c {t}: allowed -100 <= T <= 150 °C"
            )));
        }
        Ok(())
    }
}

fn build_vehicle(name: &str) -> Result<Vehicle, CliError> {
    let (table, dir) = vehicle_toml(name, Path::new(".")).map_err(CliError::input)?;
    vehicle_from_table(table, name, &dir, TECHNOLOGY_YEAR).map_err(CliError::input)
}

/// Runs `evsweep curves`.
pub fn run(args: CurvesArgs) -> Result<(), CliError> {
    args.validate()?;
    let vehicle = build_vehicle(&args.vehicle)?;
    let (Some(electric), Some(battery)) = (vehicle.drive.electric(), vehicle.battery()) else {
        return Err(CliError::input(format!(
            "{}: drive = {} has no electric motor and battery to draw",
            args.vehicle,
            vehicle.drive.kind().name()
        )));
    };
    let motor = &electric.motor;
    let voltage = &battery.voltage;

    // `{:?}` writes every f64 with a decimal point or exponent (`100.0`, not
    // `100`), so that CSV readers infer float columns from the first rows.
    let mut grid = String::from("speed_rpm,torque_nm,efficiency\n");
    for q in efficiency_grid(motor, args.speed_points, args.torque_points) {
        let _ = writeln!(
            grid,
            "{:?},{:?},{:?}",
            q.speed_rpm, q.torque_nm, q.efficiency
        );
    }
    // The envelope is drawn as a line: four times finer than the grid.
    let mut env = String::from("speed_rpm,max_torque_nm,max_power_kw\n");
    for q in envelope(motor, args.speed_points.saturating_mul(4)) {
        let _ = writeln!(
            env,
            "{:?},{:?},{:?}",
            q.speed_rpm, q.max_torque_nm, q.max_power_kw
        );
    }
    let mut points = String::from("point,speed_rpm,torque_nm,efficiency\n");
    for (name, q) in reference_points(motor) {
        let _ = writeln!(
            points,
            "{name},{:?},{:?},{:?}",
            q.speed_rpm, q.torque_nm, q.efficiency
        );
    }
    let mut volt = String::from("temperature_c,discharged_frac,voltage_norm\n");
    for q in voltage_curves(voltage, &args.temperatures_c, args.discharged_points) {
        let _ = writeln!(
            volt,
            "{:?},{:?},{:?}",
            q.temperature_c, q.discharged_frac, q.voltage_norm
        );
    }

    let p = motor.params();
    let corner_rpm = p.peak_power_kw * 1e3 / p.peak_torque_nm / RPM_TO_RADPS;
    let meta = Meta {
        vehicle: &vehicle.chassis.name,
        motor: p,
        motor_power_limit_from_rpm: (corner_rpm < p.max_speed_rpm).then_some(corner_rpm),
        soc_min: battery.soc_min,
        soc_max: battery.soc_max,
        voltage,
        files: FILES,
    };
    let json = serde_json::to_string_pretty(&meta).map_err(CliError::runtime)? + "\n";

    // The CNG engine's efficiency field and full-load curve (docs/MODEL.md
    // §13.4): the vehicle file's CNG `[drive]`, else its preset class's CNG drive.
    let cng = match &vehicle.spec.drive {
        crate::model::vehicle::DriveSpec::Cng(c) => Some(c.clone()),
        _ => crate::model::drive::cng::CngSpec::preset(&args.vehicle),
    };
    let engine_tables = match &cng {
        Some(c) => {
            let e = crate::model::engine::Engine::new(&c.engine)
                .map_err(|e| CliError::input(format!("drive.{e}")))?;
            Some(super::engine_curves::tables(
                &e,
                args.speed_points,
                args.torque_points,
            ))
        }
        None => None,
    };
    let mut files: Vec<(PathBuf, &[u8])> = FILES
        .iter()
        .zip([&grid, &env, &points, &volt])
        .chain(std::iter::once((&"curves.json", &json)))
        .map(|(f, text)| (PathBuf::from(f), text.as_bytes()))
        .collect();
    if let Some(t) = &engine_tables {
        for (f, text) in super::engine_curves::FILES.iter().zip(t) {
            files.push((PathBuf::from(f), text.as_bytes()));
        }
    }
    write_files(&args.out, &files).map_err(CliError::runtime)?;
    let engine_note = if engine_tables.is_some() {
        format!(
            "; its CNG engine: {}",
            super::engine_curves::FILES.join(", ")
        )
    } else {
        String::new()
    };
    super::unix::print(&format!(
        "curves of {}: {} and curves.json{engine_note} in {}\n",
        vehicle.chassis.name,
        FILES.join(", "),
        args.out.display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::motor::MotorParams;

    #[test]
    fn envelope_has_the_exact_corner_where_the_power_limit_binds() {
        // The truck's 160 kW / 516 Nm bind from 2961 rpm (docs/MODEL.md §5).
        let truck = Motor::new(&MotorParams::small_truck(), None).unwrap();
        let env = envelope(&truck, 36);
        let corner = 160e3 / 516.0 * 30.0 / std::f64::consts::PI;
        let row = env
            .iter()
            .find(|q| (q.speed_rpm - corner).abs() < 1e-9)
            .unwrap();
        assert!((row.speed_rpm - 2961.1).abs() < 0.1, "{}", row.speed_rpm);
        assert!((row.max_torque_nm - 516.0).abs() < 1e-9);
        assert!((row.max_power_kw - 160.0).abs() < 1e-9);
        assert_eq!(env.len(), 38);
        assert!(env.windows(2).all(|w| w[0].speed_rpm < w[1].speed_rpm));
        // Grid torques stay inside the envelope, both directions.
        for q in efficiency_grid(&truck, 18, 10) {
            assert!(q.torque_nm.abs() <= truck.max_torque_nm(q.speed_rpm * RPM_TO_RADPS) + 1e-9);
        }
    }
}
