//! Tire rolling resistance with temperature and the tire's thermal lag
//! (MODEL.md §2).

use serde::{Deserialize, Serialize};
use std::f64::consts::E;

/// Road surface: selects the warm rolling-resistance coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Surface {
    /// Asphalt (default).
    #[default]
    Asphalt,
    /// Concrete.
    Concrete,
    /// Cobblestone.
    Cobblestone,
    /// Unpaved road.
    Unpaved,
}

impl Surface {
    /// All surfaces, for listings and error messages.
    pub const ALL: [Surface; 4] = [
        Surface::Asphalt,
        Surface::Concrete,
        Surface::Cobblestone,
        Surface::Unpaved,
    ];

    /// The surface's name as in specs.
    pub fn name(self) -> &'static str {
        match self {
            Surface::Asphalt => "asphalt",
            Surface::Concrete => "concrete",
            Surface::Cobblestone => "cobblestone",
            Surface::Unpaved => "unpaved",
        }
    }
}

impl std::str::FromStr for Surface {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Surface::ALL
            .into_iter()
            .find(|x| x.name() == s)
            .ok_or_else(|| {
                format!("unknown surface '{s}' (allowed: asphalt, concrete, cobblestone, unpaved)")
            })
    }
}

/// Shape of the cold-tire excess, normalised to 1 at 0 °C and 0 at `T_r`:
/// `(e^{(T_r−T)/T_r} − 1)/(e − 1)`.
///
/// **Decision (MODEL.md §2):** the source's printed formula returns the cold
/// value at `T_r`; this normalisation keeps its exponential shape with the
/// warm value at `T_r` and the cold value at 0 °C.
#[inline]
pub fn cold_shape(temp_c: f64, t_ref_c: f64) -> f64 {
    if temp_c >= t_ref_c {
        0.0
    } else {
        // `math::exp`: within an ulp of libm, cheaper near 0 (a warm tire).
        (super::math::exp((t_ref_c - temp_c) / t_ref_c) - 1.0) * (1.0 / (E - 1.0))
    }
}

/// Cold factor `k_cold = C_cold / C_warm` derived from the reported drop of
/// C_r by `drop_frac` while the tire warms from `from_c` to `t_ref_c`
/// (the source: about 45 % from 10 °C to 60 °C on a 200 km truck trip):
/// `k_cold = 1 + (1/(1 − drop) − 1)/shape(from_c)`.
pub fn cold_factor(drop_frac: f64, from_c: f64, t_ref_c: f64) -> f64 {
    1.0 + (1.0 / (1.0 - drop_frac) - 1.0) / cold_shape(from_c, t_ref_c)
}

/// Rolling resistance coefficient at tire temperature `temp_c`:
/// `C_warm + (C_cold − C_warm)·shape(T)`.
#[inline]
pub fn rolling_coefficient(c_warm: f64, k_cold: f64, temp_c: f64, t_ref_c: f64) -> f64 {
    c_warm + (k_cold - 1.0) * c_warm * cold_shape(temp_c, t_ref_c)
}

/// The 2021 model's tire temperature, a first-order lag in time since
/// departure: `T(t) = (T_end − T(0))·(1 − e^{−t/t0}) + T(0)`.
#[inline]
pub fn paper_tire_temperature_c(
    t_since_departure_s: f64,
    t_start_c: f64,
    t_end_c: f64,
    tau_s: f64,
) -> f64 {
    (t_end_c - t_start_c) * (1.0 - (-t_since_departure_s / tau_s).exp()) + t_start_c
}

/// **Extension:** one step of the state-based lag
/// `dT/dt = (T_amb + ΔT_run − T)/t0` while moving, `(T_amb − T)/t0` while
/// stopped, integrated exactly over the step (`decay = e^{−dt/t0}`).
#[inline]
pub fn weather_tire_step_c(
    temp_c: f64,
    ambient_c: f64,
    running_rise_k: f64,
    moving: bool,
    decay: f64,
) -> f64 {
    let target = if moving {
        ambient_c + running_rise_k
    } else {
        ambient_c
    };
    target + (temp_c - target) * decay
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn cold_factor_from_the_45_percent_drop() {
        let k = cold_factor(0.45, 10.0, 60.0);
        // MODEL.md: k_cold = 1 + (1/0.55 − 1)/((e^{5/6} − 1)/(e − 1)) ≈ 2.08
        let expected = 1.0 + (1.0 / 0.55 - 1.0) / (((5.0_f64 / 6.0).exp() - 1.0) / (E - 1.0));
        assert_relative_eq!(k, expected, epsilon = 1e-12);
        assert_relative_eq!(k, 2.08, epsilon = 0.01);
        // C_r at 60 °C is 45 % below C_r at 10 °C
        let c10 = rolling_coefficient(0.010, k, 10.0, 60.0);
        let c60 = rolling_coefficient(0.010, k, 60.0, 60.0);
        assert_relative_eq!(1.0 - c60 / c10, 0.45, epsilon = 1e-12);
    }

    #[test]
    fn rolling_coefficient_at_0_10_60_c() {
        let k = cold_factor(0.45, 10.0, 60.0);
        assert_relative_eq!(
            rolling_coefficient(0.012, k, 0.0, 60.0),
            0.012 * k,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            rolling_coefficient(0.012, k, 10.0, 60.0),
            0.012 / 0.55,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            rolling_coefficient(0.012, k, 60.0, 60.0),
            0.012,
            epsilon = 1e-15
        );
        assert_relative_eq!(
            rolling_coefficient(0.012, k, 80.0, 60.0),
            0.012,
            epsilon = 1e-15
        );
        // colder is never easier
        assert!(
            rolling_coefficient(0.012, k, -10.0, 60.0) > rolling_coefficient(0.012, k, 0.0, 60.0)
        );
    }

    #[test]
    fn tire_temperature_after_one_time_constant() {
        // from −1 °C toward 60 °C: after 800 s, 1 − 1/e of the way
        let t = paper_tire_temperature_c(800.0, -1.0, 60.0, 800.0);
        assert_relative_eq!(t, -1.0 + 61.0 * (1.0 - (-1.0_f64).exp()), epsilon = 1e-12);
        assert_relative_eq!(t, 37.559, epsilon = 1e-3);
        assert_relative_eq!(
            paper_tire_temperature_c(0.0, 5.0, 60.0, 800.0),
            5.0,
            epsilon = 1e-15
        );
    }

    #[test]
    fn weather_lag_matches_closed_form() {
        let decay = (-1.0_f64 / 800.0).exp();
        let mut t = 0.0;
        for _ in 0..800 {
            t = weather_tire_step_c(t, 10.0, 50.0, true, decay);
        }
        assert_relative_eq!(
            t,
            paper_tire_temperature_c(800.0, 0.0, 60.0, 800.0),
            epsilon = 1e-9
        );
        // standing still it relaxes toward ambient
        let cooled = weather_tire_step_c(40.0, 10.0, 50.0, false, decay);
        assert!(cooled < 40.0 && cooled > 10.0);
    }
}
