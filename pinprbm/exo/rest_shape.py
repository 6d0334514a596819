"""The held springs' rest shape: the device unloaded in the posture it is fitted in.

A lower spring element is clamped at its mount and its tip is pinned at the foot point. A
straight strip pinned there is bent: it pushes the foot down and the pelvis up. Its rest
shape is chosen instead so that, in the fitting posture (the human model's neutral standing
posture, the one :mod:`pinprbm.exo.design` measures in), the strip reaches the foot point
carrying no load: with zero tip force and zero tip moment the equilibrium is the rest shape
itself (up to the strip's own weight), so the rest angles are the joint angles of a PRBM
chain that leaves the clamp along its tangent and ends at the foot point.

Such chains form a family (N angles, two equations). The one chosen bends least: it
minimises the bending energy ``sum_i theta_i^2`` (equal rates) subject to the tip at the foot
point, which is the discrete elastica the straight strip takes when pinned there (a smooth
shape: curvature largest at the clamp, zero at the pinned tip). A circular arc from the clamp
tangent through the foot point would be the other smooth choice, but its length is fixed by
the chord and the tangent (0.60 m for the bundled geometry), not the strip's 0.8 m.

The strip's own weight then bends it a little more; the rest angles are corrected for it
(``theta_rest = theta - tau_gravity / k``), so that the shape with the tip free is the one that
reaches the foot point. Planar, in the mount frame (+X the clamp tangent, bending about +Z).
Lengths in m, angles in rad, torques in N m.
"""

from __future__ import annotations

import numpy as np

from ..beams.prbm import ChainGeometry
from ..errors import InvalidInputError, NotConvergedError

GRAVITY = 9.81  # [m/s^2]
NEWTON_STEPS = 30
CONTINUATION_STEPS = 40  # 10 lose the way to a strip far longer than its chord (0.95 m to 0.71 m)
TOLERANCE = 1e-13  # [m, rad]: the tip's miss and the stationarity residual


def _frames(geometry: ChainGeometry, angles: np.ndarray):
    """Spring positions p_i (i = 1..N), stretch headings, and the tip, in the mount frame."""
    n = angles.size
    heading = np.concatenate([[0.0], np.cumsum(angles)])  # stretch j's heading, j = 0..N
    lengths = np.diff(np.concatenate([[0.0], geometry.springs, [geometry.length]]))
    steps = lengths[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])
    starts = np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)])  # stretch starts, then the tip
    return starts[1 : n + 1], heading, lengths, starts[-1]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The planar cross products' z components."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def least_bent_chain(geometry: ChainGeometry, target) -> np.ndarray:
    """Joint angles [rad] of the least-bent chain whose tip is at `target` (mount frame, m).

    Newton's method on the conditions of min ``1/2 sum theta^2`` subject to tip = target,
    along a continuation of the target: from the tip of the arc of constant curvature whose
    chord points at the target (which puts the shape on the branch that bends toward the
    target without an S) to the target, in :data:`CONTINUATION_STEPS` steps; if that start
    loses its way, from the tip of the arc as long as the strip whose chord is as long as the
    target's distance (:func:`_arc_bend`).

    Raises:
        InvalidInputError: The target is out of the strip's reach (as far as its length), or
            the continuation does not converge.
    """
    target = np.asarray(target, dtype=float)
    if np.linalg.norm(target) >= geometry.length:
        raise InvalidInputError(
            f"the foot point is {np.linalg.norm(target):.3f} m from the spring's clamp, not "
            f"within the strip's {geometry.length:.3f} m: no rest shape reaches it; shorten "
            "the distance (mount or foot bar) or lengthen the strip"
        )
    n = geometry.springs.size
    bend = 2.0 * np.arctan2(target[1], target[0])  # the arc whose chord points at the target
    for total in (bend, np.copysign(_arc_bend(geometry.length, np.linalg.norm(target)), bend)):
        theta = np.full(n, total / n)
        start, lam = _frames(geometry, theta)[3], np.zeros(2)
        try:
            for t in np.linspace(0.0, 1.0, CONTINUATION_STEPS + 1):
                theta, lam = _newton(geometry, (1.0 - t) * start + t * target, theta, lam)
            return theta
        except NotConvergedError:
            continue  # the next start
    raise InvalidInputError(
        f"no rest shape found reaching {target.tolist()} m (mount frame) from the clamp along "
        f"a {geometry.length:g} m strip: Newton's method lost its way from both starts; move "
        "the mount or the foot point, or change the strip's length")


def _arc_bend(length: float, chord: float) -> float:
    """The turn [rad] of a circular arc of `length` whose chord is `chord` [m] (bisection).

    The second start of :func:`least_bent_chain`: where the target lies nearly along the clamp's
    tangent, the arc whose chord points at it is almost straight, where the chain's tip cannot
    be pulled in (its Jacobian is singular along the strip), and Newton's method loses its way.
    """
    low, high = 0.0, 2.0 * np.pi  # chord(turn) = length sin(turn / 2) / (turn / 2) falls
    for _ in range(60):
        turn = 0.5 * (low + high)
        if length * np.sinc(turn / (2.0 * np.pi)) > chord:
            low = turn
        else:
            high = turn
    return 0.5 * (low + high)


def _newton(geometry: ChainGeometry, target: np.ndarray, theta: np.ndarray, lam: np.ndarray):
    """Newton's method on the least-bent chain's conditions from (theta, lam)."""
    n = theta.size
    for _ in range(NEWTON_STEPS):
        springs, _, _, tip = _frames(geometry, theta)
        arm = tip - springs  # from each spring to the tip
        jac = np.column_stack([-arm[:, 1], arm[:, 0]]).T  # d tip / d theta_i, 2 x N
        residual = np.concatenate([theta - jac.T @ lam, tip - target])
        if np.abs(residual).max() < TOLERANCE:
            return theta, lam
        # d^2 tip / d theta_i d theta_k = -(tip - p_max(i, k)).
        far = arm[np.maximum.outer(np.arange(n), np.arange(n))]
        hessian = np.eye(n) + far @ lam
        kkt = np.block([[hessian, -jac.T], [jac, np.zeros((2, 2))]])
        step = np.linalg.solve(kkt, -residual)
        theta, lam = theta + step[:n], lam + step[n:]
    raise NotConvergedError(f"no chain reaching {target.tolist()} m in {NEWTON_STEPS} Newton "
                            "steps")


def gravity_torques(geometry: ChainGeometry, angles: np.ndarray, mass_per_length: float,
                    gravity) -> np.ndarray:
    """Torque [N m] about each spring (+Z) of the strip's weight beyond it, tip free.

    Args:
        geometry: The chain's layout.
        angles: Its joint angles [rad].
        mass_per_length: The strip's [kg/m].
        gravity: The gravity vector in the mount frame's XY plane [m/s^2].
    """
    springs, heading, lengths, _ = _frames(geometry, angles)
    starts = np.vstack([[0.0, 0.0], springs])
    centres = starts + 0.5 * lengths[:, None] * np.column_stack([np.cos(heading),
                                                                 np.sin(heading)])
    weights = (mass_per_length * lengths)[:, None] * np.asarray(gravity, dtype=float)
    # Spring i carries stretches i..N (stretch 0 is rigid with the clamp).
    return np.array([_cross(centres[i:] - springs[i - 1], weights[i:]).sum()
                     for i in range(1, angles.size + 1)])


def unloaded_rest_angles(geometry: ChainGeometry, target, rate: float, mass_per_length: float,
                         gravity) -> np.ndarray:
    """Rest angles [rad] that put the free tip at `target` under the strip's own weight.

    At the least-bent shape reaching `target` each spring's torque k (theta - rest) balances
    the weight beyond it, so the shape is an equilibrium with no force at the tip.

    Args:
        geometry: The chain's layout.
        target: The tip's point in the mount frame [m] (X, Y).
        rate: Each spring's rate [N m/rad].
        mass_per_length: The strip's [kg/m].
        gravity: Gravity in the mount frame's XY plane [m/s^2].
    """
    theta = least_bent_chain(geometry, target)
    return theta - gravity_torques(geometry, theta, mass_per_length, gravity) / rate
