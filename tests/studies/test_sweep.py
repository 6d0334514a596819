"""Design sweeps: parameters and values, the runs' outcomes, local processes and Dask."""

import csv
import math
import socket
from dataclasses import fields, replace
from types import SimpleNamespace

import numpy as np
import pytest

from pinprbm.commands import main
from pinprbm.errors import InvalidInputError, NotFoundError, PinprbmError, SchedulerError
from pinprbm.exo.assembly import ExoskeletonOptions, bundled_device
from pinprbm.lift.pipeline import LiftOptions, compute_kinematics
from pinprbm.studies.executors import connect, dask_executor
from pinprbm.studies.sampling import Range, draw
from pinprbm.studies.sweep import (
    PARAMETERS,
    Design,
    SweepInputs,
    SweepStudy,
    designs_of,
    outcomes,
    parse_assignment,
    plan,
    run_design,
    run_sweep,
)

SHORT = (0, 20)  # frames of the quick runs


@pytest.fixture(scope="module")
def inputs(stoop_trial, subject):
    """Return the bundled trial and subject as a sweep's shared inputs (box mass measured)."""
    return SweepInputs(stoop_trial, subject, LiftOptions())


def _read(path):
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


def _same(csv_row, row):
    """Whether a CSV row holds the text and numbers of a row (6 significant digits), times aside."""
    for name, value in row.items():
        if name.endswith("time_s") and name != "peak_l5s1_time_s":
            continue
        if isinstance(value, str):
            assert csv_row[name] == value, name
        else:
            assert float(csv_row[name]) == pytest.approx(value, rel=1e-5, abs=1e-9), name
    return True


def _assert_rows_equal(row, expected, tolerance):
    """The same text columns (status...), numbers equal to `tolerance` (NaN to NaN)."""
    text = {name for name, value in expected.items() if isinstance(value, str)}
    assert {k: row[k] for k in text} == {k: expected[k] for k in text}
    numbers = {k: v for k, v in expected.items() if k not in text}
    assert {k: row[k] for k in numbers} == pytest.approx(numbers, rel=tolerance, abs=tolerance,
                                                         nan_ok=True)


def test_values_are_ranges_lists_or_one_value():
    """start:stop:count is linear and inclusive, a,b,c a list, pieces whole numbers."""
    _, values = parse_assignment("lower_stiffness=1.2:2.0:5")
    np.testing.assert_allclose(values, [1.2, 1.4, 1.6, 1.8, 2.0])
    assert parse_assignment("lower_pieces=5,10,20")[1] == [5, 10, 20]
    assert parse_assignment("lower_pieces=5:40:8")[1] == [5, 10, 15, 20, 25, 30, 35, 40]
    assert parse_assignment("string_rest_length=0.8")[1] == [0.8]
    assert parse_assignment("layout=mid,end")[1] == ["mid", "end"]


def test_interface_rates_are_given_per_degree_and_stored_per_radian():
    """pelvis_sagittal_stiffness=3 N m/deg is the bundled URDF's 171.887 N m/rad."""
    options = Design((("pelvis_sagittal_stiffness", 3.0),)).exoskeleton_options()
    default = {s.joint: s.stiffness for s in bundled_device().springs}
    joint = "exo_pelvis_interface_sagittal"
    assert options.interface_stiffness[joint] == pytest.approx(default[joint], rel=1e-6)


def test_every_parameter_reaches_an_existing_option_or_joint():
    """Each parameter names an ExoskeletonOptions, Discretisation or LiftOptions field, or a joint.

    A lift option may be a field of one of its fields (``spine.max_stress``).
    """
    from pinprbm.exo.generate import Discretisation

    joints = {s.joint for s in bundled_device().springs}
    exo_fields = {f.name for f in fields(ExoskeletonOptions)} | {
        f.name for f in fields(Discretisation)}
    lift = LiftOptions()
    for p in PARAMETERS.values():
        owner, _, name = (p.lift_option or "").rpartition(".")
        lift_fields = {f.name for f in fields(getattr(lift, owner) if owner else lift)}
        assert (p.option in exo_fields) or (name in lift_fields) or p.joints, p.name
        assert set(p.joints) <= joints, p.name


def test_the_cutoff_has_the_command_lines_lower_limit():
    """A swept cut-off is refused below 2 Hz, as --cutoff is (tests/commands/test_cli_lift.py)."""
    with pytest.raises(InvalidInputError, match="cutoff must be >= 2"):
        plan(["cutoff=1.5,6"])
    assert plan(["cutoff=4:8:3"])[2].lift_options(LiftOptions()).cutoff == 8.0


def test_plan_is_every_combination_and_the_baseline():
    """Two parameters of 2 and 3 values give 6 designs, the first varying slowest, + baseline."""
    designs = plan(["lower_pieces=5,10", "string_rest_length=0.78:0.82:3"], baseline=True)
    assert len(designs) == 7 and not designs[-1].worn and designs[-1].values == ()
    assert [dict(d.values)["lower_pieces"] for d in designs[:6]] == [5, 5, 5, 10, 10, 10]
    box = plan(["box_mass=10,15", "lower_pieces=5"], baseline=True)
    assert [d.values for d in box if not d.worn] == [(("box_mass", 10.0),),
                                                             (("box_mass", 15.0),)]


@pytest.mark.parametrize(
    "assignment, words",
    [
        ("stiffness=1,2", "known sweep parameters: box_mass"),
        ("lower_stiffness=1.2:2.0:0", "empty range"),
        ("lower_stiffness=", "no values"),
        ("lower_stiffness=1.2,abc", "'abc' is not a number"),
        ("lower_stiffness=1:2", "start:stop:count"),
        ("lower_stiffness=1:2:x", "must be a whole number"),
        ("lower_pieces=5:40:4", "whole numbers"),
        ("string_rest_length=-1", "must be > 0"),
        ("lower_stiffness=1e-9", r"must be >= 0.01 and <= 500 \[N m/deg\], got 1e-09 \(softer"),
        ("upper_stiffness=1e9", r"must be >= 0.01 and <= 500 \[N m/deg\], got 1e\+09"),
        ("extensor_moment_arm=0.05,5", r"must be >= 0.02 and <= 0.2 \[m\], got 5"),
        ("extensor_moment_arm=0.001", r"must be >= 0.02 and <= 0.2 \[m\], got 0.001"),
        ("layout=middle", "one of mid, end"),
        ("lower_stiffness", "not NAME=VALUES"),
    ],
)
def test_bad_values_are_named(assignment, words):
    """A malformed, empty, unknown or out-of-range assignment raises a PinprbmError saying so."""
    with pytest.raises(InvalidInputError, match=words):
        plan([assignment])


def test_unknown_parameter_lists_the_known_ones():
    """An unknown parameter's error lists every known parameter."""
    with pytest.raises(NotFoundError) as error:
        plan(["lower_stifness=1"])
    assert all(name in str(error.value) for name in PARAMETERS)


def test_stiffer_lower_springs_load_the_interfaces_more(inputs):
    """Stiffer lower springs: larger peak foot forces and string tensions, lower L5/S1 peak."""
    designs = plan(["lower_stiffness=1.2,1.6,2.0"])
    rows = run_sweep(inputs, designs, frames=(0, 100))  # standing start and the deep stoop
    assert all(r["frames_converged"] == r["frames"] == 100 for r in rows)
    for name in ("peak_left_foot_force_N", "peak_right_foot_force_N",
                 "peak_left_string_tension_N", "peak_right_string_tension_N"):
        values = [r[name] for r in rows]
        assert np.all(np.diff(values) > 0), (name, values)
    assert np.all(np.diff([r["peak_l5s1_extension_Nm"] for r in rows]) < 0)


def test_designs_share_the_kinematics_they_have_in_common(stoop_trial, subject, monkeypatch):
    """One IK a cut-off, kept by value: equal inputs built anew share it, moved markers do not.

    The rows equal runs that computed everything themselves; the reused IK costs 0 s; the
    inputs themselves hold nothing more after the runs than before.
    """
    import pinprbm.studies.inputs as shared_inputs

    shared_inputs.KEPT_RUNS.clear()  # none of another test's runs
    computed = []

    def counted(trial, subject, options):
        computed.append(options.cutoff)
        return compute_kinematics(trial, subject, options)

    monkeypatch.setattr(shared_inputs, "compute_kinematics", counted)
    shared = SweepInputs(stoop_trial, subject, LiftOptions())
    state = dict(vars(shared))
    designs = plan(["lower_stiffness=1.2,2.0", "cutoff=4,6"], baseline=True)
    rows = [run_design(shared, design, SHORT) for design in designs]
    assert sorted(computed) == [4.0, 6.0]  # 6 runs, 2 cut-offs
    assert vars(shared).keys() == state.keys() and all(
        vars(shared)[k] is v for k, v in state.items())  # nothing filled in
    firsts = {}  # the first run of each cut-off computed the kinematics, the others took them
    for row in rows:
        first = firsts.setdefault(row["cutoff_Hz"], row) is row
        assert (row["inverse_kinematics_time_s"] > 0) == (row["filtering_time_s"] > 0) == first
        assert row["inverse_dynamics_time_s"] > 0  # the run's own stages keep their times
    copy = replace(stoop_trial, markers=stoop_trial.markers.copy())
    computed.clear()  # equal values in other objects: the kept kinematics
    again = run_design(SweepInputs(copy, subject, LiftOptions()), designs[0], SHORT)
    assert computed == []
    copy.markers[5, 0] += 0.01  # a marker moved in place: computed anew
    run_design(SweepInputs(copy, subject, LiftOptions()), designs[0], SHORT)
    assert computed == [4.0]
    monkeypatch.setattr(shared_inputs, "KEPT", 0)  # nothing kept: each run computes its own
    for row, design in zip(rows, designs, strict=True):
        alone = run_design(SweepInputs(stoop_trial, subject, LiftOptions()), design, SHORT)
        _assert_rows_equal(_without_times(row), _without_times(alone), 1e-12)
    _assert_rows_equal(_without_times(again), _without_times(rows[0]), 1e-12)


def _without_times(row):
    return {k: v for k, v in row.items() if not k.endswith("time_s") or "l5s1" in k}


def test_cli_runs_on_processes_with_the_baseline(inputs, tmp_path, capsys):
    """--jobs 2 writes one row per run and the baseline, equal to the runs in this process."""
    out = tmp_path / "sweep.csv"
    argv = ["sweep", "lower_pieces=5,10", "--frames", "0:20", "--no-exo", "--jobs", "2",
            "--out", str(out)]
    assert main(argv) == 0
    table = _read(out)
    assert len(table) == 3 and [r["exoskeleton"] for r in table] == ["1", "1", "0"]
    assert table[2]["lower_pieces"] == "" and table[2]["peak_left_foot_force_N"] == ""
    for csv_row, design in zip(table, plan(["lower_pieces=5,10"], baseline=True), strict=True):
        assert _same(csv_row, run_design(inputs, design, SHORT))
    assert "3 runs, 2 job(s)" in capsys.readouterr().out


def test_dask_cluster_runs_the_same_function(inputs):
    """Two runs on a local Dask cluster (2 worker processes) equal the runs in this process."""
    distributed = pytest.importorskip("distributed")
    designs = plan(["lower_stiffness=1.2,2.0"])
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=":0") as cluster:
        client = connect(cluster.scheduler_address, timeout=30.0)
        try:
            rows = run_sweep(inputs, SweepStudy(designs, SHORT),
                             executor=dask_executor(client=client))
            workers = len(client.scheduler_info()["workers"])
        finally:
            client.close()
    assert workers == 2
    for row, design in zip(rows, designs, strict=True):
        here = run_design(inputs, design, SHORT)
        assert row.keys() == here.keys()
        # Equal to round-off, not bit for bit: Eigen's and BLAS's vectorised sums start where
        # a buffer's alignment allows, so the same numbers in other memory round differently.
        _assert_rows_equal(_without_times(row), _without_times(here), 1e-12)


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_fails_fast():
    """A scheduler that does not answer raises SchedulerError within the short timeout."""
    pytest.importorskip("distributed")
    with pytest.raises(SchedulerError, match=r"no Dask scheduler answers at tcp:\S+ within 1 s"):
        connect(f"tcp://127.0.0.1:{_free_port()}", timeout=1.0)


@pytest.mark.parametrize(
    "extra",
    [
        ["bogus=1"],
        ["lower_stiffness=2:1:0"],
        ["lower_pieces=5", "--frames", "0:5"],
        ["lower_pieces=5", "--frames", "zero:20"],
        ["lower_pieces=5", "--jobs", "0"],
        ["lower_pieces=5", "--scheduler", "localhost:8786"],
    ],
)
def test_cli_bad_input_exits_2_with_one_line(extra, tmp_path, capsys):
    """Bad input: exit status 2, one line on stderr, nothing written."""
    out = tmp_path / "sweep.csv"
    assert main(["sweep", *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("pinprbm sweep: error:") and err.count("\n") == 1
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_cli_unreachable_scheduler_exits_2(tmp_path, capsys, monkeypatch):
    """An unreachable --scheduler ends with exit status 2 before any run, nothing written."""
    pytest.importorskip("distributed")
    monkeypatch.setattr("pinprbm.studies.executors.CONNECT_TIMEOUT", 1.0)
    out = tmp_path / "sweep.csv"
    argv = ["sweep", "lower_pieces=5", "--scheduler", f"tcp://127.0.0.1:{_free_port()}",
            "--out", str(out)]
    assert main(argv) == 2
    assert "no Dask scheduler answers" in capsys.readouterr().err and not out.exists()


def _ten_pieces_raise(monkeypatch, error):
    """Make the runs of 10-piece lower springs raise `error`; the others run as they do."""
    import pinprbm.studies.sweep as sweep

    real = sweep.run_lift

    def ten_pieces_raise(trial, subject, options, exoskeleton=None, **kwargs):
        device = exoskeleton.assembly.options.discretisation if exoskeleton else None
        if device is not None and device.lower_pieces == 10:
            raise error
        return real(trial, subject, options, exoskeleton, **kwargs)

    monkeypatch.setattr(sweep, "run_lift", ten_pieces_raise)


def test_a_run_that_raises_is_a_failed_row(tmp_path, capsys, monkeypatch):
    """A run that raises a pinprbm error: its row says why, no results; the others are written."""
    _ten_pieces_raise(monkeypatch, PinprbmError("injected failure"))
    figures = []
    monkeypatch.setattr("pinprbm.commands.sweep.figure_png",
                        lambda figure: figures.append(figure) or b"png")
    out = tmp_path / "sweep.csv"
    # 8 pieces, not 5: the pre-formed strips' 5 pieces turn past 45 deg, a warning row
    assert main(["sweep", "lower_pieces=8,10", "--frames", "0:20", "--out", str(out),
                 "--plot", str(tmp_path / "sweep.png")]) == 0
    captured = capsys.readouterr()
    lines = {line.get_label(): line for line in figures[0].axes[0].get_lines()}
    assert list(lines["failed: no result (see the table)"].get_xdata()) == [10]
    assert np.isnan(lines["with the exoskeleton"].get_ydata()[1])  # no point for it
    assert ("warning: run Design(lower_pieces=10) failed: PinprbmError: injected failure"
            in captured.err)
    table = _read(out)
    assert [r["status"] for r in table] == ["ok", "failed"]
    assert table[1]["failure"] == "PinprbmError: injected failure"
    assert table[1]["peak_l5s1_extension_Nm"] == "" and table[1]["frames_converged"] == ""
    assert float(table[0]["peak_l5s1_extension_Nm"]) > 0 and table[0]["failure"] == ""
    assert "1 run(s) failed" in captured.out


def test_a_bug_in_a_run_stops_the_sweep_and_writes_nothing(tmp_path, capsys, monkeypatch):
    """An error that is no pinprbm error (a bug) stops the sweep: exit 2, no file."""
    _ten_pieces_raise(monkeypatch, ValueError("a bug"))
    out = tmp_path / "sweep.csv"
    assert main(["sweep", "lower_pieces=5,10", "--frames", "0:20", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "lower_pieces=10" in err and "ValueError: a bug" in err
    assert list(tmp_path.iterdir()) == []


def test_a_run_beyond_what_the_device_can_do_is_failed_not_a_number(inputs):
    """A 0.01 m string pulls 20 kN: its row is failed, its results NaN; 0.8 m is a result."""
    rows = run_sweep(inputs, plan(["string_rest_length=0.8,0.01"]), (60, 70))
    good, tight = rows
    assert good["status"] == "ok" and good["failure"] == good["warning"] == ""
    assert math.isfinite(good["peak_l5s1_extension_Nm"]) and good["frames_converged"] == 10
    assert tight["status"] == "failed" and "largest pull of the strings" in tight["failure"]
    assert tight["frames"] == tight["frames_converged"] == 10  # the counts are kept
    results = [k for k in good if k.startswith(("peak_", "mean_", "largest_"))]
    assert len(results) > 10 and all(math.isnan(tight[k]) for k in results)


def test_a_sweep_whose_every_run_fails_exits_2_and_writes_nothing(tmp_path, capsys):
    """Every run with the exoskeleton failed (its baseline ran): exit 2, the reason, no file."""
    out = tmp_path / "sweep.csv"
    argv = ["sweep", "string_rest_length=0.01", "--no-exo", "--frames", "60:70", "--out",
            str(out), "--plot", str(tmp_path / "sweep.png")]
    assert main(argv) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[-2].startswith("pinprbm sweep: warning: run Design(string_rest_length=0.01) "
                              "failed: largest pull of the strings")
    assert err[-1].startswith("pinprbm sweep: error: all 1 runs with the exoskeleton failed")
    assert list(tmp_path.iterdir()) == []


def test_any_sweep_parameter_can_be_sampled(inputs):
    """Samples of sweep parameters become designs that run_sweep runs, values as drawn."""
    samples = draw([Range("lower_stiffness", 1.44, 1.76), Range("string_rest_length", 0.80, 0.82)],
                   2, seed=3)
    designs = designs_of(samples.rows())
    rows = run_sweep(inputs, designs, SHORT)
    np.testing.assert_allclose([r["lower_stiffness_Nm_per_deg"] for r in rows],
                               samples.column("lower_stiffness"))
    assert all(r["frames_converged"] == 20 for r in rows)
    with pytest.raises(NotFoundError, match="known sweep parameters"):
        designs_of([{"stiffness": 1.0}])
    with pytest.raises(InvalidInputError, match="whole number"):
        designs_of([{"lower_pieces": 7.5}])


def test_baseline_row_has_no_exoskeleton_outcomes(inputs):
    """The baseline row has the L5/S1 outcomes and none of the exoskeleton's."""
    row = run_design(inputs, Design(worn=False), SHORT)
    assert row["exoskeleton"] == 0.0 and math.isfinite(row["peak_l5s1_extension_Nm"])
    assert row["peak_l5s1_compression_with_extensors_N"] >= row["peak_l5s1_extension_Nm"] / 0.05
    assert not any(name.startswith("peak_left") for name in row)


def test_a_foot_bushing_rate_needs_the_bushing_attachment():
    """foot_stiffness with the hard feet would change nothing: refused, naming the fix."""
    with pytest.raises(InvalidInputError, match="add foot_attachment=bushing"):
        plan(["foot_stiffness=1e4,1e5"])
    designs = plan(["foot_attachment=bushing", "foot_stiffness=1e4,1e5"])
    assert [d.exoskeleton_options().foot_stiffness for d in designs] == [1e4, 1e5]


def test_every_interface_that_carries_a_moment_has_its_peak_moment():
    """A root interface not called pelvis still gets its peak moment; point contacts do not.

    The root interface comes first; failed (NaN) frames are left out, and a design whose every
    frame failed has the same columns.
    """
    from pinprbm.lift.device import DeviceFrame, DeviceTrajectory

    def frame(force, waist_moment, angle, converged=True):
        wrenches = {"waist": np.r_[force, waist_moment], "left_foot": np.r_[force, 0.0, 0.0, 0.0]}
        return DeviceFrame(wrenches=wrenches, points={n: np.zeros(3) for n in wrenches},
                           converged=converged, largest_joint_angle_deg=angle)

    nan = [np.nan] * 3
    frames = [frame([1.0] * 3, [0.0, 3.0, 4.0], 20.0), frame([2.0] * 3, [0.0, -6.0, 8.0], 30.0),
              frame(nan, nan, np.nan, converged=False)]
    result = SimpleNamespace(l5s1_extension=np.array([1.0, 2.0, np.nan]),
                             time=np.arange(3) * 0.02,
                             l5s1_compression_with_extensors=np.ones(3), spine=None,
                             device=DeviceTrajectory.from_frames(frames))
    row = outcomes(result)
    assert row["peak_waist_moment_Nm"] == pytest.approx(10.0)
    assert "peak_left_foot_moment_Nm" not in row
    assert row["peak_waist_force_N"] == pytest.approx(2.0 * math.sqrt(3.0))
    assert row["frames_converged"] == 2.0 and row["largest_exo_joint_angle_deg"] == 30.0
    failed = outcomes(SimpleNamespace(  # every frame failed: the same columns, NaN
        **{**vars(result), "device": DeviceTrajectory.from_frames([frames[2]] * 3)}))
    assert failed.keys() == row.keys() and math.isnan(failed["peak_waist_moment_Nm"])


def test_the_local_executor_runs_on_processes_in_order_and_names_a_failed_run():
    """Results in the items' order on 2 processes; a raising run is a RunError naming it.

    ``jobs=`` of earlier releases still works, with a DeprecationWarning; with an executor it
    is refused.
    """
    import operator

    from pinprbm.errors import RunError
    from pinprbm.studies.executors import local_executor, run_tasks

    items = [5, 1, 4, 2, 3]
    with local_executor(2) as executor:
        assert run_tasks(operator.mul, 10, items, executor) == [50, 10, 40, 20, 30]
        with pytest.raises(RunError, match="run 0 failed: ZeroDivisionError"):
            run_tasks(operator.truediv, 1.0, [2, 0, 4], executor)
        with pytest.raises(InvalidInputError, match="not both"):
            run_tasks(operator.mul, 10, items, executor, jobs=2)
    with pytest.deprecated_call(match="executor=local_executor"):
        assert run_tasks(operator.mul, 10, items, jobs=2) == [50, 10, 40, 20, 30]
    with pytest.raises(InvalidInputError, match="workers must be a whole number >= 1"):
        local_executor(0)
