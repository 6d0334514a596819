"""What studies share (sweep, uncertainty): which frames, where the runs go, failed runs."""

from __future__ import annotations

import os
import sys

from ..errors import InvalidInputError, StudyFailedError

__all__ = ["RAW_DYNAMICS", "StudyFailedError", "add_study_arguments", "frame_span", "report_runs",
           "study_executor", "worker_count"]


def add_study_arguments(parser) -> None:
    """Add --frames and the exclusive pair --jobs / --scheduler."""
    parser.add_argument(
        "--frames", metavar="START:STOP",
        help="only frames START to STOP-1 of the trial (a shorter study), counted from 0 at "
        "its first frame; no negative numbers: the last 20 of a trial of N frames are N-20:N",
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=int, default=1, metavar="N",
                       help="local worker processes (default 1: in this process)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on the Dask cluster of this scheduler (tcp://host:port)")


#: Said by every study's summary: its runs are the raw inverse dynamics.
RAW_DYNAMICS = ("  inverse dynamics: raw, the device as its fitting has it (a study does not run "
                "the residual reduction of pinprbm lift, nor fit the device to the subject: its "
                "L5/S1 figures compare with pinprbm lift --no-residual-reduction --device-fit "
                "none)")


def frame_span(text: str | None) -> tuple[int, int] | None:
    """The frames ``(start, stop)`` of ``--frames START:STOP``, or None for the whole trial.

    Frames count from 0 at the trial's first; a negative number (Python's "from the end") is
    refused, so that no span is read otherwise than meant.

    Raises:
        InvalidInputError: Not two whole numbers around a colon, or a negative one.
    """
    if text is None:
        return None
    start, _, stop = text.partition(":")  # without a colon, stop is "": not a number
    try:
        span = int(start), int(stop)
    except ValueError:
        raise InvalidInputError(f"--frames '{text}' must be START:STOP (frame numbers)") from None
    if min(span) < 0:
        raise InvalidInputError(
            f"--frames {text}: frames count from 0 at the trial's first, and a negative number "
            "(from the end) is not taken; give START:STOP with 0 <= START < STOP: the last 20 "
            "frames of a trial of N frames are N-20:N"
        )
    return span


def study_executor(args, runs: int, command: str):
    """The executor of --jobs or --scheduler (None: this process), and where it runs.

    Args:
        args: Parsed options of :func:`add_study_arguments`.
        runs: The study's runs (no more workers than runs).
        command: The command (``sweep``, ``uncertainty``), for its warnings.

    Returns:
        The executor (to shut down after the study), and ``on ADDRESS`` or ``N job(s)``.
    """
    from ..studies.executors import dask_executor, local_executor

    jobs = worker_count(args.jobs, runs, command)
    if args.scheduler:
        return dask_executor(args.scheduler), f"on {args.scheduler}"
    return (local_executor(jobs) if jobs > 1 else None), f"{jobs} job(s)"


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


def report_runs(command: str, runs: list[tuple[str, str | None, str | None]],
                noun: str = "runs", others: list[tuple[str, str | None, str | None]] = ()
                ) -> None:
    """Warn on stderr of each run that failed or warns; refuse a study whose every run failed.

    Args:
        command: The command (``sweep``, ``uncertainty``).
        runs: ``(name, failure, warning)`` of each run of the study (None: no such).
        noun: What the message calls them.
        others: The same of runs warned of but not counted (a sweep's baselines, an
            uncertainty study's nominal run): the study's result is in `runs`.

    Raises:
        StudyFailedError: Every one of `runs` failed (the first named, with its reason).
    """
    for name, failure, warning in [*others, *runs]:
        if failure:
            print(f"pinprbm {command}: warning: {name} failed: {failure}", file=sys.stderr)
        elif warning:
            print(f"pinprbm {command}: warning: {name}: {warning}", file=sys.stderr)
    failed = [(name, failure) for name, failure, _ in runs if failure]
    if runs and len(failed) == len(runs):
        name, failure = failed[0]
        raise StudyFailedError(f"all {len(runs)} {noun} failed (no result to write); the "
                               f"first, {name}: {failure}")
