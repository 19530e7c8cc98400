//! Road-load forces (MODEL.md §2): air drag with altitude-dependent density,
//! rolling resistance, gravity along the grade and inertia.
//!
//! All functions are pure and cheap; they are called once per simulated step.

use super::G_MPS2;

/// Sea-level air density of the international standard atmosphere, kg/m³.
pub const RHO0_KGPM3: f64 = 1.225;

/// Air density at absolute altitude `altitude_m` (international altitude
/// formula, MODEL.md §2): `ρ(h) = ρ0·(1 − 2.256e-5·h)^5.255`.
///
/// Note on the physics: `(1 − 2.256e-5·h)^5.255` is the barometric *pressure*
/// ratio; the standard atmosphere's density ratio has exponent 4.256 because
/// it also cools the air with altitude. MODEL.md's formula is therefore the
/// density of air at altitude pressure and a fixed 15 °C, which is exactly
/// what "ignoring the temperature influence" means, and with
/// `uses_temperature` the ideal-gas factor at the real ambient temperature
/// makes it the physically complete `ρ = p(h)/(R·T)`. Kept as specified.
///
/// With `uses_temperature` the ideal-gas correction `288.15 K / (T + 273.15 K)`
/// at `ambient_c` is applied (option `air_density_uses_temperature`, off in the
/// 2021 model).
#[inline]
pub fn air_density_kgpm3(altitude_m: f64, ambient_c: f64, uses_temperature: bool) -> f64 {
    let base = RHO0_KGPM3
        * (1.0 - ALTITUDE_COEFF_PER_M * altitude_m)
            .max(0.0)
            .powf(ALTITUDE_EXPONENT);
    if uses_temperature {
        base * 288.15 / (ambient_c + 273.15)
    } else {
        base
    }
}

/// Exponent of the altitude formula.
const ALTITUDE_EXPONENT: f64 = 5.255;
/// Its coefficient, 1/m.
const ALTITUDE_COEFF_PER_M: f64 = 2.256e-5;

/// Binomial coefficients `C(5.255, k)`, k = 0..=8, for [`DensityNear`].
const DENSITY_SERIES: [f64; 9] = {
    let mut c = [1.0; 9];
    let mut k = 1;
    while k < 9 {
        c[k] = c[k - 1] * (ALTITUDE_EXPONENT - (k - 1) as f64) / k as f64;
        k += 1;
    }
    c
};

/// [`air_density_kgpm3`] without the temperature correction, for altitudes
/// near a reference altitude (a route's base altitude), without a library
/// `pow` per call: with `x = 1 − 2.256e-5·h = x_ref·(1 + δ)`,
/// `x^5.255 = x_ref^5.255·(1 + δ)^5.255`, and for `|δ| <= 1/64` (±690 m at
/// sea level) the binomial series to `δ^8` leaves a truncation below
/// `|C(5.255, 9)|·δ^9 < 1e-19` relative, and the result agrees with
/// `air_density_kgpm3` to rounding (about 1e-15 relative, most of it that
/// function's own rounding of `x`). Farther away it is `air_density_kgpm3`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DensityNear {
    h_ref: f64,
    /// `dδ/dh`, 1/m.
    d_per_m: f64,
    rho_ref: f64,
}

impl DensityNear {
    /// Around absolute altitude `h_ref_m`, m.
    pub fn new(h_ref_m: f64) -> Self {
        let x_ref = (1.0 - ALTITUDE_COEFF_PER_M * h_ref_m).max(0.0);
        Self {
            h_ref: h_ref_m,
            d_per_m: -ALTITUDE_COEFF_PER_M / x_ref,
            rho_ref: air_density_kgpm3(h_ref_m, 15.0, false),
        }
    }

    /// Air density at absolute altitude `altitude_m`, kg/m³ (no temperature correction).
    #[inline]
    pub fn at(&self, altitude_m: f64) -> f64 {
        let d = (altitude_m - self.h_ref) * self.d_per_m;
        // Written so that NaN takes the library path too.
        if d.abs() > 1.0 / 64.0 || d.is_nan() {
            return far_density_kgpm3(altitude_m);
        }
        let c = &DENSITY_SERIES;
        let d2 = d * d;
        let d4 = d2 * d2;
        let lo = (c[1] + c[2] * d) + (c[3] + c[4] * d) * d2;
        let hi = (c[5] + c[6] * d) + (c[7] + c[8] * d) * d2;
        self.rho_ref + self.rho_ref * (d * (lo + hi * d4))
    }
}

/// [`DensityNear::at`] far from its reference: the library `pow`, out of
/// line. (Inlined, LLVM treats `pow` as free of side effects and hoisted it
/// out of its branch in the trace-miss search, computing it on every
/// search of a flat route, where it is never needed.)
#[cold]
#[inline(never)]
fn far_density_kgpm3(altitude_m: f64) -> f64 {
    air_density_kgpm3(altitude_m, 15.0, false)
}

/// Aerodynamic drag, N: `½·c_w·A·ρ·v_air·|v_air|` with the air speed
/// `v_air = v + head wind` (a tail wind is a negative head wind), so that a
/// strong tail wind pushes the vehicle.
#[inline]
pub fn drag_force_n(
    drag_coefficient: f64,
    frontal_area_m2: f64,
    rho_kgpm3: f64,
    speed_mps: f64,
    head_wind_mps: f64,
) -> f64 {
    let v_air = speed_mps + head_wind_mps;
    0.5 * drag_coefficient * frontal_area_m2 * rho_kgpm3 * v_air * v_air.abs()
}

/// Rolling resistance, N: `C_r·m·g·cos α`.
#[inline]
pub fn rolling_force_n(c_r: f64, mass_kg: f64, cos_alpha: f64) -> f64 {
    c_r * mass_kg * G_MPS2 * cos_alpha
}

/// Gravity along the road, N: `m·g·sin α` (positive uphill).
#[inline]
pub fn grade_force_n(mass_kg: f64, sin_alpha: f64) -> f64 {
    mass_kg * G_MPS2 * sin_alpha
}

/// Inertia, N: `m·f_rot·a` with the rotating-mass factor `f_rot`.
#[inline]
pub fn inertia_force_n(mass_kg: f64, rotating_mass_factor: f64, accel_mps2: f64) -> f64 {
    mass_kg * rotating_mass_factor * accel_mps2
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn air_density_at_reference_altitudes() {
        assert_relative_eq!(air_density_kgpm3(0.0, 15.0, false), 1.225, epsilon = 1e-12);
        // hand: 1.225·(1 − 0.009024)^5.255 = 1.225·0.953469…
        let h400 = 1.225 * (1.0_f64 - 0.009024).powf(5.255);
        assert_relative_eq!(air_density_kgpm3(400.0, 15.0, false), h400, epsilon = 1e-12);
        assert_relative_eq!(h400, 1.1680, epsilon = 2e-4);
        assert_relative_eq!(
            air_density_kgpm3(1000.0, 15.0, false),
            1.0866,
            epsilon = 1e-4
        );
        // ideal gas correction at 15 °C is exactly 1, at -15 °C 288.15/258.15
        assert_relative_eq!(air_density_kgpm3(0.0, 15.0, true), 1.225, epsilon = 1e-12);
        assert_relative_eq!(
            air_density_kgpm3(0.0, -15.0, true),
            1.225 * 288.15 / 258.15,
            epsilon = 1e-12
        );
    }

    #[test]
    fn density_near_matches_the_altitude_formula() {
        for h_ref in [-400.0, 0.0, 400.0, 2500.0] {
            let near = DensityNear::new(h_ref);
            let mut h = h_ref - 1200.0;
            while h < h_ref + 1200.0 {
                let (got, want) = (near.at(h), air_density_kgpm3(h, 15.0, false));
                // Rounding only: the reference rounds `1 − 2.256e-5·h` to half an
                // ulp, which the 5.255th power amplifies to ~6e-16.
                assert!(
                    (got - want).abs() <= 1.5e-15 * want,
                    "{h_ref} {h}: {got} {want}"
                );
                h += 0.37;
            }
            assert_eq!(near.at(h_ref), air_density_kgpm3(h_ref, 15.0, false));
        }
    }

    #[test]
    fn drag_and_rolling_by_hand() {
        // small car at 100 km/h, sea level: 0.5·0.2·2.2·1.225·27.78² = 207.9 N
        let v = 100.0 / 3.6;
        assert_relative_eq!(
            drag_force_n(0.2, 2.2, 1.225, v, 0.0),
            0.5 * 0.2 * 2.2 * 1.225 * v * v,
            epsilon = 1e-9
        );
        assert_relative_eq!(
            drag_force_n(0.2, 2.2, 1.225, v, 0.0),
            207.95,
            epsilon = 0.01
        );
        // head wind raises, tail wind faster than the car reverses the sign
        assert!(drag_force_n(0.2, 2.2, 1.225, v, 5.0) > drag_force_n(0.2, 2.2, 1.225, v, 0.0));
        assert!(drag_force_n(0.2, 2.2, 1.225, 2.0, -5.0) < 0.0);
        // rolling: 0.012·1610.5·9.81 = 189.59 N on the flat
        assert_relative_eq!(
            rolling_force_n(0.012, 1610.5, 1.0),
            189.5887,
            epsilon = 1e-3
        );
        assert_relative_eq!(grade_force_n(1000.0, 0.03), 294.3, epsilon = 1e-9);
        assert_relative_eq!(inertia_force_n(1000.0, 1.05, 2.0), 2100.0, epsilon = 1e-9);
    }
}
