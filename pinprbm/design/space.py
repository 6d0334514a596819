"""The design parameters an optimisation may change, and how they enter the device's model.

Every parameter enters affinely and without rebuilding the model: the rates k and rest
positions r of the device's spring joints and the strings' rest lengths L are

    k = k0 + K (p - p0),   r = r0 + R (p - p0),   L = L0 + S (p - p0),

with p the parameters in their units (:data:`KINDS`), p0 the device's own values, and K, R, S
constant matrices (:class:`DesignSpace`); the held tips' points on the feet move in the foot's
axes by O (p - p0). These are also the partial derivatives that the sensitivities
(:mod:`.sensitivities`) need: d(spring torque)/dp = K (q - r) - k R, d(string constraint)/dp
= -S, and d(held tip constraint)/dp = -R_foot O (R_foot the foot's world orientation).

=============================  =========  ==================================================
name                           unit       what it sets
=============================  =========  ==================================================
lower_stiffness                N m/deg    lower springs' rate per 80 mm piece (rest angles
                                          kept: the strip's pre-form is the device's)
upper_stiffness                N m/deg    upper springs' rate per 80 mm piece
lower_rest_offset              deg        added to the rest angle of every lower piece
upper_rest_offset              deg        added to the rest angle of every upper piece
string_rest_length             m          rest length of every string
pelvis_sagittal_stiffness      N m/deg    pelvis interface, sagittal joint
pelvis_frontal_stiffness       N m/deg    pelvis interface, frontal joint
pelvis_transverse_stiffness    N m/deg    pelvis interface, transverse joint
pelvis_translation_stiffness   N/m        the back attachment's pad: its three sliding joints
lower_sideways_stiffness       N m/deg    both lower springs' sideways root joints
foot_mount_x                   m          the held tips' point on each foot, along the
                                          foot's x (forward; the fitting's -0.08)
foot_mount_y                   m          the same along the foot's y (up the shank: 0.273)
lower_root_x                   m          the lower springs' root mount (both sides), x in
                                          the pelvis frame (forward; the design's -0.17)
lower_root_y                   m          the same, y (up; -0.14); the hip joints' axis is at
                                          (0.023, -0.1)
lower_length                   m          the lower springs' free length (0.8)
=============================  =========  ==================================================

The joint rates are those of ``pinprbm sweep`` (:data:`pinprbm.studies.parameters.PARAMETERS`).
The foot mounts need the hard foot attachment.

The lower root mount and free length are geometric: they move joints in the device's
kinematic tree (the sideways joints, the PRBM pieces' placements and rates), and the rest
shape with them (the lower strips' rest angles are fitted anew for each geometry,
:mod:`pinprbm.exo.rest_shape`: the strip pre-formed for it). No affine map exists; the
bundled device is rebuilt for each value (:class:`~pinprbm.exo.generate.Discretisation`),
and the partial derivatives of the equilibrium's conditions w.r.t. it at fixed joints and
multipliers are central differences over devices rebuilt about the design (:data:`STENCIL`;
semi-analytic: the implicit derivative through the equilibrium stays exact,
:mod:`.sensitivities`). The ranges of :data:`KINDS` are the generator's
(:data:`~pinprbm.exo.generate.LOWER_ROOT_BOX`, ``LOWER_LENGTH_RANGE``) less
:data:`STENCIL_REACH`, the room the differences' devices need. Their columns of K, R, S, O
are zero: the rebuilt device carries their values. The upper springs' free length is not a
design parameter here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError, NotFoundError
from ..exo.assembly import Assembly
from ..exo.design import PARAMS
from ..exo.generate import LOWER_LENGTH_RANGE, LOWER_ROOT_BOX, Discretisation
from ..statics.constraints import StringConstraint
from ..studies.parameters import PARAMETERS

DEG = math.pi / 180.0
PIECE = PARAMS["piece_stiffness_length"]  # [m] a piece rate is per 80 mm of strip
FAMILIES = ("lower", "upper")
JOINT_RATES = ("pelvis_sagittal_stiffness", "pelvis_frontal_stiffness",
               "pelvis_transverse_stiffness", "pelvis_translation_stiffness",
               "lower_sideways_stiffness")
MOUNT_AXES = {"x": "x (forward)", "y": "y (up the shank)"}
#: The foot mounts' parameters (the held tips' points on the feet).
MOUNT_PARAMETERS = tuple(f"foot_mount_{axis}" for axis in MOUNT_AXES)
#: The geometric parameters (the bundled device rebuilt for each value, module doc).
GEOMETRIC = ("lower_root_x", "lower_root_y", "lower_length")
#: Their central differences: (offset [m], weight [1/m]) of the fourth-order stencil
#: (f(-2h) - 8 f(-h) + 8 f(h) - f(2h)) / 12 h, h = 0.5 mm. The rebuilt device's numbers are
#: written to 10 significant digits (5e-12 m at 0.1 m), so its round-off is about 1e-8
#: relative; the truncation, (h / 0.3 m)^4 / 30, is below it. (The second-order differences
#: at 0.1 mm left 6e-6 on the standing moment's derivative in the free length: truncation.)
STEP = 5e-4
STENCIL = tuple((a * STEP, w / (12.0 * STEP)) for a, w in ((-2, 1.0), (-1, -8.0), (1, 8.0),
                                                             (2, -1.0)))
#: How far the differences' devices reach beyond a design [m].
STENCIL_REACH = 0.01


@dataclass(frozen=True)
class Kind:
    """A kind of design parameter.

    Attributes:
        name: Its name in a problem file.
        unit: Unit of its values.
        help: What it sets.
        minimum, maximum: The values it may take at all (bounds must lie within).
    """

    name: str
    unit: str
    help: str
    minimum: float = 0.0
    maximum: float = math.inf


def _kinds() -> dict[str, Kind]:
    kinds = {}
    for family in FAMILIES:
        rate = PARAMETERS[f"{family}_stiffness"]
        kinds[rate.name] = Kind(rate.name, rate.unit, rate.help + " (rest angles kept)",
                                rate.minimum, rate.maximum)
        kinds[f"{family}_rest_offset"] = Kind(
            f"{family}_rest_offset", "deg", f"added to the rest angle of every {family} piece",
            -30.0, 30.0)
    kinds["string_rest_length"] = Kind("string_rest_length", "m", "rest length of every string",
                                       0.05, 5.0)
    for name in JOINT_RATES:
        kinds[name] = Kind(name, PARAMETERS[name].unit, PARAMETERS[name].help, 0.0, math.inf)
    for axis, what in MOUNT_AXES.items():
        kinds[f"foot_mount_{axis}"] = Kind(f"foot_mount_{axis}", "m", f"the held tips' point on "
                                           f"each foot, along its {what}", -1.0, 1.0)
    for name, (low, high) in zip(GEOMETRIC[:2], LOWER_ROOT_BOX, strict=True):
        kinds[name] = Kind(name, "m", f"the lower springs' root mount, {name[-1]} in the pelvis "
                           "frame (the bundled device rebuilt, its rest shape fitted anew; a "
                           "semi-analytic derivative: the equilibrium's partials by central "
                           "differences)", low + STENCIL_REACH, high - STENCIL_REACH)
    low, high = LOWER_LENGTH_RANGE
    kinds["lower_length"] = Kind("lower_length", "m", "the lower springs' free length (the "
                                 "bundled device rebuilt, its pieces' rate EI N / L, its rest "
                                 "shape fitted anew; semi-analytic derivative as the root "
                                 "mount's)", low + STENCIL_REACH, high - STENCIL_REACH)
    return kinds


#: The parameter kinds by name (see the module doc).
KINDS: dict[str, Kind] = _kinds()


def unknown_parameter(name: str, where: str) -> NotFoundError:
    """The error of a parameter name that is not one of :data:`KINDS`."""
    return NotFoundError("design parameter", name, list(KINDS), where)


@dataclass
class DesignSpace:
    """The parameters' action on one assembly's springs and strings (see the module doc).

    Attributes:
        names: The parameters, in order.
        initial: p0, the device's own values, in the parameters' units.
        stiffness, rest: k0 and r0 of the springs of the assembly's equilibrium problem.
        rates, rests: K and R, (springs, parameters).
        lengths: L0 of the strings (the assembly's string constraints, in order).
        string_rates: S, (strings, parameters).
        mounts: Held tip name -> O, (3, parameters): its point's motion in its foot's axes.
        geometric: Indices of the geometric parameters (:data:`GEOMETRIC`).
    """

    names: tuple[str, ...]
    initial: np.ndarray
    stiffness: np.ndarray
    rest: np.ndarray
    rates: np.ndarray
    rests: np.ndarray
    lengths: np.ndarray
    string_rates: np.ndarray
    mounts: dict[str, np.ndarray]
    geometric: tuple[int, ...] = ()

    @classmethod
    def of(cls, names, springs, strings, beams, held=None, geometry=None) -> DesignSpace:
        """The space of parameters `names` for springs, strings and beams of one device.

        Args:
            names: Parameter names (:data:`KINDS`).
            springs: The spring joints (:class:`~pinprbm.statics.springs.SpringJoint`), in
                the order of the equilibrium problem's.
            strings: The string constraints.
            beams: The device's PRBM beams by name.
            held: Held tip name -> its point on the human [m] (None: tips held by bushings,
                which the foot mounts cannot move).
            geometry: The bundled device's geometric parameters by name (None: a device of
                one's own, which they cannot rebuild).

        Raises:
            NotFoundError: An unknown parameter, or one whose joints the device lacks.
            InvalidInputError: A parameter whose joints have different rates.
        """
        joints = [s.joint for s in springs]
        n, m = len(names), len(springs)
        rates, rests = np.zeros((m, n)), np.zeros((m, n))
        string_rates = np.zeros((len(strings), n))
        stiffness = np.array([s.stiffness for s in springs])
        initial = np.zeros(n)
        mounts = {tip: np.zeros((3, n)) for tip in held or {}}
        for i, name in enumerate(names):
            if name not in KINDS:
                raise unknown_parameter(name, "the design problem")
            family = name.split("_")[0]
            if name in (f"{family}_stiffness", f"{family}_rest_offset") and family in FAMILIES:
                rows = _rows(joints, _family_joints(beams, family, name))
                if name.endswith("_stiffness"):
                    ei = {b.beam.ei for b in _family_beams(beams, family)}
                    initial[i] = _one(ei, name) / PIECE * DEG
                    rates[rows, i] = stiffness[rows] / initial[i]
                else:
                    rests[rows, i] = DEG
            elif name in GEOMETRIC:
                if geometry is None:
                    raise InvalidInputError(f"{name} rebuilds the bundled device: it cannot "
                                            "move a device of one's own (leave out exoskeleton)")
                if not held:
                    raise InvalidInputError(f"{name} needs the hard foot attachment: give "
                                            "foot_attachment 'hard'")
                initial[i] = geometry[name]
            elif name.startswith("foot_mount_"):
                if not held:
                    raise InvalidInputError(f"{name} moves the hard foot attachments' points: "
                                            "give foot_attachment 'hard'")
                axis = "xyz".index(name[-1])
                initial[i] = _one({point[axis] for point in held.values()}, name)
                for tip in mounts:
                    mounts[tip][axis, i] = 1.0
            elif name == "string_rest_length":
                if not strings:
                    raise InvalidInputError("string_rest_length: the device has no strings (or "
                                            "they are left out)")
                initial[i] = _one({s.rest_length for s in strings}, name)
                string_rates[:, i] = 1.0
            else:
                parameter = PARAMETERS[name]
                rows = _rows(joints, parameter.joints)
                initial[i] = _one(set(stiffness[rows]), name) / parameter.to_si
                rates[rows, i] = parameter.to_si
        return cls(tuple(names), initial, stiffness, np.array([s.rest for s in springs]), rates,
                   rests, np.array([s.rest_length for s in strings], dtype=float), string_rates,
                   mounts, tuple(i for i, name in enumerate(names) if name in GEOMETRIC))

    def geometry_at(self, p: np.ndarray) -> tuple[float, ...]:
        """The geometric parameters' values in `p` (the device a design needs)."""
        return tuple(float(p[i]) for i in self.geometric)

    def springs_at(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The springs' rates and rest positions at parameters `p`."""
        step = np.asarray(p, dtype=float) - self.initial
        return self.stiffness + self.rates @ step, self.rest + self.rests @ step

    def lengths_at(self, p: np.ndarray) -> np.ndarray:
        """The strings' rest lengths [m] at parameters `p`."""
        return self.lengths + self.string_rates @ (np.asarray(p, dtype=float) - self.initial)

    def mount_offset(self, tip: str, p: np.ndarray) -> np.ndarray:
        """How far held tip `tip`'s point has moved at `p`, in its foot's axes [m]."""
        return self.mounts[tip] @ (np.asarray(p, dtype=float) - self.initial)


def space_of(assembly: Assembly, names, problem, bundled: bool = True) -> DesignSpace:
    """The :class:`DesignSpace` of `names` for an assembly's equilibrium `problem`.

    Args:
        assembly: The human with the device.
        names: Parameter names.
        problem: The assembly's equilibrium problem.
        bundled: The device is the bundled one (which the geometric parameters rebuild).
    """
    strings = [c for c in problem.constraints if isinstance(c, StringConstraint)]
    held = ({tip.name: tip.point for tip in assembly.fitting.held_tips}
            if assembly.options.foot_attachment == "hard" else None)
    choice = assembly.options.discretisation or Discretisation()
    geometry = {name: getattr(choice, name) for name in GEOMETRIC} if bundled else None
    return DesignSpace.of(names, problem.springs.springs, strings, assembly.beams, held,
                          geometry)


def _family_beams(beams, family: str) -> list:
    return [beam for name, beam in beams.items() if name.endswith(f"_{family}")]


def _family_joints(beams, family: str, name: str) -> list[str]:
    found = _family_beams(beams, family)
    if not found:
        raise InvalidInputError(
            f"{name}: the device has no beam named '*_{family}'; its beams: "
            f"{', '.join(beams) or 'none'}")
    return [joint for beam in found for joint in beam.joints]


def _rows(joints: list[str], wanted) -> np.ndarray:
    missing = [j for j in wanted if j not in joints]
    if missing:
        raise NotFoundError("spring joint", missing[0], joints, "the device")
    return np.array([joints.index(j) for j in wanted], dtype=int)


def _one(values: set, name: str) -> float:
    """The one value a parameter's joints share."""
    if len(values) != 1:
        raise InvalidInputError(
            f"{name} sets several springs together, but the device's differ "
            f"({', '.join(f'{v:g}' for v in sorted(values))}): give a device whose "
            "springs of it are alike")
    return float(next(iter(values)))


def refuse_designed_mounts(names, where: str = "") -> None:
    """Refuse the foot mounts among `names` for a device fitted to its subject.

    Raises:
        InvalidInputError: Naming them and the way out (the fitting's points, not fitted).
    """
    mounts = [name for name in names if name in MOUNT_PARAMETERS]
    if mounts:
        verb = "designs" if len(mounts) == 1 else "design"
        raise InvalidInputError(
            f"{where}{', '.join(mounts)} {verb} the foot mounts, which the device's fit to the "
            "subject sets (they go where its strips hang on the trial's first frame): design "
            "them with the fitting's points as they are, device_fit = \"none\"")


__all__ = ["GEOMETRIC", "KINDS", "MOUNT_PARAMETERS", "STENCIL", "DesignSpace", "Kind",
           "refuse_designed_mounts", "space_of"]
