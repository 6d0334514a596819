"""Design problem files: what is read, and the clear errors of bad ones."""

import json

import pytest

from pinprbm.design.problem import problem_from, read_problem
from pinprbm.errors import InvalidInputError, NotFoundError

GOOD = {"trials": ["stoop1"], "frames": [100, 103],
        "parameters": [{"name": "lower_stiffness", "lower": 1.0, "upper": 3.0}],
        "objective": {"kind": "cumulative_l5s1"},
        "constraints": {"standing_force_n": 30.0, "spring_stress_mpa": "fibreglass"}}


def changed(**parts):
    return {**GOOD, **parts}


def test_a_json_problem_is_read(tmp_path):
    path = tmp_path / "problem.json"
    path.write_text(json.dumps(GOOD))
    problem = read_problem(path)
    assert problem.names == ("lower_stiffness",)
    assert problem.frames == (100, 103)
    assert problem.objective.kind == "cumulative_l5s1"
    assert problem.limits.spring_stress == 610e6  # Kaw's glass/epoxy, in Pa
    assert problem.limits.other_joints_reference == "without_device"  # the default
    assert problem.limits.standing_moment is None  # only when asked for


def test_a_toml_problem_is_read_and_paths_are_beside_it(tmp_path):
    path = tmp_path / "problem.toml"
    path.write_text('trials = [{c3d = "lift.c3d", forces = "f.csv"}]\n'
                    '[[parameters]]\nname = "string_rest_length"\nlower = 0.75\nupper = 0.86\n')
    problem = read_problem(path)
    assert problem.trials[0]["c3d"] == tmp_path / "lift.c3d"


def test_an_unknown_parameter_lists_the_known_ones():
    bad = changed(parameters=[{"name": "lower_stifness", "lower": 1.0, "upper": 2.0}])
    with pytest.raises(NotFoundError, match="lower_stifness.*lower_stiffness"):
        problem_from(bad, "p.toml")


def test_reversed_bounds_are_refused():
    bad = changed(parameters=[{"name": "lower_stiffness", "lower": 3.0, "upper": 1.0}])
    with pytest.raises(InvalidInputError, match="lower 3 must be below upper 1.*swap"):
        problem_from(bad, "p.toml")


@pytest.mark.parametrize("part, message", [
    ({"objectiv": {}}, "unknown key 'objectiv'"),
    ({"objective": {"kind": "peak"}},
     r"p.toml: \[objective\] kind: unknown objective 'peak'.*peak_l5s1"),
    ({"objective": {"smoothing": "abc"}},
     r"p.toml: \[objective\] smoothing must be a finite number, got 'abc'"),
    ({"objective": {"smoothing": -1.0}}, r"\[objective\] smoothing must be a positive"),
    ({"objective": {"kind": "hybrid", "weight": "half"}},
     r"\[objective\] weight must be a finite number"),
    ({"objective": {"kind": "hybrid", "weight": 2}}, r"\[objective\] weight must be 0 to 1"),
    ({"trials": ["stoop9"]}, r"p.toml: trials\[0\]: no bundled trial 'stoop9'.*stoop1"),
    ({"constraints": {"spring_stress_mpa": "steel"}},
     'spring_stress_mpa must be "fibreglass" .* or a number'),
    ({"parameters": [{"name": "lower_stiffness", "lower": 1.0, "upper": 3.0,
                      "initial": 5.0}]}, "initial 5 lies outside its bounds"),
    ({"parameters": [{"name": "lower_stiffness", "lower": 1e-4, "upper": 3.0}]},
     "leave its range"),
    ({"parameters": [{"name": "pelvis_sagittal_stiffness", "lower": 0.0, "upper": 3.0}]},
     "leave its range"),
    ({"parameters": [{"name": "lower_stiffness", "lower": 1.0}]}, "needs upper"),
    ({"parameters": []}, "give the design parameters"),
    ({"frames": [5, 2]}, "frames must be"),
    ({"constraints": {"interface_force_n": {"pelvis": -1}}}, "must be > 0"),
    ({"constraints": {"other_joints_reference": "initial"}},
     "unknown other_joints_reference 'initial'.*without_device.*initial_design"),
    ({"constraints": {"standing_moment_nm": 0}}, "standing_moment_nm must be > 0"),
    ({"constraints": {"standing_posture": "static"}}, "standing_posture must be one of.*trial"),
    ({"device_fit": "standing"}, "p.toml: device_fit must be one of auto, trial, none"),
    ({"parameters": [{"name": "foot_mount_y", "lower": 0.2, "upper": 0.3}]},
     'p.toml: foot_mount_y designs the foot mounts, which the device.s fit to the subject sets'
     '.*device_fit = "none"'),
])
def test_bad_problems_are_refused(part, message):
    with pytest.raises(InvalidInputError, match=message):
        problem_from(changed(**part), "p.toml")


def test_a_file_that_does_not_parse(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("[[parameters]\n")
    with pytest.raises(InvalidInputError, match="does not parse"):
        read_problem(path)


def test_a_file_that_is_not_utf8(tmp_path):
    path = tmp_path / "p.toml"
    path.write_bytes(b"\xff\xfe bad")
    with pytest.raises(InvalidInputError, match="p.toml is not UTF-8 text.*save it as UTF-8"):
        read_problem(path)
