//! Vehicles from data sheets and coast-down coefficients on the US benches
//! (MODEL.md §14): the reference checks that need the whole chain, the
//! equivalence of the two road-load forms, the catalogue and bad input.

use crate::common::{evsweep, root};
use evsweep::climate::Season;
use evsweep::model::datasheet::DataSheetFile;
use evsweep::model::forces::coastdown_reference_density_kgpm3;
use evsweep::model::vehicle::{BodyParams, Vehicle, VehicleSpec};
use evsweep::model::G_MPS2;
use evsweep::sim::bench::Bench;
use evsweep::sim::config::TerrainKind;
use evsweep::sim::config::TripConfig;
use evsweep::sim::record::NoRecord;
use evsweep::sim::run_trip;
use std::path::Path;
use std::sync::Arc;

/// The §14.5 data sheet: 150 kW, r 0.33 m, v_top 180 km/h, the units check's road load.
const SHEET: &str = r#"
name = "reference"
description = "MODEL.md §14.5"
component_set = "modern2022"
[datasheet]
test_mass_kg = 1927.77
peak_power_kw = 150.0
driven_axles = "rwd"
wheel_radius_m = 0.33
[road_load]
f0_n = 165.340
f1_n_per_mps = 0.46767
f2_n_per_mps2 = 0.32052
"#;

fn derived(text: &str) -> VehicleSpec {
    DataSheetFile::from_table(text.parse().unwrap())
        .unwrap()
        .derive()
        .unwrap()
        .spec
}

fn json(out: &std::process::Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Net stored energy of a trip of `v` under `cfg`, kWh.
fn trip_kwh(cfg: &TripConfig, v: Vehicle) -> f64 {
    let v = Arc::new(cfg.bench_vehicle(v).unwrap());
    let t = cfg.resolve(&root(), Some(v)).unwrap();
    run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord).battery_energy_kwh
}

/// MODEL.md §14.5, the chain at 100 km/h on the bench, by the model's parts:
/// shaft 12.004 kW, loss 177.7 W, P_el 12.181 kW, DC 12.558 kW, stored
/// 13.003 kW, wall 14.668 kW = 146.68 Wh/km.
#[test]
fn chain_at_100_kmh_by_the_parts() {
    let v = derived(SHEET).build(2020.0, None).unwrap();
    let cd = v.chassis.coastdown.unwrap();
    let speed = 100.0 / 3.6;
    let p_wheel = cd.bench_force_n(speed) * speed;
    let omega = v.chassis.driveline.motor_speed_radps(speed);
    assert!((omega * 30.0 / std::f64::consts::PI - 8333.3).abs() < 0.1);
    let shaft = v.chassis.driveline.shaft_power_w(p_wheel);
    assert!((shaft - 12_004.0).abs() < 1.0, "{shaft}");
    let b = v.bev().unwrap();
    let p_el = b.electric.motor.electrical_power_w(shaft / omega, omega);
    assert!((p_el - shaft - 177.7).abs() < 0.1, "{}", p_el - shaft);
    let dc = b.electric.inverter.dc_power_w(p_el) + 250.0;
    assert!((dc - 12_808.0).abs() < 1.0, "{dc}");
    let stored = dc / b.battery.eta_discharge;
    let wall = stored / (b.battery.eta_charge * b.charger_efficiency);
    assert!((wall / 100.0 - 146.68).abs() < 0.01, "{}", wall / 100.0);
}

/// The same through the step loop: one hour at a constant 100 km/h on the
/// `epa` bench gives the steady-state 146.68 Wh/km.
#[test]
fn chain_at_100_kmh_through_the_loop() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("time_s,speed_kmh\n");
    for t in 0..=3600 {
        csv.push_str(&format!("{t},100\n"));
    }
    std::fs::write(dir.path().join("steady.csv"), csv).unwrap();
    std::fs::write(dir.path().join("ref.toml"), SHEET).unwrap();
    let j = json(&evsweep(
        dir.path(),
        &[
            "trip",
            "--vehicle-file",
            "ref.toml",
            "--bench",
            "epa",
            "--cycle",
            "steady.csv",
            "--json",
        ],
    ));
    let wh = j["ac_wh_per_km"].as_f64().unwrap();
    assert!((wh - 146.68).abs() < 0.01, "{wh}");
    assert_breakdown_closes(&j);
}

/// The loss breakdown of a bench trip's JSON closes: wall = positive wheel
/// work − regenerated + every loss. Shaft = wheel + driveline + friction
/// on every step, so the friction brakes' energy is inside the positive
/// wheel work (kinetic energy not regenerated) and is not added again.
fn assert_breakdown_closes(j: &serde_json::Value) {
    let l = &j["losses"];
    let f = |k: &str| l[k].as_f64().unwrap();
    let wall = j["ac_wh_per_km"].as_f64().unwrap() * j["distance_km"].as_f64().unwrap() / 1e3;
    let sum = f("wheel_positive_kwh") - f("regenerated_wheel_kwh")
        + f("driveline_kwh")
        + f("motor_kwh")
        + f("inverter_kwh")
        + f("auxiliaries_kwh")
        + f("battery_kwh")
        + f("charger_kwh");
    assert!((sum - wall).abs() < 1e-9 * wall.max(1.0), "{sum} {wall}");
}

/// `modern2022b` (MODEL.md §16.2) on both EPA cycles, RWD and AWD: the
/// trace is followed, the loss breakdown closes, and the inverter's share
/// per kWh of positive wheel work is larger on UDDS than on HWFET (low
/// currents pay the standby and the |I| term; `modern2022`'s constant
/// efficiency makes the two nearly equal).
#[test]
fn modern2022b_runs_the_epa_cycles_and_closes() {
    let dir = tempfile::tempdir().unwrap();
    for axles in ["rwd", "awd"] {
        let sheet = SHEET
            .replace("\"modern2022\"", "\"modern2022b\"")
            .replace("\"rwd\"", &format!("\"{axles}\""));
        std::fs::write(dir.path().join("b.toml"), sheet).unwrap();
        let mut share = Vec::new();
        for cycle in ["udds", "hwfet"] {
            let j = json(&evsweep(
                dir.path(),
                &[
                    "trip",
                    "--vehicle-file",
                    "b.toml",
                    "--bench",
                    "epa",
                    "--cycle",
                    cycle,
                    "--json",
                ],
            ));
            assert_eq!(j["status"], "completed");
            assert_eq!(
                j["trace_miss_steps"].as_u64().unwrap(),
                0,
                "{axles} {cycle}"
            );
            assert_breakdown_closes(&j);
            let l = &j["losses"];
            let f = |k: &str| l[k].as_f64().unwrap();
            assert!(f("battery_kwh") > 0.0 && f("inverter_kwh") > 0.0);
            share.push(f("inverter_kwh") / f("wheel_positive_kwh"));
        }
        assert!(share[0] > share[1], "{axles}: {share:?}");
    }
}

/// MODEL.md §14.1: a vehicle given by coast-down coefficients and the same
/// vehicle given by the c_w·A and C_r that produce the same F0 and F2
/// (F1 = 0) at reference conditions, with the same spin-loss setting, use the
/// same energy on a trip (road and bench) to 1e-9.
#[test]
fn coastdown_and_cw_a_forms_give_the_same_trip_energy() {
    let sheet = SHEET.replace("f1_n_per_mps = 0.46767", "f1_n_per_mps = 0.0");
    let coast = derived(&sheet);
    let rl = coast.road_load.clone().unwrap();
    let m_test = coast.mass.test_mass_kg.unwrap();
    let mut cwa = coast.clone();
    cwa.road_load = None;
    let area = 2.3;
    cwa.body = Some(BodyParams {
        drag_coefficient: 2.0 * rl.f2_n_per_mps2 / coastdown_reference_density_kgpm3() / area,
        frontal_area_m2: area,
        cw_area_m2: None,
    });
    let c_r = rl.f0_n / (m_test * G_MPS2);
    let t = &mut cwa.tires;
    let k = c_r / t.rolling_resistance_asphalt;
    t.rolling_resistance_asphalt *= k;
    t.rolling_resistance_concrete *= k;
    t.rolling_resistance_cobblestone *= k;
    t.rolling_resistance_unpaved *= k;
    let (a, b) = (
        coast.build(2020.0, None).unwrap(),
        cwa.build(2020.0, None).unwrap(),
    );
    let cfgs = [
        TripConfig {
            season: Season::Winter,
            terrain: TerrainKind::Hilly,
            ..TripConfig::default()
        },
        TripConfig {
            bench: Bench::Epa,
            cycle: Some("udds".into()),
            ..TripConfig::default()
        },
        TripConfig {
            bench: Bench::EpaCold { cycles: Some(2) },
            ..TripConfig::default()
        },
    ];
    for cfg in cfgs {
        let (ea, eb) = (trip_kwh(&cfg, a.clone()), trip_kwh(&cfg, b.clone()));
        assert!(ea > 0.5, "{ea}");
        assert!(((ea - eb) / ea).abs() < 1e-9, "{cfg:?}: {ea} {eb}");
    }
}

#[test]
fn catalogue_vehicles_run_the_epa_bench() {
    let dir = root().join("vehicles/catalog");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let rel = format!(
            "vehicles/catalog/{}",
            path.file_name().unwrap().to_string_lossy()
        );
        let a = json(&evsweep(
            &root(),
            &[
                "trip",
                "--vehicle-file",
                &rel,
                "--bench",
                "epa",
                "--cycle",
                "udds",
                "--json",
            ],
        ));
        let wh = a["ac_wh_per_km"].as_f64().unwrap();
        assert!(wh > 80.0 && wh < 300.0, "{rel}: {wh}");
        assert_eq!(a["bench"], "epa");
        let mpge = a["mpge"].as_f64().unwrap();
        assert!((mpge - 33_705.0 / (1.609344 * wh)).abs() < 1e-9 * mpge);
        assert!(a["label_mpge"].as_f64().unwrap() <= mpge);
        // The derived vehicle, printed and read back, is the same vehicle.
        let printed = evsweep(&root(), &["vehicle", "--from-datasheet", &rel]);
        assert!(
            printed.status.success(),
            "{}",
            String::from_utf8_lossy(&printed.stderr)
        );
        let text = String::from_utf8(printed.stdout).unwrap();
        assert!(
            text.contains("# data sheet") && text.contains("# §14.3"),
            "{text}"
        );
        let tmp = tempfile::tempdir().unwrap();
        std::fs::write(tmp.path().join("full.toml"), &text).unwrap();
        let b = json(&evsweep(
            tmp.path(),
            &[
                "trip",
                "--vehicle-file",
                "full.toml",
                "--bench",
                "epa",
                "--cycle",
                "udds",
                "--json",
            ],
        ));
        assert_eq!(a["ac_wh_per_km"], b["ac_wh_per_km"], "{rel}");
        n += 1;
    }
    assert!(n >= 5, "{n}");
}

/// Bad input: exit 2 naming file, line and field.
#[test]
fn bad_vehicle_files_name_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, text: &str| {
        std::fs::write(dir.path().join(name), text).unwrap();
        let out = evsweep(
            dir.path(),
            &[
                "trip",
                "--vehicle-file",
                name,
                "--bench",
                "epa",
                "--cycle",
                "udds",
            ],
        );
        assert_eq!(out.status.code(), Some(2), "{name}");
        String::from_utf8(out.stderr).unwrap()
    };
    let both = String::from_utf8(evsweep(dir.path(), &["vehicle", "small_car"]).stdout).unwrap()
        + "\n[road_load]\nf0_n = 150.0\nf1_n_per_mps = 0.0\nf2_n_per_mps2 = 0.4\n";
    let err = run("both.toml", &both);
    assert!(
        err.contains("both.toml:") && err.contains("body/road_load"),
        "{err}"
    );
    let line = both.lines().position(|l| l == "[road_load]").unwrap() + 1;
    assert!(err.contains(&format!("both.toml:{line}:")), "{err}");

    let neg_f0 = SHEET.replace("f0_n = 165.340", "f0_n = -1.0");
    let err = run("f0.toml", &neg_f0);
    let line = neg_f0.lines().position(|l| l.starts_with("f0_n")).unwrap() + 1;
    assert!(
        err.contains(&format!("f0.toml:{line}:")) && err.contains("road_load.f0_n"),
        "{err}"
    );

    let neg_f2 = SHEET.replace("f2_n_per_mps2 = 0.32052", "f2_n_per_mps2 = -0.3");
    let err = run("f2.toml", &neg_f2);
    assert!(
        err.contains("road_load.f2_n_per_mps2") && err.contains("f2.toml:"),
        "{err}"
    );

    let missing = SHEET.replace("peak_power_kw = 150.0\n", "");
    let err = run("missing.toml", &missing);
    assert!(
        err.contains("missing.toml") && err.contains("peak_power_kw"),
        "{err}"
    );
    assert!(err.contains("line"), "{err}");

    let no_mass = SHEET.replace("test_mass_kg = 1927.77\n", "");
    let err = run("nomass.toml", &no_mass);
    let line = no_mass.lines().position(|l| l == "[datasheet]").unwrap() + 1;
    assert!(
        err.contains(&format!("nomass.toml:{line}:")) && err.contains("test_mass_kg"),
        "{err}"
    );

    // modern2022b's optional fields (MODEL.md §16.2).
    let b = SHEET.replace("\"modern2022\"", "\"modern2022b\"");
    let gan = b.replace("driven_axles", "semiconductor = \"gan\"\ndriven_axles");
    let err = run("gan.toml", &gan);
    let line = gan
        .lines()
        .position(|l| l.starts_with("semiconductor"))
        .unwrap()
        + 1;
    assert!(
        err.contains("gan.toml")
            && err.contains(&format!("line {line}"))
            && err.contains("semiconductor")
            && err.contains("`si`")
            && err.contains("`sic`"),
        "{err}"
    );
    let volts = b.replace("driven_axles", "system_voltage_v = 0.0\ndriven_axles");
    let err = run("volts.toml", &volts);
    assert!(
        err.contains("volts.toml")
            && err.contains("datasheet.system_voltage_v")
            && err.contains("2000"),
        "{err}"
    );
}

/// The bench is a sweep axis, and so are the coast-down coefficients and
/// the component set of a data-sheet vehicle (by dotted path).
#[test]
fn benches_and_road_load_are_sweep_axes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ref.toml"), SHEET).unwrap();
    std::fs::write(
        dir.path().join("spec.toml"),
        r#"
name = "bench-axes"
[base]
vehicle = "ref.toml"
[axes]
bench = ["epa", "epa_sc03", "epa_cold"]
"vehicle.road_load.f0_n" = [150.0, 170.0]
"vehicle.component_set" = ["modern2022", "paper2021"]
"#,
    )
    .unwrap();
    let out = evsweep(dir.path(), &["run", "spec.toml", "--out", "out", "--quiet"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let totals = json(&evsweep(dir.path(), &["totals", "out/bench-axes"]));
    assert_eq!(totals["rows"].as_u64(), Some(12), "{totals}");
    let _ = Path::new("");
}
