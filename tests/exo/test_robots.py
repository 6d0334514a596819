"""Tests of the bundled exoskeleton's files in robots/: the URDF with its springs and the fitting.

The URDF is read here by Pinocchio alone and by the standard library's XML parser, not by
pinprbm's reader, so that these tests check the files as another tool sees them.
"""

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from pinprbm.beams.prbm import BeamProperties, add_prbm
from pinprbm.body.human import URDF_NAME, human_description_dir
from pinprbm.exo.generate import Discretisation, fitting_text, urdf_text, write_device
from pinprbm.exo.urdf import read_device

ROBOTS = Path(__file__).resolve().parents[2] / "robots"
URDF = ROBOTS / "exoskeleton.urdf"
FITTING = ROBOTS / "exoskeleton_fitting.json"
SIDES = ("left", "right")
DEG = np.pi / 180
CHORD_RATIO_RANGE = (0.65, 0.80)  # standing; documented in robots/README.md
RIGID_MASS = 2.0  # kg, documented in robots/README.md
STRIP = 1900 * 0.024 * 0.004  # kg/m: fibreglass 1900 kg/m^3, 24 x 4 mm (robots/README.md)
INTERFACE = [f"exo_pelvis_interface_{s}" for s in ("tx", "ty", "tz", "sagittal", "frontal",
                                                    "transverse")]


def _human_urdf() -> Path:
    """Return the path of example-robot-data's human URDF (a dependency: missing, it fails)."""
    return human_description_dir() / URDF_NAME


def gazebo_rates(text: str) -> dict[str, tuple[float, float]]:
    """Joint -> (springStiffness, springReference) of a URDF's Gazebo blocks (stdlib XML)."""
    rates = {}
    for block in ET.fromstring(text).iter("gazebo"):
        stiffness = block.find("springStiffness")
        if stiffness is not None:
            rest = block.find("springReference")
            rates[block.get("reference")] = (float(stiffness.text),
                                             0.0 if rest is None else float(rest.text))
    return rates


@pytest.fixture(scope="module")
def exo() -> pin.Model:
    """Return the exoskeleton model built by Pinocchio from the committed URDF."""
    return pin.buildModelFromUrdf(str(URDF))


@pytest.fixture(scope="module")
def rates() -> dict:
    """Return the committed URDF's spring rates read with the standard library."""
    return gazebo_rates(URDF.read_text())


@pytest.fixture(scope="module")
def fitting() -> dict:
    """Return the committed fitting."""
    return json.loads(FITTING.read_text())


@pytest.fixture(scope="module")
def assembled(exo):
    """Return (model, data) of the exo appended to the human pelvis, in the neutral posture."""
    human = pin.buildModelFromUrdf(str(_human_urdf()), pin.JointModelFreeFlyer())
    pelvis = human.getFrameId("middle_pelvis")
    model = pin.appendModel(human, exo, pelvis, pin.SE3.Identity())
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    return model, data


def _in_pelvis(model, data, name: str) -> pin.SE3:
    """Return the placement of a frame in the human pelvis frame."""
    pelvis = data.oMf[model.getFrameId("middle_pelvis")]
    return pelvis.actInv(data.oMf[model.getFrameId(name)])


def _point_in_pelvis(model, data, frame: str, point) -> np.ndarray:
    """Return a point given in a human frame, expressed in the pelvis frame."""
    return _in_pelvis(model, data, frame).act(np.asarray(point, dtype=float))


def _lower_joints(model: pin.Model, side: str) -> list[str]:
    return [n for n in model.names if n.startswith(f"exo_{side}_lower_prbm_")]


# -- the committed files are the generator's default output ----------------------------------


def test_committed_files_are_the_generators_output(tmp_path):
    """`pinprbm urdf` (and write_device) reproduce both committed files byte for byte."""
    assert URDF.read_text() == urdf_text() and FITTING.read_text() == fitting_text()
    subprocess.run([sys.executable, "-m", "pinprbm", "urdf", "--out", str(tmp_path)],
                   check=True, capture_output=True)
    assert (tmp_path / URDF.name).read_bytes() == URDF.read_bytes()
    assert (tmp_path / FITTING.name).read_bytes() == FITTING.read_bytes()
    again = tmp_path / "again"
    again.mkdir()
    write_device(again)
    assert (again / URDF.name).read_bytes() == URDF.read_bytes()


# -- the URDF as Pinocchio and another tool see it ------------------------------------------


def test_lower_prbm_joints_with_springs(exo, rates):
    """>= 20 one-DoF lower PRBM joints, each with a springStiffness of the study's rate."""
    lower = _lower_joints(exo, "left") + _lower_joints(exo, "right")
    assert len(lower) == 20
    # EI = 1.6 N m/deg x 0.08 m per 80 mm piece; a piece of L/N = 80 mm has EI N / L.
    expected = 1.6 / DEG * 0.08 * 10 / 0.8
    for name in lower:
        joint = exo.joints[exo.getJointId(name)]
        assert joint.nq == joint.nv == 1 and joint.shortname() == "JointModelRZ"
        assert rates[name][0] == pytest.approx(expected, rel=1e-6)
    for s in SIDES:
        upper = [n for n in exo.names if n.startswith(f"exo_{s}_upper_prbm_")]
        assert len(upper) == 5
        assert all(rates[n][0] == pytest.approx(1.6 / DEG * 0.08 * 5 / 0.4, rel=1e-6)
                   for n in upper)


def test_every_movable_joint_has_a_rate(exo, rates):
    """The Gazebo blocks name exactly the movable joints, with their rates.

    The pelvis interface's is the study's; the sideways joints' nearly free (robots/README.md).
    """
    assert set(rates) == set(list(exo.names)[1:])
    assert rates["exo_pelvis_interface_sagittal"][0] == pytest.approx(3 / DEG, rel=1e-6)
    for s in SIDES:
        assert rates[f"exo_{s}_lower_sideways"][0] == pytest.approx(0.1 / DEG, rel=1e-6)
    assert list(exo.names)[1:7] == INTERFACE
    assert exo.nq == exo.nv == 6 + 2 + 20 + 10


def test_all_names_prefixed(exo):
    """Every joint, frame and link name of the URDF starts with exo_."""
    names = list(exo.names)[1:] + [f.name for f in exo.frames if f.name != "universe"]
    assert names and all(n.startswith("exo_") for n in names), names
    root = ET.fromstring(URDF.read_text())
    assert all(e.get("name").startswith("exo_") for e in [*root.iter("link"), *root.iter("joint")])


def test_interface_and_sideways_axes(exo):
    """The sagittal interface joint turns about the pelvis Z axis, the sideways about X."""
    sag = exo.joints[exo.getJointId("exo_pelvis_interface_sagittal")]
    assert sag.shortname() == "JointModelRZ"
    for s in SIDES:
        assert exo.joints[exo.getJointId(f"exo_{s}_lower_sideways")].shortname() == "JointModelRX"


def test_masses(exo, assembled, fitting):
    """Rigid parts 2.0 kg; each beam's pieces weigh the strip's 0.1824 kg/m over its length."""
    beams = {f"exo_{s}_{f}": length for s in SIDES for f, length in (("lower", 0.8),
                                                                     ("upper", 0.4))}
    beam_mass = {b: sum(exo.inertias[exo.getJointId(n)].mass for n in exo.names
                        if n.startswith(f"{b}_prbm_")) for b in beams}
    for beam, length in beams.items():
        # mid layout: the half piece before the first spring is rigid with the clamp
        n = 10 if length == 0.8 else 5
        assert beam_mass[beam] == pytest.approx(STRIP * length * (1 - 0.5 / n), rel=1e-5)
    total = sum(inertia.mass for inertia in exo.inertias)
    assert total == pytest.approx(RIGID_MASS + STRIP * 2 * (0.8 + 0.4), rel=1e-5)
    assert fitting["rigid_mass_kg"] == pytest.approx(RIGID_MASS)
    model, _data = assembled
    human = pin.buildModelFromUrdf(str(_human_urdf()), pin.JointModelFreeFlyer())
    assert pin.computeTotalMass(model) == pytest.approx(pin.computeTotalMass(human) + total)


def test_piece_inertia_is_the_strips(exo):
    """A piece link is a 80 mm x 4 mm x 24 mm box of the strip's mass, centred on its half."""
    inertia = exo.inertias[exo.getJointId("exo_left_lower_prbm_03")]
    mass = STRIP * 0.08
    assert inertia.mass == pytest.approx(mass, rel=1e-5)
    np.testing.assert_allclose(inertia.lever, [0.04, 0, 0], atol=1e-9)
    about_com = inertia.inertia
    np.testing.assert_allclose(np.diag(about_com), mass / 12 * np.array(
        [0.004**2 + 0.024**2, 0.08**2 + 0.024**2, 0.08**2 + 0.004**2]), rtol=1e-4, atol=1e-12)


def test_urdf_chain_is_the_code_built_prbm(exo):
    """The URDF's lower beam moves like the same PRBM built in code by add_prbm.

    At random joint angles, every node and the tip sit at the same place relative to the
    clamp, the springs are at the same arc lengths and the pieces carry the same masses.
    """
    beam = BeamProperties(0.8, 1.6 / DEG * 0.08, mass_per_length=STRIP)
    model = pin.Model()
    model.addFrame(pin.Frame("clamp", 0, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    built = add_prbm(model, beam, 10, "clamp", name="exo_left_lower")
    data, exo_data = model.createData(), exo.createData()
    rng = np.random.default_rng(3)
    for _trial in range(3):
        angles = rng.uniform(-0.4, 0.4, 10)
        q, q_exo = np.zeros(model.nq), pin.neutral(exo)
        for name, angle in zip(built.joints, angles, strict=True):
            q[model.joints[model.getJointId(name)].idx_q] = angle
            q_exo[exo.joints[exo.getJointId(name)].idx_q] = angle
        pin.framesForwardKinematics(model, data, q)
        pin.framesForwardKinematics(exo, exo_data, q_exo)
        clamp = exo_data.oMf[exo.getFrameId("exo_left_lower_spring_mount")]
        for frame in (*built.node_frames, built.tip_frame):
            mine = clamp.actInv(exo_data.oMf[exo.getFrameId(frame)])
            np.testing.assert_allclose(mine.homogeneous, data.oMf[model.getFrameId(frame)]
                                       .homogeneous, atol=1e-6, err_msg=frame)
    for name in built.joints:
        assert exo.inertias[exo.getJointId(name)].mass == pytest.approx(
            model.inertias[model.getJointId(name)].mass, rel=1e-5)
        np.testing.assert_allclose(exo.inertias[exo.getJointId(name)].lever,
                                   model.inertias[model.getJointId(name)].lever, atol=1e-6)


# -- other discretisations -------------------------------------------------------------------


@pytest.mark.parametrize("pieces, layout", [(1, "mid"), (20, "mid"), (7, "end")])
def test_other_discretisations(pieces, layout):
    """N pieces: N joints of rate EI N / L; the beam's length and mass stay those of the strip."""
    text = urdf_text(Discretisation(lower_pieces=pieces, layout=layout, rest_shape="straight"))
    model = pin.buildModelFromXML(text)
    rates = gazebo_rates(text)
    joints = _lower_joints(model, "right")
    assert len(joints) == pieces
    assert all(rates[j][0] == pytest.approx(1.6 / DEG * 0.08 * pieces / 0.8, rel=1e-6)
               for j in joints)
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    clamp = data.oMf[model.getFrameId("exo_right_lower_spring_mount")]
    tip = clamp.actInv(data.oMf[model.getFrameId("exo_right_lower_tip")])
    np.testing.assert_allclose(tip.translation, [0.8, 0, 0], atol=1e-6)
    first = clamp.actInv(data.oMi[model.getJointId(joints[0])]).translation[0]
    assert first == pytest.approx(0.4 / pieces if layout == "mid" else 0.0, abs=1e-6)
    mass = sum(model.inertias[model.getJointId(j)].mass for j in joints)
    # in the mid layout the half piece before the first spring is carried by the clamp
    held = 0.5 / pieces if layout == "mid" else 0.0
    assert mass == pytest.approx(STRIP * 0.8 * (1 - held), rel=1e-5)


def test_stiffness_choices_scale_the_rates():
    """A rate per 80 mm piece of 3.2 N m/deg doubles the lower joints' rates, not the upper."""
    base = gazebo_rates(urdf_text())
    stiff = gazebo_rates(urdf_text(Discretisation(lower_stiffness_nm_per_deg=3.2)))
    for joint, (rate, _rest) in base.items():
        factor = 2.0 if "_lower_prbm_" in joint else 1.0
        assert stiff[joint][0] == pytest.approx(factor * rate, rel=1e-6), joint


def test_the_softest_and_stiffest_rates_are_written_as_given():
    """At 0.01 and 500 N m/deg, one piece of 0.8 m: rates 0.05729578 and 2864.789 N m/rad."""
    for per_80_mm in (0.01, 500.0):
        text = urdf_text(Discretisation(lower_pieces=1, rest_shape="straight",
                                        lower_stiffness_nm_per_deg=per_80_mm,
                                        upper_stiffness_nm_per_deg=per_80_mm))
        expected = per_80_mm * 180 / np.pi * 0.08 / 0.8  # EI N / L, EI = k80 x 0.08 m
        rates = gazebo_rates(text)
        lower = [rate for joint, (rate, _) in rates.items() if "_lower_prbm_" in joint]
        assert lower == pytest.approx([expected] * 2, rel=1e-9)
        assert {s.joint: s.stiffness for s in read_device("limit", text).springs} == {
            joint: rate for joint, (rate, _) in rates.items()}


@pytest.mark.parametrize(
    "changes, words",
    [
        ({"lower_stiffness_nm_per_deg": 1e-300}, "must be 0.01 to 500 [N m/deg] per 80 mm piece, "
                                                 "got 1e-300: softer, a strip cannot hold out"),
        ({"upper_stiffness_nm_per_deg": 1e9}, "got 1e+09"),
        ({"lower_stiffness_nm_per_deg": 0.00999}, "got 0.00999"),
        ({"lower_pieces": 501}, "lower_pieces = 501 is more than 500 pieces per spring"),
        ({"upper_pieces": 501}, "upper_pieces = 501 is more than 500 pieces per spring"),
    ],
)
def test_rates_and_pieces_beyond_the_limits_are_refused(changes, words):
    """A rate outside 0.01-500 N m/deg or more than 500 pieces: refused, as the options are."""
    from pinprbm.errors import InvalidInputError
    from pinprbm.exo.assembly import ExoskeletonOptions

    with pytest.raises(InvalidInputError) as error:
        Discretisation(**changes)
    assert words in str(error.value)
    if "pieces" in next(iter(changes)):  # the options refuse them before a model is built
        with pytest.raises(InvalidInputError, match="more than 500 pieces per spring"), \
                pytest.warns(DeprecationWarning, match="give discretisation="):
            ExoskeletonOptions(**changes)  # the old keywords, still taken
    Discretisation(lower_pieces=500, upper_pieces=500)  # the limits themselves are taken


# -- how the device sits on the human (the fitting's geometry) ------------------------------


def test_lower_mount_behind_pelvis(assembled):
    """The lower spring mounts sit behind the pelvis (negative X in the pelvis frame)."""
    model, data = assembled
    for s in SIDES:
        mount = _in_pelvis(model, data, f"exo_{s}_lower_spring_mount")
        assert mount.translation[0] < -0.13
        assert (mount.translation[2] < 0) == (s == "left")


def test_lower_tangent_rearward_and_down(assembled):
    """The lower mount's +X (initial beam tangent) points rearward and downward."""
    model, data = assembled
    for s in SIDES:
        mount = _in_pelvis(model, data, f"exo_{s}_lower_spring_mount")
        tangent = mount.rotation[:, 0]
        assert tangent[0] < -0.1 and tangent[1] < -0.5 and abs(tangent[2]) < 1e-9
        np.testing.assert_allclose(mount.rotation[:, 2], [0, 0, 1], atol=1e-6)


def test_upper_mount_points_up(assembled):
    """The upper mount's +X points up the back and its Z is the pelvis Z."""
    model, data = assembled
    for s in SIDES:
        mount = _in_pelvis(model, data, f"exo_{s}_upper_spring_mount")
        np.testing.assert_allclose(mount.rotation[:, 0], [0, 1, 0], atol=1e-6)
        np.testing.assert_allclose(mount.rotation[:, 2], [0, 0, 1], atol=1e-6)
        assert mount.translation[0] < -0.13


def _held(fitting: dict, side: str) -> dict:
    return next(t for t in fitting["held_tips"] if t["name"] == f"{side}_foot")


def test_chord_shorter_than_beam(assembled, fitting):
    """The mount-to-foot-point chord is shorter than 0.8 m with chord/length in range."""
    model, data = assembled
    for s in SIDES:
        held = _held(fitting, s)
        assert held["device_frame"] == f"exo_{s}_lower_tip"
        mount = _in_pelvis(model, data, f"exo_{s}_lower_spring_mount").translation
        tip = _in_pelvis(model, data, held["device_frame"]).translation
        assert np.linalg.norm(tip - mount) == pytest.approx(0.8, abs=1e-6)  # the straight beam
        point = _point_in_pelvis(model, data, held["human_frame"], held["point_m"])
        chord = np.linalg.norm(point - mount)
        assert CHORD_RATIO_RANGE[0] <= chord / 0.8 <= CHORD_RATIO_RANGE[1]
        check = fitting["standing_check"][s]
        assert chord == pytest.approx(check["chord_m"], abs=1e-5)
        np.testing.assert_allclose(point, check["foot_point_in_pelvis_m"], atol=1e-5)
        assert abs(point[2] - mount[2]) < 1e-6  # the beam is in the sagittal plane


def _clamped_pinned_elastica(tip, length: float, ei: float) -> np.ndarray:
    """The planar elastica clamped at the origin (tangent +X) with its tip pinned at `tip`.

    Shooting on the tip force and the clamp moment (the tip carries no moment); the shape is
    found from the linear cantilever guess, which lands on the single-bow branch. A held tip
    reaches points no dead tip load does (tests/elastica.py's solver covers those loads only).

    Returns:
        41 points (x, y) of the beam [m].
    """

    def rhs(_s, u, f):
        _x, _y, th, m = u
        return [np.cos(th), np.sin(th), m / ei, -(np.cos(th) * f[1] - np.sin(th) * f[0])]

    def shoot(p, dense=False):
        return solve_ivp(rhs, [0, length], [0, 0, 0, p[2]], args=(p[:2],), rtol=1e-10,
                         atol=1e-12, dense_output=dense)

    def residual(p):
        end = shoot(p).y[:, -1]
        return [end[0] - tip[0], end[1] - tip[1], end[3]]

    load = 3 * ei * np.arctan2(tip[1], tip[0]) / length**2
    p, _info, ier, msg = fsolve(residual, [0.0, load, load * length], full_output=True)
    assert ier == 1, msg
    return shoot(p, dense=True).sol(np.linspace(0, length, 41))[:2].T


def test_lower_beam_bows_rearward(assembled, fitting):
    """The exact elastica clamped at the mount and pinned at the foot point bows rearward."""
    model, data = assembled
    ei = 1.6 / DEG * 0.08
    for s in SIDES:
        held = _held(fitting, s)
        mount = _in_pelvis(model, data, f"exo_{s}_lower_spring_mount")
        point = _point_in_pelvis(model, data, held["human_frame"], held["point_m"])
        target = mount.actInv(point)[:2]
        pts = _clamped_pinned_elastica(target, 0.8, ei)
        np.testing.assert_allclose(pts[-1], target, atol=1e-9)
        in_pelvis = np.array([mount.act(np.array([x, y, 0.0])) for x, y in pts])
        start, end = in_pelvis[0], in_pelvis[-1]
        chord = (end - start) / np.linalg.norm(end - start)
        forward_normal = np.array([-chord[1], chord[0], 0.0])  # chord turned toward +X
        assert forward_normal[0] > 0
        offsets = (in_pelvis - start) @ forward_normal
        assert offsets.min() < -0.05 and offsets.max() < 1e-6  # all behind the chord
        # clear of the human's legs (thigh and calf backs are in front of x = -0.03)
        assert in_pelvis[:, 0].max() < -0.03


def test_hardware_and_strings_on_human(assembled, fitting):
    """Foot and glove points lie on their human segments; the string is just taut standing."""
    model, data = assembled
    for s in SIDES:
        held = _held(fitting, s)
        assert held["human_frame"] == f"{s}_foot"
        assert np.linalg.norm(held["point_m"]) < 0.4  # top of the 0.35 m foot bar
        hardware = next(h for h in fitting["hardware"] if h["human_frame"] == f"{s}_foot")
        assert hardware["mass_kg"] == pytest.approx(0.3)
        string = next(t for t in fitting["strings"] if t["name"] == f"{s}_string")
        assert string["human_frame"] == f"{s}_hand" and string["glove"] == f"{s}_glove"
        glove = _point_in_pelvis(model, data, string["human_frame"], string["point_m"])
        np.testing.assert_allclose(glove, fitting["standing_check"][s]["glove_in_pelvis_m"],
                                   atol=1e-5)
        top = _in_pelvis(model, data, string["device_frame"]).translation
        distance = np.linalg.norm(glove - top)
        assert distance <= string["rest_length_m"] < distance + 1e-3
        low, high = string["lever_range_m"]
        assert low < string["rest_length_m"] < high
    assert all(model.existFrame(strap["human_frame"]) for strap in fitting["leg_straps"])
    assert fitting["interface"]["joints"] == INTERFACE


def test_readme_recipe_reads_the_rates(monkeypatch):
    """robots/README.md's Pinocchio-alone recipe runs and finds the rates pinprbm's reader does."""
    readme = (ROBOTS / "README.md").read_text()
    section = readme[readme.index("## The URDF in Pinocchio alone"):]
    start = section.index("```python\n") + len("```python\n")
    recipe = section[start: section.index("```\n", start)]
    monkeypatch.chdir(ROBOTS.parent)
    namespace: dict = {}
    exec(compile(recipe, "robots/README.md", "exec"), namespace)  # noqa: S102
    model, stiffness = namespace["model"], namespace["stiffness"]
    device = read_device(URDF)
    expected = np.zeros(model.nv)
    for spring in device.springs:
        expected[model.joints[model.getJointId(spring.joint)].idx_v] = spring.stiffness
    np.testing.assert_array_equal(stiffness, expected)
    rest = np.zeros(model.nq)
    for spring in device.springs:
        rest[model.joints[model.getJointId(spring.joint)].idx_q] = spring.rest
    assert np.all(stiffness > 0) and np.any(rest != 0)  # the lower strips are pre-formed
    np.testing.assert_array_equal(namespace["spring_torque"], stiffness * rest)  # at q = 0


def test_reader_matches_another_tools_reading(rates):
    """The reader of pinprbm and the standard library's XML parser find the same rates."""
    device = read_device(URDF)
    assert {s.joint: (s.stiffness, s.rest) for s in device.springs} == rates
    lower = device.beams["exo_left_lower"]
    assert lower.beam.length == pytest.approx(0.8) and lower.segments == 10
    assert lower.beam.ei == pytest.approx(1.6 / DEG * 0.08, rel=1e-6)
    assert lower.layout == "mid" and lower.beam.mass_per_length == pytest.approx(STRIP, 1e-5)
    np.testing.assert_allclose(lower.spring_positions, 0.04 + 0.08 * np.arange(10), atol=1e-9)


def test_lower_strips_hang_unloaded_through_the_foot_points(exo, assembled, fitting):
    """Pinocchio alone: the strips' rest angles put their free tips at the foot points standing.

    With the device's other joints at 0 (the neutral posture), each lower strip settles under
    its springs and its weight alone, k (q - rest) = -g(q) (Pinocchio's generalised gravity),
    by fixed-point steps; its tip then lies on the foot point within 1e-6 m, and its shape is
    the exact elastica clamped at the mount and pinned there within the PRBM's 0.5 % of L.
    """
    model, data = assembled
    model = model.copy()
    model.gravity.linear = np.array([0.0, -9.81, 0.0])  # the raw human stands along its Y
    data = model.createData()
    rates = gazebo_rates(URDF.read_text())
    ei = 1.6 / DEG * 0.08
    for s in SIDES:
        joints = _lower_joints(exo, s)
        index = [model.joints[model.getJointId(j)].idx_q for j in joints]
        v_index = [model.joints[model.getJointId(j)].idx_v for j in joints]
        k = np.array([rates[j][0] for j in joints])
        rest = np.array([rates[j][1] for j in joints])
        q = pin.neutral(model)
        for _ in range(25):
            q[index] = rest - pin.computeGeneralizedGravity(model, data, q)[v_index] / k
        held = _held(fitting, s)
        pin.framesForwardKinematics(model, data, q)
        tip = data.oMf[model.getFrameId(f"exo_{s}_lower_tip")].translation
        point = _point_in_pelvis(model, data, held["human_frame"], held["point_m"])
        pelvis = data.oMf[model.getFrameId("middle_pelvis")]
        np.testing.assert_allclose(pelvis.actInv(tip), point, atol=1e-6)
        mount = _in_pelvis(model, data, f"exo_{s}_lower_spring_mount")
        exact = _clamped_pinned_elastica(mount.actInv(point)[:2], 0.8, ei)[::4]  # every 80 mm
        nodes = np.array([mount.actInv(pelvis.actInv(
            data.oMf[model.getFrameId(f"exo_{s}_lower_node_{i:02d}")].translation))[:2]
            for i in range(11)])
        assert np.abs(nodes - exact).max() < 0.005 * 0.8
