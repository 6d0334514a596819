import numpy as np
import pinocchio as pin

from pinprbm.ik import IKOptions, MarkerIK


def test_recovers_a_known_posture(subject):
    """From markers of a known posture the IK recovers it (zero residual) from a perturbed start."""
    model = subject.human.model
    rng = np.random.default_rng(1)
    q_true = pin.integrate(
        model, subject.q_static, np.r_[np.zeros(6), rng.normal(0, 0.2, model.nv - 6)]
    )
    q_true[7:] = np.clip(q_true[7:], model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
    ik = MarkerIK(model, subject.marker_frames, options=IKOptions())
    targets = ik.positions(q_true)
    q, residual, converged, _ = ik.solve_frame(
        pin.integrate(model, q_true, rng.normal(0, 0.05, model.nv)), targets, 30
    )
    assert converged and residual.max() < 1e-6


def test_joint_limits_hold(subject):
    """Targets that ask for knee hyperextension leave the knee at its limit, not beyond."""
    model = subject.human.model
    q = subject.q_static.copy()
    knee = model.joints[model.getJointId("left_knee_Z")].idx_q
    q_bad = q.copy()
    q_bad[knee] = -0.5
    ik = MarkerIK(model, subject.marker_frames)
    targets = ik.positions(q_bad)
    q_fit, _, _, _ = ik.solve_frame(q, targets, 20)
    assert q_fit[knee] >= model.lowerPositionLimit[knee] - 1e-9


def test_trial_marker_fit_and_speed(lift_result):
    """The whole stoop trial fits with a mean marker residual <= 15 mm in well under 2 s."""
    assert np.nanmean(lift_result.marker_mean) <= 0.015
    assert lift_result.timings["inverse_kinematics"] < 2.0


def test_static_registration_is_exact(subject):
    """At the static pose the registered markers sit on the static trial's mean markers."""
    assert subject.static_residual < 1e-6
    assert 75 < subject.mass < 90


def test_failed_qp_takes_no_step(subject):
    """A QP that proxsuite does not solve gives no step, and the frame ends not converged."""
    model = subject.human.model
    q = subject.q_static.copy()
    knee = model.joints[model.getJointId("left_knee_Z")].idx_q
    q_bad = q.copy()
    q_bad[knee] = -0.5  # beyond the knee limit: the step's box constraint is active
    ik = MarkerIK(model, subject.marker_frames)
    ik._qp.settings.max_iter = 1  # too few iterations to meet a zero tolerance
    ik._qp.settings.eps_abs = 0.0
    targets = ik.positions(q_bad)
    dq, distances = ik.step(q, targets)
    assert dq is None and np.isfinite(distances).all()
    q_fit, _, converged, made = ik.solve_frame(q, targets, 5)
    assert not converged and made == 1
    np.testing.assert_array_equal(q_fit, q)
