//! The reference cases of MODEL.md.

use evsweep::climate::{Climate, Daylight};
use evsweep::model::accessories::Accessories;
use evsweep::model::vehicle::VehicleSpec;

/// Accessory energies (kWh: AC, seat, instruments, lighting, servo) and mean
/// ambient over `duration_s` from `clock_h` on 15 January, daylight 08:00–16:30.
pub fn truck_winter_accessories(duration_s: usize) -> ([f64; 5], f64) {
    let climate = Climate::preset("germany").unwrap();
    let t0 = climate.clock_to_std_s(1, 15, 7.0).unwrap();
    let daylight = Daylight::Fixed {
        sunrise_clock_h: 8.0,
        sunset_clock_h: 16.5,
    };
    let amb = climate.ambient_series(t0, 1.0, duration_s);
    let day = climate.daylight_series(t0, 1.0, duration_s, &daylight);
    let spec = VehicleSpec::preset("small_truck").unwrap();
    let acc = Accessories::new(&spec.accessories, None).unwrap();
    let mut e = [0.0; 5];
    for k in 0..duration_s {
        let p = acc.power(amb[k], day[k]);
        for (i, w) in [
            p.air_conditioning_w,
            p.seat_heating_w,
            p.instruments_w,
            p.lighting_w,
            p.servo_steering_w,
        ]
        .into_iter()
        .enumerate()
        {
            e[i] += w / 3.6e6;
        }
    }
    (e, amb.iter().sum::<f64>() / duration_s as f64)
}

#[test]
fn truck_winter_accessories_reference_case() {
    // MODEL.md §8: 6540 s from 07:00 on 15 January, daylight 08:00–16:30.
    let (e, mean) = truck_winter_accessories(6540);
    let expected = [0.409, 0.454, 0.211, 0.423, 1.363];
    for (got, want) in e.iter().zip(expected) {
        assert!((got - want).abs() / want < 0.01, "{got} vs {want}");
    }
    let total: f64 = e.iter().sum();
    assert!((total - 2.859).abs() / 2.859 < 0.01, "total {total}");
    assert!((mean - -1.29).abs() < 1.0, "mean ambient {mean}");
    // The day/night scaling of the source: by night 1.00 h, by day 0.82 h → 0.7752.
    assert!((e[2] / (0.15 * 6540.0 / 3600.0) - 0.7752).abs() < 1e-3);
}
