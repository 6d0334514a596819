"""The lower root mount as a design parameter: the device rebuilt, its semi-analytic derivative."""

import dataclasses
import json

import pytest

from pinprbm.commands import main
from pinprbm.design import sensitivities
from pinprbm.design.optimize import CHECK_TOLERANCES
from pinprbm.design.problem import problem_from, read_problem
from pinprbm.design.trial import TrialDesign
from pinprbm.errors import InvalidInputError
from pinprbm.exo.assembly import robots_dir
from pinprbm.exo.design import PARAMS
from pinprbm.exo.urdf import read_device
from tests.design.test_optimize import EXAMPLES
from tests.design.test_sensitivities import worst_errors

NAMES = ("lower_root_x", "lower_root_y", "lower_length", "lower_stiffness")
#: A mount moved 0.12 m forward and 0.03 m up from the bundled one (-0.17, -0.14), the strip
#: as long.
MOVED = (-0.05, -0.11, 0.8)


@pytest.fixture(scope="module")
def root_design(stoop1):
    """Two stoop frames to 1e-10 N m, the trial's standing frames, the muscle model too.

    The fitting as given: fitted to the trial's first frame, the feet's force there is zero,
    where its size has no derivative for the differences to check.
    """
    return TrialDesign(stoop1, NAMES, (100, 130), solver_options=CHECK_TOLERANCES,
                       standing="trial", muscles=True, device_fit="none")


def moved(design):
    p = design.initial.copy()
    p[:3] = MOVED
    return p


def test_the_root_mount_is_the_bundled_devices(root_design):
    interface, offset = PARAMS["interface_point"], PARAMS["lower_root_offset"]
    assert root_design.initial[:2] == pytest.approx(
        [interface[0] + offset[0], interface[1] + offset[1]], abs=1e-15)


@pytest.mark.parametrize("where", ["bundled", "moved"])
def test_root_derivatives_agree_with_the_whole_pipelines_differences(root_design, where):
    # The pipeline's differences re-solve every frame with the device rebuilt at p +- 0.1 mm
    # (the rest shape fitted anew): every output, both standing frames, the muscle model.
    # The reference's own error sets the tolerance: its truncation falls as its step squared
    # (7e-6 at 0.3 mm, about 1e-6 at the 0.1 mm used), below that its round-off grows (1e-5
    # at 30 um); the semi-analytic side's stencil is fourth order. A planted error is 1e-3.
    p = root_design.initial.copy() if where == "bundled" else moved(root_design)
    errors = worst_errors(root_design, p)
    assert errors.max() < 5e-6, dict(zip(NAMES, errors, strict=True))


def test_the_constraints_partial_is_needed(root_design, monkeypatch):
    # The planted error: the held tips' constraint values taken as not moving with the mount.
    true = sensitivities.residuals
    monkeypatch.setattr(sensitivities, "residuals", lambda *args: dataclasses.replace(
        true(*args), constraints=0.0 * true(*args).constraints))
    assert worst_errors(root_design, moved(root_design))[:3].min() > 1e-2


def test_the_carried_mass_partial_is_needed(root_design, monkeypatch):
    # The planted error: the strips' weight taken as not moving with the mount (it moves the
    # feet's share of the device's weight and the standing moment).
    true = sensitivities.residuals
    monkeypatch.setattr(sensitivities, "residuals", lambda *args: dataclasses.replace(
        true(*args), centre=0.0 * true(*args).centre))
    assert worst_errors(root_design, moved(root_design))[:3].max() > 1e-3


def test_the_strips_mass_partial_is_needed(root_design, monkeypatch):
    # The planted error: the strips' mass taken as not growing with their free length.
    true = sensitivities.residuals
    monkeypatch.setattr(sensitivities, "residuals", lambda *args: dataclasses.replace(
        true(*args), mass=0.0))
    assert worst_errors(root_design, moved(root_design))[2] > 1e-3


def test_a_mount_outside_its_box_is_refused(root_design):
    p = root_design.initial.copy()
    p[0] = 0.3
    with pytest.raises(InvalidInputError, match=r"lower_root_x 0.3 m .*outside its box "
                                                r"\(-0.25 to 0.1 m"):
        root_design.evaluate(p)
    with pytest.raises(InvalidInputError,
                       match=r"lower_root_y.*leave its range \(>= -0.29 and <= 0.04\)"):
        problem_from({"trials": ["stoop1"], "parameters": [
            {"name": "lower_root_y", "lower": -0.2, "upper": 0.1}]}, "problem.json")


def test_a_strip_too_short_to_reach_the_foot_is_refused(root_design):
    # The bundled mount is 0.577 m from the foot point standing: a 0.5 m strip cannot reach it.
    p = root_design.initial.copy()
    p[2] = 0.5
    with pytest.raises(InvalidInputError, match=r"0.577 m from the spring's clamp, not within "
                                                r"the strip's 0.500 m"):
        root_design.evaluate(p)
    with pytest.raises(InvalidInputError, match=r"lower_length.*leave its range \(>= 0.31"):
        problem_from({"trials": ["stoop1"], "parameters": [
            {"name": "lower_length", "lower": 0.2, "upper": 1.0}]}, "problem.json")


def test_a_device_of_ones_own_cannot_be_rebuilt(stoop1):
    with pytest.raises(InvalidInputError, match="rebuilds the bundled device"):
        TrialDesign(stoop1, NAMES, (100,), exoskeleton=robots_dir() / "exoskeleton.urdf")


def test_the_written_design_carries_the_mount_and_its_lift_the_objective(tmp_path, capsys):
    problem = {"trials": ["stoop1"], "frames": [100, 103], "optimizer": {"max_iterations": 2},
               "parameters": [{"name": "lower_root_x", "lower": -0.17, "upper": 0.02},
                              {"name": "lower_root_y", "lower": -0.2, "upper": -0.1}]}
    path = tmp_path / "problem.json"
    path.write_text(json.dumps(problem))
    assert main(["optimize", str(path), "--out", str(tmp_path / "out")]) == 0
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["gradient_check"]["max_relative_error"] < 1e-6
    assert report["verification"]["relative_difference"] < 1e-3  # the lift with the URDF
    final = [report["parameters"][f"lower_root_{axis}"]["final"] for axis in "xy"]
    assert final != pytest.approx([-0.17, -0.14], abs=1e-3)  # the optimiser moved it
    device = read_device(tmp_path / "out" / "design.urdf")
    model, interface = device.model, PARAMS["interface_point"]
    for side, z in (("left", -0.082), ("right", 0.082)):
        placement = model.jointPlacements[model.getJointId(f"exo_{side}_lower_sideways")]
        assert placement.translation == pytest.approx(
            [final[0] - interface[0], final[1] - interface[1], z], abs=1e-9)


def test_the_root_example_frees_the_mount_about_the_hips():
    # Issue 26's question: the belt problem held to the lift's own standing check, the mount
    # free in a box that holds the bundled mount and the hip joints' axis (0.023, -0.1).
    problem = read_problem(EXAMPLES / "optimize_stoop1_belt_root.toml")
    box = {b.name: (b.lower, b.upper) for b in problem.parameters}
    assert box["lower_root_x"][0] <= -0.17 and 0.023 < box["lower_root_x"][1]
    assert box["lower_root_y"][0] < -0.14 and -0.1 < box["lower_root_y"][1]
    assert problem.limits.standing_posture == "trial"
    assert problem.limits.interface_force == {"pelvis": 300.0}
