"""Shared fixtures: the bundled stoop lift, its subject and one pipeline run per session."""

import os
from pathlib import Path

import pytest

from pinprbm.lift.pipeline import LiftOptions, run_lift
from pinprbm.mocap.bundled import BOX_MASS, BundledTrial
from pinprbm.mocap.subject import build_subject
from pinprbm.mocap.trial import load_trial
from pinprbm.threads import single_blas_thread

REPOSITORY = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session", autouse=True)
def checkout_on_pythonpath():
    """Commands the tests start (``python -m pinprbm``) import the checkout, as the tests do."""
    before = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPOSITORY), before]))
    yield
    if before is None:
        del os.environ["PYTHONPATH"]
    else:
        os.environ["PYTHONPATH"] = before


@pytest.fixture(scope="session", autouse=True)
def one_blas_thread():
    """Run the whole suite with one BLAS thread, as the command line does."""
    with single_blas_thread():
        yield


@pytest.fixture(scope="session")
def human():
    """Return the unscaled human model without its visuals."""
    from pinprbm.body.human import load_human

    return load_human(with_visuals=False)


@pytest.fixture(scope="session")
def bundled():
    """Return the paths of the bundled trial."""
    return BundledTrial()


@pytest.fixture(scope="session")
def stoop_trial(bundled):
    """Return the bundled stoop1 trial with forces and box."""
    return load_trial(bundled.c3d, bundled.forces, bundled.box)


@pytest.fixture(scope="session")
def static_trial(bundled):
    """Return the bundled quiet standing trial."""
    return load_trial(bundled.static_c3d, bundled.static_forces)


@pytest.fixture(scope="session")
def subject(static_trial):
    """Return the subject scaled to the static trial."""
    return build_subject(static_trial)


@pytest.fixture(scope="session")
def lift_result(stoop_trial, subject):
    """Return the pipeline run on stoop1 without exoskeleton."""
    return run_lift(stoop_trial, subject, LiftOptions(box_mass=BOX_MASS))


@pytest.fixture(scope="session")
def exo_lift(stoop_trial, subject):
    """Return the exoskeleton hook and the pipeline run on stoop1 with the exoskeleton."""
    from pinprbm.lift.exoskeleton import TrialExoskeleton

    exoskeleton = TrialExoskeleton(subject.human)
    result = run_lift(stoop_trial, subject, LiftOptions(box_mass=BOX_MASS), exoskeleton)
    return exoskeleton, result


@pytest.fixture
def meshcat_server():
    """A Meshcat server of its own (pinprbm's) for a test: its ZeroMQ and web addresses."""
    from pinprbm.viewer.live import _stop, start_server

    process, zmq_url, web_url = start_server()
    yield zmq_url, web_url
    _stop(process)


@pytest.fixture(scope="session")
def measured_lifts(stoop_trial, subject):
    """Return stoop1 as ``pinprbm lift`` runs it (box mass measured): without, with the exo."""
    from pinprbm.lift.exoskeleton import TrialExoskeleton
    from pinprbm.lift.pipeline import compute_kinematics

    options = LiftOptions()
    kinematics = compute_kinematics(stoop_trial, subject, options)
    bare = run_lift(stoop_trial, subject, options, kinematics=kinematics)
    worn = run_lift(stoop_trial, subject, options, TrialExoskeleton(subject.human),
                    kinematics=kinematics)
    return bare, worn
