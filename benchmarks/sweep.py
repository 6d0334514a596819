"""Wall time of a sweep (8 runs unless --runs) with --jobs 1 and --jobs 2, and the speed-up.

Run: python benchmarks/sweep.py [--runs 8]
Times the command as a user runs it (``pinprbm sweep lower_stiffness=1.2:2.0:RUNS`` on the whole
bundled trial), start of the interpreter to the written file, and the sum of the runs' own wall
times from the CSV. Target: --jobs 2 about half the time of --jobs 1 on two cores where the
runs outweigh the workers' start (about 0.8 s; the designs share one inverse kinematics per
process, so 8 runs of about 0.4 s do not; 24 do).

What the machine itself gives is measured first: a pure-Python loop timed alone and as two
processes at once. On a machine whose two CPUs are two full cores both take the same time; on
one whose CPUs share a core (some virtual machines) the pair takes twice as long, and no program
can run faster with two processes there. The sweep's own overhead (starting the workers,
sending the inputs) is the wall time beyond its runs' time divided by the jobs.
"""

from __future__ import annotations

import argparse
import csv
import multiprocessing
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _spin(n: int) -> float:
    start = time.perf_counter()
    total = 0
    for i in range(n):
        total += i * i
    return time.perf_counter() - start


def machine_speedup(n: int = 10_000_000) -> float:
    """Throughput of two processes over one on a pure-Python loop (2.0: two full cores)."""
    context = multiprocessing.get_context("spawn")
    with context.Pool(2) as pool:
        alone = min(pool.apply(_spin, (n,)) for _ in range(2))
        pair = max(pool.map(_spin, [n, n]))
    return 2.0 * alone / pair


def time_sweep(sweep: list[str], jobs: int, out: Path) -> tuple[float, float]:
    """Wall time of the command [s] and the sum of its runs' wall times [s]."""
    command = [sys.executable, "-m", "pinprbm", "sweep", *sweep, "--jobs", str(jobs),
               "--out", str(out)]
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    with open(out, newline="") as stream:
        runs = sum(float(row["wall_time_s"]) for row in csv.DictReader(stream))
    return wall, runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=8, help="designs of the sweep (default 8)")
    n = parser.parse_args().runs
    if n < 2:
        parser.error(f"--runs must be at least 2, got {n}")
    sweep = [f"lower_stiffness=1.2:2.0:{n}"]
    capacity = machine_speedup()
    print(f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}; two processes "
          f"at once do {capacity:.2f} times the work of one (2.00: two full cores)")
    print(f"pinprbm sweep {' '.join(sweep)} ({n} runs, bundled stoop1, 181 frames)")
    print(f"{'jobs':>4} {'wall [s]':>9} {'sum of runs [s]':>16} {'per run [s]':>12}")
    walls, sums = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for jobs in (1, 2):
            wall, runs = time_sweep(sweep, jobs, Path(tmp) / f"jobs{jobs}.csv")
            walls[jobs], sums[jobs] = wall, runs
            print(f"{jobs:>4} {wall:>9.2f} {runs:>16.2f} {runs / n:>12.2f}")
    speedup = walls[1] / walls[2]
    overhead = walls[2] - sums[2] / 2
    print(f"speed-up --jobs 2 over --jobs 1: {speedup:.2f} (--jobs 2 takes "
          f"{100 / speedup:.0f} % of the time; about 50 % where the runs outweigh the workers' "
          f"start); {speedup / capacity:.0%} of "
          f"what this machine allows ({capacity:.2f})")
    print(f"overhead of --jobs 2 (workers, inputs): {overhead:.2f} s; on two full cores the "
          f"{n} runs would take about {sums[1] / 2 + overhead:.1f} s "
          f"(speed-up {walls[1] / (sums[1] / 2 + overhead):.2f}); "
          f"load average now {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
