"""A design problem read from a small TOML or JSON file.

::

    trials = ["stoop1"]                 # bundled trials, or tables of files:
    # trials = [{c3d = "lift.c3d", forces = "forces.csv", box = "box.csv"}]
    frames = [0, 181]                   # optional: a part of each trial (start, stop)
    # exoskeleton = "my_device.urdf"    # optional: a device of one's own (and fitting = ...)
    # device_fit = "auto"               # trial: its foot mounts where its strips hang on each
                                        # trial's first frame; none: the fitting's points; auto:
                                        # trial for the bundled device (pinprbm lift's default)

    [objective]
    kind = "peak_l5s1"                  # peak_l5s1, cumulative_l5s1, hybrid, peak_compression,
                                        # peak_muscle_compression
    smoothing = 1.0                     # the smooth maximum's s [N m, or N]
    weight = 0.5                        # hybrid: the peak's weight

    [[parameters]]
    name = "lower_stiffness"            # pinprbm.design.space.KINDS
    lower = 1.0
    upper = 3.0
    # initial = 1.6                     # default: the device's own value

    [constraints]                       # all optional
    standing_force_n = 30.0             # each interface's force standing upright [N]
    standing_moment_nm = 3.0            # the moment about L5/S1 standing upright [N m]
    standing_posture = "neutral"        # or "trial": its first and last frames
    interface_force_n = {pelvis = 250.0}
    other_joints_raise_percent = 10.0
    other_joints = ["left_hip_Z", "right_hip_Z"]
    other_joints_reference = "without_device"   # or "initial_design"
    spring_stress_mpa = "fibreglass"    # or a number [MPa]; fibreglass: 610 MPa

    [optimizer]
    max_iterations = 30
    tolerance = 1e-6

Relative file paths are relative to the problem file's folder. Every key is checked: an
unknown one, an unknown parameter or objective, reversed bounds, an initial value outside its
bounds end with an error that names it and what is known.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InvalidInputError, NotFoundError
from ..exo.standing_fit import DEVICE_FITS, resolved_fit
from ..mocap.bundled import STOOP_TRIALS
from .objectives import FIBREGLASS_ALLOWABLE, OTHER_JOINTS, Limits, Objective
from .space import KINDS, refuse_designed_mounts, unknown_parameter
from .trial import STANDING_POSTURES

TOP_KEYS = ("trials", "frames", "exoskeleton", "fitting", "device_fit", "objective", "parameters",
            "constraints", "optimizer")
PARAMETER_KEYS = ("name", "lower", "upper", "initial")
OBJECTIVE_KEYS = ("kind", "smoothing", "weight")
CONSTRAINT_KEYS = ("standing_force_n", "standing_moment_nm", "standing_posture",
                   "interface_force_n",
                   "other_joints_raise_percent", "other_joints", "other_joints_reference",
                   "spring_stress_mpa")
OPTIMIZER_KEYS = ("max_iterations", "tolerance")
TRIAL_KEYS = ("c3d", "forces", "box", "static", "static_forces")


@dataclass(frozen=True)
class Bounded:
    """A design parameter with its bounds [its unit] and start (None: the device's)."""

    name: str
    lower: float
    upper: float
    initial: float | None = None


@dataclass(frozen=True)
class DesignProblem:
    """A design problem (see the module doc).

    Attributes:
        parameters: The parameters with their bounds.
        trials: Bundled trial names, or dicts of file paths (``c3d``, ``forces``...).
        objective: What is minimised.
        limits: What is limited.
        frames: (start, stop) of each trial's frames judged, or None: all.
        exoskeleton, fitting: A device of one's own, or None: the bundled one.
        device_fit: How the device is fitted to each trial's subject
            (:data:`~pinprbm.exo.standing_fit.DEVICE_FITS`; as ``pinprbm lift --device-fit``).
        max_iterations: The optimiser's iterations at most.
        tolerance: Its tolerance on the (scaled) objective.
        source: Where it was read from.
    """

    parameters: tuple[Bounded, ...]
    trials: tuple = ("stoop1",)
    objective: Objective = field(default_factory=Objective)
    limits: Limits = field(default_factory=Limits)
    frames: tuple[int, int] | None = None
    exoskeleton: Path | None = None
    fitting: Path | None = None
    device_fit: str = "auto"
    max_iterations: int = 30
    tolerance: float = 1e-6
    source: str = "the design problem"

    @property
    def names(self) -> tuple[str, ...]:
        """The parameters' names, in order."""
        return tuple(p.name for p in self.parameters)


def read_problem(path: str | Path) -> DesignProblem:
    """Read a design problem from a ``.toml`` or ``.json`` file.

    Raises:
        InvalidInputError: A file that does not parse, or a problem that is not well formed
            (the message names the key and what is allowed).
        NotFoundError: An unknown parameter (the message lists the known ones).
    """
    path = Path(path)
    if path.suffix.lower() not in (".toml", ".json"):
        raise InvalidInputError(f"design problem {path} must be a .toml or .json file")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise InvalidInputError(f"cannot read design problem {path}: {error.strerror}") from None
    except UnicodeDecodeError as error:
        raise InvalidInputError(f"design problem {path} is not UTF-8 text (byte {error.start} "
                                "cannot be read): save it as UTF-8") from None
    try:
        data = tomllib.loads(text) if path.suffix.lower() == ".toml" else json.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as error:
        raise InvalidInputError(f"design problem {path} does not parse: {error}") from None
    return problem_from(data, str(path), path.parent)


def problem_from(data: dict, source: str, folder: Path = Path(".")) -> DesignProblem:
    """A design problem from its parsed contents (see :func:`read_problem`)."""
    table = _table(data, source, TOP_KEYS)
    parameters = table.get("parameters")
    if not isinstance(parameters, list) or not parameters:
        raise InvalidInputError(
            f"{source}: give the design parameters as [[parameters]] tables with name, lower "
            f"and upper; known parameters: {', '.join(KINDS)}")
    bounded = tuple(_parameter(p, f"{source}: parameters[{i}]")
                    for i, p in enumerate(parameters))
    names = [p.name for p in bounded]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise InvalidInputError(f"{source}: parameter {repeated[0]} is given twice")
    trials = table.get("trials", ["stoop1"])
    if not isinstance(trials, list) or not trials:
        raise InvalidInputError(f"{source}: trials must be a list of bundled trial names or of "
                                f"tables with the files {', '.join(TRIAL_KEYS)}")
    trials = tuple(_trial(t, f"{source}: trials[{i}]", folder) for i, t in enumerate(trials))
    objective = _objective(table.get("objective", {}), f"{source}: [objective]")
    optimizer = _table(table.get("optimizer", {}), f"{source}: [optimizer]", OPTIMIZER_KEYS)
    iterations = optimizer.get("max_iterations", 30)
    if not isinstance(iterations, int) or iterations < 1:
        raise InvalidInputError(f"{source}: [optimizer] max_iterations must be a whole number "
                                f">= 1, got {iterations!r}")
    tolerance = _number(optimizer.get("tolerance", 1e-6), f"{source}: [optimizer] tolerance")
    if not tolerance > 0.0:
        raise InvalidInputError(f"{source}: [optimizer] tolerance must be > 0")
    exoskeleton = _path(table.get("exoskeleton"), folder, f"{source}: exoskeleton")
    fitting = _path(table.get("fitting"), folder, f"{source}: fitting")
    device_fit = _device_fit(table.get("device_fit", "auto"), source)
    if resolved_fit(device_fit, exoskeleton, fitting) == "trial":
        refuse_designed_mounts(names, f"{source}: ")
    return DesignProblem(
        parameters=bounded, trials=trials, objective=objective,
        limits=_limits(table.get("constraints", {}), f"{source}: [constraints]"),
        frames=_frames(table.get("frames"), source),
        exoskeleton=exoskeleton, fitting=fitting, device_fit=device_fit,
        max_iterations=iterations, tolerance=tolerance, source=source)


def _table(value, where: str, known: tuple[str, ...]) -> dict:
    if not isinstance(value, dict):
        raise InvalidInputError(f"{where} must be a table of {', '.join(known)}")
    unknown = [key for key in value if key not in known]
    if unknown:
        raise InvalidInputError(f"{where}: unknown key {unknown[0]!r}; known: {', '.join(known)}")
    return value


def _device_fit(value, source: str) -> str:
    try:
        resolved_fit(value, None, None)  # the one check of the value
    except InvalidInputError:
        raise InvalidInputError(f"{source}: device_fit must be one of {', '.join(DEVICE_FITS)}, "
                                f"got {value!r}") from None
    return value


def _number(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InvalidInputError(f"{where} must be a finite number, got {value!r}")
    return float(value)


def _objective(value, where: str) -> Objective:
    table = _table(value, where, OBJECTIVE_KEYS)
    numbers = {key: _number(table[key], f"{where} {key}") for key in ("smoothing", "weight")
               if key in table}
    try:
        return Objective(**{**table, **numbers})
    except InvalidInputError as error:
        raise InvalidInputError(f"{where} {error}") from None


def _parameter(value, where: str) -> Bounded:
    table = _table(value, where, PARAMETER_KEYS)
    name = table.get("name")
    if name not in KINDS:
        if not isinstance(name, str):
            raise InvalidInputError(f"{where} needs a name; known parameters: {', '.join(KINDS)}")
        raise unknown_parameter(name, where)
    kind = KINDS[name]
    for key in ("lower", "upper"):
        if key not in table:
            raise InvalidInputError(f"{where} ({name}) needs {key} [{kind.unit}]")
    lower, upper = (_number(table[k], f"{where} ({name}) {k}") for k in ("lower", "upper"))
    if not lower < upper:
        raise InvalidInputError(f"{where} ({name}): lower {lower:g} must be below upper "
                                f"{upper:g} [{kind.unit}]; swap them")
    low_ok = lower > kind.minimum if kind.minimum == 0.0 else lower >= kind.minimum
    if not low_ok or upper > kind.maximum:
        raise InvalidInputError(
            f"{where} ({name}): bounds {lower:g} to {upper:g} [{kind.unit}] leave its range "
            f"({'>' if kind.minimum == 0.0 else '>='} {kind.minimum:g}"
            f"{f' and <= {kind.maximum:g}' if math.isfinite(kind.maximum) else ''})")
    initial = table.get("initial")
    if initial is not None:
        initial = _number(initial, f"{where} ({name}) initial")
        if not lower <= initial <= upper:
            raise InvalidInputError(f"{where} ({name}): initial {initial:g} lies outside its "
                                    f"bounds {lower:g} to {upper:g} [{kind.unit}]")
    return Bounded(name, lower, upper, initial)


def _trial(value, where: str, folder: Path):
    if isinstance(value, str):
        if value not in STOOP_TRIALS:
            raise InvalidInputError(f"{where}: no bundled trial {value!r}; the bundled trials: "
                                    f"{', '.join(STOOP_TRIALS)}, or a table of files "
                                    f"({', '.join(TRIAL_KEYS)})")
        return value
    table = _table(value, where, TRIAL_KEYS)
    if "c3d" not in table:
        raise InvalidInputError(f"{where} needs c3d (the lift's markers)")
    return {key: _path(path, folder, f"{where} {key}") for key, path in table.items()}


def _path(value, folder: Path, where: str) -> Path | None:
    if value is None:
        return None
    if not isinstance(value, str):
        raise InvalidInputError(f"{where} must be a file path, got {value!r}")
    path = Path(value)
    return path if path.is_absolute() else folder / path


def _frames(value, source: str):
    if value is None:
        return None
    if (not isinstance(value, list) or len(value) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)
            or not 0 <= value[0] < value[1]):
        raise InvalidInputError(f"{source}: frames must be [start, stop], whole numbers with "
                                f"0 <= start < stop, got {value!r}")
    return (value[0], value[1])


def _limits(value, where: str) -> Limits:
    table = _table(value, where, CONSTRAINT_KEYS)
    forces = table.get("interface_force_n")
    if forces is not None:
        if not isinstance(forces, dict) or not forces:
            raise InvalidInputError(f"{where} interface_force_n must be a table of interface "
                                    "names and forces [N], e.g. {pelvis = 250}")
        forces = {name: _positive(f, f"{where} interface_force_n.{name}")
                  for name, f in forces.items()}
    joints = table.get("other_joints", list(OTHER_JOINTS))
    if not isinstance(joints, list) or not all(isinstance(j, str) for j in joints) or not joints:
        raise InvalidInputError(f"{where} other_joints must be a list of joint names")
    stress = table.get("spring_stress_mpa")
    if stress == "fibreglass":
        stress = FIBREGLASS_ALLOWABLE / 1e6
    elif isinstance(stress, str):
        raise InvalidInputError(f'{where} spring_stress_mpa must be "fibreglass" (610 MPa) or a '
                                f"number [MPa], got {stress!r}")
    percent = table.get("other_joints_raise_percent")
    standing = table.get("standing_force_n")
    moment = table.get("standing_moment_nm")
    reference = table.get("other_joints_reference", "without_device")  # Limits checks it
    where_standing = table.get("standing_posture", "neutral")
    if where_standing not in STANDING_POSTURES:
        raise InvalidInputError(
            f"{where} standing_posture must be one of: " + "; ".join(
                f"{name!r} ({what})" for name, what in STANDING_POSTURES.items())
            + f"; got {where_standing!r}")
    return Limits(
        standing_force=None if standing is None else _positive(standing,
                                                               f"{where} standing_force_n"),
        standing_moment=None if moment is None else _positive(moment,
                                                              f"{where} standing_moment_nm"),
        other_joints_reference=reference, standing_posture=where_standing,
        interface_force=forces,
        other_joints_percent=None if percent is None else _non_negative(
            percent, f"{where} other_joints_raise_percent"),
        other_joints=tuple(joints),
        spring_stress=None if stress is None else 1e6 * _positive(stress,
                                                                  f"{where} spring_stress_mpa"))


def _positive(value, where: str) -> float:
    value = _number(value, where)
    if not value > 0.0:
        raise InvalidInputError(f"{where} must be > 0, got {value:g}")
    return value


def _non_negative(value, where: str) -> float:
    value = _number(value, where)
    if value < 0.0:
        raise InvalidInputError(f"{where} must be >= 0, got {value:g}")
    return value


def check_names(problem: DesignProblem, interfaces, joints) -> None:
    """Refuse limits on interfaces or joints the device or the human lacks.

    Raises:
        NotFoundError: Listing those that exist.
    """
    for name in problem.limits.interface_force or {}:
        if name not in interfaces:
            raise NotFoundError("interface", name, list(interfaces),
                                f"{problem.source} [constraints] interface_force_n")
    if problem.limits.other_joints_percent is not None:
        for joint in problem.limits.other_joints:
            if joint not in joints:
                raise NotFoundError("joint", joint, list(joints),
                                    f"{problem.source} [constraints] other_joints")


__all__ = ["Bounded", "DesignProblem", "check_names", "problem_from",
           "read_problem"]
