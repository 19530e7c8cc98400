//! Vehicle composition: the vehicle file (spec, serde: [`spec`]) and the
//! validated [`Vehicle`] that the step loop uses, a [`Chassis`] every drive
//! shares and the drive with exactly its own parameters ([`DriveParams`]).
//! Presets are data (`vehicles/*.toml`, embedded in the binary) or values
//! composed of data (the CNG presets); a new class is a new file, not new
//! code.
//!
//! Pure: parsing takes text, never a path (the caller reads files).

mod build;
mod spec;
#[cfg(test)]
mod tests;
pub mod upgrade;

pub use build::LOADED_VEHICLE_EXTRA_KG;
pub use spec::{
    BodyParams, ChargingParams, DragArea, DriveSpec, MassParams, NamedDragArea, RoadLoadParams,
    TireParams, VehicleSpec,
};

use super::accessories::{Accessories, AccessoryParams};
use super::battery::Battery;
use super::cabin::{CabinHeater, CabinParams};
pub use super::chassis::{Chassis, Tire};
pub use super::drive::DriveKind;

use super::drive::bev::BevParams;
use super::drive::cng::{Cng, CngSpec};
use super::drive::electric::ElectricParams;
use super::drive::fcev::FcevParams;
use super::ParamError;
use std::borrow::Cow;

/// Names of the built-in presets (vehicle classes).
pub const PRESET_NAMES: [&str; 4] = ["small_car", "big_car", "small_truck", "big_truck"];

/// The file of a built-in BEV or FCEV preset as shipped in `vehicles/`
/// (`<class>.toml`, `<class>_fcev.toml`); `None` for CNG (a composed
/// value, [`preset_spec`]).
fn preset_file(name: &str, drive: DriveKind) -> Option<&'static str> {
    match (name, drive) {
        ("small_car", DriveKind::Bev) => Some(include_str!("../../../vehicles/small_car.toml")),
        ("small_truck", DriveKind::Bev) => Some(include_str!("../../../vehicles/small_truck.toml")),
        ("big_car", DriveKind::Bev) => Some(include_str!("../../../vehicles/big_car.toml")),
        ("big_truck", DriveKind::Bev) => Some(include_str!("../../../vehicles/big_truck.toml")),
        ("small_car", DriveKind::Fcev) => {
            Some(include_str!("../../../vehicles/small_car_fcev.toml"))
        }
        ("small_truck", DriveKind::Fcev) => {
            Some(include_str!("../../../vehicles/small_truck_fcev.toml"))
        }
        ("big_car", DriveKind::Fcev) => Some(include_str!("../../../vehicles/big_car_fcev.toml")),
        ("big_truck", DriveKind::Fcev) => {
            Some(include_str!("../../../vehicles/big_truck_fcev.toml"))
        }
        _ => None,
    }
}

/// The built-in preset of class `name` with drive `drive`, as a value.
///
/// The BEV and FCEV presets are their files. The CNG preset (MODEL.md
/// §13.4) is the class's BEV with the class's CNG drive as its `[drive]`
/// (`vehicles/cng/<class>.toml`): body, tires, driveline efficiency
/// and radius, accessories and cabin are the BEV's; its `[battery]`,
/// `[motor]` and `[inverter]` stay in the file only for the empty-mass rule,
/// which takes the BEV motor's rated power (the built vehicle has none of
/// them).
pub fn preset_spec(name: &str, drive: DriveKind) -> Option<VehicleSpec> {
    match drive {
        DriveKind::Cng => {
            let mut spec = preset_spec(name, DriveKind::Bev)?;
            spec.drive = DriveSpec::Cng(CngSpec::preset(name)?);
            spec.description = format!(
                "{}, CNG: the BEV preset's vehicle with vehicles/cng/{name}.toml (MODEL.md 13.4)",
                name.replace('_', " ")
            );
            Some(spec)
        }
        // The embedded files are checked by a test (`presets_parse_and_validate`).
        _ => VehicleSpec::from_toml_str(preset_file(name, drive)?).ok(),
    }
}

/// The TOML text of a built-in preset: the file as shipped (comments and
/// sources kept), or for a composed preset its value printed as TOML
/// under a header that says where it comes from.
pub fn preset_text_for(name: &str, drive: DriveKind) -> Option<Cow<'static, str>> {
    if let Some(text) = preset_file(name, drive) {
        return Some(Cow::Borrowed(text));
    }
    let spec = preset_spec(name, drive)?;
    // A spec of plain tables, numbers and strings always prints.
    let body = toml::to_string(&spec).ok()?;
    Some(Cow::Owned(format!(
        "# evsweep vehicle preset: {}, CNG drive (MODEL.md §13.4): vehicles/{name}.toml\n\
         # with vehicles/cng/{name}.toml as [drive] (kind = \"cng\"); [battery],\n\
         # [motor] and [inverter] serve only the empty-mass rule. The cabin is\n\
         # heated by the engine's coolant.\n\n{body}",
        name.replace('_', " ")
    )))
}

/// The TOML text of a built-in battery-electric preset.
pub fn preset_text(name: &str) -> Option<&'static str> {
    preset_file(name, DriveKind::Bev)
}

/// The validated drive of a vehicle: each variant owns exactly the
/// parameters of its drive.
#[derive(Debug, Clone, PartialEq)]
pub enum DriveParams {
    /// Battery-electric: motor, inverter, traction battery (§4–§7).
    Bev(Box<BevParams>),
    /// Fuel-cell electric: motor, inverter, buffer battery, fuel cell and
    /// hydrogen tank (§13.3).
    Fcev(Box<FcevParams>),
    /// CNG: engine, gearbox and tank (§13.4); no battery.
    Cng(Box<Cng>),
}

impl DriveParams {
    /// Which drive this is.
    pub fn kind(&self) -> DriveKind {
        match self {
            DriveParams::Bev(_) => DriveKind::Bev,
            DriveParams::Fcev(_) => DriveKind::Fcev,
            DriveParams::Cng(_) => DriveKind::Cng,
        }
    }

    /// The drive's battery: the BEV's traction battery, the FCEV's buffer;
    /// `None` for CNG.
    pub fn battery(&self) -> Option<&Battery> {
        match self {
            DriveParams::Bev(b) => Some(&b.battery),
            DriveParams::Fcev(f) => Some(&f.buffer),
            DriveParams::Cng(_) => None,
        }
    }

    /// The electric traction (motor, inverter, regeneration) of an
    /// electric drive; `None` for CNG.
    pub fn electric(&self) -> Option<&ElectricParams> {
        match self {
            DriveParams::Bev(b) => Some(&b.electric),
            DriveParams::Fcev(f) => Some(&f.electric),
            DriveParams::Cng(_) => None,
        }
    }
}

/// The validated vehicle, ready for simulation at one technology year.
#[derive(Debug, Clone)]
pub struct Vehicle {
    /// What every drive shares.
    pub chassis: Chassis,
    /// The drive technology and its own parameters.
    pub drive: DriveParams,
    /// The spec the vehicle was built from.
    pub spec: VehicleSpec,
}

/// The validated accessory models of a vehicle with drive `drive`, without
/// and with the cabin-climate extension. A CNG engine's coolant heats the
/// cabin (MODEL.md §13.4): its heater is the coolant whatever `[cabin]`
/// names (the class's BEV heater), the blower stays.
fn accessory_models(
    accessories: &AccessoryParams,
    cabin: &CabinParams,
    drive: DriveKind,
) -> Result<[Accessories; 2], ParamError> {
    let mut cabin = cabin.clone();
    if drive == DriveKind::Cng {
        cabin.heater = CabinHeater::Coolant;
    }
    Ok([
        Accessories::new(accessories, None)?,
        Accessories::new(accessories, Some(&cabin))?,
    ])
}

impl Vehicle {
    /// The validated accessory model, with the cabin-climate extension
    /// (it replaces the air-conditioning line) or without.
    pub fn accessory_model(&self, cabin_climate: bool) -> &Accessories {
        &self.chassis.accessory_models[usize::from(cabin_climate)]
    }

    /// The same vehicle with accessory ratings `accessories` and cabin
    /// parameters `cabin` (a bench's set-up), its accessory models
    /// validated anew (they are what the step loop runs).
    pub fn with_accessories(
        mut self,
        accessories: AccessoryParams,
        cabin: CabinParams,
    ) -> Result<Self, ParamError> {
        let c = &mut self.chassis;
        c.accessory_models = accessory_models(&accessories, &cabin, self.drive.kind())?;
        c.accessories = accessories;
        c.cabin = cabin;
        Ok(self)
    }

    /// The battery-electric drive, if this is one.
    pub fn bev(&self) -> Option<&BevParams> {
        match &self.drive {
            DriveParams::Bev(b) => Some(b),
            _ => None,
        }
    }

    /// The drive's battery (see [`DriveParams::battery`]).
    pub fn battery(&self) -> Option<&Battery> {
        self.drive.battery()
    }

    /// Mass of the drive's battery, kg (0 without one).
    pub fn battery_mass_kg(&self) -> f64 {
        self.battery().map_or(0.0, |b| b.mass_kg)
    }

    /// Drag area c_w·A, m².
    pub fn cw_area_m2(&self) -> f64 {
        self.chassis.drag_coefficient * self.chassis.frontal_area_m2
    }

    /// The largest payload within the gross mass limit, kg (`None` without
    /// a limit).
    pub fn max_payload_kg(&self) -> Option<f64> {
        let c = &self.chassis;
        c.gross_mass_limit_kg
            .map(|g| g - (c.mass_kg - c.payload_kg))
    }

    /// The same vehicle with another payload (total mass follows). Not
    /// checked against the gross mass limit: callers that raise the payload
    /// (the certification bench) check [`Vehicle::max_payload_kg`] first.
    pub fn with_payload(mut self, payload_kg: f64) -> Self {
        let c = &mut self.chassis;
        c.mass_kg += payload_kg - c.payload_kg;
        c.payload_kg = payload_kg;
        self
    }
}
