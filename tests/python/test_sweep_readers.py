"""The paper sweep reads back the same through DuckDB, Polars and arrow-rs.

For each table of `<EVSWEEP_OUTPUT>/paper-2021/` (summary, time series, design
matrix) this reads every Parquet file with DuckDB (`read_parquet(...,
hive_partitioning = true)`) and with Polars (`scan_parquet`, Hive
partitioning), and compares both with what the Rust side counts with the
arrow-rs reader (`$EVSWEEP_BIN totals DIR --table T`, JSON): the same number
of rows (36 summary rows, one per cell) and, for every numeric column the
files store, the same sum. The summary is also compared cell by cell between
DuckDB and Polars.

Sums are compared to a relative 1e-9. A column whose values cancel (an
acceleration, a signed force) can sum to nearly zero, where a relative test
means nothing; there the difference is compared with 1e-12 × the sum of the
absolute values, far above what a different summation order can cause.

A plain script: any failed check raises AssertionError (non-zero exit).
Usage: EVSWEEP_OUTPUT=output EVSWEEP_BIN=target/debug/evsweep python tests/python/test_sweep_readers.py
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import duckdb
import polars as pl
import polars.selectors as cs

SWEEP = "paper-2021"
CELLS = 36  # 2 vehicles × 3 drivers × 3 seasons × 2 terrains
DUCKDB_NUMERIC = ("TINYINT", "SMALLINT", "INTEGER", "BIGINT", "UTINYINT", "USMALLINT",
                  "UINTEGER", "UBIGINT", "FLOAT", "DOUBLE", "HUGEINT", "UHUGEINT")


def rust_totals(binary: str, sweep_dir: Path, table: str) -> dict:
    out = subprocess.run([binary, "totals", str(sweep_dir), "--table", table],
                         capture_output=True, text=True)
    assert out.returncode == 0, f"evsweep totals --table {table}: {out.stderr.strip()}"
    totals = json.loads(out.stdout)
    assert totals["table"] == table, totals["table"]
    return totals


def partition_keys(table_dir: Path) -> set:
    # Hive keys from the directory names (k=v); they are not stored in the files.
    return {p.name.split("=", 1)[0] for p in table_dir.rglob("*=*") if p.is_dir()}


def close(a: float, b: float, scale: float) -> bool:
    diff = abs(a - b)
    return diff <= 1e-9 * max(abs(a), abs(b)) or diff <= 1e-12 * scale


def agree(r, d, p, scale: float) -> bool:
    # Columns of other drives are null in the summary (an FCEV field of a BEV
    # cell): DuckDB's SQL sum of no values is NULL, arrow-rs and Polars sum the
    # non-null values to 0. NaN step columns (an FCEV column of a BEV step) sum
    # to NaN, which the Rust JSON writes as null.
    def nan(x):
        return x is None or x != x
    if d is None:
        return r == 0 and p == 0
    if nan(r) or nan(d) or nan(p):
        return nan(r) and nan(d) and nan(p)
    return close(r, d, scale) and close(r, p, scale)


def check_table(binary: str, sweep_dir: Path, table: str) -> int:
    table_dir = sweep_dir / table
    glob = (table_dir / "**" / "*.parquet").as_posix()
    keys = partition_keys(table_dir)
    hive = bool(keys)

    rust = rust_totals(binary, sweep_dir, table)
    source = f"read_parquet('{glob}', hive_partitioning = {str(hive).lower()})"
    con = duckdb.connect()
    described = con.sql(f"DESCRIBE SELECT * FROM {source}").fetchall()
    duck_numeric = [name for name, dtype, *_ in described
                    if dtype.split("(")[0] in DUCKDB_NUMERIC and name not in keys]
    select = ", ".join(f'sum("{c}")::DOUBLE' for c in duck_numeric)
    duck_row = con.sql(f"SELECT count(*), {select} FROM {source}").fetchall()[0]
    duck_rows, duck_sums = duck_row[0], dict(zip(duck_numeric, duck_row[1:]))

    lazy = pl.scan_parquet(glob, hive_partitioning=hive)
    numeric = [c for c in lazy.select(cs.numeric()).collect_schema().names() if c not in keys]
    pl_row = lazy.select(
        pl.len().alias("__rows"),
        *[pl.col(c).cast(pl.Float64).sum().alias(c) for c in numeric],
        *[pl.col(c).cast(pl.Float64).abs().sum().alias(f"__abs_{c}") for c in numeric],
    ).collect().row(0, named=True)
    pl_rows = pl_row["__rows"]

    assert rust["rows"] == duck_rows == pl_rows, (table, rust["rows"], duck_rows, pl_rows)
    if table in ("summary", "cells"):
        assert rust["rows"] == CELLS, f"{table}: {rust['rows']} rows, expected {CELLS}"
    # Every numeric column the files store, seen by all three readers.
    assert set(rust["sums"]) == set(duck_sums) == set(numeric), (
        f"{table}: numeric columns differ: rust only {set(rust['sums']) - set(numeric)}, "
        f"polars only {set(numeric) - set(rust['sums'])}, "
        f"duckdb differs by {set(duck_sums) ^ set(numeric)}")
    assert numeric, f"{table}: no numeric columns"
    bad = []
    for c in numeric:
        scale = pl_row[f"__abs_{c}"]
        r, d, p = rust["sums"][c], duck_sums[c], pl_row[c]
        if not agree(r, d, p, scale):
            bad.append(f"{c}: rust {r!r}, duckdb {d!r}, polars {p!r}")
    assert not bad, f"{table}: sums differ:\n  " + "\n  ".join(bad)
    print(f"{table}: {rust['rows']} rows, {len(numeric)} numeric column sums agree "
          "(arrow-rs, DuckDB, Polars)")
    return len(numeric)


def check_summary_cells(sweep_dir: Path) -> None:
    # DuckDB and Polars give the same 36 cells, value for value.
    glob = (sweep_dir / "summary" / "**" / "*.parquet").as_posix()
    duck = duckdb.sql(
        f"SELECT * FROM read_parquet('{glob}', hive_partitioning = true) ORDER BY cell_id").pl()
    polars = (pl.scan_parquet(glob, hive_partitioning=True).sort("cell_id").collect()
              .with_columns(pl.col(pl.Categorical).cast(pl.String)))
    duck = duck.select(polars.columns).with_columns(pl.col(pl.Categorical).cast(pl.String))
    assert duck["cell_id"].n_unique() == CELLS == polars.height
    assert duck["cell_id"].to_list() == polars["cell_id"].to_list()
    for c in polars.columns:
        a, b = duck[c], polars[c]
        if a.dtype.is_numeric():
            a, b = a.cast(pl.Float64), b.cast(pl.Float64)
        assert a.cast(pl.String).to_list() == b.cast(pl.String).to_list(), f"summary column {c}"
    print(f"summary: DuckDB and Polars agree on all {polars.width} columns of {CELLS} cells")


def main() -> int:
    out = Path(os.environ.get("EVSWEEP_OUTPUT", "output"))
    binary = os.environ.get("EVSWEEP_BIN", "evsweep")
    sweep_dir = out / SWEEP
    assert (sweep_dir / "summary").is_dir(), f"{sweep_dir}/summary is missing: run the sweep first"
    for table in ("summary", "timeseries", "cells"):
        check_table(binary, sweep_dir, table)
    check_summary_cells(sweep_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
