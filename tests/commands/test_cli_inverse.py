"""The ``pinprbm inverse`` and ``pinprbm calibrate`` commands: JSON, readable output, errors."""

import json

import numpy as np
import pytest
from elastica import solve_elastica

from pinprbm.beams.cantilever import Cantilever
from pinprbm.beams.prbm import BeamProperties
from pinprbm.commands import main

BEAM = BeamProperties.from_joint_stiffness(0.8, 0.08, 1.6)


def run(argv, capsys):
    status = main(argv)
    out, err = capsys.readouterr()
    return status, out, err


def test_inverse_json_recovers_a_forward_force(capsys):
    """The exact method's JSON gives the force that bent the beam, its tip and conditioning."""
    bent = Cantilever(BEAM, 10).solve([10.0, -40.0])
    status, out, _ = run(["inverse", "--joint-stiffness", "1.6", "--segments", "10",
                          "--target", *map(str, bent.tip), "--json"], capsys)
    assert status == 0
    payload = json.loads(out)
    assert payload["force"] == pytest.approx([10.0, -40.0], rel=1e-6)
    assert payload["tip"] == pytest.approx(bent.tip.tolist(), abs=1e-9)
    assert payload["tip_error_m"] < 1e-9
    # The tip stiffness's condition number, from central differences of forward solves.
    step, beam = 1e-3, Cantilever(BEAM, 10)
    compliance = np.column_stack([
        (beam.solve(np.array([10.0, -40.0]) + step * e).tip
         - beam.solve(np.array([10.0, -40.0]) - step * e).tip) / (2 * step) for e in np.eye(2)])
    assert payload["condition_number"] == pytest.approx(np.linalg.cond(compliance), rel=1e-4)
    assert set(payload["force_change_per_mm_n"]) == {"largest", "tangent", "normal"}
    assert payload["moment"] is None
    assert payload["iterations"] >= 1


def test_inverse_with_target_angle_gives_the_moment(capsys):
    """With --target-angle the exact method also returns the tip moment."""
    bent = Cantilever(BEAM, 10).solve([-5.0, -30.0], 2.0)
    status, out, _ = run(["inverse", "--ei", str(BEAM.ei), "--target", *map(str, bent.tip),
                          "--target-angle", str(np.degrees(bent.tip_angle)), "--json"], capsys)
    payload = json.loads(out)
    assert status == 0
    assert payload["force"] == pytest.approx([-5.0, -30.0], rel=1e-6)
    assert payload["moment"] == pytest.approx(2.0, rel=1e-6)


def test_inverse_p_controller_json_and_readable_output(capsys):
    """The p-controller reports its force, remaining tip error and steps; text by default."""
    tip = solve_elastica(0.8, BEAM.ei, [30.0, -30.0]).tip()
    argv = ["inverse", "--joint-stiffness", "1.6", "--target", *map(str, tip),
            "--method", "p-controller", "--steps", "20"]
    status, out, _ = run([*argv, "--json"], capsys)
    payload = json.loads(out)
    assert status == 0
    assert payload["steps"] == 20
    assert payload["tip_error_m"] == pytest.approx(np.linalg.norm(payload["force"]) / 1e4,
                                                   rel=1e-6)
    status, out, _ = run(argv, capsys)
    assert status == 0
    assert "tip force" in out and "condition number" in out and "mm from the target" in out


@pytest.mark.parametrize("encoding", ["utf-8", "utf-8-sig"])
def test_calibrate_json_from_elastica_markers(tmp_path, capsys, encoding):
    """Calibrating on exact elastica markers prints the rate per piece and EI within 2 %.

    The file may start with a UTF-8 byte-order mark, as spreadsheet programs write it.
    """
    s = np.arange(0.0, 0.8 + 1e-12, 0.08)
    lines = ["load,fx,fy,x,y"]
    for label, force in [("light", (0.0, -15.0)), ("heavy", (10.0, -60.0))]:
        for x, y in solve_elastica(0.8, BEAM.ei, force).points(s):
            lines.append(f"{label},{force[0]},{force[1]},{float(x)!r},{float(y)!r}")
    path = tmp_path / "markers.csv"
    path.write_text("\n".join(lines) + "\n", encoding=encoding)
    status, out, _ = run(["calibrate", "--markers", str(path), "--json"], capsys)
    payload = json.loads(out)
    assert status == 0
    assert payload["ei"] == pytest.approx(BEAM.ei, rel=0.02)
    assert payload["stiffness_nm_per_deg"] == pytest.approx(1.6, rel=0.02)
    assert payload["loads"] == ["light", "heavy"]
    assert payload["spacing_m"] == pytest.approx(0.08, rel=1e-3)
    assert payload["r_squared"] > 0.999
    status, out, _ = run(["calibrate", "--markers", str(path), "--spacing", "0.08"], capsys)
    assert status == 0 and "N m/deg per 80 mm" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["inverse", "--ei", "7", "--target", "0.7", "-0.5"], "beyond the reach"),
        (["inverse", "--ei", "7", "--target", "0.5", "-0.3", "--method", "p-controller",
          "--target-angle", "-40"], "--target-angle needs --method exact"),
        (["inverse", "--ei", "7", "--target", "0.5", "-0.3", "--method", "p-controller",
          "--gain", "-1"], "gain k_e must be a positive"),
        (["calibrate", "--markers", "missing.csv"], "does not exist"),
    ],
)
def test_bad_input_exits_with_one_line(argv, message, capsys, tmp_path, monkeypatch):
    """Bad input: exit status 2, one line on stderr naming the problem, nothing on stdout."""
    monkeypatch.chdir(tmp_path)
    status, out, err = run(argv, capsys)
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1 and message in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("load,Fx,Fy,x,y\na,0,-10,0,0\n", "expected exactly load,fx,fy,x,y"),
        ("load,fx,fy,x,y\na,0,-10,0,0\na,0,-10,0.08,0\n", "at least 3 markers"),
        ("load,fx,fy,x,y\na,0,0,0,0\na,0,0,0.08,0\na,0,0,0.16,0\n", "zero tip force"),
        ("load,fx,fy,x,y\na,0,-10,0,0\na,0,-10,0.16,0\na,0,-10,0.08,0\n", "ordered from clamp"),
    ],
)
def test_bad_markers_file_exits_with_one_line(text, message, capsys, tmp_path):
    """Bad markers files: exit status 2, one line naming the problem, nothing written."""
    path = tmp_path / "markers.csv"
    path.write_text(text)
    status, out, err = run(["calibrate", "--markers", str(path)], capsys)
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1 and message in err and "Traceback" not in err
    assert [p.name for p in tmp_path.iterdir()] == ["markers.csv"]
