"""Benchmark of the lifting trial on the bundled stoop1, without and with the exoskeleton.

Run: python benchmarks/lift.py
Prints per-stage and per-frame times (best of 3 runs). Targets: the whole trial with the
exoskeleton under 5 s; the exoskeleton adding at most 1.5 times the time of the trial without
it (both including reading the files and building the subject).
"""

import time

import numpy as np

from pinprbm.exo_trial import TrialExoskeleton
from pinprbm.lift import LiftOptions, run_lift
from pinprbm.lifting_data import BOX_MASS, BundledTrial
from pinprbm.subject import build_subject
from pinprbm.threads import single_blas_thread
from pinprbm.trial import load_trial


def best_run(trial, subject, with_exo: bool, repeats: int = 3):
    """The fastest of `repeats` runs and the exoskeleton's set-up time [s]."""
    runs, setups = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        exo = TrialExoskeleton(subject.human) if with_exo else None
        setups.append(time.perf_counter() - start)
        runs.append(run_lift(trial, subject, LiftOptions(box_mass=BOX_MASS), exo))
    best = min(range(repeats), key=lambda i: sum(runs[i].timings.values()))
    return runs[best], setups[best]


def main() -> None:
    bundled = BundledTrial()
    start = time.perf_counter()
    trial = load_trial(bundled.c3d, bundled.forces, bundled.box)
    static = load_trial(bundled.static_c3d, bundled.static_forces)
    read = time.perf_counter() - start
    start = time.perf_counter()
    subject = build_subject(static)
    scale = time.perf_counter() - start
    n = trial.n_frames
    print(f"stoop1: {n} frames, {len(subject.marker_names)} markers, human nv = "
          f"{subject.human.model.nv}")
    print(f"  read files             {1e3 * read:8.1f} ms")
    print(f"  subject (scaling)      {1e3 * scale:8.1f} ms")
    totals = {}
    for with_exo in (False, True):
        result, setup = best_run(trial, subject, with_exo)
        label = "with the exoskeleton" if with_exo else "without the exoskeleton"
        print(f"{label}:")
        if with_exo:
            print(f"  exoskeleton set-up     {1e3 * setup:8.1f} ms")
        for stage, seconds in result.timings.items():
            print(f"  {stage.replace('_', ' '):<22} {1e3 * seconds:8.1f} ms "
                  f"{1e3 * seconds / n:8.2f} ms/frame")
        totals[with_exo] = read + scale + setup + sum(result.timings.values())
        k = int(np.argmax(result.l5s1_extension))
        print(f"  whole trial            {1e3 * totals[with_exo]:8.1f} ms; peak L5/S1 extension "
              f"{result.l5s1_extension[k]:.1f} N m at {result.time[k] - result.time[0]:.2f} s")
        if with_exo:
            iterations = result.extra_columns["exo_iterations"]
            print(f"  SQP iterations per frame: mean {iterations.mean():.2f}, max "
                  f"{iterations.max():.0f}")
    added = totals[True] - totals[False]
    print(f"the exoskeleton adds {1e3 * added:.0f} ms = {added / totals[False]:.2f} x the trial "
          f"without it (target <= 1.5); whole trial with it {totals[True]:.2f} s (target < 5 s)")


if __name__ == "__main__":
    with single_blas_thread():
        main()
