"""The held springs' rest shape: the least-bent chain to a point, and the strip's weight on it."""

import math

import numpy as np
import pytest

from pinprbm.beams.prbm import ChainGeometry
from pinprbm.errors import InvalidInputError
from pinprbm.exo.generate import Discretisation
from pinprbm.exo.rest_shape import GRAVITY, gravity_torques, least_bent_chain


def _two_link_candidates(length: float, target) -> list[np.ndarray]:
    """Both angle pairs of a chain of two links L/2 (end layout, N = 2) that reach `target`."""
    elbow = 2.0 * math.acos(np.linalg.norm(target) / length)
    heading = math.atan2(target[1], target[0])
    return [np.array([heading - s * elbow / 2, s * elbow]) for s in (1.0, -1.0)]


def test_two_pieces_reach_the_target_with_the_less_bent_of_both_elbows():
    """N = 2 (end layout): two shapes reach (0.6, 0.2); it takes the one of least sum theta^2."""
    geometry = ChainGeometry.of(0.8, 2, "end")
    target = (0.6, 0.2)
    candidates = _two_link_candidates(0.8, target)
    best = min(candidates, key=lambda theta: float(theta @ theta))
    np.testing.assert_allclose(least_bent_chain(geometry, target), best, atol=1e-10)


@pytest.mark.parametrize("length, target", [
    (0.8, (0.517, 0.256)),  # the bundled lower spring's foot point, standing
    (0.95, (0.70446, 0.07799)),  # a mount at the hips' height, the strip 1.35 times its chord
    (0.8, (0.51694, 0.02774)),  # nearly along the clamp's tangent: the second start's
])
def test_many_pieces_reach_the_target_and_bend_least(length, target):
    """N = 10: the tip is at the target, and theta = J^T lambda (least sum theta^2 on it)."""
    geometry = ChainGeometry.of(length, 10, "mid")
    target = np.array(target)
    theta = least_bent_chain(geometry, target)
    heading = np.concatenate([[0.0], np.cumsum(theta)])
    lengths = np.diff(np.concatenate([[0.0], geometry.springs, [length]]))
    tip = (lengths[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])).sum(axis=0)
    np.testing.assert_allclose(tip, target, atol=1e-12)
    # the stationarity: theta is a combination of the tip's two sensitivities (theta = J^T lam)
    springs = np.vstack([[0.0, 0.0], np.cumsum(
        (lengths[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])), axis=0)])[1:11]
    arm = tip - springs
    jac = np.column_stack([-arm[:, 1], arm[:, 0]])
    lam, *_ = np.linalg.lstsq(jac, theta, rcond=None)
    np.testing.assert_allclose(jac @ lam, theta, atol=1e-10)


def test_a_level_strip_weighs_on_its_first_spring_with_half_its_length():
    """One piece (end layout) held level: the weight m g acts L/2 from the spring, -m g L/2."""
    geometry = ChainGeometry.of(0.8, 1, "end")
    torque = gravity_torques(geometry, np.zeros(1), 0.5, (0.0, -GRAVITY))
    assert torque == pytest.approx([-0.5 * 0.8 * GRAVITY * 0.4], rel=1e-12)
    # mid layout: the spring at L/2 carries the outer half, its centre L/4 beyond
    mid = gravity_torques(ChainGeometry.of(0.8, 1, "mid"), np.zeros(1), 0.5, (0.0, -GRAVITY))
    assert mid == pytest.approx([-0.5 * 0.4 * GRAVITY * 0.2], rel=1e-12)


def test_a_target_out_of_reach_is_refused():
    """A foot point as far as the strip's length: the error says so and how to mend it."""
    with pytest.raises(InvalidInputError, match=r"0\.800 m from the spring's clamp.*lengthen"):
        least_bent_chain(ChainGeometry.of(0.8, 10, "mid"), (0.8, 0.0))


def test_one_piece_cannot_be_shaped_to_the_foot_point():
    """A one-piece lower spring pre-formed for standing is refused, naming the ways out."""
    with pytest.raises(InvalidInputError, match="2 pieces or more, or the straight rest shape"):
        Discretisation(lower_pieces=1)
    assert Discretisation(lower_pieces=1, rest_shape="straight").lower_pieces == 1
