"""Design studies: the lifting trial with the exoskeleton for every combination of parameters.

A sweep is a list of :class:`Design` (one value per swept parameter of :mod:`.parameters`, or
the baseline without the exoskeleton), made by :func:`plan` from ``NAME=VALUES`` arguments or
by :func:`designs_of` from rows of values. :func:`run_design` runs one design on a
:class:`~.inputs.SweepInputs` (trial, subject, pipeline and base exoskeleton options) and
returns one row of outcomes with the run's status (:mod:`.checks`: a run that fails, or
solves beyond what the device can do, has no results); :func:`run_sweep` runs them all, on an
executor of :mod:`.executors` (this process, local processes or a Dask cluster)::

    inputs = SweepInputs.from_trial(TrialInputs.bundled("stoop1"))
    rows = run_sweep(inputs, SweepStudy(plan(["lower_stiffness=1.4,1.6"]), frames=(60, 120)))

The parameters, their units and ranges: :data:`.parameters.PARAMETERS` (importable from here
too, as are the inputs' names, for the callers of earlier releases).
"""

from __future__ import annotations

import csv
import io
import itertools
import math
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from ..atomic import check_output, write_atomic
from ..errors import InvalidInputError
from ..exo.assembly import ExoskeletonOptions
from ..lift.exoskeleton import TrialExoskeleton
from ..lift.pipeline import LiftOptions, LiftResult, run_lift
from .checks import FAILURES, RunStatus, error_status, run_status
from .executors import run_tasks
from .inputs import SweepInputs, check_frames, frame_loads
from .parameters import (
    HARD_MAX_RUNS,
    MAX_RUNS,
    PARAMETERS,
    PER_DEGREE,
    UNIT_TAGS,
    Parameter,
    check_run_count,
    count_runs,
    parameter,
    parameter_table,
    parse_assignment,
    parse_values,
    with_lift_values,
)

__all__ = [  # with the names of .parameters and .inputs that earlier releases had here
    "COUNTS", "HARD_MAX_RUNS", "MAX_RUNS", "PARAMETERS", "PER_DEGREE", "UNIT_TAGS", "Design",
    "Parameter", "SweepInputs", "SweepStudy", "check_frames", "check_run_count",
    "columns_of", "count_runs", "designs_of", "frame_loads",
    "outcomes", "parameter", "parameter_table", "parse_assignment", "parse_values", "plan",
    "rows_text", "run_design", "run_sweep", "write_rows",
]

@dataclass(frozen=True, init=False)
class Design:
    """One run of a sweep.

    Attributes:
        values: ``(parameter name, value)`` pairs, values in the command-line units.
        worn: False: the baseline without the exoskeleton (only lift options apply). Its old
            name ``exoskeleton`` (a keyword and an attribute) is deprecated for one release.
    """

    values: tuple[tuple[str, object], ...]
    worn: bool

    def __init__(self, values: tuple[tuple[str, object], ...] = (), worn: bool = True, *,
                 exoskeleton: bool | None = None):
        if exoskeleton is not None:
            warnings.warn("Design(exoskeleton=...) is deprecated: use worn=...",
                          DeprecationWarning, stacklevel=2)
            worn = exoskeleton
        object.__setattr__(self, "values", tuple(values))
        object.__setattr__(self, "worn", bool(worn))

    @property
    def exoskeleton(self) -> bool:
        """Deprecated name of :attr:`worn`."""
        warnings.warn("Design.exoskeleton is deprecated: use worn", DeprecationWarning,
                      stacklevel=2)
        return self.worn

    def __repr__(self) -> str:
        text = ", ".join(f"{k}={v:g}" if not isinstance(v, str) else f"{k}={v}"
                         for k, v in self.values)
        return f"Design({text or 'defaults'}{'' if self.worn else ', no exoskeleton'})"

    def exoskeleton_options(self, base: ExoskeletonOptions | None = None) -> ExoskeletonOptions:
        """The exoskeleton options of this design, changed from `base`.

        Raises:
            InvalidInputError: A foot bushing rate for feet held by the hard attachment (it
                would change nothing).
        """
        base = base or ExoskeletonOptions()
        changes, rates = {}, dict(base.interface_stiffness)
        for name, value in self.values:
            param = PARAMETERS[name]
            if param.option is not None:
                changes[param.option] = value
            for joint in param.joints:
                rates[joint] = value * param.to_si
        options = base.with_changes(**changes, interface_stiffness=rates)
        if "foot_stiffness" in changes and options.foot_attachment != "bushing":
            raise InvalidInputError(
                "foot_stiffness acts only with the bushing foot attachment, and this design's "
                f"is {options.foot_attachment!r}: add foot_attachment=bushing"
            )
        return options

    def lift_options(self, base: LiftOptions) -> LiftOptions:
        """The pipeline options of this design, changed from `base`."""
        return with_lift_values(base, self.values)


def plan(
    assignments: list[str], baseline: bool = False, allow_large: bool = False
) -> list[Design]:
    """Every combination of the ``NAME=VALUES`` assignments (the first varies slowest).

    Args:
        assignments: E.g. ``["lower_stiffness=1.2:2.0:5", "lower_pieces=5,10"]``; none: one
            run of the default design.
        baseline: Also a run without the exoskeleton (one per value of the lift parameters).
        allow_large: Allow more than :data:`MAX_RUNS` runs (up to :data:`HARD_MAX_RUNS`).

    Raises:
        InvalidInputError: A malformed assignment, a parameter given twice, or too many runs
            (counted before any is built); NotFoundError: an unknown parameter.
    """
    check_run_count(count_runs(assignments, baseline), allow_large)
    parsed = [parse_assignment(a) for a in assignments]
    names = [p.name for p, _ in parsed]
    repeated = {n for n in names if names.count(n) > 1}
    if repeated:
        raise InvalidInputError(f"parameter {', '.join(sorted(repeated))} given more than once")
    designs = [
        Design(tuple(zip(names, combination, strict=True)))
        for combination in itertools.product(*(values for _, values in parsed))
    ]
    for design in designs:
        design.exoskeleton_options()  # the options check their own combinations
    if baseline:
        lift_only = {
            tuple((n, v) for n, v in d.values if PARAMETERS[n].lift_option is not None)
            for d in designs
        }
        designs += [Design(values, worn=False) for values in sorted(lift_only)]
    return designs


def designs_of(rows: Iterable[Mapping[str, float]]) -> list[Design]:
    """One design per row of parameter values, e.g. samples' (:meth:`.sampling.Samples.rows`).

    So any sweep parameter can be sampled instead of swept::

        samples = draw([Range("lower_stiffness", 1.44, 1.76)], 20, seed=1)
        rows = run_sweep(inputs, designs_of(samples.rows()))

    Raises:
        NotFoundError: A name that is no sweep parameter.
        InvalidInputError: A value out of its parameter's range, or a piece count that is not
            a whole number.
    """
    designs = []
    for row in rows:
        values = []
        for name, value in row.items():
            param = parameter(name)
            if param.kind is int and value != round(value):
                raise InvalidInputError(f"{name} counts pieces: {value:g} is not a whole number")
            value = round(value) if param.kind is int else value
            param.check(value)
            values.append((name, value))
        design = Design(tuple(values))
        design.exoskeleton_options()  # the options check their own combinations
        designs.append(design)
    return designs



@dataclass(frozen=True)
class SweepStudy:
    """A sweep: its designs, and the frames of the trial they run on.

    Attributes:
        designs: The runs (:func:`plan`, :func:`designs_of`).
        frames: ``(start, stop)``: only these frames of the trial (None: all of it).
    """

    designs: tuple[Design, ...]
    frames: tuple[int, int] | None = None

    def __post_init__(self):
        object.__setattr__(self, "designs", tuple(self.designs))
        if self.frames is not None:
            object.__setattr__(self, "frames", tuple(self.frames))


def run_sweep(
    inputs: SweepInputs,
    study: SweepStudy | Sequence[Design],
    frames: tuple[int, int] | None = None,
    executor=None,
    progress: Callable[[int, int], None] | None = None,
    **deprecated,
) -> list[dict[str, float]]:
    """Run every design; return their rows in the designs' order, all or none.

    Each row says how its run went (``status``: ``ok``, ``warning`` or ``failed``, with its
    ``failure`` or ``warning``; see :mod:`pinprbm.studies.checks`): a run that fails, or
    solves to loads beyond what the device can do, is a row without results, not an error.

    Args:
        inputs: Trial, subject and base options, shared by every run.
        study: The designs and frames; or the designs alone (a list), with `frames`.
        frames: ``(start, stop)`` with a list of designs (a study has its own).
        executor: Where the runs go (:mod:`.executors`: :func:`~.executors.local_executor`,
            :func:`~.executors.dask_executor`, any ``concurrent.futures.Executor``); None:
            in this process.
        progress: Called as ``progress(done, total)`` after each run.
        deprecated: ``jobs=`` and ``client=`` of earlier releases (see
            :func:`~.executors.run_tasks`).

    Raises:
        RunError: A run raised an error that is no failure of the run (a bug; the others are
            cancelled, nothing is returned).
        InvalidInputError: `frames` not within the trial, or given with a study.
    """
    if isinstance(study, SweepStudy):
        if frames is not None:
            raise InvalidInputError(
                "frames are given by the SweepStudy (its frames), not beside it")
    else:
        study = SweepStudy(tuple(study), frames)
    check_frames(inputs.trial, study.frames)
    return run_tasks(partial(run_design, frames=study.frames), inputs, list(study.designs),
                     executor, progress, **deprecated)


def run_design(
    inputs: SweepInputs, design: Design, frames: tuple[int, int] | None = None
) -> dict[str, float | str]:
    """Run the lifting trial for one design; return its row of outcomes.

    Args:
        inputs: Trial, subject and base options.
        design: The design (or the baseline).
        frames: ``(start, stop)``: only these frames of the trial (a shorter study).

    Returns:
        ``exoskeleton`` (1 or 0), the parameter columns the design sets, the run's ``status``,
        ``failure`` and ``warning`` (:class:`~.checks.RunStatus`: a run with the exoskeleton is
        checked against the run of the same frames without it), the outcomes of
        :func:`outcomes`, the pipeline's stage times ``<stage>_time_s`` and ``wall_time_s``
        (the run with the exoskeleton's set-up and its check) [s]. The kinematics' stages
        (``inverse_kinematics_time_s``, ``filtering_time_s``) are 0 in a run that took them
        from an earlier run (see :class:`SweepInputs`): the rows' times add up to the work done.
        A failed run's outcomes are NaN but for its frame counts (:data:`COUNTS`); a run that
        raised one of :data:`~.checks.FAILURES` has no outcomes, only its status and wall time.

    Raises:
        InvalidInputError: `frames` not within the trial.
    """
    if frames is not None:
        check_frames(inputs.trial, frames)
    row: dict = {"exoskeleton": float(design.worn)}
    row.update({PARAMETERS[name].column: value for name, value in design.values})
    start = time.perf_counter()
    try:
        row.update(_run_row(inputs, design, frames, start))
    except FAILURES as error:
        row.update(error_status(error).columns())
        row["wall_time_s"] = time.perf_counter() - start
    return row


def _run_row(inputs: SweepInputs, design: Design, frames: tuple[int, int] | None,
             start: float) -> dict[str, float | str]:
    """The status, outcomes and times of one design's run (see :func:`run_design`)."""
    trial = inputs.trial
    options = design.lift_options(inputs.lift)
    loads = None
    if frames is not None:
        loads = frame_loads(trial, options, frames)
        trial = trial.slice(*frames)
    exo = None
    if design.worn:
        options_of_design = design.exoskeleton_options(inputs.exoskeleton_options)
        exo = TrialExoskeleton(inputs.subject.human, options_of_design,
                               exoskeleton=inputs.device[0], fitting=inputs.device[1],
                               device_fit="none")
    kinematics, shared = inputs.kinematics(trial, options, frames)
    result = run_lift(trial, inputs.subject, options, exo, loads=loads, kinematics=kinematics)
    status = RunStatus()
    if design.worn:
        without = inputs.baseline(trial, options, frames)[2]
        status = run_status(result, without, inputs.subject.mass)
    row: dict = status.columns()
    results = outcomes(result)
    row.update(results if status.failure is None
               else {k: v if k in COUNTS else math.nan for k, v in results.items()})
    for stage, seconds in result.timings.items():
        row[f"{stage}_time_s"] = 0.0 if shared and stage in kinematics.timings else seconds
    row["wall_time_s"] = time.perf_counter() - start
    return row


#: The outcomes a failed run keeps: its frames, and those solved and stable.
COUNTS = ("frames", "frames_converged", "frames_stable")


def outcomes(result: LiftResult) -> dict[str, float]:
    """Summary of one run: L5/S1, peak interface loads, string tensions, convergence.

    Keys: ``frames``, ``peak_l5s1_extension_Nm``, ``peak_l5s1_time_s``,
    ``mean_l5s1_extension_Nm``, ``peak_l5s1_compression_with_extensors_N``,
    ``peak_l5s1_muscles_compression_N`` (with the muscle model, :mod:`pinprbm.spine`); with the
    exoskeleton also ``peak_<interface>_force_N`` (largest |force| over the frames),
    ``peak_<root interface>_moment_Nm`` (the first interface, the only one through which the
    device passes a moment: the bundled device's pelvis), ``peak_<side>_string_tension_N``,
    ``largest_exo_joint_angle_deg``, ``frames_converged``,
    ``frames_stable``.
    """
    m = result.l5s1_extension
    solved = np.isfinite(m)  # frames whose exoskeleton failed are NaN: a result, not an error
    k = int(np.argmax(np.where(solved, m, -np.inf)))
    row = {
        "frames": float(m.size),
        "peak_l5s1_extension_Nm": float(m[k]),
        "peak_l5s1_time_s": float(result.time[k] - result.time[0]) if solved[k] else math.nan,
        "mean_l5s1_extension_Nm": float(np.mean(m[solved])) if solved.any() else math.nan,
        "peak_l5s1_compression_with_extensors_N": _peak(result.l5s1_compression_with_extensors),
    }
    if result.spine is not None:
        row["peak_l5s1_muscles_compression_N"] = _peak(result.spine.compression)
    device = result.device
    if device is None:
        return row
    for k, interface in enumerate(device.interfaces):
        row[f"peak_{interface}_force_N"] = _peak(device.force(interface))
        if k == 0:  # the root interface, first: the others are point contacts, with no moment
            moment = device.wrench(interface)[:, 3:]
            row[f"peak_{interface}_moment_Nm"] = _peak(np.linalg.norm(moment, axis=1))
    for string in device.strings:
        row[f"peak_{string}_tension_N"] = _peak(device.tension(string))
    row["largest_exo_joint_angle_deg"] = _peak(device.largest_joint_angle_deg)
    row["frames_converged"] = float(np.sum(device.converged))
    row["frames_stable"] = float(np.sum(device.converged & device.stable))
    return row


def _peak(values: np.ndarray) -> float:
    return float(np.nanmax(values)) if np.any(np.isfinite(values)) else math.nan


def columns_of(rows: list[dict]) -> list[str]:
    """Column names of the rows, in order of first appearance."""
    return list(dict.fromkeys(name for row in rows for name in row))


def rows_text(rows: list[dict]) -> str:
    """The rows as CSV text; cells a row lacks (a baseline's exoskeleton columns) and NaN empty."""
    names = columns_of(rows)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names)
    for row in rows:
        writer.writerow([_cell(row.get(name, math.nan)) for name in names])
    return buffer.getvalue()


def write_rows(rows: list[dict], path) -> Path:
    """Write the rows to a CSV file (:func:`rows_text`), whole or not at all.

    Raises:
        InvalidInputError: Not a .csv name, or its directory does not exist.
    """
    path = Path(path)
    check_output("output", path, (".csv",))
    return write_atomic(path, rows_text(rows))


def _cell(value) -> str:
    if isinstance(value, str):
        return value
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return f"{value:.6g}"
