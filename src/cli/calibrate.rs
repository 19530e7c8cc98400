//! `evsweep calibrate`: one vehicle fitted to its own measured bench
//! results (MODEL.md §16.3), written as a complete vehicle file with its
//! `[calibration]` record.

use super::CliError;
use crate::model::datasheet::{is_datasheet, DataSheetFile};
use crate::model::vehicle::VehicleSpec;
use crate::sim::calibrate::{calibrate, parse_measured};
use crate::sim::config::vehicle_toml;
use std::path::{Path, PathBuf};

/// Arguments of `evsweep calibrate`.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// A data sheet (MODEL.md §14.3) or a complete vehicle file.
    pub file: PathBuf,
    /// Measured wall-side results, Wh/km AC, by bench cycle (udds, hwfet,
    /// us06, sc03): one fits aux_kw, two fit aux_kw then traction_scale.
    #[arg(long, value_name = "CYCLE=WH_PER_KM,...")]
    pub measured: String,
    /// Where to write the calibrated vehicle (default: FILE's name with
    /// `_calibrated.toml`, in the current directory).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// Runs `evsweep calibrate`.
pub fn run(a: CalibrateArgs) -> Result<(), CliError> {
    let measured = parse_measured(&a.measured).map_err(CliError::input)?;
    let name = a.file.display().to_string();
    let (table, dir) = vehicle_toml(&name, Path::new(".")).map_err(CliError::input)?;
    let spec: VehicleSpec = if is_datasheet(&table) {
        let d = DataSheetFile::from_table(table)
            .map_err(|e| CliError::input(format!("{name}: {e}")))?
            .derive()
            .map_err(|e| CliError::input(format!("{name}: {e}")))?;
        // Values the rules replaced (MODEL.md §14.3): said before the fit.
        for n in &d.notes {
            eprintln!("evsweep: note: {name}: {n}");
        }
        d.spec
    } else {
        toml::Table::try_into(table).map_err(|e| CliError::input(format!("{name}: {e}")))?
    };
    let fit = calibrate(&spec, &dir, &measured).map_err(CliError::input)?;
    let c = &fit.calibration;
    for (cycle, m) in &measured {
        eprintln!(
            "{cycle}: measured {m:.2} Wh/km, calibrated {:.2} ({:+.2e})",
            c.predicted_wh_per_km[cycle], c.residuals[cycle]
        );
    }
    eprintln!(
        "aux_kw = {:.4} kW, traction_scale = {:.5}{}",
        c.aux_kw,
        c.traction_scale,
        c.conditioning_angle_deg
            .map(|a| format!(", conditioning angle {a:.1}°"))
            .unwrap_or_default()
    );
    for w in &fit.warnings {
        eprintln!("warning: {w}");
    }
    let mut out_spec = spec;
    out_spec.calibration = Some(fit.calibration);
    let body = toml::to_string(&out_spec).map_err(CliError::runtime)?;
    let text = format!(
        "# {} calibrated to its own measured bench results by `evsweep calibrate`\n\
         # (MODEL.md §16.3): the scales and the fit's record are in [calibration].\n\
         # It runs wherever a vehicle runs (--vehicle-file, a sweep's `vehicle`).\n\n{body}",
        out_spec.name
    );
    let out = a.out.unwrap_or_else(|| {
        let stem = a.file.file_stem().map(|s| s.to_string_lossy().into_owned());
        PathBuf::from(format!("{}_calibrated.toml", stem.unwrap_or_default()))
    });
    let dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file_name = out
        .file_name()
        .ok_or_else(|| CliError::input(format!("--out {}: not a file name", out.display())))?
        .to_string_lossy()
        .into_owned();
    crate::output::atomic::write_atomic(&dir, &file_name, text.as_bytes())
        .map_err(|e| CliError::runtime(format!("{}: {e}", out.display())))?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
