//! The GHG reference checks of MODEL.md §13.8 and the invariants of §13.5.
//!
//! Printed figures are rounded: each is compared within half a unit of its
//! last printed digit (§13.8), except the two entries that sit on a
//! rounding edge (1.1125 and 0.795), compared within 1e-4.

use super::*;
use approx::assert_abs_diff_eq;
use proptest::prelude::*;

const KWH: f64 = 3.6e6;

fn factors(year: f64) -> GhgFactors {
    GhgFactors::at(&GhgSpec::model(), year).unwrap()
}

/// η_ch of the §7 battery.
const ETA_CH: f64 = 0.95;

fn bev(p: Pathway, f: &GhgFactors, stored_kwh: f64) -> Emissions {
    trip_emissions(
        f,
        p,
        TripEnergy::Battery {
            stored_j: stored_kwh * KWH,
            eta_charge: ETA_CH,
        },
    )
}

#[test]
fn one_kwh_stored_at_the_wall_and_in_grams() {
    let f = factors(2020.0);
    let e = bev(Pathway::Grid, &f, 1.0);
    // 1/(0.95 · 0.95) = 1.10803 kWh at the wall.
    assert_abs_diff_eq!(e.grid_j / KWH, 1.108, epsilon = 5e-4);
    assert_abs_diff_eq!(e.wtt_g, 405.5, epsilon = 0.05);
    assert_eq!(e.ttw_g, 0.0);
    // UBA's 2023 estimate, 380 g/kWh.
    let mut s = GhgSpec::model();
    s.set("grid_g_per_kwh.2020", 380.0).unwrap();
    let e = bev(Pathway::Grid, &GhgFactors::at(&s, 2020.0).unwrap(), 1.0);
    assert_abs_diff_eq!(e.wtt_g, 421.1, epsilon = 0.05);
}

#[test]
fn big_truck_example_of_section_13_5() {
    // 144.0 kWh/100 km on the long haul → 1.440 × 405.5 = 584 g/km WTW.
    let p = GhgParams {
        preset: "default",
        factors: factors(2020.0),
        pathway: Pathway::Grid,
    };
    let s = p.summarize(
        TripEnergy::Battery {
            stored_j: 144.0 * KWH,
            eta_charge: ETA_CH,
        },
        100.0,
        7025.0,
    );
    assert_abs_diff_eq!(s.ghg_wtw_g_per_km, 584.0, epsilon = 0.5);
    assert_abs_diff_eq!(s.grid_kwh_per_100km, 144.0 / 0.9025, epsilon = 1e-9);
    assert_abs_diff_eq!(
        s.ghg_wtw_g_per_tkm,
        s.ghg_wtw_g_per_km / 7.025,
        epsilon = 1e-9
    );
    assert_eq!((s.ghg_preset, s.ghg_pathway), ("default", "grid"));
}

/// The pathway table of MODEL.md §13.5: (year, grid g/kWh stored, renewable,
/// grey kg/kg, grid electrolysis, green, fossil TTW, fossil WTT, bio TTW, bio WTT).
const TABLE: [(f64, [f64; 9]); 4] = [
    (
        1990.0,
        [
            846.5, 16.6, 12.81, 44.31, 0.870, 2.757, 0.848, 0.0135, 1.337,
        ],
    ),
    (
        2020.0,
        [
            405.5, 16.6, 11.61, 21.23, 0.870, 2.757, 0.729, 0.0135, 1.218,
        ],
    ),
    (
        2030.0,
        [166.2, 16.6, 10.97, 7.95, 0.795, 2.757, 0.664, 0.0135, 1.153],
    ),
    (
        2050.0,
        [
            16.6, 16.6, 10.56, 0.795, 0.795, 2.757, 0.624, 0.0135, 1.1125,
        ],
    ),
];

/// Half a unit of the last printed digit of `x` as printed in the table
/// (the two rounding-edge entries: 1e-4).
fn tolerance(printed: &str) -> f64 {
    if printed == "1.1125" || printed == "0.795" {
        return 1e-4;
    }
    let decimals = printed.split('.').nth(1).map_or(0, str::len);
    0.5 * 10f64.powi(-(decimals as i32))
}

#[test]
fn every_entry_of_the_pathway_table() {
    // The entries as printed (for their number of digits).
    let printed: [[&str; 9]; 4] = [
        [
            "846.5", "16.6", "12.81", "44.31", "0.870", "2.757", "0.848", "0.0135", "1.337",
        ],
        [
            "405.5", "16.6", "11.61", "21.23", "0.870", "2.757", "0.729", "0.0135", "1.218",
        ],
        [
            "166.2", "16.6", "10.97", "7.95", "0.795", "2.757", "0.664", "0.0135", "1.153",
        ],
        // 2050 grid electrolysis, printed 0.80, is 53 × 15 g = 0.795 kg/kg,
        // the rounding edge §13.8 names: compared as 0.7950 ± 1e-4.
        [
            "16.6", "16.6", "10.56", "0.795", "0.795", "2.757", "0.624", "0.0135", "1.1125",
        ],
    ];
    for ((year, want), shown) in TABLE.iter().zip(printed) {
        let f = factors(*year);
        let got = [
            bev(Pathway::Grid, &f, 1.0).wtt_g,
            bev(Pathway::Renewable, &f, 1.0).wtt_g,
            f.hydrogen_wtt_g_per_kg(Pathway::Grey, LHV_H2_J_PER_KG) / 1e3,
            f.hydrogen_wtt_g_per_kg(Pathway::GridElectrolysis, LHV_H2_J_PER_KG) / 1e3,
            f.hydrogen_wtt_g_per_kg(Pathway::Green, LHV_H2_J_PER_KG) / 1e3,
            f.methane_ttw_g_per_kg(0.0) / 1e3,
            f.methane_wtt_g_per_kg(0.0, LHV_CNG_J_PER_KG) / 1e3,
            f.methane_ttw_g_per_kg(1.0) / 1e3,
            f.methane_wtt_g_per_kg(1.0, LHV_CNG_J_PER_KG) / 1e3,
        ];
        for ((g, w), s) in got.iter().zip(want).zip(shown) {
            assert!(
                (g - w).abs() <= tolerance(s),
                "{year}: got {g}, table {s} (± {})",
                tolerance(s)
            );
        }
        // The trip equations give the same per kg.
        let m = trip_emissions(
            &f,
            Pathway::Bio,
            TripEnergy::Methane {
                cng_kg: 2.0,
                lhv_j_per_kg: LHV_CNG_J_PER_KG,
            },
        );
        assert_abs_diff_eq!(m.ttw_g, 2.0 * f.methane_ttw_g_per_kg(1.0), epsilon = 1e-9);
        let h = trip_emissions(
            &f,
            Pathway::Green,
            TripEnergy::Hydrogen {
                h2_kg: 2.0,
                lhv_j_per_kg: LHV_H2_J_PER_KG,
            },
        );
        assert_abs_diff_eq!(h.wtt_g, 2.0 * want[4] * 1e3, epsilon = 2e3 * 1e-4);
        assert_eq!(h.ttw_g, 0.0);
    }
}

#[test]
fn years_between_the_table_are_linear_and_outside_held() {
    let f = factors(2025.0);
    assert_abs_diff_eq!(f.grid_g_per_j * KWH, (366.0 + 150.0) / 2.0, epsilon = 1e-9);
    assert_abs_diff_eq!(f.electrolysis_j_per_kg / KWH, 52.5, epsilon = 1e-9);
    assert_abs_diff_eq!(factors(1980.0).grid_g_per_j * KWH, 764.0, epsilon = 1e-9);
    assert_abs_diff_eq!(factors(2060.0).grid_g_per_j * KWH, 15.0, epsilon = 1e-9);
    // A year added by an override is a new node of the table.
    let mut s = GhgSpec::model();
    s.set("grid_g_per_kwh.2025", 300.0).unwrap();
    let at = |y| GhgFactors::at(&s, y).unwrap().grid_g_per_j * KWH;
    assert_abs_diff_eq!(at(2025.0), 300.0, epsilon = 1e-9);
    assert_abs_diff_eq!(at(2022.5), 333.0, epsilon = 1e-9);
    assert_abs_diff_eq!(at(2030.0), 150.0, epsilon = 1e-9);
}

#[test]
fn natural_gas_basis() {
    let f = factors(2020.0);
    // 44.01/16.043 kg/kg at 50 MJ/kg = 54.87 g/MJ.
    assert_abs_diff_eq!(f.ng_co2_g_per_kg / 50.0, 54.87, epsilon = 0.005);
    assert_abs_diff_eq!(f.ng_co2_g_per_kg, 2743.25, epsilon = 0.005);
    let mut s = GhgSpec::model();
    s.ng_basis = NgBasis::Ipcc2006;
    let g = GhgFactors::at(&s, 2020.0).unwrap();
    assert_abs_diff_eq!(g.ng_co2_g_per_kg / 50.0, 56.1, epsilon = 1e-12);
    // Grey hydrogen: (119.96/0.74)·(56.1 + 10) g + 3·366 g.
    assert_abs_diff_eq!(
        g.hydrogen_wtt_g_per_kg(Pathway::Grey, LHV_H2_J_PER_KG),
        119.96 / 0.74 * 66.1 + 1098.0,
        epsilon = 1e-6
    );
}

#[test]
fn biomethane_removes_combustion_co2_and_keeps_the_slip() {
    for basis in NgBasis::ALL {
        let mut s = GhgSpec::model();
        s.ng_basis = basis;
        let f = GhgFactors::at(&s, 2020.0).unwrap();
        // b = 1: only the slip, at GWP 27.0: 0.0005 · 27.0 kg/kg.
        assert_abs_diff_eq!(
            f.methane_ttw_g_per_kg(1.0),
            0.0005 * 27.0 * 1e3,
            epsilon = 1e-12
        );
        // Blend at share 1 is bio; at 0 it is fossil.
        let mut s1 = s.clone();
        s1.biomethane_share = 1.0;
        let f1 = GhgFactors::at(&s1, 2020.0).unwrap();
        let kg = TripEnergy::Methane {
            cng_kg: 1.0,
            lhv_j_per_kg: LHV_CNG_J_PER_KG,
        };
        assert_eq!(
            trip_emissions(&f1, Pathway::Blend, kg),
            trip_emissions(&f1, Pathway::Bio, kg)
        );
        assert_eq!(
            trip_emissions(&f, Pathway::Blend, kg),
            trip_emissions(&f, Pathway::Fossil, kg)
        );
    }
}

/// Every factor set to zero (efficiencies stay; they are not emission factors).
fn all_zero() -> GhgSpec {
    let mut s = GhgSpec::model();
    for name in SCALAR_FACTORS {
        if !name.ends_with("_efficiency") {
            s.set(name, 0.0).unwrap();
        }
    }
    for t in YEAR_TABLES {
        for y in [1990, 2020, 2030, 2050] {
            s.set(&format!("{t}.{y}"), 0.0).unwrap();
        }
    }
    s
}

fn energies() -> [TripEnergy; 3] {
    [
        TripEnergy::Battery {
            stored_j: 20.0 * KWH,
            eta_charge: ETA_CH,
        },
        TripEnergy::Hydrogen {
            h2_kg: 1.3,
            lhv_j_per_kg: LHV_H2_J_PER_KG,
        },
        TripEnergy::Methane {
            cng_kg: 25.0,
            lhv_j_per_kg: LHV_CNG_J_PER_KG,
        },
    ]
}

/// MODEL.md §13.8's "all factors 0 → 0": every emission factor, energy
/// and GWP at zero leaves nothing but the carbon of fossil methane itself.
#[test]
fn all_factors_zero_give_zero() {
    let f = GhgFactors::at(&all_zero(), 2020.0).unwrap();
    for p in Pathway::ALL {
        for e in energies() {
            if e.carrier() != p.carrier() {
                continue;
            }
            let m = trip_emissions(&f, p, e);
            // What remains is chemistry, not a factor: the combustion CO₂
            // of fossil methane (f_CO2, the natural-gas basis), burnt in
            // the engine or as the SMR feed of grey hydrogen.
            let (ttw, wtt) = match (p, e) {
                (Pathway::Fossil | Pathway::Blend, TripEnergy::Methane { cng_kg, .. }) => {
                    (cng_kg * METHANE_CO2_G_PER_KG, 0.0)
                }
                (Pathway::Grey, TripEnergy::Hydrogen { h2_kg, .. }) => (
                    0.0,
                    h2_kg * LHV_H2_J_PER_KG / 0.74 * METHANE_CO2_G_PER_KG / LHV_CNG_J_PER_KG,
                ),
                _ => (0.0, 0.0),
            };
            assert_eq!(m.ttw_g, ttw, "{p:?}");
            assert_abs_diff_eq!(m.wtt_g, wtt, epsilon = 1e-9 * wtt.max(1.0));
        }
    }
}

#[test]
fn wtw_is_ttw_plus_wtt_exactly() {
    let p = GhgParams {
        preset: "default",
        factors: factors(2030.0),
        pathway: Pathway::Fossil,
    };
    for km in [0.0, 1.0, 77.51, 108.191] {
        let s = p.summarize(
            TripEnergy::Methane {
                cng_kg: 21.96,
                lhv_j_per_kg: LHV_CNG_J_PER_KG,
            },
            km,
            7025.0,
        );
        assert_eq!(s.ghg_wtw_g_per_km, s.ghg_ttw_g_per_km + s.ghg_wtt_g_per_km);
        assert!(s.grid_kwh_per_100km.is_nan());
    }
    let no_payload = p.summarize(
        TripEnergy::Methane {
            cng_kg: 1.0,
            lhv_j_per_kg: LHV_CNG_J_PER_KG,
        },
        10.0,
        0.0,
    );
    assert!(no_payload.ghg_wtw_g_per_tkm.is_nan());
    assert_eq!(
        no_payload, no_payload,
        "NaN fields compare equal bit for bit"
    );
}

/// The WTW of every energy and pathway with factor `path` set to `x`
/// (efficiencies: to `1/x`, in which they are linear).
fn wtw_with(path: &str, x: f64, year: f64) -> Vec<f64> {
    let mut s = GhgSpec::model();
    let v = if path.ends_with("_efficiency") {
        1.0 / x
    } else {
        x
    };
    s.set(path, v).unwrap();
    let f = GhgFactors::at(&s, year).unwrap();
    let mut out = Vec::new();
    for p in Pathway::ALL {
        for e in energies() {
            if e.carrier() == p.carrier() {
                out.push(trip_emissions(&f, p, e).wtw_g());
            }
        }
    }
    out
}

fn affine_paths() -> Vec<String> {
    factor_paths()
}

proptest! {
    /// WTW is affine in every factor (efficiencies in their inverse): at a
    /// convex combination of two values it is the same combination of the
    /// two WTWs.
    #[test]
    fn wtw_is_linear_in_each_factor(
        which in 0usize..64,
        a in 0.0f64..1.0,
        b in 0.0f64..1.0,
        lambda in 0.0f64..=1.0,
        year in 1990.0f64..2050.0,
    ) {
        let paths = affine_paths();
        let path = &paths[which % paths.len()];
        // Values in each factor's valid range: shares in [0, 1],
        // inverse efficiencies in [1, 2], the rest in [0, 1000].
        let scale = |u: f64| {
            if path.ends_with("_efficiency") {
                1.0 + u
            } else if path.ends_with("_kg_per_kg") || path == "biomethane_share" {
                u
            } else {
                1000.0 * u
            }
        };
        let (xa, xb) = (scale(a), scale(b));
        let xm = lambda * xa + (1.0 - lambda) * xb;
        let (wa, wb, wm) = (wtw_with(path, xa, year), wtw_with(path, xb, year), wtw_with(path, xm, year));
        for ((ya, yb), ym) in wa.iter().zip(&wb).zip(&wm) {
            let want = lambda * ya + (1.0 - lambda) * yb;
            prop_assert!((ym - want).abs() <= 1e-9 * want.abs().max(1.0), "{path}: {ym} vs {want}");
        }
    }
}

#[test]
fn presets_are_valid_and_named() {
    for name in PRESET_NAMES {
        let s = GhgSpec::preset(name).unwrap();
        s.validate().unwrap();
    }
    assert!(GhgSpec::preset("nope").is_none());
    let hi = GhgSpec::preset("range_high").unwrap();
    assert_eq!(hi.grid_g_per_kwh.0[&2030], 250.0);
    assert_eq!(hi.methane_leakage_kg_per_kg, 0.093);
    assert_eq!(GhgSpec::preset("default").unwrap(), GhgSpec::model());
}

#[test]
fn bad_factors_are_refused_with_their_path() {
    let cases: [(&str, f64, &str); 5] = [
        ("ng_upstream_g_per_mj", -1.0, ">= 0"),
        ("biomethane_share", 1.5, "0 <= x <= 1"),
        ("methane_slip_kg_per_kg", -0.1, "0 <= x <= 1"),
        ("smr_efficiency", 0.0, "0 < x <= 1"),
        ("grid_g_per_kwh.2030", -5.0, ">= 0"),
    ];
    for (path, v, allowed) in cases {
        let mut s = GhgSpec::model();
        s.set(path, v).unwrap();
        let e = GhgFactors::at(&s, 2020.0).unwrap_err();
        assert_eq!(e.field, format!("ghg.{path}"));
        assert!(e.allowed.starts_with(allowed), "{e}");
    }
    let mut s = GhgSpec::model();
    for bad in [
        "nope",
        "grid_g_per_kwh",
        "grid_g_per_kwh.20x0",
        "grid_g_per_kwh.3000",
    ] {
        let e = s.set(bad, 1.0).unwrap_err();
        assert!(
            e.contains("unknown GHG factor") && e.contains("smr_efficiency"),
            "{e}"
        );
        assert!(!is_factor_path(bad));
    }
    assert!(is_factor_path("electrolysis_kwh_per_kg.2040"));
    assert!(is_factor_path("charger_efficiency"));
}

#[test]
fn pathways_check_their_carrier() {
    assert_eq!(
        Pathway::for_carrier(None, Carrier::Hydrogen).unwrap(),
        Pathway::Grey
    );
    assert_eq!(
        Pathway::for_carrier(Some(Pathway::Bio), Carrier::Methane).unwrap(),
        Pathway::Bio
    );
    let e = Pathway::for_carrier(Some(Pathway::Grey), Carrier::Electricity).unwrap_err();
    assert_eq!(e.field, "ghg_pathway");
    assert!(e.allowed.ends_with("grid, renewable"), "{e}");
    for (p, n) in Pathway::ALL.iter().zip(Pathway::NAMES) {
        assert_eq!(p.name(), n);
    }
    for (b, n) in NgBasis::ALL.iter().zip(NgBasis::NAMES) {
        assert_eq!(b.name(), n);
    }
}
