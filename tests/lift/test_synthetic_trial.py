"""The whole pipeline from files against a synthetic trial whose joint moments are known.

Three layouts of the same lift (tests/synthetic_trial.py): a plate per foot, one plate under
both feet, and a plate per foot with the exoskeleton worn (its interface wrenches and
hardware in the truth, the ground forces those that balance them: ``--plates-with-device``).
They run the raw inverse dynamics (``--no-residual-reduction``): the known answer is the
model's own. A fourth, ``reduced``, runs the plate-per-foot trial as ``pinprbm lift`` does by
default, with the residual reduction: fitting the inertias and the pelvis's path to forces
that the true model balances must not move the answer past the same tolerances.
"""

import contextlib
import io
import json

import numpy as np
import pytest
from synthetic_trial import BOX_MASS, make_synthetic_trial

from pinprbm.body.anthropometry import GRAVITY
from pinprbm.commands import main
from pinprbm.exo.assembly import Assembly
from pinprbm.exo.equilibrium import ExoskeletonSolver
from pinprbm.lift.device import AXES
from pinprbm.lift.pipeline import LiftOptions, compute_kinematics

L5S1_TOLERANCE = 0.02  # of the peak, top-down (the 2 %)
BOTTOM_UP_TOLERANCE = 0.03  # of the peak: it adds the whole body's dynamics to the top-down one
LEG_TOLERANCE = 0.05  # of the peak of the joint's resultant moment (hip, knee or ankle)
#: Pelvis residual force / largest ground force: Hicks et al. (2015)'s 5 % for a good model.
RESIDUAL_TOLERANCE = 0.05
#: Each leg's one-DoF joints by joint: hip flexion, ab/adduction, axial rotation; knee; ankle.
LEG_JOINTS = {"hip": ("Z", "X", "Y"), "knee": ("Z",), "ankle": ("Z", "X")}
#: Layout -> (feet plates, exoskeleton worn, marker noise [m]). The exoskeleton's foot forces
#: follow the heels' distance from the pelvis steeply (its lower springs are bowed between
#: them): the subject scaled from static markers with 1 mm of noise puts the heels a few
#: millimetres off and moves those forces by up to 40 N, a quarter of their peak. With exact
#: markers the filter's error is all that is left, and the exoskeleton's loads are checked
#: to the legs' tolerance; the marker noise is the business of the other two layouts.
LAYOUTS = {"per_foot": ("per_foot", False, 0.001), "both": ("both", False, 0.001),
           "exo": ("per_foot", True, 0.0), "reduced": ("per_foot", False, 0.001)}


@pytest.fixture(scope="module")
def deep_stoop(stoop_trial, subject):
    """A deep-stoop configuration of the subject: stoop1's filtered IK at frame 100."""
    return compute_kinematics(stoop_trial, subject, LiftOptions()).q[100]


@pytest.fixture(scope="module")
def runs(subject, deep_stoop, tmp_path_factory):
    """A function that returns the synthetic trial of a layout and ``pinprbm lift`` on it."""
    done = {}

    def run(layout: str):
        if layout not in done:
            directory = tmp_path_factory.mktemp(layout)
            if layout == "reduced":  # the plate-per-foot trial, reduced
                trial = run("per_foot")[0]
                done[layout] = (trial, *_pipeline(trial, directory, [], False))
                return done[layout]
            feet, worn, noise = LAYOUTS[layout]
            solver = ExoskeletonSolver(Assembly(subject.human)) if worn else None
            trial = make_synthetic_trial(subject, deep_stoop, directory, feet, noise,
                                         exoskeleton=solver)
            # The trial's device is the fitting's as it is (not fitted to its first frame).
            raw = (["--plates-with-device", "--device-fit", "none"] if worn
                   else ["--no-residual-reduction"])
            done[layout] = (trial, *_pipeline(trial, directory, raw, worn))
        return done[layout]

    return run


@pytest.fixture(params=list(LAYOUTS))
def synthetic_run(request, runs):
    """The synthetic trial in each layout and the pipeline's output."""
    return runs(request.param)


def _pipeline(trial, directory, extra, worn: bool):
    """``pinprbm lift`` on the trial's files: its table and its report."""
    out, report = directory / "loads.csv", directory / "report.json"
    argv = ["lift", "--c3d", str(trial.c3d), "--forces", str(trial.forces),
            "--box", str(trial.box), "--static", str(trial.static), "--static-forces",
            str(trial.static_forces), "--out", str(out), "--report", str(report), *extra]
    summary = io.StringIO()
    with contextlib.redirect_stdout(summary):
        assert main(argv if worn else [*argv, "--no-exo"]) == 0
    if worn:  # not the default's "added to the plates' forces"
        assert "with it (its weight in the plates as recorded)" in summary.getvalue()
    header = out.read_text().splitlines()[0].split(",")
    values = np.loadtxt(out, delimiter=",", skiprows=1)
    table = {name: values[:, i] for i, name in enumerate(header)}
    return table, json.loads(report.read_text())


def _error(found, truth):
    """Largest error as a share of the truth's peak."""
    return np.max(np.abs(found - truth)) / np.max(np.abs(truth))


def _resultant_peak(trial, side, joint):
    """Peak of the resultant true moment of a leg's joint (all its one-DoF parts) [N m]."""
    parts = [trial.joint_names.index(f"{side}_{joint}_{axis}") for axis in LEG_JOINTS[joint]]
    return np.max(np.linalg.norm(trial.moments[:, parts], axis=1))


def test_l5s1_moment_is_recovered(synthetic_run):
    """The top-down L5/S1 extension moment is within 2 % of its peak, the bottom-up within 3 %."""
    trial, table, _ = synthetic_run
    assert _error(table["l5s1_extension_Nm"], trial.l5s1_extension) <= L5S1_TOLERANCE
    assert _error(table["l5s1_extension_bottom_up_Nm"], trial.l5s1_extension) <= \
        BOTTOM_UP_TOLERANCE


@pytest.mark.parametrize("layout", list(LAYOUTS))
@pytest.mark.parametrize("joint", list(LEG_JOINTS))
@pytest.mark.parametrize("side", ["left", "right"])
def test_every_leg_moment_is_recovered(runs, layout, joint, side):
    """Each one-DoF moment of each leg's hip, knee, ankle is within 5 % of the joint's peak.

    The peak is that of the joint's resultant moment: the ab/adduction and axial moments are
    an order smaller than the flexion moment, whose error they take on through the
    orientation of the joint's axes (0.5 degrees of marker noise give 3 % of their own peak).
    With one plate under both feet the hips' axial rotation also lacks the ground's vertical
    free moment (up to 12 N m), which the data set's files do not hold: it is left out there.
    """
    trial, table, _ = runs(layout)
    scale = _resultant_peak(trial, side, joint)
    for axis in LEG_JOINTS[joint]:
        if layout == "both" and (joint, axis) == ("hip", "Y"):
            continue
        name = f"{side}_{joint}_{axis}"
        truth = trial.moments[:, trial.joint_names.index(name)]
        error = np.max(np.abs(table[f"{name}_moment"] - truth))
        assert error <= LEG_TOLERANCE * scale, (name, error, scale)


def test_pelvis_residual_is_within_hicks_limit(synthetic_run):
    """The pelvis residual force stays under 5 % of the largest ground force (Hicks et al.).

    The true motion needs none: what is left comes from the marker noise and the filter. A
    load missing from the dynamics (a velocity term, an exoskeleton interface) shows here.
    """
    trial, table, _ = synthetic_run
    residual = np.column_stack([table[f"pelvis_residual_f{a}_N"] for a in "xyz"])
    rows = np.loadtxt(trial.forces, delimiter=",")
    plates = [rows[:, 1 + 6 * k: 4 + 6 * k] for k in range((rows.shape[1] - 1) // 6)]
    ground = sum(p for k, p in enumerate(plates) if k != 1)  # the second plate is the box's
    largest = np.max(np.linalg.norm(ground, axis=1))
    assert np.max(np.linalg.norm(residual, axis=1)) <= RESIDUAL_TOLERANCE * largest


def test_exoskeleton_wrenches_are_recovered_on_every_interface(runs):
    """Every interface's wrench on the human is its true one within 5 % of its peak force.

    The truth solves the exoskeleton on the true posture, the pipeline on the posture it
    measured and filtered: the difference is the posture's.
    """
    trial, table, _ = runs("exo")
    assert set(trial.interfaces) == {"pelvis", "left_foot", "right_foot", "left_glove",
                                     "right_glove"}
    for name, truth in trial.interfaces.items():
        found = np.column_stack([table[f"exo_{name}_{axis}"] for axis in AXES])
        peak = np.max(np.linalg.norm(truth[:, :3], axis=1))
        assert np.max(np.linalg.norm(found[:, :3] - truth[:, :3], axis=1)) <= \
            LEG_TOLERANCE * peak, name
        if name == "pelvis":  # the one interface that passes a moment
            moment = np.max(np.linalg.norm(truth[:, 3:], axis=1))
            assert np.max(np.linalg.norm(found[:, 3:] - truth[:, 3:], axis=1)) <= \
                LEG_TOLERANCE * moment


def test_box_mass_and_plates_come_from_the_data(synthetic_run):
    """The report has the box mass measured within 1 % and each plate's role, whatever its order."""
    trial, _, report = synthetic_run
    assert report["box_mass_source"] == "measured"
    assert report["box_mass_kg"] == pytest.approx(BOX_MASS, rel=0.01)
    expected = ({"plate1": "right_foot", "plate2": "box", "plate3": "left_foot"}
                if trial.feet == "per_foot" else {"plate1": "feet", "plate2": "box"})
    assert report["plates"] == expected


@pytest.mark.parametrize("layout", ["per_foot", "both"])
def test_marker_and_residual_force_checks_pass(runs, layout):
    """The report's marker checks and its residual force check pass on the synthetic trial."""
    _, _, report = runs(layout)
    checks = {c["name"]: c for c in report["checks"]}
    for name in ("ik_unconverged_frames", "marker_error_max", "marker_error_rms",
                 "pelvis_residual_force", "static_weight"):
        assert checks[name]["passed"], checks[name]


def test_trial_is_asymmetric(synthetic_run):
    """The left hip's flexion moment peaks at least 30 % above the right's: the legs differ."""
    trial, _, _ = synthetic_run
    left, right = (np.max(np.abs(trial.moments[:, trial.joint_names.index(f"{s}_hip_Z")]))
                   for s in ("left", "right"))
    assert left > 1.3 * right


def test_exoskeleton_changes_the_legs_beyond_their_tolerance(runs):
    """Worn, the exoskeleton moves each hip's flexion moment by more than twice its tolerance.

    So a pipeline that leaves out its pelvis and foot wrenches (keeping only the gloves')
    cannot pass the leg tests.
    """
    bare, worn = runs("per_foot")[0], runs("exo")[0]
    for side in ("left", "right"):
        i = bare.joint_names.index(f"{side}_hip_Z")
        change = np.max(np.abs(worn.moments[:, i] - bare.moments[:, i]))
        assert change > 2 * LEG_TOLERANCE * _resultant_peak(bare, side, "hip")


def test_trial_is_fast_enough_for_velocity_terms_to_matter(synthetic_run, subject):
    """Dropping the velocity terms would need a residual of a quarter of the body weight."""
    trial, _, _ = synthetic_run
    assert np.max(trial.residual_without_velocity) > 0.25 * subject.mass * GRAVITY
    # ... and would move the bottom-up L5/S1 moment by more than its tolerance.
    peak = np.max(np.abs(trial.l5s1_extension))
    assert np.max(np.abs(trial.bottom_up_velocity_effect)) > 1.5 * BOTTOM_UP_TOLERANCE * peak
