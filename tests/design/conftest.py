"""A few frames of the bundled trial stoop1 judged for a design (shared by the tests)."""

import pytest

from pinprbm.design.optimize import CHECK_TOLERANCES
from pinprbm.design.trial import TrialDesign
from pinprbm.lift.inputs import TrialInputs

#: Ten parameters of every kind: family rates, rest offsets, the string, interface rates,
#: the foot mounts.
NAMES = ("lower_stiffness", "upper_stiffness", "lower_rest_offset", "upper_rest_offset",
         "string_rest_length", "pelvis_sagittal_stiffness", "pelvis_translation_stiffness",
         "lower_sideways_stiffness", "foot_mount_x", "foot_mount_y")
#: Frames of the stoop: strings taut, springs bent (0.1 s apart, and one further on); the
#: muscle model uses its extension reserve in the first three, not in the last.
FRAMES = (100, 101, 130, 150)


@pytest.fixture(scope="session")
def stoop1():
    return TrialInputs.bundled("stoop1")


@pytest.fixture(scope="session")
def tight_design(stoop1):
    """Frames of stoop1 solved to 1e-10 N m, the device standing, the muscle model too."""
    return TrialDesign(stoop1, NAMES, FRAMES, solver_options=CHECK_TOLERANCES,
                       standing="neutral", muscles=True, device_fit="none")  # it has mounts
