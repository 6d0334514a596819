"""The design optimisation: SciPy's SLSQP on exact gradients through the trials' equilibria.

The parameters are scaled to [0, 1] over their bounds, the objective to its initial value,
each limit to ``(limit - value) / |limit| >= 0``. One evaluation solves every trial's device
at a design and returns the objective, the limits and all their gradients at once
(:mod:`.trial`): SLSQP asks for values and gradients at the same designs, so each design is
solved once. Frames start from the previous design's equilibria moved by dx/dp.

At the end the binding limits (margin below 1e-4) and bounds get their Lagrange multipliers,
from a non-negative least-squares fit of the objective's gradient by theirs: in the
objective's unit per unit of the limit, how much the optimum would fall if the limit were
eased by one unit. A problem whose limits cannot all hold ends with
:class:`InfeasibleDesignError` naming them.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
from scipy.optimize import minimize, nnls

from ..errors import InvalidInputError, NotConvergedError, PinprbmError
from ..lift.inputs import TrialInputs
from ..statics.equilibrium import SolverOptions
from .problem import DesignProblem, check_names
from .trial import TrialDesign

#: The gradient check's solver settings: a residual of 1e-10 N m, so that finite differences
#: see the design's effect, not the solver's tolerance.
CHECK_TOLERANCES = SolverOptions(tolerance=1e-10, constraint_tolerance=1e-12)
CHECK_STEP = 1e-4  # relative step of the gradient check's finite differences
BINDING = 1e-4  # a limit's scaled margin below this binds it
FEASIBLE = 1e-4  # scaled violation a design may keep and count as feasible
SLSQP_ITERATIONS = 9  # SLSQP's status: the iteration limit was reached
#: The final design's objective solved from the optimiser's last designs and afresh through
#: the trial agree to this, relatively, on a device with one equilibrium per frame.
BRANCH_TOLERANCE = 1e-4


class _RefusedDesignError(Exception):
    """A design the device cannot be (its rebuild or a frame refused), met in a line search."""

    def __init__(self, error: PinprbmError):
        super().__init__(str(error))
        self.error = error


class InfeasibleDesignError(PinprbmError):
    """The design problem's limits cannot all hold within the parameters' bounds."""


@dataclass
class Judged:
    """One design's objective and limits, with gradients in the parameters' units."""

    p: np.ndarray
    objective: float
    gradient: np.ndarray
    limits: list
    outputs: list  # per trial


@dataclass
class DesignResult:
    """The result of :func:`optimize`.

    Attributes:
        names: The parameters.
        initial, final: The designs [the parameters' units].
        objective: ``{"initial": ..., "final": ...}`` in the objective's unit.
        evaluations: The optimisation's trial evaluations (each solves every trial's device
            once, gradient included; the gradient check's are its own).
        iterations: The optimiser's iterations.
        message: The optimiser's closing word.
        converged: Whether the optimiser met its tolerance (False: it stopped at its
            iteration limit or could not go on; the design is the best found).
        history: One entry per iteration: its objective, largest violation and design.
        limits: The limits at the final design: name, value, limit, unit, margin, binding,
            multiplier.
        bounds: The parameters at a bound at the final design, with their multipliers.
        gradient_check: :func:`check_gradient`'s at the initial design, and its
            ``evaluations`` (empty when not asked).
        first, last: The judged initial and final designs (their per-trial outputs).
        seconds: Wall time [s].
        designs, tags: The trials' designs (:class:`~pinprbm.design.trial.TrialDesign`) and
            their names.
    """

    names: tuple[str, ...]
    initial: np.ndarray
    final: np.ndarray
    objective: dict[str, float]
    evaluations: int
    iterations: int
    message: str
    converged: bool
    history: list[dict]
    limits: list[dict]
    bounds: list[dict]
    gradient_check: dict = field(default_factory=dict)
    first: Judged | None = None
    last: Judged | None = None
    seconds: float = 0.0
    designs: list = field(default_factory=list, repr=False)
    tags: list = field(default_factory=list)


class Judge:
    """Every trial of a problem at any design: objective, limits and their gradients."""

    def __init__(self, problem: DesignProblem, designs: list[TrialDesign], tags: list[str]):
        self.problem = problem
        self.designs = designs
        self.tags = tags
        self.evaluations = 0
        self._reference = None  # the initial design's hybrid parts, the joints' reference
        self._last: Judged | None = None

    def __call__(self, p: np.ndarray, warm: bool = True) -> Judged:
        """The design `p` judged (the last one is remembered)."""
        p = np.asarray(p, dtype=float)
        if warm and self._last is not None and np.array_equal(p, self._last.p):
            return self._last
        try:
            outputs = [design.evaluate(p, warm) for design in self.designs]
        except InvalidInputError as error:
            raise InvalidInputError(f"{self.problem.source}: at the design "
                                    f"{_design_text(self.problem.names, p)}: {error}") from None
        self.evaluations += 1
        objective, limits = self.problem.objective, self.problem.limits
        if self._reference is None:
            self._reference = [
                (tuple(part[0] for part in objective.parts(o)), limits.reference_peaks(o, d))
                for o, d in zip(outputs, self.designs, strict=True)]
        values = [objective.value(o, ref[0]) for o, ref in zip(outputs, self._reference,
                                                                strict=True)]
        judged = Judged(
            p.copy(), float(np.mean([v for v, _ in values])),
            np.mean([g for _, g in values], axis=0),
            [limit for o, d, ref, tag in zip(outputs, self.designs, self._reference, self.tags,
                                              strict=True)
             for limit in limits.evaluate(o, d, ref[1], tag)],
            outputs)
        self._last = judged
        return judged


def trial_designs(problem: DesignProblem, solver_options=None) -> tuple[list, list[str]]:
    """The problem's trials, each with its device and the design parameters acting on it."""
    designs, tags = [], []
    for trial in problem.trials:
        inputs = (TrialInputs.bundled(trial) if isinstance(trial, str)
                  else TrialInputs.from_files(**trial))
        frames = None
        if problem.frames is not None:
            start, stop = problem.frames
            if stop > inputs.trial.n_frames:
                raise InvalidInputError(
                    f"{problem.source}: frames [{start}, {stop}] must lie in "
                    f"0:{inputs.trial.n_frames}, the frames of {inputs.trial.source}")
            frames = np.arange(start, stop)
        design = TrialDesign(inputs, problem.names, frames, exoskeleton=problem.exoskeleton,
                             fitting=problem.fitting, device_fit=problem.device_fit,
                             solver_options=solver_options,
                             standing=problem.limits.standing_posture
                             if problem.limits.standing else None,
                             muscles=problem.objective.kind == "peak_muscle_compression")
        check_names(problem, design.interfaces, design.joint_names)
        designs.append(design)
        tags.append(trial if isinstance(trial, str) else inputs.trial.source)
    return designs, tags


def optimize(problem: DesignProblem, progress: Callable[[str], None] | None = None,
             gradient_check: bool = True) -> DesignResult:
    """Optimise the design of `problem` (see the module doc).

    Args:
        problem: The design problem.
        progress: Called with one line per iteration (and per stage).
        gradient_check: Compare the exact gradient with finite differences at the initial
            design first (2 P more evaluations at tight tolerances).

    Raises:
        InfeasibleDesignError: The limits cannot all hold (the message names them).
        NotConvergedError: A design within the bounds whose device is not found.
    """
    start = time.perf_counter()
    say = progress or (lambda _line: None)
    designs, tags = trial_designs(problem)
    judge = Judge(problem, designs, tags)
    lower = np.array([b.lower for b in problem.parameters])
    upper = np.array([b.upper for b in problem.parameters])
    span = upper - lower
    p0 = np.array([b.initial if b.initial is not None else designs[0].initial[i]
                   for i, b in enumerate(problem.parameters)])
    outside = [(b.name, p0[i]) for i, b in enumerate(problem.parameters)
               if not b.lower <= p0[i] <= b.upper]
    if outside:
        raise InvalidInputError(f"{problem.source}: the device's own {outside[0][0]} "
                           f"({outside[0][1]:g}) lies outside its bounds: give an initial value")
    check = {}
    if gradient_check:
        say("checking the exact gradient against finite differences")
        check = check_gradient(judge, p0, lower, upper)
        check["evaluations"] = judge.evaluations
        judge.evaluations = 0  # the optimisation's own are counted from here
        say(_check_text(check))
    first = judge(p0)
    scale = abs(first.objective) or 1.0
    history: list[dict] = []

    accepted = []  # the iterates SLSQP accepted, oldest first
    best = []  # (objective, iteration, z) of the best accepted iterate that keeps every limit

    def record(z):
        accepted.append(np.array(z, dtype=float))
        judged = judge(lower + span * z)
        worst = max((-limit.margin for limit in judged.limits), default=0.0)
        history.append({"iteration": len(history), "evaluations": judge.evaluations,
                        "objective": judged.objective, "largest_violation": max(worst, 0.0),
                        **dict(zip(problem.names, judged.p.tolist(), strict=True))})
        if worst <= FEASIBLE and (not best or judged.objective < best[0][0]):
            best[:] = [(judged.objective, len(history) - 1, accepted[-1])]
        say(f"iteration {len(history) - 1}: objective {judged.objective:.6g}, largest "
            f"violation {max(worst, 0.0):.3g}, evaluations {judge.evaluations}, design "
            + ", ".join(f"{n}={v:.5g}" for n, v in zip(problem.names, judged.p, strict=True)))

    def judged_at(z):
        try:
            return judge(lower + span * z)
        except InvalidInputError as error:  # it names the design (Judge)
            raise _RefusedDesignError(error) from None
        except NotConvergedError as error:
            p = lower + span * np.asarray(z)
            raise _RefusedDesignError(InvalidInputError(
                f"{problem.source}: at the design {_design_text(problem.names, p)}: {error}")
            ) from None

    def objective(z):
        judged = judged_at(z)
        return judged.objective / scale, judged.gradient * span / scale

    def margins(z):
        return np.array([limit.margin for limit in judged_at(z).limits])

    def margin_gradients(z):
        limits = judged_at(z).limits
        return np.array([-limit.gradient * span / abs(limit.limit) for limit in limits])

    z0 = (p0 - lower) / span
    record(z0)
    constraints = ([{"type": "ineq", "fun": margins, "jac": margin_gradients}]
                   if first.limits else [])
    try:
        solution = minimize(objective, z0, jac=True, method="SLSQP",
                            bounds=[(0.0, 1.0)] * p0.size, constraints=constraints,
                            callback=record, options={"maxiter": problem.max_iterations,
                                                      "ftol": problem.tolerance})
    except _RefusedDesignError as refused:  # a trial design the device cannot be: keep the last
        # design SLSQP accepted
        say(f"stopped: the line search tried a design the device cannot be ({refused.error}); "
            "the last design accepted is kept")
        solution = SimpleNamespace(
            x=accepted[-1], status=None, nit=len(accepted) - 1, success=False,
            message=f"stopped at iteration {len(accepted) - 1}: the line search tried a design "
                    f"the device cannot be ({refused.error}); narrow the bounds to designs it "
                    "can be")
    z = np.clip(solution.x, 0.0, 1.0)
    ended_at = judge(lower + span * z)  # the optimiser's, each frame from its last
    followed = ended_at.objective
    breaks = any(limit.margin < -FEASIBLE for limit in ended_at.limits)
    if best and (breaks or best[0][0] < followed - BRANCH_TOLERANCE * max(abs(followed), 1.0)):
        value, iteration, z = best[0]  # SLSQP passed a better design that kept every limit
        ended = "a design that breaks a limit" if breaks else f"a worse design ({followed:.6g})"
        say(f"SLSQP ended at {ended}; the result is the best design it passed that keeps every "
            f"limit, iteration {iteration}'s ({value:.6g})")
        solution = SimpleNamespace(
            x=z, status=None, nit=solution.nit, success=False,
            message=f"{solution.message}, at {ended}: the result is iteration {iteration}'s, the "
                    "best design it passed that keeps every limit (not a converged optimum: "
                    "starting a problem from it with initial values may go further)")
        followed = value
    last = judge(lower + span * z, warm=False)  # each frame from the trial's last, as a lift
    objectives = {"initial": first.objective, "final": last.objective}
    if abs(followed - last.objective) > BRANCH_TOLERANCE * max(abs(last.objective), 1.0):
        objectives["final_followed"] = followed
        say(f"the optimiser's last solves of the final design gave {followed:.6g}, a fresh "
            f"solve through the trial {last.objective:.6g}: the device has more than one "
            "equilibrium on some frames, and the figures are the fresh solve's (the lift's)")
    violated = [limit for limit in last.limits if limit.margin < -FEASIBLE]
    if violated:
        stopped = (f"the optimiser stopped after its {problem.max_iterations} iterations "
                   "([optimizer] max_iterations) at a design that breaks a limit"
                   if solution.status == SLSQP_ITERATIONS else
                   f"SLSQP found no design within the parameters' bounds that keeps every "
                   f"limit (its word: {solution.message})")
        raise InfeasibleDesignError(
            f"{problem.source}: {stopped}: "
            + "; ".join(f"{limit.name} is {limit.value:.4g} {limit.unit}, above its limit "
                        f"{limit.limit:.4g} {limit.unit}" for limit in violated)
            + f" at the best design found ({_design_text(problem.names, last.p)}): ease "
            "those limits, widen the bounds or allow more iterations")
    limits, bounds = _binding(problem, last, z, span, scale)
    return DesignResult(
        names=problem.names, initial=p0, final=last.p,
        objective=objectives, evaluations=judge.evaluations, iterations=int(solution.nit),
        message=str(solution.message), converged=bool(solution.success), history=history,
        limits=limits, bounds=bounds,
        gradient_check=check, first=first, last=last, seconds=time.perf_counter() - start,
        designs=designs, tags=tags)


def check_gradient(judge: Judge, p: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> dict:
    """The exact gradient of the objective at `p` against finite differences.

    Both at :data:`CHECK_TOLERANCES`. Each parameter is moved by h, :data:`CHECK_STEP` of its
    bounds' span, but never beyond a bound: inside, the central difference over p +- h; within
    h of a bound, the one-sided difference of second order over p, p +- h and p +- 2h away
    from it, ``(-3 f(p) + 4 f(p + h) - f(p + 2h)) / 2h`` (the same order as the central one:
    a first-order one-sided difference would be wrong by h f''/2). The relative error of
    each component is over the larger of its exact and finite-difference sizes, and at least
    1e-6 of the largest component's; two components that are both exactly zero agree.

    Returns:
        ``max_relative_error``, its ``parameter``, per parameter the ``exact`` gradient, the
        ``finite_differences`` and the ``points`` (the parameter's values judged for it).
    """
    options = [design.solver.options for design in judge.designs]
    for design in judge.designs:
        design.solver.options = CHECK_TOLERANCES
    steps = CHECK_STEP * (upper - lower)
    try:
        at_p = judge(p, warm=False)
        exact, differences, points = at_p.gradient, np.empty(p.size), []
        for i, h in enumerate(steps):
            stencil, weights, own = _stencil(p[i], h, lower[i], upper[i])
            values = [judge(np.where(np.arange(p.size) == i, x, p)).objective for x in stencil]
            differences[i] = (own * at_p.objective + weights @ values) / h
            points.append([float(x) for x in stencil])
    finally:
        for design, option in zip(judge.designs, options, strict=True):
            design.solver.options = option
        judge._last = None  # judged at other tolerances
    errors = relative_errors(exact, differences)
    worst = int(np.argmax(errors))
    return {"max_relative_error": float(errors[worst]),
            "parameter": judge.problem.names[worst],
            "exact": exact.tolist(), "finite_differences": differences.tolist(),
            "points": points}


def _stencil(x: float, h: float, low: float, high: float):
    """The two points, their weights and the weight of `x` of a difference of second order.

    Central over x +- h inside [low, high]; else one-sided, away from the bound that is within h.
    The derivative is ``(own f(x) + weights . f(points)) / h``.
    """
    if x - h >= low and x + h <= high:
        return (x - h, x + h), np.array([-0.5, 0.5]), 0.0
    away = 1.0 if x + 2.0 * h <= high else -1.0
    return (x + away * h, x + 2.0 * away * h), np.array([2.0, -0.5]) * away, -1.5 * away


def relative_errors(exact: np.ndarray, differences: np.ndarray) -> np.ndarray:
    """|exact - differences| over the larger of their sizes (see :func:`check_gradient`)."""
    sizes = np.maximum(np.abs(exact), np.abs(differences))
    scale = np.maximum(sizes, 1e-6 * float(sizes.max(initial=0.0)))
    gap = np.abs(exact - differences)
    return np.divide(gap, scale, out=np.zeros_like(gap), where=scale > 0.0)


def _binding(problem, judged: Judged, z, span, scale):
    """The binding limits and bounds with their multipliers (see the module doc)."""
    binding = [i for i, limit in enumerate(judged.limits) if limit.margin < BINDING]
    at_lower = [i for i in range(z.size) if z[i] <= 1e-6]
    at_upper = [i for i in range(z.size) if z[i] >= 1.0 - 1e-6]
    # Scaled problem: grad f = sum mu_i grad(margin_i) + sum nu_j e_j (lower) - ... (upper).
    gradient = judged.gradient * span / scale
    columns = [-judged.limits[i].gradient * span / abs(judged.limits[i].limit) for i in binding]
    columns += [np.eye(z.size)[j] for j in at_lower] + [-np.eye(z.size)[j] for j in at_upper]
    multipliers = nnls(np.array(columns).T, gradient)[0] if columns else np.zeros(0)
    limits = []
    for i, limit in enumerate(judged.limits):
        mu = float(multipliers[binding.index(i)]) * scale / abs(limit.limit) if i in binding \
            else 0.0
        limits.append({"name": limit.name, "value": limit.value, "limit": limit.limit,
                       "unit": limit.unit, "margin": limit.margin, "binding": i in binding,
                       "multiplier": mu})
    bounds = []
    for k, j in enumerate(at_lower + at_upper):
        which = "lower" if k < len(at_lower) else "upper"
        bound = problem.parameters[j]
        bounds.append({"name": bound.name, "bound": which,
                       "value": getattr(bound, which),
                       "multiplier": float(multipliers[len(binding) + k]) * scale / span[j]})
    return limits, bounds


def _check_text(check: dict) -> str:
    """The gradient check's line for the progress."""
    if not any(check["exact"]) and not any(check["finite_differences"]):
        return ("gradient check: the exact and finite-difference gradients are both zero at "
                "the initial design (no parameter acts on the objective on these frames)")
    return (f"gradient check: largest relative error {check['max_relative_error']:.2e} "
            f"({check['parameter']})")


def _design_text(names, p) -> str:
    return ", ".join(f"{n} = {v:.5g}" for n, v in zip(names, p, strict=True))


__all__ = ["DesignResult", "InfeasibleDesignError", "Judge", "check_gradient", "optimize",
           "trial_designs"]
