"""Regression pins: stoop1's figures as README.md and docs/lift.md print them.

No independent reference gives these numbers to their last digit (the published values are
the authors' model's, checked with their own tolerances in test_pipeline.py; the exoskeleton's
dimensions are not all published): each is pinned to one unit of its last printed digit, so
that a change of the program that moves a documented figure fails here and the documents are
mended with it. They catch a change, not a wrong answer: the independent tests are the others
(``pytest -m "not regression_pin"``).
"""

import numpy as np
import pytest

pytestmark = pytest.mark.regression_pin


def _peak(values):
    return float(np.max(np.abs(values)))


def test_regression_pin_stoop1_without_the_exoskeleton(measured_lifts):
    """Regression pin: peak L5/S1 220.0 N m at 2.28 s, bottom-up 205.2; legs, markers, residual."""
    bare, _ = measured_lifts
    k = int(np.argmax(bare.l5s1_extension))
    assert bare.l5s1_extension[k] == pytest.approx(220.0, abs=0.1)
    assert bare.time[k] - bare.time[0] == pytest.approx(2.28, abs=1e-9)
    assert _peak(bare.l5s1_extension_bottom_up) == pytest.approx(205.2, abs=0.1)
    figures = {"left_hip_Z": 135.2, "right_hip_Z": 132.4, "left_knee_Z": 24.6,
               "right_knee_Z": 30.1, "left_ankle_Z": 62.9, "right_ankle_Z": 66.3}
    for joint, figure in figures.items():
        assert _peak(bare.moment(joint)) == pytest.approx(figure, abs=0.1), joint
    assert 1e3 * np.nanmean(bare.ik.residuals) == pytest.approx(8.0, abs=0.1)
    assert 1e3 * np.nanmax(bare.ik.rms_residual) == pytest.approx(13.8, abs=0.1)
    assert 1e3 * np.nanmax(bare.ik.residuals) == pytest.approx(32.5, abs=0.1)
    assert _peak(np.linalg.norm(bare.pelvis_residual[:, :3], axis=1)) == \
        pytest.approx(27.8, abs=0.1)
    assert _peak(np.linalg.norm(bare.pelvis_residual[:, 3:], axis=1)) == \
        pytest.approx(16.0, abs=0.1)
    assert _peak(bare.l5s1_compression_with_extensors) == pytest.approx(4460.0, abs=1.0)


def test_regression_pin_stoop1_with_the_exoskeleton(measured_lifts):
    """Regression pin: peak L5/S1 144.6 N m (-34.3 %), 2952 N compression, 122 N per string.

    The raw inverse dynamics, the device fitted to the trial's first frame (the default).
    """
    bare, worn = measured_lifts
    assert _peak(worn.l5s1_extension) == pytest.approx(144.6, abs=0.1)
    change = 100 * (_peak(worn.l5s1_extension) / _peak(bare.l5s1_extension) - 1)
    assert change == pytest.approx(-34.3, abs=0.1)
    assert _peak(worn.l5s1_compression_with_extensors) == pytest.approx(2951.5, abs=1.0)
    assert np.all(worn.device.converged)
    for side in ("left", "right"):
        assert _peak(worn.device.tension(f"{side}_string")) == pytest.approx(121.5, abs=1.5)
