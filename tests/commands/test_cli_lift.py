"""``pinprbm lift`` and ``pinprbm sweep`` as a user runs them: refusals, report, outputs."""

import contextlib
import io
import json
import re
import shutil

import ezc3d
import numpy as np
import pytest

from pinprbm.commands import main
from pinprbm.exo.assembly import robots_dir
from pinprbm.exo.generate import FITTING_NAME, URDF_NAME
from pinprbm.mocap.bundled import BundledTrial, stoop_files


def _refuse_computation(*args, **kwargs):
    raise AssertionError("the trial was computed")


@pytest.fixture
def no_computation(monkeypatch):
    """Make any computation of the trial fail the test: refusals must come before it.

    Each command's own name of lift_inputs is patched: patching the one of _lift_inputs left
    a command imported meanwhile bound to the stand-in for the rest of the session.
    """
    monkeypatch.setattr("pinprbm.lift.pipeline.compute_kinematics", _refuse_computation)
    for command in ("lift", "sweep", "uncertainty"):
        monkeypatch.setattr(f"pinprbm.commands.{command}.lift_inputs", _refuse_computation)


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def _stoop(name):
    c3d, forces, box = stoop_files(name)
    return ["--c3d", str(c3d), "--forces", str(forces), "--box", str(box)]


def test_output_equal_to_the_force_file_is_refused(tmp_path, capsys, bundled):
    """--out equal to --forces exits 2 with one line and leaves the force file as it was."""
    forces = tmp_path / "f.csv"
    forces.write_bytes(bundled.forces.read_bytes())
    before = forces.read_bytes()
    argv = ["lift", "--no-exo", "--c3d", str(bundled.c3d), "--forces", str(forces),
            "--out", str(forces)]
    assert main(argv) == 2
    assert "is the input file of --forces" in _one_error_line(capsys)
    assert forces.read_bytes() == before


def test_output_linked_to_an_input_is_refused_in_sweep(tmp_path, capsys, bundled, no_computation):
    """Pinprbm sweep refuses an --out that is a link to its --box input."""
    link = tmp_path / "out.csv"
    link.symlink_to(bundled.box)
    argv = ["sweep", "--c3d", str(bundled.c3d), "--box", str(bundled.box), "--out", str(link)]
    assert main(argv) == 2
    assert "is the input file of --box" in _one_error_line(capsys)


def _device_copy(tmp_path):
    """A copy of the bundled device's folder: its URDF with the fitting beside it."""
    device = tmp_path / "device"
    device.mkdir()
    for name in (URDF_NAME, FITTING_NAME):
        shutil.copy(robots_dir() / name, device / name)
    return device


def test_report_over_the_fitting_found_beside_the_urdf_is_refused(tmp_path, capsys,
                                                                  no_computation):
    """--report on the fitting read from beside --exoskeleton (not named): refused, kept whole."""
    device = _device_copy(tmp_path)
    fitting = device / FITTING_NAME
    before = fitting.read_bytes()
    argv = ["lift", "--exoskeleton", str(device / URDF_NAME), "--report", str(fitting),
            "--out", str(tmp_path / "x.csv")]
    assert main(argv) == 2
    assert "is the input file of --exoskeleton's fitting" in _one_error_line(capsys)
    assert fitting.read_bytes() == before


def test_the_file_beside_the_urdf_is_free_when_another_fitting_is_named(tmp_path, no_computation):
    """With --fitting named, the file beside the URDF is not read: it may be the report."""
    device = _device_copy(tmp_path)
    other = tmp_path / "worn.json"
    shutil.copy(device / FITTING_NAME, other)
    argv = ["lift", "--exoskeleton", str(device / URDF_NAME), "--fitting", str(other),
            "--report", str(device / FITTING_NAME), "--out", str(tmp_path / "x.csv")]
    with pytest.raises(AssertionError, match="the trial was computed"):  # past every check
        main(argv)


@pytest.mark.parametrize(
    ("argv", "read_by"),
    [(["lift", "--report", str(robots_dir() / FITTING_NAME)], "the bundled device"),
     (["lift", "--plot", "p.png", "--out", str(BundledTrial().published_bottom_up)],
      "the bundled trial"),
     (["sweep", "lower_pieces=5", "--out", str(BundledTrial().published_top_down)],
      "the bundled trial")],
)
def test_outputs_over_the_bundled_files_a_run_reads_are_refused(argv, read_by, tmp_path,
                                                                capsys, monkeypatch,
                                                                no_computation):
    """The bundled device's fitting and the published curves the plot reads are inputs too."""
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert f"is the input file of {read_by}" in _one_error_line(capsys)


def test_report_into_an_unwritable_directory_is_refused_first(tmp_path, capsys, monkeypatch,
                                                               no_computation):
    """A --report in a directory that cannot be written exits 2 before the run, writing nothing."""
    import os

    real = os.access
    locked = tmp_path / "locked"
    locked.mkdir()
    monkeypatch.setattr(os, "access", lambda p, m: False if str(p) == str(locked) else real(p, m))
    argv = ["lift", "--no-exo", "--out", str(tmp_path / "loads.csv"), "--report",
            str(locked / "r.json")]
    assert main(argv) == 2
    assert "--report" in _one_error_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["locked"]


def test_duplicated_force_row_exits_2_and_writes_nothing(tmp_path, capsys, bundled):
    """A force file with one row duplicated exits 2 naming the row, and writes nothing."""
    rows = np.loadtxt(bundled.forces, delimiter=",")
    forces = tmp_path / "dup.csv"
    np.savetxt(forces, np.insert(rows, 100, rows[99], axis=0), delimiter=",", fmt="%.9g")
    out = tmp_path / "loads.csv"
    argv = ["lift", "--no-exo", "--c3d", str(bundled.c3d), "--forces", str(forces),
            "--out", str(out), "--report", str(tmp_path / "r.json")]
    assert main(argv) == 2
    assert "line 101" in _one_error_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dup.csv"]


@pytest.mark.parametrize(
    ("extra", "words"),
    [(["--static-forces", "x.csv"], "--static-forces needs --static"),
     (["--cutoff", "1.5"], "below 2 Hz"),
     (["--cutoff", "-1e1"], "--cutoff must be a finite positive number"),
     (["--box-mass", "-5e1"], "--box-mass must be a finite number >= 0"),
     (["--box-mass", "-inf"], "--box-mass must be a finite number >= 0"),
     (["--subject-mass", "-8.1E+1"], "--subject-mass must be a finite positive number"),
     (["--subject-mass", "5"], "--subject-mass 5 kg is not a person's"),
     (["--max-gap", "-3"], "--max-gap must be 0 or more"),
     (["--plates-with-device"], "--plates-with-device says the plates hold the device's weight, "
      "but --no-exo leaves the device out"),
     (["--device-fit", "none"], "--device-fit none says how the exoskeleton is fitted to the "
      "subject, but --no-exo leaves it out; drop one")],
)
def test_bad_options_are_refused_before_the_run(tmp_path, capsys, monkeypatch, extra, words):
    """Bad option values (negative numbers in any notation too) exit 2 with one line, no output."""
    monkeypatch.setattr("pinprbm.lift.pipeline.compute_kinematics", _refuse_computation)
    assert main(["lift", "--no-exo", "--out", str(tmp_path / "loads.csv"), *extra]) == 2
    assert words in _one_error_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_cutoff_above_half_the_rate_is_refused_before_the_run(tmp_path, capsys, monkeypatch):
    """A cut-off of 30 Hz for a 50 Hz trial exits 2 before any computation."""
    monkeypatch.setattr("pinprbm.lift.pipeline.compute_kinematics", _refuse_computation)
    assert main(["lift", "--no-exo", "--out", str(tmp_path / "l.csv"), "--cutoff", "30"]) == 2
    assert "below half the frame rate (25 Hz)" in _one_error_line(capsys)


def test_plates_option_of_the_wrong_count_is_refused(tmp_path, capsys, monkeypatch):
    """--plates with one role for a file of two plates exits 2 naming both counts."""
    monkeypatch.setattr("pinprbm.lift.pipeline.compute_kinematics", _refuse_computation)
    assert main(["lift", "--no-exo", "--out", str(tmp_path / "l.csv"), "--plates", "feet"]) == 2
    assert "gives 1 roles but the force data has 2 plates" in _one_error_line(capsys)


def test_plates_option_that_puts_the_feet_on_the_box_plate_is_refused(tmp_path, capsys,
                                                                       monkeypatch):
    """--plates feet,box on a file whose plate 1 is the box's: refused, the feet carry nothing."""
    monkeypatch.setattr("pinprbm.lift.pipeline.compute_kinematics", _refuse_computation)
    argv = ["lift", "--no-exo", "--out", str(tmp_path / "l.csv"), "--plates", "feet,box"]
    assert main(argv) == 2
    assert "carry -0 N at the start" in _one_error_line(capsys)


def test_a_moving_trial_as_static_trial_is_refused(tmp_path, capsys, monkeypatch):
    """stoop2 given as its own static trial is refused: its markers move, it is not standing."""
    monkeypatch.setattr("pinprbm.lift.pipeline.compute_kinematics", _refuse_computation)
    c3d = stoop_files("stoop2")[0]
    argv = ["lift", "--no-exo", *_stoop("stoop2"), "--static", str(c3d), "--subject-mass", "80",
            "--out", str(tmp_path / "l.csv")]
    assert main(argv) == 2
    assert "not quiet standing" in _one_error_line(capsys)


@pytest.fixture(scope="module")
def stoop2_run(tmp_path_factory):
    """``pinprbm lift --no-exo`` on stoop2 with only its three lab files, and its report."""
    directory = tmp_path_factory.mktemp("stoop2")
    report = directory / "report.json"
    argv = ["lift", "--no-exo", *_stoop("stoop2"), "--out", str(directory / "loads.csv"),
            "--report", str(report)]
    status = main(argv)
    return status, json.loads(report.read_text())


def test_stoop2_from_the_lab_files_measures_the_box(stoop2_run):
    """stoop2 with no --box-mass and no --static: the box is measured at 14-16 kg."""
    status, report = stoop2_run
    assert status == 0
    assert report["box_mass_source"] == "measured" and 14.0 <= report["box_mass_kg"] <= 16.0
    assert report["plates"] == {"plate1": "box", "plate2": "feet"}


def test_stoop2_passes_the_marker_and_residual_force_checks(stoop2_run):
    """stoop2 converges in every frame and passes every marker check and the residual force."""
    _, report = stoop2_run
    assert report["ik_converged_frames"] == report["frames"] == 196
    checks = {c["name"]: c for c in report["checks"]}
    for name in ("ik_unconverged_frames", "marker_error_max", "marker_error_rms",
                 "pelvis_residual_force"):
        assert checks[name]["passed"], checks[name]


def test_standing_trial_loads_both_feet(tmp_path, capsys, bundled):
    """The standing trial as --c3d with its own forces: one plate per foot, small residual."""
    out = tmp_path / "loads.csv"
    argv = ["lift", "--no-exo", "--c3d", str(bundled.static_c3d), "--forces",
            str(bundled.static_forces), "--out", str(out), "--report", str(tmp_path / "r.json")]
    assert main(argv) == 0
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["plates"] == {"plate1": "left_foot", "plate2": "right_foot"}
    assert report["box_mass_source"] == "none" and report["box_mass_kg"] is None
    header = out.read_text().splitlines()[0].split(",")
    values = np.loadtxt(out, delimiter=",", skiprows=1)
    force = values[:, [header.index(f"pelvis_residual_f{a}_N") for a in "xyz"]]
    assert np.max(np.linalg.norm(force, axis=1)) < 0.05 * 801.0


def test_500_kg_box_warns_and_strict_exits_3_with_outputs_written(tmp_path, capsys):
    """--box-mass 500 writes its outputs, warns on stderr; with --strict the exit status is 3."""
    out, report = tmp_path / "loads.csv", tmp_path / "r.json"
    argv = ["lift", "--no-exo", "--box-mass", "500", "--out", str(out), "--report", str(report)]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "warning: given box mass 500 kg against 14.9 kg measured" in err
    assert main([*argv, "--strict"]) == 3
    checks = {c["name"]: c for c in json.loads(report.read_text())["checks"]}
    assert not checks["box_mass"]["passed"] and not checks["pelvis_residual_force"]["passed"]
    assert out.exists()


def test_a_failing_plot_leaves_the_other_outputs_as_they_were(tmp_path, capsys, monkeypatch):
    """When the plot cannot be made, the CSV and the report keep their old content."""
    out, report = tmp_path / "loads.csv", tmp_path / "r.json"
    out.write_text("old loads")
    report.write_text("old report")

    def broken_plot(*args, **kwargs):
        from pinprbm.errors import InvalidInputError

        raise InvalidInputError("the plot could not be drawn")

    monkeypatch.setattr("pinprbm.commands.lift._plot", broken_plot)
    argv = ["lift", "--no-exo", "--out", str(out), "--report", str(report), "--plot",
            str(tmp_path / "p.png")]
    assert main(argv) == 2
    assert out.read_text() == "old loads" and report.read_text() == "old report"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["loads.csv", "r.json"]


def test_summary_names_convergence_and_worst_marker(tmp_path, capsys):
    """The summary says how many frames converged and which marker and frame fit worst."""
    assert main(["lift", "--no-exo", "--out", str(tmp_path / "loads.csv")]) == 0
    out = capsys.readouterr().out
    assert "inverse kinematics: 181/181 frames converged" in out
    assert "largest marker error (" in out and "frame " in out
    assert "plates: plate1 box, plate2 feet (from the data)" in out
    assert "box: 14.9 kg measured from the box plate" in out


def test_summary_times_add_both_runs_and_count_the_shared_kinematics_once():
    """The wall-time line's stages: each run's own work added, the one inverse kinematics once."""
    from types import SimpleNamespace

    from pinprbm.commands.lift import _stage_times

    shared = {"inverse_kinematics": 0.2, "filtering": 0.01}
    kinematics = SimpleNamespace(timings=shared)
    baseline = SimpleNamespace(timings={**shared, "external_loads": 0.008,
                                        "inverse_dynamics": 0.03})
    with_exo = SimpleNamespace(timings={**shared, "external_loads": 0.0, "exoskeleton": 0.25,
                                        "inverse_dynamics": 0.04})
    times = _stage_times(kinematics, baseline, with_exo)
    assert list(times) == list(with_exo.timings)  # the pipeline's order
    assert times == pytest.approx({"inverse_kinematics": 0.2, "filtering": 0.01,
                                   "external_loads": 0.008, "exoskeleton": 0.25,
                                   "inverse_dynamics": 0.07})
    assert _stage_times(kinematics, baseline, baseline) == baseline.timings  # --no-exo


def _c3d_without(bundled, tmp_path, names):
    """The bundled trial's C3D with the markers `names` missing in every frame."""
    c3d = ezc3d.c3d(str(bundled.c3d))
    labels = c3d["parameters"]["POINT"]["LABELS"]["value"]
    points = c3d["data"]["points"]
    for name in names:
        points[:3, labels.index(name), :] = np.nan
    c3d["data"]["points"] = points
    path = tmp_path / "trial.c3d"
    c3d.write(str(path))
    return path


def _lab_files(bundled, c3d, forces=None):
    return ["--c3d", str(c3d), "--forces", str(forces or bundled.forces), "--box", str(bundled.box)]


@pytest.mark.parametrize(
    ("missing", "extra", "words", "not_words"),
    [("all", [], "holds no marker positions: each of its 38 markers", "--plates"),
     ("all", ["--plates", "box,feet"], "holds no marker positions", "roles"),
     (["LASI"], [], "marker LASI is missing in every frame of trial.c3d", "trim"),
     (["LKNE"], [], "has no position of LKNE in any frame; without --static the subject is "
      "scaled on the trial's first 10 frames", "trim"),
     (["LHEE"], ["--static", str(BundledTrial().static_c3d), "--static-forces",
                 str(BundledTrial().static_forces)],
      "has no position of LHEE in any frame, and the plates' roles are read from the feet "
      "markers", "cannot be given roles")],
)
def test_missing_markers_are_named_before_what_depends_on_them(missing, extra, words, not_words,
                                                               bundled, tmp_path, capsys,
                                                               monkeypatch):
    """A marker in no frame is named with a fix that exists, before the plates read from it.

    LHEE with a static trial of its own, so that the subject does not need it.
    """
    monkeypatch.setattr("pinprbm.lift.pipeline.compute_kinematics", _refuse_computation)
    from pinprbm.mocap.trial import read_c3d

    names = read_c3d(bundled.c3d).marker_names if missing == "all" else missing
    c3d = _c3d_without(bundled, tmp_path, names)
    argv = ["lift", "--no-exo", *_lab_files(bundled, c3d), *extra, "--out",
            str(tmp_path / "l.csv")]
    assert main(argv) == 2
    line = _one_error_line(capsys)
    assert words in line and not_words not in line


@pytest.mark.parametrize("option", ["--forces", "--static-forces"])
def test_force_data_all_zero_are_named_not_the_roles(option, bundled, tmp_path, capsys,
                                                      monkeypatch):
    """A force CSV of zeros (with --plates given): that file carries no load; no role is blamed."""
    monkeypatch.setattr("pinprbm.lift.pipeline.compute_kinematics", _refuse_computation)
    source = bundled.forces if option == "--forces" else bundled.static_forces
    rows = np.loadtxt(source, delimiter=",")
    rows[:, 1:] = 0.0
    zero = tmp_path / "zero.csv"
    np.savetxt(zero, rows, delimiter=",", fmt="%.9g")
    files = {"--forces": bundled.forces, "--static-forces": bundled.static_forces} | {option: zero}
    argv = ["lift", "--no-exo", "--c3d", str(bundled.c3d), "--box", str(bundled.box), "--static",
            str(bundled.static_c3d), *[str(w) for pair in files.items() for w in pair],
            "--plates", "box,feet", "--out", str(tmp_path / "l.csv")]
    assert main(argv) == 2
    line = _one_error_line(capsys)
    assert f"force file {zero} carries no load" in line and "roles" not in line


def _csv_columns(path):
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    values = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    return {name: values[:, i] for i, name in enumerate(header)}


def test_muscle_summary_peaks_are_those_of_the_csv_and_the_report(tmp_path, capsys):
    """The summary's muscle-model peaks are the CSV columns' and the report's, every frame solved.

    stoop1 with the exoskeleton: the CSV holds the run with it, so its compression and shear
    columns' largest values are the summary's "with" peaks, and the report's; the report's
    change is the "with" peak against the "without" one.
    """
    out, report = tmp_path / "loads.csv", tmp_path / "report.json"
    assert main(["lift", "--out", str(out), "--report", str(report)]) in (0, 3)
    text = capsys.readouterr().out
    compression = [float(x) for x in re.findall(
        r"peak L5/S1 compression with the lumbar muscles (\d+) N", text)]
    shear = [float(x) for x in re.findall(
        r"peak L5/S1 shear with the lumbar muscles: (\d+) N anterior", text)]
    assert len(compression) == len(shear) == 2
    columns, spine = _csv_columns(out), json.loads(report.read_text())["spine"]
    assert compression[1] == pytest.approx(np.nanmax(columns["l5s1_muscles_compression_N"]),
                                           abs=0.5)
    assert shear[1] == pytest.approx(np.nanmax(columns["l5s1_muscles_shear_anterior_N"]), abs=0.5)
    assert compression[0] == pytest.approx(spine["without_device"]["compression_N"], abs=0.5)
    assert compression[1] == pytest.approx(spine["with_device"]["compression_N"], abs=0.5)
    change = 100 * (spine["with_device"]["compression_N"]
                    / spine["without_device"]["compression_N"] - 1)
    assert spine["change_percent"]["compression"] == pytest.approx(change)
    assert "181/181 frames solved without the exoskeleton" in text
    assert "181/181 frames solved with the exoskeleton" in text
    assert columns["l5s1_muscles_solved"].all()
    # the muscles' capacity where the reserve is largest, and the rhythm, are the report's
    capacity = float(re.search(r"make at most (\d+) N m of extension", text).group(1))
    assert capacity == pytest.approx(spine["without_device"]["extension_capacity_Nm"], abs=0.5)
    rhythm = float(re.search(r"lumbar rhythm L5/S1 ([\d.]+) %", text).group(1))
    assert rhythm == pytest.approx(100 * spine["l5s1_share"], abs=0.05)


def test_spine_model_extensor_leaves_the_muscles_out(tmp_path, capsys):
    """--spine-model extensor: no muscle columns, a null report entry, the summary says so."""
    out, report = tmp_path / "loads.csv", tmp_path / "report.json"
    argv = ["lift", "--no-exo", "--spine-model", "extensor", "--out", str(out), "--report",
            str(report)]
    assert main(argv) in (0, 3)
    assert "lumbar muscles: not computed" in capsys.readouterr().out
    assert not [name for name in _csv_columns(out) if "muscles" in name]
    assert json.loads(report.read_text())["spine"] is None


def test_an_unknown_spine_model_is_refused_before_the_run(tmp_path, capsys, monkeypatch):
    """--spine-model disc: one line naming the option and its two values, no output."""
    monkeypatch.setattr("pinprbm.lift.pipeline.compute_kinematics", _refuse_computation)
    argv = ["lift", "--no-exo", "--spine-model", "disc", "--out", str(tmp_path / "l.csv")]
    assert main(argv) == 2
    assert "--spine-model must be muscles or extensor" in _one_error_line(capsys)
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def stoop1_reduced_and_raw(tmp_path_factory):
    """``pinprbm lift --no-exo`` on stoop1: by default, and with --no-residual-reduction."""
    directory = tmp_path_factory.mktemp("reduction")
    runs = []
    for extra in ([], ["--no-residual-reduction"]):
        report = directory / f"report{len(extra)}.json"
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            status = main(["lift", "--no-exo", *extra, "--out", str(directory / "loads.csv"),
                           "--report", str(report)])
        runs.append((status, out.getvalue(), json.loads(report.read_text())))
    return runs


def test_no_residual_reduction_is_the_raw_path_the_default_reports_before_and_after(
        stoop1_reduced_and_raw):
    """--no-residual-reduction: the raw checks (the moment fails); by default, before -> after.

    The default run's report gives the raw run's checks as "before": those of the
    --no-residual-reduction run, and its own checks as "after"; the L5/S1 peak before is the
    raw run's peak.
    """
    (status, text, report), (raw_status, raw_text, raw) = stoop1_reduced_and_raw
    assert status == raw_status == 0
    assert raw["residual_reduction"] is None
    assert "residual reduction: not run (--no-residual-reduction)" in raw_text
    raw_checks = {c["name"]: c for c in raw["checks"]}
    assert not raw_checks["pelvis_residual_moment"]["passed"]  # 1.35 % against 1 %
    checks = {c["name"]: c for c in report["checks"]}
    assert all(c["passed"] for c in report["checks"]), report["checks"]
    entry = report["residual_reduction"]
    for check in entry["checks"]:
        assert check["before"] == pytest.approx(raw_checks[check["name"]]["value"], rel=1e-9)
        assert check["after"] == pytest.approx(checks[check["name"]]["value"], rel=1e-9)
    peak = re.search(r"peak L5/S1 extension moment ([\d.]+) N m", raw_text)[1]
    (without,) = entry["l5s1_extension_peak"]
    assert without["before_Nm"] == pytest.approx(float(peak), abs=0.05)
    assert f"raw {float(peak):.1f} -> reduced" in text
    assert len(entry["segments"]) == 16


def test_the_device_fit_choices_are_the_librarys():
    """--device-fit offers the fits TrialExoskeleton knows, no more and no fewer."""
    from pinprbm.commands import lift
    from pinprbm.exo.standing_fit import DEVICE_FITS

    assert lift.DEVICE_FITS == DEVICE_FITS
