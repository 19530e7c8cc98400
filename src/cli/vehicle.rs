//! `evsweep vehicle --from-datasheet`: the complete vehicle derived from a
//! data sheet (docs/MODEL.md §14.3), every value with its origin.

use super::CliError;
use crate::model::datasheet::{annotated_toml, DataSheetFile};
use crate::sim::config::vehicle_toml;
use std::path::Path;

/// Rewrites the vehicle file at `path` from the layout before `[drive]` to
/// it ([`crate::model::vehicle::upgrade::upgrade_text`]), in place, and
/// says so on stderr.
pub fn upgrade(path: &Path) -> Result<(), CliError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::input(format!("cannot read {name}: {e}")))?;
    let new = crate::model::vehicle::upgrade::upgrade_text(&text)
        .map_err(|e| CliError::input(format!("{name}: {e}")))?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let file = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    crate::output::write_atomic(dir, &file, new.as_bytes()).map_err(CliError::runtime)?;
    eprintln!("evsweep: {name}: rewritten to the [drive] layout");
    Ok(())
}

/// Prints the vehicle derived from the data-sheet file at `path`.
pub fn datasheet(path: &Path) -> Result<(), CliError> {
    let name = path.display().to_string();
    // Checks the file with its text (errors name file, line and field).
    let (table, _) = vehicle_toml(&name, Path::new(".")).map_err(CliError::input)?;
    if !crate::model::datasheet::is_datasheet(&table) {
        return Err(CliError::input(format!(
            "{name}: not a data sheet (no [datasheet] section); a full vehicle file is used as it is"
        )));
    }
    let file =
        DataSheetFile::from_table(table).map_err(|e| CliError::input(format!("{name}: {e}")))?;
    let derived = file
        .derive()
        .map_err(|e| CliError::input(format!("{name}: {e}")))?;
    let text = annotated_toml(&derived).map_err(CliError::runtime)?;
    print!("{text}");
    Ok(())
}
