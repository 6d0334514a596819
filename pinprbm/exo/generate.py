"""The bundled exoskeleton's files, written from its design for any discretisation.

:func:`urdf_text` writes the whole device as one URDF: the rigid parts, the compliant pelvis
interface, the lower springs' sideways joints, and each spring element as a PRBM chain (joints,
links with the strip's mass and inertia, visuals, node and tip frames; names of
:class:`~pinprbm.beams.prbm.PrbmNames`). Every compliant joint carries its rate in Gazebo's
URDF extension, which Gazebo, SDFormat and Drake read and other URDF readers (Pinocchio's
among them) ignore::

    <gazebo reference="exo_left_lower_prbm_03">
      <springStiffness>91.673247</springStiffness>   <!-- N m/rad, or N/m if prismatic -->
      <springReference>0.05359655</springReference>  <!-- rad or m: the rest angle -->
    </gazebo>

The lower springs' rest angles pre-form them so that the device is unloaded in the standing
posture (:mod:`.rest_shape`; ``rest_shape="straight"``: all 0, flat strips).

:func:`fitting` writes what a tree cannot hold: how the device is worn on the human (see
:mod:`pinprbm.exo.fitting`). ``pinprbm urdf`` writes both files; ``robots/exoskeleton.urdf``
and ``robots/exoskeleton_fitting.json`` are its default output (a test keeps them equal). The
output is deterministic: numbers to 10 significant digits, nothing from the date, the platform or a
library's version.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..beams.prbm import LAYOUTS, ChainGeometry, PrbmNames
from ..errors import InvalidInputError
from ..validation import positive, positive_integer
from .design import DEG, HUMAN, PARAMS, SIDES, derived, lower_root, mirror
from .rest_shape import GRAVITY, unloaded_rest_angles

#: PRBM pieces of each spring of the device, at most: what ``pinprbm exo`` solves in well under
#: a minute on a 2-core machine (its time grows as N^2.4 to N^3; figures in docs/performance.md,
#: benchmarks/exoskeleton.py); 40 pieces are accurate enough (README).
MAX_DEVICE_PIECES = 500
#: Rates per 80 mm piece [N m/deg] a spring element may have. Softer, a strip of the study's
#: (24 x 4 mm fibreglass, 0.15 kg over 0.8 m) cannot hold out its own weight: held level, its
#: tip would turn by w L^3 / (6 EI) = 3.3 rad by the linear estimate; it hangs like a rope.
#: Stiffer is no spring: a solid steel bar 20 mm square is 580 N m/deg per 80 mm. Both are
#: written to the URDF's 10 digits without loss (the study's rate: 1.6).
PIECE_STIFFNESS_RANGE = (0.01, 500.0)
PIECE_STIFFNESS_REASON = ("softer, a strip cannot hold out its own weight; stiffer, it is a "
                          "solid bar, not a spring")
SIGNIFICANT = 10  # significant digits of every number written
TINY = 1e-12  # smaller magnitudes are written as 0 (round-off of the geometry)
URDF_NAME = "exoskeleton.urdf"
FITTING_NAME = "exoskeleton_fitting.json"
FAMILIES = ("lower", "upper")
#: The lower springs' rest shapes: unloaded in standing (:mod:`.rest_shape`), or straight.
REST_SHAPES = ("standing", "straight")
#: The back attachment's pad on the pelvis: the stiff bushing, or the compliant pad.
BACK_ATTACHMENTS = ("rigid", "compliant")
#: Where the lower springs' root mount may be, x and y in the pelvis frame [m]: a box of
#: 0.35 x 0.35 m about the hip joints' axis (x 0.023, y -0.1), from behind the back
#: attachment to beyond the hips (assumption: a clamp on the plate or on an arm from it).
LOWER_ROOT_BOX = ((-0.25, 0.10), (-0.30, 0.05))
#: The lower springs' free lengths allowed [m] (the strip must also reach the foot point
#: standing, :mod:`.rest_shape`, which the bundled mounts put 0.58 m away).
LOWER_LENGTH_RANGE = (0.3, 2.0)

# The interface chain: (suffix, type, axis); the sagittal rotation (about pelvis Z) first, so
# that the frontal and transverse axes turn with the back attachment.
INTERFACE_JOINTS = (
    ("tx", "prismatic", (1.0, 0.0, 0.0)),
    ("ty", "prismatic", (0.0, 1.0, 0.0)),
    ("tz", "prismatic", (0.0, 0.0, 1.0)),
    ("sagittal", "revolute", (0.0, 0.0, 1.0)),
    ("frontal", "revolute", (1.0, 0.0, 0.0)),
    ("transverse", "revolute", (0.0, 1.0, 0.0)),
)


@dataclass(frozen=True)
class Discretisation:
    """The choices a study may make of the bundled device (defaults: the design's).

    Attributes:
        lower_pieces: PRBM pieces of each lower spring element.
        upper_pieces: PRBM pieces of each upper spring element.
        layout: PRBM layout, ``"mid"`` or ``"end"``.
        lower_stiffness_nm_per_deg: Lower springs' rate per 80 mm piece [N m / deg].
        upper_stiffness_nm_per_deg: Upper springs' rate per 80 mm piece [N m / deg].
        rest_shape: The lower springs' rest shape, one of :data:`REST_SHAPES`.
        back_attachment: The pelvis pad's translations, one of :data:`BACK_ATTACHMENTS`.
        lower_root_x, lower_root_y: The lower springs' root mount (their sideways joints) in
            the pelvis frame [m], within :data:`LOWER_ROOT_BOX`; the rest shape is fitted
            for it (the strip pre-formed for its geometry).
        lower_length: The lower springs' free length [m], within
            :data:`LOWER_LENGTH_RANGE` (its pieces' rate EI N / L, its rest shape fitted).
    """

    lower_pieces: int = PARAMS["lower_default_pieces"]
    upper_pieces: int = PARAMS["upper_default_pieces"]
    layout: str = PARAMS["layout"]
    lower_stiffness_nm_per_deg: float = PARAMS["piece_stiffness_nm_per_deg"]
    upper_stiffness_nm_per_deg: float = PARAMS["upper_piece_stiffness_nm_per_deg"]
    rest_shape: str = PARAMS["lower_rest_shape"]
    back_attachment: str = "rigid"
    lower_root_x: float = lower_root()[0]
    lower_root_y: float = lower_root()[1]
    lower_length: float = PARAMS["lower_length"]

    def __post_init__(self):
        for family in FAMILIES:
            name = f"{family}_pieces"
            object.__setattr__(self, name, piece_count(name, getattr(self, name)))
            name = f"{family}_stiffness_nm_per_deg"
            object.__setattr__(self, name, piece_stiffness(name, getattr(self, name)))
        if self.layout not in LAYOUTS:
            raise InvalidInputError(
                f"unknown PRBM layout {self.layout!r}; known layouts: {', '.join(LAYOUTS)}"
            )
        known_choice("rest_shape", self.rest_shape, REST_SHAPES)
        if self.rest_shape == "standing" and self.lower_pieces < 2:
            raise InvalidInputError(
                "a lower spring of 1 piece cannot be shaped to reach the foot point unloaded "
                "(its tip moves on a curve, not over the plane): give 2 pieces or more, or the "
                "straight rest shape"
            )
        known_choice("back_attachment", self.back_attachment, BACK_ATTACHMENTS)
        for axis, (low, high) in zip("xy", LOWER_ROOT_BOX, strict=True):
            value = getattr(self, f"lower_root_{axis}")
            if not low <= value <= high:  # NaN fails too
                raise InvalidInputError(
                    f"lower_root_{axis} {value!r} m puts the lower springs' root mount outside "
                    f"its box ({low:g} to {high:g} m in the pelvis frame, about the hip joints' "
                    "axis): give a value within it")
        low, high = LOWER_LENGTH_RANGE
        if not low <= self.lower_length <= high:
            raise InvalidInputError(
                f"lower_length {self.lower_length!r} m is outside {low:g} to {high:g} m: give "
                "a free length within it (a shorter strip cannot reach the foot)")


def known_choice(name: str, value, known: tuple[str, ...]) -> str:
    """`value` if it is one of `known`.

    Raises:
        InvalidInputError: Naming `name` and the known values.
    """
    if value not in known:
        raise InvalidInputError(f"unknown {name} {value!r}; known: {', '.join(known)}")
    return value


def piece_count(name: str, value) -> int:
    """`value` as a spring's piece count: a whole number in 1..:data:`MAX_DEVICE_PIECES`.

    Raises:
        InvalidInputError: Naming `name`, the limit and why.
    """
    value = positive_integer(name, value)
    if value > MAX_DEVICE_PIECES:
        raise InvalidInputError(
            f"{name} = {value} is more than {MAX_DEVICE_PIECES} pieces per spring, which is "
            f"refused: the exoskeleton's solve takes about 10 s at {MAX_DEVICE_PIECES} and over "
            "a minute at 1000 (and 40 pieces put a beam within 0.05 % of the exact elastica)"
        )
    return value


def piece_stiffness(name: str, value) -> float:
    """`value` as a spring's rate per 80 mm piece [N m/deg], within :data:`PIECE_STIFFNESS_RANGE`.

    Raises:
        InvalidInputError: Naming `name`, the range and why.
    """
    value = positive(name, value, "N m/deg")
    low, high = PIECE_STIFFNESS_RANGE
    if not low <= value <= high:
        raise InvalidInputError(
            f"{name} must be {low:g} to {high:g} [N m/deg] per 80 mm piece, got {value:g}: "
            f"{PIECE_STIFFNESS_REASON} (the study's: {PARAMS['piece_stiffness_nm_per_deg']:g})"
        )
    return value


def _rounded(x: float) -> float:
    """`x` at the output's precision: 10 significant digits, round-off below 1e-12 dropped."""
    if abs(x) < TINY:
        return 0.0
    return float(f"{x:.{SIGNIFICANT}g}")


def _num(x: float) -> str:
    """A number at the output's precision, the shortest text that reads back as it."""
    r = _rounded(x)
    return str(int(r)) if r.is_integer() else repr(r)


def _vec(v) -> str:
    """A vector for a URDF attribute."""
    return " ".join(_num(x) for x in v)


def _round(obj):
    """Every float of a nested structure at the output's precision."""
    if isinstance(obj, float):
        return _rounded(obj)
    if isinstance(obj, dict):
        return {k: _round(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_round(v) for v in obj]
    return obj


def _box_inertia(mass: float, size) -> tuple[float, float, float]:
    """Principal moments of inertia of a solid box [kg m^2]."""
    x, y, z = size
    return (mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12)


def _inertial(mass: float, com, size) -> list[str]:
    """The lines of a box-like <inertial> element."""
    ixx, iyy, izz = _box_inertia(mass, size)
    return [
        "    <inertial>",
        f'      <origin xyz="{_vec(com)}" rpy="0 0 0"/>',
        f'      <mass value="{_num(mass)}"/>',
        f'      <inertia ixx="{_num(ixx)}" ixy="0" ixz="0" iyy="{_num(iyy)}" iyz="0" '
        f'izz="{_num(izz)}"/>',
        "    </inertial>",
    ]


def _box_visual(centre, size) -> list[str]:
    """The lines of a box <visual> element in the exoskeleton's colour."""
    return [
        "    <visual>",
        f'      <origin xyz="{_vec(centre)}" rpy="0 0 0"/>',
        f'      <geometry><box size="{_vec(size)}"/></geometry>',
        '      <material name="exo_orange"/>',
        "    </visual>",
    ]


def _cylinder_visual(centre, rpy, radius: float, length: float) -> list[str]:
    """The lines of a cylinder <visual> element in the exoskeleton's colour."""
    return [
        "    <visual>",
        f'      <origin xyz="{_vec(centre)}" rpy="{_vec(rpy)}"/>',
        f'      <geometry><cylinder radius="{_num(radius)}" length="{_num(length)}"/></geometry>',
        '      <material name="exo_orange"/>',
        "    </visual>",
    ]


def _link(name: str, body: list[str] = ()) -> list[str]:
    """The lines of a <link> (empty: a frame only)."""
    return [f'  <link name="{name}">', *body, "  </link>"] if body else [f'  <link name="{name}"/>']


def _joint(name: str, kind: str, parent: str, child: str, xyz=(0.0, 0.0, 0.0),
           rpy=(0.0, 0.0, 0.0), axis=None, limit: float | None = None) -> list[str]:
    """The lines of a <joint> element."""
    lines = [
        f'  <joint name="{name}" type="{kind}">',
        f'    <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>',
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
    ]
    if axis is not None:
        lines.append(f'    <axis xyz="{_vec(axis)}"/>')
    if limit is not None:
        lines.append(f'    <limit lower="{_num(-limit)}" upper="{_num(limit)}" '
                     'effort="1000" velocity="10"/>')
    return [*lines, "  </joint>"]


def _spring(joint: str, stiffness: float, source: str, rest: float = 0.0) -> list[str]:
    """The lines of a joint's spring: Gazebo's URDF extension, SI units."""
    return [
        f'  <gazebo reference="{joint}">  <!-- {source} -->',
        f"    <springStiffness>{_num(stiffness)}</springStiffness>",
        f"    <springReference>{_num(rest)}</springReference>",
        "  </gazebo>",
    ]


def _beam_rate(choice: Discretisation, family: str) -> float:
    """Spring rate of one piece [N m / rad]: EI N / L, EI = (rate per 80 mm) x 0.08 m."""
    ei = getattr(choice, f"{family}_stiffness_nm_per_deg") / DEG * PARAMS["piece_stiffness_length"]
    return ei * getattr(choice, f"{family}_pieces") / _length(choice, family)


def _length(choice: Discretisation, family: str) -> float:
    """A family's free length [m]: the lower one is a choice, the upper one the design's."""
    return choice.lower_length if family == "lower" else PARAMS["upper_length"]


def _beam_rate_source(choice: Discretisation, family: str) -> str:
    """Where a beam's rate comes from, for the URDF's comment."""
    chosen = getattr(choice, f"{family}_stiffness_nm_per_deg")
    default = getattr(Discretisation(), f"{family}_stiffness_nm_per_deg")
    origin = ("study" if family == "lower" else "assumption: the lower springs' strip"
              ) if chosen == default else "chosen"
    return f"{origin}: {chosen:g} N m/deg per 80 mm piece, times 80 mm N / L"


def _prbm_chain(beam: str, mount: str, geometry: ChainGeometry, rate: float, source: str,
                rest: list[float]) -> list[str]:
    """A spring element as a PRBM chain from its mount link (clamp, +X the clamp tangent)."""
    length, pieces = geometry.length, geometry.springs.size
    names = PrbmNames(beam, pieces)
    mass_per_length = PARAMS["beam_density"] * PARAMS["beam_width"] * PARAMS["beam_thickness"]
    section = (PARAMS["beam_thickness"], PARAMS["beam_width"])  # in the bending plane, across
    lines: list[str] = []
    carriers = [mount]  # the link of each stretch (stretch 0: the clamp when it is empty)
    for index in range(pieces + 1):
        start, end = geometry.stretch(index)
        size = (end - start, *section)
        body = [*_inertial(mass_per_length * size[0], (size[0] / 2, 0.0, 0.0), size),
                *_box_visual((size[0] / 2, 0.0, 0.0), size)] if size[0] > 1e-12 else []
        if index == 0:
            if body:
                lines += _joint(f"{names.piece(0)}_joint", "fixed", mount, names.piece(0))
                lines += _link(names.piece(0), body)
                carriers[0] = names.piece(0)
            continue
        previous = geometry.stretch(index - 1)[0]  # where the parent link's frame is
        lines += _joint(names.joint(index), "revolute", carriers[index - 1], names.piece(index),
                        (start - previous, 0.0, 0.0), axis=(0.0, 0.0, 1.0),
                        limit=PARAMS["prbm_limit"])
        lines += _spring(names.joint(index), rate, source, rest[index - 1])
        lines += _link(names.piece(index), body)
        carriers.append(names.piece(index))
    points = [(names.node(k), s) for k, s in enumerate(geometry.nodes())]
    for frame, s in [*points, (names.tip, length)]:
        index, offset = geometry.carrier(s)
        lines += _joint(f"{frame}_joint", "fixed", carriers[index], frame, (offset, 0.0, 0.0))
        lines += _link(frame)
    return lines


def _standing_rest(geometry: ChainGeometry, rate: float, d: dict, side: str) -> list[float]:
    """Rest angles [rad] of a lower spring unloaded in standing (:mod:`.rest_shape`).

    The foot point and gravity (pelvis -Y in the neutral posture) in the spring's mount frame.
    """
    yaw = d["lower_mount_yaw"]
    axes = np.array([[math.cos(yaw), math.sin(yaw)], [-math.sin(yaw), math.cos(yaw)]])  # X, Y
    reach = np.subtract(d[side]["foot_point_in_pelvis"], d[side]["lower_mount"])[:2]
    gravity = axes @ np.array([0.0, -GRAVITY])
    return [float(a) for a in unloaded_rest_angles(geometry, axes @ reach, rate,
                                                   d["mass_per_length"], gravity)]


def _offset(point, origin) -> tuple[float, float, float]:
    """`point` - `origin` for 3-vectors."""
    return tuple(float(a - b) for a, b in zip(point, origin, strict=True))


def _interface(d: dict, back_attachment: str) -> list[str]:
    """The compliant pelvis interface: six joints in series, massless links between."""
    p = PARAMS
    lines, parent = [], "exo_root"
    for i, (suffix, kind, axis) in enumerate(INTERFACE_JOINTS):
        last = i == len(INTERFACE_JOINTS) - 1
        child = "exo_back_attachment" if last else f"exo_pelvis_interface_{suffix}_link"
        limit = p["prismatic_limit"] if kind == "prismatic" else p["revolute_limit"]
        joint = f"exo_pelvis_interface_{suffix}"
        lines += _joint(joint, kind, parent, child, d["interface_point"] if i == 0 else
                        (0.0, 0.0, 0.0), axis=axis, limit=limit)
        lines += _spring(joint, *_interface_rate(suffix, kind, back_attachment))
        if not last:
            lines += _link(child)
        parent = child
    return lines


def _interface_rate(suffix: str, kind: str, back_attachment: str) -> tuple[float, str]:
    """Rate [N/m or N m/rad] and source of an interface joint."""
    p = PARAMS
    if kind == "prismatic" and back_attachment == "compliant":
        return (p["interface_compliant_translation_stiffness_n_per_m"],
                "Schiebl et al. 2025: compliant pad (N/m)")
    if kind == "prismatic":
        return p["interface_translation_stiffness_n_per_m"], "assumption: stiff bushing (N/m)"
    if suffix == "sagittal":
        return p["interface_sagittal_stiffness_nm_per_deg"] / DEG, "study: 3 N m/deg"
    return p["interface_rotation_stiffness_nm_per_deg"] / DEG, "assumption: stiff bushing"


def urdf_text(choice: Discretisation | None = None) -> str:
    """The whole device as a URDF document (deterministic text)."""
    choice = choice or Discretisation()
    p, d = PARAMS, derived((choice.lower_root_x, choice.lower_root_y))
    lines = [
        '<?xml version="1.0"?>',
        "<!-- Generated by `pinprbm urdf` (pinprbm.exo.generate): do not edit, regenerate. -->",
        "<!-- Passive lifting exoskeleton with fibreglass spring elements (Biomechanics 2024,",
        "     4(3):40, Figures 5/6): "
        f"lower springs {choice.lower_pieces} pieces, upper {choice.upper_pieces}, "
        f"{choice.layout} layout. Root link",
        "     exo_root = human middle_pelvis frame (X forward, Y up, Z right): append with an",
        "     identity placement. Spring rates: <gazebo> springStiffness, SI units. -->",
        '<robot name="exo_lifting_exoskeleton">',
        f'  <material name="exo_orange"><color rgba="{_vec(p["colour"])}"/></material>',
        *_link("exo_root"),
        *_interface(d, choice.back_attachment),
    ]
    size = p["back_attachment_size"]
    centre = (-size[0] / 2, 0.0, 0.0)
    lines += _link("exo_back_attachment", [*_inertial(p["back_attachment_mass"], centre, size),
                                           *_box_visual(centre, size)])
    clamp = p["clamp_size"]
    clamp_body = [*_inertial(p["clamp_mass"], (-clamp[0] / 2, 0.0, 0.0), clamp),
                  *_box_visual((-clamp[0] / 2, 0.0, 0.0), clamp)]
    for s in SIDES:
        hinge, joint = f"exo_{s}_lower_sideways_link", f"exo_{s}_lower_sideways"
        lines += _joint(joint, "revolute", "exo_back_attachment", hinge,
                        _offset(d[s]["lower_mount"], d["interface_point"]),
                        axis=(1.0, 0.0, 0.0),
                        limit=p["revolute_limit"])
        lines += _spring(joint, p["lower_sideways_stiffness_nm_per_deg"] / DEG,
                         f"{p['lower_sideways_stiffness_nm_per_deg']:g} N m/deg (the study's "
                         "model: 2; robots/README.md)")
        lines += _link(hinge, _cylinder_visual((0.0, 0.0, 0.0), (0.0, math.pi / 2, 0.0),
                                               0.012, 0.04))
        mount = f"exo_{s}_lower_spring_mount"
        lines += _joint(f"{mount}_joint", "fixed", hinge, mount,
                        rpy=(0.0, 0.0, d["lower_mount_yaw"]))
        lines += _link(mount, clamp_body)
    for s in SIDES:
        mount = f"exo_{s}_upper_spring_mount"
        lines += _joint(f"{mount}_joint", "fixed", "exo_back_attachment", mount,
                        mirror(p["upper_root_offset"], s), rpy=(0.0, 0.0, d["upper_mount_yaw"]))
        lines += _link(mount, clamp_body)
    lever = p["lever_size"]
    lines += _joint("exo_actuation_lever_joint", "fixed", "exo_back_attachment",
                    "exo_actuation_lever", p["lever_offset"])
    lines += _link("exo_actuation_lever", [*_inertial(p["lever_mass"], (0.0, 0.0, 0.0), lever),
                                           *_box_visual((0.0, 0.0, 0.0), lever)])
    for family in FAMILIES:
        geometry = ChainGeometry.of(_length(choice, family),
                                    getattr(choice, f"{family}_pieces"), choice.layout)
        rate = _beam_rate(choice, family)
        for s in SIDES:
            rest = (_standing_rest(geometry, rate, d, s)
                    if family == "lower" and choice.rest_shape == "standing"
                    else [0.0] * geometry.springs.size)
            lines += _prbm_chain(f"exo_{s}_{family}", f"exo_{s}_{family}_spring_mount",
                                 geometry, rate, _beam_rate_source(choice, family), rest)
    return "\n".join([*lines, "</robot>", ""])


def fitting() -> dict:
    """How the bundled device is worn (see :mod:`pinprbm.exo.fitting` for every field)."""
    p, d = PARAMS, derived()
    interface = [f"exo_pelvis_interface_{suffix}" for suffix, _, _ in INTERFACE_JOINTS]
    data = {
        "generated_by": "pinprbm urdf (pinprbm.exo.generate)",
        "device": URDF_NAME,
        "worn_on": {"human_frame": "middle_pelvis", "xyz_m": [0.0, 0.0, 0.0],
                    "rpy_rad": [0.0, 0.0, 0.0]},
        "interface": {"name": "pelvis", "joints": interface},
        "held_tips": [],
        "strings": [],
        "hardware": [],
        "leg_straps": [],
        "rigid_mass_kg": d["rigid_mass"],
        "standing_check": {},
    }
    for s in SIDES:
        ds = d[s]
        data["held_tips"].append({
            "name": f"{s}_foot", "device_frame": f"exo_{s}_lower_tip",
            "human_frame": f"{s}_foot", "point_m": ds["foot_point"],
            "note": f"bar {_num(p['foot_bar_height'])} m above the sole, behind the heel",
        })
        data["strings"].append({
            "name": f"{s}_string", "glove": f"{s}_glove", "device_frame": f"exo_{s}_upper_tip",
            "human_frame": f"{s}_hand", "point_m": p["glove_point"],
            "rest_length_m": ds["string_rest_length"],
            "lever_range_m": [ds["string_rest_length"] - p["lever_shorten_max"],
                              ds["string_rest_length"] + p["lever_release_max"]],
        })
        data["hardware"].append({
            "human_frame": f"{s}_foot", "mass_kg": p["foot_hardware_mass"],
            "com_m": (ds["foot_point"][0], HUMAN["sole_y"] + p["foot_bar_height"] / 2, 0.0),
            "note": "heel cup, bar and tip bearing",
        })
        data["leg_straps"].append({
            "modelled": False, "human_frame": f"{s}_upperleg",
            "point_m": mirror(p["thigh_strap_point"], s),
            "note": "the lower spring is held at the foot and bows clear of the leg",
        })
        data["standing_check"][s] = {
            "lower_mount_in_pelvis_m": ds["lower_mount"],
            "foot_point_in_pelvis_m": ds["foot_point_in_pelvis"],
            "chord_m": ds["chord"],
            "chord_over_length": ds["chord_ratio"],
            "lower_tangent_in_pelvis": d["lower_tangent"],
            "upper_mount_in_pelvis_m": ds["upper_mount"],
            "upper_tip_straight_in_pelvis_m": ds["upper_tip_straight"],
            "glove_in_pelvis_m": ds["glove_in_pelvis"],
            "string_distance_m": ds["string_distance"],
        }
    return _round(data)


def fitting_text() -> str:
    """The fitting as JSON text (2-space indent, insertion order, a final newline)."""
    return json.dumps(fitting(), indent=2) + "\n"


def write_device(directory: str | Path, choice: Discretisation | None = None) -> list[Path]:
    """Write the URDF and the fitting into `directory`, both or neither.

    Returns:
        The two paths written.

    Raises:
        InvalidInputError: The directory does not exist or a file cannot be written.
    """
    from ..atomic import OutputSet, check_output

    paths = [Path(directory) / URDF_NAME, Path(directory) / FITTING_NAME]
    check_output("--out", paths[0], (".urdf",))
    with OutputSet() as outputs:
        outputs.add(paths[0], urdf_text(choice))
        outputs.add(paths[1], fitting_text())
        outputs.commit()
    return paths
