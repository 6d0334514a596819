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

import functools

import numpy as np
import pinocchio as pin

from ..validation import instance, vector
from .parts import ModelParts


def frame_point_jacobian(model: pin.Model, data: pin.Data, frame: int) -> np.ndarray:
    """Jacobian (6 x nv) of a frame in world axes at its origin (LOCAL_WORLD_ALIGNED).

    Assumes ``pin.computeJointJacobians`` and ``pin.updateFramePlacements`` ran on `data`.
    Rows 0-2 map joint velocities to the origin's velocity [m/s], rows 3-5 to the angular
    velocity [rad/s].
    """
    # reshape: Pinocchio's binding returns a vector (6,) for a model of one DoF
    return pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED).reshape(6, model.nv)


class Curvature:
    """A Hessian over the free joints, summed from dead loads at points and symmetric matrices.

    Each dead load at a point adds the coupling term of the module docstring; the couplings of
    all loads are summed in one product and mirrored once, when :meth:`matrix` is asked for.
    The terms and constraints of a problem add to one Curvature, so a whole Lagrangian Hessian
    costs one product and one mirroring rather than one of each per load.

    Args:
        size: Number of free joints n.
        matrix: A symmetric n x n matrix to start from (not changed), or None for zero.
    """

    __slots__ = ("size", "_angular", "_moved", "_matrix", "_owned")

    def __init__(self, size: int, matrix: np.ndarray | None = None):
        self.size = size
        self._angular: list[np.ndarray] = []  # rows w (3 x n) of each load's point
        self._moved: list[np.ndarray] = []  # f x A (3 x n) of each load (m x w for a moment)
        self._matrix = matrix
        self._owned = False  # whether _matrix is this object's own array

    def add(self, matrix: np.ndarray, block=None) -> None:
        """Add a symmetric matrix: n x n, or the sub-block `block` (an ``np.ix_`` index)."""
        if not self._owned:
            n = self.size
            self._matrix = np.zeros((n, n)) if self._matrix is None else self._matrix.copy()
            self._owned = True
        if block is None:
            self._matrix += matrix
        else:
            self._matrix[block] += matrix

    def add_load(self, jacobian: np.ndarray, force: np.ndarray,
                 moment: np.ndarray | None = None) -> None:
        """Add the Hessian of the potential of a dead load at a point.

        Args:
            jacobian: 6 x n point Jacobian in world axes (columns of one-DoF joints, in
                increasing velocity index).
            force: Dead force f on the point, world axes [N].
            moment: Dead moment on the body, world axes [N m], or None.
        """
        if not jacobian.flags.writeable and not jacobian.any():
            return  # the shared zero Jacobian of a point no free joint moves
        angular = jacobian[3:]
        self._angular.append(angular)
        self._moved.append(pin.skew(force) @ jacobian[:3])
        if moment is not None and moment.any():
            self._angular.append(angular)
            self._moved.append(pin.skew(moment) @ angular)

    def add_pair(self, jacobian_a: np.ndarray, jacobian_b: np.ndarray,
                 force_on_a: np.ndarray) -> None:
        """Add equal and opposite dead forces on two points (a bushing, a loop, a string).

        `force_on_a` [N] acts on point a and its opposite on point b.
        """
        self.add_load(jacobian_a, force_on_a)
        self.add_load(jacobian_b, -force_on_a)

    def matrix(self) -> np.ndarray:
        """The summed Hessian (a new n x n array)."""
        if not self._moved:
            return np.zeros((self.size, self.size)) if self._matrix is None else self._matrix.copy()
        # coupling[a, b] = sum over loads of w_a . (f x A_b), valid for a upstream of or equal
        # to b: one product of the stacked rows, then the upper triangle mirrored.
        if len(self._moved) == 1:
            coupling = self._angular[0].T @ self._moved[0]
        else:
            coupling = np.concatenate(self._angular).T @ np.concatenate(self._moved)
        out = np.where(_upper_triangle(self.size), coupling, coupling.T)
        if self._matrix is not None:
            out += self._matrix
        return out


@functools.lru_cache(maxsize=64)
def _upper_triangle(n: int) -> np.ndarray:
    """Boolean mask of the upper triangle (diagonal included) of an n x n matrix."""
    return np.triu(np.ones((n, n), dtype=bool))


def planar_angle(rotation: np.ndarray) -> float:
    """Angle [rad] of a rotation about z from its matrix (the x axis's heading in x-y)."""
    return float(np.arctan2(rotation[1, 0], rotation[0, 0]))


class Point:
    """A point fixed on a frame of a model: the frame's name and the point in its axes.

    Attributes:
        frame: Frame name (``"universe"`` for a point fixed in the world).
        offset: Point in the frame's axes [m], shape (3,).
    """

    __slots__ = ("frame", "offset", "_at_origin")

    def __init__(self, frame: str, offset=(0.0, 0.0, 0.0)):
        self.frame = instance("point frame", frame, str)
        self.offset = vector(f"offset of the point on frame '{frame}'", offset, 3, "m")
        self._at_origin = not np.any(self.offset)

    def __repr__(self) -> str:
        return f"Point({self.frame!r}, {self.offset.tolist()})"


class Evaluation:
    """Kinematics of one configuration, restricted to the free joints' columns.

    Runs the kinematics of the model's parts (:mod:`pinprbm.statics.parts`) once; points and their
    Jacobians are computed on demand and cached, so every term and constraint of a solve
    shares them. A point on a part gets the columns of the part's own free joints from the
    part's data, and those of the free joints above the part from the Jacobian of the joint
    the part hangs from, moved to the point.

    Attributes:
        parts: The model's parts, which hold the kinematics.
        model: The whole model.
        q: Configuration [rad, m].
        free_q: Configuration indices of the free (one-DoF) joints.
        free_v: Their velocity indices, increasing.
    """

    def __init__(self, parts: ModelParts, q: np.ndarray, free_q: np.ndarray, free_v: np.ndarray):
        self.parts = parts
        self.model = parts.model
        self.q = q
        self.free_q = free_q
        self.free_v = free_v
        self._serial = parts.evaluate(q)
        self._points: dict[Point, tuple[np.ndarray, np.ndarray]] = {}
        self._memos: dict[object, object] = {}
        self._attach: dict[int, tuple[np.ndarray, np.ndarray] | None] = {}

    def current(self) -> None:
        """Make the parts' data hold this evaluation's kinematics (after another one ran)."""
        if self.parts.serial != self._serial:
            self._serial = self.parts.evaluate(self.q)

    def placement(self, name: str) -> pin.SE3:
        """World placement of frame `name` (a copy: another evaluation does not change it)."""
        self.current()
        return pin.SE3(self.parts.frame_placement(name))

    def joint_placement(self, joint: int) -> pin.SE3:
        """World placement of joint `joint` (an id of the whole model; a copy, as above)."""
        self.current()
        return pin.SE3(self.parts.joint_placement(joint))

    def rotation(self, name: str) -> np.ndarray:
        """World orientation (3 x 3) of frame `name`."""
        return self.placement(name).rotation

    def attachment(self, index: int) -> tuple[np.ndarray, np.ndarray] | None:
        """Origin and Jacobian of the joint that part `index` hangs from.

        The origin [m] and the joint's Jacobian (6 x n_free, world axes, at the origin) over
        the free joints above the part.

        Returns:
            (origin, Jacobian), or None if no free joint is above the part.
        """
        if index not in self._attach:
            part = self.parts.parts[index]
            result = None
            if part.parent >= 0:
                parent = self.parts.parts[part.parent]
                local = self.parts.joint_place[part.parent_joint][1]
                origin = parent.data.oMi[local].translation.copy()
                above = self.attachment(part.parent)
                if parent.columns.size or above is not None:
                    jacobian = np.zeros((6, self.free_v.size))
                    if parent.columns.size:
                        own = pin.getJointJacobian(parent.model, parent.data, local,
                                                   pin.LOCAL_WORLD_ALIGNED).reshape(6, -1)
                        jacobian[:, parent.column_index] = own[:, parent.local_index]
                    if above is not None:
                        jacobian += moved_jacobian(above[1], above[0], origin)
                    result = (origin, jacobian)
            self._attach[index] = result
        return self._attach[index]

    def memo(self, owner, compute):
        """``compute(self)``, computed once per evaluation and `owner`.

        For a term or constraint that derives several results from the same quantities.
        """
        if owner not in self._memos:
            self._memos[owner] = compute(self)
        return self._memos[owner]

    def point(self, point: Point) -> tuple[np.ndarray, np.ndarray]:
        """Position [m] (3,) and Jacobian (6 x n_free) of `point` in world axes.

        Both stay this evaluation's own (another evaluation does not change them); the
        Jacobian of a point that no free joint moves is a read-only zero array.
        """
        found = self._points.get(point)  # by identity: the cache holds the point
        if found is None:
            found = self._points[point] = self._point(point)
        return found

    def _point(self, point: Point) -> tuple[np.ndarray, np.ndarray]:
        self.current()
        index, local = self.parts.locate(point.frame)
        part = self.parts.parts[index]
        placement = part.data.oMf[local]
        origin = placement.translation  # a view of the part's data
        position = origin.copy() if point._at_origin else origin + placement.rotation @ point.offset
        above = self.attachment(index)
        if not part.columns.size:
            if above is None:
                return position, self._still()
            return position, moved_jacobian(above[1], above[0], position)
        own = frame_point_jacobian(part.model, part.data, local)
        if part.spans_all:  # the part's joints are all the free joints, in order
            jacobian = own
        else:
            jacobian = np.zeros((6, self.free_v.size))
            jacobian[:, part.column_index] = own[:, part.local_index]
        if not point._at_origin:
            jacobian[:3] -= pin.skew(position - origin) @ jacobian[3:]
        if above is not None:
            jacobian += moved_jacobian(above[1], above[0], position)
        return position, jacobian

    def _still(self) -> np.ndarray:
        """The (read-only, shared) zero Jacobian of points that no free joint moves."""
        still = self._memos.get(Evaluation._still)
        if still is None:
            still = self._memos[Evaluation._still] = np.zeros((6, self.free_v.size))
            still.flags.writeable = False
        return still


def moved_jacobian(jacobian: np.ndarray, origin: np.ndarray, point: np.ndarray) -> np.ndarray:
    """The Jacobian (6 x n, world axes) at `origin` of a body moved to `point` of that body."""
    out = jacobian.copy()
    out[:3] -= pin.skew(point - origin) @ jacobian[3:]
    return out
