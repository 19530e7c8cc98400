"""Throughput of `evsweep run` into the local S3 server against local disk,
and the requests per cell (BENCHMARKS.md, "Output to an object store").
Run by `scripts/s3-checks.sh target/release/evsweep tests/s3/bench_s3.py`;
prints one table row per sweep and target. Wall times are medians of
REPEATS runs; the requests are counted by a pass-through proxy."""

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from faultproxy import FaultProxy  # noqa: E402

BIN = os.environ["EVSWEEP_BIN"]
ENDPOINT = os.environ["AWS_ENDPOINT_URL"]
BUCKET = os.environ["EVSWEEP_S3_BUCKET"]
PORT = int(ENDPOINT.rsplit(":", 1)[1])
REPEATS = 3
SWEEPS = [("sweeps/paper-2021.toml", 36), ("benches/specs/timeseries.toml", 128)]


def timed(args, env):
    t = time.perf_counter()
    subprocess.run([BIN, *args, "--quiet", "--force"], env=env, check=True)
    return time.perf_counter() - t


def main():
    tmp = Path(tempfile.mkdtemp(prefix="evsweep-bench-"))
    print("| sweep | cells | MB | target | wall s (median of 3) | cells/s | MB/s | requests | per cell |")
    print("|---|---|---|---|---|---|---|---|---|")
    for spec, cells in SWEEPS:
        env = dict(os.environ)
        local = [timed(["run", spec, "--out", str(tmp / "local")], env) for _ in range(REPEATS)]
        name = next(l.split('"')[1] for l in open(spec) if l.startswith("name"))
        mb = sum(p.stat().st_size for p in (tmp / "local" / name).rglob("*.parquet")) / 1e6
        remote = [timed(["run", spec, "--out", f"s3://{BUCKET}/bench"], env) for _ in range(REPEATS)]
        with FaultProxy(PORT) as proxy:
            penv = dict(env, AWS_ENDPOINT_URL=f"http://127.0.0.1:{proxy.port}")
            timed(["run", spec, "--out", f"s3://{BUCKET}/counted"], penv)
            counts = dict(proxy.counts)
        for target, walls, req in [("local disk", local, 0), ("S3 (moto, loopback)", remote,
                                                                counts["requests"])]:
            w = statistics.median(walls)
            print(f"| {spec} | {cells} | {mb:.2f} | {target} | {w:.2f} | {cells / w:.1f} | "
                  f"{mb / w:.2f} | {req} | {req / cells:.2f} |")
        print(f"  ({spec}: {counts['put']} PUT of {counts['requests']} requests)")


if __name__ == "__main__":
    main()
