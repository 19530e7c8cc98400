"""evsweep.sensitivity, evsweep.charging and evsweep.calibrate against the
commands they run: the same files, byte for byte."""

from __future__ import annotations

import shutil
from pathlib import Path

import polars as pl

import evsweep
from conftest import cli, sobol_spec
from conftest import parquet_files as files


def test_sensitivity_equals_the_cli(tmp_path: Path) -> None:
    spec = sobol_spec("sens")
    root = evsweep.run(spec, out=tmp_path / "py", progress=False)
    shutil.copytree(root, tmp_path / "cli")
    py = evsweep.sensitivity(root, resamples=200, outputs=["consumption_kwh_per_100km"])
    cli("sensitivity", str(tmp_path / "cli"), "--quiet", "--resamples", "200", "--output", "consumption_kwh_per_100km")
    assert files(root / "sensitivity") == files(tmp_path / "cli" / "sensitivity")
    assert py.equals(pl.read_parquet(tmp_path / "cli" / "sensitivity" / "indices.parquet"))
    # Three parameters, one output: three rows; on NEDC drag matters most.
    assert py.height == 3
    assert py.sort("st", descending=True)["parameter"][0] == "vehicle.body.drag_coefficient"


def test_charging_equals_the_cli(tmp_path: Path) -> None:
    spec = "charging/germany-2030.toml"
    a = evsweep.charging(spec, out=tmp_path / "py", vehicles_per_class=3)
    cli("charging", spec, "--out", str(tmp_path / "cli"), "--vehicles-per-class", "3", "--quiet")
    assert a == tmp_path / "py" / "charging" / "germany-2030"
    got, want = files(a), files(tmp_path / "cli" / "charging" / "germany-2030")
    assert sorted(got) == sorted(want) and len(want) >= 2
    assert got == want


def test_calibrate_writes_the_cli_file(tmp_path: Path) -> None:
    sheet = "vehicles/catalog/vw_id4_pro_2022.toml"
    v = evsweep.calibrate(sheet, {"udds": 150.0, "hwfet": 170.0}, out=tmp_path / "py.toml")
    cli("calibrate", sheet, "--measured", "udds=150.0,hwfet=170.0", "--out", str(tmp_path / "cli.toml"))
    assert (tmp_path / "py.toml").read_bytes() == (tmp_path / "cli.toml").read_bytes()
    cal = v.calibration
    assert cal.traction_scale > 0
    # The calibrated vehicle reproduces the measured UDDS value on the bench.
    udds = evsweep.trip(str(tmp_path / "py.toml"), bench="epa", cycle="udds")["ac_wh_per_km"]
    assert abs(udds - 150.0) < 0.05
