"""de Leva's table against the paper, its inertias by hand, and the table a study adjusts.

The table adjusted as a study varies it: mass fractions renormalised, CM moved.
"""

import numpy as np
import pinocchio as pin
import pytest

from pinprbm.body.anthropometry import (
    BODY_SEGMENTS,
    CERV_TO_SUPR,
    DE_LEVA_MALE,
    GRAVITY,
    adjusted_table,
    segment_inertia,
    trunk_landmarks,
)
from pinprbm.errors import InvalidInputError

#: de Leva P. (1996), "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters",
#: J Biomech 29(9):1223-1230, Table 4, males, in the paper's units: proximal and distal
#: landmarks, mass [% of body mass], CM [% of the length from the proximal landmark], radii of
#: gyration [% of the length] about the sagittal, transverse and longitudinal axes, and the
#: sample's mean length [mm]. Transcribed from the paper, not from pinprbm's table.
TABLE_4_MALE = {
    "head": ("VERT", "CERV", 6.94, 50.02, 30.3, 31.5, 26.1, 242.9),
    "upper_trunk": ("SUPR", "XYPH", 15.96, 29.99, 71.6, 45.4, 65.9, 170.7),
    "middle_trunk": ("XYPH", "OMPH", 16.33, 45.02, 48.2, 38.3, 46.8, 215.5),
    "lower_trunk": ("OMPH", "MIDH", 11.17, 61.15, 61.5, 55.1, 58.7, 145.7),
    "upper_arm": ("SJC", "EJC", 2.71, 57.72, 28.5, 26.9, 15.8, 281.7),
    "forearm": ("EJC", "WJC", 1.62, 45.74, 27.6, 26.5, 12.1, 268.9),
    "hand": ("WJC", "MET3", 0.61, 79.00, 62.8, 51.3, 40.1, 86.2),
    "thigh": ("HJC", "KJC", 14.16, 40.95, 32.9, 32.9, 14.9, 422.2),
    "shank": ("KJC", "LMAL", 4.33, 44.59, 25.5, 24.9, 10.3, 434.0),
    "foot": ("HEEL", "TTIP", 1.37, 44.15, 25.7, 24.5, 12.4, 258.1),
}
#: The same table's other upper trunk, from CERV to XYPH (the same body measured from C7):
#: CM [%], radii [%] (sagittal, transverse, longitudinal) and length [mm].
UPPER_TRUNK_FROM_CERV = (50.66, 50.5, 32.0, 46.5, 242.1)
#: The table's whole trunk, CERV to MIDH: mass [%] and length [mm].
WHOLE_TRUNK = (43.46, 603.3)


@pytest.mark.parametrize("segment", list(TABLE_4_MALE))
def test_rows_are_de_levas_table_4(segment):
    """Each row of the table is de Leva's (1996) Table 4 for males, in SI fractions and metres."""
    proximal, distal, mass, com, sagittal, transverse, longitudinal, length = \
        TABLE_4_MALE[segment]
    row = DE_LEVA_MALE[segment]
    assert (row.proximal, row.distal) == (proximal, distal)
    assert [row.mass, row.com, row.r_sagittal, row.r_transverse, row.r_longitudinal] == \
        pytest.approx([v / 100 for v in (mass, com, sagittal, transverse, longitudinal)],
                      abs=1e-12)
    assert row.length == pytest.approx(length / 1000, abs=1e-12)


def test_trunk_parts_add_up_to_the_whole_trunk():
    """The trunk's three parts add up to the table's whole trunk, in mass and in length."""
    trunk = ("upper_trunk", "middle_trunk", "lower_trunk")
    assert sum(DE_LEVA_MALE[s].mass for s in trunk) == pytest.approx(WHOLE_TRUNK[0] / 100)
    length = CERV_TO_SUPR + sum(DE_LEVA_MALE[s].length for s in trunk)
    assert length == pytest.approx(WHOLE_TRUNK[1] / 1000, abs=1e-12)


def test_upper_trunk_is_the_same_body_measured_from_c7():
    """The upper trunk's CM and inertia are those of the table's CERV-XYPH definition of it.

    Both rows of de Leva's table describe one body, so both must put its centre of mass at one
    point and give it one inertia (to the table's 3-4 digits: 0.2 %); a row that mixes the two
    definitions (the CM fraction of one with the length of the other) does not.
    """
    midh, cerv = np.zeros(3), np.array([0.0, 0.0, 0.6033])  # de Leva's mean trunk, upright
    points = trunk_landmarks(midh, cerv)
    inertia = segment_inertia("upper_trunk", 80.0, points["SUPR"], points["XYPH"],
                              pin.SE3.Identity(), 2)
    com, sagittal, transverse, longitudinal, length = UPPER_TRUNK_FROM_CERV
    length *= 1e-3
    assert np.linalg.norm(points["XYPH"] - cerv) == pytest.approx(length, abs=1e-6)
    expected = cerv + com / 100 * (points["XYPH"] - cerv)
    assert inertia.lever == pytest.approx(expected, abs=0.002 * length)
    radii = np.array([sagittal, transverse, longitudinal]) / 100
    assert np.diag(inertia.inertia) == pytest.approx(inertia.mass * (radii * length) ** 2,
                                                     rel=0.005)


@pytest.mark.parametrize(
    ("segment", "long_axis"), [("upper_arm", 1), ("foot", 0)]
)
def test_segment_inertia_by_hand(segment, long_axis):
    """Mass, CM and principal inertias of a segment, in its body frame, as computed by hand.

    An 80 kg man's segment 0.3 m long, its body frame turned and moved in the world: mass
    fraction x 80 kg, CM at the CM fraction from the proximal end, inertias m (r L)^2 about the
    body axes (the sagittal radius about x, or y for a foot whose long axis is x).
    """
    row = TABLE_4_MALE[segment]
    mass, com, radii = row[2] / 100 * 80.0, row[3] / 100, np.array(row[4:7]) / 100
    placement = pin.SE3(pin.utils.rpyToMatrix(0.3, -0.2, 1.1), np.array([0.4, -0.1, 0.9]))
    along = np.zeros(3)
    along[long_axis] = -0.3  # the segment runs from its proximal end down its long axis
    proximal = placement.act(np.array([0.01, 0.02, -0.01]))
    distal = proximal + placement.rotation @ along
    inertia = segment_inertia(segment, 80.0, proximal, distal, placement, long_axis)
    assert inertia.mass == pytest.approx(mass, rel=1e-12)
    lever = np.array([0.01, 0.02, -0.01]) + com * along
    np.testing.assert_allclose(inertia.lever, lever, atol=1e-12)
    others = [i for i in range(3) if i != long_axis]
    expected = np.empty(3)
    expected[others[0]], expected[others[1]], expected[long_axis] = radii
    np.testing.assert_allclose(inertia.inertia, np.diag(mass * (expected * 0.3) ** 2),
                               atol=1e-12)


def test_subject_weighs_what_the_static_plates_read(subject, static_trial):
    """The subject's mass is the static plates' median vertical force / g, all in its segments."""
    weight = np.median(sum(p.force[:, 2] for p in static_trial.plates))
    assert subject.mass == pytest.approx(weight / GRAVITY, rel=1e-12)
    assert pin.computeTotalMass(subject.human.model) == pytest.approx(subject.mass, rel=1e-9)


def _whole(table):
    return sum(table[segment].mass for segment, _ in BODY_SEGMENTS.values())


def test_the_table_covers_the_whole_body():
    """The fractions of de Leva's table over the model's bodies (limbs twice) add up to 1."""
    assert _whole(DE_LEVA_MALE) == pytest.approx(1.0, abs=1e-12)


def test_a_heavier_segment_makes_the_others_lighter():
    """A head 10 % heavier before renormalising: the whole stays 1, the others share the rest."""
    table = adjusted_table({"head": 1.1})
    assert _whole(table) == pytest.approx(1.0, abs=1e-12)
    common = 1.0 / (1.0 + 0.1 * DE_LEVA_MALE["head"].mass)  # the renormalisation, by hand
    assert table["head"].mass == pytest.approx(1.1 * DE_LEVA_MALE["head"].mass * common)
    assert table["thigh"].mass == pytest.approx(DE_LEVA_MALE["thigh"].mass * common)


def test_cm_factors_move_only_the_cm():
    """A CM factor scales the CM fraction and leaves the masses and radii alone."""
    table = adjusted_table(com_factors={"forearm": 0.95})
    assert table["forearm"].com == pytest.approx(0.95 * DE_LEVA_MALE["forearm"].com)
    assert table["forearm"].mass == DE_LEVA_MALE["forearm"].mass
    assert table["forearm"].r_sagittal == DE_LEVA_MALE["forearm"].r_sagittal


@pytest.mark.parametrize(
    "masses, coms, words",
    [
        ({"neck": 1.1}, {}, "unknown segment 'neck'"),
        ({"head": 0.0}, {}, "must be positive"),
        ({}, {"hand": 1.3}, "outside it"),
    ],
)
def test_bad_factors_are_refused(masses, coms, words):
    """An unknown segment, a factor not positive, a CM moved out of its segment: refused."""
    with pytest.raises(InvalidInputError, match=words):
        adjusted_table(masses, coms)
