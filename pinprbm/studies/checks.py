"""Whether a run of a study gave a result: the status of every sweep run and uncertainty sample.

A run's :class:`RunStatus` is one of

- ``failed``: no result. The run raised one of :data:`FAILURES`, left a frame of the
  exoskeleton unsolved (:func:`pinprbm.lift.quality.exoskeleton_check`), or solved to a state
  the device cannot be in on a person (the limits below). Its outcomes are not given as numbers;
  ``failure`` says why, with the values found.
- ``warning``: a result, to be read with ``warning``: the springs' pieces follow the bend
  coarsely (:func:`pinprbm.lift.quality.exoskeleton_joint_check`, past
  :data:`~pinprbm.beams.shape_checks.COARSE_JOINT_DEG`), or frames are unstable equilibria (a
  real device leaves them).
- ``ok``: every check passed.

The limits of what the device can do. The model itself has none: the hands follow the markers
whatever the load, the PRBM pieces are rigid along their length, the strings do not stretch
and the stiff interface bushings pass on any force, so an over-tight string
(``string_rest_length=0.01``: 22 kN on stoop1) converges, to loads no person wears:

- :data:`STRING_LIMIT` ``string_tension``: the strings' pull on the gloves, both together in a
  frame, at most the weight of the subject and the box, (m_subject + m_box) g. The hands hold
  what the strings pull; arms that hold more than the whole body and the box (what they carry
  hanging from a bar with the box in hand) hold no lift. The bundled device pulls 254 N at most
  on stoop1 (docs/sweep.md), about a quarter of its 947 N.
- :data:`FLEXION_LIMIT` ``l5s1_flexion``: the flexion moment the device causes at L5/S1 (where
  the moment with it is flexion, the smaller of that flexion and the device's change of the
  moment), at most the peak extension moment of the same frames without it. Beyond, the device
  pulls the trunk backwards harder than the lift's heaviest moment pulls it forwards: the
  trunk's flexors would then work harder against the device than the back extensors do in the
  lift itself, which no assist is built for. The bundled device causes none on stoop1 (its
  moment there dips to -1.9 N m in quiet standing, as the trial's own does without it).
- ``exo_wound_joint``: a joint of the springs wound past :data:`WOUND_JOINT_DEG`, a loop of the
  strip within one piece (:func:`pinprbm.beams.shape_checks.shape_warnings`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..beams.shape_checks import WOUND_JOINT_DEG
from ..body.anthropometry import GRAVITY
from ..errors import PinprbmError
from ..lift.pipeline import LiftResult
from ..lift.quality import Check, exoskeleton_check, exoskeleton_joint_check

#: Errors that make a run fail (counted and reported); any other (a bug) stops the study.
FAILURES = (PinprbmError, np.linalg.LinAlgError, FloatingPointError)
#: Largest pull of both strings together, in (m_subject + m_box) g (see the module doc).
STRING_LIMIT = 1.0
#: Largest L5/S1 flexion moment the exoskeleton causes, in the peak extension moment of the
#: same frames without it (see the module doc).
FLEXION_LIMIT = 1.0


@dataclass(frozen=True)
class RunStatus:
    """What a run of a study gave.

    Attributes:
        failure: Why the run gave no result (None: it gave one).
        warning: What its result is to be read with (None: nothing).
    """

    failure: str | None = None
    warning: str | None = None

    @property
    def status(self) -> str:
        """``failed``, ``warning`` or ``ok``."""
        return "failed" if self.failure else "warning" if self.warning else "ok"

    def columns(self) -> dict[str, str]:
        """The table's ``status``, ``failure`` and ``warning`` columns (empty: none)."""
        return {"status": self.status, "failure": self.failure or "",
                "warning": self.warning or ""}


def error_status(error: BaseException) -> RunStatus:
    """The status of a run that raised `error` (one of :data:`FAILURES`)."""
    return RunStatus(failure=f"{type(error).__name__}: {error}")


def run_status(result: LiftResult, without: LiftResult, subject_mass: float) -> RunStatus:
    """The status of a run with the exoskeleton (see the module doc).

    Args:
        result: The run with the exoskeleton.
        without: The run of the same frames without it.
        subject_mass: The subject's mass [kg].
    """
    fatal, warnings = exoskeleton_checks(result, without, subject_mass)
    return RunStatus(_failed(fatal), _failed(warnings))


def exoskeleton_checks(result: LiftResult, without: LiftResult, subject_mass: float
                       ) -> tuple[list[Check], list[Check]]:
    """The checks of a run with the exoskeleton: (those that fail it, those that warn).

    Over the solved frames; with none solved, only the unsolved frames' check.
    """
    unsolved = exoskeleton_check(result)
    device = result.device
    solved = device.converged
    if not solved.any():
        return [unsolved], []
    fatal = [unsolved, _string_check(result, solved, subject_mass),
             _flexion_check(result, without, solved)]
    stable = Check("exo_unstable_frames", float(np.sum(solved & ~device.stable)),
                   0.0, "frames", f"exoskeleton frames in an unstable equilibrium (of "
                   f"{int(solved.sum())} solved: a real device leaves them)")
    warnings = [stable]
    if np.isfinite(device.largest_joint_angle_deg[solved]).any():  # a device with PRBM beams
        angles = np.where(solved, device.largest_joint_angle_deg, -np.inf)
        worst = int(np.argmax(angles))
        fatal.append(Check("exo_wound_joint", float(angles[worst]), WOUND_JOINT_DEG, "deg",
                           f"largest joint angle of the exoskeleton's springs (frame {worst}; "
                           "past it a loop of the strip within one piece)"))
        warnings.insert(0, exoskeleton_joint_check(result))
    return fatal, warnings


def _string_check(result: LiftResult, solved: np.ndarray, subject_mass: float) -> Check:
    box = result.options.box_mass if result.options is not None else 0.0
    limit = STRING_LIMIT * (subject_mass + (box or 0.0)) * GRAVITY
    tensions = result.device.string_tensions  # (frames, strings)
    pull = np.where(solved, tensions.sum(axis=1), -np.inf) if tensions.size else np.zeros(1)
    frame = int(np.argmax(pull))
    return Check("string_tension", float(max(pull[frame], 0.0)), limit, "N",
                 f"largest pull of the strings on the hands (frame {frame}), against the "
                 f"weight of the subject and the box, {subject_mass:.1f} + {box or 0.0:.1f} kg")


def _flexion_check(result: LiftResult, without: LiftResult, solved: np.ndarray) -> Check:
    moment, before = result.l5s1_extension, without.l5s1_extension
    caused = np.minimum(-moment, before - moment)  # flexion, as far as the device made it
    flexion = np.where(solved, caused, -np.inf)
    frame = int(np.argmax(flexion))
    return Check("l5s1_flexion", float(max(flexion[frame], 0.0)),
                 FLEXION_LIMIT * float(np.nanmax(before)), "N m",
                 f"largest L5/S1 flexion moment the exoskeleton causes (frame {frame}: "
                 f"{moment[frame]:.1f} N m with it, {before[frame]:.1f} without), against the "
                 "peak extension moment of these frames without it")


def _failed(checks: list[Check]) -> str | None:
    return "; ".join(check.line() for check in checks if not check.passed) or None
