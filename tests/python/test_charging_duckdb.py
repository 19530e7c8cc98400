"""The charging demand table (MODEL.md §15.5) read by DuckDB sums to the
vehicles' wall energy (charging + preconditioning) × represents_vehicles,
per strategy and class; the hourly table carries the same energy."""

import os
from pathlib import Path

import duckdb

OUT = Path(os.environ["EVSWEEP_OUTPUT"])
RUN = OUT / "charging" / "germany-2030"


def main() -> None:
    con = duckdb.connect()
    q = lambda t: f"read_parquet('{RUN}/{t}/**/*.parquet', hive_partitioning = true)"
    wall = dict(
        ((s, c), e)
        for s, c, e in con.sql(
            f"SELECT strategy, class, sum((wall_kwh + precondition_wall_kwh) * represents_vehicles) / 1000 "
            f"FROM {q('vehicles')} GROUP BY ALL"
        ).fetchall()
    )
    for table, hours in [("demand", 0.25), ("demand_hourly", 1.0)]:
        demand = dict(
            ((s, c), e)
            for s, c, e in con.sql(
                f"SELECT strategy, class, sum(demand_mw) * {hours} FROM {q(table)} GROUP BY ALL"
            ).fetchall()
        )
        assert demand.keys() == wall.keys(), (demand.keys(), wall.keys())
        for k, mwh in wall.items():
            assert abs(demand[k] - mwh) <= 1e-9 * mwh, (table, k, demand[k], mwh)
    n = con.sql(f"SELECT count(*) FROM {q('sessions')}").fetchall()[0][0]
    assert n > 0
    print(f"charging: demand = wall energy for {len(wall)} strategy × class; {n} sessions")


if __name__ == "__main__":
    main()
