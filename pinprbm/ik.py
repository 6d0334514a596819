"""Inverse kinematics per frame: weighted marker least squares, Gauss-Newton steps as QPs.

Each marker is an operational frame of the model (``marker_<NAME>``, see
:mod:`pinprbm.subject`). At a configuration q, with p_i(q) the position of marker i, t_i its
measured position and J_i the linear part of its frame Jacobian (``LOCAL_WORLD_ALIGNED``), a
Gauss-Newton step dq (in the tangent space, free-flyer included) solves the QP

    minimise    1/2 dq^T H dq + g^T dq
    subject to  q_lower - q <= dq <= q_upper - q      (one-DoF joints only)

    H = sum_i w_i J_i^T J_i + mu I,   g = sum_i w_i J_i^T (p_i - t_i),

solved by proxsuite (dense, box constraints); then q <- integrate(q, dq). Markers missing in a
frame (NaN) get no weight. Each frame starts from the previous frame's solution (warm start) and
makes a few iterations; the first frame makes more.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import proxsuite

from .errors import InvalidInputError

BIG = 1e10  # bound of the unbounded (free-flyer) coordinates of the step


@dataclass
class IKOptions:
    """Options of the inverse kinematics.

    Attributes:
        iterations: Gauss-Newton iterations per frame (warm-started frames).
        first_iterations: Iterations of the first frame.
        tolerance: Step norm below which a frame has converged [rad or m].
        damping: Levenberg-Marquardt damping mu of the step [m^2 per rad^2 of step].
        posture_weight: Weight [m^2/rad^2] of a pull of the one-DoF joints towards the
            reference posture ``q_ref`` of :class:`MarkerIK` (0: none); a term
            w ||q_j - q_ref,j||^2 added to the cost, which fixes the rotations that the
            targets leave undetermined.

    """

    iterations: int = 4
    first_iterations: int = 60
    tolerance: float = 1e-4
    damping: float = 1e-5
    posture_weight: float = 0.0

    def __post_init__(self):
        if self.iterations < 1 or self.first_iterations < 1:
            raise InvalidInputError("IK iterations must be at least 1")
        if self.tolerance <= 0 or self.damping <= 0 or self.posture_weight < 0:
            raise InvalidInputError(
                "IK tolerance and damping must be positive, posture weight >= 0"
            )


@dataclass
class IKResult:
    """Joint trajectory and marker fit.

    Attributes:
        q: (frames, nq) configurations.
        residuals: (frames, markers) distance model marker - measured marker [m], NaN if missing.
        converged: (frames,) whether the last step was below the tolerance (False when a
            QP of the frame failed).
        iterations: (frames,) iterations made.

    """

    q: np.ndarray
    residuals: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray

    @property
    def mean_residual(self) -> np.ndarray:
        """(frames,) mean marker distance [m]."""
        return np.nanmean(self.residuals, axis=1)

    @property
    def max_residual(self) -> np.ndarray:
        """(frames,) largest marker distance [m]."""
        return np.nanmax(self.residuals, axis=1)

    def __repr__(self) -> str:
        return (
            f"IKResult(frames={self.q.shape[0]}, "
            f"mean residual {1e3 * np.nanmean(self.residuals):.1f} mm, "
            f"converged {int(self.converged.sum())}/{self.converged.size})"
        )


class MarkerIK:
    """Gauss-Newton/QP marker fit on one model (keeps its Data and QP between frames).

    Args:
        model: Pinocchio model with one operational frame per marker.
        frame_ids: Frame id of each marker.
        weights: (markers,) weight of each marker [-].
        options: Solver options.
        q_ref: Reference posture of ``options.posture_weight`` (default: the model's neutral).

    """

    def __init__(
        self,
        model: pin.Model,
        frame_ids: Sequence[int],
        weights=None,
        options: IKOptions | None = None,
        q_ref: np.ndarray | None = None,
    ):
        self.model = model
        self.data = model.createData()
        self.frame_ids = [int(f) for f in frame_ids]
        m = len(self.frame_ids)
        self.weights = np.ones(m) if weights is None else np.asarray(weights, dtype=float)
        if self.weights.shape != (m,) or np.any(self.weights < 0):
            raise InvalidInputError(f"marker weights must be {m} non-negative numbers")
        self.options = options or IKOptions()
        nv = model.nv
        self._lower = np.full(nv, -BIG)
        self._upper = np.full(nv, BIG)
        self._bounded_v, self._bounded_q = [], []
        for joint in model.joints[1:]:
            if joint.nq == 1 and joint.nv == 1:
                self._bounded_v.append(joint.idx_v)
                self._bounded_q.append(joint.idx_q)
        self._bounded_v = np.array(self._bounded_v, dtype=int)
        self._bounded_q = np.array(self._bounded_q, dtype=int)
        self.q_ref = pin.neutral(model) if q_ref is None else np.asarray(q_ref, dtype=float)
        self._qp = proxsuite.proxqp.dense.QP(nv, 0, 0, True)
        self._qp.settings.eps_abs = 1e-9
        self._qp.settings.verbose = False
        self._initialised = False

    def positions(self, q: np.ndarray) -> np.ndarray:
        """Return the (markers, 3) model marker positions at q [m]."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return np.array([self.data.oMf[f].translation for f in self.frame_ids])

    def step(self, q: np.ndarray, target: np.ndarray) -> tuple[np.ndarray | None, np.ndarray]:
        """Return one Gauss-Newton step dq and the residual distances before it.

        Args:
            q: Configuration.
            target: (markers, 3) measured positions [m], NaN where missing.

        Returns:
            ``(dq, distances)``; dq is None when proxsuite did not solve the QP (its status
            is not ``PROXQP_SOLVED``), since its x is then no step to take.

        """
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        ok = np.isfinite(target).all(axis=1) & (self.weights > 0)
        rows, errors = [], []
        for i in np.flatnonzero(ok):
            f = self.frame_ids[i]
            J = pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
            w = np.sqrt(self.weights[i])
            rows.append(w * J)
            errors.append(w * (data.oMf[f].translation - target[i]))
        distances = np.full(len(self.frame_ids), np.nan)
        if not rows:
            return np.zeros(model.nv), distances
        J = np.vstack(rows)
        e = np.concatenate(errors)
        distances[ok] = np.linalg.norm(e.reshape(-1, 3), axis=1) / np.sqrt(self.weights[ok])
        H = J.T @ J + self.options.damping * np.eye(model.nv)
        g = J.T @ e
        w = self.options.posture_weight
        if w > 0:
            bv, bq = self._bounded_v, self._bounded_q
            H[bv, bv] += w
            g[bv] += w * (q[bq] - self.q_ref[bq])
        lower, upper = self._lower.copy(), self._upper.copy()
        lower[self._bounded_v] = model.lowerPositionLimit[self._bounded_q] - q[self._bounded_q]
        upper[self._bounded_v] = model.upperPositionLimit[self._bounded_q] - q[self._bounded_q]
        # A configuration already outside a limit may step back to it, not further out.
        lower = np.minimum(lower, 0.0)
        upper = np.maximum(upper, 0.0)
        if self._initialised:
            self._qp.update(H=H, g=g, l_box=lower, u_box=upper)
        else:
            self._qp.init(H, g, None, None, None, None, None, lower, upper)
            self._initialised = True
        self._qp.solve()
        dq = np.asarray(self._qp.results.x).copy()
        solved = self._qp.results.info.status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
        return (dq if solved and np.isfinite(dq).all() else None), distances

    def solve_frame(self, q: np.ndarray, target: np.ndarray, iterations: int):
        """Iterate Gauss-Newton steps on one frame.

        Returns:
            (q, residual distances at q [m], converged, iterations made); a QP that proxsuite
            fails to solve ends the frame, not converged, at the last good q.

        """
        converged = False
        made = 0
        for made in range(1, iterations + 1):  # noqa: B007 (the count made is returned)
            dq, _ = self.step(q, target)
            if dq is None:
                break
            q = pin.integrate(self.model, q, dq)
            if np.linalg.norm(dq) < self.options.tolerance:
                converged = True
                break
        residual = np.linalg.norm(self.positions(q) - target, axis=1)
        return q, residual, converged, made

    def solve(
        self,
        targets: np.ndarray,
        q0: np.ndarray,
        progress: Callable[[int, int], None] | None = None,
    ) -> IKResult:
        """Fit every frame of a trial, each warm-started from the previous one.

        Args:
            targets: (frames, markers, 3) measured marker positions [m], NaN where missing.
            q0: Initial guess for the first frame.
            progress: Called as ``progress(frame, frames)`` after each frame.

        """
        targets = np.asarray(targets, dtype=float)
        n, m = targets.shape[:2]
        if m != len(self.frame_ids) or targets.shape[2] != 3:
            raise InvalidInputError(
                f"targets must have shape (frames, {len(self.frame_ids)}, 3), got {targets.shape}"
            )
        qs = np.empty((n, self.model.nq))
        residuals = np.empty((n, m))
        converged = np.zeros(n, dtype=bool)
        iterations = np.zeros(n, dtype=int)
        q = np.asarray(q0, dtype=float).copy()
        for k in range(n):
            count = self.options.first_iterations if k == 0 else self.options.iterations
            q, residuals[k], converged[k], iterations[k] = self.solve_frame(q, targets[k], count)
            qs[k] = q
            if progress is not None:
                progress(k + 1, n)
        residuals[~np.isfinite(targets).all(axis=2)] = np.nan
        return IKResult(qs, residuals, converged, iterations)
