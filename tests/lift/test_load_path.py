"""What the device does to the wearer in a lift: load path, interface forces, checks."""

from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from pinprbm.body.postures import posture
from pinprbm.exo.assembly import Assembly, robots_dir
from pinprbm.exo.standing import standing_loads
from pinprbm.lift.device import CARRIED, DeviceFrame, DeviceTrajectory
from pinprbm.lift.device_report import _forces_line
from pinprbm.lift.exoskeleton import TrialExoskeleton
from pinprbm.lift.export import table
from pinprbm.lift.interface_forces import InterfaceForces, interface_forces
from pinprbm.lift.inverse_dynamics import ExternalWrench
from pinprbm.lift.joint_table import joint_table
from pinprbm.lift.load_path import load_path
from pinprbm.lift.pipeline import run_lift
from pinprbm.lift.quality import Check, joint_rise_check, standing_checks
from tests.exo.test_standing import HARDWARE, _rest_shifted

G = 9.81
ROLES = {"pelvis": "root", "left_foot": "held", "right_foot": "held", "left_glove": "glove",
         "right_glove": "glove"}


def _frame(forces: dict, mass: float = 2.0) -> DeviceFrame:
    """A hand-made device frame: the forces on the human (world) at zero points, a mass."""
    wrenches = {name: np.r_[force, 0.0, 0.0, 0.0] for name, force in forces.items()}
    return DeviceFrame(wrenches=wrenches, points={n: np.zeros(3) for n in wrenches},
                       roles={n: ROLES[n] for n in wrenches}, masses={CARRIED: mass},
                       mass_centres={CARRIED: np.zeros(3)})


def test_shares_of_a_hand_made_device_are_its_force_balance():
    """Gloves lift 100 N, the pelvis is pushed down 80 N: the feet take 100 + 2 g - 80 N."""
    feet = -(2.0 * G + 100.0 - 80.0) / 2  # each foot's fz, so that the forces add up to m g
    balanced = _frame({"pelvis": [30.0, 0, -80.0], "left_foot": [-10.0, 0, feet],
                       "right_foot": [-10.0, 0, feet], "left_glove": [-5.0, 0, 60.0],
                       "right_glove": [-5.0, 0, 40.0]})
    path = load_path(DeviceTrajectory.from_frames([balanced, balanced]))
    assert path.weight == pytest.approx(2.0 * G)
    np.testing.assert_allclose(path.glove, 100.0)
    np.testing.assert_allclose(path.root, 80.0)
    np.testing.assert_allclose(path.held, 2.0 * G + 20.0)
    np.testing.assert_allclose(path.held + path.root, path.glove + path.weight)
    np.testing.assert_allclose(path.unbalanced, 0.0, atol=1e-12)
    peak = path.summary()["at_peak"]
    assert peak["root_percent"] == pytest.approx(80.0)
    assert peak["held_percent"] == pytest.approx(2.0 * G + 20.0)
    assert path.held_names == ("left_foot", "right_foot") and path.root_name == "pelvis"


def test_an_unbalanced_device_shows_what_is_missing_and_no_share_of_no_load():
    """A device whose forces miss 10 N is 10 N unbalanced; under 10 N of glove load no %."""
    frame = _frame({"pelvis": [0, 0, -10.0], "left_foot": [0, 0, -10.0],
                    "left_glove": [0, 0, 5.0]}, mass=0.0)
    path = load_path(DeviceTrajectory.from_frames([frame]))
    np.testing.assert_allclose(path.unbalanced, 15.0)
    assert path.summary()["at_peak"]["root_percent"] is None
    assert np.isnan(path.percent(path.root)).all()
    no_gloves = _frame({"pelvis": [0, 0, -10.0]})
    assert load_path(DeviceTrajectory.from_frames([no_gloves])) is None


def test_shares_add_up_to_the_glove_load_and_weight_on_the_bundled_trial(exo_lift):
    """stoop1: feet + pelvis = gloves + the device's weight in every frame, in the CSV too."""
    exoskeleton, result = exo_lift
    assembly = exoskeleton.assembly
    path = load_path(result.device)
    assert path.weight == pytest.approx((assembly.mass() - HARDWARE) * G, rel=1e-9)
    assert np.abs(path.unbalanced).max() < 1e-3
    assert path.glove.max() > 100.0  # the strings take a part of the box
    names, data = table(result)
    column = dict(zip(names, data.T, strict=True))
    np.testing.assert_allclose(column["exo_glove_load_N"],
                               column["exo_left_glove_fz"] + column["exo_right_glove_fz"])
    np.testing.assert_allclose(column["exo_load_to_held_N"] + column["exo_load_to_root_N"],
                               column["exo_glove_load_N"] + column["exo_device_weight_N"],
                               atol=1e-3)
    assert column["exo_hardware_left_foot_weight_N"] == pytest.approx(0.3 * G)
    # the points: the pelvis point is the first interface's, a glove's is at its hand
    np.testing.assert_allclose(column["exo_pelvis_px"], result.device.points[:, 0, 0])


def test_the_pelvis_pad_force_is_in_the_pelvis_axes(human):
    """A pelvis turned 90 deg about world z: a world +y force is its forward (normal) force."""
    q = posture(human, "standing")
    upright = pin.Quaternion(q[3:7]).toRotationMatrix()
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0, 0, np.pi / 2) @ upright).coeffs()
    data = human.model.createData()
    pin.framesForwardKinematics(human.model, data, q)
    forward = data.oMf[human.model.getFrameId("middle_pelvis")].rotation[:, 0]
    frame = DeviceFrame(wrenches={"pelvis": np.r_[50.0 * forward, 0, 0, 0],
                                  "left_foot": np.r_[3.0, 4.0, -7.0, 0, 0, 0]},
                        points={"pelvis": np.zeros(3), "left_foot": np.zeros(3)},
                        roles={"pelvis": "root", "left_foot": "held"},
                        segments={"pelvis": "middle_pelvis", "left_foot": "left_foot"})
    forces = interface_forces(DeviceTrajectory.from_frames([frame]), human.model, q[None])
    peaks = forces.peaks()
    assert peaks["root"]["normal_N"] == pytest.approx(50.0)
    assert peaks["root"]["along_N"] == pytest.approx(0.0, abs=1e-9)
    assert peaks["held"]["left_foot"] == {"vertical_N": pytest.approx(-7.0),
                                          "horizontal_N": pytest.approx(5.0)}


def _standing_run(human, exoskeleton=None):
    """The device solved on the standing posture as a lift's first and last frames."""
    device = TrialExoskeleton(human, exoskeleton=exoskeleton, device_fit="none")
    q = posture(human, "standing")
    frames = [device.solve_frame(q, 0), device.solve_frame(q, 1)]
    return SimpleNamespace(device=DeviceTrajectory.from_frames(frames), q=np.array([q, q]))


def test_the_lift_standing_check_is_the_device_standing_check(human):
    """On the standing posture the lift's check finds what `pinprbm exo` finds, and passes."""
    run = _standing_run(human)
    force, moment = standing_checks(run, human.model)
    loads = standing_loads(Assembly(human), posture(human, "standing"))
    assert force.value == pytest.approx(max(loads.forces.values()), rel=1e-6)
    assert moment.value == pytest.approx(loads.moment, abs=1e-6)
    assert force.passed and moment.passed


def test_rest_angles_off_by_a_few_degrees_fail_the_lift_standing_check(human, tmp_path):
    """The strips' rest angles 3 deg off: the standing frames' loads fail the check."""
    path = tmp_path / "exoskeleton.urdf"
    path.write_text(_rest_shifted((robots_dir() / "exoskeleton.urdf").read_text(), 3.0))
    (tmp_path / "exoskeleton_fitting.json").write_text(
        (robots_dir() / "exoskeleton_fitting.json").read_text())
    checks = standing_checks(_standing_run(human, path), human.model)
    assert not all(check.passed for check in checks)


class PushOn:
    """A device of its own: a constant force on a human frame."""

    def __init__(self, frame, force):
        self.frame, self.force = frame, np.r_[force, 0.0, 0.0, 0.0]

    def solve_frame(self, q_human, frame_index):
        """Return the push at the frame's origin."""
        return DeviceFrame(external_wrenches=(ExternalWrench(self.frame, self.force),),
                           wrenches={"push": self.force}, points={"push": np.zeros(3)})


def test_a_device_that_raises_another_joint_warns(stoop_trial, subject, lift_result):
    """200 N down on a foot raises the knee's peak: a warning; on the pelvis or trunk: none."""
    options = lift_result.options
    foot = run_lift(stoop_trial, subject, options, device=PushOn("left_foot", [0, 0, -200.0]))
    warned = joint_rise_check(lift_result, foot)
    assert warned.warning and not warned.passed and not warned.failed
    assert warned.value > 10.0 and "WARNING" in warned.line()
    pelvis = run_lift(stoop_trial, subject, options, device=PushOn("middle_pelvis", [5.0, 0, 0]))
    assert joint_rise_check(lift_result, pelvis).passed
    # a push on the thorax raises L5/S1 alone of the table's joints: the target, no warning
    trunk = run_lift(stoop_trial, subject, options, device=PushOn("middle_thorax", [0, 0, -200.0]))
    rows = {row.name: row for row in joint_table(lift_result, trunk)}
    assert rows["L5/S1"].change_percent > 10.0
    assert joint_rise_check(lift_result, trunk).passed


def test_a_warning_check_does_not_fail():
    """A warning beyond its limit is not passed, not failed; a plain check beyond it fails."""
    assert Check("x", 11.0, 10.0, "%", "x", warning=True).failed is False
    assert Check("x", 11.0, 10.0, "%", "x").failed
    assert "FAILED" in Check("x", 11.0, 10.0, "%", "x").line()


def test_the_pads_force_along_the_skin_is_told_with_its_direction():
    """A pad force of -187 N along the frame's Y (up) reads 187 N down the back."""
    forces = InterfaceForces("pelvis", "middle_pelvis", np.array([676.0, 10.0]),
                             np.array([-187.0, 5.0]), np.array([187.0, 5.0]),
                             {"left_foot": np.array([[159.0, 182.0], [1.0, 1.0]])})
    line = _forces_line(forces)
    assert "normal 676 N pressing forward" in line
    assert "along the skin 187 N (its Y part 187 N down the back)" in line
    forces = InterfaceForces("pelvis", "middle_pelvis", np.array([1.0]), np.array([20.0]),
                             np.array([20.0]), {})
    assert "(its Y part 20 N up the back)" in _forces_line(forces)


def test_the_standing_moment_is_told_by_its_planes(human):
    """A pure 5 N m couple about world X (forward) on the pelvis: all of it frontal."""
    q = posture(human, "standing")
    couple = {"pelvis": np.array([0.0, 0.0, 0.0, 5.0, 0.0, 0.0])}
    frame = DeviceFrame(wrenches=couple, points={"pelvis": np.zeros(3)},
                        segments={"pelvis": "middle_pelvis"}, masses={CARRIED: 0.0},
                        mass_centres={CARRIED: np.zeros(3)})
    run = SimpleNamespace(device=DeviceTrajectory.from_frames([frame, frame]),
                          q=np.array([q, q]))
    _, moment = standing_checks(run, human.model)
    assert moment.value == pytest.approx(5.0)
    assert "frontal 5.0, sagittal 0.0, transverse 0.0 N m" in moment.what
