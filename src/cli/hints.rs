//! What `evsweep run` says after its summary line: where the output is and
//! what to do with it next (read it with DuckDB or Polars, project a fleet,
//! open a notebook). Pure: the caller prints.

use std::path::Path;

/// The lines after a finished run into `root` (the sweep's output folder).
/// `notebook` is the notebook that reads this sweep, when there is one.
pub fn next_steps(root: &Path, notebook: Option<&Path>) -> String {
    let summary = root.join("summary").join("**").join("*.parquet");
    let summary = summary.display();
    let root = root.display();
    let next = match notebook {
        Some(nb) => format!("the notebook {}, or ", nb.display()),
        None => String::new(),
    };
    format!(
        "  read it:  duckdb -c \"SELECT * FROM read_parquet('{summary}', hive_partitioning = true) LIMIT 10\"\n\
         \x20   or in Python: polars.scan_parquet(\"{summary}\", hive_partitioning=True).collect()\n\
         \x20 next:     {next}evsweep fleet FLEET.toml --from {root} (fleets/, notebooks/README.md)\n"
    )
}

/// The notebook named after the sweep (`notebooks/<name>.ipynb`, from the
/// working directory), when it exists.
pub fn notebook_for(name: &str) -> Option<std::path::PathBuf> {
    let p = Path::new("notebooks").join(format!("{name}.ipynb"));
    p.is_file().then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hints_name_the_summary_glob_the_fleet_command_and_the_notebook() {
        let root = Path::new("output").join("paper-2021");
        let nb = Path::new("notebooks").join("paper-2021.ipynb");
        let glob = root.join("summary").join("**").join("*.parquet");
        let s = next_steps(&root, Some(&nb));
        assert_eq!(s.lines().count(), 3, "{s}");
        assert!(
            s.contains(&format!(
                "read_parquet('{}', hive_partitioning = true)",
                glob.display()
            )),
            "{s}"
        );
        assert!(
            s.contains(&format!(
                "scan_parquet(\"{}\", hive_partitioning=True)",
                glob.display()
            )),
            "{s}"
        );
        assert!(
            s.contains(&format!(
                "evsweep fleet FLEET.toml --from {}",
                root.display()
            )),
            "{s}"
        );
        assert!(s.contains(&nb.display().to_string()), "{s}");
        assert!(!next_steps(&root, None).contains("notebook "), "{s}");
    }
}
