"""Shapes no strip takes are named: joints turned too far, a centre line that crosses itself."""

import json
import math

import numpy as np
import pytest
from elastica import solve_elastica
from scipy.optimize import brentq

from pinprbm.beams.cantilever import Cantilever
from pinprbm.beams.prbm import BeamProperties
from pinprbm.beams.shape_checks import chain_points, first_crossing, shape_warnings
from pinprbm.commands import main

BEAM = BeamProperties(0.8, 7.33)


@pytest.mark.parametrize("layout", ["mid", "end"])
def test_chain_points_are_the_models_clamp_springs_and_tip(layout):
    """The planar polyline of the check runs through the model's springs and tip."""
    beam = Cantilever(BEAM, 7, layout)
    result = beam.solve([-20.0, -30.0], 2.0)
    points = chain_points(BEAM.length, result.joint_angles, layout)
    parts = beam.problem().evaluation(result.equilibrium.q).parts
    springs = [parts.joint_placement(beam.model.getJointId(s.joint)).translation[:2]
               for s in beam.prbm.springs]
    assert points[0] == pytest.approx([0.0, 0.0]) and points[-1] == pytest.approx(result.tip)
    assert points[1:-1] == pytest.approx(np.array(springs), abs=1e-12)
    # Every node at s = k L / N lies on the polyline's segment that spans its arc length.
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    arcs = np.concatenate([[0.0], np.cumsum(lengths)])
    for k, node in enumerate(result.nodes):
        s = k * BEAM.length / 7
        i = min(int(np.searchsorted(arcs, s, side="right")) - 1, len(lengths) - 1)
        t = (s - arcs[i]) / lengths[i] if lengths[i] else 0.0
        assert node == pytest.approx(points[i] + t * (points[i + 1] - points[i]), abs=1e-12)


def test_first_crossing_finds_crossings_and_ignores_touching():
    """A figure eight crosses; a square spiral, a straight line and an overlap do not."""
    eight = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], dtype=float)
    assert first_crossing(eight) == (0, 2)
    spiral = np.array([[0, 0], [4, 0], [4, 4], [1, 4], [1, 1], [3, 1], [3, 3], [2, 3]], float)
    assert first_crossing(spiral) is None
    assert first_crossing(np.column_stack([np.linspace(0, 1, 50), np.zeros(50)])) is None
    back = np.array([[0, 0], [2, 0], [2, 1], [1, 0], [3, 0]], dtype=float)  # runs along itself
    assert first_crossing(back) is None
    # One bend, then a straight run at an oblique heading: round-off is no crossing.
    angles = np.zeros(81)
    angles[63] = -0.36488277980986694
    assert first_crossing(chain_points(0.8, angles)) is None
    for seed in range(200):
        rng = np.random.default_rng(seed)
        bent = np.zeros(40)
        bent[rng.integers(40)] = rng.uniform(-2.5, 2.5)
        assert first_crossing(chain_points(0.8, bent)) is None, seed


def test_a_moment_that_winds_the_strip_past_a_full_turn_is_named():
    """A pure tip moment that winds the PRBM past a full turn makes it cross itself.

    The PRBM is then a polygon: it crosses itself once M L / EI passes about 2 pi (the exact
    elastica's circle closes there), and not below.
    """
    beam = Cantilever(BEAM, 20)
    full_turn = 2.0 * math.pi * BEAM.ei / BEAM.length
    below = beam.solve([0.0, 0.0], 0.95 * full_turn)
    above = beam.solve([0.0, 0.0], 1.05 * full_turn)
    assert shape_warnings(BEAM.length, below.joint_angles) == []
    warnings = shape_warnings(BEAM.length, above.joint_angles)
    assert len(warnings) == 1 and "crosses itself" in warnings[0]


def test_a_joint_past_45_degrees_is_named_and_more_pieces_clear_it():
    """Two pieces under 50 N: the clamp joint turns 51.8 deg; three pieces keep it under 45."""
    two = Cantilever(BEAM, 2).solve([0.0, -50.0])
    warnings = shape_warnings(BEAM.length, two.joint_angles)
    assert len(warnings) == 1 and "joint 1 of 2 turns 51.8 deg" in warnings[0]
    assert shape_warnings(BEAM.length, Cantilever(BEAM, 3).solve([0.0, -50.0]).joint_angles) == []


def test_the_cli_prints_and_keeps_the_warnings_of_a_load_the_pieces_cannot_model(capsys):
    """1e6 N on 40 pieces folds a joint by 347 deg: the warnings go to stderr and the JSON."""
    status = main(["beam", "--ei", "7.33", "--segments", "40", "--force", "0", "-1e6", "--json"])
    out, err = capsys.readouterr()
    payload = json.loads(out)
    assert status == 0 and len(payload["warnings"]) == 1
    assert "joint 8 of 40 turns 347.5 deg: a loop of the strip" in payload["warnings"][0]
    assert err.count("pinprbm beam: warning:") == 1
    assert main(["beam", "--ei", "7.33", "--force", "0", "-50", "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["warnings"] == [] and err == ""


@pytest.mark.parametrize("pieces", [5, 10])
def test_the_warnings_error_figure_holds_against_the_exact_elastica(pieces):
    """With its largest joint at 45 deg, the tip is about 10/N % of L off the exact elastica."""
    beam = Cantilever(BEAM, pieces)
    direction = np.array([math.cos(math.radians(-120.0)), math.sin(math.radians(-120.0))])

    def force(index):
        return index * BEAM.ei / BEAM.length**2 * direction

    index = brentq(lambda i: np.degrees(np.abs(beam.solve(force(i)).joint_angles).max()) - 45.0,
                   0.1, 100.0, xtol=1e-6)
    tip = beam.solve(force(index)).tip
    error = np.linalg.norm(tip - solve_elastica(BEAM.length, BEAM.ei, force(index)).tip())
    assert 0.5 * 10.0 / pieces < 100.0 * error / BEAM.length < 2.0 * 10.0 / pieces
