import numpy as np
import pinocchio as pin
import pytest

from pinprbm.body.human import load_human
from pinprbm.lift.pipeline import LiftOptions, compute_kinematics
from pinprbm.mocap.bundled import stoop_files
from pinprbm.mocap.filtering import lowpass
from pinprbm.mocap.ik import IKOptions, MarkerIK
from pinprbm.mocap.subject import SubjectOptions, build_subject
from pinprbm.mocap.trial import load_trial

SHORTEST_LEVER = 0.025  # [m] the styloid markers' distance from the forearm's axis, about


def _perturbed_posture(subject, seed=1, spread=0.2):
    model = subject.human.model
    rng = np.random.default_rng(seed)
    step = np.r_[np.zeros(6), rng.normal(0, spread, model.nv - 6)]
    q = pin.integrate(model, subject.q_static, step)
    q[7:] = np.clip(q[7:], model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
    return q


def test_recovers_a_known_posture(subject):
    """From markers of a known posture the IK recovers it (zero residual) and says it converged."""
    model = subject.human.model
    q_true = _perturbed_posture(subject)
    ik = MarkerIK(model, subject.marker_frames, options=IKOptions(temporal_weight=0.0))
    start = pin.integrate(model, q_true, np.random.default_rng(2).normal(0, 0.05, model.nv))
    fit = ik.solve_frame(start, ik.positions(q_true), 50)
    assert fit.converged and fit.distances.max() < 1e-6


def test_jacobian_matches_pinocchio_frame_jacobians(subject):
    """The stacked marker Jacobian equals Pinocchio's LOCAL_WORLD_ALIGNED frame Jacobians."""
    model = subject.human.model
    q = _perturbed_posture(subject, seed=3)
    ik = MarkerIK(model, subject.marker_frames)
    positions, jac = ik._jacobian(q)
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    expected = np.vstack([pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
                          for f in subject.marker_frames])
    np.testing.assert_allclose(jac, expected, atol=1e-12)
    np.testing.assert_allclose(positions, [data.oMf[f].translation for f in subject.marker_frames],
                               atol=1e-12)


def test_no_step_raises_the_cost(subject):
    """Stopped after 1, 2, ... steps from a far start, the fit's marker cost never rises.

    The start is far and the first damping tiny, so that the plain Gauss-Newton steps would
    overshoot: only the cost test keeps them from raising the cost.
    """
    model = subject.human.model
    q_true = _perturbed_posture(subject, seed=4, spread=0.4)
    ik = MarkerIK(model, subject.marker_frames,
                  options=IKOptions(temporal_weight=0.0, damping=1e-9))
    targets = ik.positions(q_true) + np.random.default_rng(5).normal(0, 0.01, (37, 3))
    start = pin.integrate(model, q_true, np.random.default_rng(6).normal(0, 1.0, model.nv))
    costs = [np.sum(ik.solve_frame(start, targets, k).distances ** 2) for k in range(1, 25)]
    assert np.all(np.diff(costs) <= 1e-15)
    assert costs[-1] < 0.1 * costs[0]


def test_converged_frame_is_a_stationary_point(subject):
    """Where the IK says converged, the step to the true minimum moves no marker 0.05 mm.

    The gradient is the cost's finite difference (not the solver's); the step is the
    Gauss-Newton one over the joints away from their limits.
    """
    model = subject.human.model
    q_true = _perturbed_posture(subject, seed=7)
    ik = MarkerIK(model, subject.marker_frames, options=IKOptions(temporal_weight=0.0))
    targets = ik.positions(q_true) + np.random.default_rng(8).normal(0, 0.01, (37, 3))
    fit = ik.solve_frame(q_true, targets)
    assert fit.converged

    def cost(q):
        return 0.5 * np.sum((ik.positions(q) - targets) ** 2)

    h = 1e-6
    gradient = np.array([(cost(pin.integrate(model, fit.q, h * e)) -
                          cost(pin.integrate(model, fit.q, -h * e))) / (2 * h)
                         for e in np.eye(model.nv)])
    free = np.ones(model.nv, dtype=bool)  # joints at a limit may keep a gradient
    for joint in model.joints[2:]:
        q_j = fit.q[joint.idx_q]
        free[joint.idx_v] = min(q_j - model.lowerPositionLimit[joint.idx_q],
                                model.upperPositionLimit[joint.idx_q] - q_j) > 1e-4
    _, jac = ik._jacobian(fit.q)
    J = jac[:, free]
    step = np.linalg.lstsq(J.T @ J, -gradient[free], rcond=None)[0]
    assert np.max(np.abs(J @ step)) < 5e-5  # a twentieth of the markers' 1 mm noise


def test_iteration_limit_is_not_called_converged(subject):
    """A frame stopped by its iteration limit far from the fit is reported not converged."""
    model = subject.human.model
    ik = MarkerIK(model, subject.marker_frames)
    targets = ik.positions(_perturbed_posture(subject, seed=9, spread=0.5))
    fit = ik.solve_frame(subject.q_static, targets, 1)
    assert not fit.converged and fit.iterations == 1


def test_joint_limits_hold(subject):
    """Targets that ask for knee hyperextension put the knee at its limit: the best fit there.

    From a knee bent 0.6 rad, markers of a pose with the left knee 0.5 rad past its limit
    (and the right one bent) leave the knee exactly at its limit, and every marker where the
    fit of a model whose knee cannot move from that limit puts it (to 1 um).
    """
    model = subject.human.model
    knee = model.joints[model.getJointId("left_knee_Z")].idx_q
    right_knee = model.joints[model.getJointId("right_knee_Z")].idx_q
    q_bad = subject.q_static.copy()
    q_bad[knee], q_bad[right_knee] = -0.5, 0.3
    ik = MarkerIK(model, subject.marker_frames)
    targets = ik.positions(q_bad)
    start = subject.q_static.copy()
    start[knee] = 0.6
    fit = ik.solve_frame(start, targets, 50)
    assert fit.converged
    assert fit.q[knee] == pytest.approx(model.lowerPositionLimit[knee], abs=1e-9)
    held = model.copy()
    held.upperPositionLimit[knee] = held.lowerPositionLimit[knee]
    start[knee] = held.lowerPositionLimit[knee]
    reference = MarkerIK(held, subject.marker_frames).solve_frame(start, targets, 50)
    assert reference.converged
    np.testing.assert_allclose(ik.positions(fit.q), ik.positions(reference.q), atol=1e-6)


def test_marker_weights_are_obeyed(subject):
    """A marker's weight counts as that many copies of it; a weight of 0 leaves it out.

    Weighted least squares by hand: weight 4 on one marker (displaced 3 cm) gives the fit of
    the same targets with that marker listed four times at weight 1, and weight 0 recovers
    the true pose as if the marker were missing. Equal weights give neither (0.07 rad away).
    """
    model = subject.human.model
    q_true = _perturbed_posture(subject, seed=11)
    names, frames = subject.marker_names, list(subject.marker_frames)
    targets = MarkerIK(model, frames).positions(q_true)
    moved = names.index("LKNE")
    targets[moved] += [0.0, 0.03, 0.0]
    options = IKOptions(temporal_weight=0.0, gradient_tolerance=1e-12, relative_tolerance=1e-14)

    def fit(weights, frame_ids=frames, target=targets):
        ik = MarkerIK(model, frame_ids, weights, options)
        return ik.solve_frame(subject.q_static, target, 200)

    weights = np.ones(len(names))
    weights[moved] = 4.0
    weighted = fit(weights)
    copies = fit(None, frames + 3 * [frames[moved]], np.vstack([targets, 3 * [targets[moved]]]))
    assert np.abs(pin.difference(model, weighted.q, copies.q)).max() < 1e-6
    weights[moved] = 0.0
    ignored = fit(weights)
    assert np.abs(pin.difference(model, ignored.q, q_true)).max() < 1e-6
    assert ignored.distances[moved] == pytest.approx(0.03, abs=1e-6)
    equal = fit(None)
    for other in (weighted, ignored):
        assert np.abs(pin.difference(model, other.q, equal.q)).max() > 0.01


#: Plug-in-Gait's segments (Vicon's marker placement guide): the markers a turn of each joint
#: carries along, every one of them (the left side; the right mirrors it).
CARRIED = {
    "left_knee_Z": {"LTIB", "LANK", "LHEE", "LTOE"},
    "left_hip_Z": {"LTHI", "LKNE", "LTIB", "LANK", "LHEE", "LTOE"},
    "left_elbow_Z": {"LWRA", "LWRB", "LFIN"},
    "middle_lumbar_Z": {"LFHD", "LBHD", "RFHD", "RBHD", "C7", "T10", "CLAV", "STRN", "RBAK",
                        "LSHO", "LUPA", "LELB", "LWRA", "LWRB", "LFIN",
                        "RSHO", "RUPA", "RELB", "RWRA", "RWRB", "RFIN"},
}


def test_static_registration_is_exact(subject, static_trial):
    """At the static pose every model marker is on its static trial's mean marker (1 nm)."""
    mean = np.nanmean(static_trial.markers, axis=0)
    measured = mean[[static_trial.marker_index(n) for n in subject.marker_names]]
    positions = MarkerIK(subject.human.model, subject.marker_frames).positions(subject.q_static)
    np.testing.assert_allclose(positions, measured, atol=1e-9)


@pytest.mark.parametrize("joint", list(CARRIED))
def test_markers_ride_their_plug_in_gait_segments(subject, joint):
    """Turning a joint moves exactly the markers of Plug-in-Gait's segments beyond it."""
    model = subject.human.model
    ik = MarkerIK(model, subject.marker_frames)
    q = subject.q_static.copy()
    q[model.joints[model.getJointId(joint)].idx_q] += 0.3
    moved = np.linalg.norm(ik.positions(q) - ik.positions(subject.q_static), axis=1) > 1e-9
    assert {n for n, m in zip(subject.marker_names, moved, strict=True) if m} == CARRIED[joint]


def test_static_forearms_are_semi_prone(subject):
    """The static pose turns each forearm as its styloid markers say: between neutral and prone.

    The URDF's zero is the anatomical position (palm forward); standing relaxed, the palms face
    the thighs or behind, 90 to 150 degrees of pronation from it.
    """
    model = subject.human.model
    for side in ("left", "right"):
        idx = model.joints[model.getJointId(f"{side}_elbow_Y")].idx_q
        assert 90.0 < np.degrees(subject.q_static[idx]) < 150.0


@pytest.fixture(scope="module", params=["stoop1", "stoop2", "stoop3"])
def stoop_fit(request, subject):
    """The inverse kinematics of a bundled stoop trial with the bundled static trial's subject."""
    trial = load_trial(*stoop_files(request.param))
    return trial, compute_kinematics(trial, subject, LiftOptions()).fit


def test_stoop_trials_meet_the_marker_targets(stoop_fit):
    """Every frame converges, the largest marker error is <= 40 mm, every frame's RMS <= 20 mm."""
    _, fit = stoop_fit
    assert fit.converged.all()
    assert np.nanmax(fit.residuals) <= 0.040
    assert np.nanmax(fit.rms_residual) <= 0.020


def test_joint_angles_wobble_no_more_than_the_markers(stoop_fit):
    """No joint angle departs from its 6 Hz low-pass more than the markers do over a 25 mm lever.

    A joint that jumps between frames where the markers move smoothly (an axial rotation of
    the arm turning back and forth) shows as a departure from its low-pass.
    """
    trial, fit = stoop_fit
    markers = trial.markers.reshape(trial.n_frames, -1)
    marker_wobble = np.max(np.abs(markers - lowpass(markers, trial.rate)))
    angles = fit.q[:, 7:]
    angle_wobble = np.max(np.abs(angles - lowpass(angles, trial.rate)), axis=0)
    assert np.max(angle_wobble) <= marker_wobble / SHORTEST_LEVER


def test_forearms_stay_off_their_rotation_limits(stoop_fit, subject):
    """The forearms' rotation (elbow_Y) never sits at its limits: the registration is anatomical.

    With the forearm's zero at the static pose instead of the anatomical position, the
    supination limit came 20 degrees from the relaxed pose, and the fit sat on it.
    """
    _, fit = stoop_fit
    model = subject.human.model
    for side in ("left", "right"):
        idx = model.joints[model.getJointId(f"{side}_elbow_Y")].idx_q
        margin = np.radians(1.0)
        assert np.all(fit.q[:, idx] > model.lowerPositionLimit[idx] + margin)
        assert np.all(fit.q[:, idx] < model.upperPositionLimit[idx] - margin)


def test_first_frames_as_static_trial_fit_too(subject):
    """With the trial's first frames as static trial (no --static), stoop2 still fits in 40 mm."""
    trial = load_trial(*stoop_files("stoop2"))
    own = build_subject(trial, SubjectOptions(static_frames=10), load_human(with_visuals=False),
                        ["plate2"])
    fit = compute_kinematics(trial, own, LiftOptions()).fit
    assert fit.converged.all() and np.nanmax(fit.residuals) <= 0.040
