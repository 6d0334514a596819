"""The exact derivatives against central differences, and the loads against the lift's."""

import dataclasses

import numpy as np
import pytest

from pinprbm.design import sensitivities
from pinprbm.design.sensitivities import bracket_pairings, frame_sensitivity
from pinprbm.design.trial import TrialDesign
from pinprbm.errors import NotConvergedError
from pinprbm.lift.exoskeleton import TrialExoskeleton
from pinprbm.lift.pipeline import run_lift
from pinprbm.lift.quality import standing_checks

OUTPUTS = ("extension", "compression", "moments", "wrenches", "forces", "stress", "standing",
           "standing_moment", "l5s1", "muscle_compression")


def central_differences(design, p, index, relative=1e-4):
    """Per output, the central difference in parameter `index`.

    Its step: `relative` of the value or of 1; 10 um for a foot mount, where the held beam's
    stiffness along its chord makes the loads curve fast (the differences' error falls as the
    step squared: 2e-6 relative at 100 um, 2e-8 at 10 um).
    """
    step = 1e-5 if design.space.names[index].startswith("foot_mount") else (
        relative * max(abs(p[index]), 1.0))
    moved = [p.copy(), p.copy()]
    moved[0][index] += step
    moved[1][index] -= step
    plus, minus = (design.evaluate(m) for m in moved)  # started from the last design
    return {name: (getattr(plus, name) - getattr(minus, name)) / (2 * step) for name in OUTPUTS}


def worst_errors(design, p=None, differences_of=central_differences):
    """The largest relative error of each parameter's exact derivative over all outputs.

    At design `p` (None: the device's own), against `differences_of(design, p, index)`.
    """
    p = design.initial.copy() if p is None else p
    exact = design.evaluate(p, warm=False)
    errors = []
    for index in range(p.size):
        differences = differences_of(design, p, index)
        worst = 0.0
        for name in OUTPUTS:
            fd = differences[name]
            ex = getattr(exact, f"d_{name}")[..., index]
            size = np.abs(fd).max()
            if size > 1e-6 * np.abs(getattr(exact, name)).max():  # outputs it moves
                worst = max(worst, np.abs(ex - fd).max() / size)
        errors.append(worst)
    return np.array(errors)


def test_exact_derivatives_agree_with_central_differences(tight_design):
    errors = worst_errors(tight_design)
    assert errors.max() < 1e-6, dict(zip(tight_design.space.names, errors, strict=True))


def test_a_missing_term_of_the_kkt_system_fails_the_check(tight_design, monkeypatch):
    # The planted error: the Hessian without the constraints' curvature y . c''(x) (the
    # strings' tension turning them, the held tips' loads).
    monkeypatch.setattr(sensitivities, "lagrangian_hessian", lambda problem, lin, y: lin.hessian)
    assert worst_errors(tight_design).max() > 1e-4


def test_the_pelvis_wrench_needs_its_joints_turning_in_the_check(tight_design, monkeypatch):
    # The planted error: the interface joints' twists taken as fixed (no Lie bracket term),
    # which moves the pelvis moment's derivatives by about 1 % (they feed no joint moment).
    monkeypatch.setattr(sensitivities, "bracket_pairings",
                        lambda twists, wrench: np.zeros((twists.shape[1],) * 2))
    assert worst_errors(tight_design).max() > 1e-4


def test_bracket_pairings_by_hand():
    turn_z = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]  # a rotation about z through the origin
    slide_x = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    turn_x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
    twists = np.array([turn_z, slide_x, turn_x]).T
    # [turn_z, slide_x] = (z x x, 0) = (y, 0): its power with a force along y is that force;
    # [turn_z, turn_x] = (0, z x x) = (0, y): with a moment about y, that moment.
    wrench = np.array([0.0, 2.0, 0.0, 0.0, 5.0, 0.0])
    pairs = bracket_pairings(twists, wrench)
    assert pairs == pytest.approx(np.array([[0, 2, 5], [-2, 0, 0], [-5, 0, 0]]))


def test_loads_are_the_lifts_with_the_device(stoop1):
    # The human's loads rebuilt from the device's wrenches (and its weight carried by the
    # plates) equal those of run_lift with the same device on the whole trial, the residual
    # reduction's subject and kinematics in both (its frames solved to the same tolerances).
    frames = np.array([60, 100, 140])
    design = TrialDesign(stoop1, ("lower_stiffness",), frames, muscles=True)
    assert design.reduction is not None  # the bundled trial is reduced by default
    outputs = design.evaluate(design.initial, warm=False)
    lift = run_lift(stoop1, device=TrialExoskeleton(design.subject.human),
                    reduction=design.reduction)
    assert np.allclose(outputs.moments, lift.joint_moments[frames], atol=1e-3, rtol=0)
    assert np.allclose(outputs.extension, lift.l5s1_extension[frames], atol=1e-3, rtol=0)
    assert np.allclose(outputs.compression, lift.l5s1_compression_with_extensors[frames],
                       atol=1e-2, rtol=0)
    forces = np.array([lift.device.force(name)[frames] for name in design.interfaces]).T
    assert np.allclose(outputs.forces, forces, atol=1e-3, rtol=0)
    assert np.allclose(outputs.l5s1[:, :3], lift.l5s1_force[frames], atol=1e-2, rtol=0)
    assert np.allclose(outputs.l5s1[:, 3:], lift.l5s1_moment[frames], atol=1e-3, rtol=0)
    assert np.allclose(outputs.muscle_compression, lift.spine.compression[frames], atol=1e-2,
                       rtol=0)


def test_the_trials_standing_postures_are_the_lifts_standing_check(stoop1):
    # standing_posture "trial": the device solved on the trial's first and last frames gives
    # the figures of the lift's own standing check there (its device run, its wrenches).
    design = TrialDesign(stoop1, ("lower_stiffness",), np.array([100]), standing="trial")
    outputs = design.evaluate(design.initial, warm=False)
    lift = run_lift(stoop1, device=TrialExoskeleton(stoop1.subject.human),
                    kinematics=design.kinematics)
    checks = {c.name: c.value for c in standing_checks(lift, stoop1.subject.human.model)}
    assert design.standing_labels == [", frame 0", ", frame 180"]
    forces = np.linalg.norm(lift.device.wrenches[[0, 180], :, :3], axis=2)  # (frames, interfaces)
    assert outputs.standing == pytest.approx(forces, rel=1e-5, abs=1e-4)  # solver tolerances
    assert checks["exo_standing_moment"] == pytest.approx(
        np.linalg.norm(outputs.standing_moment, axis=1).max(), rel=1e-5)


def test_an_unstable_frame_has_no_derivative(tight_design):
    p = tight_design.initial
    tight_design.evaluate(p, warm=False)
    result = tight_design._previous[1][0]
    unstable = dataclasses.replace(
        result, equilibrium=dataclasses.replace(result.equilibrium, stable=False))
    with pytest.raises(NotConvergedError, match="not stable.*no derivative"):
        frame_sensitivity(tight_design.solver, tight_design.space, unstable, "frame 100")
