"""Human and exoskeleton in one Pinocchio model: interfaces, spring elements, strings.

A device is a URDF with its spring rates (:mod:`pinprbm.exo.urdf`: the rigid parts, the
compliant interface, every spring element as a PRBM chain) and a fitting that says how it is
worn (:mod:`pinprbm.exo.fitting`: the human frame it hangs from, the beam tips held at the
human's feet, the strings to the gloves, the hardware on the feet). The bundled device is
``robots/exoskeleton.urdf`` with ``robots/exoskeleton_fitting.json``; another number of
pieces, layout or spring rate of it is written anew by :mod:`pinprbm.exo.generate` (the one
description of it) rather than built in code. The device is appended to the human at its
frame; the points it holds and pulls become frames on the human. The human's joints come
first in q and v, so a human configuration is the head of the assembly's configuration.

Everything the exoskeleton's equilibrium needs is collected here: its free joints (all the
device's), its spring joints, the held tips (hard constraints or bushings) and the
tension-only strings.
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..beams.prbm import Prbm
from ..body.human import HumanModel
from ..errors import InvalidInputError, NotFoundError
from ..statics.constraints import Constraint, PointsTogether, StringConstraint
from ..statics.kinematics import Point
from ..statics.model_order import depth_first
from ..statics.potential import Bushing, PotentialTerm
from ..statics.springs import SpringJoint
from ..validation import instance, positive
from .fitting import Fitting, read_fitting
from .generate import (
    FITTING_NAME,
    URDF_NAME,
    Discretisation,
    urdf_text,
)
from .urdf import Device, read_device

SIDES = ("left", "right")
FOOT_MODES = ("hard", "bushing")
#: The discretisation's choices (:class:`~pinprbm.exo.generate.Discretisation`'s fields): the
#: bundled device's URDF is written anew for them.
DEVICE_OPTIONS = tuple(f.name for f in fields(Discretisation))


def robots_dir() -> Path:
    """Directory of the bundled exoskeleton's URDF and fitting shipped with pinprbm.

    Installed, the package ``pinprbm.robots`` beside this wing (pyproject.toml maps the
    repository's robots/ folder there); in a source checkout, installed in editable mode or
    not, that checkout's robots/ folder, so that the files read are always those beside the
    code that runs (an editable install's import hook points at whichever checkout was
    installed, not necessarily this one).
    """
    package = Path(__file__).resolve().parents[1]
    installed = package / "robots"
    return installed if installed.is_dir() else package.parent / "robots"


@dataclass(frozen=True, init=False)
class ExoskeletonOptions:
    """What a study may change of the exoskeleton, and how it is worn.

    Attributes:
        discretisation: The bundled device written anew for these choices (pieces, layout,
            rates, rest shape, back attachment: :class:`~pinprbm.exo.generate.Discretisation`,
            the one description of them), or None: the committed device (its own choices).
            A device of one's own (``Assembly(exoskeleton=...)``) takes none.
        string_rest_length: Strings' rest length [m], set by the actuation lever (None: the
            fitting's, just taut standing).
        foot_attachment: ``"hard"`` (a held tip: the multiplier is the force) or
            ``"bushing"`` (a stiff spring of `foot_stiffness`).
        foot_stiffness: Bushing rate of the held tips [N / m].
        interface_stiffness: Rates of spring joints by joint name, overriding the URDF's
            [N m/rad or N/m].
        strings: Include the strings to the gloves.
        beam_mass: Include the beams' mass (the PRBM pieces' links).

    The discretisation's fields given as keywords (``ExoskeletonOptions(lower_pieces=20)``)
    and read as attributes (``options.lower_pieces``) are deprecated names of
    ``discretisation=Discretisation(lower_pieces=20)`` and ``options.discretisation``, kept
    for one release.
    """

    discretisation: Discretisation | None
    string_rest_length: float | None
    foot_attachment: str
    foot_stiffness: float
    interface_stiffness: dict[str, float]
    strings: bool
    beam_mass: bool

    def __init__(self, discretisation: Discretisation | None = None,
                 string_rest_length: float | None = None, foot_attachment: str = "hard",
                 foot_stiffness: float = 1e5, interface_stiffness: dict | None = None,
                 strings: bool = True, beam_mass: bool = True, **device_choices):
        set_field = object.__setattr__  # a frozen dataclass: stored through object's
        unknown = sorted(set(device_choices) - set(DEVICE_OPTIONS))
        if unknown:
            raise TypeError(f"ExoskeletonOptions got unexpected keywords {', '.join(unknown)}")
        given = {k: v for k, v in device_choices.items() if v is not None}
        if given:
            warnings.warn(f"ExoskeletonOptions({', '.join(given)}=...) is deprecated: give "
                          "discretisation=Discretisation(...)", DeprecationWarning, stacklevel=2)
            discretisation = replace(discretisation or Discretisation(), **given)
        if discretisation is not None:
            instance("discretisation", discretisation, Discretisation)
        set_field(self, "discretisation", discretisation)
        if string_rest_length is not None:
            string_rest_length = positive("string_rest_length", string_rest_length, "m")
        set_field(self, "string_rest_length", string_rest_length)
        if foot_attachment not in FOOT_MODES:
            raise InvalidInputError(
                f"unknown foot attachment '{foot_attachment}'; known: {', '.join(FOOT_MODES)}")
        set_field(self, "foot_attachment", foot_attachment)
        set_field(self, "foot_stiffness", positive("foot stiffness", foot_stiffness, "N/m"))
        interface_stiffness = {} if interface_stiffness is None else interface_stiffness
        instance("interface_stiffness", interface_stiffness, dict)
        for joint, rate in interface_stiffness.items():
            positive(f"interface stiffness of {joint!r}", rate, "N m/rad or N/m")
        set_field(self, "interface_stiffness", interface_stiffness)
        set_field(self, "strings", instance("strings", strings, bool))
        set_field(self, "beam_mass", instance("beam_mass", beam_mass, bool))

    def with_changes(self, **changes) -> ExoskeletonOptions:
        """Copy with some parameters changed (a discretisation's field changes it)."""
        device = {k: changes.pop(k) for k in list(changes) if k in DEVICE_OPTIONS}
        if device:
            changes["discretisation"] = replace(self.discretisation or Discretisation(),
                                                **device)
        return replace(self, **changes)

    def changed_device(self) -> dict[str, object]:
        """The discretisation's choices that differ from the committed device's, by name."""
        if self.discretisation is None:
            return {}
        default = Discretisation()
        return {name: getattr(self.discretisation, name) for name in DEVICE_OPTIONS
                if getattr(self.discretisation, name) != getattr(default, name)}


def _deprecated_choice(name: str):
    """A read of a discretisation's field through its old attribute name (one release)."""
    def read(self):
        warnings.warn(f"ExoskeletonOptions.{name} is deprecated: read "
                      f"options.discretisation.{name}", DeprecationWarning, stacklevel=2)
        return None if self.discretisation is None else getattr(self.discretisation, name)
    return property(read)


for _name in DEVICE_OPTIONS:
    setattr(ExoskeletonOptions, _name, _deprecated_choice(_name))


@dataclass
class Interface:
    """Where the exoskeleton acts on the human.

    Attributes:
        name: ``"pelvis"``, ``"left_foot"``, ``"right_foot"``, ``"left_glove"``, ...
        human_frame: Frame of the human segment that receives the wrench.
        point: The point of application on that segment.
    """

    name: str
    human_frame: str
    point: Point


def bundled_device(options: ExoskeletonOptions | None = None) -> Device:
    """The bundled device: the committed URDF, or one written for the options' changes."""
    options = options or ExoskeletonOptions()
    return _read_bundled(options.discretisation if options.changed_device() else None)


@functools.lru_cache(maxsize=8)
def _read_bundled(choice: Discretisation | None) -> Device:
    """One read per discretisation and process (the assembly copies what it changes)."""
    if choice is None:
        return read_device(robots_dir() / URDF_NAME)
    return read_device(f"the bundled device ({choice})", urdf_text(choice))


class Assembly:
    """One Pinocchio model of the human wearing an exoskeleton.

    Args:
        human: The human model (possibly scaled to a subject).
        options: Design changes of the bundled device and how it is worn.
        exoskeleton: A device of one's own: its URDF, with its spring rates (default: the
            bundled device).
        fitting: Its fitting, a file or a read :class:`~pinprbm.exo.fitting.Fitting` (default:
            ``exoskeleton_fitting.json`` beside the URDF, else the bundled device's fitting).

    Raises:
        InvalidInputError: A device file that does not parse or lacks a spring rate, a beam
            chain with a gap, a fitting of the wrong form, or options that change the bundled
            device given with another one.
        NotFoundError: A fitting that names a frame or joint the models do not have (the
            message lists those that exist).
    """

    def __init__(
        self,
        human: HumanModel,
        options: ExoskeletonOptions | None = None,
        exoskeleton: str | Path | None = None,
        fitting: str | Path | Fitting | None = None,
    ):
        self.options = options or ExoskeletonOptions()
        self.human = human
        if exoskeleton is None:
            device = bundled_device(self.options)
        else:
            changed = self.options.changed_device()
            if changed:
                raise InvalidInputError(
                    f"{', '.join(changed)} change the bundled exoskeleton (its URDF is written "
                    f"anew for them), not {exoskeleton}: give a URDF with the pieces and rates "
                    "you want (`pinprbm urdf` writes the bundled one for any)"
                )
            device = read_device(exoskeleton)
        self.device = device
        self.fitting: Fitting = (fitting if isinstance(fitting, Fitting)
                                 else read_fitting(fitting_path(exoskeleton, fitting)))
        self._append(device)
        self.human_nq = human.model.nq
        self.human_nv = human.model.nv
        self.springs: list[SpringJoint] = self._springs(device)
        self.beams: dict[str, Prbm] = dict(device.beams)
        self.interfaces: list[Interface] = [self._root_interface()]
        self.terms: list[PotentialTerm] = []
        self.constraints: list[Constraint] = []
        self.string_interfaces: dict[str, str] = {}  # string -> glove interface
        self._hold_tips()
        if self.options.strings:
            self._add_strings()
        self._add_hardware()
        # The device hangs from a human joint with later joints (those after it in the
        # human's tree): Pinocchio's tree algorithms need depth-first order again.
        if self.visual_model is not None:
            self.model, self.visual_model = depth_first(self.model, self.visual_model)
        else:
            self.model = depth_first(self.model)
        device_joints = set(list(device.model.names)[1:])
        self.free_joints = tuple(n for n in list(self.model.names)[1:] if n in device_joints)

    # -- building -------------------------------------------------------------------------

    def _append(self, device: Device) -> None:
        """Append the device to the human at the fitting's frame."""
        bad = [name for name in list(device.model.names)[1:] if not name.startswith("exo_")]
        if bad:
            raise InvalidInputError(
                f"{device.source}: the exoskeleton's joint names must start with 'exo_' (to "
                f"stay apart from the human's), not {', '.join(bad[:5])}"
            )
        model = device.model
        if not self.options.beam_mass:
            model = model.copy()
            for beam in device.beams.values():
                for joint in beam.joints:
                    model.inertias[model.getJointId(joint)] = pin.Inertia.Zero()
        human = self.human
        frame = _human_frame(human.model, self.fitting.worn_on, "worn_on.human_frame")
        xyz, rpy = self.fitting.placement
        placement = pin.SE3(pin.rpy.rpyToMatrix(np.array(rpy)), np.array(xyz))
        if human.visual_model is not None:
            self.model, self.visual_model = pin.appendModel(
                human.model, model, human.visual_model, device.visual_model, frame, placement
            )
        else:
            self.model = pin.appendModel(human.model, model, frame, placement)
            self.visual_model = None
        self.model.name = "human_with_exoskeleton"

    def _springs(self, device: Device) -> list[SpringJoint]:
        """The device's springs, with the options' rates by joint name."""
        overrides = dict(self.options.interface_stiffness)
        springs = [SpringJoint(s.joint, float(overrides.pop(s.joint, s.stiffness)), s.rest)
                   for s in device.springs]
        if overrides:
            raise NotFoundError("spring joint", next(iter(overrides)),
                                [s.joint for s in device.springs], where=device.source)
        return springs

    def _device_frame(self, name: str, field_name: str) -> str:
        """`name` if it is a frame of the device, else NotFoundError listing its frames."""
        if not self.device.model.existFrame(name):
            known = [f.name for f in self.device.model.frames if f.name != "universe"]
            raise NotFoundError("device frame", name, known,
                                where=f"{self.device.source} (fitting {field_name})")
        return name

    def _add_human_point(self, name: str, human_frame: str, point, field_name: str) -> Point:
        frame = _human_frame(self.model, human_frame, field_name)
        parent = self.model.frames[frame]
        placement = parent.placement * pin.SE3(np.eye(3), np.array(point, dtype=float))
        self.model.addFrame(pin.Frame(name, parent.parentJoint, frame, placement,
                                      pin.FrameType.OP_FRAME))
        return Point(name)

    def _ends(self, link, frame_name: str, where: str) -> tuple[Point, Point]:
        """The device's end of a held tip or string, and its new point on the human."""
        device_end = Point(self._device_frame(link.device_frame, f"{where}.device_frame"))
        return device_end, self._add_human_point(frame_name, link.human_frame, link.point,
                                                 f"{where}.human_frame")

    def _hold_tips(self) -> None:
        for i, held in enumerate(self.fitting.held_tips):
            tip, point = self._ends(held, f"exo_{held.name}_attachment", f"held_tips[{i}]")
            if self.options.foot_attachment == "hard":
                self.constraints.append(PointsTogether(tip, point, name=held.name))
            else:
                self.terms.append(Bushing(tip, point, self.options.foot_stiffness,
                                          name=held.name))
            self.interfaces.append(Interface(held.name, held.human_frame, point))

    def _add_strings(self) -> None:
        for i, string in enumerate(self.fitting.strings):
            top, glove = self._ends(string, f"exo_{string.glove}", f"strings[{i}]")
            rest = self.options.string_rest_length or string.rest_length
            self.constraints.append(StringConstraint(top, glove, rest, name=string.name))
            self.string_interfaces[string.name] = string.glove
            self.interfaces.append(Interface(string.glove, string.human_frame, glove))

    def _add_hardware(self) -> None:
        """Add the hardware on the human's segments as small spheres [kg, m]."""
        for i, hardware in enumerate(self.fitting.hardware):
            frame = self.model.frames[_human_frame(self.model, hardware.human_frame,
                                                   f"hardware[{i}].human_frame")]
            centre = frame.placement * pin.SE3(np.eye(3), np.array(hardware.com))
            self.model.appendBodyToJoint(frame.parentJoint,
                                         pin.Inertia.FromSphere(hardware.mass, 0.03), centre)

    def _root_interface(self) -> Interface:
        """The interface through the root joints: its point is the first joint's origin."""
        joints = self.fitting.interface_joints
        device = self.device.model
        for joint in joints:
            if not device.existJointName(joint):
                raise NotFoundError("joint", joint, list(device.names)[1:],
                                    where=f"{self.device.source} (fitting interface.joints)")
        chain = [device.names[device.parents[device.getJointId(j)]] for j in joints]
        if len(joints) != 6 or chain != ["universe", *joints[:-1]] or not _span_six(device,
                                                                                  joints):
            raise InvalidInputError(
                f"fitting {self.fitting.source}: interface.joints must be six joints in series "
                f"from the device's root link, each hanging from the one before, whose axes "
                f"span the six directions of a rigid motion (the bundled device: three sliding, "
                f"three turning): their springs carry the device's whole load onto the human; "
                f"got {', '.join(joints)}"
            )
        root = self.model.getJointId(joints[0])
        self.model.addFrame(pin.Frame(f"exo_{self.fitting.interface}_interface_point",
                                      self.model.parents[root], self.model.jointPlacements[root],
                                      pin.FrameType.OP_FRAME))
        return Interface(self.fitting.interface, self.fitting.worn_on,
                         Point(f"exo_{self.fitting.interface}_interface_point"))

    # -- configurations -------------------------------------------------------------------

    @property
    def interface_joints(self) -> tuple[str, ...]:
        """The joints, root first, through which the device hangs from the human."""
        return self.fitting.interface_joints

    @property
    def held_beams(self) -> tuple[str, ...]:
        """The beams whose tips are held at the human (the lower springs of the bundled one)."""
        tips = {held.device_frame for held in self.fitting.held_tips}
        return tuple(name for name, beam in self.beams.items() if beam.tip_frame in tips)

    @functools.cached_property
    def spring_joints_q(self) -> np.ndarray:
        """Configuration indices of every joint of the device's springs (its PRBM beams)."""
        model = self.model
        return np.array([model.joints[model.getJointId(joint)].idx_q
                         for beam in self.beams.values() for joint in beam.joints], dtype=int)

    def largest_spring_angle_deg(self, q: np.ndarray) -> float:
        """The largest |angle| [deg] of the joints of the device's springs at `q`.

        Past :data:`~pinprbm.beams.shape_checks.COARSE_JOINT_DEG` their pieces follow the bend
        coarsely.
        """
        return float(np.degrees(np.abs(q[self.spring_joints_q]).max(initial=0.0)))

    def configuration(self, q_human: np.ndarray, q_exo: np.ndarray | None = None) -> np.ndarray:
        """Assembly configuration from the human's (and optionally the exoskeleton's) part.

        Raises:
            InvalidInputError: `q_human` does not fit the human model.
        """
        q_human = np.asarray(q_human, dtype=float).reshape(-1)
        if q_human.size != self.human_nq or not np.all(np.isfinite(q_human)):
            raise InvalidInputError(
                f"human configuration must have {self.human_nq} finite values, "
                f"got {q_human.size}"
            )
        q = pin.neutral(self.model)
        q[: self.human_nq] = q_human
        if q_exo is not None:
            q[self.human_nq :] = q_exo
        return q

    def mass(self) -> float:
        """Mass [kg] the exoskeleton adds: rigid parts, beams and the hardware on the human."""
        return float(sum(i.mass for i in self.model.inertias)
                     - sum(i.mass for i in self.human.model.inertias))


def fitting_path(exoskeleton: str | Path | None, fitting: str | Path | None) -> Path:
    """The fitting a device is worn with: given, else the one beside its URDF, else the bundled.

    The URDF's neighbour is ``exoskeleton_fitting.json`` in its folder.
    """
    if fitting is not None:
        return Path(fitting)
    if exoskeleton is not None:
        beside = Path(exoskeleton).with_name(FITTING_NAME)
        if beside.is_file():
            return beside
    return robots_dir() / FITTING_NAME


def _span_six(device: pin.Model, joints: tuple[str, ...]) -> bool:
    """Whether serial joints' axes span the six directions of a rigid motion (zero pose).

    From the joints' own placements and motion subspaces, without a Data of the whole device
    (whose size grows as nv^3 in Pinocchio, pinocchio#2949).
    """
    placement, axes = pin.SE3.Identity(), []
    for name in joints:
        joint = device.joints[device.getJointId(name)]
        placement = placement * device.jointPlacements[joint.id]  # q = 0: joint at rest
        data = joint.createData()
        joint.calc(data, np.zeros(joint.nq))
        axes.append((placement, np.asarray(data.S).reshape(6)))
    last = axes[-1][0]
    columns = [(last.actInv(where)).action @ axis for where, axis in axes]
    return np.linalg.matrix_rank(np.column_stack(columns), tol=1e-9) == 6


def _human_frame(model: pin.Model, name: str, field_name: str) -> int:
    if not model.existFrame(name):
        known = [frame.name for frame in model.frames if not frame.name.startswith("exo_")]
        raise NotFoundError("human frame", name, known, where=f"the human model (fitting "
                            f"{field_name})")
    return model.getFrameId(name)
