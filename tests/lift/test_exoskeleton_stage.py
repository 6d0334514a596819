"""The lifting trial with the exoskeleton: every frame solved, loads plausible and consistent."""

import math

import numpy as np
import pinocchio as pin
import pytest

from pinprbm.lift.device import AXES
from pinprbm.lift.exoskeleton import TRIAL_TOLERANCES, TrialExoskeleton
from pinprbm.lift.export import device_columns
from pinprbm.statics.equilibrium import SolverOptions


def test_every_frame_converged_and_stable(exo_lift):
    """All frames of stoop1 converge, are stable, and meet the trial's residual tolerance."""
    exoskeleton, result = exo_lift
    device = result.device
    assert np.all(device.converged) and np.all(device.stable)
    assert np.all(device.min_eigenvalue > 0.0)
    assert np.max(device.residual) <= TRIAL_TOLERANCES.tolerance
    assert all(r is not None and r.stable for r in device.equilibria)


def test_trial_tolerances_change_no_load_that_matters(exo_lift, lift_result, subject):
    """Solved to 1e-8 N m instead of the trial's 1e-4, the wrenches move by under 1e-3 N."""
    exoskeleton, result = exo_lift
    tight = TrialExoskeleton(subject.human, solver_options=SolverOptions(),
                             fitting=exoskeleton.assembly.fitting)  # the same fit
    frames = range(60, 160, 4)  # through the deepest stoop, where the strings pull
    q = lift_result.q
    for k in frames:  # each frame started from the trial's own neighbours
        start = result.device.equilibria[k - 1]
        before = [result.device.equilibria[k - 3], result.device.equilibria[k - 2]]
        exact = tight.solver.solve(q[k], start, before)
        assert exact.residual <= 1e-8
        for name, wrench in exact.interfaces.items():
            assert result.device.equilibria[k].interfaces[name] == pytest.approx(wrench,
                                                                                abs=1e-3)


def test_columns_name_every_interface(exo_lift):
    """The table has exo_<interface>_fx..mz for each interface and the string tensions."""
    exoskeleton, result = exo_lift
    columns = device_columns(result.device)
    for interface in exoskeleton.assembly.interfaces:
        for axis in AXES:
            assert f"exo_{interface.name}_{axis}" in columns
            np.testing.assert_array_equal(
                columns[f"exo_{interface.name}_{axis}"],
                result.device.wrench(interface.name)[:, AXES.index(axis)])
    for side in ("left", "right"):
        tension = columns[f"exo_{side}_string_tension_N"]
        assert np.all(tension >= -1e-9) and tension.max() > 10.0


def test_interface_wrenches_reach_the_dynamics(exo_lift, lift_result, subject):
    """The change of the lumbar moment equals the moment of the glove forces about L5/S1."""
    exoskeleton, result = exo_lift
    k = int(np.argmax(lift_result.l5s1_extension))
    model = subject.human.model
    data = model.createData()
    pin.computeJointJacobians(model, data, lift_result.q[k])
    joint = model.getJointId("middle_lumbar_Z")
    lumbar = data.oMi[joint]
    axis = pin.getJointJacobian(model, data, joint, pin.WORLD)[3:, model.joints[joint].idx_v]
    assembly = exoskeleton.assembly
    change = 0.0
    for side in ("left", "right"):
        force = result.device.wrench(f"{side}_glove")[k, :3]
        glove = assembly.model.frames[assembly.model.getFrameId(f"exo_{side}_glove")]
        hand = data.oMi[model.getJointId(f"{side}_wrist_X")]
        point = hand.act(glove.placement.translation)
        change += np.cross(point - lumbar.translation, force) @ axis
    difference = result.moment("middle_lumbar_Z")[k] - lift_result.moment("middle_lumbar_Z")[k]
    assert difference == pytest.approx(-change, rel=1e-6, abs=1e-6)


def test_every_interface_and_the_hardware_reach_the_pelvis_balance(exo_lift, lift_result):
    """The pelvis residual changes by minus all the exoskeleton's loads on the human, exactly.

    Same motion, same recorded ground: the free flyer's wrench must make up for every added
    load. So the residual (world axes, moment about the pelvis origin) changes by minus the
    sum of the five interface wrenches, each at its interface point, of the foot hardware's
    weight (0.3 kg each) at its centre of mass, and of the device's whole weight carried by
    the plates under its wearer (upwards at the device's centre of mass), frame by frame. The
    device being in equilibrium, the first two add up to its weight: the change is nil.
    """
    exoskeleton, result = exo_lift
    assembly = exoskeleton.assembly
    gravity = assembly.model.gravity.linear
    for k in range(0, result.time.size, 10):
        solved = result.device.equilibria[k]
        ev = solved.equilibrium.evaluation
        origin = result.q[k, :3]
        total = np.zeros(6)
        for interface in assembly.interfaces:
            wrench = solved.interfaces[interface.name]
            point = ev.placement(interface.point.frame).translation
            total += np.r_[wrench[:3], wrench[3:] + np.cross(point - origin, wrench[:3])]
        for hardware in assembly.fitting.hardware:
            weight = hardware.mass * gravity
            centre = ev.placement(hardware.human_frame).act(np.array(hardware.com))
            total += np.r_[weight, np.cross(centre - origin, weight)]
        mass = assembly.mass()
        whole = pin.centerOfMass(assembly.model, assembly.model.createData(), solved.q)
        human = assembly.human.model
        person = pin.centerOfMass(human, human.createData(), result.q[k])
        own = sum(i.mass for i in human.inertias)
        centre = ((own + mass) * whole - own * person) / mass
        carried = -mass * gravity
        total += np.r_[carried, np.cross(centre - origin, carried)]
        change = result.pelvis_residual[k] - lift_result.pelvis_residual[k]
        np.testing.assert_allclose(change, -total, atol=1e-6)
        np.testing.assert_allclose(change, 0.0, atol=1e-5)
    assert sum(h.mass for h in assembly.fitting.hardware) == pytest.approx(0.6)


def test_exoskeleton_weighs_on_the_plates_not_on_the_pelvis_balance(exo_lift, lift_result,
                                                                    subject):
    """Worn, the device's weight goes to the plates under its wearer: the residual is unchanged.

    In static equilibrium the loads the exoskeleton puts on the human (its interfaces) add up
    to the weight of its free parts; with the foot hardware's weight, carried by the feet, it
    is the whole mass the assembly adds to the human (3.04 kg). The trial's plates, recorded
    without it, do not carry it; the pipeline adds it to the ground (``worn_weight``), so the
    pelvis residual with the device is the one without, in every frame (to the trial's solver
    tolerance), and not 3.04 kg x g larger.
    """
    exoskeleton, result = exo_lift
    assembly = exoskeleton.assembly
    mass = pin.computeTotalMass(assembly.model) - pin.computeTotalMass(subject.human.model)
    assert mass == pytest.approx(assembly.mass(), abs=1e-9) and mass > 3.0
    assert result.device.converged.all()
    np.testing.assert_allclose(result.pelvis_residual, lift_result.pelvis_residual, atol=1e-2)


def test_largest_joint_angle_is_that_of_the_springs_joints(exo_lift):
    """exo_largest_joint_angle_deg is the largest |q| of the beams' joints: 31.6 deg on stoop1."""
    exoskeleton, result = exo_lift
    model = exoskeleton.assembly.model
    joints = [joint for beam in exoskeleton.assembly.beams.values() for joint in beam.joints]
    expected = [max(abs(math.degrees(r.q[model.joints[model.getJointId(j)].idx_q]))
                    for j in joints) for r in result.device.equilibria]
    angles = result.device.largest_joint_angle_deg
    assert angles == pytest.approx(expected, abs=1e-9)
    assert 25.0 < angles.max() < 45.0  # regression pin: 31.6 deg (the checks pass)


def test_the_trajectory_holds_each_frames_beam_shapes(exo_lift):
    """Bows and tip deflections per frame are the frame's equilibrium's.

    The lower springs bow rearward (behind the legs) in every frame, and their tips come
    closer to their mounts than the straight beam's (the chord is shorter than the beam).
    """
    _, result = exo_lift
    device = result.device
    assert set(device.held_beams) == {"exo_left_lower", "exo_right_lower"}
    assert device.bows.shape == (device.frames, 2)
    assert device.tip_deflections.shape == (device.frames, len(device.beams), 3)
    for k in (0, 90, 180):
        solved = device.equilibria[k]
        for j, beam in enumerate(device.held_beams):
            assert device.bows[k, j] == solved.bows[beam]
        for j, beam in enumerate(device.beams):
            np.testing.assert_array_equal(device.tip_deflections[k, j],
                                          solved.tip_deflections[beam])
    assert np.all(device.bows > 0.0)
    lower = [device.beams.index(b) for b in device.held_beams]
    assert np.all(device.tip_deflections[:, lower, 0] < 0.0)
