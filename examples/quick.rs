use evsweep::climate::Season;
use evsweep::cycles::Driver;
use evsweep::sim::config::TripConfig;
use evsweep::sim::{record::NoRecord, run_trip};
fn main() {
    for veh in ["small_car", "small_truck"] {
        for d in [Driver::Passive, Driver::Standard, Driver::Aggressive] {
            for s in [Season::Summer, Season::Transition, Season::Winter] {
                for t in ["flat", "hilly"] {
                    let mut c = TripConfig::default();
                    c.vehicle = veh.into();
                    c.driver = d;
                    c.season = s;
                    c.terrain = if t == "flat" {
                        evsweep::sim::config::TerrainKind::Flat
                    } else {
                        evsweep::sim::config::TerrainKind::Hilly
                    };
                    let r = c.resolve(std::path::Path::new("."), None).unwrap();
                    let t0 = std::time::Instant::now();
                    let x = run_trip(&r.vehicle, &r.route, &r.conditions, &mut NoRecord);
                    let el = t0.elapsed();
                    println!("{veh} {d} {s} {t}: {:?} {:.1} km {:.2} kWh {:.2} kWh/100 range {:.0} recup {:.2} f {:.2} eff {:.3} heat {} {:.2} miss {} {:.1} amb {:.1} maxT {:.1} shares {:.3} {:.3} {:.3} {:.3} {:.3} {:.3} [{:?}]", x.status, x.distance_km, x.battery_energy_kwh, x.consumption_kwh_per_100km, x.range_km, x.recuperated_kwh, x.recuperation_factor, x.battery_efficiency, x.heating_strategy, x.heating_kwh, x.trace_miss_steps, x.max_speed_shortfall_kmh, x.mean_ambient_c, x.max_battery_c, x.share_air, x.share_rolling, x.share_gravity, x.share_inertia, x.share_accessories, x.share_heating, el);
                }
            }
        }
    }
}
