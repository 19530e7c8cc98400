//! The `certification` bench: what a heavy truck's CO₂ certificate would
//! say. Trucks are not type-approved on NEDC or WLTC; their certification
//! (VECTO, Regulation (EU) 2017/2400) simulates the vehicle over its
//! missions at a reference payload. This bench runs a VECTO mission on its
//! own road profile (terrain `mission`, whatever the spec's terrain) at the
//! mission's reference payload, 25 °C (ambient, battery), warm tires (VECTO
//! takes the declared rolling resistance), no battery heating, no
//! extensions, and the accessories at constant mission averages, so that a
//! truck's real-world gap is measured against it. Pure.

use crate::cycles::CycleSpec;
use crate::model::accessories::AccessoryParams;
use crate::model::vehicle::Vehicle;
use crate::model::ParamError;

/// Ambient and battery temperature of the certification bench, °C.
pub const CERTIFICATION_AMBIENT_C: f64 = 25.0;

/// VECTO's reference payloads of vehicle group 5 (4x2 tractor with
/// semitrailer, the class of the big truck), kg, by mission cycle
/// (MODEL.md §13.2). VECTO declares no group-5 urban-delivery mission, so
/// `vecto_urban_delivery` has none.
pub const REFERENCE_PAYLOADS_KG: [(&str, f64); 2] = [
    ("vecto_long_haul", 19_300.0),
    ("vecto_regional_delivery", 12_900.0),
];

/// The constant accessory loads of the bench, kW, on the lines of §8
/// (**Decision**): VECTO's group-5 long-haul averages that MODEL.md §13.2
/// names, 1.2 kW electric system (carried on the instruments line: the
/// vehicle's electric consumers), 350 W HVAC (the air-conditioning line)
/// and 600 W steering pump; MODEL.md gives no figure for the pneumatics, so
/// the vehicle's own air-compressor rating stands for them (the big truck:
/// 1.0 kW). The same averages serve the regional mission: MODEL.md gives
/// only the long-haul ones (VECTO's own tables give the regional mission
/// 200 W HVAC and 540 W steering, and its electric and pneumatic averages
/// were not at hand).
pub fn mission_accessories(vehicle: &AccessoryParams) -> AccessoryParams {
    AccessoryParams {
        air_conditioning_kw: 0.35,
        seat_heating_kw: 0.0,
        instruments_kw: 1.2,
        lighting_kw: 0.0,
        servo_steering_kw: 0.6,
        air_compressor_kw: vehicle.air_compressor_kw,
        constant: true,
        bench_base_load_kw: None,
        calibration_kw: 0.0,
    }
}

/// The reference payload of the mission that `spec` drives, kg: every part
/// of the cycle must be one and the same VECTO mission with a reference
/// payload (`3*vecto_regional_delivery` is fine).
pub fn reference_payload_kg(spec: &CycleSpec) -> Result<f64, ParamError> {
    let known = || {
        REFERENCE_PAYLOADS_KG
            .iter()
            .map(|(n, kg)| format!("{n} ({kg} kg)"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut payload = None;
    for part in spec.parts() {
        let found = match part {
            CycleSpec::Builtin(name) => REFERENCE_PAYLOADS_KG
                .iter()
                .find(|(n, _)| n == name)
                .map(|&(_, kg)| kg),
            _ => None,
        };
        match (found, payload) {
            (Some(kg), None) => payload = Some(kg),
            (Some(kg), Some(p)) if kg == p => {}
            _ => {
                return Err(ParamError::new(
                    "conditions",
                    "certification",
                    format!(
                        "a cycle made of one VECTO mission with a reference payload: {} \
                         (the cycle {spec} is not)",
                        known()
                    ),
                ))
            }
        }
    }
    payload.ok_or_else(|| ParamError::new("conditions", "certification", known()))
}

/// The error of the certification bench without a mission to drive.
pub(super) fn no_mission() -> ParamError {
    ParamError::new(
        "conditions",
        "certification",
        "a cycle made of one VECTO mission with a reference payload",
    )
}

/// `v` as the bench runs it: the mission's reference payload (checked
/// against the vehicle's gross mass limit; it replaces any payload the
/// vehicle file or a sweep gave) and the constant accessory averages.
pub fn bench_vehicle(v: Vehicle, spec: &CycleSpec) -> Result<Vehicle, ParamError> {
    let payload = reference_payload_kg(spec)?;
    // The reference payloads are those of a heavy truck of VECTO group 5:
    // a vehicle without a gross mass limit (a car, the light truck) has no
    // certificate of this kind.
    let Some(max) = v.max_payload_kg() else {
        return Err(ParamError::new(
            "conditions",
            "certification",
            format!(
                "a heavy truck that sets mass.gross_mass_limit_kg (the big truck): {} has none, \
                 and VECTO's reference payloads are those of group 5",
                v.chassis.name
            ),
        ));
    };
    if payload > max + 1e-6 {
        return Err(ParamError::new(
            "mass.payload_kg",
            payload,
            format!("0 <= x <= {max:.1} kg (the certification bench's reference payload exceeds the gross mass limit)"),
        ));
    }
    let (accessories, cabin) = (
        mission_accessories(&v.chassis.accessories),
        v.chassis.cabin.clone(),
    );
    Ok(v.with_accessories(accessories, cabin)?
        .with_payload(payload))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::accessories::Accessories;
    use crate::model::vehicle::VehicleSpec;
    use approx::assert_abs_diff_eq;

    fn spec(text: &str) -> CycleSpec {
        CycleSpec::parse(text).unwrap()
    }

    #[test]
    fn reference_payloads_by_mission() {
        assert_eq!(
            reference_payload_kg(&spec("vecto_long_haul")).unwrap(),
            19_300.0
        );
        assert_eq!(
            reference_payload_kg(&spec("3*vecto_regional_delivery")).unwrap(),
            12_900.0
        );
        for bad in [
            "vecto_urban_delivery",
            "wltc",
            "vecto_long_haul+vecto_regional_delivery",
            "file:x.csv",
        ] {
            let e = reference_payload_kg(&spec(bad)).unwrap_err().to_string();
            assert!(e.contains("conditions = certification"), "{e}");
            assert!(e.contains("vecto_long_haul (19300 kg)"), "{e}");
        }
    }

    #[test]
    fn bench_vehicle_of_the_big_truck() {
        let v = VehicleSpec::preset("big_truck")
            .unwrap()
            .build(2020.0, None)
            .unwrap();
        let b = bench_vehicle(v, &spec("vecto_long_haul")).unwrap();
        // 14 400 + 2 500 + 75 + 19 300
        assert_abs_diff_eq!(b.chassis.mass_kg, 36_275.0, epsilon = 1e-9);
        // Constant 1.2 + 0.35 + 0.6 + 1.0 kW, day or night, hot or cold.
        let a = Accessories::new(&b.chassis.accessories, None).unwrap();
        for (t, day) in [(25.0, true), (-10.0, false), (40.0, true)] {
            assert_abs_diff_eq!(a.power(t, day).total_w(), 3150.0, epsilon = 1e-9);
        }
        assert!(a.linear().is_none());
        // Not for a vehicle without a gross mass limit.
        let car = VehicleSpec::preset("big_car")
            .unwrap()
            .build(2020.0, None)
            .unwrap();
        let e = bench_vehicle(car, &spec("vecto_long_haul"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("conditions = certification") && e.contains("big_car"),
            "{e}"
        );
    }
}
