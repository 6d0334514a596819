"""Whether a planar PRBM's equilibrium is a shape a strip can take, and how finely it is drawn.

A PRBM is an equilibrium of its pieces and springs whatever the load; two of its shapes are
no strip's, and :func:`shape_warnings` names them:

- a joint that turns more than :data:`COARSE_JOINT_DEG`: its pieces stand for the arc they
  replace by a chord 2.6 % shorter (1 - sin(t/2) / (t/2)), and the cantilever's tip is then 0.4
  to 1.9 % of L off the exact elastica (5, 10 and 20 pieces at 51 to 62 deg, load index 10 to
  100, measured); the error shrinks like 1 / N^2;
- a joint wound past 180 deg: a loop of the strip within one piece (1e6 N down on 40 pieces of
  a 0.8 m strip of EI 7.33 N m^2 winds one by 347 deg);
- a centre line that crosses itself: pinprbm models no contact, so the pieces pass through each
  other (a load far beyond what the pieces model, e.g. 1e6 N on a 0.8 m strip of EI 7.33 N m^2,
  where 1000 pieces coil twice; or a tip moment above 2 pi EI / L, which winds the exact
  elastica itself over a full circle).
"""

from __future__ import annotations

import numpy as np

from .prbm import spring_positions

COARSE_JOINT_DEG = 45.0  # [deg], see the module docstring


def chain_points(length: float, joint_angles, layout: str = "mid") -> np.ndarray:
    """The corners (N + 2, 2) [m] of a planar PRBM clamped at the origin along +x.

    The clamp, each spring, the tip: the centre line is the polyline through them.

    Args:
        length: Beam length L [m].
        joint_angles: The N spring angles from clamp to tip [rad].
        layout: The PRBM layout (see :func:`~pinprbm.beams.prbm.spring_positions`).
    """
    angles = np.asarray(joint_angles, dtype=float)
    arcs = np.concatenate([[0.0], spring_positions(length, angles.size, layout), [length]])
    headings = np.concatenate([[0.0], np.cumsum(angles)])  # of the link after each corner
    steps = np.diff(arcs)[:, None] * np.column_stack([np.cos(headings), np.sin(headings)])
    return np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])


def first_crossing(points: np.ndarray) -> tuple[int, int] | None:
    """The first two segments (i < j) of the polyline `points` that cross, or None.

    Segment i runs from point i to point i + 1; neighbours share a point and do not count, nor
    do segments that only touch or overlap along a line.
    """
    start, end = points[:-1], points[1:]
    if start.shape[0] < 3:
        return None
    along = end - start

    def side(origin, direction, point):  # cross(direction, point - origin), all pairs
        offset = point[None, :, :] - origin[:, None, :]
        return direction[:, None, 0] * offset[..., 1] - direction[:, None, 1] * offset[..., 0]

    separates = (side(start, along, start) * side(start, along, end)) < 0.0
    crossing = separates & separates.T  # each segment separates the other's ends
    crossing &= np.triu(np.ones(crossing.shape, dtype=bool), 2)
    pairs = np.argwhere(crossing)
    return None if pairs.size == 0 else (int(pairs[0, 0]), int(pairs[0, 1]))


def shape_warnings(length: float, joint_angles, layout: str = "mid") -> list[str]:
    """The warnings of a planar PRBM cantilever's shape (see the module docstring), or none."""
    angles = np.asarray(joint_angles, dtype=float)
    warnings = []
    degrees = np.degrees(np.abs(angles))
    worst = int(np.argmax(degrees)) if degrees.size else -1
    if worst >= 0 and degrees[worst] > COARSE_JOINT_DEG:
        turn = f"joint {worst + 1} of {degrees.size} turns {degrees[worst]:.1f} deg"
        if degrees[worst] > 180.0:
            warnings.append(
                f"{turn}: a loop of the strip within one piece, which the pieces cannot draw; "
                f"the load is beyond what {degrees.size} pieces model (check it, or use more "
                "pieces)"
            )
        else:
            warnings.append(
                f"{turn} (more than {COARSE_JOINT_DEG:g}): the pieces follow the bend coarsely "
                "(the tip of a cantilever so bent is 0.4 to 2 % of L off the exact elastica); "
                "more pieces resolve it"
            )
    points = chain_points(length, angles, layout)
    crossing = first_crossing(points)
    if crossing is not None:
        arcs = np.concatenate([[0.0], spring_positions(length, angles.size, layout), [length]])
        near = [0.5 * (arcs[k] + arcs[k + 1]) for k in crossing]
        warnings.append(
            f"the centre line crosses itself (near s = {near[0]:.3g} m and s = {near[1]:.3g} m): "
            "pinprbm models no contact, so the pieces pass through each other, which no strip "
            "does; check the load (or the shape it asks for)"
        )
    return warnings
