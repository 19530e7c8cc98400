//! What every drive of a vehicle shares ([`Chassis`]): masses, road
//! load, tires, driveline, accessories and cabin, validated with the
//! vehicle (`vehicle`). Pure data.

use super::accessories::{Accessories, AccessoryParams};
use super::cabin::CabinParams;
use super::components::ComponentSet;
use super::driveline::Driveline;
use super::forces::CoastDown;
use super::tire::Surface;

/// The validated tire model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tire {
    /// Warm C_r by surface, indexed like [`Surface::ALL`].
    pub c_warm: [f64; 4],
    /// C_cold / C_warm, derived from the reported drop.
    pub k_cold: f64,
    /// T_r, °C.
    pub t_ref_c: f64,
    /// T_end, °C.
    pub t_end_c: f64,
    /// t0, s.
    pub tau_s: f64,
    /// ΔT_run, K (extension).
    pub running_rise_k: f64,
}

impl Tire {
    /// Warm C_r on `surface`.
    pub fn c_warm(&self, surface: Surface) -> f64 {
        self.c_warm[surface as usize]
    }
}

/// What every drive of a vehicle shares: masses, road load, tires,
/// driveline, accessories and cabin.
#[derive(Debug, Clone)]
pub struct Chassis {
    /// Preset or file name.
    pub name: String,
    /// Base (empty) mass without the drive's store at the technology year, kg
    /// (for CNG the BEV's after the empty-mass rule, MODEL.md §13.4).
    pub empty_mass_kg: f64,
    /// Driver mass, kg.
    pub driver_kg: f64,
    /// Payload, kg.
    pub payload_kg: f64,
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Rotating-mass factor.
    pub rotating_mass_factor: f64,
    /// c_w (with `[road_load]`: the equivalent c_w·A, m², `2·F2/ρ_ref`, and A = 1).
    pub drag_coefficient: f64,
    /// A, m².
    pub frontal_area_m2: f64,
    /// F1 of the coast-down road load, N per m/s (0 for c_w·A and C_r).
    pub road_load_f1_n_per_mps: f64,
    /// The coast-down coefficients, when the road load was given so.
    pub coastdown: Option<CoastDown>,
    /// Test mass (ETW), kg: the mass on a dynamometer.
    pub test_mass_kg: f64,
    /// f_rot on a dynamometer.
    pub bench_rotating_mass_factor: f64,
    /// The component set named in the file (`paper2021` when none).
    pub component_set: ComponentSet,
    /// Legal gross vehicle mass, kg, if the vehicle file sets one.
    pub gross_mass_limit_kg: Option<f64>,
    /// Tires.
    pub tire: Tire,
    /// Driveline (the CNG drive takes its efficiency and wheel radius).
    pub driveline: Driveline,
    /// Accessory ratings, as given.
    pub accessories: AccessoryParams,
    /// The validated accessory model without and with the cabin-climate
    /// extension (see [`crate::model::vehicle::Vehicle::accessory_model`]).
    pub(crate) accessory_models: [Accessories; 2],
    /// Cabin parameters (used by the cabin-climate extension).
    pub cabin: CabinParams,
}
