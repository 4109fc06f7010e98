"""The 10,001-point sweep from Python against the Rust library, back to back.

    python python/bench/sweep.py            # Python only
    python python/bench/sweep.py --rust     # and the Rust library's criterion benchmark

Python: `atv.Vehicle.paper().sweep(step_mm=0.01)` (-50 to 50 mm, every column as numpy
arrays), timed over repeated runs. Rust: `cargo bench -p atv-dynamics --bench
static_solve -- "10,001-point sweep/rayon"`, the same points solved by the library's
parallel sweep (criterion's median). Install the package in release first
(`pip install ./python`, or `maturin develop --release` in python/).
"""

import argparse
import pathlib
import re
import statistics
import subprocess
import sys
import time

import atv

REPO = pathlib.Path(__file__).resolve().parents[2]
UNIT_S = {"ns": 1e-9, "µs": 1e-6, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def python_times(runs):
    vehicle = atv.Vehicle.paper()
    vehicle.sweep(step_mm=0.01)  # warm-up: thread pool, numpy import
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        sweep = vehicle.sweep(step_mm=0.01)
        times.append(time.perf_counter() - started)
    assert sweep.row_count == 10_001, sweep
    return times, sweep


def rust_median_s():
    done = subprocess.run(
        ["cargo", "bench", "-p", "atv-dynamics", "--bench", "static_solve", "--",
         "10,001-point sweep/rayon"],
        cwd=REPO, capture_output=True, text=True, check=True,
    )
    match = re.search(
        r"10,001-point sweep/rayon\s+time:\s+\[\S+ \S+ (\S+) (\S+) \S+ \S+\]", done.stdout
    )
    if not match:
        sys.exit(f"no criterion estimate in:\n{done.stdout}")
    return float(match.group(1)) * UNIT_S[match.group(2)]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--rust", action="store_true", help="also run the Rust benchmark")
    args = parser.parse_args()
    times, sweep = python_times(args.runs)
    median = statistics.median(times)
    print(f"python: {sweep.row_count} points x {len(sweep)} columns, "
          f"median {median * 1e3:.1f} ms (min {min(times) * 1e3:.1f}, "
          f"max {max(times) * 1e3:.1f}) over {args.runs} runs")
    if args.rust:
        rust = rust_median_s()
        print(f"rust:   median {rust * 1e3:.1f} ms (criterion)")
        print(f"ratio:  {median / rust:.2f} (target <= 2)")


if __name__ == "__main__":
    main()
