//! The season-based projection without a sweep on disk: the cells
//! `evsweep fleet` would read (each class's vehicle at the technology
//! years of its stock, every month's season, every driver and terrain of
//! its shares, in the fleet's climate) simulated here through the trip
//! model, then projected by the same computation as `evsweep fleet`
//! ([`super::compute::project`]). `evsweep charging` sets its annual
//! energy beside this one (MODEL.md §15.5).

use super::compute::{project, GhgRate, Rates};
use super::spec::FleetSpec;
use super::FleetError;
use crate::sim::config::TripConfig;
use crate::sim::record::NoRecord;
use crate::sim::run_trip;
use crate::sim::Variant;
use crate::sweep::Location;
use rayon::prelude::*;
use std::path::Path;

/// Grid-side energy of one class under the season-based projection.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SeasonEnergy {
    /// The class.
    pub class: String,
    /// Grid-side energy of its battery-electric stock, TWh/a.
    pub grid_twh_per_year: f64,
}

/// The season-based grid energy of the classes `classes` of `spec` (all
/// when empty) under model variant `variant`, each cell simulated once;
/// relative vehicle paths are taken from `base_dir`. Per class, then the
/// sum (`class = "fleet"`).
pub fn season_grid_energy(
    spec: &FleetSpec,
    classes: &[String],
    variant: Variant,
    base_dir: &Path,
) -> Result<Vec<SeasonEnergy>, FleetError> {
    let mut spec = spec.clone();
    spec.classes
        .retain(|c| classes.is_empty() || classes.contains(&c.name));
    let err = |field: String, message: String| FleetError::Spec {
        at: Location::file("fleet"),
        field,
        message,
    };
    // Each class's cells, by month: (share, cell key); the cells once each.
    let cell = |class: &super::VehicleClass, year: i64, m: usize, driver: &str, terrain: &str| {
        let mut t = toml::Table::new();
        t.insert("vehicle".into(), class.vehicle.clone().into());
        t.insert("technology_year".into(), (year as f64).into());
        t.insert("driver".into(), driver.into());
        t.insert("terrain".into(), terrain.into());
        t.insert("climate".into(), spec.climate.clone().into());
        t.insert("variant".into(), variant.name().into());
        match &spec.months {
            super::MonthMap::Season(s) => t.insert("season".into(), s[m].as_str().into()),
            super::MonthMap::Month(v) => t.insert("month".into(), i64::from(v[m]).into()),
        };
        t
    };
    let mut cells: Vec<(String, toml::Table, String)> = Vec::new();
    // Per class, stock entry and month: (share, cell) pairs.
    type Weights = Vec<[Vec<(f64, usize)>; 12]>;
    let mut weights: Vec<Weights> = Vec::new();
    for class in &spec.classes {
        let mut by_year = Vec::new();
        for &(year, n) in &class.stock {
            let mut months: [Vec<(f64, usize)>; 12] = Default::default();
            for (m, list) in months.iter_mut().enumerate().filter(|_| n > 0) {
                for (driver, sd) in class.drivers.iter().filter(|d| d.1 > 0.0) {
                    for (terrain, st) in class.terrains.iter().filter(|t| t.1 > 0.0) {
                        let t = cell(class, year, m, driver, terrain);
                        let key = t.to_string();
                        let i = match cells.iter().position(|c| c.0 == key) {
                            Some(i) => i,
                            None => {
                                cells.push((key, t, class.name.clone()));
                                cells.len() - 1
                            }
                        };
                        list.push((sd * st, i));
                    }
                }
            }
            by_year.push(months);
        }
        weights.push(by_year);
    }
    let consumption: Vec<f64> = cells
        .par_iter()
        .map(|(_, t, class)| {
            let field = format!("class {class}");
            let cfg: TripConfig = toml::Value::Table(t.clone())
                .try_into()
                .map_err(|e: toml::de::Error| err(field.clone(), e.to_string()))?;
            let trip = cfg
                .resolve(base_dir, None)
                .map_err(|e| err(field, e.to_string()))?;
            Ok(
                run_trip(&trip.vehicle, &trip.route, &trip.conditions, &mut NoRecord)
                    .consumption_kwh_per_100km,
            )
        })
        .collect::<Result<_, FleetError>>()?;
    // kWh/km per class, stock entry and month, summed in the shares' order.
    let real: Vec<Vec<[f64; 12]>> = weights
        .iter()
        .map(|years| {
            years
                .iter()
                .map(|months| {
                    months
                        .clone()
                        .map(|l| l.iter().map(|&(w, i)| w * consumption[i] / 100.0).sum())
                })
                .collect()
        })
        .collect();
    let rates = Rates {
        type_approval: spec
            .classes
            .iter()
            .map(|c| vec![0.0; c.stock.len()])
            .collect(),
        ghg: spec
            .classes
            .iter()
            .map(|c| vec![vec![[GhgRate::default(); 12]; c.drives.len()]; c.stock.len()])
            .collect(),
        real,
    };
    let p = project(&spec, &rates);
    Ok(p.classes
        .iter()
        .chain(std::iter::once(&p.total))
        .zip(
            spec.classes
                .iter()
                .map(|c| c.name.as_str())
                .chain(["fleet"]),
        )
        .map(|(t, name)| SeasonEnergy {
            class: name.to_string(),
            grid_twh_per_year: t.grid_twh,
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand check: one class of 1000 small cars at 10 000 km/a, one
    /// driver and terrain, January–June summer and July–December winter
    /// of a 365-day year. Grid energy = 1000 · 10 000 km · (181/365 ·
    /// C_summer + 184/365 · C_winter) / 100 / (0.9 · 0.95), with C each
    /// season's trip consumption (kWh/100 km) from the trip model directly.
    #[test]
    fn season_energy_is_stock_times_km_times_the_day_weighted_rate() {
        let text = r#"
name = "t"
year = 2030
climate = "germany"
[months]
season = ["summer", "summer", "summer", "summer", "summer", "summer",
          "winter", "winter", "winter", "winter", "winter", "winter"]
[drivers]
standard = 1.0
[terrains]
flat = 1.0
[charging]
charger_efficiency_frac = 0.9
battery_charge_efficiency_frac = 0.95
weekday = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
weekend = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
[type_approval]
sweep = "ta"
cycle = "wltc_class3b"
[[class]]
name = "car"
vehicle = "small_car"
annual_km = 10000
stock = { 2020 = 1000 }
"#;
        let spec = crate::fleet::parse_fleet(text, "t.toml").unwrap();
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let e = season_grid_energy(&spec, &[], Variant::Paper2021, root).unwrap();
        let c = |season: &str| {
            let cfg: TripConfig = toml::from_str(&format!(
                "vehicle = \"small_car\"\ntechnology_year = 2020.0\ndriver = \"standard\"\nterrain = \"flat\"\nseason = \"{season}\"\nclimate = \"germany\"\nvariant = \"paper2021\""
            ))
            .unwrap();
            let t = cfg.resolve(root, None).unwrap();
            run_trip(&t.vehicle, &t.route, &t.conditions, &mut NoRecord).consumption_kwh_per_100km
        };
        let (summer, winter) = (c("summer"), c("winter"));
        assert!(winter > summer, "{winter} {summer}");
        let want = 1000.0 * 10_000.0 * (181.0 / 365.0 * summer + 184.0 / 365.0 * winter)
            / 100.0
            / (0.9 * 0.95)
            / 1e9;
        assert_eq!(e.len(), 2);
        assert_eq!((e[0].class.as_str(), e[1].class.as_str()), ("car", "fleet"));
        assert!(
            (e[0].grid_twh_per_year - want).abs() <= 1e-12 * want,
            "{e:?} {want}"
        );
        assert_eq!(e[1].grid_twh_per_year, e[0].grid_twh_per_year);
    }
}
