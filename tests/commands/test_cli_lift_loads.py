"""``pinprbm lift``: where the device's load goes, the joint table, the OpenSim loads."""

import contextlib
import io
import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from pinprbm.commands import main
from pinprbm.lift.joint_table import JOINTS
from tests.commands.test_cli_lift import _csv_columns


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """stoop1 with the exoskeleton as `pinprbm lift` runs it: summary, CSV, report, OpenSim.

    On the raw inverse dynamics (``--no-residual-reduction``), so that the run without the
    device is the session's fixture; the reduction changes the model, not these tables' code.
    """
    out = tmp_path_factory.mktemp("lift")
    argv = ["lift", "--no-residual-reduction", "--out", str(out / "loads.csv"),
            "--report", str(out / "report.json"), "--opensim-loads", str(out)]
    with contextlib.redirect_stdout(io.StringIO()) as text:
        assert main(argv) in (0, 3)
    return {"summary": text.getvalue(), "csv": _csv_columns(out / "loads.csv"),
            "report": json.loads((out / "report.json").read_text()), "dir": out}


def _printed_joints(summary: str) -> dict:
    """Each joint's (without, with, change) of the summary's joint table."""
    rows = {}
    for name, _ in JOINTS:
        found = re.search(rf"^\s+{name}\s+([\d.]+) N m\s+([\d.]+) N m\s+([+-][\d.]+) %$",
                          summary, re.M)
        assert found, name
        rows[name] = tuple(float(x) for x in found.groups())
    return rows


def test_the_joint_table_is_that_of_the_csv_columns(run, measured_lifts):
    """Each joint's printed and reported peaks are max |<joint>_moment| of the CSV's columns.

    The CSV holds the run with the device; the run without it is the session's same run
    (`measured_lifts`, the box measured as the command does).
    """
    bare, _ = measured_lifts
    printed, reported = _printed_joints(run["summary"]), run["report"]["joints"]
    assert [row["joint"] for row in reported] == [joint for _, joint in JOINTS]
    for (name, joint), row in zip(JOINTS, reported, strict=True):
        with_device = np.nanmax(np.abs(run["csv"][f"{joint}_moment"]))
        without = np.nanmax(np.abs(bare.moment(joint)))
        change = 100 * (with_device / without - 1)
        assert printed[name] == pytest.approx((without, with_device, change), abs=0.051)
        assert (row["without_Nm"], row["with_device_Nm"], row["change_percent"]) == \
            pytest.approx((without, with_device, change), abs=1e-3)  # 6 digits


def test_the_printed_load_path_is_that_of_the_csv(run):
    """The summary's and the report's shares at the glove load's peak are the CSV's there."""
    csv, path = run["csv"], run["report"]["load_path"]
    k = int(np.nanargmax(csv["exo_glove_load_N"]))
    peak = path["at_peak"]
    assert peak["frame"] == k
    assert (peak["glove_N"], peak["held_N"], peak["root_N"]) == pytest.approx(
        (csv["exo_glove_load_N"][k], csv["exo_load_to_held_N"][k],
         csv["exo_load_to_root_N"][k]), abs=1e-3)
    assert peak["root_percent"] == pytest.approx(csv["exo_load_to_root_percent"][k], abs=1e-3)
    line = re.search(r"at its peak \([\d.]+ s\) (-?\d+) N at the gloves -> to the "
                     r"left_foot\+right_foot (-?\d+) N \((-?\d+) %\), into the pelvis (-?\d+) N",
                     run["summary"])
    assert line, run["summary"]
    assert [float(x) for x in line.groups()] == pytest.approx(
        [peak["glove_N"], peak["held_N"], peak["held_percent"], peak["root_N"]], abs=0.51)


def test_the_opensim_loads_name_every_interface_with_columns_of_the_mot(run):
    """The .xml parses, names every load with identifiers whose columns the .mot has."""
    root = ET.parse(run["dir"] / "exoskeleton_loads.xml").getroot()
    assert root.tag == "OpenSimDocument"
    forces = root.findall("./ExternalLoads/objects/ExternalForce")
    names = [force.get("name") for force in forces]
    assert names == ["pelvis", "left_foot", "right_foot", "left_glove", "right_glove",
                     "hardware_left_foot", "hardware_right_foot"]
    bodies = {force.get("name"): force.findtext("applied_to_body") for force in forces}
    assert bodies["pelvis"] == "pelvis" and bodies["left_foot"] == "calcn_l"
    assert bodies["right_glove"] == "hand_r"
    lines = (run["dir"] / "exoskeleton_loads.mot").read_text().splitlines()
    end = lines.index("endheader")
    header = dict(line.split("=") for line in lines[1:end] if "=" in line)
    columns = lines[end + 1].split("\t")
    rows = [line.split("\t") for line in lines[end + 2:]]
    assert int(header["nColumns"]) == len(columns) and int(header["nRows"]) == len(rows)
    assert all(len(row) == len(columns) for row in rows)
    for force in forces:
        assert force.findtext("force_expressed_in_body") == "ground"
        assert force.findtext("point_expressed_in_body") == "ground"
        for tag, suffixes in (("force_identifier", "xyz"), ("point_identifier", "xyz"),
                              ("torque_identifier", "xyz")):
            prefix = force.findtext(tag)
            kind = "v" if tag == "force_identifier" else "p" if tag == "point_identifier" else ""
            for axis in suffixes:
                assert f"{prefix}{axis}" in columns, (force.get("name"), tag)
            assert prefix.endswith(kind if kind else "_")
    data = np.array(rows, dtype=float)
    column = {name: data[:, i] for i, name in enumerate(columns)}
    csv = run["csv"]
    # OpenSim's Y up is pinprbm's Z; its Z (right) is pinprbm's -Y (left)
    np.testing.assert_allclose(column["pelvis_force_vy"], csv["exo_pelvis_fz"], atol=1e-4)
    np.testing.assert_allclose(column["left_glove_force_vz"], -csv["exo_left_glove_fy"],
                               atol=1e-4)
    np.testing.assert_allclose(column["left_foot_force_pz"], -csv["exo_left_foot_py"],
                               atol=1e-5)
    np.testing.assert_allclose(column["hardware_left_foot_force_vy"], -0.3 * 9.81, rtol=1e-5)


def test_opensim_loads_without_the_device_or_a_directory_are_refused(tmp_path, capsys):
    """--opensim-loads with --no-exo, or into no directory: one line each, exit 2."""
    assert main(["lift", "--no-exo", "--opensim-loads", str(tmp_path)]) == 2
    assert "drop --no-exo" in capsys.readouterr().err
    assert main(["lift", "--opensim-loads", str(tmp_path / "none")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_opensim_loads_into_a_file_or_over_a_directory_or_an_input(tmp_path, capsys):
    """A file given as the folder, a directory where a file goes, an input: about the DIR."""
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert main(["lift", "--opensim-loads", str(afile)]) == 2
    assert "afile is a file, not a directory" in capsys.readouterr().err
    (tmp_path / "exoskeleton_loads.xml").mkdir()
    assert main(["lift", "--opensim-loads", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "exoskeleton_loads.xml is a directory" in err
    assert "give another --opensim-loads directory" in err and "file name" not in err
    c3d = tmp_path / "in" / "exoskeleton_loads.mot"  # a trial file with the output's name
    c3d.parent.mkdir()
    c3d.write_text("x")
    assert main(["lift", "--c3d", str(c3d), "--opensim-loads", str(c3d.parent)]) == 2
    err = capsys.readouterr().err
    assert "input file of --c3d" in err and "give another --opensim-loads directory" in err


def test_the_device_fit_is_said_and_reported_with_the_mounts_points(run):
    """The bundled device is fitted on the trial's first frame, said and reported.

    The summary says by how much each foot mount moved, the report gives the points in the
    feet's frames, nothing acts at the feet on that frame, and the standing moment's check
    names its planes.
    """
    summary, report = run["summary"], run["report"]
    fit = report["device_fit"]["held_tips"]
    assert set(fit) == {"left_foot", "right_foot"}
    assert report["device_fit"]["tilt_deg"] < 10.0  # the subject standing on its first frame
    for name, entry in fit.items():
        assert entry["human_frame"] == name
        assert f"{name} {entry['shift_mm']:.0f} mm" in summary
        assert np.linalg.norm(entry["shift_m"]) * 1e3 == pytest.approx(entry["shift_mm"])
    assert "foot mounts moved to where its strips hang on the trial's first frame" in summary
    checks = {c["name"]: c for c in report["checks"]}
    assert checks["exo_fit_upright"]["value"] == pytest.approx(report["device_fit"]["tilt_deg"])
    assert checks["exo_fit_upright"]["passed"]
    largest = max(entry["shift_mm"] for entry in fit.values())
    assert checks["exo_fit_shift"]["value"] == pytest.approx(largest)
    assert re.search(r"L5/S1 on the subject standing.*; frame \d+: frontal [\d.]+, sagittal "
                     r"[\d.]+, transverse [\d.]+ N m\)", summary)
    for foot in ("left_foot", "right_foot"):  # nothing at the feet in the fitting's posture
        first = [run["csv"][f"exo_{foot}_f{axis}"][0] for axis in "xyz"]
        assert np.linalg.norm(first) < 0.05  # [N]: the solver's tolerance


def test_device_fit_none_keeps_the_fittings_points(tmp_path):
    """--device-fit none: the summary says so and the report has no fit."""
    argv = ["lift", "--no-residual-reduction", "--device-fit", "none", "--out",
            str(tmp_path / "loads.csv"), "--report", str(tmp_path / "report.json")]
    with contextlib.redirect_stdout(io.StringIO()) as text:
        assert main(argv) in (0, 3)
    assert "its fitting's points as they are" in text.getvalue()
    assert json.loads((tmp_path / "report.json").read_text())["device_fit"] is None
