import numpy as np
import pinocchio as pin

from pinprbm.lift.inverse_dynamics import ExternalWrench, joint_forces, rnea_frame

GRAVITY = np.array([0.0, 0.0, -9.81])


def _upper_body_joints(model, lumbar):
    return [j for j in range(1, model.njoints) if j == lumbar or lumbar in _ancestors(model, j)]


def _ancestors(model, j):
    out = []
    while j > 0:
        j = model.parents[j]
        out.append(j)
    return out


def test_static_lumbar_moment_is_upper_body_weight(subject):
    """Standing still, the lumbar moment is the moment of the upper body's weight."""
    human = subject.human
    model, data = human.model, human.model.createData()
    q = subject.q_static.copy()
    q[7 + 6] = 0.6  # lean the trunk forward (middle_lumbar_Z) to get a lever arm
    zero = np.zeros(model.nv)
    out = rnea_frame(human, data, q, zero, zero, [])
    lumbar = human.joint_id("middle_lumbar_X")
    pin.forwardKinematics(model, data, q)
    p = data.oMi[lumbar].translation
    moment = np.zeros(3)
    for j in _upper_body_joints(model, lumbar):
        inertia = model.inertias[j]
        com = data.oMi[j].act(inertia.lever)
        moment += np.cross(com - p, -inertia.mass * GRAVITY)  # support force m g at the COM
    expected = data.oMi[lumbar].rotation.T @ moment
    np.testing.assert_allclose(out.lumbar[3:], expected, atol=1e-8)
    assert out.lumbar[5] > 20.0  # extension, tens of N m for a 0.6 rad lean


def test_bottom_up_lumbar_wrench_is_the_lower_body_balance(subject):
    """Standing on a ground force that does not balance the body, bottom-up sees only below L5/S1.

    Still, the lower body (pelvis and legs) is in equilibrium under the ground force, its own
    weight and what the upper body applies through L5/S1: so the wrench the pelvis applies to
    the upper body is the ground force plus the lower body's weight, with their moment about
    the lumbar joint, whatever the upper body does; the top-down one is the upper body's
    weight's (by hand, below) and the two differ by the unbalanced part, the residual.
    """
    human = subject.human
    model, data = human.model, human.model.createData()
    q = subject.q_static.copy()
    q[7 + 6] = 0.6  # a trunk leant forward: the two estimates differ by more than a sign
    zero = np.zeros(model.nv)
    ground_point = np.array([0.05, 0.02, 0.0])
    ground = np.array([15.0, -4.0, 700.0])  # short of the weight: not in balance
    out = rnea_frame(human, data, q, zero, zero,
                     [ExternalWrench("left_foot", np.r_[ground, 0, 0, 0], ground_point)])
    lumbar = human.joint_id("middle_lumbar_X")
    upper = set(_upper_body_joints(model, lumbar))
    pin.forwardKinematics(model, data, q)
    p = data.oMi[lumbar].translation
    force = ground.copy()
    moment = np.cross(ground_point - p, ground)
    for j in range(1, model.njoints):
        if j in upper:
            continue
        inertia = model.inertias[j]
        com = data.oMi[j].act(inertia.lever)
        force += inertia.mass * GRAVITY
        moment += np.cross(com - p, inertia.mass * GRAVITY)
    R = data.oMi[lumbar].rotation
    np.testing.assert_allclose(out.lumbar_bottom_up, np.r_[R.T @ force, R.T @ moment], atol=1e-8)
    assert np.abs(out.lumbar_bottom_up - out.lumbar).max() > 10.0


def test_pelvis_residual_vanishes_when_ground_balances(subject):
    """Standing on a ground force equal to the weight under the COM, the pelvis residual is zero."""
    human = subject.human
    model, data = human.model, human.model.createData()
    q = subject.q_static
    com = pin.centerOfMass(model, data, q)
    weight = -pin.computeTotalMass(model) * GRAVITY
    wrenches = [
        ExternalWrench("left_foot", np.r_[0.5 * weight, 0, 0, 0], com),
        ExternalWrench("right_foot", np.r_[0.5 * weight, 0, 0, 0], com),
    ]
    zero = np.zeros(model.nv)
    out = rnea_frame(human, data, q, zero, zero, wrenches)
    assert np.abs(out.residual).max() < 1e-8
    np.testing.assert_allclose(out.lumbar_bottom_up, out.lumbar, atol=1e-8)


def test_wrench_about_point_equals_wrench_at_origin(subject):
    """A force at a point equals that force at the frame origin plus the moment of the offset."""
    human = subject.human
    model, data = human.model, human.model.createData()
    pin.framesForwardKinematics(model, data, subject.q_static)
    origin = data.oMf[human.frame_id("left_hand")].translation
    point = origin + [0.1, -0.05, 0.2]
    force = np.array([3.0, -20.0, 7.0])
    a = joint_forces(human, data, [ExternalWrench("left_hand", np.r_[force, 0, 0, 0], point)])
    b = joint_forces(
        human, data, [ExternalWrench("left_hand", np.r_[force, np.cross(point - origin, force)])]
    )
    j = human.body_joint("left_hand")
    np.testing.assert_allclose(a[j].vector, b[j].vector, atol=1e-12)
