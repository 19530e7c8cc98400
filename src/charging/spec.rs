//! The charging spec (TOML, MODEL.md §15): the fleet, the weather year,
//! user groups, stations, the signal and the scenario axes, validated
//! before anything runs. Pure (text in; file names resolved by the caller).

use super::domain::mobility::UserGroup;
use super::ChargingError;
use crate::sim::{HeatingStrategy, Variant};
use serde::Deserialize;
use std::collections::BTreeMap;

/// Charging strategies at home, work and the depot (§15.4); public and
/// fast charging are always immediate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    /// Full power from plug-in until `charge_to` or departure.
    Immediate,
    /// The energy to `charge_to` at constant power over the whole stay.
    Balanced,
    /// At home only inside `window_h` (overridden where the next day needs it).
    Window,
    /// Valley filling against the signal (perfect foresight of departures).
    Smart,
}

impl Strategy {
    /// Name as in specs and outputs.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Immediate => "immediate",
            Strategy::Balanced => "balanced",
            Strategy::Window => "window",
            Strategy::Smart => "smart",
        }
    }
    /// Parses a name.
    pub fn parse(s: &str) -> Option<Self> {
        [Self::Immediate, Self::Balanced, Self::Window, Self::Smart]
            .into_iter()
            .find(|x| x.name() == s)
    }
}

/// Plug-in thresholds per location: plug in when SoC is below.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlugIn {
    /// Home (1.0 = always).
    pub home: f64,
    /// Workplace (1.0).
    pub workplace: f64,
    /// Public AC (0.5).
    pub public: f64,
    /// Depot (1.0).
    pub depot: f64,
}

impl Default for PlugIn {
    fn default() -> Self {
        Self {
            home: 1.0,
            workplace: 1.0,
            public: 0.5,
            depot: 1.0,
        }
    }
}

/// Stations and charging rules of a scenario (§15.4; defaults Germany 2030).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Stations {
    /// Share of vehicles with a home charger (0.61, NLL 2020: equipped
    /// private home parking spaces by 2030).
    pub home_share: f64,
    /// Home charger power, kW (11).
    pub home_kw: f64,
    /// Share of home chargers that are household sockets (1/3, Fraunhofer ISI 2019).
    pub home_low_share: f64,
    /// Household-socket power, kW (3.7).
    pub home_low_kw: f64,
    /// Share of workers with a workplace charger (0.40, **Assumption**).
    pub work_share: f64,
    /// Workplace charger power, kW (11, **Assumption**).
    pub work_kw: f64,
    /// Share of eligible stops (≥ 30 min) with a public AC charger (0.20, **Assumption**).
    pub public_share: f64,
    /// Public AC power, kW (22, **Assumption**).
    pub public_kw: f64,
    /// Depot charger power of vans, kW (22, **Assumption**).
    pub depot_kw: f64,
    /// Depot charger power of big trucks, kW (150, **Assumption**).
    pub depot_big_truck_kw: f64,
    /// Fast DC power en route, kW (150, **Assumption**; always found).
    pub fast_kw: f64,
    /// AC charging target SoC (the window top, 0.95).
    pub charge_to: f64,
    /// SoC below which a trip stops to fast-charge (0.15).
    pub reserve_soc: f64,
    /// Home charging window for `window`, local clock hours `[from, to]` (may wrap midnight).
    pub window_h: [f64; 2],
    /// Plug-in thresholds.
    pub plug_in_below_soc: PlugIn,
}

impl Default for Stations {
    fn default() -> Self {
        Self {
            home_share: 0.61,
            home_kw: 11.0,
            home_low_share: 1.0 / 3.0,
            home_low_kw: 3.7,
            work_share: 0.40,
            work_kw: 11.0,
            public_share: 0.20,
            public_kw: 22.0,
            depot_kw: 22.0,
            depot_big_truck_kw: 150.0,
            fast_kw: 150.0,
            charge_to: 0.95,
            reserve_soc: 0.15,
            window_h: [22.0, 6.0],
            plug_in_below_soc: PlugIn::default(),
        }
    }
}

/// The residual-load signal (§15.6) or a plain column.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignalSpec {
    /// Hourly CSV with `time_utc`.
    pub file: String,
    /// A value column taken as it is (MW or a price).
    pub column: Option<String>,
    /// Capacities for the residual load from a SMARD-layout file.
    pub residual: Option<Residual>,
}

/// Wind and solar capacities, GW (the 2030 targets: 115 / 30 / 215).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Residual {
    /// Onshore wind, GW.
    pub onshore_gw: f64,
    /// Offshore wind, GW.
    pub offshore_gw: f64,
    /// Solar, GW.
    pub solar_gw: f64,
}

/// The spec as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChargingSpec {
    /// Name: the output folder `output/charging/<name>/`.
    pub name: String,
    /// What the study is.
    #[serde(default)]
    pub description: String,
    /// Seed of every vehicle's random stream.
    pub seed: u64,
    /// The fleet TOML (classes, stock, annual km), relative to the spec.
    pub fleet: String,
    /// Classes of the fleet to simulate (default: all).
    #[serde(default)]
    pub classes: Vec<String>,
    /// Sampled vehicles per class (1000).
    #[serde(default = "default_vehicles")]
    pub vehicles_per_class: u64,
    /// Model variant of the trips.
    #[serde(default)]
    pub variant: Variant,
    /// Battery heating strategy of the trips (§7; `preheat` preconditions on the plug).
    #[serde(default)]
    pub heating: HeatingStrategy,
    /// Climate preset for the zone, daylight saving and sun times.
    #[serde(default = "default_climate")]
    pub climate: String,
    /// The weather year (calendar year of the weather CSV).
    pub year: i64,
    /// Hourly weather CSV, relative to the spec.
    pub weather: String,
    /// Holidays (`YYYY-MM-DD`), counted as Sunday.
    #[serde(default)]
    pub holidays: Vec<String>,
    /// Directory with the four mobility tables (default: the built-in ones).
    pub mobility: Option<String>,
    /// Wall → battery terminals (default: the fleet's
    /// `charger_efficiency_frac`, else 0.95 of §13.5).
    pub charger_efficiency: Option<f64>,
    /// User-group shares per class: `{ worker = 0.6, free = 0.4 }`.
    #[serde(default)]
    pub users: BTreeMap<String, BTreeMap<String, f64>>,
    /// Terrain shares (`flat`, `hilly`; default: the fleet's `[terrains]`, else flat).
    #[serde(default)]
    pub terrain: BTreeMap<String, f64>,
    /// Stations (the scenario's defaults).
    #[serde(default)]
    pub stations: Stations,
    /// The signal for `smart` and for the outputs.
    pub signal: Option<SignalSpec>,
    /// Each class's cabin heater (`ptc`, `heat_pump`; MODEL.md §16.1), in
    /// place of its vehicle's own: `{ car = "heat_pump" }`. A class not
    /// named keeps its vehicle's.
    #[serde(default)]
    pub heater: BTreeMap<String, crate::model::cabin::CabinHeater>,
    /// Scenario axes: `strategy` and any `stations.<field>`.
    #[serde(default)]
    pub axes: BTreeMap<String, toml::Value>,
}

fn default_vehicles() -> u64 {
    1000
}
fn default_climate() -> String {
    "germany".into()
}

/// One scenario: a strategy and its stations.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Index in the expansion.
    pub index: usize,
    /// Strategy.
    pub strategy: Strategy,
    /// Stations.
    pub stations: Stations,
    /// `(axis, value as text)` of each axis, for the output columns.
    pub axis_values: Vec<(String, String)>,
}

/// The 1-based line where `key` is assigned in `text` (1 if not found).
pub fn line_of(text: &str, key: &str) -> usize {
    let last = key.rsplit('.').next().unwrap_or(key);
    text.lines()
        .position(|l| {
            let l = l.trim_start().trim_start_matches('"');
            l.strip_prefix(key)
                .or_else(|| l.strip_prefix(last))
                .is_some_and(|rest| rest.trim_start_matches('"').trim_start().starts_with('='))
        })
        .map_or(1, |i| i + 1)
}

/// A TOML error at its line.
fn toml_error(text: &str, source: &str, field: &str, e: &toml::de::Error) -> ChargingError {
    let line = e.span().map_or(1, |s| {
        text[..s.start.min(text.len())].lines().count().max(1)
    });
    ChargingError::input(source, line, field, e.message().to_string())
}

impl ChargingSpec {
    /// Parses the TOML text; `source` names the file in messages.
    pub fn parse(text: &str, source: &str) -> Result<Self, ChargingError> {
        let spec: Self = toml::from_str(text).map_err(|e| toml_error(text, source, "toml", &e))?;
        spec.validate(text, source)?;
        Ok(spec)
    }

    fn validate(&self, text: &str, source: &str) -> Result<(), ChargingError> {
        let err =
            |key: &str, msg: String| ChargingError::input(source, line_of(text, key), key, msg);
        if self.name.is_empty() || self.name.contains(['/', '\\']) || self.name.starts_with('.') {
            return Err(err(
                "name",
                format!("'{}': allowed: a folder name", self.name),
            ));
        }
        if self.vehicles_per_class == 0 || self.vehicles_per_class > 1_000_000 {
            return Err(err(
                "vehicles_per_class",
                format!("{}: allowed: 1 to 1000000", self.vehicles_per_class),
            ));
        }
        if let Some(e) = self.charger_efficiency {
            if !(e > 0.0 && e <= 1.0) {
                return Err(err(
                    "charger_efficiency",
                    format!("{e}: allowed: 0 < x ≤ 1"),
                ));
            }
        }
        for (class, h) in &self.heater {
            if *h == crate::model::cabin::CabinHeater::Coolant {
                return Err(err(
                    class,
                    format!("heater of class {class}: allowed: ptc, heat_pump"),
                ));
            }
        }
        for (class, shares) in &self.users {
            for (g, &s) in shares {
                if parse_group(g).is_none() {
                    return Err(err(
                        g,
                        format!("user group '{g}' of class {class}: allowed: worker, free, depot"),
                    ));
                }
                if !(0.0..=1.0).contains(&s) {
                    return Err(err(g, format!("share {s}: allowed: 0 to 1")));
                }
            }
            let sum: f64 = shares.values().sum();
            if (sum - 1.0).abs() > 1e-9 {
                return Err(err(
                    class,
                    format!("user shares of class {class} sum to {sum}; allowed: 1"),
                ));
            }
        }
        for (t, &s) in &self.terrain {
            if t != "flat" && t != "hilly" {
                return Err(err(t, format!("terrain '{t}': allowed: flat, hilly")));
            }
            if !(0.0..=1.0).contains(&s) {
                return Err(err(t, format!("share {s}: allowed: 0 to 1")));
            }
        }
        if !self.terrain.is_empty() {
            let sum: f64 = self.terrain.values().sum();
            if (sum - 1.0).abs() > 1e-9 {
                return Err(err(
                    "flat",
                    format!("terrain shares sum to {sum}; allowed: 1"),
                ));
            }
        }
        validate_stations(&self.stations).map_err(|(k, m)| err(k, m))?;
        if let Some(s) = &self.signal {
            match (&s.column, &s.residual) {
                (Some(_), None) | (None, Some(_)) => {}
                _ => {
                    return Err(err(
                        "file",
                        "[signal] needs exactly one of `column` and `residual`".into(),
                    ))
                }
            }
            if let Some(r) = s.residual {
                for (k, v) in [
                    ("onshore_gw", r.onshore_gw),
                    ("offshore_gw", r.offshore_gw),
                    ("solar_gw", r.solar_gw),
                ] {
                    if !(v >= 0.0 && v.is_finite()) {
                        return Err(err(k, format!("{v}: allowed: ≥ 0")));
                    }
                }
            }
        }
        self.scenarios(text, source).map(|_| ())
    }

    /// The scenarios: the Cartesian product of the axes, in the order of
    /// the axes' names and their values.
    pub fn scenarios(&self, text: &str, source: &str) -> Result<Vec<Scenario>, ChargingError> {
        let mut out = vec![Scenario {
            index: 0,
            strategy: Strategy::Immediate,
            stations: self.stations,
            axis_values: Vec::new(),
        }];
        for (axis, values) in &self.axes {
            let err = |msg: String| ChargingError::input(source, line_of(text, axis), axis, msg);
            let list = values
                .as_array()
                .ok_or_else(|| err("an axis is a list of values".into()))?;
            if list.is_empty() {
                return Err(err("an axis needs at least one value".into()));
            }
            let mut next = Vec::new();
            for sc in &out {
                for v in list {
                    let mut s = sc.clone();
                    let text_value = match v {
                        toml::Value::String(x) => x.clone(),
                        other => other.to_string(),
                    };
                    apply_axis(&mut s, axis, v).map_err(err)?;
                    validate_stations(&s.stations).map_err(|(k, m)| err(format!("{k}: {m}")))?;
                    s.axis_values.push((axis.clone(), text_value));
                    next.push(s);
                }
            }
            out = next;
        }
        for (i, s) in out.iter_mut().enumerate() {
            s.index = i;
        }
        Ok(out)
    }
}

/// The user group of a name.
pub fn parse_group(s: &str) -> Option<UserGroup> {
    match s {
        "worker" => Some(UserGroup::Worker),
        "free" => Some(UserGroup::Free),
        "depot" => Some(UserGroup::Depot),
        _ => None,
    }
}

fn apply_axis(s: &mut Scenario, axis: &str, v: &toml::Value) -> Result<(), String> {
    if axis == "strategy" {
        let name = v.as_str().unwrap_or("");
        s.strategy = Strategy::parse(name)
            .ok_or_else(|| format!("'{v}': allowed: immediate, balanced, window, smart"))?;
        return Ok(());
    }
    let num = || {
        v.as_float()
            .or_else(|| v.as_integer().map(|i| i as f64))
            .ok_or_else(|| format!("'{v}' is not a number"))
    };
    let st = &mut s.stations;
    let field = axis.strip_prefix("stations.").ok_or_else(|| {
        "unknown axis; allowed: strategy, stations.<field> (e.g. stations.home_share)".to_string()
    })?;
    let slot: &mut f64 = match field {
        "home_share" => &mut st.home_share,
        "home_kw" => &mut st.home_kw,
        "home_low_share" => &mut st.home_low_share,
        "home_low_kw" => &mut st.home_low_kw,
        "work_share" => &mut st.work_share,
        "work_kw" => &mut st.work_kw,
        "public_share" => &mut st.public_share,
        "public_kw" => &mut st.public_kw,
        "depot_kw" => &mut st.depot_kw,
        "depot_big_truck_kw" => &mut st.depot_big_truck_kw,
        "fast_kw" => &mut st.fast_kw,
        "charge_to" => &mut st.charge_to,
        "reserve_soc" => &mut st.reserve_soc,
        "plug_in_below_soc.home" => &mut st.plug_in_below_soc.home,
        "plug_in_below_soc.workplace" => &mut st.plug_in_below_soc.workplace,
        "plug_in_below_soc.public" => &mut st.plug_in_below_soc.public,
        "plug_in_below_soc.depot" => &mut st.plug_in_below_soc.depot,
        _ => return Err(format!("unknown field stations.{field}")),
    };
    *slot = num()?;
    Ok(())
}

/// Checks a scenario's stations: `Err((field, message))`.
fn validate_stations(s: &Stations) -> Result<(), (&'static str, String)> {
    let share = |k: &'static str, v: f64| {
        if (0.0..=1.0).contains(&v) {
            Ok(())
        } else {
            Err((k, format!("{v}: allowed: 0 to 1")))
        }
    };
    let power = |k: &'static str, v: f64| {
        if v > 0.0 && v.is_finite() {
            Ok(())
        } else {
            Err((k, format!("{v} kW: allowed: > 0")))
        }
    };
    share("home_share", s.home_share)?;
    share("home_low_share", s.home_low_share)?;
    share("work_share", s.work_share)?;
    share("public_share", s.public_share)?;
    power("home_kw", s.home_kw)?;
    power("home_low_kw", s.home_low_kw)?;
    power("work_kw", s.work_kw)?;
    power("public_kw", s.public_kw)?;
    power("depot_kw", s.depot_kw)?;
    power("depot_big_truck_kw", s.depot_big_truck_kw)?;
    power("fast_kw", s.fast_kw)?;
    share("charge_to", s.charge_to)?;
    share("reserve_soc", s.reserve_soc)?;
    let p = s.plug_in_below_soc;
    for (k, v) in [
        ("home", p.home),
        ("workplace", p.workplace),
        ("public", p.public),
        ("depot", p.depot),
    ] {
        share(k, v)?;
    }
    for &h in &s.window_h {
        if !(0.0..=24.0).contains(&h) {
            return Err(("window_h", format!("{h}: allowed: hours 0 to 24")));
        }
    }
    Ok(())
}

/// The classes of a fleet TOML that charging needs (the rest is the fleet
/// projection's): name, vehicle, annual distance and stock by year.
#[derive(Debug, Clone, Deserialize)]
pub struct FleetFile {
    /// Classes.
    #[serde(rename = "class")]
    pub classes: Vec<FleetClass>,
    /// Terrain shares of the kilometres.
    #[serde(default)]
    pub terrains: BTreeMap<String, f64>,
    /// Charging efficiencies.
    #[serde(default)]
    pub charging: Option<FleetCharging>,
}

/// `[charging]` of a fleet TOML.
#[derive(Debug, Clone, Deserialize)]
pub struct FleetCharging {
    /// Wall → battery terminals.
    pub charger_efficiency_frac: Option<f64>,
}

/// One `[[class]]`.
#[derive(Debug, Clone, Deserialize)]
pub struct FleetClass {
    /// Class name.
    pub name: String,
    /// Vehicle preset or file.
    pub vehicle: String,
    /// Annual distance per vehicle, km.
    pub annual_km: f64,
    /// Stock by technology year.
    pub stock: BTreeMap<String, u64>,
}

impl FleetFile {
    /// Parses the parts of a fleet TOML that charging reads.
    pub fn parse(text: &str, source: &str) -> Result<Self, ChargingError> {
        let f: Self = toml::from_str(text).map_err(|e| toml_error(text, source, "class", &e))?;
        for c in &f.classes {
            if c.annual_km.is_nan() || c.annual_km <= 0.0 {
                return Err(ChargingError::input(
                    source,
                    line_of(text, "annual_km"),
                    "annual_km",
                    format!("{} km for class {}: allowed: > 0", c.annual_km, c.name),
                ));
            }
            for y in c.stock.keys() {
                if y.parse::<f64>().is_err() {
                    return Err(ChargingError::input(
                        source,
                        line_of(text, "stock"),
                        "stock",
                        format!("year '{y}' of class {}: allowed: a number", c.name),
                    ));
                }
            }
        }
        Ok(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str =
        "name = \"t\"\nseed = 1\nfleet = \"f.toml\"\nyear = 2016\nweather = \"w.csv\"\n";

    #[test]
    fn axes_expand_to_their_product() {
        let text = format!("{MIN}[axes]\nstrategy = [\"immediate\", \"smart\"]\n\"stations.home_share\" = [0.5, 0.61, 0.7]\n");
        let s = ChargingSpec::parse(&text, "s.toml").unwrap();
        let sc = s.scenarios(&text, "s.toml").unwrap();
        assert_eq!(sc.len(), 6);
        // Axes in name order: stations.home_share outer, strategy inner.
        assert_eq!(sc[2].stations.home_share, 0.61);
        assert_eq!(sc[5].strategy, Strategy::Smart);
        assert_eq!(sc[5].index, 5);
    }

    #[test]
    fn bad_input_names_line_and_field() {
        let cases = [
            ("[stations]\nhome_kw = -1\n", "home_kw"),
            ("[stations]\nwindow_h = [22, 25]\n", "window_h"),
            ("[users.car]\nworker = 0.5\nfree = 0.4\n", "car"),
            ("[axes]\nstrategy = [\"fastest\"]\n", "strategy"),
        ];
        for (extra, field) in cases {
            let text = format!("{MIN}{extra}");
            let e = ChargingSpec::parse(&text, "s.toml").unwrap_err();
            let m = e.to_string();
            assert!(e.is_input_error(), "{m}");
            assert!(m.contains(&format!(": {field}:")), "{field}: {m}");
            assert!(m.starts_with("s.toml:"), "{m}");
        }
        let zero = MIN.replace("seed = 1\n", "seed = 1\nvehicles_per_class = 0\n");
        let m = ChargingSpec::parse(&zero, "s.toml")
            .unwrap_err()
            .to_string();
        assert!(m.contains("s.toml:3: vehicles_per_class"), "{m}");
    }
}
