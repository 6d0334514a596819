"""A synthetic lifting trial with a known answer, written in the lifting data set's formats.

The subject (scaled to the bundled static trial) stands still, bends into the deep stoop of the
bundled stoop1 (its inverse kinematics at frame 100), leant to the left, holds still
while the hands take over a box, rises with it and stands still again; the stoop is moved so
that its feet stand where the static pose's do. The lean puts more weight on the left foot, and
the box's centre of mass is nearer the left hand. Bending and rising follow a smooth step
(:func:`smooth_step`), fast (0.9 s down, 1.0 s up: peak hip rate 300 deg/s), the centre of mass
kept over the feet so that the centre of pressure stays under them (the pelvis placed for it:
the feet then slide up to 5 cm, which the answer includes, since the same motion drives it).
Fast enough for the velocity terms to matter: without them the pelvis would need a residual
force of a third of the body weight and the bottom-up L5/S1 moment would be 5 % off.

From the motion (exact configurations; velocities and accelerations by central differences of
1e-4 s on the configuration curve) and the box (its weight taken over by the hands in the hold,
then ``m (g - a)``), the generator computes the ground wrench the dynamics need (``pin.rnea``'s
free-flyer force) and splits it between the feet:

- one plate per foot: the left foot carries ``EXTRA_LEFT`` more of the force than the lever
  rule would give it (so that a pipeline that shares per-foot plates by the lever rule is
  caught), and a horizontal
  couple between the feet carries the vertical free moment, so that each foot's wrench is a
  pure force at a centre of pressure on the floor, which is all a plate file holds;
- one plate under both feet: the plate's force at its centre of pressure, shared between the
  feet by the lever rule along the soles (the pipeline's documented model); the free moment
  about the vertical (up to about 12 N m from the lean), which no plate file of the data set
  holds, stays in the truth: it is the one part of the answer the files cannot carry.

With an exoskeleton (``exoskeleton=`` an :class:`~pinprbm.exo.equilibrium.ExoskeletonSolver`),
its equilibrium at each true posture, warm-started frame to frame, puts its interface wrenches
(pelvis, feet, gloves, each at its point) and the foot hardware's weight on the human: they
are in the answer, and the ground forces are those that balance them, as plates under a
person wearing it would record.

The known answer is ``pin.rnea`` with the true motion and these wrenches, turned into the
joints' forces here (:func:`_rnea`), not by the pipeline's own code. The files: a static
trial (the static pose, 1 s) with its plates, and the motion's C3D (markers with seeded noise),
force CSV (box plate zeroed with the box on it, as in the data set, and placed between the feet
plates so that roles cannot come from the file order) and box CSV.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import ezc3d
import numpy as np
import pinocchio as pin

from pinprbm.body.anthropometry import GRAVITY
from pinprbm.lift.inverse_dynamics import ExternalWrench, rnea_frame

RATE = 50.0  # [Hz]
QUIET, BEND, HOLD, RISE, END = 0.4, 0.9, 0.3, 1.0, 0.6  # [s] phases of the motion
LEAN = -0.1  # [rad] at the lumbar and thoracic lateral-bending joints in the stoop: to the left
EXTRA_LEFT = 0.1  # share of the ground force the left plate carries beyond the lever rule's
BOX_MASS = 12.0  # [kg]
BOX_LEFT_SHARE = 0.7  # the box's centre of mass from the right hand towards the left
BOX_BELOW_HANDS = 0.12  # [m] its centre of mass below the hands
STEP = 1e-4  # [s] of the central differences on the exact motion
HAND_FRAMES = ("marker_LFIN", "marker_RFIN")


def smooth_step(tau: np.ndarray) -> np.ndarray:
    """A step from 0 to 1 on [0, 1] whose first four derivatives vanish at both ends.

    126 t^5 - 420 t^6 + 540 t^7 - 315 t^8 + 70 t^9: accelerations and their rates start and
    end at zero, so that the ground forces have no kink a 6 Hz low-pass would smear.
    """
    t = np.clip(tau, 0.0, 1.0)
    return t**5 * (126.0 + t * (-420.0 + t * (540.0 + t * (-315.0 + 70.0 * t))))


def _progress(t: float) -> float:
    """0 standing, 1 in the stoop: down in BEND, HOLD, up in RISE."""
    down = smooth_step((t - QUIET) / BEND)
    up = smooth_step((t - QUIET - BEND - HOLD) / RISE)
    return float(down - up)


def write_c3d(path, names, points_m, rate=RATE, plate=None):
    """Write a C3D (mm) with markers (frames, markers, 3) [m] and optionally one type-2 plate."""
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(names)
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    n = points_m.shape[0]
    data = np.ones((4, len(names), n))
    data[:3] = np.transpose(points_m, (2, 1, 0)) * 1e3
    c["data"]["points"] = data
    if plate is not None:
        c["parameters"]["ANALOG"]["RATE"]["value"] = [2 * rate]
        c["parameters"]["ANALOG"]["LABELS"]["value"] = tuple(f"ch{i}" for i in range(6))
        analogs = np.zeros((1, 6, 2 * n))
        analogs[0, 2] = plate
        c["data"]["analogs"] = analogs
        fp = c["parameters"]["FORCE_PLATFORM"]
        fp["USED"]["value"] = [1]
        fp["TYPE"]["value"] = [2]
        fp["ZERO"]["value"] = [1, 0]
        fp["CORNERS"]["value"] = np.array(
            [[600.0, 0, 0], [0, 0, 0], [0, 400, 0], [600, 400, 0]]
        ).T.reshape(3, 4, 1)
        fp["ORIGIN"]["value"] = np.array([[0.0], [0.0], [-40.0]])
        fp["CHANNEL"]["value"] = np.array([[1], [2], [3], [4], [5], [6]])
        fp["CAL_MATRIX"]["value"] = np.zeros((6, 6, 1))
    c.write(str(path))


def write_csv(path, time, columns) -> None:
    """Write a headerless CSV: time, then the columns, in the data set's layout."""
    np.savetxt(path, np.column_stack([time] + list(columns)), delimiter=",", fmt="%.9g")


@dataclass
class SyntheticTrial:
    """The files of a synthetic trial and its known answer.

    Attributes:
        c3d, forces, box, static, static_forces: The files written.
        time: (frames,) [s].
        q, v, a: The true motion.
        moments: (frames, dofs) true joint moments [N m], the human's one-DoF joints in order.
        l5s1_extension: (frames,) true top-down L5/S1 extension moment [N m].
        joint_names: Names of the joints of ``moments``.
        velocity_effect: (frames, dofs) the moments' change when the velocities are dropped
            from the dynamics (what a pipeline that drops them would get wrong) [N m].
        bottom_up_velocity_effect: (frames,) the same for the bottom-up L5/S1 extension
            moment [N m] (with the velocities it equals the top-down one).
        residual_without_velocity: (frames,) the pelvis residual force [N] a pipeline that
            drops the velocities would report (0 with them).
        box_mass: True box mass [kg].
        feet: ``"per_foot"`` or ``"both"``.
        free_moment: (frames,) vertical free moment of the ground that no plate file holds [N m].
        interfaces: With an exoskeleton, its true wrench on the human per interface,
            (frames, 6) [N, N m], world axes, moment about the interface point; else empty.
    """

    c3d: Path
    forces: Path
    box: Path
    static: Path
    static_forces: Path
    time: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    moments: np.ndarray
    l5s1_extension: np.ndarray
    joint_names: list
    velocity_effect: np.ndarray
    bottom_up_velocity_effect: np.ndarray
    residual_without_velocity: np.ndarray
    box_mass: float
    feet: str
    free_moment: np.ndarray
    interfaces: dict = field(default_factory=dict)


def _feet_frame(human, data):
    """Midpoint of the soles and the angle about z of the right-to-left sole line."""
    left = data.oMf[human.frame_id("left_sole")].translation
    right = data.oMf[human.frame_id("right_sole")].translation
    across = left - right
    return 0.5 * (left + right), np.arctan2(-across[0], across[1])


def asymmetric_stoop(subject, q_deep: np.ndarray) -> np.ndarray:
    """`q_deep` leant to the left, moved so that its feet stand where the static pose's do."""
    human, model = subject.human, subject.human.model
    q_deep = q_deep.copy()
    for joint in ("middle_lumbar_X", "middle_thoracic_X"):
        q_deep[model.joints[human.joint_id(joint)].idx_q] += LEAN
    data = model.createData()
    pin.framesForwardKinematics(model, data, subject.q_static)
    centre_static, heading_static = _feet_frame(human, data)
    pin.framesForwardKinematics(model, data, q_deep)
    centre_deep, heading_deep = _feet_frame(human, data)
    turn = pin.SE3(pin.exp3(np.array([0.0, 0.0, heading_static - heading_deep])), np.zeros(3))
    offset = centre_static - turn.rotation @ centre_deep
    offset[2] = 0.0
    root = pin.SE3(np.eye(3), offset) * turn * pin.XYZQUATToSE3(q_deep[:7])
    q = q_deep.copy()
    q[:7] = pin.SE3ToXYZQUAT(root)
    return q


def _motion(subject, q_deep: np.ndarray, time: np.ndarray):
    """True configurations, velocities and accelerations at `time`.

    The joints and the pelvis's rotation follow the smooth step from the static pose to the
    stoop; the pelvis's position is then set so that the centre of mass moves along the same
    step in the horizontal plane (so that the centre of pressure stays under the feet, as a
    person keeps it) and the lower sole stays on the floor.
    """
    human, model = subject.human, subject.human.model
    data = model.createData()
    tangent = pin.difference(model, subject.q_static, q_deep)

    def com_and_floor(q):
        com = pin.centerOfMass(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        sole = min(data.oMf[human.frame_id(f"{s}_sole")].translation[2] for s in ("left", "right"))
        return com, sole

    com_start, floor = com_and_floor(subject.q_static)
    com_end, _ = com_and_floor(q_deep)

    def q_at(t: float) -> np.ndarray:
        s = _progress(t)
        q = pin.integrate(model, subject.q_static, s * tangent)
        com, sole = com_and_floor(q)
        target = com_start + s * (com_end - com_start)
        q[:2] += target[:2] - com[:2]  # the root's world translation moves the COM with it
        q[2] += floor - sole
        return q

    q = np.array([q_at(t) for t in time])
    v = np.empty((time.size, model.nv))
    a = np.empty((time.size, model.nv))
    for k, t in enumerate(time):
        # Body-frame velocities of the curve at t - h, t, t + h, each from its own two sides.
        def velocity(tc: float) -> np.ndarray:
            return pin.difference(model, q_at(tc - STEP), q_at(tc + STEP)) / (2 * STEP)

        ahead = pin.difference(model, q[k], q_at(t + STEP))
        behind = pin.difference(model, q[k], q_at(t - STEP))
        v[k] = (ahead - behind) / (2 * STEP)
        a[k] = (velocity(t + STEP) - velocity(t - STEP)) / (2 * STEP)
    return q, v, a


def _box(subject, q: np.ndarray, v: np.ndarray, a: np.ndarray, time: np.ndarray):
    """Box centre of mass (frames, 3) [m] and the load of the box on the hands [N]."""
    model = subject.human.model
    data = model.createData()
    ids = [model.getFrameId(f) for f in HAND_FRAMES]
    hands, accel = [], []
    for qk, vk, ak in zip(q, v, a, strict=True):
        pin.forwardKinematics(model, data, qk, vk, ak)
        pin.updateFramePlacements(model, data)
        hands.append([data.oMf[f].translation.copy() for f in ids])
        accel.append(np.mean([pin.getFrameClassicalAcceleration(
            model, data, f, pin.LOCAL_WORLD_ALIGNED).linear for f in ids], axis=0))
    hands, accel = np.array(hands), np.array(accel)  # hands: (frames, left/right, 3)
    lift = QUIET + BEND + HOLD
    k_lift = int(np.searchsorted(time, lift))
    left, right = hands[k_lift, 0], hands[k_lift, 1]
    offset = right + BOX_LEFT_SHARE * (left - right) - 0.5 * (left + right)
    offset[2] -= BOX_BELOW_HANDS
    centre = hands.mean(axis=1) + offset  # the box moves with the hands, without turning
    lifted = time >= lift
    centre[~lifted] = centre[k_lift]  # the hands are still in the hold: no jump at lift-off
    gravity = np.array([0.0, 0.0, -GRAVITY])
    ramp = smooth_step((time - QUIET - BEND) / HOLD)[:, None]
    load = np.where(lifted[:, None], BOX_MASS * (gravity - accel), ramp * BOX_MASS * gravity)
    return centre, load


def _rnea(human, data, q, v, a, loads) -> np.ndarray:
    """``pin.rnea`` with world wrenches: the truth's own bookkeeping, apart from pinprbm.lift's.

    Each load is ``(frame, [f, m], point)``: force [N] and moment [N m] in world axes, the
    moment about the world point (None: about the frame's origin); it acts on the frame's
    parent joint, turned into that joint's local frame at its origin.
    """
    model = human.model
    pin.framesForwardKinematics(model, data, q)
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    for frame, wrench, point in loads:
        fid = human.frame_id(frame)
        joint = model.frames[fid].parentJoint
        at = data.oMf[fid].translation if point is None else point
        about_origin = pin.Force(wrench[:3], wrench[3:] + np.cross(at, wrench[:3]))
        fext[joint] = fext[joint] + data.oMi[joint].actInv(about_origin)
    return pin.rnea(model, data, q, v, a, fext).copy()


def _ground_wrench(human, data, q, v, a, loads):
    """Force [N] and moment about the world origin [N m] the ground must supply."""
    tau = _rnea(human, data, q, v, a, loads)
    root = data.oMi[1]
    force = root.rotation @ tau[:3]
    moment = root.rotation @ tau[3:6] + np.cross(root.translation, force)
    return force, moment


def _exoskeleton_loads(solver, q, previous, before):
    """The exoskeleton's equilibrium at q and its loads on the human (the documented model).

    Each interface's wrench at its point (world axes), and the hardware's weight at its centre
    of mass on its human frame; solved to the solver's own tolerance, warm-started.
    """
    result = solver.solve(q, previous, before)
    assembly = solver.assembly
    ev = result.equilibrium.evaluation
    loads = [(i.human_frame, result.interfaces[i.name],
              ev.placement(i.point.frame).translation.copy()) for i in assembly.interfaces]
    for hardware in assembly.fitting.hardware:
        weight = hardware.mass * assembly.model.gravity.linear
        centre = ev.placement(hardware.human_frame).act(np.array(hardware.com))
        loads.append((hardware.human_frame, np.r_[weight, 0.0, 0.0, 0.0], centre))
    return result, loads


def _cop(force, moment, floor):
    """Centre of pressure on the floor of a wrench (force, moment about the origin)."""
    return np.array([(floor * force[0] - moment[1]) / force[2],
                     (moment[0] + floor * force[1]) / force[2], floor])


def _split_per_foot(force, moment, left, right, floor):
    """Left and right pure forces at floor points that make the wrench (module doc).

    The left foot carries ``EXTRA_LEFT`` more of the force than the lever rule would give it;
    both centres of pressure shift by the same vector from their soles to balance that.
    """
    cop = _cop(force, moment, floor)
    across = (left - right)[:2]
    share = float(np.clip((cop[:2] - right[:2]) @ across / (across @ across), 0, 1)) + EXTRA_LEFT
    yaw = moment[2] - (cop[0] * force[1] - cop[1] * force[0])
    couple = yaw / (across @ across) * np.array([-across[1], across[0], 0.0])
    f_left, f_right = share * force + couple, (1 - share) * force - couple
    mean_sole = share * left + (1 - share) * right
    shift = cop - mean_sole
    p_left, p_right = left + shift, right + shift
    p_left[2] = p_right[2] = floor
    return (f_left, p_left), (f_right, p_right)


def _split_lever(force, moment, left, right, floor):
    """The plate's force at its COP shared by the lever rule; and the free moment left over."""
    cop = _cop(force, moment, floor)
    across = (left - right)[:2]
    share = float(np.clip((cop[:2] - right[:2]) @ across / (across @ across), 0.0, 1.0))
    on_line = right[:2] + share * across
    p_left, p_right = cop.copy(), cop.copy()
    p_left[:2] += left[:2] - on_line
    p_right[:2] += right[:2] - on_line
    free = moment[2] - (cop[0] * force[1] - cop[1] * force[0])
    return share, cop, p_left, p_right, free


def make_synthetic_trial(subject, q_deep: np.ndarray, directory, feet: str = "per_foot",
                         noise: float = 0.001, seed: int = 0, exoskeleton=None) -> SyntheticTrial:
    """Generate the trial, write its files into `directory` and return them with the answer.

    Args:
        subject: The subject (its model moves, its markers are measured).
        q_deep: A deep-stoop configuration of the subject (moved onto the static feet here).
        directory: Where the files go.
        feet: ``"per_foot"`` (one plate per foot) or ``"both"`` (one plate under both feet).
        noise: Standard deviation of the marker noise [m].
        seed: Seed of the noise.
        exoskeleton: An :class:`~pinprbm.exo.equilibrium.ExoskeletonSolver` on the subject's
            model, worn through the trial (its equilibrium at the true posture, its interface
            wrenches and hardware in the truth and so in the ground forces), or None.

    """
    directory = Path(directory)
    human, model = subject.human, subject.human.model
    data = model.createData()
    duration = QUIET + BEND + HOLD + RISE + END
    time = np.arange(int(round(duration * RATE)) + 1) / RATE
    q_deep = asymmetric_stoop(subject, q_deep)
    q, v, a = _motion(subject, q_deep, time)
    centre, hand_load = _box(subject, q, v, a, time)
    pin.framesForwardKinematics(model, data, subject.q_static)
    floor = min(data.oMf[human.frame_id(f"{s}_sole")].translation[2] for s in ("left", "right"))

    n, names = time.size, human.dof_names
    plates = {"left": np.zeros((n, 6)), "right": np.zeros((n, 6)), "both": np.zeros((n, 6))}
    moments = np.empty((n, len(names)))
    without_v = np.empty((n, len(names)))
    l5s1 = np.empty(n)
    bottom_up_without_v = np.empty(n)
    residual_without_v = np.empty(n)
    free = np.zeros(n)
    lumbar = 6 + names.index("middle_lumbar_Z")
    interfaces = {}
    solved = []
    for k in range(n):
        pin.framesForwardKinematics(model, data, q[k])
        loads = [(HAND_FRAMES[0], np.r_[BOX_LEFT_SHARE * hand_load[k], 0, 0, 0], None),
                 (HAND_FRAMES[1], np.r_[(1 - BOX_LEFT_SHARE) * hand_load[k], 0, 0, 0], None)]
        if exoskeleton is not None:
            previous = solved[-1] if solved else None
            result, exo = _exoskeleton_loads(exoskeleton, q[k], previous, solved[-4:-1])
            solved.append(result)
            loads += exo
            for name, wrench in result.interfaces.items():
                interfaces.setdefault(name, np.empty((n, 6)))[k] = wrench
        force, moment = _ground_wrench(human, data, q[k], v[k], a[k], loads)
        pin.framesForwardKinematics(model, data, q[k])
        left = data.oMf[human.frame_id("left_sole")].translation.copy()
        right = data.oMf[human.frame_id("right_sole")].translation.copy()
        if feet == "per_foot":
            (f_l, p_l), (f_r, p_r) = _split_per_foot(force, moment, left, right, floor)
            ground = [("left_foot", np.r_[f_l, 0, 0, 0], p_l),
                      ("right_foot", np.r_[f_r, 0, 0, 0], p_r)]
            plates["left"][k] = np.r_[f_l, p_l]
            plates["right"][k] = np.r_[f_r, p_r]
        else:
            share, cop, p_l, p_r, free[k] = _split_lever(force, moment, left, right, floor)
            ground = [("left_foot", np.r_[share * force, 0, 0, share * free[k]], p_l),
                      ("right_foot", np.r_[(1 - share) * force, 0, 0, (1 - share) * free[k]],
                       p_r)]
            plates["both"][k] = np.r_[force, cop]
        tau = _rnea(human, data, q[k], v[k], a[k], loads + ground)
        assert np.abs(tau[:6]).max() < 1e-6, tau[:6]  # the answer balances: no residual
        moments[k] = tau[6:]
        l5s1[k] = -tau[lumbar]
        # What a pipeline without the velocity terms would make of the same loads.
        wrenches = [ExternalWrench(f, w, p) for f, w, p in loads + ground]
        still = rnea_frame(human, data, q[k], np.zeros(model.nv), a[k], wrenches)
        without_v[k] = still.tau[6:]
        bottom_up_without_v[k] = still.lumbar_bottom_up[5]
        residual_without_v[k] = np.linalg.norm(still.residual[:3])

    rng = np.random.default_rng(seed)
    marker_positions = np.array([_markers(subject, data, qk) for qk in q])
    markers = marker_positions + rng.normal(0.0, noise, marker_positions.shape)
    box_plate = np.zeros((n, 6))
    lifted = time >= QUIET + BEND + HOLD
    ramp = smooth_step((time - QUIET - BEND) / HOLD)
    box_plate[:, 2] = -BOX_MASS * GRAVITY * np.where(lifted, 1.0, ramp)  # zeroed with the box on
    box_plate[:, 3:5] = centre[0, :2]  # its weight left the plate at its centre of mass
    box_plate[:, 5] = floor
    order = [plates["right"], box_plate, plates["left"]] if feet == "per_foot" else \
        [plates["both"], box_plate]
    stem = f"synthetic_{feet}" + ("_exo" if exoskeleton is not None else "")
    paths = {name: directory / f"{stem}_{name}" for name in
             ("lift.c3d", "lift_forces.csv", "lift_box.csv", "static.c3d", "static_forces.csv")}
    write_c3d(paths["lift.c3d"], subject.marker_names, markers)
    write_csv(paths["lift_forces.csv"], time, order)
    write_csv(paths["lift_box.csv"], time, [centre[:, 0], centre[:, 2], np.zeros(n)])
    _write_static(subject, data, floor, feet, paths, rng, noise)
    return SyntheticTrial(paths["lift.c3d"], paths["lift_forces.csv"], paths["lift_box.csv"],
                          paths["static.c3d"], paths["static_forces.csv"], time, q, v, a,
                          moments, l5s1, names, moments - without_v, l5s1 - bottom_up_without_v,
                          residual_without_v, BOX_MASS, feet, free, interfaces)


def _markers(subject, data, q):
    pin.framesForwardKinematics(subject.human.model, data, q)
    return np.array([data.oMf[f].translation for f in subject.marker_frames])


def _write_static(subject, data, floor, feet, paths, rng, noise) -> None:
    """The static pose for 1 s: its markers and its weight on the plates."""
    human, model = subject.human, subject.human.model
    n = int(RATE) + 1
    time = np.arange(n) / RATE
    markers = _markers(subject, data, subject.q_static)
    write_c3d(paths["static.c3d"], subject.marker_names,
              markers + rng.normal(0.0, noise, (n,) + markers.shape))
    com = pin.centerOfMass(model, data, subject.q_static)
    weight = np.array([0.0, 0.0, pin.computeTotalMass(model) * GRAVITY])
    pin.framesForwardKinematics(model, data, subject.q_static)
    left = data.oMf[human.frame_id("left_sole")].translation
    right = data.oMf[human.frame_id("right_sole")].translation
    share = float((com[:2] - right[:2]) @ (left - right)[:2] / np.sum((left - right)[:2] ** 2))
    columns = []
    if feet == "per_foot":
        for part, sole in ((share, left), (1 - share, right)):
            point = sole.copy()
            point[:2] += com[:2] - (right[:2] + share * (left - right)[:2])
            point[2] = floor
            columns.append(np.tile(np.r_[part * weight, point], (n, 1)))
    else:
        columns.append(np.tile(np.r_[weight, com[0], com[1], floor], (n, 1)))
    write_csv(paths["static_forces.csv"], time, columns)
