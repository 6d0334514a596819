"""The device fitted to its wearer standing: its foot mounts where its strips hang.

A device is put on standing: the back attachment is strapped to the pelvis, the spring
elements hang from it, and each foot attachment is clamped on the foot bar where the strip's
tip is (the bar's clamp slides along it). Worn so, the device carries only its own weight in
that posture, whatever the wearer's build and stance; a strip held at both ends is unloaded in
that one posture, so the loads in others (the end of the lift, the stoop) are what the
device does.

:func:`fit_to_standing` does this for a human posture: it solves the device with its held tips
free (strings as in the fitting), reads where each tip hangs in its human segment's frame, and
returns the fitting with those points (:class:`StandingFit`). The device's URDF, its rest
shapes and rates are left as they are. Lengths in m.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..body.human import HumanModel
from ..body.postures import posture
from ..errors import InvalidInputError, NotConvergedError
from .assembly import Assembly, ExoskeletonOptions, fitting_path
from .equilibrium import ExoskeletonSolver
from .fitting import Fitting, read_fitting

#: How the lift fits the device to its wearer (:class:`~pinprbm.lift.exoskeleton.TrialExoskeleton`):
#: ``"trial"``, its foot mounts where its strips hang on the trial's first frame (the subject
#: standing with the device on); ``"none"``, the fitting's points as they are; ``"auto"``,
#: ``"trial"`` for the bundled device and ``"none"`` for a device or fitting of one's own.
DEVICE_FITS = ("auto", "trial", "none")


def resolved_fit(device_fit: str, exoskeleton, fitting) -> str:
    """``"trial"`` or ``"none"``: `device_fit` with ``"auto"`` decided (:data:`DEVICE_FITS`).

    Args:
        device_fit: One of :data:`DEVICE_FITS`.
        exoskeleton: The device's own URDF, or None: the bundled device.
        fitting: Its own fitting, or None.

    Raises:
        InvalidInputError: Not one of :data:`DEVICE_FITS`.
    """
    if device_fit not in DEVICE_FITS:
        raise InvalidInputError(f"device_fit must be one of {', '.join(DEVICE_FITS)}, not "
                                f"{device_fit!r}")
    if device_fit == "auto":
        return "trial" if exoskeleton is None and fitting is None else "none"
    return device_fit


@dataclass(frozen=True)
class StandingFit:
    """A fitting whose held tips are where the device's strips hang in one posture.

    Attributes:
        fitting: The fitting with the held tips moved (the rest as given).
        points: Held tip name -> (3,) its new point in its human segment's frame [m].
        shifts: Held tip name -> (3,) new point less the given one, that frame's axes [m].
        tilt_deg: How far the segment the device is worn on is turned from its upright pose
            (the human model's neutral standing) in the fitting posture [deg]: a device
            fitted on a stooped posture is unloaded there, not standing.
    """

    fitting: Fitting
    points: dict[str, np.ndarray]
    shifts: dict[str, np.ndarray]
    tilt_deg: float

    @property
    def shifts_mm(self) -> dict[str, float]:
        """Held tip name -> how far its point moved [mm]."""
        return {name: float(1e3 * np.linalg.norm(shift)) for name, shift in self.shifts.items()}

    def describe(self) -> str:
        """The mounts' shifts, one clause each (``left_foot 67 mm``)."""
        return ", ".join(f"{name} {shift:.0f} mm" for name, shift in self.shifts_mm.items())

    def as_dict(self) -> dict:
        """The report's entry: the posture's tilt [deg], each held tip's point and shift [m]."""
        tips = {tip.name: {"human_frame": tip.human_frame,
                           "point_m": self.points[tip.name].tolist(),
                           "shift_m": self.shifts[tip.name].tolist(),
                           "shift_mm": self.shifts_mm[tip.name]}
                for tip in self.fitting.held_tips}
        return {"tilt_deg": self.tilt_deg, "held_tips": tips}


def fit_to_standing(human: HumanModel, q_human: np.ndarray,
                    options: ExoskeletonOptions | None = None,
                    exoskeleton: str | Path | None = None,
                    fitting: str | Path | Fitting | None = None) -> StandingFit:
    """The device's fitting with its held tips where its strips hang at `q_human`.

    Args:
        human: The wearer's model.
        q_human: The standing posture the device is put on in (the human's configuration).
        options: Design changes of the bundled device (as the assembly takes them).
        exoskeleton: A device of one's own, its URDF (None: the bundled one).
        fitting: Its fitting, a file or a read one (None: beside the URDF, else the bundled).

    Raises:
        InvalidInputError: The device has no held tips to fit, or does not come to rest with
            them free on this posture.
    """
    given = (fitting if isinstance(fitting, Fitting)
             else read_fitting(fitting_path(exoskeleton, fitting)))
    if not given.held_tips:
        raise InvalidInputError(
            f"the device of {given.source} holds no spring tip at the wearer (its fitting's "
            "held_tips is empty): there are no mounts to fit; run it with the fitting as it is "
            "(device_fit 'none'; pinprbm lift --device-fit none)")
    free = Assembly(human, options, exoskeleton, replace(given, held_tips=()))
    try:
        result = ExoskeletonSolver(free).solve(q_human)
    except NotConvergedError as error:
        raise InvalidInputError(
            f"the device does not come to rest with its spring tips free on the posture it is "
            f"fitted in ({error}): it cannot be fitted there; run it with its fitting as it is "
            "(device_fit 'none'; pinprbm lift --device-fit none)") from None
    if not result.stable:
        raise InvalidInputError(
            "the device hangs in an unstable shape with its spring tips free on the posture it "
            "is fitted in: it cannot be fitted there; run it with its fitting as it is "
            "(device_fit 'none'; pinprbm lift --device-fit none)")
    ev = result.equilibrium.evaluation
    points, shifts, tips = {}, {}, []
    for tip in given.held_tips:
        point = ev.placement(tip.human_frame).actInv(ev.placement(tip.device_frame).translation)
        points[tip.name] = point
        shifts[tip.name] = point - np.asarray(tip.point, dtype=float)
        tips.append(replace(tip, point=tuple(float(x) for x in point)))
    fitted = replace(given, held_tips=tuple(tips),
                     source=f"{given.source}, its held tips fitted to the wearer standing")
    return StandingFit(fitted, points, shifts, upright_tilt_deg(human, given.worn_on, q_human))


def upright_tilt_deg(human: HumanModel, frame: str, q_human: np.ndarray) -> float:
    """The angle [deg] between `frame`'s upward axis at `q_human` and the vertical.

    Args:
        human: The human model.
        frame: One of its frames (the segment the device is worn on).
        q_human: The posture.

    Its upward axis is the one vertical in the human model's neutral standing posture.
    """
    model, data = human.model, human.model.createData()
    frame_id = model.getFrameId(frame)
    up = np.array([0.0, 0.0, 1.0])
    pin.framesForwardKinematics(model, data, posture(human, "standing"))
    axis = data.oMf[frame_id].rotation.T @ up  # the frame's axis that is up standing
    pin.framesForwardKinematics(model, data, np.asarray(q_human, dtype=float))
    cosine = float(np.clip(up @ data.oMf[frame_id].rotation @ axis, -1.0, 1.0))
    return float(np.degrees(np.arccos(cosine)))
