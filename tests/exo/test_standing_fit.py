"""The device fitted to its wearer standing: its foot mounts where its strips hang."""

import numpy as np
import pytest

from pinprbm.body.postures import posture
from pinprbm.errors import InvalidInputError
from pinprbm.exo.assembly import Assembly, robots_dir
from pinprbm.exo.fitting import read_fitting
from pinprbm.exo.standing import standing_loads
from pinprbm.exo.standing_fit import fit_to_standing
from pinprbm.lift.exoskeleton import TrialExoskeleton
from pinprbm.lift.quality import fit_checks, standing_checks
from tests.exo.test_standing import _rest_shifted
from tests.lift.test_load_path import _standing_run


def test_the_bundled_device_hangs_through_its_own_foot_points_standing(human):
    """Hanging free in the neutral posture, its tips land within 5 mm of its foot points.

    Its rest shape is made to reach them there (rest_shape); what is left is the pelvis
    interface's give under the device's weight, which the rest shape leaves out (the feet's
    0.5 and 0.8 N of docs/device.md). A point read in the wrong frame misses by decimetres.
    """
    fit = fit_to_standing(human, posture(human, "standing"))
    for name, shift in fit.shifts.items():
        assert np.linalg.norm(shift) < 5e-3, name


def test_a_fitted_device_carries_only_its_weight_in_the_posture_it_was_fitted_in(human,
                                                                                  tmp_path):
    """Rest angles 3 deg off fail the standing check as fitted; fitted standing, they pass.

    The foot mounts move by centimetres, and the forces at the feet are gone.
    """
    path = tmp_path / "exoskeleton.urdf"
    path.write_text(_rest_shifted((robots_dir() / "exoskeleton.urdf").read_text(), 3.0))
    (tmp_path / "exoskeleton_fitting.json").write_text(
        (robots_dir() / "exoskeleton_fitting.json").read_text())
    q = posture(human, "standing")
    assert not standing_loads(Assembly(human, exoskeleton=path), q).passed
    fit = fit_to_standing(human, q, exoskeleton=path)
    assert min(np.linalg.norm(s) for s in fit.shifts.values()) > 0.02  # [m]
    loads = standing_loads(Assembly(human, exoskeleton=path, fitting=fit.fitting), q)
    assert loads.passed
    for foot in ("left_foot", "right_foot"):
        assert loads.forces[foot] < 0.05  # [N]: the solver's tolerance
    assert loads.moment < 0.05  # [N m]
    # the points are in the foot's frame, as a fitting holds them: read back, the same
    assert fit.fitting.held_tips[0].point == pytest.approx(fit.points["left_foot"])


def test_the_lift_fits_its_device_on_the_trials_first_frame(human, tmp_path):
    """With device_fit "trial" a trial's first frame fits the device before it is solved.

    The standing check of a device 3 deg off then passes there; "none" keeps its fitting and
    fails.
    """
    path = tmp_path / "exoskeleton.urdf"
    path.write_text(_rest_shifted((robots_dir() / "exoskeleton.urdf").read_text(), 3.0))
    (tmp_path / "exoskeleton_fitting.json").write_text(
        (robots_dir() / "exoskeleton_fitting.json").read_text())
    assert not all(c.passed for c in standing_checks(_standing_run(human, path), human.model))
    device = TrialExoskeleton(human, exoskeleton=path, device_fit="trial")
    assert device.standing_fit is None  # nothing fitted before a trial starts
    q = posture(human, "standing")
    frames = [device.solve_frame(q, 0), device.solve_frame(q, 1)]
    assert device.standing_fit is not None
    for frame in frames:
        assert frame.wrenches["left_foot"][:3] == pytest.approx(np.zeros(3), abs=0.05)


def test_auto_fits_the_bundled_device_and_keeps_ones_own(human, tmp_path):
    """device_fit "auto": "trial" for the bundled device, "none" for a fitting of one's own."""
    assert TrialExoskeleton(human).device_fit == "trial"
    own = tmp_path / "fitting.json"
    own.write_text((robots_dir() / "exoskeleton_fitting.json").read_text())
    assert TrialExoskeleton(human, fitting=own).device_fit == "none"
    with pytest.raises(InvalidInputError, match="device_fit must be one of auto, trial, none"):
        TrialExoskeleton(human, device_fit="standing")


def test_a_device_without_held_tips_has_nothing_to_fit(human, tmp_path):
    """A fitting whose held_tips is empty: a clear error naming it and the way out."""
    from dataclasses import replace

    free = replace(read_fitting(robots_dir() / "exoskeleton_fitting.json"), held_tips=())
    with pytest.raises(InvalidInputError, match="holds no spring tip.*--device-fit none"):
        fit_to_standing(human, posture(human, "standing"), fitting=free)


def test_a_device_fitted_in_a_stoop_fails_the_upright_check(human):
    """Fitted on a 90 deg stoop, the pelvis turned far from upright, the check fails.

    Fitted in the neutral posture the tilt is zero and it passes.
    """
    stooped = fit_to_standing(human, posture(human, "stoop"))
    assert stooped.tilt_deg > 45.0
    assert fit_checks(stooped)[0].failed
    upright = fit_to_standing(human, posture(human, "standing"))
    assert upright.tilt_deg == pytest.approx(0.0, abs=1e-6)
    assert fit_checks(upright)[0].passed
