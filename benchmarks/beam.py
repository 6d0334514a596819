"""Solve times of the cantilever PRBM: cold from the straight beam, and warm-started.

Run: python benchmarks/beam.py
Targets: N = 10 warm under 1 ms, cold under 5 ms; cost per solve at most linear in N.
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin

from pinprbm.beam import BeamProperties
from pinprbm.cantilever import Cantilever
from pinprbm.threads import single_blas_thread

BEAM = BeamProperties.from_joint_stiffness(0.8, 0.08, 1.6)  # the study's beam, EI = 7.33 N m^2
FORCES = np.linspace(10.0, 100.0, 10)  # downward tip loads [N]


def time_solves(beam: Cantilever, start_from_previous: bool, repeats: int = 20):
    """Median time [ms] and mean iterations of one solve over the load ramp."""
    times, iterations = [], []
    for _ in range(repeats):
        q = pin.neutral(beam.model)
        for force in FORCES:
            start = q if start_from_previous else pin.neutral(beam.model)
            tic = time.perf_counter()
            result = beam.solve([0.0, -force], q0=start)
            times.append(time.perf_counter() - tic)
            iterations.append(result.equilibrium.iterations)
            q = result.equilibrium.q
    return 1e3 * float(np.median(times)), float(np.mean(iterations))


def main() -> None:
    print("cantilever PRBM, L = 0.8 m, EI = 7.33 N m^2, tip load 10-100 N downward")
    print(f"{'N':>4} {'cold [ms]':>10} {'iters':>6} {'warm [ms]':>10} {'iters':>6}")
    for segments in (5, 10, 20, 40, 80):
        beam = Cantilever(BEAM, segments)
        beam.solve([0.0, -10.0])  # first call outside the timing
        cold, cold_iterations = time_solves(beam, start_from_previous=False)
        warm, warm_iterations = time_solves(beam, start_from_previous=True)
        print(f"{segments:>4} {cold:>10.3f} {cold_iterations:>6.1f} {warm:>10.3f} "
              f"{warm_iterations:>6.1f}")
    print("warm: started from the equilibrium of the previous load (10 N steps)")


if __name__ == "__main__":
    with single_blas_thread():
        main()
