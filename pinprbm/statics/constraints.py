"""Constraints of an equilibrium: held points, closed loops, tension-only strings, linear rows.

A constraint gives its value c(x), Jacobian dc/dx over the free joints' coordinates, and the
Hessian of y . c(x) for a multiplier y (the curvature the SQP Lagrangian needs). Equality
constraints hold c = 0; inequality constraints hold c <= 0.

Multiplier convention: at equilibrium grad U + J^T y = 0 with U the potential energy, so the
generalised force of a constraint on the system is -J^T y. For a point held at a target the
force it receives is -S^T y (S the selected world axes); for two points held together, point a
receives -S^T y and point b +S^T y; a string's tension is y >= 0 [N].
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np

from ..errors import InvalidInputError
from ..validation import instance, number, positive, vector
from .kinematics import Curvature, Evaluation, Point
from .lookup import one_dof_index

AXES = {"x": 0, "y": 1, "z": 2}


class _Axes:
    """Some world axes: the rows S of the selection matrix, applied without forming it."""

    __slots__ = ("rows",)

    def __init__(self, axes: str):
        if not axes or any(axis not in AXES for axis in axes) or len(set(axes)) != len(axes):
            raise InvalidInputError(f"axes must be distinct letters of 'xyz', got '{axes}'")
        self.rows = np.array([AXES[axis] for axis in axes])

    def pick(self, value: np.ndarray) -> np.ndarray:
        """S value: the axes' rows of a 3-vector or of a 3 x n matrix (a new array)."""
        return value[self.rows]

    def spread(self, multiplier: np.ndarray) -> np.ndarray:
        """S^T multiplier: a 3-vector with the multiplier on the axes and zero elsewhere."""
        out = np.zeros(3)
        out[self.rows] = multiplier
        return out


class Constraint(ABC):
    """A constraint on the free joints. Subclasses set `name`, `equality` and `size`."""

    name: str
    equality: bool
    size: int

    @abstractmethod
    def evaluate(self, ev: Evaluation) -> tuple[np.ndarray, np.ndarray]:
        """Return the value c (size,) and Jacobian (size x n_free)."""

    def hessian(self, ev: Evaluation, multiplier: np.ndarray) -> np.ndarray:
        """Hessian of multiplier . c over the free joints (zero for linear constraints)."""
        curvature = Curvature(ev.free_v.size)
        self.add_curvature(ev, multiplier, curvature)
        return curvature.matrix()

    def add_curvature(self, ev: Evaluation, multiplier: np.ndarray, curvature: Curvature) -> None:
        """Add the Hessian of multiplier . c to `curvature` (the solver's way to ask for it).

        Built-in constraints add their point loads; a subclass that implements only
        :meth:`hessian` has its matrix added.
        """
        if type(self).hessian is not Constraint.hessian:
            curvature.add(self.hessian(ev, multiplier))


class PointOnTarget(Constraint):
    """Hold a point at a world target along some world axes: S (p - target) = 0.

    Args:
        point: The held point.
        target: World target [m], shape (3,).
        axes: World axes held, e.g. ``"xy"`` for a planar problem (default all three).
        name: Label of the constraint.
    """

    equality = True

    def __init__(self, point: Point, target, axes: str = "xyz", name: str = ""):
        self.point = instance("held point", point, Point)
        self.target = vector(f"target of '{point.frame}'", target, 3, "m")
        self.axes = _Axes(axes)
        self.size = len(axes)
        self.name = name or f"{point.frame}_on_target"

    def evaluate(self, ev):
        """See :meth:`Constraint.evaluate`."""
        position, jacobian = ev.point(self.point)
        return self.axes.pick(position - self.target), self.axes.pick(jacobian[:3])

    def add_curvature(self, ev, multiplier, curvature):
        """See :meth:`Constraint.add_curvature`."""
        curvature.add_load(ev.point(self.point)[1], self.force(multiplier))

    def force(self, multiplier: np.ndarray) -> np.ndarray:
        """Force [N] that holds the point, world axes."""
        return -self.axes.spread(multiplier)


class PointsTogether(Constraint):
    """Close a loop: hold two points of the model together, S (p_a - p_b) = 0."""

    equality = True

    def __init__(self, a: Point, b: Point, axes: str = "xyz", name: str = ""):
        self.a, self.b = instance("loop point a", a, Point), instance("loop point b", b, Point)
        self.axes = _Axes(axes)
        self.size = len(axes)
        self.name = name or f"{a.frame}_to_{b.frame}"

    def evaluate(self, ev):
        """See :meth:`Constraint.evaluate`."""
        p_a, j_a = ev.point(self.a)
        p_b, j_b = ev.point(self.b)
        return self.axes.pick(p_a - p_b), self.axes.pick(j_a[:3] - j_b[:3])

    def add_curvature(self, ev, multiplier, curvature):
        """See :meth:`Constraint.add_curvature`."""
        curvature.add_pair(ev.point(self.a)[1], ev.point(self.b)[1], self.force(multiplier))

    def force(self, multiplier: np.ndarray) -> np.ndarray:
        """Force [N] that point a receives (point b receives the opposite), world axes."""
        return -self.axes.spread(multiplier)


class FrameAngle(Constraint):
    """Hold the rotation of a frame about a fixed world axis (planar problems).

    The frame's angle about `axis` is the sum of the free joint angles that turn it about that
    axis (all free joints that turn the frame must turn about it, as in a planar beam), so the
    constraint is linear: sum_j (w_j . axis) q_j - angle = 0.

    Args:
        frame: The frame.
        angle: Target angle about `axis` [rad], relative to the configuration where the free
            joints are zero.
        axis: World axis (3,), unit length.
    """

    equality = True
    size = 1

    def __init__(self, frame: str, angle: float, axis=(0.0, 0.0, 1.0), name: str = ""):
        self.frame = instance("frame of a held angle", frame, str)
        self.angle = number(f"angle of '{frame}'", angle, "rad")
        axis = vector(f"axis of the angle of '{frame}'", axis, 3, "-")
        if not np.linalg.norm(axis) > 0.0:
            raise InvalidInputError(f"axis of the angle of '{frame}' must not be zero")
        self.axis = axis / np.linalg.norm(axis)
        self.name = name or f"{frame}_angle"

    def evaluate(self, ev):
        """See :meth:`Constraint.evaluate`."""
        angular = ev.point(Point(self.frame))[1][3:]
        if np.max(np.linalg.norm(np.cross(angular.T, self.axis), axis=1), initial=0.0) > 1e-9:
            raise InvalidInputError(
                f"frame '{self.frame}' turns about other axes than {self.axis.tolist()}; a "
                "frame angle can only be held in a planar problem"
            )
        row = self.axis @ angular
        return np.array([row @ ev.q[ev.free_q] - self.angle]), row[None, :]

    def moment(self, multiplier: np.ndarray) -> np.ndarray:
        """Moment [N m] that holds the frame's angle, world axes."""
        return -multiplier[0] * self.axis


class StringConstraint(Constraint):
    """A tension-only string between two points: |p_a - p_b| - rest_length <= 0.

    Its multiplier is the tension [N] (>= 0, zero while slack).
    """

    equality = False
    size = 1

    def __init__(self, a: Point, b: Point, rest_length: float, name: str = ""):
        self.a, self.b = instance("string end a", a, Point), instance("string end b", b, Point)
        self.rest_length = positive("string rest length", rest_length, "m")
        self.name = name or f"string_{a.frame}_{b.frame}"

    def _geometry(self, ev):
        """(direction a - b, length [m], Jacobians of a and b), once per evaluation."""
        return ev.memo(self, self._measure)

    def _measure(self, ev):
        p_a, j_a = ev.point(self.a)
        p_b, j_b = ev.point(self.b)
        span = p_a - p_b
        length = math.sqrt(float(span @ span))
        if length < 1e-9:
            raise InvalidInputError(f"string '{self.name}': its two ends coincide")
        return span / length, length, j_a, j_b

    def evaluate(self, ev):
        """See :meth:`Constraint.evaluate`."""
        direction, length, j_a, j_b = self._geometry(ev)
        return np.array([length - self.rest_length]), (direction @ (j_a[:3] - j_b[:3]))[None, :]

    def add_curvature(self, ev, multiplier, curvature):
        """See :meth:`Constraint.add_curvature`."""
        direction, length, j_a, j_b = self._geometry(ev)
        tension = float(multiplier[0])
        relative = j_a[:3] - j_b[:3]
        transverse = relative - np.outer(direction, direction @ relative)
        curvature.add(tension / length * (relative.T @ transverse))
        curvature.add_pair(j_a, j_b, -tension * direction)

    def force_on_a(self, ev: Evaluation, tension: float) -> np.ndarray:
        """Force [N] on point a for a tension [N] (b receives the opposite), world axes."""
        direction, _, _, _ = self._geometry(ev)
        return -tension * direction


class LinearConstraint(Constraint):
    """Linear rows on the free joints: C x = d (equality) or C x <= d (inequality).

    Args:
        joints: Names of the joints the columns of C refer to (all must be free).
        matrix: C, shape (m, len(joints)).
        rhs: d, shape (m,).
        equality: Equality (default) or inequality rows.
    """

    def __init__(self, joints, matrix, rhs, equality: bool = True, name: str = "linear"):
        self.joints = tuple(instance(f"joint of linear constraint '{name}'", j, str)
                            for j in ([joints] if isinstance(joints, str) else joints))
        try:
            self.matrix = np.atleast_2d(np.array(matrix, dtype=float))
            self.rhs = np.array(rhs, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise InvalidInputError(
                f"linear constraint '{name}': C and d must be numbers, got {matrix!r}, {rhs!r}"
            ) from None
        if not (np.all(np.isfinite(self.matrix)) and np.all(np.isfinite(self.rhs))):
            raise InvalidInputError(f"linear constraint '{name}': C and d must be finite")
        if self.matrix.shape != (self.rhs.size, len(self.joints)):
            raise InvalidInputError(
                f"linear constraint '{name}': C is {self.matrix.shape}, expected "
                f"({self.rhs.size}, {len(self.joints)}) for {len(self.joints)} joints"
            )
        self.equality = equality
        self.size = self.rhs.size
        self.name = name

    def evaluate(self, ev):
        """See :meth:`Constraint.evaluate`."""
        jacobian = np.zeros((self.size, ev.free_v.size))
        jacobian[:, self.columns(ev.model, ev.free_v)] = self.matrix
        return jacobian @ ev.q[ev.free_q] - self.rhs, jacobian

    def columns(self, model, free_v: np.ndarray) -> np.ndarray:
        """Columns of the constraint's joints among the free joints (velocity indices).

        Raises:
            InvalidInputError: A joint of the constraint is not free.
        """
        indices = np.array([one_dof_index(model, joint)[1] for joint in self.joints], dtype=int)
        columns = np.searchsorted(free_v, indices)
        held = [joint for joint, column, index in zip(self.joints, columns, indices, strict=True)
                if column >= free_v.size or free_v[column] != index]
        if held:
            raise InvalidInputError(
                f"linear constraint '{self.name}' names joints that are not free: "
                + ", ".join(held)
            )
        return columns
