//! The three fleet tables as Arrow batches (pure) and their Parquet files
//! (IO, through [`evsweep::output::write_encoded`]: temporary name, fsync,
//! rename).

use super::{ProjectionError, ANNUAL_FILE, EMISSIONS_FILE, HOURLY_FILE, MONTHLY_FILE, SPEC_FILE};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use arrow_schema::{Field, Schema};
use evsweep::fleet::compute::{EmissionRow, FleetTotals, HourRow, MonthRow, Projection};
use evsweep::fleet::FleetSpec;
use evsweep::output::{
    encode_parquet, write_encoded, writer_properties_for, Compression, EncodedFile,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn batch(table: &'static str, cols: Vec<(&str, ArrayRef)>) -> Result<RecordBatch, ProjectionError> {
    let fields: Vec<Field> = cols
        .iter()
        .map(|(n, a)| Field::new(*n, a.data_type().clone(), a.null_count() > 0))
        .collect();
    RecordBatch::try_new(
        Arc::new(Schema::new(fields)),
        cols.into_iter().map(|c| c.1).collect(),
    )
    .map_err(|source| ProjectionError::Arrow { table, source })
}

fn f64s<T>(rows: &[T], f: impl Fn(&T) -> f64) -> ArrayRef {
    Arc::new(Float64Array::from_iter_values(rows.iter().map(f)))
}

fn u32s<T>(rows: &[T], f: impl Fn(&T) -> u32) -> ArrayRef {
    Arc::new(UInt32Array::from_iter_values(rows.iter().map(f)))
}

/// `annual.parquet`: one row per class, then the `total` row. Columns:
/// `class`, `vehicle` (null for the total), `stock`, `annual_km_per_vehicle`
/// (stock-weighted mean for the total), `vehicle_km`,
/// `battery_twh_per_year`, `grid_twh_per_year`,
/// `consumption_kwh_per_100km` (battery side), `grid_kwh_per_100km`,
/// `type_approval_kwh_per_100km` (battery side),
/// `type_approval_grid_kwh_per_100km`, `type_approval_battery_twh_per_year`,
/// `type_approval_grid_twh_per_year`, `gap_frac`, `energy_share_frac` (the
/// class's share of the fleet's energy; 1 for the total),
/// `charging_efficiency_frac`, `bev_vehicle_km` (the kilometres the energy
/// figures count), `ttw_mt_co2e_per_year`, `wtw_mt_co2e_per_year` (all drives).
pub(crate) fn annual_batch(
    spec: &FleetSpec,
    p: &Projection,
) -> Result<RecordBatch, ProjectionError> {
    let rows: Vec<&FleetTotals> = p.classes.iter().chain(std::iter::once(&p.total)).collect();
    let eta = spec.charging.efficiency_frac();
    batch(
        "annual",
        vec![
            (
                "class",
                Arc::new(StringArray::from_iter_values(
                    rows.iter().map(|r| r.class.as_str()),
                )),
            ),
            (
                "vehicle",
                Arc::new(
                    rows.iter()
                        .map(|r| r.vehicle.as_deref())
                        .collect::<StringArray>(),
                ),
            ),
            (
                "stock",
                Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.stock))),
            ),
            (
                "annual_km_per_vehicle",
                f64s(&rows, |r| r.vehicle_km / r.stock as f64),
            ),
            ("vehicle_km", f64s(&rows, |r| r.vehicle_km)),
            ("battery_twh_per_year", f64s(&rows, |r| r.battery_twh)),
            ("grid_twh_per_year", f64s(&rows, |r| r.grid_twh)),
            (
                "consumption_kwh_per_100km",
                f64s(&rows, |r| r.consumption_kwh_per_100km),
            ),
            ("grid_kwh_per_100km", f64s(&rows, |r| r.grid_kwh_per_100km)),
            (
                "type_approval_kwh_per_100km",
                f64s(&rows, |r| r.type_approval_kwh_per_100km),
            ),
            (
                "type_approval_grid_kwh_per_100km",
                f64s(&rows, |r| r.type_approval_grid_kwh_per_100km),
            ),
            (
                "type_approval_battery_twh_per_year",
                f64s(&rows, |r| r.type_approval_battery_twh),
            ),
            (
                "type_approval_grid_twh_per_year",
                f64s(&rows, |r| r.type_approval_grid_twh),
            ),
            ("gap_frac", f64s(&rows, |r| r.gap_frac)),
            ("energy_share_frac", f64s(&rows, |r| r.energy_share_frac)),
            ("charging_efficiency_frac", f64s(&rows, |_| eta)),
            ("bev_vehicle_km", f64s(&rows, |r| r.bev_vehicle_km)),
            ("ttw_mt_co2e_per_year", f64s(&rows, |r| r.ttw_mt_per_year)),
            ("wtw_mt_co2e_per_year", f64s(&rows, |r| r.wtw_mt_per_year)),
        ],
    )
}

/// `emissions.parquet`: one row per class and drive of its fleet mix
/// (class-major). Columns: `class`, `vehicle`, `drive`, `share`, `stock`
/// (stock × share, not rounded), `vehicle_km`, `ttw_mt_co2e_per_year`,
/// `wtt_mt_co2e_per_year`, `wtw_mt_co2e_per_year`, `wtw_g_per_km`.
pub(crate) fn emissions_batch(rows: &[EmissionRow]) -> Result<RecordBatch, ProjectionError> {
    let strings = |f: fn(&EmissionRow) -> &str| -> ArrayRef {
        Arc::new(StringArray::from_iter_values(rows.iter().map(f)))
    };
    batch(
        "emissions",
        vec![
            ("class", strings(|r| r.class.as_str())),
            ("vehicle", strings(|r| r.vehicle.as_str())),
            ("drive", strings(|r| r.drive.as_str())),
            ("share", f64s(rows, |r| r.share)),
            ("stock", f64s(rows, |r| r.stock)),
            ("vehicle_km", f64s(rows, |r| r.vehicle_km)),
            ("ttw_mt_co2e_per_year", f64s(rows, |r| r.ttw_mt_per_year)),
            (
                "wtt_mt_co2e_per_year",
                f64s(rows, |r| r.wtw_mt_per_year - r.ttw_mt_per_year),
            ),
            ("wtw_mt_co2e_per_year", f64s(rows, |r| r.wtw_mt_per_year)),
            (
                "wtw_g_per_km",
                f64s(rows, |r| {
                    if r.vehicle_km > 0.0 {
                        r.wtw_mt_per_year * 1e12 / r.vehicle_km
                    } else {
                        f64::NAN
                    }
                }),
            ),
        ],
    )
}

/// `monthly.parquet`: one row per class and calendar month (class-major).
/// Columns: `class`, `vehicle`, `month` (1–12), `days`, `sweep_value` (the
/// season or month the month maps onto), `vehicle_km`, `battery_gwh`,
/// `grid_gwh`, `consumption_kwh_per_100km`.
pub(crate) fn monthly_batch(rows: &[MonthRow]) -> Result<RecordBatch, ProjectionError> {
    let strings = |f: fn(&MonthRow) -> &str| -> ArrayRef {
        Arc::new(StringArray::from_iter_values(rows.iter().map(f)))
    };
    batch(
        "monthly",
        vec![
            ("class", strings(|r| r.class.as_str())),
            ("vehicle", strings(|r| r.vehicle.as_str())),
            ("month", u32s(rows, |r| r.month)),
            ("days", u32s(rows, |r| r.days)),
            ("sweep_value", strings(|r| r.sweep_value.as_str())),
            ("vehicle_km", f64s(rows, |r| r.vehicle_km)),
            ("battery_gwh", f64s(rows, |r| r.battery_gwh)),
            ("grid_gwh", f64s(rows, |r| r.grid_gwh)),
            (
                "consumption_kwh_per_100km",
                f64s(rows, |r| r.consumption_kwh_per_100km),
            ),
        ],
    )
}

/// `hourly.parquet`: one row per hour of the year. Columns: `hour_of_year`
/// (0-based), `month` (1–12), `day_of_year` (1-based), `weekday` (0 =
/// Monday … 6 = Sunday), `hour` (0–23, local standard time),
/// `grid_demand_mw`.
pub(crate) fn hourly_batch(rows: &[HourRow]) -> Result<RecordBatch, ProjectionError> {
    batch(
        "hourly",
        vec![
            ("hour_of_year", u32s(rows, |r| r.hour_of_year)),
            ("month", u32s(rows, |r| r.month)),
            ("day_of_year", u32s(rows, |r| r.day_of_year)),
            ("weekday", u32s(rows, |r| r.weekday)),
            ("hour", u32s(rows, |r| r.hour)),
            ("grid_demand_mw", f64s(rows, |r| r.grid_demand_mw)),
        ],
    )
}

/// Writes the four tables and the fleet spec's text into `dir` (created).
/// Every table is encoded in memory before the first file is written, and
/// each file is written under a temporary name and renamed; the spec copy
/// goes last, so its presence says the tables beside it are complete.
pub(crate) fn write_tables(
    dir: &Path,
    spec: &FleetSpec,
    p: &Projection,
    spec_text: &str,
) -> Result<(), ProjectionError> {
    let batches = [
        (ANNUAL_FILE, annual_batch(spec, p)?),
        (MONTHLY_FILE, monthly_batch(&p.monthly)?),
        (EMISSIONS_FILE, emissions_batch(&p.emissions)?),
        (HOURLY_FILE, hourly_batch(&p.hourly)?),
    ];
    let mut files = Vec::with_capacity(batches.len() + 1);
    for (name, b) in &batches {
        let props = writer_properties_for(&b.schema(), Compression::Zstd);
        files.push(EncodedFile {
            path: PathBuf::from(name),
            rows: b.num_rows() as u64,
            data: encode_parquet(b, props)?,
        });
    }
    files.push(EncodedFile {
        path: PathBuf::from(SPEC_FILE),
        rows: 0,
        data: spec_text.as_bytes().to_vec(),
    });
    write_encoded(dir, &files)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_schema::DataType;

    #[test]
    fn nullable_only_where_null() {
        let b = batch(
            "t",
            vec![
                (
                    "a",
                    Arc::new(StringArray::from(vec![Some("x"), None])) as ArrayRef,
                ),
                ("b", Arc::new(UInt32Array::from(vec![1, 2]))),
            ],
        )
        .unwrap();
        assert!(b.schema().field(0).is_nullable());
        assert!(!b.schema().field(1).is_nullable());
        assert_eq!(b.schema().field(1).data_type(), &DataType::UInt32);
    }
}
