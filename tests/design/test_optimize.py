"""The optimisation: smooth maxima by hand, an optimum, an infeasible problem, the command."""

import dataclasses
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from pinprbm.commands import main
from pinprbm.design.objectives import cumulative, integral, smooth_max
from pinprbm.design.optimize import (
    InfeasibleDesignError,
    Judge,
    check_gradient,
    optimize,
    relative_errors,
    trial_designs,
)
from pinprbm.design.problem import problem_from, read_problem
from pinprbm.design.trial import TrialDesign
from pinprbm.errors import InvalidInputError
from pinprbm.exo.assembly import robots_dir
from pinprbm.exo.urdf import read_device
from pinprbm.lift.pipeline import run_lift

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SMALL = {"trials": ["stoop1"], "frames": [100, 103],
         "parameters": [{"name": "upper_stiffness", "lower": 0.5, "upper": 4.0}],
         "optimizer": {"max_iterations": 8}}


def test_smooth_max_and_integral_by_hand():
    value, gradient = smooth_max(np.array([2.0, 2.0]), np.array([[1.0], [3.0]]), 0.5)
    assert value == pytest.approx(2.0 + 0.5 * np.log(2.0))
    assert gradient == pytest.approx([2.0])  # the two weigh alike
    value, gradient = integral(np.array([0.0, 1.0, 3.0]), np.array([1.0, 3.0, 1.0]),
                               np.eye(3))
    assert value == pytest.approx(2.0 + 4.0)
    assert gradient == pytest.approx([0.5, 1.5, 1.0])
    outputs = SimpleNamespace(time=np.array([0.0, 1.0, 3.0]), extension=np.array([1.0, -3.0, 1.0]),
                              d_extension=np.eye(3))
    value, gradient = cumulative(outputs)  # the flexion's -3 N m counts as 3 N m
    assert value == pytest.approx(2.0 + 4.0)
    assert gradient == pytest.approx([0.5, -1.5, 1.0])


def test_the_optimum_meets_its_first_order_conditions():
    problem = problem_from(SMALL, "small")
    result = optimize(problem, gradient_check=False)
    assert result.converged
    assert result.objective["final"] < result.objective["initial"]
    (bound,) = result.bounds or [None]
    gradient = result.last.gradient[0]
    if bound is None:  # inside the bounds: stationary
        assert abs(gradient) * 3.5 < 1e-3 * result.objective["final"]
    else:  # at a bound, the objective falls outward only
        assert (gradient < 0) == (bound["bound"] == "upper")


def test_limits_that_cannot_hold_name_themselves():
    # The pelvis carries the device's weight standing (about 14 N): 1 N cannot be met.
    problem = problem_from({**SMALL, "constraints": {"standing_force_n": 1.0}}, "p.toml")
    with pytest.raises(InfeasibleDesignError, match="standing force pelvis .* above its limit 1 N"):
        optimize(problem, gradient_check=False)


@pytest.mark.parametrize("reference", ["without_device", "initial_design"])
def test_other_joints_limit_is_over_its_reference(stoop1, reference):
    # Without the device: 10 % over the knee's true peak |moment| on the same frames of the
    # lift without it; the initial design: 10 % over that design's own (smooth) peak.
    constraints = {"other_joints_raise_percent": 10.0, "other_joints": ["left_knee_Z"],
                   "other_joints_reference": reference}
    problem = problem_from({**SMALL, "constraints": constraints}, "p.toml")
    designs, tags = trial_designs(problem)
    (limit,) = Judge(problem, designs, tags)(designs[0].initial).limits
    if reference == "without_device":
        without = run_lift(stoop1).moment("left_knee_Z")[100:103]
        assert limit.limit == pytest.approx(1.1 * np.abs(without).max(), rel=1e-9)
        assert limit.value > 1.5 * limit.limit  # the bundled device loads the knee far more
    else:
        assert limit.limit == pytest.approx(1.1 * limit.value, rel=1e-12)


def test_the_command_writes_the_design_whole(tmp_path, capsys):
    path = tmp_path / "problem.json"
    path.write_text(json.dumps({**SMALL, "optimizer": {"max_iterations": 3}}))
    out = tmp_path / "result"
    assert main(["optimize", str(path), "--out", str(out)]) == 0
    report = json.loads((out / "report.json").read_text())
    assert set(report["objective"]) >= {"initial", "final"}
    assert report["evaluations"] >= 2
    assert report["gradient_check"]["max_relative_error"] < 1e-6
    assert report["verification"]["relative_difference"] < 1e-3  # the lift with the URDF
    device = read_device(out / "design.urdf")
    rate = next(s.stiffness for s in device.springs if s.joint == "exo_left_upper_prbm_01")
    final = report["parameters"]["upper_stiffness"]["final"]
    assert rate == pytest.approx(91.67324722 * final / 1.6, rel=1e-8)
    assert (out / "history.csv").read_text().startswith("iteration,evaluations,objective")
    # The bundled device fitted to stoop1's first frame: the written fitting holds the foot
    # points every design was judged with (the report's), not the bundled fitting's.
    fitted = report["device_fit"]["stoop1"]["held_tips"]
    written = json.loads((out / "exoskeleton_fitting.json").read_text())["held_tips"]
    for tip in written:
        assert tip["point_m"] == pytest.approx(fitted[tip["name"]]["point_m"], abs=1e-12)
        assert fitted[tip["name"]]["shift_mm"] > 10.0


def test_each_trial_of_a_fitted_device_is_written_and_verified_with_its_own_mounts(tmp_path,
                                                                                   capsys):
    """Two trials, the device fitted to each subject: a fitting per trial, each the lift's."""
    path = tmp_path / "problem.json"
    path.write_text(json.dumps({**SMALL, "trials": ["stoop1", "stoop2"], "frames": [100, 102],
                                "optimizer": {"max_iterations": 2}}))
    out = tmp_path / "result"
    assert main(["optimize", str(path), "--out", str(out), "--no-gradient-check"]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["verification"]["relative_difference"] < 1e-3
    first = json.loads((out / "exoskeleton_fitting.json").read_text())["held_tips"]
    second = json.loads((out / "exoskeleton_fitting_1_stoop2.json").read_text())["held_tips"]
    for tip, other in zip(first, second, strict=True):
        assert tip["point_m"] == pytest.approx(
            report["device_fit"]["stoop1"]["held_tips"][tip["name"]]["point_m"], abs=1e-12)
        assert other["point_m"] == pytest.approx(
            report["device_fit"]["stoop2"]["held_tips"][tip["name"]]["point_m"], abs=1e-12)
        assert np.linalg.norm(np.subtract(tip["point_m"], other["point_m"])) > 5e-3  # [m]
    assert "exoskeleton_fitting_1_stoop2.json" in capsys.readouterr().out


def test_the_final_design_is_judged_afresh_through_the_trial(monkeypatch):
    """The final design's figures are a fresh solve's through the trial, as the lift's.

    Where the optimiser's warm solves differ from it (a device with two equilibria on a
    frame), theirs is kept beside.
    """
    true_call = Judge.__call__

    def two_branches(judge, p, warm=True):
        judged = true_call(judge, p, warm)
        if warm and p[0] != judge.designs[0].initial[0]:  # the branch the optimiser followed
            judged = dataclasses.replace(judged, objective=judged.objective + 5.0)
        return judged

    monkeypatch.setattr(Judge, "__call__", two_branches)
    result = optimize(problem_from({**SMALL, "optimizer": {"max_iterations": 2}}, "p.toml"),
                      gradient_check=False)
    followed, fresh = result.objective["final_followed"], result.objective["final"]
    assert followed - fresh == pytest.approx(5.0, abs=1e-3)  # the solves' tolerances


def test_the_result_is_the_best_design_passed_that_keeps_every_limit(monkeypatch):
    """The result is the best accepted iterate that keeps every limit, and says so.

    SLSQP can end worse than a design it passed (at a kink, or with two equilibria).
    """
    true_call = Judge.__call__
    calls = []

    def worsening(judge, p, warm=True):
        judged = true_call(judge, p, warm)
        calls.append(p.copy())
        if len(calls) > 6 and warm:  # from then on every design the optimiser sees is worse
            judged = dataclasses.replace(judged, objective=judged.objective + 100.0)
        return judged

    monkeypatch.setattr(Judge, "__call__", worsening)
    result = optimize(problem_from({**SMALL, "optimizer": {"max_iterations": 6}}, "p.toml"),
                      gradient_check=False)
    assert not result.converged and "the best design it passed that keeps every limit" in \
        result.message
    passed = [row["objective"] for row in result.history]
    assert result.objective["final"] == pytest.approx(min(passed), abs=1e-3)


def test_foot_mounts_are_not_designed_on_a_fitted_device(stoop1):
    """The fit sets the foot mounts: designing them too is refused, naming the way out."""
    with pytest.raises(InvalidInputError, match='foot_mount_x designs the foot mounts, which '
                       '.*device_fit = "none"'):
        TrialDesign(stoop1, ("foot_mount_x", "lower_stiffness"), (100, 101))
    design = TrialDesign(stoop1, ("foot_mount_x",), (100, 101), device_fit="none")
    assert design.standing_fit is None


def test_the_muscle_models_compression_is_optimised_and_verified(tmp_path, capsys):
    # Frames 148-150: the muscles without their reserve, the extension moment feeding the
    # compression; the written design's lift gives the objective the optimiser reported.
    problem = {**SMALL, "frames": [148, 151], "optimizer": {"max_iterations": 3},
               "objective": {"kind": "peak_muscle_compression", "smoothing": 10.0}}
    path = tmp_path / "problem.json"
    path.write_text(json.dumps(problem))
    assert main(["optimize", str(path), "--out", str(tmp_path / "out")]) == 0
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["gradient_check"]["max_relative_error"] < 1e-5
    assert report["objective"]["final"] < report["objective"]["initial"]
    assert report["verification"]["relative_difference"] < 1e-6
    final = report["trials"]["final"]["stoop1"]["peak_l5s1_muscle_compression_N"]
    assert report["objective"]["final"] - 10.0 * np.log(3) <= final < report["objective"]["final"]


def test_a_bad_problem_writes_nothing(tmp_path, capsys):
    path = tmp_path / "problem.json"
    path.write_text(json.dumps({**SMALL, "parameters": [{"name": "nope", "lower": 0,
                                                         "upper": 1}]}))
    out = tmp_path / "result"
    assert main(["optimize", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pinprbm optimize: error:") and "nope" in err[0]
    assert not out.exists()


def test_the_belt_example_starts_beyond_its_joint_limits():
    # Held to the trial without the device, the bundled design breaks the knees' limit at
    # once (stoop1's frames 100-101: 47 N m against 1.9 N m + 10 %); the standing moment is
    # judged too.
    problem = dataclasses.replace(read_problem(EXAMPLES / "optimize_stoop1_belt.toml"),
                                  frames=(100, 102))
    assert len(problem.names) == 9
    designs, tags = trial_designs(problem)
    limits = {limit.name: limit for limit in Judge(problem, designs, tags)(
        designs[0].initial).limits}
    assert limits["peak moment left_knee_Z (stoop1)"].margin < -1.0
    assert "standing moment about L5/S1 (stoop1)" in limits


@pytest.mark.parametrize("name", ["optimize_stoop1.toml", "optimize_stoop123.toml"])
def test_the_examples_read_and_start(name):
    problem = read_problem(EXAMPLES / name)
    assert len(problem.names) == 6
    assert problem.limits.other_joints_reference == "initial_design"  # their tables' problem
    if name == "optimize_stoop1.toml":  # its initial design on two frames: every limit holds
        problem = dataclasses.replace(problem, frames=(100, 102))
        designs, tags = trial_designs(problem)
        judged = Judge(problem, designs, tags)(designs[0].initial)
        names = {limit.name.split(" (")[0] for limit in judged.limits}
        assert names >= {"standing force pelvis", "peak force left_foot", "peak moment left_hip_Z"}
        assert all(limit.margin >= 0.0 for limit in judged.limits)


class SquareJudge:
    """A judge of f(p) = sum p^2 that refuses a design below its parameters' bounds."""

    def __init__(self, lower):
        self.lower = lower
        self.designs = [SimpleNamespace(solver=SimpleNamespace(options=None))]
        self.problem = SimpleNamespace(names=("a", "b"))
        self._last = None

    def __call__(self, p, warm=True):
        """The design `p` judged."""
        assert np.all(p >= self.lower), f"judged outside the bounds at {p}"
        return SimpleNamespace(objective=float(p @ p), gradient=2.0 * p)


def test_the_gradient_check_stays_within_the_bounds():
    # a at its lower bound 1 (span 1e4, step 1): one-sided of second order over 1, 2 and 3,
    # (-3 f(1) + 4 f(2) - f(3)) / 2 = 2, exact for a square as the central one is (a
    # first-order (f(2) - f(1)) / 1 would give 3); b inside: central.
    lower, upper = np.array([1.0, 0.0]), np.array([1e4 + 1.0, 1e4])
    check = check_gradient(SquareJudge(lower), np.array([1.0, 5e3]), lower, upper)
    assert check["points"] == [[2.0, 3.0], [5e3 - 1.0, 5e3 + 1.0]]
    assert check["finite_differences"] == pytest.approx([2.0, 1e4], rel=1e-12)
    assert check["max_relative_error"] == pytest.approx(0.0, abs=1e-12)
    # At the upper bound the same away from it: (3 f(x) - 4 f(x - h) + f(x - 2h)) / 2h.
    check = check_gradient(SquareJudge(lower), np.array([1.0, 1e4]), lower, upper)
    assert check["points"][1] == [1e4 - 1.0, 1e4 - 2.0]
    assert check["finite_differences"][1] == pytest.approx(2e4, rel=1e-12)


def test_relative_errors_of_zeros_are_defined():
    errors = relative_errors(np.array([0.0, 2.0, 1e-9]), np.array([0.0, 1.0, 0.0]))
    # Over the larger size: 1 / 2; the third over the floor 1e-6 x 2: 1e-9 / 2e-6.
    assert errors == pytest.approx([0.0, 0.5, 5e-4])


def test_a_check_on_frames_where_nothing_acts_is_clear_json(tmp_path, capsys):
    # stoop1's frames 0-1: standing, the strings slack: the hybrid's gradient is zero.
    path = tmp_path / "problem.json"
    path.write_text(json.dumps({**SMALL, "frames": [0, 2], "objective": {"kind": "hybrid"},
                                "optimizer": {"max_iterations": 1}}))
    assert main(["optimize", str(path), "--out", str(tmp_path / "out")]) == 0
    assert "gradients are both zero" in capsys.readouterr().err
    text = (tmp_path / "out" / "report.json").read_text()
    report = json.loads(text, parse_constant=lambda token: pytest.fail(f"{token} in JSON"))
    assert report["gradient_check"]["max_relative_error"] == 0.0


def test_a_design_the_device_refuses_names_the_parameter():
    problem = problem_from(SMALL, "p.toml")
    designs, tags = trial_designs(problem)
    with pytest.raises(InvalidInputError, match=r"p.toml: at the design upper_stiffness = -1: "
                                                "spring rates must be finite and > 0"):
        Judge(problem, designs, tags)(np.array([-1.0]))


def test_a_line_search_into_a_design_the_device_refuses_keeps_the_last_accepted(monkeypatch):
    """A trial design the device cannot be stops the run at the last design SLSQP accepted.

    (A strip that cannot reach the foot, say.) The message names the refused design.
    """
    true_call = Judge.__call__

    def refusing(judge, p, *args, **kwargs):
        if p[0] != judge.designs[0].initial[0]:  # anything but the initial design
            raise InvalidInputError(f"p.toml: at the design upper_stiffness = {p[0]:g}: the "
                                    "foot point is 0.724 m from the spring's clamp")  # as Judge
        return true_call(judge, p, *args, **kwargs)

    monkeypatch.setattr(Judge, "__call__", refusing)
    result = optimize(problem_from(SMALL, "p.toml"), gradient_check=False)
    assert not result.converged and result.final == pytest.approx(result.initial)
    assert "the line search tried a design the device cannot be (p.toml: at the design " \
        "upper_stiffness = " in result.message
    assert result.message.count("upper_stiffness = ") == 1  # named once
    assert "0.724 m from the spring's clamp" in result.message


@pytest.mark.parametrize("strict", [False, True])
def test_a_run_stopped_by_its_iteration_limit_says_so(tmp_path, capsys, strict):
    path = tmp_path / "problem.json"  # one iteration does not reach SMALL's optimum
    path.write_text(json.dumps({**SMALL, "optimizer": {"max_iterations": 1}}))
    out = tmp_path / "out"
    status = main(["optimize", str(path), "--out", str(out), "--no-gradient-check"]
                  + ["--strict"] * strict)
    assert status == (3 if strict else 0)
    closing = capsys.readouterr().out.strip().splitlines()[-1]
    assert "NOT CONVERGED (SLSQP: Iteration limit reached" in closing
    report = json.loads((out / "report.json").read_text())
    assert report["converged"] is False
    assert report["frames"] == {"stoop1": [100, 103]}  # SMALL's frames


def test_frames_beyond_the_trial_are_refused():
    problem = problem_from({**SMALL, "frames": [0, 100000]}, "p.toml")
    with pytest.raises(InvalidInputError, match=r"p.toml: frames \[0, 100000\] must lie in 0:181"):
        trial_designs(problem)


def test_an_out_folder_that_holds_an_input_is_refused(tmp_path, capsys):
    # The problem's own device, design.urdf, in the --out folder: the design would replace it.
    (tmp_path / "design.urdf").write_bytes((robots_dir() / "exoskeleton.urdf").read_bytes())
    path = tmp_path / "problem.json"
    path.write_text(json.dumps({**SMALL, "exoskeleton": "design.urdf"}))
    assert main(["optimize", str(path), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"--out {tmp_path / 'design.urdf'} is the input file of {path} exoskeleton" in err
    assert "give another --out directory" in err
    assert main(["optimize", str(path), "--out", str(path)]) == 2
    assert "is a file, not a directory" in capsys.readouterr().err
