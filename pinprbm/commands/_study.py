"""The options that studies share (sweep, uncertainty): which frames, and where the runs go."""

from __future__ import annotations

import os
import sys

from ..errors import InvalidInputError


def add_study_arguments(parser) -> None:
    """Add --frames and the exclusive pair --jobs / --scheduler."""
    parser.add_argument("--frames", metavar="START:STOP",
                        help="only these frames of the trial (a shorter study)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=int, default=1, metavar="N",
                       help="local worker processes (default 1: in this process)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on the Dask cluster of this scheduler (tcp://host:port)")


def frame_span(text: str | None) -> tuple[int, int] | None:
    """The frames ``(start, stop)`` of ``--frames START:STOP``, or None for the whole trial."""
    if text is None:
        return None
    start, sep, stop = text.partition(":")
    if sep:
        try:
            return int(start), int(stop)
        except ValueError:
            pass
    raise InvalidInputError(f"--frames '{text}' must be START:STOP (frame numbers)")


def worker_count(requested: int, runs: int, command: str) -> int:
    """The worker count: at least 1, at most the cores (warned) and the runs."""
    if requested < 1:
        raise InvalidInputError(f"--jobs must be >= 1, got {requested}")
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    if requested > (cores or 1):
        print(f"pinprbm {command}: warning: --jobs {requested} is more than the {cores} cores "
              f"of this machine; using {cores}", file=sys.stderr)
        requested = cores or 1
    return max(1, min(requested, runs))
