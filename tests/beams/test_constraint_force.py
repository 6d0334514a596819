"""The reference study's Constraint Force: ramp, spring equilibrium and its known force errors."""

import math

import numpy as np
import pytest
from elastica import solve_elastica
from scipy.optimize import fsolve

from pinprbm.beams.cantilever import Cantilever
from pinprbm.beams.constraint_force import ramp_factor, solve_constraint_force
from pinprbm.beams.inverse import solve_tip_load
from pinprbm.beams.prbm import BeamProperties
from pinprbm.errors import InvalidInputError

BEAM = BeamProperties.from_joint_stiffness(0.8, 0.08, 1.6)  # the study's beam
DOWN_45 = np.array([1.0, -1.0]) / math.sqrt(2.0)  # Appendix C: 45 degrees below the horizontal


def test_ramp_is_the_studys_cosine():
    """k_R rises as (1 - cos(pi n / n_ramp)) / 2 to 1 at n_ramp and stays there."""
    assert ramp_factor(1, 10) == pytest.approx((1.0 - math.cos(math.pi / 10.0)) / 2.0)
    assert ramp_factor(5, 10) == pytest.approx(0.5)
    assert ramp_factor(10, 10) == 1.0
    assert ramp_factor(200, 10) == 1.0
    values = [ramp_factor(n, 10) for n in range(1, 11)]
    assert all(b > a for a, b in zip(values, values[1:], strict=False))


@pytest.mark.parametrize(
    ("joint_stiffness", "target"),
    [(1.6, solve_elastica(0.8, BEAM.ei, 60.0 * DOWN_45).tip()), (1.5, np.array([0.5, -0.3]))],
)
def test_final_force_is_the_equilibrium_of_a_k_e_spring(joint_stiffness, target):
    """The controller ends at the tip p where the held tip's force F(p) = k_e (target - p) (1 %)."""
    # The reference holds the tip (multipliers, no spring): under a dead load the curled shape
    # of the study's example is unstable, held or pulled by a stiff spring it is stable.
    beam = Cantilever(BeamProperties.from_joint_stiffness(0.8, 0.08, joint_stiffness), 10)
    gain = 1e4
    result = solve_constraint_force(beam, target, gain=gain, ramp=10, steps=20)
    reference = _spring_equilibrium(beam, target, gain)
    tip = target - reference / gain
    assert np.linalg.norm(result.force - reference) < 0.01 * np.linalg.norm(reference)
    assert result.tip == pytest.approx(tip, abs=1e-6)
    assert result.tip_error_m == pytest.approx(np.linalg.norm(reference) / gain, rel=0.01)


def test_history_follows_the_ramp():
    """Each step's force is k_e k_R(n) times the tip's distance to the target, one per step."""
    beam = Cantilever(BEAM, 10)
    target = solve_elastica(0.8, BEAM.ei, 40.0 * DOWN_45).tip()
    result = solve_constraint_force(beam, target, gain=1e4, ramp=10, steps=15)
    assert [step.n for step in result.history] == list(range(1, 16))
    for step in result.history:
        assert step.ramp == pytest.approx(ramp_factor(step.n, 10))
        assert step.force == pytest.approx(1e4 * step.ramp * (target - step.tip), rel=1e-9)
        assert step.error_m == pytest.approx(np.linalg.norm(target - step.tip))
    errors = [step.error_m for step in result.history]
    assert all(b < a for a, b in zip(errors[:9], errors[1:10], strict=True))
    assert errors[-1] == pytest.approx(errors[9], rel=1e-9)
    assert result.force is result.history[-1].force


def force_errors(true, found):
    """Relative magnitude error and direction error [deg] of a found force."""
    turn = math.atan2(true[0] * found[1] - true[1] * found[0], true @ found)
    return abs(np.linalg.norm(found) / np.linalg.norm(true) - 1.0), abs(math.degrees(turn))


def _spring_equilibrium(beam, target, gain):
    """The tip p at which the held tip's force F(p) (exact inverse) equals k_e (target - p)."""
    start = {"q": solve_tip_load(beam, target).equilibrium.q}

    def mismatch(tip):
        held = solve_tip_load(beam, tip, q0=start["q"])
        start["q"] = held.equilibrium.q
        return held.force / gain - (target - tip)

    tip = fsolve(mismatch, target, xtol=1e-12)
    return gain * (target - tip)


@pytest.mark.parametrize("magnitude", [10.0, 50.0, 100.0])
def test_p_controller_falls_43_to_57_percent_short(magnitude):
    """Appendix C: the P-controller's force is 43-57 % short of the true one, the exact one's not.

    The true force (45 degrees down) bends the exact elastica; from its tip the controller
    (10 pieces, k_e = 1e4 N/m, ramp 10, 20 steps) ends where its k_e spring balances the beam,
    |F| / k_e short of the target: its force is that spring equilibrium's (computed here with
    the exact inverse, within 1 %), whose shortfall the README reports as 43-57 % over 10-100 N
    (regression pin of that figure: no published value exists for this reading of the
    study's example). The exact method on 80 pieces recovers the true force within its own
    error, 1 % and 0.5 degrees (tests/beams/test_inverse.py, against the elastica).
    """
    true = magnitude * DOWN_45
    tip = solve_elastica(0.8, BEAM.ei, true).tip()
    controller = solve_constraint_force(Cantilever(BEAM, 10), tip, 1e4, 10, 20).force
    reference = _spring_equilibrium(Cantilever(BEAM, 10), tip, 1e4)
    assert np.linalg.norm(controller - reference) < 0.01 * np.linalg.norm(reference)
    size, _ = force_errors(true, controller)
    assert 0.425 <= size <= 0.575
    size_exact, turn_exact = force_errors(true, solve_tip_load(Cantilever(BEAM, 80), tip).force)
    assert size_exact < 0.01 and turn_exact < 0.5


def test_bad_controller_settings_are_refused():
    """A non-positive gain, ramp or step count, or an unreachable target, get clear errors."""
    beam = Cantilever(BEAM, 5)
    with pytest.raises(InvalidInputError, match="gain k_e must be a positive"):
        solve_constraint_force(beam, [0.5, -0.3], gain=0.0)
    with pytest.raises(InvalidInputError, match="ramp length n_ramp must be a positive integer"):
        solve_constraint_force(beam, [0.5, -0.3], ramp=0)
    with pytest.raises(InvalidInputError, match="number of steps must be a positive integer"):
        solve_constraint_force(beam, [0.5, -0.3], steps=2.5)
    with pytest.raises(InvalidInputError, match="beyond the reach"):
        solve_constraint_force(beam, [0.0, -0.9])
