"""The exoskeleton stage of a lifting trial: its equilibrium frame by frame, loads on the human.

:class:`TrialExoskeleton` is the device hook of :func:`pinprbm.lift.pipeline.run_lift`: for each
frame it solves the exoskeleton on the subject's posture, started from the last frames'
equilibria extrapolated to this one (the first frame of a trial by the continuation from the
unloaded exoskeleton), to the tolerances :data:`TRIAL_TOLERANCES`, and returns a
:class:`~pinprbm.lift.device.DeviceFrame`: the interface wrenches on the human (pelvis, feet,
gloves) with their points, the string tensions, the beams' tip deflections and bows, the
solver's status, and the largest PRBM joint angle (past
:data:`~pinprbm.beams.shape_checks.COARSE_JOINT_DEG` the pieces follow the bend coarsely: the
lift's quality checks say so).

Fitted to the wearer (``device_fit``, :mod:`pinprbm.exo.standing_fit`): with ``"trial"`` the
device is put on the subject standing on the trial's first frame, its foot mounts where its
strips hang there, before that frame is solved; ``"auto"`` (the default) does so for the
bundled device and takes a device or fitting of one's own as it is given (``"none"``).

The foot attachments' hardware sits on the human's feet; its weight is passed to the dynamics
as a load on the foot. Each frame also gives the device's mass and centre of mass (hardware
included), whose weight the plates under its wearer carry (:mod:`pinprbm.lift.pipeline`).
A frame whose equilibrium cannot be found is retried from the unloaded
exoskeleton; if that fails too, its wrenches and tensions are NaN and it is not converged, so
the frame's loads show as missing rather than wrong.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..body.human import HumanModel
from ..errors import NotConvergedError
from ..exo.assembly import Assembly, ExoskeletonOptions
from ..exo.equilibrium import EXTRAPOLATION, ExoEquilibrium, ExoskeletonSolver
from ..exo.fitting import Fitting
from ..exo.standing import carried_mass
from ..exo.standing_fit import StandingFit, fit_to_standing, resolved_fit
from ..statics.equilibrium import SolverOptions
from .device import CARRIED, DeviceFrame
from .inverse_dynamics import ExternalWrench

#: A trial's frames stop at a residual of 1e-4 N m and 0.1 um of the feet: 1e-6 of the
#: springs' torques, reached by one Newton step from the extrapolated start in most frames.
#: The wrenches on the human then differ from those at the solver's default 1e-8 N m by
#: under 1e-3 N (tests/lift/test_exoskeleton_stage.py), below the 6 digits the tables keep.
TRIAL_TOLERANCES = SolverOptions(tolerance=1e-4, constraint_tolerance=1e-7)


class TrialExoskeleton:
    """The exoskeleton on a subject, solved frame after frame.

    Args:
        human: The subject's human model (scaled).
        options: Exoskeleton design parameters.
        solver_options: Equilibrium solver settings (default :data:`TRIAL_TOLERANCES`).
        exoskeleton: A device of one's own, its URDF (default: the bundled device).
        fitting: Its fitting (see :class:`~pinprbm.exo.assembly.Assembly`).
        device_fit: How it is fitted to the wearer, one of
            :data:`~pinprbm.exo.standing_fit.DEVICE_FITS` (see the module doc).

    Attributes:
        assembly: The human with the exoskeleton (with ``device_fit`` ``"trial"``, fitted to
            the trial's first frame before that frame is solved).
        standing_fit: The fit to the wearer of the trial being run
            (:class:`~pinprbm.exo.standing_fit.StandingFit`), or None: the fitting as given.
        results: Equilibrium of each frame of the trial being run so far (None where it
            failed): the warm starts of the next frames; a trial's frame 0 starts them anew.
    """

    def __init__(
        self,
        human: HumanModel,
        options: ExoskeletonOptions | None = None,
        solver_options: SolverOptions | None = None,
        exoskeleton: str | Path | None = None,
        fitting: str | Path | Fitting | None = None,
        device_fit: str = "auto",
    ):
        self.device_fit = resolved_fit(device_fit, exoskeleton, fitting)
        self._device = (human, options, exoskeleton, fitting)
        self._solver_options = solver_options or TRIAL_TOLERANCES
        self.assembly = Assembly(human, options, exoskeleton, fitting)
        self.solver = ExoskeletonSolver(self.assembly, self._solver_options)
        self.standing_fit: StandingFit | None = None
        self.results: list[ExoEquilibrium | None] = []
        self._hardware = [(_part_name(h.human_frame, i, self.assembly.fitting.hardware),
                           h.human_frame, h.mass, np.array(h.com))
                          for i, h in enumerate(self.assembly.fitting.hardware)]
        roles = {held.name: "held" for held in self.assembly.fitting.held_tips}
        roles |= {glove: "glove" for glove in self.assembly.string_interfaces.values()}
        self._roles = {self.assembly.fitting.interface: "root", **roles}
        self._segments = {i.name: i.human_frame for i in self.assembly.interfaces}
        self._segments |= {name: frame for name, frame, _, _ in self._hardware}

    def solve_frame(self, q_human: np.ndarray, frame_index: int) -> DeviceFrame:
        """Solve the exoskeleton on `q_human`; return what it does to the human."""
        if frame_index == 0:  # a trial's first frame: no earlier frames to start from
            self.results = []
            if self.device_fit == "trial":
                self.fit_to(q_human)
        history = []  # the last solved frames in a row, oldest first
        for earlier in reversed(self.results[-len(EXTRAPOLATION):]):
            if earlier is None:
                break
            history.insert(0, earlier)
        # Extrapolated from the last frames, else from the last one, else from scratch.
        starts = [(history[-1], history[:-1])] if history else []
        if len(history) > 1:
            starts.append((history[-1], ()))
        result = None
        for start, before in [*starts, (None, ())]:
            try:
                result = self.solver.solve(q_human, start, before)
                break
            except NotConvergedError:
                continue
        self.results.append(result)
        return self._frame_result(q_human, result)

    def fit_to(self, q_standing: np.ndarray) -> StandingFit:
        """Put the device on the wearer standing at `q_standing`: its mounts where it hangs.

        Raises:
            InvalidInputError: The device has no held tips, or does not hang at rest there
                (:func:`~pinprbm.exo.standing_fit.fit_to_standing`).
        """
        human, options, exoskeleton, fitting = self._device
        fit = fit_to_standing(human, q_standing, options, exoskeleton, fitting)
        self.assembly = Assembly(human, options, exoskeleton, fit.fitting)
        self.solver = ExoskeletonSolver(self.assembly, self._solver_options)
        self.standing_fit = fit
        return fit

    def _frame_result(self, q_human, result: ExoEquilibrium | None) -> DeviceFrame:
        assembly = self.assembly
        if result is None:
            ev = self.solver.problem.evaluation(assembly.configuration(q_human))
        else:
            ev = result.equilibrium.evaluation
        points = {i.name: ev.placement(i.point.frame).translation.copy()
                  for i in assembly.interfaces}
        weights = self.hardware_weights(ev)
        described = self.description(ev)
        if result is None:
            unsolved = np.full(6, np.nan)
            return DeviceFrame(tuple(weights), {name: unsolved for name in points}, points,
                               {name: np.nan for name in assembly.string_interfaces},
                               converged=False, stable=False, **described)
        interfaces = [ExternalWrench(i.human_frame, result.interfaces[i.name], points[i.name])
                      for i in assembly.interfaces]
        smallest = result.min_eigenvalue
        return DeviceFrame(
            external_wrenches=tuple(interfaces + weights),
            wrenches={name: result.interfaces[name] for name in points},
            points=points,
            string_tensions={name: float(result.string_tensions[name])
                             for name in assembly.string_interfaces},
            converged=True,
            stable=result.stable,
            min_eigenvalue=np.nan if smallest is None else smallest,
            residual=result.residual,
            iterations=float(result.equilibrium.iterations),
            largest_joint_angle_deg=assembly.largest_spring_angle_deg(result.q),
            equilibrium=result,
            **described,
        )

    def description(self, ev) -> dict:
        """The interfaces' roles and segments, the parts' masses and centres at `ev`."""
        mass, centre = carried_mass(self.assembly, ev)
        masses, centres = {CARRIED: mass}, {CARRIED: centre}
        for name, frame, part_mass, part_centre in self._hardware:
            masses[name] = part_mass
            centres[name] = ev.placement(frame).act(part_centre)
        return {"roles": self._roles, "segments": self._segments, "masses": masses,
                "mass_centres": centres}

    def hardware_weights(self, ev) -> list[ExternalWrench]:
        """The weight of the hardware worn on the human's segments, at its centre of mass."""
        gravity = self.assembly.model.gravity.linear
        weights = []
        for _, frame, mass, centre in self._hardware:
            weight = np.concatenate([mass * gravity, np.zeros(3)])
            weights.append(ExternalWrench(frame, weight, ev.placement(frame).act(centre)))
        return weights


def _part_name(frame: str, index: int, hardware) -> str:
    """``hardware_<frame>``, numbered when more than one piece is worn on the frame."""
    if sum(h.human_frame == frame for h in hardware) == 1:
        return f"hardware_{frame}"
    return f"hardware_{frame}_{index}"
