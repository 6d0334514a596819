"""The bundled exoskeleton's design: one parametric description, every number with its source.

The passive lifting exoskeleton with flexible fibreglass spring elements of the reference
study (Biomechanics 2024, 4(3):40, Figures 5 and 6), sized to fit example-robot-data's
``human_description`` model. :mod:`pinprbm.exo.generate` writes its URDF and fitting from
these numbers; ``robots/README.md`` lists them in tables.

Sources: "study" (the reference study's figures and text), "human.urdf" (example-robot-data's
human_description, read off its joint origins or its meshes at the URDF's scale), or
"assumption:" with the reason. Coordinates: the device's root link ``exo_root`` is the human
pelvis frame (``middle_pelvis``: X forward, Y up, Z to the right). Lengths in m, masses in
kg, angles in rad unless a name says ``_deg``. Plain floats (no NumPy), so that the files
written do not depend on a library's version.
"""

from __future__ import annotations

import math

HUMAN = {
    # human.urdf: joint origins in the parent link frame (neutral posture = all angles zero).
    "hip_left": (0.023, -0.1, -0.082),  # human.urdf: left_hip_Z origin in middle_pelvis
    "hip_right": (0.023, -0.1, 0.082),  # human.urdf: right_hip_Z origin in middle_pelvis
    "knee": (0.0, -0.439, 0.0),  # human.urdf: *_knee_Z origin in *_upperleg
    "ankle": (0.0, -0.44, 0.0),  # human.urdf: *_ankle_Z origin in *_lowerleg
    "thoracic": (0.0, 0.223, 0.0),  # human.urdf: middle_thoracic_Z origin in middle_abdomen
    "clavicle": (0.0, 0.176, 0.0),  # human.urdf: *_clavicle_joint_X origin in middle_thorax
    "shoulder_left": (0.008, -0.075, -0.21),  # human.urdf: left_shoulder_Z in left_clavicle
    "shoulder_right": (0.008, -0.075, 0.21),  # human.urdf: right_shoulder_Z in right_clavicle
    "elbow": (0.0, -0.276, 0.0),  # human.urdf: *_elbow_Z origin in *_upperarm
    "wrist": (0.0, -0.287, 0.0),  # human.urdf: *_wrist_Z origin in *_lowerarm
    # human.urdf meshes (foot_mesh.STL x 0.0067, pelvis_mesh.STL at its visual scale/origin):
    "sole_y": -0.077,  # human.urdf: lowest point of the foot mesh, foot frame (ankle) coords
    "heel_x": -0.064,  # human.urdf: rearmost point of the heel, foot frame coords
    "pelvis_back_x": -0.129,  # human.urdf: rearmost point of the pelvis mesh (sacrum)
    # assumption from the pelvis mesh (posterior surface spans y -0.14..+0.05, hip joints at
    # y -0.1): the sacrum's back surface, where the back attachment's pad sits, at y -0.04.
    "sacrum_y": -0.04,
}

PARAMS = {
    # --- compliant pelvis interface (belt/pad between the pelvis and the back attachment) ---
    # assumption: the interface acts at the pelvis' back surface at sacrum height, where the
    # back attachment's pad sits; rotations of the interface are about this point.
    "interface_point": (HUMAN["pelvis_back_x"] - 0.001, HUMAN["sacrum_y"], 0.0),
    "interface_sagittal_stiffness_nm_per_deg": 3.0,  # study: pelvis interface, sagittal
    # assumption: stiff bushing. The study treats the other five directions as rigid; a
    # finite stiffness well above the compliant ones keeps the problem well conditioned
    # (100 N moves the attachment 5 mm; 50 N m turns it 1 deg). The rotational rates barely
    # change the loads; the translational one moves the L5/S1 relief by about 4 points over
    # 4e3..1e5 N/m (docs/uncertainty.md): measure it where it matters.
    "interface_translation_stiffness_n_per_m": 2.0e4,
    "interface_rotation_stiffness_nm_per_deg": 50.0,  # assumption: stiff bushing, see above
    # the compliant back attachment (ExoskeletonOptions.back_attachment = "compliant"): the
    # pad's three translations as soft as a measured physical human-exoskeleton interface,
    # 3 N/mm: Schiebl et al. 2025 (Sensors 25(15):4605), median 2.1 to 4.5 N/mm by direction
    # at an upper-arm cuff (assumption: a pelvis pad per direction like an arm cuff, the
    # study's real device's attachment bending as the study says its forces show). Its
    # rotations keep the rates above.
    "interface_compliant_translation_stiffness_n_per_m": 3.0e3,
    "prismatic_limit": 0.1,  # assumption: wide limits, never active in a lift
    "revolute_limit": 1.0,  # assumption: wide limits (rad), never active in a lift
    # --- back attachment (rigid) ---
    "back_attachment_mass": 1.5,  # study: back attachment about 1.5 kg
    # assumption: a plate 40 mm deep, 200 mm high, 240 mm wide (proportions of Figures 5/6:
    # it spans the sacrum and carries the four spring roots at its corners).
    "back_attachment_size": (0.04, 0.20, 0.24),
    # --- lower spring elements (left/right), fibreglass beams ---
    "lower_length": 0.8,  # study: 0.8 m free length
    "beam_width": 0.024,  # study: 24 mm
    "beam_thickness": 0.004,  # study: 4 mm
    # assumption: fibreglass (glass/epoxy) density 1900 kg/m^3; 1900 x 0.024 x 0.004 m^2
    "beam_density": 1900.0,
    "piece_stiffness_nm_per_deg": 1.6,  # study: 1.6 N m/deg per 80 mm PRBM piece (used)
    "piece_stiffness_measured_nm_per_deg": 1.44,  # study: 1.44 N m/deg measured
    "piece_stiffness_length": 0.08,  # study: the stiffness is per 80 mm piece
    "lower_default_pieces": 10,  # study: 10 pieces of 80 mm
    # assumption: the mid-segment layout (a spring at each piece's centre), whose error falls
    # as 1/N^2 against the exact elastica; the study's AnyBody model has the segment-start one
    "layout": "mid",
    "prbm_limit": 2.0 * math.pi,  # assumption: PRBM joints unbounded in practice (+-2 pi)
    # study: a frontal joint at each spring root; its rate is a change: nearly free (0.1 N m/deg)
    # instead of the study's model's 2 N m/deg, with which a wearer whose stance differs from
    # the one the device was fitted in (a trial's end: a foot rolled 5 deg moves the bar's top
    # 34 mm) is pushed with 6 to 19 N m in the frontal plane (robots/README.md).
    "lower_sideways_stiffness_nm_per_deg": 0.1,
    # assumption: roots at the lower rear edge of the back attachment, at the hip joints'
    # lateral position (z +-0.082, human.urdf), so that in standing the beam lies in the
    # sagittal plane through the heel (the foot frame's z = 0 is under the hip).
    "lower_root_offset": (-0.04, -0.10, 0.082),  # in back-attachment frame; z mirrored (left -)
    # assumption: initial tangent 15 deg behind the downward vertical (rearward and down). With
    # the tip held at the foot point the beam then bows rearward in standing and in a stoop
    # (chord/length 0.72 standing, about 0.91 in a 90 deg stoop; see robots/README.md).
    "lower_tangent_deg_behind_vertical": 15.0,
    # assumption: the strips are pre-formed so that the device is unloaded in standing (as
    # passive back-support devices are built: Näf et al. 2018, Front. Robot. AI 5:72): each
    # rest angle is that of the least-bent shape from the clamp to the foot point in the
    # neutral standing posture (pinprbm.exo.rest_shape). "straight": a flat strip, bent by
    # being pinned at the foot (about 150 N on each foot standing).
    "lower_rest_shape": "standing",
    "clamp_mass": 0.1,  # assumption: aluminium clamp block 40 x 30 x 30 mm, about 0.1 kg
    "clamp_size": (0.04, 0.03, 0.03),  # assumption: see clamp_mass
    # --- foot attachments (on the human's feet; data, not URDF links) ---
    # assumption: a rigid bar (heel cup with a calf shell) whose top, where the lower spring's
    # tip is pinned, is 350 mm above the sole. The pelvis turning forward in a stoop moves the
    # spring's root away from the heel (the chord grows by about 0.15 m at 90 deg of trunk
    # flexion), so a lower point would leave the 0.8 m beam too short to reach it.
    "foot_bar_height": 0.35,
    "foot_bar_behind_heel": 0.016,  # assumption: bar 16 mm behind the heel (shoe + bar)
    "foot_hardware_mass": 0.3,  # assumption: heel cup, bar and tip bearing, 0.3 kg each
    # --- upper spring elements (left/right) ---
    # assumption: same 24 x 4 mm fibreglass as the lower ones (Figures 5/6 show alike beams)
    "upper_length": 0.40,  # assumption: Figure 6, tip 0.14 m above the shoulder joints
    "upper_default_pieces": 5,  # assumption: 80 mm pieces like the lower springs
    "upper_piece_stiffness_nm_per_deg": 1.6,  # assumption: the same strip as the lower springs
    "upper_root_offset": (-0.04, 0.10, 0.10),  # assumption: upper rear edge of the plate
    # --- strings and gloves ---
    "glove_point": (0.015, -0.08, 0.0),  # assumption: glove strap over the metacarpals, on
    # the hand mesh's mid-thickness (human.urdf hand_mesh.STL spans y 0..-0.168)
    "lever_shorten_max": 0.10,  # assumption: the lever winds in up to 100 mm of string
    "lever_release_max": 0.05,  # assumption: the lever lets out up to 50 mm (slack)
    # --- actuation lever ---
    "lever_mass": 0.1,  # assumption: small aluminium lever with ratchet, 0.1 kg
    "lever_size": (0.02, 0.12, 0.02),  # assumption: 120 mm lever on the plate's back
    "lever_offset": (-0.05, 0.0, 0.0),  # assumption: centre of the plate's back face
    # --- leg straps ---
    # study: leg straps exist. assumption: not modelled by default. The lower spring is held
    # at the foot and bows clear of the leg, so the straps carry no load in this model; their
    # thigh points are written to the fitting for a later bushing.
    "thigh_strap_point": (-0.066, -0.2, 0.0),  # human.urdf: back of thigh mesh, mid-thigh
    "colour": (0.95, 0.55, 0.1, 1.0),  # assumption: exo orange, visible against the human
}

# Small geometry helpers.

def _add(*vectors: tuple[float, float, float]) -> tuple[float, float, float]:
    """Return the sum of 3-vectors."""
    return tuple(sum(v[i] for v in vectors) for i in range(3))


def _sub(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float]:
    """Return a - b for 3-vectors."""
    return tuple(a[i] - b[i] for i in range(3))


def _norm(a: tuple[float, ...]) -> float:
    """Return the Euclidean norm of a 3-vector."""
    return math.sqrt(sum(x * x for x in a))


def mirror(v: tuple[float, float, float], side: str) -> tuple[float, float, float]:
    """Return v with its z negated on the left side (pelvis Z points to the right)."""
    return (v[0], v[1], -abs(v[2]) if side == "left" else abs(v[2]))


SIDES = ("left", "right")
DEG = math.pi / 180.0


def lower_root() -> tuple[float, float]:
    """The lower springs' root mount (their sideways joints), x and y, pelvis frame [m].

    The interface point plus :data:`PARAMS` ``lower_root_offset``.
    """
    offset, interface = PARAMS["lower_root_offset"], PARAMS["interface_point"]
    return (interface[0] + offset[0], interface[1] + offset[1])


def derived(root: tuple[float, float] | None = None) -> dict:
    """Compute the derived geometry of the exoskeleton on the human in the neutral posture.

    Args:
        root: The lower springs' root mount, x and y in the pelvis frame [m] (None: the
            design's, :func:`lower_root`); its z stays the design's (the hips' lateral one).

    Returns:
        A dict of positions (pelvis frame unless named otherwise), angles and masses.

    """
    p = PARAMS
    out: dict = {}
    interface = p["interface_point"]
    out["interface_point"] = interface
    beta = p["lower_tangent_deg_behind_vertical"] * DEG
    # Mount frame: X along the tangent (rearward, down), Z = pelvis Z, so rotation about Z.
    out["lower_mount_yaw"] = -(math.pi / 2 + beta)
    out["lower_tangent"] = (-math.sin(beta), -math.cos(beta), 0.0)
    out["upper_mount_yaw"] = math.pi / 2
    mass_per_length = p["beam_density"] * p["beam_width"] * p["beam_thickness"]
    out["mass_per_length"] = mass_per_length
    k80 = p["piece_stiffness_nm_per_deg"] / DEG
    out["flexural_rigidity"] = k80 * p["piece_stiffness_length"]
    root = lower_root() if root is None else root
    for s in SIDES:
        mount = mirror((root[0], root[1], interface[2] + p["lower_root_offset"][2]), s)
        foot_point = (
            HUMAN["heel_x"] - p["foot_bar_behind_heel"],
            HUMAN["sole_y"] + p["foot_bar_height"],
            0.0,
        )
        ankle = _add(HUMAN[f"hip_{s}"], HUMAN["knee"], HUMAN["ankle"])
        foot_in_pelvis = _add(ankle, foot_point)
        chord = _norm(_sub(foot_in_pelvis, mount))
        upper_mount = _add(interface, mirror(p["upper_root_offset"], s))
        upper_tip = _add(upper_mount, (0.0, p["upper_length"], 0.0))
        hand = _add(
            HUMAN["thoracic"],
            HUMAN["clavicle"],
            HUMAN[f"shoulder_{s}"],
            HUMAN["elbow"],
            HUMAN["wrist"],
        )
        glove = _add(hand, p["glove_point"])
        string = _norm(_sub(glove, upper_tip))
        out[s] = {
            "lower_mount": mount,
            "foot_point": foot_point,
            "foot_point_in_pelvis": foot_in_pelvis,
            "chord": chord,
            "chord_ratio": chord / p["lower_length"],
            "upper_mount": upper_mount,
            "upper_tip_straight": upper_tip,
            "glove_in_pelvis": glove,
            # just taut in standing (rounded up to the mm): zero string force when standing
            "string_rest_length": math.ceil(string * 1000.0) / 1000.0,
            "string_distance": string,
        }
    out["rigid_mass"] = p["back_attachment_mass"] + 4 * p["clamp_mass"] + p["lever_mass"]
    return out
