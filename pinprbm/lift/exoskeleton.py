"""The exoskeleton stage of a lifting trial: its equilibrium frame by frame, loads on the human.

:class:`TrialExoskeleton` is the exoskeleton hook of :func:`pinprbm.lift.pipeline.run_lift`: for
each
frame it solves the exoskeleton on the subject's posture, started from the last frames'
equilibria extrapolated to this one (the first frame by the continuation from the unloaded
exoskeleton), to the tolerances :data:`TRIAL_TOLERANCES`, and returns the interface wrenches
on the human with its own table columns:

- ``exo_<interface>_fx ... _fz`` [N] and ``_mx ... _mz`` [N m]: wrench on the human segment,
  world axes, moment about the interface point (pelvis, left_foot, right_foot, left_glove,
  right_glove);
- ``exo_<side>_string_tension_N`` [N];
- ``exo_stable`` (1 or 0), ``exo_min_eigenvalue_Nm_per_rad``, ``exo_residual_Nm``,
  ``exo_iterations``, ``exo_converged`` (1 or 0);
- ``exo_largest_joint_angle_deg``: the largest |angle| of any joint of the device's PRBM beams
  (past :data:`~pinprbm.beams.shape_checks.COARSE_JOINT_DEG` their pieces follow the bend
  coarsely: the lift's quality checks say so).

The foot attachments' hardware sits on the human's feet; its weight is passed to the dynamics
as a load on the foot. A frame whose equilibrium cannot be found is retried from the unloaded
exoskeleton; if that fails too, its wrenches and columns are NaN (and ``exo_converged`` 0), so
the frame's loads show as missing rather than wrong.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..body.human import HumanModel
from ..errors import NotConvergedError
from ..exo.assembly import Assembly, ExoskeletonOptions
from ..exo.equilibrium import EXTRAPOLATION, ExoEquilibrium, ExoskeletonSolver
from ..statics.equilibrium import SolverOptions
from .inverse_dynamics import ExternalWrench
from .pipeline import ExoFrameResult

AXES = ("fx", "fy", "fz", "mx", "my", "mz")
#: A trial's frames stop at a residual of 1e-4 N m and 0.1 um of the feet: 1e-6 of the
#: springs' torques, reached by one Newton step from the extrapolated start in most frames
#: (1.14 steps a frame on stoop1 against 2.1 at the solver's default 1e-8 N m). The
#: wrenches on the human then differ from those at 1e-8 N m by at most 3e-4 N on stoop1
#: (tests/lift/test_exoskeleton_stage.py), below the 6 digits the tables keep.
TRIAL_TOLERANCES = SolverOptions(tolerance=1e-4, constraint_tolerance=1e-7)


class TrialExoskeleton:
    """The exoskeleton on a subject, solved frame after frame.

    Args:
        human: The subject's human model (scaled).
        options: Exoskeleton design parameters.
        solver_options: Equilibrium solver settings (default :data:`TRIAL_TOLERANCES`).
        exoskeleton: A device of one's own, its URDF (default: the bundled device).
        fitting: Its fitting (see :class:`~pinprbm.exo.assembly.Assembly`).

    Attributes:
        assembly: The human with the exoskeleton.
        results: Equilibrium of each frame solved so far (None where it failed).
    """

    def __init__(
        self,
        human: HumanModel,
        options: ExoskeletonOptions | None = None,
        solver_options: SolverOptions | None = None,
        exoskeleton: str | Path | None = None,
        fitting: str | Path | None = None,
    ):
        self.assembly = Assembly(human, options, exoskeleton, fitting)
        self.solver = ExoskeletonSolver(self.assembly, solver_options or TRIAL_TOLERANCES)
        self.results: list[ExoEquilibrium | None] = []
        self._hardware = [(h.human_frame, h.mass, np.array(h.com))
                          for h in self.assembly.fitting.hardware]
        self._columns = {interface.name: [f"exo_{interface.name}_{axis}" for axis in AXES]
                         for interface in self.assembly.interfaces}

    def solve_frame(self, q_human: np.ndarray, frame_index: int) -> ExoFrameResult:
        """Solve the exoskeleton on `q_human`; return its wrenches on the human and columns."""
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

    def _frame_result(self, q_human, result: ExoEquilibrium | None) -> ExoFrameResult:
        assembly = self.assembly
        if result is None:
            ev = self.solver.problem.evaluation(assembly.configuration(q_human))
        else:
            ev = result.equilibrium.evaluation
        wrenches, columns = [], {}
        for interface in assembly.interfaces:
            wrench = np.full(6, np.nan) if result is None else result.interfaces[interface.name]
            point = ev.placement(interface.point.frame).translation.copy()
            if result is not None:
                wrenches.append(ExternalWrench(interface.human_frame, wrench, point))
            columns.update(zip(self._columns[interface.name], wrench.tolist(), strict=True))
        for frame, mass, centre in self._hardware:
            placement = ev.placement(frame)
            weight = mass * assembly.model.gravity.linear
            wrenches.append(ExternalWrench(frame, np.concatenate([weight, np.zeros(3)]),
                                           placement.act(centre)))
        for string in assembly.string_interfaces:
            tension = np.nan if result is None else result.string_tensions[string]
            columns[f"exo_{string}_tension_N"] = float(tension)
        ok = result is not None
        columns["exo_converged"] = float(ok)
        columns["exo_stable"] = float(ok and result.stable)
        smallest = result.min_eigenvalue if ok else None
        columns["exo_min_eigenvalue_Nm_per_rad"] = np.nan if smallest is None else smallest
        columns["exo_residual_Nm"] = result.residual if ok else np.nan
        columns["exo_iterations"] = float(result.equilibrium.iterations) if ok else np.nan
        columns["exo_largest_joint_angle_deg"] = (
            assembly.largest_spring_angle_deg(result.q) if ok else np.nan)
        return ExoFrameResult(wrenches=wrenches, columns=columns, valid=ok)
