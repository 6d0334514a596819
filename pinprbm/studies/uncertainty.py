"""Uncertainty study: how sure the exoskeleton's effect is, and which inputs drive it.

:func:`run_uncertainty` draws samples of the uncertain inputs (:mod:`.sampling`), runs the
trial without and with the exoskeleton for each (:func:`run_sample`, on the executors of
:func:`pinprbm.studies.executors.run_tasks`), and returns an :class:`UncertaintyResult`:
bands (5th, 50th and 95th percentiles over the samples) of the L5/S1 extension moment, of
the compression with the back extensors and of the compression with the lumbar muscles
(:mod:`pinprbm.spine`, with the default muscle model), frame by frame; the bands of each
sample's peaks and of its relief (the exoskeleton's cut of the peak moment, in % of the peak
without it); and the drivers, each input's rank correlation with the relief (what to measure
better). One run at the nominal inputs comes with it, for comparison.

The inputs and their default ranges, each with its source: :mod:`.ranges`; the result, its
bands and tables: :mod:`.bands` (both importable from here too, as in earlier releases). A
study is one :class:`UncertaintyStudy`::

    inputs = SweepInputs.from_trial(TrialInputs.bundled("stoop1"))
    study = UncertaintyStudy(study_ranges(inputs), samples=8, seed=1, frames=(60, 120))
    result = run_uncertainty(inputs, study)

A sample fails when its run raises a pinprbm error (an input the pipeline refuses, an
equilibrium not found from scratch), leaves a frame of the exoskeleton unsolved (its loads
NaN) or solves to loads beyond what the device can do (:mod:`.checks`: an over-tight string
pulling harder than the subject and the box weigh, say): it is counted, named with its inputs
and the reason, and left out of the bands and the drivers, never dropped in silence. A sample
whose result comes with a warning (the springs' pieces bent coarsely, an unstable frame) is
kept, and named with it. An error of another kind (a bug) stops the study.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..body.anthropometry import DE_LEVA_MALE
from ..errors import InvalidInputError, argument
from ..exo.assembly import fitting_path
from ..lift.exoskeleton import TrialExoskeleton
from ..lift.pipeline import LiftResult, compute_kinematics, run_lift
from .bands import (
    CASES,
    PERCENTILES,
    Driver,
    SampleOutcome,
    UncertaintyResult,
    bands_rows,
    percentiles,
    sample_rows,
)
from .checks import FAILURES, error_status, run_status
from .executors import run_tasks
from .inputs import SweepInputs, check_frames, frame_loads
from .parameters import PARAMETERS, check_run_count
from .perturbations import foot_fitting, with_marker_noise, with_segments
from .ranges import (
    DEFAULT_RANGES,
    STUDY_PARAMETERS,
    DefaultRange,
    applies,
    input_table,
    known_inputs,
    nominal_value,
    parameter,
    parse_range,
    study_ranges,
)
from .sampling import Range, draw
from .sweep import Design

__all__ = [  # with the names of .ranges and .bands that earlier releases had here
    "CASES", "DEFAULT_RANGES", "LOOSE_ARGUMENTS", "PERCENTILES", "STUDY_PARAMETERS",
    "DefaultRange", "Driver", "Range", "SampleOutcome", "SamplePoint", "SweepInputs",
    "UncertaintyResult", "UncertaintyStudy", "applies", "bands_rows", "input_table",
    "known_inputs", "nominal_value", "parameter", "parse_range", "percentiles", "run_sample",
    "run_uncertainty", "sample_rows", "study_ranges",
]


@dataclass(frozen=True)
class SamplePoint:
    """One run of the study: the inputs' values of a sample.

    Attributes:
        index: The sample's number (from 0); -1: the nominal run.
        values: ``(input, value)`` pairs in the inputs' units.
        seed: The study's seed (with `index`, the seed of its marker noise).
        frames: ``(start, stop)`` or None: the frames run.
    """

    index: int
    values: tuple[tuple[str, float], ...]
    seed: int = 0
    frames: tuple[int, int] | None = None

    def __repr__(self) -> str:
        if self.index < 0:
            return "the nominal run"
        shown = ", ".join(f"{n}={v:.4g}" for n, v in self.values[:4])
        more = f", ... ({len(self.values)} inputs)" if len(self.values) > 4 else ""
        return f"sample {self.index} ({shown}{more})"



def run_sample(inputs: SweepInputs, point: SamplePoint) -> SampleOutcome:
    """Run the trial without and with the exoskeleton at one sample's inputs.

    The kinematics (inverse kinematics of the markers, noisy if ``marker_noise``) are
    computed once and shared by the two runs (and by every sample of this process that
    changes neither the markers, the segments nor the cut-off: a study of the device's inputs
    alone computes them once, see :meth:`SweepInputs.kinematics
    <pinprbm.studies.sweep.SweepInputs.kinematics>`, and with the lift options as given its run
    without the exoskeleton too, :meth:`~pinprbm.studies.sweep.SweepInputs.baseline`); the
    external loads come from the whole trial (a box plate's reading needs its quiet start) and
    are then cut to the frames.

    Returns:
        The outcome; a sample whose run raises one of :data:`~.checks.FAILURES`, or that fails
        the checks of :func:`~.checks.run_status` (a frame of the exoskeleton unsolved, loads
        beyond what the device can do), comes back with its ``failure``, not as an error.
    """
    start = time.perf_counter()
    values = dict(point.values)
    try:
        runs = _run_point(inputs, point, values)
    except FAILURES as error:
        return SampleOutcome(point.index, values, failure=error_status(error).failure,
                             wall_time=time.perf_counter() - start)
    status = run_status(runs[CASES.index("exo")], runs[CASES.index("no_exo")],
                        inputs.subject.mass)
    muscles = (None if any(r.spine is None for r in runs)
               else np.stack([r.spine.compression for r in runs]))
    return SampleOutcome(point.index, values,
                         np.stack([r.l5s1_extension for r in runs]),
                         np.stack([r.l5s1_compression_with_extensors for r in runs]),
                         status.failure, time.perf_counter() - start, status.warning, muscles)


def _run_point(inputs: SweepInputs, point: SamplePoint,
               values: dict[str, float]) -> tuple[LiftResult, LiftResult]:
    """The runs of one sample without and with the exoskeleton (the order of :data:`CASES`)."""
    design = Design(tuple((n, v) for n, v in values.items() if n in PARAMETERS))
    options = design.lift_options(inputs.lift)
    subject = with_segments(
        inputs.subject,
        {s: values[f"mass_{s}"] for s in DE_LEVA_MALE if f"mass_{s}" in values},
        {s: values[f"com_{s}"] for s in DE_LEVA_MALE if f"com_{s}" in values},
    )
    rng = np.random.default_rng([point.seed, point.index + 1])  # its own stream per sample
    noisy = with_marker_noise(inputs.trial, 1e-3 * values.get("marker_noise", 0.0), rng)
    trial = noisy if point.frames is None else noisy.slice(*point.frames)
    if noisy is inputs.trial and subject is inputs.subject:  # the markers and segments as given
        kinematics, loads, without = inputs.baseline(trial, options, point.frames)
    else:
        loads = frame_loads(noisy, options, point.frames)
        kinematics = compute_kinematics(trial, subject, options)
        without = run_lift(trial, subject, options, kinematics=kinematics, loads=loads)
    urdf, fitting = inputs.device
    if "foot_attachment_height" in values:
        fitting = fitting_path(urdf, fitting)
    with foot_fitting(fitting, values.get("foot_attachment_height")) as fitting:
        exo = TrialExoskeleton(subject.human,
                               design.exoskeleton_options(inputs.exoskeleton_options),
                               exoskeleton=urdf, fitting=fitting, device_fit="none")
    with_exo = run_lift(trial, subject, options, exo, kinematics=kinematics, loads=loads)
    return without, with_exo



@dataclass(frozen=True)
class UncertaintyStudy:
    """An uncertainty study: which inputs vary over which ranges, how they are sampled.

    Attributes:
        ranges: The uncertain inputs (e.g. :func:`~.ranges.study_ranges`).
        samples: How many samples (at least 2); each is two runs, without and with the
            exoskeleton, and one nominal sample is run besides.
        seed: Seed of the sampling and of the marker noise.
        method: ``lhs`` (Latin hypercube) or ``random``.
        frames: ``(start, stop)``: only these frames of the trial (None: all of it).
        allow_large: Allow more than :data:`~.parameters.MAX_RUNS` runs.

    Raises:
        InvalidInputError: A range outside its input's range, too many runs (counted first).
        NotFoundError: An unknown input.
    """

    ranges: tuple[Range, ...]
    samples: int
    seed: int = 0
    method: str = "lhs"
    frames: tuple[int, int] | None = None
    allow_large: bool = False

    def __post_init__(self):
        object.__setattr__(self, "ranges", tuple(self.ranges))
        if self.frames is not None:
            object.__setattr__(self, "frames", tuple(self.frames))
        for r in self.ranges:
            param = parameter(r.name)
            param.check(r.low)
            param.check(r.high)
        if isinstance(self.samples, int) and not isinstance(self.samples, bool):
            check_run_count(self.runs, self.allow_large, "uncertainty study",
                            f"give fewer {argument('samples')}")

    @property
    def runs(self) -> int:
        """Runs of the trial the study makes: two per sample and the nominal sample."""
        return 2 * (self.samples + 1)


#: The loose arguments of :func:`run_uncertainty` of earlier releases, in their order.
LOOSE_ARGUMENTS = ("samples", "seed", "method", "frames", "jobs", "client", "progress",
                   "allow_large")


def run_uncertainty(
    inputs: SweepInputs,
    study: UncertaintyStudy | Sequence[Range],
    *loose,
    executor=None,
    progress: Callable[[int, int], None] | None = None,
    **deprecated,
) -> UncertaintyResult:
    """Run an uncertainty study (see the module doc).

    Args:
        inputs: Trial, subject, resolved lift options (box mass set) and base exoskeleton
            options: the nominal run.
        study: The study. Deprecated: its ranges, with the other fields as loose arguments
            ``samples, seed=0, method="lhs", frames=None`` (and ``allow_large=``) as in
            earlier releases.
        loose: Deprecated: see `study`.
        executor: Where the runs go (:mod:`.executors`); None: in this process.
        progress: Called as ``progress(done, total)`` after each run (the samples and the
            nominal run).
        deprecated: ``jobs=`` and ``client=`` of earlier releases
            (:func:`~.executors.run_tasks`), or the loose fields of `study`.

    Raises:
        InvalidInputError: Bad ranges, samples or frames, too many runs (counted first).
        NotFoundError: An unknown input.
        RunError: A sample raised an error that is not a failure of the sample (a bug).
    """
    start = time.perf_counter()
    if not isinstance(study, UncertaintyStudy):
        study, deprecated, progress = _loose_study(study, loose, deprecated, progress)
    elif loose:
        raise InvalidInputError(
            f"run_uncertainty takes the study and {argument('executor')}, "
            f"{argument('progress')} by name; got {len(loose)} more arguments")
    frames = study.frames
    check_frames(inputs.trial, frames)
    nominal = {r.name: nominal_value(inputs, r.name) for r in study.ranges}  # before any run
    drawn = draw(study.ranges, study.samples, study.seed, study.method)
    points = [SamplePoint(-1, (), drawn.seed, frames)] + [
        SamplePoint(i, tuple(row.items()), drawn.seed, frames)
        for i, row in enumerate(drawn.rows())
    ]
    outcomes = run_tasks(run_sample, inputs, points, executor, progress, **deprecated)
    time_s = inputs.trial.time if frames is None else inputs.trial.time[frames[0]:frames[1]]
    return UncertaintyResult(drawn, time_s.copy(), outcomes[1:], outcomes[0],
                             time.perf_counter() - start, nominal)


def _loose_study(ranges, loose: tuple, keywords: dict, progress):
    """The study, the executor's deprecated keywords and the progress of the loose form."""
    if len(loose) > len(LOOSE_ARGUMENTS) - 1:
        raise TypeError(f"run_uncertainty takes at most {len(LOOSE_ARGUMENTS) + 1} arguments")
    given = dict(zip(LOOSE_ARGUMENTS, loose, strict=False))
    twice = sorted(set(given) & set(keywords))
    unknown = sorted(set(keywords) - set(LOOSE_ARGUMENTS))
    if twice or unknown or "samples" not in {*given, *keywords}:
        raise TypeError(f"run_uncertainty: arguments given twice {twice}, unknown {unknown}, "
                        "or no samples; give an UncertaintyStudy")
    given.update(keywords)
    warnings.warn("run_uncertainty(inputs, ranges, samples, ...) is deprecated: give "
                  "run_uncertainty(inputs, UncertaintyStudy(ranges, samples, ...))",
                  DeprecationWarning, stacklevel=3)
    executor_keywords = {k: given.pop(k) for k in ("jobs", "client") if given.get(k) is not None}
    progress = given.pop("progress", None) or progress
    return UncertaintyStudy(tuple(ranges), **given), executor_keywords, progress
