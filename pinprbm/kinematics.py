"""Point kinematics and the second derivatives that give load (geometric) stiffness.

For one-DoF joints (revolute or prismatic), with world-axis columns of a frame's Jacobian
``A`` (point velocity) and ``W`` (angular velocity), the second derivatives of the point's
position p and orientation, for a joint a upstream of or equal to joint b (a at or before b on
the path from the root), are

    d^2 p / dq_a dq_b = w_a x A_b,        d W_b / d q_a = w_a x W_b,

and the Hessian is symmetric, so these upstream pairs give all of it. A dead force f and
moment m at the frame do the work f . p + m . theta, so their potential -f . p has the Hessian

    H_ab = H_ba = -w_a . (A_b x f)   (a upstream of or equal to b),

and a conservative (planar) moment adds -m . (w_a x w_b), which vanishes when all axes are
parallel. Joints on one path from the root have increasing velocity indices in Pinocchio, so
"a upstream of b" is "a <= b" among the columns that are not zero.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .errors import InvalidInputError
from .springs import frame_id


def frame_point_jacobian(model: pin.Model, data: pin.Data, frame: int) -> np.ndarray:
    """Jacobian (6 x nv) of a frame in world axes at its origin (LOCAL_WORLD_ALIGNED).

    Assumes ``pin.computeJointJacobians`` and ``pin.updateFramePlacements`` ran on `data`.
    Rows 0-2 map joint velocities to the origin's velocity [m/s], rows 3-5 to the angular
    velocity [rad/s].
    """
    return pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)


def load_hessian(jacobian: np.ndarray, force: np.ndarray, moment: np.ndarray | None = None):
    """Hessian of the potential of a dead load at a point, over the Jacobian's columns.

    Args:
        jacobian: 6 x n point Jacobian in world axes (columns of one-DoF joints, in increasing
            velocity index).
        force: Dead force f on the point, world axes [N].
        moment: Dead moment on the body, world axes [N m], or None.

    Returns:
        Symmetric n x n matrix d^2(-f . p - m . theta)/dq^2 [N m / rad^2 and similar].
    """
    if not jacobian.any():  # a point that no free joint moves (e.g. on the held human)
        return np.zeros((jacobian.shape[1], jacobian.shape[1]))
    linear, angular = jacobian[:3], jacobian[3:]
    # coupling[a, b] = w_a . (A_b x f) = -w_a . (f x A_b), valid for a upstream of or equal to b.
    coupling = angular.T @ (pin.skew(force) @ linear)
    if moment is not None and np.any(moment):
        coupling += angular.T @ (pin.skew(moment) @ angular)
    upper = np.triu(coupling)
    return upper + upper.T - np.diag(np.diag(coupling))


def pair_load_hessian(jacobian_a: np.ndarray, jacobian_b: np.ndarray, force_on_a: np.ndarray):
    """Hessian of equal and opposite dead forces on two points, over the Jacobians' columns.

    `force_on_a` acts on point a and its opposite on point b (a bushing, a loop closure, a
    string).
    """
    return load_hessian(jacobian_a, force_on_a) + load_hessian(jacobian_b, -force_on_a)


def planar_angle(rotation: np.ndarray) -> float:
    """Angle [rad] of a rotation about z from its matrix (the x axis's heading in x-y)."""
    return float(np.arctan2(rotation[1, 0], rotation[0, 0]))


class Point:
    """A point fixed on a frame of a model: the frame's name and the point in its axes.

    Attributes:
        frame: Frame name (``"universe"`` for a point fixed in the world).
        offset: Point in the frame's axes [m], shape (3,).
    """

    __slots__ = ("frame", "offset")

    def __init__(self, frame: str, offset=(0.0, 0.0, 0.0)):
        self.frame = str(frame)
        self.offset = np.array(offset, dtype=float).reshape(3)
        if not np.all(np.isfinite(self.offset)):
            raise InvalidInputError(f"point on frame '{frame}' has a non-finite offset")

    def __repr__(self) -> str:
        return f"Point({self.frame!r}, {self.offset.tolist()})"


class Evaluation:
    """Kinematics of one configuration, restricted to the free joints' columns.

    Runs forward kinematics and joint Jacobians once; points and their Jacobians are computed
    on demand and cached, so every term and constraint of a solve shares them.

    Attributes:
        model: The model.
        data: Its data, holding the kinematics of `q`.
        q: Configuration [rad, m].
        free_q: Configuration indices of the free (one-DoF) joints.
        free_v: Their velocity indices, increasing.
        frame_ids: Memo of frame ids, shared by the evaluations of one problem.
    """

    def __init__(
        self,
        model: pin.Model,
        data: pin.Data,
        q: np.ndarray,
        free_q: np.ndarray,
        free_v: np.ndarray,
        frame_ids: dict[str, int] | None = None,
    ):
        self.model = model
        self.data = data
        self.q = q
        self.free_q = free_q
        self.free_v = free_v
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        self._points: dict[Point, tuple[np.ndarray, np.ndarray]] = {}
        self._frame_ids = {} if frame_ids is None else frame_ids

    def frame(self, name: str) -> int:
        """Id of frame `name` (memoised; unknown names raise, listing the known frames)."""
        if name not in self._frame_ids:
            self._frame_ids[name] = frame_id(self.model, name)
        return self._frame_ids[name]

    def point(self, point: Point) -> tuple[np.ndarray, np.ndarray]:
        """Position [m] (3,) and Jacobian (6 x n_free) of `point` in world axes."""
        key = point  # identity: the cache holds the point, so its id is not reused
        if key not in self._points:
            frame = self.frame(point.frame)
            placement = self.data.oMf[frame]
            lever = placement.rotation @ point.offset
            jacobian = frame_point_jacobian(self.model, self.data, frame)[:, self.free_v]
            if np.any(point.offset):
                jacobian = jacobian.copy()
                jacobian[:3] -= pin.skew(lever) @ jacobian[3:]
            self._points[key] = (placement.translation + lever, jacobian)
        return self._points[key]

    def rotation(self, frame: str) -> np.ndarray:
        """World orientation (3 x 3) of `frame`."""
        return self.data.oMf[self.frame(frame)].rotation
