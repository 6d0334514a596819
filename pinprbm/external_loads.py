"""External loads of a lifting trial: ground reaction on each foot, the box at the hands.

Feet: a plate under both feet gives one force F and centre of pressure P. It is shared between
the feet by the lever rule along the line joining the two soles (the ``<side>_sole`` frames of
the posed model): with s the position of P's projection on that line (0 at the right sole, 1 at
the left, clipped to [0, 1]), the left foot gets ``s F`` and the right ``(1 - s) F``, each
applied at P shifted along the line to its own sole. The two wrenches then add up to the
plate's force and to its moment about any point (when s is inside [0, 1]); the plate's free
moment is not in the data set and is taken as zero. A plate under one foot gives s = 0 or 1.

Box: a plate under the box zeroed with the box on it reads ``R = N - m g`` (N the floor's
force on the box). The box's balance ``m a = N + F_hands + m g`` gives the load of the box on
the hands ``R - m a`` (world axes): zero while the box rests untouched, ``m (g - a)`` once it
is lifted, and the transition while the hands take over its weight. ``a`` is the box's
acceleration from its trajectory (zero if unknown). Without a box plate the load is
``m (g - a)`` from the frame the box has risen 5 mm above its start. The load is split equally
between the hands, applied at the FIN markers (third metacarpal heads).
Forces are low-passed at the kinematics' cut-off; centres of pressure through the filtered
first moments ``Fz P`` (so that frames without load do not spoil them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .anthropometry import GRAVITY
from .errors import InvalidInputError, NotFoundError
from .filtering import derivatives_euclidean, lowpass
from .human import HumanModel
from .inverse_dynamics import ExternalWrench
from .trial import Trial

LIFT_THRESHOLD = 0.005  # [m] rise of the box that marks lift-off (no box plate)
HAND_FRAMES = ("marker_LFIN", "marker_RFIN")


@dataclass
class TrialLoads:
    """Filtered external loads of a trial.

    Attributes:
        feet_force: (frames, plates, 3) ground reaction of each feet plate [N], world.
        feet_cop: (frames, plates, 3) its centre of pressure [m] (NaN when unloaded).
        hand_force: (frames, 3) load of the box on the two hands together [N], world.
        min_force: Vertical force [N] below which a plate is taken as unloaded.

    """

    feet_force: np.ndarray
    feet_cop: np.ndarray
    hand_force: np.ndarray
    min_force: float = 20.0


def _plate(trial: Trial, name: str):
    for plate in trial.plates:
        if plate.name == name:
            return plate
    raise NotFoundError("force plate", name, [p.name for p in trial.plates], trial.source)


def filtered_plate(
    force: np.ndarray, cop: np.ndarray, rate: float, cutoff: float, min_force: float
):
    """Return the low-passed force and centre of pressure of a plate (see module doc)."""
    fz = force[:, 2]
    loaded = fz > min_force
    moments = np.where(loaded[:, None], cop * fz[:, None], 0.0)
    force_f = lowpass(force, rate, cutoff)
    moments_f = lowpass(moments, rate, cutoff)
    with np.errstate(all="ignore"):
        cop_f = moments_f / force_f[:, 2:3]
    cop_f[force_f[:, 2] <= min_force] = np.nan
    return force_f, cop_f


def trial_loads(
    trial: Trial,
    feet_plates,
    box_plate: str | None,
    box_mass: float | None,
    cutoff: float,
    min_force: float = 20.0,
) -> TrialLoads:
    """Return the filtered external loads of a trial (see module doc).

    Args:
        trial: The trial, with its plates and box trajectory.
        feet_plates: Names of the plates under the feet.
        box_plate: Name of the plate under the box, or None.
        box_mass: Box mass [kg]; None: no box.
        cutoff: Low-pass cut-off [Hz].
        min_force: Vertical force [N] below which a plate is unloaded.

    """
    n = trial.n_frames
    if not feet_plates:
        raise InvalidInputError("at least one force plate under the feet is needed")
    forces, cops = [], []
    for name in feet_plates:
        plate = _plate(trial, name)
        f, c = filtered_plate(plate.force, plate.cop, trial.rate, cutoff, min_force)
        forces.append(f)
        cops.append(c)
    hand = np.zeros((n, 3))
    if box_mass is not None:
        if not (np.isfinite(box_mass) and box_mass > 0):  # NaN fails every comparison
            raise InvalidInputError(f"box mass must be a finite positive number, got {box_mass} kg")
        accel = np.zeros((n, 3))
        if trial.box is not None:
            xz = lowpass(trial.box.xz, trial.rate, cutoff)
            accel[:, [0, 2]] = derivatives_euclidean(xz, trial.rate)[1]
        if box_plate is not None:
            reading = lowpass(_plate(trial, box_plate).force, trial.rate, cutoff)
            hand = reading - box_mass * accel
        elif trial.box is not None:
            z = trial.box.xz[:, 1]
            lifted = np.maximum.accumulate(z - np.median(z[: min(10, n)]) > LIFT_THRESHOLD)
            gravity = np.array([0.0, 0.0, -GRAVITY])
            hand = np.where(lifted[:, None], box_mass * (gravity - accel), 0.0)
        else:
            raise InvalidInputError(
                "a box mass was given but neither a box plate nor a box trajectory"
            )
    return TrialLoads(np.stack(forces, axis=1), np.stack(cops, axis=1), hand, min_force)


def feet_split(cop: np.ndarray, left: np.ndarray, right: np.ndarray):
    """Return (share of the left foot, point of the left foot, point of the right foot).

    Lever rule along the horizontal line right sole -> left sole (see module doc).
    """
    axis = (left - right)[:2]
    length2 = float(axis @ axis)
    if length2 < 1e-8:
        return 0.5, cop.copy(), cop.copy()
    s = float(np.clip((cop[:2] - right[:2]) @ axis / length2, 0.0, 1.0))
    projection = right[:2] + s * axis
    p_left, p_right = cop.copy(), cop.copy()
    p_left[:2] += left[:2] - projection
    p_right[:2] += right[:2] - projection
    return s, p_left, p_right


def frame_wrenches(
    human: HumanModel, data: pin.Data, loads: TrialLoads, k: int
) -> list[ExternalWrench]:
    """Return the ground and hand wrenches of frame k (``data`` posed at the frame's q)."""
    left = data.oMf[human.frame_id("left_sole")].translation
    right = data.oMf[human.frame_id("right_sole")].translation
    out = []
    for force, cop in zip(loads.feet_force[k], loads.feet_cop[k], strict=True):
        if force[2] <= loads.min_force or not np.isfinite(cop).all():
            continue
        s, p_left, p_right = feet_split(cop, left, right)
        out.append(ExternalWrench("left_foot", np.r_[s * force, 0, 0, 0], p_left))
        out.append(ExternalWrench("right_foot", np.r_[(1 - s) * force, 0, 0, 0], p_right))
    if np.any(loads.hand_force[k] != 0):
        half = 0.5 * loads.hand_force[k]
        out.extend(ExternalWrench(f, np.r_[half, 0, 0, 0]) for f in HAND_FRAMES)
    return out
