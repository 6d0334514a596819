"""The lifting trial recorded as HTML against the device's piece count: time and memory.

Run: python benchmarks/recording.py [--pieces 10 50 200]
For each piece count, the bundled device written by ``pinprbm urdf --pieces N`` is run on the
bundled trial by ``pinprbm lift --exoskeleton ...``, once alone and once with ``--html``, each
as a process of its own from a temporary directory: its wall time and its peak memory (its own
maximum resident set, imports included). The recording should cost about what the run does:
the viewer computes placements part by part, never with a ``pin.Data`` of the whole model
(60 nv^3 bytes: 6 GB at 200 pieces, nv 460).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def run(argv: list[str], directory: Path) -> tuple[float, float]:
    """Wall time [s] and peak resident memory [MB] of ``pinprbm ARGV`` as a new process."""
    log = directory / "stderr.txt"
    start = time.perf_counter()
    with log.open("w") as errors:
        process = subprocess.Popen([sys.executable, "-m", "pinprbm", *argv], cwd=directory,
                                   stdout=subprocess.DEVNULL, stderr=errors)
        _, status, usage = os.wait4(process.pid, 0)  # this child's own resource usage
    seconds = time.perf_counter() - start
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit(f"pinprbm {' '.join(argv)} failed ({code}):\n{log.read_text()}")
    return seconds, usage.ru_maxrss / 1024.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pieces", type=int, nargs="+", default=[10, 50, 200])
    args = parser.parse_args()
    print("the bundled trial with the device of `pinprbm urdf --pieces N`, whole processes")
    print(f"{'pieces':>6} {'lift [s]':>9} {'[MB]':>6} {'lift --html [s]':>16} {'[MB]':>6} "
          f"{'recording [MB]':>15}")
    with tempfile.TemporaryDirectory() as name:
        directory = Path(name)
        for pieces in args.pieces:
            device = directory / f"device{pieces}"
            device.mkdir()
            run(["urdf", "--pieces", str(pieces), "--out", str(device)], directory)
            urdf = str(device / "exoskeleton.urdf")
            alone = run(["lift", "--exoskeleton", urdf, "--out", "alone.csv"], directory)
            html = run(["lift", "--exoskeleton", urdf, "--out", "html.csv",
                        "--html", "trial.html"], directory)
            size = (directory / "trial.html").stat().st_size / 1e6
            print(f"{pieces:>6} {alone[0]:>9.1f} {alone[1]:>6.0f} {html[0]:>16.1f} "
                  f"{html[1]:>6.0f} {size:>15.1f}")


if __name__ == "__main__":
    main()
