"""Benchmark of the lifting pipeline on the bundled stoop1 trial (without exoskeleton)."""

import time

import numpy as np

from pinprbm.lift import LiftOptions, run_lift
from pinprbm.lifting_data import BOX_MASS, BundledTrial
from pinprbm.subject import build_subject
from pinprbm.trial import load_trial


def main(repeats: int = 3) -> None:
    b = BundledTrial()
    start = time.perf_counter()
    trial = load_trial(b.c3d, b.forces, b.box)
    static = load_trial(b.static_c3d, b.static_forces)
    read = time.perf_counter() - start
    start = time.perf_counter()
    subject = build_subject(static)
    scale = time.perf_counter() - start
    runs = [run_lift(trial, subject, LiftOptions(box_mass=BOX_MASS)) for _ in range(repeats)]
    n = trial.n_frames
    print(f"stoop1: {n} frames, {len(subject.marker_names)} markers, nv = {subject.human.model.nv}")
    print(f"  read files          {1e3 * read:8.1f} ms")
    print(f"  subject (scaling)   {1e3 * scale:8.1f} ms")
    for stage in runs[0].timings:
        best = min(r.timings[stage] for r in runs)
        print(
            f"  {stage.replace('_', ' '):<19} {1e3 * best:8.1f} ms   {1e6 * best / n:8.1f} us/frame"
        )
    total = min(sum(r.timings.values()) for r in runs)
    print(f"  pipeline total      {1e3 * total:8.1f} ms   {1e6 * total / n:8.1f} us/frame")
    r = runs[0]
    k = int(np.argmax(r.l5s1_extension))
    print(f"  peak L5/S1 extension {r.l5s1_extension[k]:.1f} N m at {r.time[k] - r.time[0]:.2f} s")


if __name__ == "__main__":
    main()
