"""The 10,001-point sweep from Python against the Rust library, back to back.

    python python/bench/sweep.py            # Python only
    python python/bench/sweep.py --rust     # and the Rust library's criterion benchmark

Python: `atv.Vehicle.paper().sweep(step_mm=0.01)` (-50 to 50 mm, all 74 columns as numpy
arrays), the median of `--runs` calls. Rust: `cargo bench -p atv-dynamics --bench
static_solve -- "10,001-point sweep/rayon"`, the same points solved by the library's
parallel sweep (criterion's median, 1 s warm-up, 3 s measurement). With --rust the two
alternate for `--rounds` rounds, so that both see the same load on a shared machine,
and the ratio of the medians is printed per round and over all. Install the package in
release first (`pip install ./python`, or `maturin develop --release` in python/).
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
        ["cargo", "bench", "-q", "-p", "atv-dynamics", "--bench", "static_solve", "--",
         "--warm-up-time", "1", "--measurement-time", "3", "10,001-point sweep/rayon"],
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
    parser.add_argument("--rounds", type=int, default=3, help="rounds with --rust")
    args = parser.parse_args()
    ratios = []
    for round_ in range(args.rounds if args.rust else 1):
        times, sweep = python_times(args.runs)
        median = statistics.median(times)
        print(f"python: {sweep.row_count} points x {len(sweep)} columns, "
              f"median {median * 1e3:.1f} ms (min {min(times) * 1e3:.1f}, "
              f"max {max(times) * 1e3:.1f}) over {args.runs} runs")
        if args.rust:
            rust = rust_median_s()
            ratios.append(median / rust)
            print(f"rust:   median {rust * 1e3:.1f} ms (criterion); "
                  f"round {round_ + 1} ratio {ratios[-1]:.2f}")
    if ratios:
        print(f"ratio python / rust, median of {len(ratios)} rounds: "
              f"{statistics.median(ratios):.2f} (target <= 2)")


if __name__ == "__main__":
    main()
