"""A lifting trial judged for a design: the device solved frame by frame, loads and derivatives.

The human's posture, motion and external loads of a trial do not depend on the device: they
are computed once (:func:`~pinprbm.lift.pipeline.compute_kinematics`, and the run without the
device). The device's wrenches on the human enter its inverse dynamics linearly: a world
wrench W (force f, moment about the point p) on a segment whose joint has the world Jacobian
J adds -J^T (f, m + p x f) to the generalised forces (``pin.rnea`` subtracts the external
forces), and -R^T f to the L5/S1 force (R the lumbar joint's orientation) when the segment is
above L5/S1. So each frame's joint moments are those without the device plus a constant (the
hardware's weight) plus G W(p), G fixed at the posture: exactly what
:func:`~pinprbm.lift.pipeline.run_lift` computes with the device, and d(moment)/dp = G dW/dp.

:meth:`TrialDesign.evaluate` solves the device for a design p (each frame started from the
previous design's equilibrium moved by dx/dp (p - p_previous), a first-order predictor) and
returns :class:`TrialOutputs`: per frame, the L5/S1 extension moment and compression (the
equivalent extensor's, :mod:`pinprbm.lift.extensors`), every joint moment, each interface's
force, the springs' bending stress (sigma = M c / I of the strip's section), and their
derivatives w.r.t. p (:mod:`.sensitivities`).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..body.anthropometry import GRAVITY
from ..body.human import LUMBAR_JOINT
from ..body.postures import posture
from ..errors import InvalidInputError, NotConvergedError
from ..exo.assembly import ExoskeletonOptions
from ..exo.design import PARAMS
from ..exo.standing import carried_mass, interface_loads, l5s1_moment, lumbar_centre
from ..exo.standing_fit import fit_to_standing, resolved_fit
from ..lift.device import CARRIED
from ..lift.exoskeleton import TrialExoskeleton
from ..lift.extensors import extensor_force
from ..lift.external_loads import frame_wrenches
from ..lift.inverse_dynamics import LUMBAR_FLEXION
from ..lift.pipeline import compute_kinematics, foot_shares, run_lift
from ..lift.quality import FIT_TILT_LIMIT
from ..spine import lumbar_flexion_angles, spine_loads
from ..spine.sensitivity import compression_gradient
from ..statics.constraints import StringConstraint
from ..statics.equilibrium import SolverOptions
from ..statics.kinematics import Point
from .sensitivities import Rebuilt, frame_sensitivity
from .space import STENCIL, DesignSpace, refuse_designed_mounts, space_of

#: The standing postures the device is also solved in, for the standing limits.
STANDING_POSTURES = {
    "neutral": "the scaled model's neutral standing posture (as pinprbm exo --posture standing)",
    "trial": "the trial's first and last frames, the subject standing (as pinprbm lift's "
             "standing check)",
}
#: The strip's section (24 x 4 mm, :data:`~pinprbm.exo.design.PARAMS`): its second moment of
#: area b h^3 / 12 [m^4] and the distance of its outer fibre from the neutral axis [m].
#: How many designs' devices (each with its differences' ones) are kept built.
BUILDS_KEPT = 2
SECTION_INERTIA = PARAMS["beam_width"] * PARAMS["beam_thickness"] ** 3 / 12.0
OUTER_FIBRE = PARAMS["beam_thickness"] / 2.0


@dataclass
class TrialOutputs:
    """A trial's per-frame results for one design, and their derivatives (P parameters).

    Each ``d_*`` array has the shape of its value with a last axis of P.

    Attributes:
        time: (frames,) [s].
        extension: (frames,) L5/S1 extension moment [N m].
        compression: (frames,) L5/S1 compression with the equivalent extensor [N].
        moments: (frames, joints) the joint moments [N m] (:attr:`TrialDesign.joint_names`).
        wrenches: (frames, interfaces, 6) each interface's wrench on the human [N, N m],
            world axes, its moment about the interface's point (:mod:`pinprbm.lift.device`).
        forces: (frames, interfaces) each interface's force on the human [N].
        stress: (frames, pieces) the springs' bending stress at each PRBM joint [Pa] (signed).
        standing: (postures, interfaces) the interface forces standing upright [N], in each
            of :attr:`TrialDesign.standing_labels` (None: not asked).
        standing_moment: (postures, 3) the moment about L5/S1 standing upright, beyond the
            device's weight [N m, world] (:func:`~pinprbm.exo.standing.l5s1_moment`).
        l5s1: (frames, 6) the net L5/S1 force [N] and moment [N m] on the upper body, lumbar
            frame (``LiftResult.l5s1_force``, ``l5s1_moment``).
        muscle_compression: (frames,) the muscle model's L5/S1 compression [N]
            (:func:`~pinprbm.spine.spine_loads`; None: not asked).
    """

    time: np.ndarray
    extension: np.ndarray
    compression: np.ndarray
    moments: np.ndarray
    wrenches: np.ndarray
    forces: np.ndarray
    stress: np.ndarray
    d_extension: np.ndarray
    d_compression: np.ndarray
    d_moments: np.ndarray
    d_wrenches: np.ndarray
    d_forces: np.ndarray
    d_stress: np.ndarray
    standing: np.ndarray | None = None
    d_standing: np.ndarray | None = None
    standing_moment: np.ndarray | None = None
    d_standing_moment: np.ndarray | None = None
    l5s1: np.ndarray | None = None
    d_l5s1: np.ndarray | None = None
    muscle_compression: np.ndarray | None = None
    d_muscle_compression: np.ndarray | None = None


@dataclass
class _Frame:
    """One frame's fixed maps from the device's wrenches to the human's loads."""

    q_human: np.ndarray
    moments: np.ndarray  # (joints,) without the device's interfaces, hardware included
    l5s1: np.ndarray  # (6,): the net L5/S1 force and moment (lumbar frame), the same
    to_moments: list[np.ndarray]  # per interface (joints, 6), the wrench about its point
    to_l5s1: list[np.ndarray]  # per interface (6, 6)
    turning: list[np.ndarray]  # per interface (joints, 3): a world moment's joint moments
    rotations: list[np.ndarray]  # per interface: its human frame's world orientation
    # per foot carrying the device's weight (pipeline.worn_weight): its share of the ground's
    # vertical force, the joint moments of a force on it through the world origin (joints, 3)
    # and of a world moment on it (joints, 3)
    feet: list[tuple[float, np.ndarray, np.ndarray]] = field(default_factory=list)


@dataclass
class _Build:
    """The device built for one geometry, and the design's action on it."""

    device: TrialExoskeleton
    space: DesignSpace

    def __post_init__(self):
        self.solver, self.assembly = self.device.solver, self.device.assembly
        constraints = self.solver.problem.constraints
        self.strings = [c for c in constraints if isinstance(c, StringConstraint)]
        self.held = [c for c in constraints if c.name in self.space.mounts]

    def set_design(self, p: np.ndarray) -> None:
        """Give the device's springs and strings the design `p`."""
        stiffness, rest = self.space.springs_at(p)
        self.solver.problem.springs.set_rates(stiffness, rest)
        for string, length in zip(self.strings, self.space.lengths_at(p), strict=True):
            string.rest_length = float(length)
        for tip in self.held:
            tip.b = Point(tip.b.frame, self.space.mount_offset(tip.name, p))


class TrialDesign:
    """One trial, its device, and the design parameters acting on it.

    Args:
        inputs: The trial's inputs (:class:`~pinprbm.lift.inputs.TrialInputs`).
        names: The design parameters (:data:`~pinprbm.design.space.KINDS`).
        frames: Indices of the trial's frames to judge (None: all): a part of the trial,
            its kinematics those of the whole.
        options: The device's options.
        exoskeleton, fitting: A device of one's own (default: the bundled one).
        device_fit: How the device is fitted to the subject
            (:data:`~pinprbm.exo.standing_fit.DEVICE_FITS`): with ``"trial"`` (``"auto"``'s
            choice for the bundled device) its foot mounts are put where the device's strips
            hang on the trial's first frame, once, the device as given (its own values, before
            a problem's initial ones): every design is then judged with those mounts
            (:attr:`standing_fit`), as a lift of the written device runs it. A trial that
            starts far from upright, or the foot mounts among `names`, are refused.
        solver_options: The frames' solver settings (default: the trial's,
            :data:`~pinprbm.lift.exoskeleton.TRIAL_TOLERANCES`).
        standing: Also solve the device on the subject standing upright, in the postures of
            :data:`STANDING_POSTURES` (None: not).
        muscles: Also give the muscle model's L5/S1 compression, with its derivative
            (:mod:`pinprbm.spine.sensitivity`).
    """

    def __init__(self, inputs, names, frames=None, options: ExoskeletonOptions | None = None,
                 exoskeleton: str | Path | None = None, fitting: str | Path | None = None,
                 solver_options: SolverOptions | None = None, standing: str | None = None,
                 muscles: bool = False, device_fit: str = "auto"):
        self.inputs = inputs
        kinematics = compute_kinematics(inputs.trial, inputs.subject, inputs.options)
        baseline = run_lift(inputs, kinematics=kinematics)
        # The run's residual reduction (if its options ask for one): the fitted subject and
        # the corrected kinematics are the ones every design is judged on, as a lift runs it.
        self.reduction = baseline.reduction
        reduced = self.reduction is not None
        self.subject = self.reduction.subject if reduced else inputs.subject
        self.kinematics = self.reduction.kinematics if reduced else kinematics
        self.carries_weight = not inputs.options.plates_with_device
        human = self.subject.human
        self.frames = np.arange(inputs.trial.n_frames) if frames is None else np.asarray(frames)
        self.time = baseline.time[self.frames]
        #: (frames, joints) the joint moments of the judged frames without the device [N m].
        self.without_device = baseline.joint_moments[self.frames]
        self._baseline = baseline
        self._names, self._exoskeleton, self._fitting = tuple(names), exoskeleton, fitting
        self._options = options or ExoskeletonOptions()
        #: The device's fit to the subject (:class:`~pinprbm.exo.standing_fit.StandingFit`),
        #: or None: its fitting as given.
        self.standing_fit = None
        if resolved_fit(device_fit, exoskeleton, fitting) == "trial":
            refuse_designed_mounts(names)
            self.standing_fit = fit_to_standing(human, self.kinematics.q[0], self._options,
                                                exoskeleton, fitting)
            if self.standing_fit.tilt_deg > FIT_TILT_LIMIT:
                raise InvalidInputError(
                    f"{inputs.trial.source} starts {self.standing_fit.tilt_deg:.0f} deg from "
                    f"upright (limit {FIT_TILT_LIMIT:g} deg): the device would be fitted to the "
                    "subject in that posture, not standing; give a trial that starts standing, "
                    "or the fitting's points as they are, device_fit = \"none\"")
            self._fitting = self.standing_fit.fitting
        self._builds: OrderedDict[tuple, _Build] = OrderedDict()  # by geometry, newest last
        self._current: _Build | None = None
        build = self._build(None, solver_options)
        self.joint_names = list(baseline.joint_names)
        self.flexion = self.joint_names.index(LUMBAR_FLEXION)
        self.arm = baseline.extensor_moment_arm
        self.interfaces = [i.name for i in build.assembly.interfaces]
        self._use(build)
        self._standing = self._standing_postures(standing)
        self.standing_labels = [label for label, _ in self._standing]
        self.muscles = muscles
        self._flexion = lumbar_flexion_angles(human, self.kinematics.q[self.frames])
        self._previous = None  # (p, results, sensitivities) of the last design solved
        #: The device's own design [the parameters' units] (the space's initial values follow
        #: the device built for the design set, whose geometry it carries).
        self.initial = self.space.initial.copy()
        self.p = self.initial.copy()  # the design set

    # -- set-up -----------------------------------------------------------------------------

    def _piece_rows(self) -> np.ndarray:
        """Rows of the PRBM joints among the problem's springs."""
        joints = [s.joint for s in self.solver.problem.springs.springs]
        return np.array([joints.index(j) for beam in self.assembly.beams.values()
                         for j in beam.joints], dtype=int)

    def _frame(self, baseline, k: int) -> _Frame:
        human = self.subject.human
        model, data = human.model, human.model.createData()
        q = self.kinematics.q[k]
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        ev = self.solver.problem.evaluation(self.assembly.configuration(q))
        lumbar = human.joint_id(LUMBAR_JOINT)
        rotation, centre = data.oMi[lumbar].rotation, data.oMi[lumbar].translation

        def maps(frame: str, point: np.ndarray):
            joint = model.frames[human.frame_id(frame)].parentJoint
            jacobian = pin.getJointJacobian(model, data, joint, pin.WORLD)
            shift = np.eye(6)
            shift[3:, :3] = pin.skew(point)  # (f, m about point) -> (f, m about origin)
            to_moments = -(jacobian.T @ shift)[6:]
            to_l5s1 = np.zeros((6, 6))  # (f, m about point) -> the L5/S1 wrench's change
            if lumbar in model.supports[joint]:  # a load on the upper body, less at L5/S1
                to_l5s1[:3, :3] = to_l5s1[3:, 3:] = -rotation.T
                to_l5s1[3:, :3] = -rotation.T @ pin.skew(point - centre)
            return to_moments, to_l5s1, -jacobian.T[6:, 3:]

        moments = baseline.joint_moments[k].copy()
        l5s1 = np.concatenate([baseline.l5s1_force[k], baseline.l5s1_moment[k]])
        for hardware in self.device.hardware_weights(ev):
            to_moments, to_l5s1, _ = maps(hardware.frame, hardware.point)
            moments += to_moments @ hardware.wrench
            l5s1 += to_l5s1 @ hardware.wrench
        frame = _Frame(q, moments, l5s1, [], [], [], [])
        if self.carries_weight:
            for foot, share in foot_shares(frame_wrenches(human, data, baseline.loads, k)):
                to_moments, _, turning = maps(foot, np.zeros(3))
                frame.feet.append((share, to_moments[:, :3], turning))
        for interface in self.assembly.interfaces:
            placement = ev.placement(interface.point.frame)
            for field_name, value in zip(("to_moments", "to_l5s1", "turning"),
                                         maps(interface.human_frame, placement.translation),
                                         strict=True):
                getattr(frame, field_name).append(value)
            frame.rotations.append(placement.rotation)
        return frame

    # -- a design ---------------------------------------------------------------------------

    def set_design(self, p: np.ndarray) -> None:
        """Give the device the design `p`: rebuilt for its geometry, its springs and strings set."""
        p = np.asarray(p, dtype=float)
        geometry = self.space.geometry_at(p)
        if geometry != self._geometry:
            self._use(self._build(geometry))
        self._current.set_design(p)

    def _build(self, geometry: tuple | None, solver_options=None) -> _Build:
        """The device at `geometry`, kept for a while (a design and its differences').

        Args:
            geometry: The geometric parameters' values (None: the options', the device solved
                with `solver_options`; else with the solver's).
            solver_options: The first device's solver settings.
        """
        if geometry in self._builds:
            self._builds.move_to_end(geometry)
            return self._builds[geometry]
        options = self._options
        if geometry is not None:
            options = options.with_changes(**dict(zip(
                (self._names[i] for i in self.space.geometric), geometry, strict=True)))
        device = TrialExoskeleton(self.subject.human, options,
                                  solver_options if geometry is None else self.solver.options,
                                  self._exoskeleton, self._fitting, device_fit="none")
        space = space_of(device.assembly, self._names, device.solver.problem,
                         bundled=self._exoskeleton is None)
        build = _Build(device, space)
        key = space.geometry_at(space.initial)
        self._builds[key] = build
        while len(self._builds) > BUILDS_KEPT * (1 + len(STENCIL) * len(space.geometric)):
            self._builds.popitem(last=False)
        return build

    def _use(self, build: _Build) -> None:
        """Make `build` the device judged: its solver, and the human's maps of its loads."""
        if self._current is not None:  # the solver's settings go with the design
            build.solver.options = self.solver.options
        self._current = build
        self.device, self.solver, self.assembly = build.device, build.solver, build.assembly
        self.space, self.strings = build.space, build.strings
        self._geometry = build.space.geometry_at(build.space.initial)
        self._pieces = self._piece_rows()
        self._frames = [self._frame(self._baseline, int(k)) for k in self.frames]

    def _rebuilt(self, p: np.ndarray) -> tuple[Rebuilt, ...]:
        """The geometric parameters' devices about p (:data:`~.space.STENCIL`)."""
        devices = []
        for i in self.space.geometric:
            solvers = []
            for offset, _ in STENCIL:
                moved = p.copy()
                moved[i] += offset
                build = self._build(self.space.geometry_at(moved))
                build.set_design(moved)
                solvers.append(build.solver)
            devices.append(Rebuilt(i, tuple(solvers), tuple(w for _, w in STENCIL)))
        return tuple(devices)

    def evaluate(self, p: np.ndarray, warm: bool = True) -> TrialOutputs:
        """The trial's outputs and their derivatives at design `p` (see the module doc).

        Args:
            p: The design, in the parameters' units.
            warm: Start each frame from the last design's (else as a lift does).

        Raises:
            NotConvergedError: A frame whose equilibrium is not found or not stable.
        """
        p = np.asarray(p, dtype=float)
        self.set_design(p)
        self.p = p
        rebuilt = self._rebuilt(p)
        previous = self._previous if warm else None
        results, sensitivities = [], []
        for index, frame in enumerate(self._frames):
            start = None if previous is None else _predicted(previous, p, index)
            result = self._solve(frame.q_human, index, start, results)
            results.append(result)
            sensitivities.append(frame_sensitivity(
                self.solver, self.space, result, f"{self.inputs.trial.source} frame "
                f"{int(self.frames[index])}", rebuilt))
        self._previous = (p.copy(), results, sensitivities)
        outputs = self._outputs(results, sensitivities)
        if self._standing:
            solved = []
            for label, q in self._standing:
                result = self.solver.solve(q)
                derivative = frame_sensitivity(self.solver, self.space, result,
                                               f"{self.inputs.trial.source} standing{label}",
                                               rebuilt)
                solved.append(_forces(result, derivative, self.interfaces)
                              + self._standing_moment(result, derivative))
            (outputs.standing, outputs.d_standing, outputs.standing_moment,
             outputs.d_standing_moment) = (np.array(part) for part in zip(*solved, strict=True))
        return outputs

    def _standing_postures(self, which: str | None) -> list[tuple[str, np.ndarray]]:
        """(label, the human's configuration) of each standing posture (module doc)."""
        if which is None:
            return []
        if which == "neutral":
            return [("", posture(self.subject.human, "standing"))]
        if which == "trial":
            last = self.inputs.trial.n_frames - 1
            return [(", frame 0", self.kinematics.q[0]), (f", frame {last}",
                                                          self.kinematics.q[last])]
        raise InvalidInputError(f"standing posture {which!r} is not one of "
                                + ", ".join(STANDING_POSTURES))

    def _standing_moment(self, result, derivative) -> tuple[np.ndarray, np.ndarray]:
        """The standing moment about L5/S1 (3,) [N m] and its derivative (3, P).

        The moment is linear in the interface wrenches (their points are on the human, fixed
        standing) and in the carried mass's first moment m (c - o): its derivative is the same
        sum of the wrenches' derivatives, less the moment of d(m (c - o))/dp times g.
        """
        ev = result.equilibrium.evaluation
        model, centre = ev.model, lumbar_centre(ev)
        mass, com = carried_mass(self.assembly, ev)
        value = l5s1_moment(model, centre, interface_loads(self.assembly, ev, result.interfaces),
                            mass, com)
        # d(m (c - o)): the parts moved by dx/dp, and for a geometric parameter by the device
        # rebuilt (its centre and, for the free length, its mass)
        d_first = (mass * (_mass_centre_motion(self.assembly, ev, mass) @ derivative.dx
                           + derivative.centre) + np.outer(com - centre, derivative.mass))
        columns = [l5s1_moment(model, centre, interface_loads(
            self.assembly, ev, {name: d[:, k] for name, d in derivative.wrenches.items()}),
            1.0, centre + d_first[:, k]) for k in range(d_first.shape[1])]
        return value, np.array(columns).T

    def _solve(self, q_human, index: int, start, results):
        """One frame's equilibrium: from the predicted start, else as a lift starts it."""
        starts = [] if start is None else [(start, [])]
        if results:
            starts.append((results[-1], results[-4:-1]))
        starts.append((None, []))
        for previous, before in starts:
            try:
                return self.solver.solve(q_human, previous, before)
            except NotConvergedError:
                continue
        raise NotConvergedError(
            f"{self.inputs.trial.source} frame {int(self.frames[index])}: the device's "
            "equilibrium was not found for this design; narrow the parameters' bounds")

    def _outputs(self, results, sensitivities) -> TrialOutputs:
        p_count = self.space.initial.size
        n = len(results)
        moments = np.empty((n, len(self.joint_names)))
        d_moments = np.empty((n, len(self.joint_names), p_count))
        l5s1, d_l5s1 = np.empty((n, 6)), np.empty((n, 6, p_count))
        wrenches = np.empty((n, len(self.interfaces), 6))
        d_wrenches = np.empty((n, len(self.interfaces), 6, p_count))
        forces = np.empty((n, len(self.interfaces)))
        d_forces = np.empty((n, len(self.interfaces), p_count))
        torques = self.solver.problem.springs
        stress = np.empty((n, self._pieces.size))
        d_stress = np.empty((n, self._pieces.size, p_count))
        for k, (frame, result, sensitivity) in enumerate(zip(self._frames, results,
                                                             sensitivities, strict=True)):
            moments[k], l5s1[k] = frame.moments, frame.l5s1
            d_moments[k], d_l5s1[k] = 0.0, 0.0
            for i, name in enumerate(self.interfaces):
                wrench, d_wrench = result.interfaces[name], sensitivity.wrenches[name]
                wrenches[k, i], d_wrenches[k, i] = wrench, d_wrench
                moments[k] += frame.to_moments[i] @ wrench
                d_moments[k] += frame.to_moments[i] @ d_wrench
                if name in self.space.mounts:  # a force at a point moved on the foot
                    moved = frame.rotations[i] @ self.space.mount_offset(name, self.p)
                    motion = frame.rotations[i] @ self.space.mounts[name]
                    moments[k] += frame.turning[i] @ np.cross(moved, wrench[:3])
                    d_moments[k] += frame.turning[i] @ (
                        np.cross(moved, d_wrench[:3], axisb=0, axisc=0)
                        + np.cross(motion, wrench[:3], axisa=0, axisc=0))
                l5s1[k] += frame.to_l5s1[i] @ wrench
                d_l5s1[k] += frame.to_l5s1[i] @ d_wrench
            if frame.feet:
                weight, d_weight = self._worn_weight(frame, result, sensitivity)
                moments[k] += weight
                d_moments[k] += d_weight
            forces[k], d_forces[k] = _forces(result, sensitivity, self.interfaces)
            scale = OUTER_FIBRE / SECTION_INERTIA
            stress[k] = scale * torques.torques(result.q)[self._pieces]
            d_stress[k] = scale * sensitivity.torques[self._pieces]
        extension = -moments[:, self.flexion]
        d_extension = -d_moments[:, self.flexion]
        active = (extension > 0.0)[:, None] / self.arm  # the extensor pulls, never pushes
        outputs = TrialOutputs(
            time=self.time, extension=extension,
            compression=l5s1[:, 1] + extensor_force(extension, self.arm),
            moments=moments, wrenches=wrenches, forces=forces, stress=stress,
            d_extension=d_extension, d_compression=d_l5s1[:, 1] + active * d_extension,
            d_moments=d_moments, d_wrenches=d_wrenches, d_forces=d_forces, d_stress=d_stress,
            l5s1=l5s1, d_l5s1=d_l5s1)
        if self.muscles:
            outputs.muscle_compression, outputs.d_muscle_compression = self._muscles(l5s1,
                                                                                     d_l5s1)
        return outputs

    def _muscles(self, l5s1, d_l5s1) -> tuple[np.ndarray, np.ndarray]:
        """The muscle model's L5/S1 compression [N] and its derivative (frames, P)."""
        loads = spine_loads(l5s1[:, :3], l5s1[:, 3:], self._flexion,
                            options=self.inputs.options.spine)
        if not loads.solved.all():
            k = int(self.frames[np.flatnonzero(~loads.solved)[0]])
            raise NotConvergedError(f"{self.inputs.trial.source} frame {k}: the muscle "
                                    "model's QP was not solved for this design")
        gradient = compression_gradient(loads, self._flexion)
        return loads.compression, np.einsum("fj,fjp->fp", gradient, d_l5s1)


    def _worn_weight(self, frame: _Frame, result, sensitivity) -> tuple[np.ndarray, np.ndarray]:
        """The joint moments of the device's weight on the feet, and their derivative (P).

        As :func:`~pinprbm.lift.pipeline.worn_weight`: the weight m g upwards at the device's
        centre of mass c, shared between the feet: linear in m and in the first moment m c.
        These depend on the design through the hanging parts (their bodies' centres moved by
        dx/dp, and for a geometric parameter the device rebuilt: its carried mass's centre,
        and for the free length its mass); the hardware worn on the human stays where the
        posture puts it.
        """
        ev = result.equilibrium.evaluation
        description = self.device.description(ev)
        masses, centres = description["masses"], description["mass_centres"]
        total = sum(masses.values())
        first = sum(m * np.asarray(centres[name]) for name, m in masses.items())
        moved = np.zeros((3, ev.free_v.size))  # d(sum of the hanging bodies' m c)/dx
        for name in self.assembly.free_joints:  # the hanging bodies, as carried_mass sums them
            inertia = ev.model.inertias[ev.model.getJointId(name)]
            moved += inertia.mass * ev.point(Point(name, inertia.lever))[1][:3]
        d_first = (moved @ sensitivity.dx + masses[CARRIED] * sensitivity.centre
                   + np.outer(centres[CARRIED], sensitivity.mass))
        up = np.array([0.0, 0.0, GRAVITY])
        moments = np.zeros(len(self.joint_names))
        d_moments = np.zeros((len(self.joint_names), self.space.initial.size))
        for share, to_moments, turning in frame.feet:
            moments += share * (total * to_moments @ up + turning @ np.cross(first, up))
            d_moments += share * (np.outer(to_moments @ up, sensitivity.mass)
                                  + turning @ np.cross(d_first, up, axisa=0, axisc=0))
        return moments, d_moments


def _forces(result, sensitivity, interfaces) -> tuple[np.ndarray, np.ndarray]:
    """Each interface's force magnitude [N] and its derivative (interfaces, P)."""
    values, derivatives = [], []
    for name in interfaces:
        force, d_force = result.interfaces[name][:3], sensitivity.wrenches[name][:3]
        size = float(np.linalg.norm(force))
        values.append(size)
        derivatives.append(force @ d_force / size if size > 0.0 else np.zeros(d_force.shape[1]))
    return np.array(values), np.array(derivatives)


def _mass_centre_motion(assembly, ev, mass: float) -> np.ndarray:
    """d(centre of :func:`~pinprbm.exo.standing.carried_mass`)/dx, (3, free joints)."""
    motion = np.zeros((3, ev.free_v.size))
    for name in assembly.free_joints:
        inertia = ev.model.inertias[ev.model.getJointId(name)]
        motion += inertia.mass * ev.point(Point(name, inertia.lever.copy()))[1][:3]
    return motion / mass if mass > 0.0 else motion


def _predicted(previous, p: np.ndarray, index: int):
    """The last design's equilibrium of frame `index` moved to `p` to first order."""
    p_last, results, sensitivities = previous
    result, derivative = results[index], sensitivities[index]
    q = result.q.copy()
    q[result.equilibrium.evaluation.free_q] += derivative.dx @ (p - p_last)
    return replace(result, q=q)
